//! The streaming spall-size estimator: samples in, [`Estimate`] out.
//!
//! Per sample (after band selection), a chunk of [`CHUNK`] samples at a time: input checks
//! and counters, 4-section Butterworth band-pass, into a ring of the band-passed signal
//! ([`crate::capture::SignalRing`]). Every `D`-th sample ([`ENVELOPE_OVERSAMPLING`]): one
//! value of the 63-tap Hilbert envelope for (a) the adaptive-threshold pulse trigger and
//! (b) the box-car decimated envelope spectrum (Goertzel) of the fault-kind decision (and,
//! with [`Config::speed_span`], once, the speed search of [`crate::speed`]). Per captured
//! pulse: the full-rate envelope of the capture (up to `PULSE` samples, anchored on the
//! impact and reaching [`Estimator::max_interval_s`] + [`CAPTURE_MARGIN_S`] before it), the
//! impact-aligned template and the entry it shows ([`crate::template`]), this pulse's
//! dual-impulse timing (docs/model.md §6) and the robust interval history. Per
//! [`Estimator::estimate`] call: median/MAD and the table inversion (§7). Cost and RAM:
//! `docs/cost.md`; `size_of` 10.5 KiB at default capacities, 16.1 KiB with `PULSE` 1024, 14.5 KiB with a timing band apart (`TIMING` 512).
//!
//! * **Band** ([`BandSelect::Auto`]): for the first `learning_s` a 5-band kurtogram
//!   ([`crate::kurtosis::BandBank`]) over `[1 kHz, 0.45·fs]` picks the band; nothing else
//!   runs then (cost ≈ 400 instructions/sample during learning only). A window that ends
//!   without a usable band (a silent start) is learnt again.
//! * **Intervals** are stored speed-normalised (`T·f_shaft`, constant in speed by docs/model.md
//!   §7.2) so the history survives [`Estimator::set_speed_hz`]; they are converted back at
//!   the current speed.
//! * **Outer faults** use every pulse. **Inner faults** use, per shaft revolution, only the
//!   strongest pulse (largest envelope peak): the fault passes the load zone once per
//!   revolution and the table is tabulated there (`FaultKind::Inner` doc). Revolutions are
//!   counted from the shaft phase at capture completion (a constant latency, so the grouping
//!   is only shifted).
//! * **Spread**: `interval_spread_s = 1.4826·MAD` of the kept intervals (per-pulse σ). A
//!   fault crossed at constant speed gives nearly the same interval every pass (speed and
//!   load-zone variation of a few per cent, plus the envelope's timing jitter), so a
//!   spread above [`Config::max_interval_cv`] (15 %) of the median means the pairs are not
//!   all dual impulses: [`Status::Inconsistent`], no size (real rigs: CWRU 48 kHz outer
//!   faults pair ringing peaks at 8–58 samples, 1.4826·MAD ≈ 22–90 % of the median).
//! * **Bounds** `size_low_m`/`size_high_m`: the extreme sizes over the corners of
//!   `median ± u` (`u` = 95 % interval of the median + [`Config::timing_tolerance_s`]),
//!   `load ± load_tolerance` (or over [`Config::load_range_n`] and the table's load nodes
//!   inside it) and `speed ± speed_tolerance`: an honest range for a reading whose inputs
//!   are uncertain, not only the scatter of the pulses.
//! * **Step 4** of the paper is available for comparison: [`Estimator::step4_size_m`].
//! * **Pair admission**: the template must show an entry before the impact (else
//!   [`Status::Unpaired`], or [`Status::Ambiguous`] for two candidates); this pulse's entry,
//!   near the template's, must stand above the noise floor (`level + 3·spread`) and the
//!   envelope must dip between it and the impact
//!   ([`crate::impulse::TimingConfig::max_valley`]); otherwise the capture is counted as
//!   unpaired. Why: `docs/design.md`, "Dual-impulse timing on real rigs".
//! * **Limit** (model recordings, `tests/tests/estimator_e2e.rs`): to 0 dB in-band SNR
//!   (mean-square power in the demodulation band) the size error stays within a few per cent;
//!   at −6 dB some cases stay `Measuring` but some report wrong sizes (±10–30 %, bounds
//!   missing the true size), mostly inner faults.
//!
//! ## State and its horizons
//!
//! What each piece of state remembers and when it forgets (mirrored in `docs/design.md`,
//! "State and its horizons"):
//!
//! | state | holds | forgets |
//! |---|---|---|
//! | band | the demodulation band | nothing until [`Estimator::configure`] (a learning window without a usable band is learnt again) |
//! | trigger noise floor ([`Trigger`]) | lower quartile of the detection envelope | multiplicatively, time constant `adapt_s` 0.5 s: a ×0.01 step in ≈ 0.8 s, ×100 in ≈ 2.3 s, a 1 ms knock at once |
//! | trigger floor ([`IMPACT_FLOOR`]) | running mean of the accepted impacts' peaks (≈ 8 captures) | halves every [`FLOOR_HALVING_REVS`] revolutions without an accepted capture |
//! | template, entry | impact-aligned average of about the last [`crate::template::HORIZON`] (256) captures | each capture's weight decays by 1/256 with every later one; all when the capture's shape changes (a speed change outside [`KEEP_SHAPE`], ≈ −5 %…+10 %, the band, `configure`), on a load change beyond [`Config::load_tolerance`], and with the interval histories on a run of captures without an entry near the found one too long to be chance at the stream's miss rate ([`crate::template::ImpactTemplate::missed`]: a fault change) |
//! | long capture ([`crate::long_capture`]) | where the full-rate capture cannot hold the table's longest interval: the last `PULSE` cells of the band-passed signal's peak magnitude over `cell` samples | all when the cell changes (a speed change beyond the hysteresis: the cell in use kept while it holds the interval and is at most a quarter larger than the smallest; the full rate again with 10 % to spare) and at `configure`; the template restarts with it |
//! | interval histories | the last `HIST` intervals, `T·f_shaft` | the oldest with each new one; those away from a moved template entry; all when the template restarts on a run of misses; all on a load change beyond [`Config::load_tolerance`] ([`Estimator::set_load_n`]) |
//! | revolution's strongest pulse | one candidate inner interval | each revolution; on a load change |
//! | envelope spectrum | Goertzel powers over blocks of `≈ 4/f_shaft`, the envelope capped at [`SPECTRUM_CAP`] typical impacts | each block's weight decays by `1/`[`crate::fault_kind::HORIZON_BLOCKS`] per block, a block louder than [`crate::fault_kind::BLOCK_WEIGHT_CAP`]× the recent ones is scaled down to that; a speed change beyond [`crate::fault_kind::RETUNE_DRIFT_BINS`] retunes at the block's end, clearing the evidence only beyond [`crate::fault_kind::RETUNE_CLEAR_BINS`] from the last tuning and beyond 2 × [`Config::speed_tolerance`] from the speed it was gathered at (a tachometer's jitter keeps it) |
//! | input checks | non-finite and clipped samples in two buckets of [`HEALTH_WINDOW_S`] | the older bucket every 0.5 s: the checks read the last 0.5–1 s |
//! | flat run ([`InputProblem::Silent`]) | samples since the value last changed | at any change |
//! | [`Counters`] | lifetime totals | nothing until `configure` |
//!
//! **Freshness.** [`Estimate::evidence_age_s`] is the time since the last capture that gave
//! the history an interval; `ok` needs it below [`Config::max_evidence_age_periods`]
//! periods of BPFO at the current speed (default 32), else the status is [`Status::Stale`]
//! with the last size kept as information.

use crate::biquad::{butterworth_bandpass4, Cascade};
use crate::capture::{SignalRing, TimingRing};
use crate::envelope::HilbertTaps;
use crate::fault_kind::{FaultAnalyzer, Verdict};
use crate::impulse::{min_over, refine_log_parabolic, rise, Locate, TimingConfig, Trigger};
use crate::kinematics::Frequencies;
use crate::kurtosis::{bank_band_hz, BandBank, Selection};
use crate::long_capture::LongCapture;
use crate::speed::{FaultRatios, SpeedConfig, SpeedFix, SpeedSearch, SpeedSource};
use crate::stats::{History, MAD_TO_SIGMA};
use crate::table::{FaultKind, LookupError, Table};
use crate::template::{entry_near, Entry, EntrySearch, ImpactTemplate};

mod assess;
mod band;
mod config;
mod output;
mod pulse;
mod retune;
mod sizing;
mod state;
mod stream;
mod tuning;
mod validate;

/// Re-exported from [`crate::kinematics`], where the speed search reads it too.
pub use crate::kinematics::SPEED_RANGE_HZ;
use retune::{detection_trigger, retune_speed};
pub use sizing::{early_entry_bias_s, resolution_s, timing_bias_s};
use state::{health_span, Health, Pending, RunningMean, Work};
pub use tuning::*;
use validate::{check_load, check_speed, check_tuning};

pub use config::{
    BandSelect, Config, ConfigError, FaultSelect, TimingBand, DEFAULT_MAX_EVIDENCE_AGE_PERIODS,
    DEFAULT_MAX_INTERVAL_CV, DEFAULT_SILENT_S, DEFAULT_TIMING_TOLERANCE_S, INPUT_PROBLEM_FRACTION,
    MAX_DECIMATION,
};
pub use output::{step4_size_m, Counters, Estimate, InputProblem, Status};

/// Streaming estimator with pulse capture length `PULSE`, interval history `HIST`,
/// `TEMPLATE` cells of the impact-aligned template and `TIMING` samples of raw signal per
/// half of the timing band's ring ([`crate::capture::TimingRing`]; 0, the default: no
/// timing band apart from the demodulation band, [`Config::timing_band`] is then
/// [`TimingBand::Detection`]; a timing band needs `TIMING ≥ PULSE`, and a
/// [`TimingBand::Fixed`] one with less is [`ConfigError::BadCapacity`]).
#[derive(Debug, Clone)]
pub struct Estimator<
    'a,
    const PULSE: usize = DEFAULT_PULSE,
    const HIST: usize = DEFAULT_HIST,
    const TEMPLATE: usize = DEFAULT_TEMPLATE,
    const TIMING: usize = 0,
> {
    cfg: Config,
    table: Table<'a>,
    bank: Option<BandBank<BANK_BANDS>>,
    band_hz: Option<(f32, f32)>,
    bandpass: Cascade<4>,
    hilbert: HilbertTaps<HILBERT_TAPS>,
    /// Band-passed signal history (finite samples of the main path).
    ring: SignalRing<PULSE>,
    /// The band the captures are timed in where it is not the demodulation band, and the
    /// raw samples it band-passes per capture ([`crate::capture::TimingRing`]).
    timing_band_hz: Option<(f32, f32)>,
    raw: TimingRing<TIMING>,
    /// An automatic timing band was dropped ([`Estimator::drop_timing_band`]): the captures
    /// are timed in the demodulation band until the estimator is configured again.
    timing_dropped: bool,
    /// Envelope detection runs on every `decimation`-th sample; `dec_left` samples remain
    /// until the next one.
    decimation: u32,
    dec_left: u32,
    trigger: Trigger,
    /// A triggered capture waiting for its last sample.
    pending: Option<Pending>,
    /// The speed search while it runs, then the full-rate envelope of the last capture (its
    /// first `capture_len` samples): the two share their memory.
    work: Work<PULSE>,
    capture_len: usize,
    /// Impact-aligned average of the captures (reset when the speed changes) and what it
    /// says about the entry; `hist_gap` is the template gap the interval history was
    /// timed against (samples); `entry_searched_at` the sample count at the template's last
    /// search once settled ([`ENTRY_EVERY_S`]).
    template: ImpactTemplate<TEMPLATE>,
    entry: Entry,
    hist_gap: f32,
    entry_searched_at: u64,
    /// Running mean of the accepted impacts' envelope peaks (see [`IMPACT_FLOOR`]), and the
    /// revolution it was last updated or halved at ([`FLOOR_HALVING_REVS`]).
    impact_level: f32,
    /// Running mean of the impact's rise time less the entry's, samples, over about as many
    /// captures as the history holds ([`Locate::PeakLessRise`]: subtracted from the median).
    rise_offset: RunningMean,
    floor_rev: u32,
    /// The last sample (signal-history index) of the last capture that gave the history an
    /// interval (the evidence's age).
    timed_at: Option<u64>,
    /// The load the interval history was measured at, N (see [`Estimator::set_load_n`]).
    hist_load_n: f32,
    /// Non-finite and clipped samples of the current and of the previous input-check
    /// bucket ([`HEALTH_WINDOW_S`]), and the samples left in the current one.
    health_now: Health,
    health_prev: Health,
    health_left: u32,
    /// The speed search's result ([`Config::speed_span`]).
    speed_fix: Option<SpeedFix>,
    /// Samples the pulse trigger was armed for (band chosen, speed search done).
    armed_samples: u64,
    /// Capture reach before and after its anchor (the impact), samples, and the longest
    /// gap the capture holds before the anchor, s (see `update_max_gap`).
    capture_pre: usize,
    capture_post: usize,
    capture_room_s: f32,
    /// No capture holds the table's longest interval at this speed, not even a long one
    /// with cells of [`LONG_CAPTURE`] samples ([`Status::CaptureTooShort`]).
    capture_short: bool,
    /// Off where `PULSE` full-rate samples hold the table's longest interval at this speed;
    /// else the capture is in cells of several samples, in the capture memory
    /// ([`crate::long_capture`], [`LONG_CAPTURE`]).
    long: LongCapture,
    timing: TimingConfig,
    spectrum: FaultAnalyzer,
    outer: History<HIST>,
    inner: History<HIST>,
    /// Shaft phase in revolutions, `[0, 1)`, and revolution counter.
    phase: f32,
    revolution: u32,
    /// Strongest pulse of the current revolution: (revolution, peak, normalised interval).
    rev_best: Option<(u32, f32, f32)>,
    counters: Counters,
    /// Bits of the previous finite sample (for `flat_samples`).
    last_bits: u32,
}

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize, const TIMING: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE, TIMING>
{
    /// Build an estimator for `table`, checking first that the table was built for the
    /// bearing `name` with model definition hash `definition_hash`
    /// ([`ConfigError::WrongBearing`] otherwise).
    pub fn for_bearing(
        cfg: Config,
        table: Table<'a>,
        name: &str,
        definition_hash: u64,
    ) -> Result<Self, ConfigError> {
        table
            .check_bearing(name, definition_hash)
            .map_err(|_| ConfigError::WrongBearing)?;
        Self::new(cfg, table)
    }

    /// An estimator with no table and no configuration: it ignores samples and estimates
    /// `Measuring` until [`Estimator::configure`] sets it up. A `const`, so firmware can
    /// place the estimator in a `static` and configure it there, in place: no stack frame
    /// the size of the estimator (10.7 KB at the default capacities) is ever needed.
    ///
    /// ```
    /// use estimator_core::estimator::{Config, Estimator};
    /// use estimator_core::Table;
    ///
    /// static TABLE: &[u8] = include_bytes!("../../../tables/NU1007.tbl");
    /// // In firmware: `static EST: Mutex<RefCell<Estimator<'static>>> = ...(Estimator::EMPTY)`.
    /// let mut est: Estimator<'static> = Estimator::EMPTY;
    /// est.configure(Config::new(20_000.0, 4.0, 1000.0), Table::from_bytes(TABLE).unwrap())
    ///     .unwrap();
    /// assert!(est.is_configured());
    /// ```
    pub const EMPTY: Self = Self {
        cfg: Config::new(0.0, 0.0, 0.0),
        table: Table::EMPTY,
        bank: None,
        band_hz: None,
        bandpass: Cascade::IDENTITY,
        hilbert: HilbertTaps::ZERO,
        ring: SignalRing::new(),
        timing_band_hz: None,
        raw: TimingRing::new(),
        timing_dropped: false,
        decimation: 1,
        dec_left: 0,
        trigger: Trigger::IDLE,
        pending: None,
        work: Work::Capture([0.0; PULSE]),
        capture_len: 0,
        template: ImpactTemplate::new(),
        entry: Entry::NotReady,
        hist_gap: 0.0,
        entry_searched_at: 0,
        impact_level: 0.0,
        rise_offset: RunningMean::EMPTY,
        floor_rev: 0,
        timed_at: None,
        hist_load_n: 0.0,
        health_now: Health::ZERO,
        health_prev: Health::ZERO,
        health_left: 0,
        speed_fix: None,
        armed_samples: 0,
        capture_pre: PULSE / 2,
        capture_post: PULSE / 4,
        capture_room_s: 0.0,
        capture_short: false,
        long: LongCapture::OFF,
        timing: TimingConfig::new(0.0),
        spectrum: FaultAnalyzer::IDLE,
        outer: History::new(),
        inner: History::new(),
        phase: 0.0,
        revolution: 0,
        rev_best: None,
        counters: Counters::ZERO,
        last_bits: f32::NAN.to_bits(),
    };

    /// Build an estimator for `table` ([`Estimator::EMPTY`], then
    /// [`Estimator::configure`]).
    pub fn new(cfg: Config, table: Table<'a>) -> Result<Self, ConfigError> {
        let mut est = Self::EMPTY;
        est.configure(cfg, table)?;
        Ok(est)
    }

    /// Whether [`Estimator::configure`] has succeeded (always, for one from
    /// [`Estimator::new`]).
    pub fn is_configured(&self) -> bool {
        self.cfg.fs_hz > 0.0
    }

    /// Set the estimator up for `cfg` and `table`, in place: everything is checked first,
    /// then every part is reset (the state starts over as in a new estimator). On error the
    /// estimator is left as it was.
    pub fn configure(&mut self, cfg: Config, table: Table<'a>) -> Result<(), ConfigError> {
        if PULSE < 64 || HIST < 4 || TEMPLATE < 16 {
            return Err(ConfigError::BadCapacity);
        }
        let fs = cfg.fs_hz;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(ConfigError::BadSampleRate);
        }
        check_speed(cfg.shaft_hz)?;
        check_load(cfg.load_n)?;
        if let Some((lo, hi)) = cfg.load_range_n {
            check_load(lo)?;
            check_load(hi)?;
            if lo > hi {
                return Err(ConfigError::BadLoad);
            }
        }
        check_tuning(&cfg, HIST)?;
        for (sel, kind) in [
            (FaultSelect::Outer, FaultKind::Outer),
            (FaultSelect::Inner, FaultKind::Inner),
        ] {
            if cfg.fault == sel && !table.has_kind(kind) {
                return Err(ConfigError::KindNotInTable(kind));
            }
        }
        let timing = match cfg.timing_band {
            // A fixed timing band that the raw ring cannot serve is refused, not ignored.
            TimingBand::Fixed { .. } if TIMING < PULSE => return Err(ConfigError::BadCapacity),
            TimingBand::Fixed { low_hz, high_hz } => Some((
                (low_hz, high_hz),
                butterworth_bandpass4(fs, low_hz, high_hz).map_err(ConfigError::BadBand)?,
            )),
            TimingBand::Auto | TimingBand::Detection => None,
        };
        let (bank, band_hz, bandpass) = match cfg.band {
            BandSelect::Fixed { low_hz, high_hz } => {
                let c = butterworth_bandpass4(fs, low_hz, high_hz).map_err(ConfigError::BadBand)?;
                (None, Some((low_hz, high_hz)), Cascade::new(c))
            }
            BandSelect::Auto => {
                if 0.45 * fs <= 2.0 * BANK_LOW_HZ {
                    return Err(ConfigError::SampleRateTooLow);
                }
                let n = (cfg.learning_s * fs).clamp(1.0, u32::MAX as f32) as u32;
                (
                    Some((BANK_LOW_HZ, 0.45 * fs, n)),
                    None,
                    Cascade::new([crate::biquad::Coeffs::IDENTITY; 4]),
                )
            }
        };
        let freqs = table.geometry().frequencies(f64::from(cfg.shaft_hz));
        // Validated at the full rate; rebuilt at the detection rate once the band is known.
        let spectrum = FaultAnalyzer::plan(fs, &freqs)?;
        let trigger = detection_trigger(&cfg, fs, &freqs)?;
        let hilbert = HilbertTaps::new().map_err(ConfigError::Envelope)?;
        // The bank first, in place: the one step that can still fail leaves the rest as it was.
        match bank {
            Some((low_hz, high_hz, n)) => self.configure_bank(fs, low_hz, high_hz, n)?,
            None => self.bank = None,
        }
        // Field by field, not `*self = Self::EMPTY`: a whole-estimator temporary is the stack
        // frame building in place avoids (`EMPTY` lists the same start values).
        self.cfg = cfg;
        self.table = table;
        self.band_hz = band_hz;
        self.bandpass = bandpass;
        self.hilbert = hilbert;
        self.ring.clear();
        self.timing_band_hz = timing.map(|(b, _)| b);
        self.raw.reset(timing.map(|(_, c)| c));
        self.timing_dropped = false;
        self.decimation = 1;
        self.dec_left = 0;
        self.trigger = trigger;
        self.pending = None;
        self.work.clear_capture();
        self.capture_len = 0;
        self.template.clear();
        self.entry = Entry::NotReady;
        self.hist_gap = 0.0;
        self.entry_searched_at = 0;
        self.impact_level = 0.0;
        self.rise_offset = RunningMean::EMPTY;
        self.floor_rev = 0;
        self.timed_at = None;
        self.hist_load_n = cfg.load_n;
        self.health_now = Health::ZERO;
        self.health_prev = Health::ZERO;
        self.health_left = health_span(fs);
        self.speed_fix = None;
        self.armed_samples = 0;
        self.capture_pre = PULSE / 2;
        self.capture_post = PULSE / 4;
        self.capture_room_s = 0.0;
        self.capture_short = false;
        self.set_cell(1);
        self.timing = TimingConfig::new(fs);
        self.spectrum.configure(&spectrum, cfg.snr_threshold_db);
        self.outer.clear();
        self.inner.clear();
        self.phase = 0.0;
        self.revolution = 0;
        self.rev_best = None;
        self.counters = Counters::ZERO;
        self.last_bits = f32::NAN.to_bits();
        if let Some((low_hz, high_hz)) = band_hz {
            self.set_detection_rate(low_hz, high_hz);
        }
        self.timing.min_gap_s = cfg.min_gap_s;
        self.timing.locate = cfg.locate;
        self.update_max_gap();
        Ok(())
    }

    /// Set the band bank up in place for learning over `[low_hz, high_hz]` for `n` samples
    /// (on error the estimator is left as it was).
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    fn configure_bank(
        &mut self,
        fs: f32,
        low_hz: f32,
        high_hz: f32,
        n: u32,
    ) -> Result<(), ConfigError> {
        let had_bank = self.bank.is_some();
        let bank = self.bank.get_or_insert(BandBank::IDLE);
        let configured = bank.configure(fs, low_hz, high_hz, n);
        if configured.is_err() && !had_bank {
            self.bank = None;
        }
        configured.map_err(ConfigError::BandBank)
    }

    /// Largest admissible gap: the largest tabulated size crossed at the surface speed
    /// (`T ≤ L/v`), +10 %, limited to what the capture holds before its impact; and the
    /// capture's shape. A capture is anchored on the **impact** (the largest envelope
    /// value within `max_gap` after the trigger: the trigger may fire on either event) and
    /// reaches `max_gap + margin` before it and `margin` after it, so the entry, which comes
    /// *before* the impact, is inside it even when it is too weak to trigger. The margin
    /// ([`CAPTURE_MARGIN_S`], plus the detection decimation for the anchor's uncertainty)
    /// holds the rise to the envelope peak and the Hilbert skirt.
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    fn update_max_gap(&mut self) {
        // A shape of another cell than the one in use is never kept (`capture_cell_and_shape`).
        let (cell, shape) = sizing::capture_cell_and_shape(
            &self.table,
            self.cfg.fs_hz,
            self.cfg.shaft_hz,
            self.decimation,
            PULSE,
            (self.capture_pre, self.capture_post),
            !self.template.is_empty(),
            self.long.cell(),
        );
        if cell != self.long.cell() {
            self.set_cell(cell);
        }
        self.capture_room_s = shape.room_s;
        self.capture_short = shape.need_s > shape.room_s;
        self.timing.max_gap_s = shape.max_gap_s;
        if !shape.kept {
            self.capture_pre = shape.pre;
            self.capture_post = shape.post;
            // The impact lies within the anchor's uncertainty (±d) of `pre`.
            self.template.reset(shape.template_len);
            self.entry = Entry::NotReady;
        }
    }

    /// Capture in cells of `cell` samples from the next sample on (1: at the full rate).
    /// What a capture held is forgotten: the cells, a pending capture (counted as a pulse
    /// without an interval) and the rise offset (in capture samples).
    #[cold]
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    fn set_cell(&mut self, cell: u32) {
        // The memory needs no clearing: a long capture reads only cells written since its
        // start, a full-rate one writes every sample it reads.
        self.long.start(cell, self.ring.count());
        if self.pending.take().is_some() {
            self.counters.pulses = self.counters.pulses.saturating_add(1);
            self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
        }
        self.rise_offset = RunningMean::EMPTY;
    }

    /// The band the captures are timed in, Hz: the timing band ([`Config::timing_band`])
    /// for a full-rate capture, the demodulation band for a long one (its cells are the
    /// demodulation band's peaks) or where there is no timing band apart.
    pub fn timed_band_hz(&self) -> Option<(f32, f32)> {
        match self.timing_band_hz {
            Some(b) if !self.long.is_on() => Some(b),
            _ => self.band_hz,
        }
    }

    /// Signal samples per capture value: 1 for the full-rate capture, more for a long
    /// capture (the detection envelope's maxima over that many samples, [`LONG_CAPTURE`]).
    pub fn capture_cell_samples(&self) -> u32 {
        self.long.cell()
    }

    /// The rate of the captured envelope, Hz: the sample rate over
    /// [`Estimator::capture_cell_samples`].
    pub fn capture_rate_hz(&self) -> f32 {
        self.cfg.fs_hz / self.long.cell() as f32
    }

    /// Change the shaft speed, Hz: retunes the spectrum bins at the running block's end
    /// (their evidence is kept while the speed stays within twice [`Config::speed_tolerance`]
    /// of the one it was gathered at, the spread of a tachometer's readings of one speed, or
    /// the lines move by at most [`crate::fault_kind::RETUNE_CLEAR_BINS`]; it restarts
    /// beyond) and the refractory period; the interval history is kept (speed-normalised).
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub fn set_speed_hz(&mut self, shaft_hz: f32) -> Result<(), ConfigError> {
        let keep_rel = 2.0 * self.cfg.speed_tolerance;
        retune_speed(
            &self.table,
            &mut self.spectrum,
            &mut self.trigger,
            shaft_hz,
            keep_rel,
        )?;
        self.cfg.shaft_hz = shaft_hz;
        self.update_max_gap();
        Ok(())
    }

    /// Change the radial load, N. A change of more than [`Config::load_tolerance`] from the
    /// load the interval history was measured at segments the evidence: the intervals (and
    /// the revolution's strongest pulse) are dropped, since an interval means another size
    /// at another load, and the history starts over at the new load; so does the impact
    /// template, whose entry sits at the old load's interval before the impact (1200 → 300 N
    /// on NU1007 at 3 Hz: kept, it timed the old place, `ok` 14–19 % small for 30 s). The
    /// band is kept.
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    pub fn set_load_n(&mut self, load_n: f32) -> Result<(), ConfigError> {
        check_load(load_n)?;
        if (load_n - self.hist_load_n).abs() > self.cfg.load_tolerance * self.hist_load_n {
            self.segment_history(load_n);
        }
        self.cfg.load_n = load_n;
        Ok(())
    }

    /// A capture without an entry near the template's found one: after a run of them too
    /// long to be chance ([`ImpactTemplate::missed`]) the entry has moved (the fault
    /// changed), and the template and the intervals timed against it start over, as after
    /// a load change: an `ok` at the old size would otherwise outlive the fault.
    #[inline(never)]
    fn missed_entry(&mut self) {
        if matches!(self.entry, Entry::Found { .. }) && self.template.missed() {
            self.segment_history(self.cfg.load_n);
        }
    }

    /// Start the interval history over at load `load_n` (see [`Estimator::set_load_n`]).
    #[cold]
    #[inline(never)]
    fn segment_history(&mut self, load_n: f32) {
        self.outer.clear();
        self.inner.clear();
        self.rev_best = None;
        self.timed_at = None;
        self.hist_load_n = load_n;
        self.template.restart();
        self.entry = Entry::NotReady;
        self.hist_gap = 0.0;
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_longrun;
