//! Peak stack depth by painting: every word between the end of static RAM (`_stack_end`)
//! and a little below the current stack pointer is set to `cortex_m_rt::STACK_PAINT_VALUE`
//! ([`repaint`]); after the code under test ran, the lowest word that no longer holds the
//! paint is the deepest the stack reached ([`deepest`]). cortex-m-rt's `paint-stack`
//! feature paints the whole region once at reset, so [`deepest`] without a [`repaint`] is
//! the program's peak since reset.

use cortex_m_rt::STACK_PAINT_VALUE;

extern "C" {
    /// Lowest address of the stack region (the end of `.bss`/`.data`; cortex-m-rt's link.x).
    static _stack_end: u32;
    /// Initial stack pointer: the top of RAM.
    static _stack_start: u32;
}

/// Words left unpainted below the stack pointer (the painting loop's own frame is above it,
/// but leave a margin for an interrupt arriving meanwhile).
const MARGIN_WORDS: usize = 64;

fn region_bottom() -> usize {
    // Only the address of the linker symbol is taken; it is never read.
    core::ptr::addr_of!(_stack_end) as usize
}

/// The stack's top (its initial pointer).
pub fn top() -> usize {
    core::ptr::addr_of!(_stack_start) as usize
}

/// The current stack pointer.
#[inline(always)]
pub fn pointer() -> usize {
    cortex_m::register::msp::read() as usize
}

/// Paint the unused stack below the current stack pointer.
#[inline(never)]
pub fn repaint() {
    let end = pointer() - MARGIN_WORDS * 4;
    let mut p = region_bottom();
    while p < end {
        // SAFETY: `p` is word-aligned (link.x aligns `_stack_end` to 4) and lies between the
        // end of static RAM and below the live stack, memory no one else uses.
        unsafe { core::ptr::write_volatile(p as *mut u32, STACK_PAINT_VALUE) };
        p += 4;
    }
}

/// The lowest address the stack has written since the last [`repaint`] (or since reset).
#[inline(never)]
pub fn deepest() -> usize {
    let mut p = region_bottom();
    let top = pointer();
    // SAFETY: as in `repaint`; reads only.
    while p < top && unsafe { core::ptr::read_volatile(p as *const u32) } == STACK_PAINT_VALUE {
        p += 4;
    }
    p
}
