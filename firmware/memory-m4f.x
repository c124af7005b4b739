/* ARM MPS2 with the AN386 FPGA image (Cortex-M4F), as qemu-system-arm's mps2-an386 maps it
   (hw/arm/mps2.c): ZBT SSRAM1, 4 MiB at 0x00000000, holds the code (the "flash"; the board
   loads it over its debug port); ZBT SSRAM2/3, 4 MiB at 0x20000000, is the data RAM.
   cortex-m-rt puts the stack at the top of RAM, growing down to the end of .bss. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
