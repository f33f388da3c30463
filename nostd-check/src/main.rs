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
//! feeds it a synthetic recording from the test kit in blocks, reads the estimate, and exits
//! through a raw `exit_group` system call with status 0 if the estimator counted every
//! sample and captured pulses. On x86_64 Linux it can therefore also be *run*.
#![no_std]
#![no_main]
// Our `memcpy` & co. must not be compiled into calls to themselves.
#![no_builtins]

mod mem;

use core::panic::PanicInfo;
use estimator_core::estimator::{BandSelect, Config, Estimator};
use estimator_core::testing::{DualImpulseTrain, Noise};
use estimator_core::Table;

/// The calibration table, as firmware would place it in flash.
static TABLE: &[u8] = include_bytes!("../../tables/NU1007.tbl");

/// Sample rate of the synthetic recording, Hz.
const FS: f32 = 48_000.0;
/// Samples fed in all (5 s).
const LEN: usize = 5 * 48_000;
/// Samples per `process` call (10 ms, as firmware would take them from a DMA buffer).
const BLOCK: usize = 480;

/// The synthetic outer-race recording, from the test kit (`estimator_core::testing`): dual
/// impulses at BPFO (27.711 Hz at 4 Hz shaft speed), 0.4 ms apart, each ringing at 3 kHz
/// with τ = 0.2 ms, plus uniform noise of ±0.025 (LCG seed 42). Generated block by block
/// into a stack buffer, so the check also links the kit's `libm` calls without `std`.
fn recording() -> DualImpulseTrain {
    DualImpulseTrain {
        ring_hz: 3000.0,
        noise: Noise::Uniform(0.05),
        seed: 42,
        ..DualImpulseTrain::new(f64::from(FS), 1.0 / 27.711, 0.4e-3)
    }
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
    let mut samples = recording().samples();
    let mut block = [0.0f32; BLOCK];
    for _ in 0..LEN / BLOCK {
        for (x, s) in block.iter_mut().zip(&mut samples) {
            *x = s;
        }
        est.process(&block);
    }
    // black_box: keep the whole estimate (the table inversion included) in the program.
    let e = core::hint::black_box(est.estimate());
    if e.counters.samples != LEN as u64 {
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
