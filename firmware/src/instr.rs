//! Instruction counting under QEMU with `-icount shift=0`: the virtual clock advances 1 ns
//! per executed instruction and SysTick, clocked from the core, counts at the MPS2 boards'
//! 25 MHz, so one SysTick tick is [`PER_TICK`] instructions. These are Thumb-2 instructions
//! retired, not cycles: a real M4F spends more cycles than instructions (loads, multiply-
//! accumulate chains, branches, flash wait states).
//!
//! [`measure`] counts a call made from thread mode (SysTick free-running, no interrupt);
//! inside the SysTick interrupt, the block loop reads the same down-counter before and
//! after `process`.

use core::sync::atomic::{compiler_fence, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;

/// Instructions per SysTick tick (1 GHz virtual instruction clock / 25 MHz SysTick).
pub const PER_TICK: u64 = 40;

/// SysTick reload for free-running measurements: its 24-bit maximum (≈ 671 M instructions).
const FREE_RUN: u32 = 0x00FF_FFFF;

/// Let SysTick run free from its maximum, without interrupting.
pub fn free_run(syst: &mut SYST) {
    syst.disable_counter();
    syst.disable_interrupt();
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(FREE_RUN);
    syst.clear_current();
    syst.enable_counter();
}

/// Instructions (multiples of [`PER_TICK`]) executed by `f`, with its result. SysTick must be
/// free-running ([`free_run`]); `f` must take fewer than ≈ 671 M instructions.
#[inline(never)]
pub fn measure<R>(syst: &mut SYST, f: impl FnOnce() -> R) -> (R, u64) {
    free_run(syst);
    let before = SYST::get_current();
    compiler_fence(Ordering::SeqCst);
    let r = core::hint::black_box(f());
    compiler_fence(Ordering::SeqCst);
    let after = SYST::get_current();
    (
        r,
        u64::from(before.wrapping_sub(after) & FREE_RUN) * PER_TICK,
    )
}

/// `2·n` instructions exactly (`subs`, `bne` per iteration): checks [`PER_TICK`].
#[inline(never)]
pub fn spin(n: u32) {
    if n == 0 {
        return;
    }
    // SAFETY: a register-only countdown loop.
    unsafe {
        core::arch::asm!("1:", "subs {0}, #1", "bne 1b", inout(reg) n => _, options(nomem, nostack));
    }
}
