//! The stack's high-water mark, measured: every free word of the stack region (from cortex-m-rt's
//! `_stack_end`, the end of .bss, up to the current stack pointer) is painted with a pattern
//! before the code under measurement runs; afterwards the lowest word that no longer holds the
//! pattern is as deep as the stack went. (A word the code wrote with exactly the pattern would be
//! missed; the pattern is no float, address or count the law produces.) No interrupts are enabled
//! in this program, so nothing else uses the stack in between.

use core::ptr;

/// What every free stack word is painted with.
const PAINT: u32 = 0x5AFE_C0DE;

unsafe extern "C" {
    /// The lowest address of the stack region (cortex-m-rt's link.x: the end of .bss/.uninit).
    static _stack_end: u32;
    /// The initial stack pointer, the top of the stack region (link.x: the end of RAM).
    static _stack_start: u32;
}

/// The top of the stack region.
pub fn top() -> usize {
    (&raw const _stack_start) as usize
}

/// The current stack pointer (MSP: this program runs in thread mode on the main stack).
#[inline(always)]
pub fn pointer() -> usize {
    cortex_m::register::msp::read() as usize
}

/// The painted region: from the bottom of the stack to the stack pointer at [`paint`].
pub struct Painted {
    bottom: usize,
    top: usize,
}

/// Paint every word between the bottom of the stack and the current stack pointer.
#[inline(never)]
pub fn paint() -> Painted {
    let bottom = (&raw const _stack_end) as usize;
    let top = pointer() & !3;
    let mut p = bottom;
    while p < top {
        // SAFETY: [bottom, top) is the part of the stack region below the stack pointer: no
        // frame lives there, nothing else owns it (no heap, no interrupts), and it is RAM
        // (memory-m4f.x, memory-m7.x); words, aligned (link.x asserts _stack_end % 4 == 0).
        unsafe { ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
    Painted { bottom, top }
}

impl Painted {
    /// The lowest address written since [`paint`] (the top of the region if none was).
    pub fn lowest_touched(&self) -> usize {
        let mut p = self.bottom;
        // SAFETY: the same words `paint` wrote, read back as words.
        while p < self.top && unsafe { ptr::read_volatile(p as *const u32) } == PAINT {
            p += 4;
        }
        p
    }

    /// Bytes of the painted region that were never touched (the margin that was left).
    pub fn untouched(&self) -> usize {
        self.lowest_touched() - self.bottom
    }
}
