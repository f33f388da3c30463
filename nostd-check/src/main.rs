//! Link check for the firmware build of `estimator-core`: a `#![no_std]`, `#![no_main]` binary
//! with its own `#[panic_handler]`, linked with `-nostartfiles -nostdlib -static` (see
//! `.cargo/config.toml` and `README.md`).
//!
//! * If any crate in the dependency tree linked `std`, this crate would not compile: `std`
//!   brings its own `panic_impl` lang item, which collides with [`panic`] below (E0152).
//! * If anything needed libc, libgcc or the C start files (`malloc`, `__errno_location`,
//!   `pthread_*`, unwinding, …), the link would fail with an undefined reference: nothing but
//!   this file, `core`, `compiler_builtins` and the dependencies is linked.
//!
//! The program builds an [`Estimator`] over the NU1007 table embedded with `include_bytes!`,
//! feeds it a synthetic recording from a `static` buffer, reads the estimate, and exits
//! through a raw `exit_group` system call with status 0 if the estimator counted every
//! sample and captured pulses. On x86_64 Linux it can therefore also be *run*.
#![no_std]
#![no_main]
// Our `memcpy` & co. must not be compiled into calls to themselves.
#![no_builtins]

mod mem;

use core::panic::PanicInfo;
use estimator_core::estimator::{BandSelect, Config, Estimator};
use estimator_core::Table;

/// The calibration table, as firmware would place it in flash.
static TABLE: &[u8] = include_bytes!("../../tables/NU1007.tbl");

/// Sample rate of the synthetic recording, Hz.
const FS: f32 = 48_000.0;
/// Samples in [`SIGNAL`] (1 s).
const LEN: usize = 48_000;
/// Times [`SIGNAL`] is fed (5 s in all).
const REPEAT: usize = 5;

/// A synthetic outer-race recording built at compile time (no libm in a `const fn`): dual
/// impulses at BPFO (27.71 Hz at 4 Hz shaft speed), 19 samples (≈ 0.4 ms) apart, each
/// ringing at 3 kHz with τ = 0.2 ms (a resonator recursion), plus LCG noise.
static SIGNAL: [f32; LEN] = make_signal();

const fn make_signal() -> [f32; LEN] {
    // Resonator y[n] = 2r·cos(ω)·y[n−1] − r²·y[n−2] + u[n]: ω = 2π·3000/48000,
    // r = exp(−1/(48000 · 0.2e-3)).
    const A1: f32 = 1.664_97;
    const A2: f32 = 0.811_936;
    const PERIOD: usize = 1732; // 48000 / 27.711
    const GAP: usize = 19;
    let mut out = [0.0f32; LEN];
    let (mut y1, mut y2) = (0.0f32, 0.0f32);
    let mut seed = 42u32;
    let mut n = 0;
    while n < LEN {
        let phase = n % PERIOD;
        let u = if phase == 7 {
            0.8
        } else if phase == 7 + GAP {
            1.0
        } else {
            0.0
        };
        let y = A1 * y1 - A2 * y2 + u;
        y2 = y1;
        y1 = y;
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let noise = (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5;
        out[n] = 0.4 * y + 0.05 * noise;
        n += 1;
    }
    out
}

/// Everything the firmware does with the estimator; returns the process exit status.
fn run() -> i32 {
    let Ok(table) = Table::from_bytes(TABLE) else {
        return 2;
    };
    let mut cfg = Config::new(FS, 4.0, 1000.0);
    cfg.band = BandSelect::Fixed {
        low_hz: 2000.0,
        high_hz: 5000.0,
    };
    // The default capacities (PULSE = 512, HIST = 64, TEMPLATE = 256), as in the firmware.
    let est: Result<Estimator<'_>, _> = Estimator::new(cfg, table);
    let Ok(mut est) = est else {
        return 3;
    };
    for _ in 0..REPEAT {
        est.process(&SIGNAL);
    }
    // black_box: keep the whole estimate (the table inversion included) in the program.
    let e = core::hint::black_box(est.estimate());
    if e.counters.samples != (LEN * REPEAT) as u64 {
        4
    } else if e.counters.pulses == 0 {
        5
    } else {
        0
    }
}

/// Called by [`_start`] on an aligned stack.
extern "C" fn main_entry() -> ! {
    exit(run())
}

/// Process entry point (no C runtime): align the stack as the System V ABI requires at a
/// call, then call [`main_entry`].
///
/// # Safety
/// Only the kernel calls this, once, as the ELF entry point.
#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
#[unsafe(naked)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn _start() -> ! {
    core::arch::naked_asm!(
        "xor ebp, ebp",
        "and rsp, -16",
        "call {entry}",
        "ud2",
        entry = sym main_entry,
    )
}

/// `exit_group(code)`.
#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
fn exit(code: i32) -> ! {
    // SAFETY: exit_group (231) takes one integer argument and never returns.
    unsafe {
        core::arch::asm!("syscall", in("rax") 231usize, in("rdi") code as isize as usize,
            options(noreturn, nostack))
    }
}

#[cfg(not(all(target_arch = "x86_64", target_os = "linux")))]
fn exit(_code: i32) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

/// `core` is prebuilt with unwinding tables that name this symbol; with `panic = "abort"` it is
/// never called, and the release build (LTO) drops the reference, but an unoptimised build
/// still needs it to link.
#[unsafe(no_mangle)]
pub extern "C" fn rust_eh_personality() {}

/// The only panic handler in the program. Firmware would reset here; we exit with 101.
#[panic_handler]
fn panic(_info: &PanicInfo<'_>) -> ! {
    exit(101)
}
