/* ARM MPS2 with the AN500 FPGA image (Cortex-M7), as qemu-system-arm's mps2-an500 maps it
   (hw/arm/mps2.c): ZBT SSRAM1, 4 MiB at 0x00000000, holds the code; the 128 KiB SRAM at
   0x20000000 the data and the stack (feature `m7`; build.rs picks this file). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
