//! spallgauge on a Cortex-M4F: the application a firmware engineer starts from.
//!
//! * The calibration table stays in flash (`include_bytes!`, parsed in place: a
//!   `Table<'static>` is a view of those bytes).
//! * The estimator lives in a `static` ([`EST`]), shared by thread mode and the interrupt
//!   through a critical-section mutex; it is built in place, so construction needs no stack
//!   frame the size of the estimator.
//! * Samples arrive as DMA half buffers of 16-bit ADC codes: SysTick stands in for the ADC's
//!   half-transfer interrupt, every 10 ms (480 samples at 48 kHz), and its handler converts
//!   the completed half, 32 samples at a time, and hands them to `Estimator::process` while
//!   the "DMA" (reading a recording in flash) refills it.
//! * Thread mode applies the tachometer and load-cell readings once a second
//!   (`set_speed_hz`, `set_load_n`) and, at the end, prints the estimate over semihosting.
//!
//! It is also the measurement rig of `check.sh`: it counts the instructions each call takes
//! (`instr`) and the stack each phase reaches (`stack`), and prints them as `figures` lines
//! beside the estimate's bit patterns, which the host build of `scenario` must reproduce.
#![no_std]
#![no_main]

mod instr;
mod scenario;
// `train` and `to_code` serve build.rs and the host twin; the image reads the rendered codes.
#[allow(dead_code)]
mod signal;
mod stack;

use core::cell::RefCell;
use core::fmt::Write;
use core::sync::atomic::{compiler_fence, AtomicU32, Ordering};
use cortex_m::interrupt::{free, Mutex};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use scenario::{FirmwareEstimator, Mode, HALF};

/// The estimator: empty until [`build`] configures it, in place.
static EST: Mutex<RefCell<FirmwareEstimator>> = Mutex::new(RefCell::new(FirmwareEstimator::EMPTY));

/// The DMA double buffer and the bookkeeping of the interrupt.
struct Dma {
    /// Two half buffers of ADC codes: while one is processed, the other is being filled.
    halves: [[i16; HALF]; 2],
    /// The half that completes next.
    next: usize,
    /// The ADC stand-in: the next sample of [`SIGNAL`] (`None` stops the stream).
    source: Option<usize>,
    /// SysTick ticks spent inside `process`.
    process_ticks: u64,
}

static DMA: Mutex<RefCell<Dma>> = Mutex::new(RefCell::new(Dma {
    halves: [[0; HALF]; 2],
    next: 0,
    source: None,
    process_ticks: 0,
}));

/// The recording the "DMA" reads: 16-bit ADC codes, little-endian, in flash (rendered by
/// `build.rs`).
static SIGNAL: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/signal.i16"));

/// Fill `half` from [`SIGNAL`] at sample `*at` (zeros past its end), advancing `*at`.
fn dma_fill(half: &mut [i16], at: &mut usize) {
    for x in half.iter_mut() {
        let bytes = SIGNAL
            .get(2 * *at..2 * *at + 2)
            .and_then(|b| b.try_into().ok());
        *x = bytes.map_or(0, i16::from_le_bytes);
        *at += 1;
    }
}

/// Half buffers processed in the current run.
static HALVES_DONE: AtomicU32 = AtomicU32::new(0);

/// SysTick period: one half buffer, in SysTick ticks (25 MHz).
const HALF_TICKS: u32 = (HALF as u32) * (25_000_000 / 1_000) / 48;

#[entry]
fn main() -> ! {
    let code = match run() {
        Ok(()) => debug::EXIT_SUCCESS,
        Err(what) => {
            hprintln!("error: {}", what);
            debug::EXIT_FAILURE
        }
    };
    debug::exit(code);
    loop {
        cortex_m::asm::wfi();
    }
}

/// Everything, in order; an error says which step failed.
fn run() -> Result<(), &'static str> {
    let mut cp = cortex_m::Peripherals::take().ok_or("peripherals taken")?;
    let syst = &mut cp.SYST;

    // The instruction counter's calibration: 2·100 000 known instructions.
    let ((), spin) = instr::measure(syst, || instr::spin(100_000));
    hprintln!("calibration: spin 200000 instructions counted as {}", spin);

    // The lowest address the stack reached in any phase (the peak, from the top of RAM).
    let mut lowest = stack::top();
    stack::repaint();
    let sp = stack::pointer();
    let (table, table_instr) = instr::measure(syst, scenario::table);
    let table = table.map_err(|_| "the table does not parse")?;
    let table_stack = depth(sp, &mut lowest);

    for mode in [Mode::Fixed, Mode::Auto] {
        // Construction, in place.
        stack::repaint();
        let sp = stack::pointer();
        let (built, new_instr) = instr::measure(syst, || build(mode, table));
        built?;
        let new_stack = depth(sp, &mut lowest);

        // The stream: SysTick interrupts every half buffer until the source is done.
        stack::repaint();
        let sp = stack::pointer();
        let samples = stream(syst)?;
        let process_stack = depth(sp, &mut lowest);
        let process_ticks = free(|cs| DMA.borrow(cs).try_borrow().map(|d| d.process_ticks));
        let process_instr = process_ticks.map_err(|_| "buffer busy")? * instr::PER_TICK;

        // The estimate, from thread mode.
        stack::repaint();
        let sp = stack::pointer();
        let (estimate, estimate_instr) = instr::measure(syst, || {
            free(|cs| {
                let est = EST.borrow(cs).try_borrow().ok()?;
                est.is_configured().then(|| est.estimate())
            })
        });
        let estimate = estimate.ok_or("no estimator")?;
        let estimate_stack = depth(sp, &mut lowest);

        // Formatted first, then written over semihosting in one piece.
        let mut line = heapless::String::<256>::new();
        let _ = write!(line, "{}", scenario::Bits(mode, &estimate));
        hprintln!("{}", line.as_str());
        hprintln!(
            "figures {}: samples={} process_instr={} estimate_instr={} new_instr={} table_instr={} \
             process_stack={} estimate_stack={} new_stack={} table_stack={}",
            mode.name(),
            samples,
            process_instr,
            estimate_instr,
            new_instr,
            table_instr,
            process_stack,
            estimate_stack,
            new_stack,
            table_stack
        );
    }
    hprintln!("figures peak: peak_stack={}", stack::top() - lowest);
    Ok(())
}

/// Stack used below `sp` since the last repaint; records the deepest point in `lowest`.
fn depth(sp: usize, lowest: &mut usize) -> usize {
    let deepest = stack::deepest();
    *lowest = (*lowest).min(deepest);
    sp - deepest
}

/// Configure the estimator in [`EST`] for `mode`, in place.
#[inline(never)]
fn build(mode: Mode, table: estimator_core::Table<'static>) -> Result<(), &'static str> {
    free(|cs| {
        let mut est = EST
            .borrow(cs)
            .try_borrow_mut()
            .map_err(|_| "estimator busy")?;
        est.configure(mode.config(), table)
            .map_err(|_| "the configuration is rejected")
    })
}

/// Stream the whole [`SIGNAL`] through the interrupt, applying the sensor
/// readings once a second from thread mode; returns the samples processed.
fn stream(syst: &mut SYST) -> Result<u64, &'static str> {
    let halves = (scenario::LEN / HALF) as u32;
    free(|cs| {
        let Ok(mut dma) = DMA.borrow(cs).try_borrow_mut() else {
            return Err("buffer busy");
        };
        let mut source = 0;
        for half in dma.halves.iter_mut() {
            dma_fill(half, &mut source);
        }
        dma.next = 0;
        dma.source = Some(source);
        dma.process_ticks = 0;
        Ok(())
    })?;
    HALVES_DONE.store(0, Ordering::SeqCst);

    syst.disable_counter();
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(HALF_TICKS - 1);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();

    let mut updates = 0;
    loop {
        let done = HALVES_DONE.load(Ordering::SeqCst);
        if done >= halves {
            break;
        }
        // The tachometer and the load cell, once a second.
        if scenario::update_due(done, updates, halves) {
            updates += 1;
            let applied = free(|cs| {
                let mut est = EST.borrow(cs).try_borrow_mut().ok()?;
                Some(scenario::update(&mut est, updates).is_ok())
            });
            if applied != Some(true) {
                return Err("a sensor update was rejected");
            }
        }
        cortex_m::asm::wfi();
    }
    syst.disable_interrupt();
    free(|cs| DMA.borrow(cs).try_borrow_mut().map(|mut d| d.source = None))
        .map_err(|_| "buffer busy")?;
    Ok(u64::from(halves) * HALF as u64)
}

/// The half-transfer interrupt: process the completed half, then let the "DMA" refill it.
#[exception]
fn SysTick() {
    free(|cs| {
        let (Ok(mut dma), Ok(mut est)) = (
            DMA.borrow(cs).try_borrow_mut(),
            EST.borrow(cs).try_borrow_mut(),
        ) else {
            return;
        };
        if dma.source.is_none() {
            return;
        }
        let Dma {
            halves,
            next,
            source,
            process_ticks,
        } = &mut *dma;
        let (Some(half), Some(source)) = (halves.get_mut(*next & 1), source.as_mut()) else {
            return;
        };
        scenario::feed(&mut est, half, |est, samples| {
            let before = SYST::get_current();
            compiler_fence(Ordering::SeqCst);
            est.process(samples);
            compiler_fence(Ordering::SeqCst);
            let after = SYST::get_current();
            // The counter runs down from HALF_TICKS − 1 and reloads after 0 (it may still
            // read 0 on entry): the elapsed ticks are the difference modulo the period.
            *process_ticks += u64::from((before + HALF_TICKS - after) % HALF_TICKS);
        });
        dma_fill(half, source);
        *next = next.wrapping_add(1);
        HALVES_DONE.fetch_add(1, Ordering::SeqCst);
    });
}

/// Firmware resets here; the emulator exits with a failure status.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

#[exception]
unsafe fn HardFault(ef: &cortex_m_rt::ExceptionFrame) -> ! {
    hprintln!("hardfault {:?}", ef);
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}
