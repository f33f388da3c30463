//! spallgauge on a Cortex-M4F: the application a firmware engineer starts from.
//!
//! * It runs each measured scenario ([`scenario::Scenario`]: a roller and a ball bearing) in
//!   both modes, one after the other, with the same estimator static.
//! * The calibration table stays in flash (`include_bytes!`, parsed in place: a
//!   `Table<'static>` is a view of those bytes).
//! * The interrupt owns the estimator. It lives in a `static` ([`EST`]), built in place by
//!   thread mode while the interrupt is off (no stack frame the size of the estimator); from
//!   then on only the SysTick handler touches it. The claim is an atomic owner flag
//!   ([`Owned`]), not a critical section, so `process` runs with every interrupt enabled.
//! * Samples arrive as DMA half buffers of 16-bit ADC codes: SysTick stands in for the ADC's
//!   half-transfer interrupt, every 10 ms (480 samples at 48 kHz), and its handler converts
//!   the completed half, 32 samples at a time, and hands them to `Estimator::process` while
//!   the "DMA" (reading the scenario's recording in flash) refills it.
//! * Thread mode reads the tachometer and load cell once a second and publishes the readings
//!   ([`READINGS`], a seqlock of three words); the handler applies them (`set_speed_hz`,
//!   `set_load_n`) before its next half.
//! * Thread mode asks for the estimate ([`ESTIMATE`]); the handler computes it after its half
//!   and leaves it in a slot, which thread mode copies out and, at the end, prints over
//!   semihosting.
//!
//! It is also the measurement rig of `check.sh`: it counts the instructions each call takes
//! (`instr`) and the stack each phase reaches (`stack`), and prints them as `figures` lines
//! beside the estimate's bit patterns, which the host build of `scenario` must reproduce.
#![no_std]
#![no_main]
// `#[optimize(size)]` on the paths that run once a second or less (check.sh builds with
// `RUSTC_BOOTSTRAP`, as for estimator-core's `optimize-size`).
#![feature(optimize_attribute)]

mod instr;
mod scenario;
// `train` and `to_code` serve build.rs and the host twin; the image reads the rendered codes.
#[allow(dead_code)]
mod signal;
mod stack;

use core::cell::UnsafeCell;
use core::fmt::Write;
use core::sync::atomic::{compiler_fence, fence, AtomicBool, AtomicU32, AtomicU8, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use estimator_core::estimator::Estimate;
use scenario::{FirmwareEstimator, Mode, Scenario, HALF};

/// A value with one holder at a time, claimed through an atomic flag: thread mode while the
/// interrupt is off (construction, and reading the handler's counts after the stream), the
/// SysTick handler while streaming. A claim that finds the value held gets nothing
/// ([`Owned::with`] returns `None`): nobody waits and no interrupt is masked.
///
/// `repr(C)`, the flag first: the value starts 8 B into the static, a fixed place. The hot
/// loop addresses the estimator's fields at link-time constants, and where they fall changes
/// how they encode (1 instruction per sample more, measured, with the estimator at offset 0).
#[repr(C)]
struct Owned<T> {
    /// Set while a holder has the value.
    held: AtomicBool,
    value: UnsafeCell<T>,
}

// SAFETY: the value is reached only through `with`, which hands out its `&mut T` to one
// holder at a time (the flag); `T: Send` because that holder may be thread mode or the
// interrupt.
unsafe impl<T: Send> Sync for Owned<T> {}

impl<T> Owned<T> {
    const fn new(value: T) -> Self {
        Self {
            held: AtomicBool::new(false),
            value: UnsafeCell::new(value),
        }
    }

    /// `f` on the value, unless it is held (by the code this call interrupted, or by a caller
    /// up the stack): then `None`, and `f` is not called.
    #[inline(always)]
    fn with<R>(&self, f: impl FnOnce(&mut T) -> R) -> Option<R> {
        if self.held.swap(true, Ordering::Acquire) {
            return None;
        }
        // SAFETY: the swap found the flag clear and set it in one atomic step, so no other
        // reference to the value exists: one is made only after such a winning swap and
        // dropped before the store below clears the flag again, and until then every other
        // claim (an interrupt's, or one from inside `f`) finds the flag set.
        let r = f(unsafe { &mut *self.value.get() });
        self.held.store(false, Ordering::Release);
        Some(r)
    }
}

/// The estimate's hand-over from the interrupt to thread mode. Thread mode asks
/// ([`Mailbox::request`]); the handler, after its half, computes the value and leaves it in
/// the slot ([`Mailbox::serve`]); thread mode copies it out ([`Mailbox::take`]). The state
/// says whose the slot is: the handler's while `REQUESTED`, thread mode's otherwise. Only
/// thread mode calls `request` and `take`, and only the SysTick handler calls `serve`.
struct Mailbox<T> {
    state: AtomicU8,
    slot: UnsafeCell<Option<T>>,
}

/// [`Mailbox`] states.
const IDLE: u8 = 0;
const REQUESTED: u8 = 1;
const READY: u8 = 2;

// SAFETY: the slot is reached only by the side its state gives it to (`take`, `serve`);
// `T: Send` because the value moves from the interrupt to thread mode.
unsafe impl<T: Send> Sync for Mailbox<T> {}

impl<T> Mailbox<T> {
    const fn new() -> Self {
        Self {
            state: AtomicU8::new(IDLE),
            slot: UnsafeCell::new(None),
        }
    }

    /// Thread mode: ask for a fresh value (one left in the slot and not taken is dropped).
    fn request(&self) {
        self.state.store(REQUESTED, Ordering::Release);
    }

    /// Thread mode: whether the value asked for is in the slot.
    fn ready(&self) -> bool {
        self.state.load(Ordering::Acquire) == READY
    }

    /// Thread mode: move the value out of the slot, once the handler has left it there.
    fn take(&self) -> Option<T> {
        if self.state.load(Ordering::Acquire) != READY {
            return None;
        }
        // SAFETY: `READY` gives the slot to thread mode: the handler touches it only in
        // `REQUESTED`, which only thread mode sets (`request`, not running now: this is
        // thread mode). The acquire load above orders this read after the handler's write.
        let value = unsafe { (*self.slot.get()).take() };
        self.state.store(IDLE, Ordering::Release);
        value
    }

    /// The handler: if a value is asked for, compute it and leave it in the slot.
    #[inline(always)]
    fn serve(&self, f: impl FnOnce() -> T) {
        if self.state.load(Ordering::Acquire) != REQUESTED {
            return;
        }
        let value = f();
        // SAFETY: `REQUESTED` gives the slot to the handler: thread mode reads it only in
        // `READY`, which only the store below sets, and thread mode does not run until the
        // handler returns.
        unsafe { *self.slot.get() = Some(value) };
        self.state.store(READY, Ordering::Release);
    }
}

/// The sensor readings from thread mode (the one writer) to the interrupt: a sequence number,
/// odd while thread mode writes, and the two `f32`s as bits.
struct Readings {
    seq: AtomicU32,
    speed_hz: AtomicU32,
    load_n: AtomicU32,
}

impl Readings {
    const fn new() -> Self {
        Self {
            seq: AtomicU32::new(0),
            speed_hz: AtomicU32::new(0),
            load_n: AtomicU32::new(0),
        }
    }

    /// Thread mode: publish a reading (it replaces one the handler has not applied yet).
    fn publish(&self, speed_hz: f32, load_n: f32) {
        let seq = self.seq.load(Ordering::Relaxed);
        self.seq.store(seq.wrapping_add(1), Ordering::Relaxed);
        fence(Ordering::Release);
        self.speed_hz.store(speed_hz.to_bits(), Ordering::Relaxed);
        self.load_n.store(load_n.to_bits(), Ordering::Relaxed);
        self.seq.store(seq.wrapping_add(2), Ordering::Release);
    }

    /// The sequence number of the last complete reading.
    fn seq(&self) -> u32 {
        self.seq.load(Ordering::Acquire)
    }

    /// The handler: the reading published after the one numbered `seen`, with its number;
    /// `None` when there is none, or while thread mode is writing one (the handler takes it
    /// at its next half).
    fn since(&self, seen: u32) -> Option<(u32, f32, f32)> {
        let seq = self.seq.load(Ordering::Acquire);
        if seq == seen || seq & 1 == 1 {
            return None;
        }
        let speed_hz = f32::from_bits(self.speed_hz.load(Ordering::Relaxed));
        let load_n = f32::from_bits(self.load_n.load(Ordering::Relaxed));
        fence(Ordering::Acquire);
        (self.seq.load(Ordering::Relaxed) == seq).then_some((seq, speed_hz, load_n))
    }
}

/// The estimator: empty until [`build`] configures it, in place; the SysTick handler's while
/// streaming.
static EST: Owned<FirmwareEstimator> = Owned::new(FirmwareEstimator::EMPTY);

/// The tachometer and load-cell readings, published by thread mode once a second.
static READINGS: Readings = Readings::new();

/// The estimate, computed by the handler when thread mode asks.
static ESTIMATE: Mailbox<Estimate> = Mailbox::new();

/// The DMA double buffer and the handler's bookkeeping.
struct Dma {
    /// Two half buffers of ADC codes: while one is processed, the other is being filled.
    halves: [[i16; HALF]; 2],
    /// The half that completes next.
    next: usize,
    /// The ADC stand-in: the recording it reads ([`signal`]) and its next sample.
    source: &'static [u8],
    at: usize,
    /// Half buffers left in the run (0: the stream is over, the handler only serves
    /// [`ESTIMATE`]).
    left: u32,
    /// The sequence number of the last reading applied ([`READINGS`]).
    applied: u32,
    /// Whether the estimator rejected a reading.
    rejected: bool,
    /// SysTick ticks spent inside `process`.
    process_ticks: u64,
    /// SysTick ticks of the last `estimate`.
    estimate_ticks: u32,
}

/// The DMA state: like [`EST`], the SysTick handler's while streaming.
static DMA: Owned<Dma> = Owned::new(Dma {
    halves: [[0; HALF]; 2],
    next: 0,
    source: &[],
    at: 0,
    left: 0,
    applied: 0,
    rejected: false,
    process_ticks: 0,
    estimate_ticks: 0,
});

/// The recording the "DMA" reads in `scenario`: 16-bit ADC codes, little-endian, in flash
/// (rendered by `build.rs`).
fn signal(scenario: Scenario) -> &'static [u8] {
    match scenario {
        Scenario::Nu1007 => include_bytes!(concat!(env!("OUT_DIR"), "/signal-NU1007.i16")),
        Scenario::Ball6205 => include_bytes!(concat!(env!("OUT_DIR"), "/signal-6205.i16")),
    }
}

/// Fill `half` from `source` at sample `*at` (zeros past its end), advancing `*at`.
fn dma_fill(half: &mut [i16], source: &[u8], at: &mut usize) {
    for x in half.iter_mut() {
        let bytes = source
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

/// SysTick ticks from `before` to `after`: the counter runs down from `HALF_TICKS − 1` and
/// reloads after 0 (it may still read 0 on entry), so the difference modulo the period.
fn ticks(before: u32, after: u32) -> u32 {
    (before + HALF_TICKS - after) % HALF_TICKS
}

#[entry]
fn main() -> ! {
    let code = match run() {
        Ok(()) => debug::EXIT_SUCCESS,
        Err(what) => {
            print_error(what);
            debug::EXIT_FAILURE
        }
    };
    debug::exit(code);
    loop {
        cortex_m::asm::wfi();
    }
}

/// One mode's figures (`check.sh` reads them).
struct Figures {
    samples: u64,
    process_instr: u64,
    estimate_instr: u64,
    new_instr: u64,
    table_instr: u64,
    process_stack: usize,
    estimate_stack: usize,
    new_stack: usize,
    table_stack: usize,
}

/// Everything, in order; an error says which step failed. Printing is done in functions of
/// its own ([`calibrate`], [`report`]), so that its buffers are not in this frame while the
/// estimator is built below it.
#[inline(never)]
fn run() -> Result<(), &'static str> {
    let mut cp = cortex_m::Peripherals::take().ok_or("peripherals taken")?;
    let syst = &mut cp.SYST;
    calibrate(syst);

    // The lowest address the stack reached (the peak, from the top of RAM), since reset.
    let mut lowest = stack::top();
    for scenario in Scenario::ALL {
        run_scenario(syst, scenario, &mut lowest)?;
    }
    lowest = lowest.min(stack::deepest());
    print_peak(stack::top() - lowest);
    Ok(())
}

/// One scenario: its table parsed, then both modes' runs, each reported. Inlined into
/// [`run`], so that every phase's stack is measured from `run`'s frame.
#[inline(always)]
fn run_scenario(
    syst: &mut SYST,
    scenario: Scenario,
    lowest: &mut usize,
) -> Result<(), &'static str> {
    let sp = phase(lowest);
    let (table, table_instr) = instr::measure(syst, || scenario::table(scenario));
    let table = table.map_err(|_| "the table does not parse")?;
    let table_stack = depth(sp, lowest);

    for mode in [Mode::Fixed, Mode::Auto] {
        // Construction, in place, with the interrupt off.
        let sp = phase(lowest);
        let (built, new_instr) = instr::measure(syst, || build(scenario, mode, table));
        built?;
        let new_stack = depth(sp, lowest);

        // The stream: SysTick interrupts every half buffer until the source is done.
        let sp = phase(lowest);
        let samples = stream(syst, scenario)?;
        let process_stack = depth(sp, lowest);

        // The estimate, asked for after the stream: the handler's next tick computes it
        // and processes nothing.
        let sp = phase(lowest);
        await_estimate();
        let estimate_stack = depth(sp, lowest);
        syst.disable_interrupt();

        let (process_ticks, estimate_ticks, rejected) = DMA
            .with(|d| (d.process_ticks, d.estimate_ticks, d.rejected))
            .ok_or("buffer busy")?;
        if rejected {
            return Err("a sensor update was rejected");
        }
        report(
            scenario,
            mode,
            &Figures {
                samples,
                process_instr: process_ticks * instr::PER_TICK,
                estimate_instr: u64::from(estimate_ticks) * instr::PER_TICK,
                new_instr,
                table_instr,
                process_stack,
                estimate_stack,
                new_stack,
                table_stack,
            },
        )?;
    }
    Ok(())
}

/// Start a measured phase: fold what the stack reached since the last phase (printing
/// included) into `lowest`, repaint, and return the stack pointer the phase's depth is
/// measured from.
#[inline(always)]
fn phase(lowest: &mut usize) -> usize {
    *lowest = (*lowest).min(stack::deepest());
    stack::repaint();
    stack::pointer()
}

/// Stack used below `sp` since the last repaint; records the deepest point in `lowest`.
fn depth(sp: usize, lowest: &mut usize) -> usize {
    let deepest = stack::deepest();
    *lowest = (*lowest).min(deepest);
    sp - deepest
}

/// The instruction counter's calibration: 2·100 000 known instructions.
#[inline(never)]
fn calibrate(syst: &mut SYST) {
    let ((), spin) = instr::measure(syst, || instr::spin(100_000));
    hprintln!("calibration: spin 200000 instructions counted as {}", spin);
}

/// Configure the estimator in [`EST`] for `scenario` in `mode`, in place (the interrupt is
/// off).
#[inline(never)]
fn build(
    scenario: Scenario,
    mode: Mode,
    table: estimator_core::Table<'static>,
) -> Result<(), &'static str> {
    EST.with(|est| est.configure(mode.config(scenario), table))
        .ok_or("estimator busy")?
        .map_err(|_| "the configuration is rejected")
}

/// Stream the whole of `scenario`'s [`signal`] through the interrupt, publishing its sensor
/// readings once a second; returns the samples processed. SysTick keeps interrupting
/// afterwards, processing nothing, until thread mode disables it. Inlined, so that the
/// interrupt's frames start right below [`run`]'s.
#[inline(always)]
fn stream(syst: &mut SYST, scenario: Scenario) -> Result<u64, &'static str> {
    let halves = (scenario::LEN / HALF) as u32;
    DMA.with(|dma| {
        let source = signal(scenario);
        let mut at = 0;
        for half in dma.halves.iter_mut() {
            dma_fill(half, source, &mut at);
        }
        dma.source = source;
        dma.next = 0;
        dma.at = at;
        dma.left = halves;
        dma.applied = READINGS.seq();
        dma.rejected = false;
        dma.process_ticks = 0;
    })
    .ok_or("buffer busy")?;
    HALVES_DONE.store(0, Ordering::SeqCst);

    syst.disable_counter();
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(HALF_TICKS - 1);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();

    let mut published = 0;
    loop {
        let done = HALVES_DONE.load(Ordering::SeqCst);
        if done >= halves {
            break;
        }
        // The tachometer and the load cell, once a second; the handler applies the reading
        // before its next half.
        if scenario::update_due(done, published, halves) {
            published += 1;
            let (speed_hz, load_n) = scenario::sensors(scenario, published);
            READINGS.publish(speed_hz, load_n);
        }
        cortex_m::asm::wfi();
    }
    Ok(u64::from(halves) * HALF as u64)
}

/// Ask the handler for the estimate and sleep until it is in the slot.
#[inline(never)]
fn await_estimate() {
    ESTIMATE.request();
    while !ESTIMATE.ready() {
        cortex_m::asm::wfi();
    }
}

/// The half-transfer interrupt: apply the latest sensor readings, process the completed
/// half, let the "DMA" refill it, and compute the estimate if thread mode asked for it.
/// The estimator and the buffers are the handler's while streaming: thread mode holds them
/// only with this interrupt off, and a tick that found one held would do nothing. Each step
/// is a function of its own, so that their frames do not stack up below one another.
#[exception]
fn SysTick() {
    let _ = EST.with(|est| {
        DMA.with(|dma| {
            if dma.left > 0 {
                dma.left -= 1;
                if let Some((seq, speed_hz, load_n)) = READINGS.since(dma.applied) {
                    dma.applied = seq;
                    dma.rejected |= !apply(est, speed_hz, load_n);
                }
                process_half(est, dma);
            }
            serve_estimate(est, &mut dma.estimate_ticks);
        })
    });
}

/// Convert and process the completed half, counting the ticks inside `process`, and let the
/// "DMA" refill it.
#[inline(never)]
fn process_half(est: &mut FirmwareEstimator, dma: &mut Dma) {
    let Dma {
        halves,
        next,
        source,
        at,
        process_ticks,
        ..
    } = dma;
    let Some(half) = halves.get_mut(*next & 1) else {
        return;
    };
    scenario::feed(est, half, |est, samples| {
        let before = SYST::get_current();
        compiler_fence(Ordering::SeqCst);
        est.process(samples);
        compiler_fence(Ordering::SeqCst);
        let after = SYST::get_current();
        *process_ticks += u64::from(ticks(before, after));
    });
    dma_fill(half, source, at);
    *next = next.wrapping_add(1);
    HALVES_DONE.fetch_add(1, Ordering::SeqCst);
}

/// Apply a sensor reading (speed, then load); whether the estimator accepted both. Not
/// inlined, so that its frame is not part of the one `process` runs below.
#[inline(never)]
#[optimize(size)]
fn apply(est: &mut FirmwareEstimator, speed_hz: f32, load_n: f32) -> bool {
    scenario::apply(est, speed_hz, load_n).is_ok()
}

/// Compute the estimate into [`ESTIMATE`] if thread mode asked for it, counting its SysTick
/// ticks in `ticks_out`. Not inlined, so that the estimate is not in the frame `process` runs
/// below.
#[inline(never)]
fn serve_estimate(est: &FirmwareEstimator, ticks_out: &mut u32) {
    ESTIMATE.serve(|| {
        let before = SYST::get_current();
        compiler_fence(Ordering::SeqCst);
        let estimate = core::hint::black_box(est.estimate());
        compiler_fence(Ordering::SeqCst);
        *ticks_out = ticks(before, SYST::get_current());
        estimate
    });
}

/// Copy the estimate out of its slot and print it, then the scenario's and mode's figures.
#[inline(never)]
fn report(scenario: Scenario, mode: Mode, f: &Figures) -> Result<(), &'static str> {
    let estimate = ESTIMATE.take().ok_or("no estimate")?;
    // Formatted first, then written over semihosting in one piece.
    let mut line = heapless::String::<256>::new();
    let _ = write!(line, "{}", scenario::Bits(scenario, mode, &estimate));
    hprintln!("{}", line.as_str());
    hprintln!(
        "figures {} {}: samples={} process_instr={} estimate_instr={} new_instr={} table_instr={} \
         process_stack={} estimate_stack={} new_stack={} table_stack={}",
        scenario.name(),
        mode.name(),
        f.samples,
        f.process_instr,
        f.estimate_instr,
        f.new_instr,
        f.table_instr,
        f.process_stack,
        f.estimate_stack,
        f.new_stack,
        f.table_stack
    );
    Ok(())
}

#[inline(never)]
fn print_peak(peak_stack: usize) {
    hprintln!("figures peak: peak_stack={}", peak_stack);
}

#[inline(never)]
fn print_error(what: &str) {
    hprintln!("error: {}", what);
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
