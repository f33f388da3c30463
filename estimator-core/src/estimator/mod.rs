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
//! `docs/cost.md`; `size_of` 10.3 KiB at default capacities, 15.9 KiB with `PULSE` 1024.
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
use crate::capture::SignalRing;
use crate::envelope::HilbertTaps;
use crate::fault_kind::{FaultAnalyzer, Verdict};
use crate::impulse::{
    min_over, refine_log_parabolic, rise, DetectorConfig, Locate, TimingConfig, Trigger,
};
use crate::kinematics::Frequencies;
use crate::kurtosis::{BandBank, Selection};
use crate::long_capture::LongCapture;
use crate::speed::{FaultRatios, SpeedConfig, SpeedFix, SpeedSearch, SpeedSource};
use crate::stats::{History, MAD_TO_SIGMA};
use crate::table::{FaultKind, LookupError, Table};
use crate::template::{entry_near, Entry, EntrySearch, ImpactTemplate};

mod assess;
mod config;
mod output;
mod sizing;
mod stream;

pub use config::{
    BandSelect, Config, ConfigError, FaultSelect, DEFAULT_MAX_EVIDENCE_AGE_PERIODS,
    DEFAULT_MAX_INTERVAL_CV, DEFAULT_SILENT_S, DEFAULT_TIMING_TOLERANCE_S, INPUT_PROBLEM_FRACTION,
    MAX_DECIMATION,
};
pub use output::{step4_size_m, Counters, Estimate, InputProblem, Status};

/// Default pulse capture length, samples: at 20 kHz it holds intervals up to 19 ms (the
/// NU1007 table's largest size at its lowest speed) sample by sample, at 48 kHz up to
/// 7.96 ms; longer ones are captured in cells ([`LONG_CAPTURE`], [`Estimator::max_interval_s`]).
pub const DEFAULT_PULSE: usize = 512;
/// Default cells of the impact-aligned template ([`crate::template`]): a capture of up to
/// 256 samples before its impact is averaged sample by sample, a longer one in cells of
/// `⌈samples/256⌉` (1 KiB of RAM whatever `PULSE` is).
pub const DEFAULT_TEMPLATE: usize = 256;
/// Default interval history length.
pub const DEFAULT_HIST: usize = 64;
/// Hilbert FIR length.
pub const HILBERT_TAPS: usize = 63;
/// Samples filtered at a time (a stack buffer of this many `f32` in [`Estimator::process`];
/// fewer for a capture shorter than `CHUNK + HILBERT_TAPS − 2`, see [`crate::capture`]).
pub const CHUNK: usize = 32;
/// The envelope used for pulse detection and the envelope spectrum is evaluated every `D`
/// samples, `D = ⌊fs / (ENVELOPE_OVERSAMPLING · bandwidth)⌋` clamped to
/// `1..=`[`Config::max_decimation`]: the envelope of a band `B` wide varies on a time
/// scale of `1/B`, so sampling it at `2.5·B` still sees every pulse well above the trigger
/// threshold (on model recordings the pulse counts and sizes are the same as at the full
/// rate: `tests/tests/estimator_e2e.rs`, and `decimated_detection_matches_full_rate` in the
/// unit tests). Dual-impulse timing always uses the full-rate envelope of each captured
/// pulse.
pub const ENVELOPE_OVERSAMPLING: f32 = 2.5;
/// Margin of a pulse capture beyond [`Estimator::max_interval_s`] on either side of the
/// trigger, s: room for the rise to the envelope peak and the decay after it.
pub const CAPTURE_MARGIN_S: f32 = 1e-3;
/// Once the template holds `2·min_pulses` captures its entry is searched again every this
/// many captures only (`docs/cost.md`).
pub const ENTRY_EVERY: u32 = 8;
/// A capture is anchored on a later envelope maximum instead of the largest one when it is at
/// least this fraction of the largest and the envelope dips between them to half of it: the
/// impact (regaining contact at the exit edge) is the later event, and under heavy load the
/// entry can be the larger one.
pub const LATER_EVENT: f32 = 0.8;
/// Extra evidence a refined speed needs per span it moves away from the nominal speed, dB
/// (on top of the search's own threshold): at the edge of the span 4 dB more.
pub const FAR_FIX_DB: f32 = 4.0;
/// The pulse trigger ignores envelope values below this fraction of the running mean of the
/// accepted impacts' peaks: on a quiet channel events far weaker than the fault's impacts
/// would otherwise trigger captures that keep the trigger busy when the next fault pulse
/// comes (model recordings without noise: 150 of 227 captures were such events).
pub const IMPACT_FLOOR: f32 = 0.1;
/// The envelope spectrum reads the envelope capped at this many times the typical impact
/// (the running mean of the accepted impacts' peaks): a knock 200× the impacts counts as one
/// more pulse there (NU1007 at 3 Hz, 6 dB: uncapped, one 1 ms knock made the verdict
/// `no_fault_found` for 12 s).
pub const SPECTRUM_CAP: f32 = 4.0;
/// An entry whose prominence in the impact-aligned average is below this fraction of the
/// impact is weak ([`Status::WeakEntry`]).
pub const WEAK_ENTRY: f32 = 0.15;
/// A weak entry's pair is taken for a dual impulse only if its spacing, read as an arc
/// length `v·T`, is at least this fraction of the table's detection limit (the smallest
/// fault that unloads the element at this load and speed); below it a pit too small to
/// unload could make the pair ([`Status::WeakEntry`]).
///
/// Measured, not derived: on the five tables' model recordings, faults that do not unload
/// (or whose loss merges with the impact) pair the element's drop into the pit with its
/// exit at `v·T` = 0.32–0.55 of the limit with an entry of 2–15 % of the impact (read as
/// sizes 22–111 % too large); on the HIT-SM rig the 0.54 and 0.82 mm faults, sized within
/// 13 %, pair at 0.70–0.99 of the limit with entries of 3–13 %. The model's pit has sharp
/// edges; a real one is rounded, and its non-unloading crossing is the weaker for it.
pub const WEAK_ENTRY_ARC: f32 = 0.6;
/// The shortest dual-impulse interval the band in use resolves, in its inverse widths
/// `1/(high − low)` ([`Status::BelowResolution`]): two events closer than this merge into
/// one envelope bump, and the impact's own rise can pass for an entry. At least
/// [`MIN_RESOLVED_SAMPLES`] samples.
pub const RESOLUTION_PER_INVERSE_BAND: f32 = 1.5;
/// The shortest resolved interval in samples: one sample is 20 % of a five-sample interval.
pub const MIN_RESOLVED_SAMPLES: f32 = 5.0;
/// The entry is timed without bias only in a band whose lower edge completes at least this
/// many cycles while the element rolls compressed inside the spall, `t_off = L/v − T` (the
/// unloading before the loss and the reloading after the impact, docs/model.md §3.2), else
/// [`Status::BandLimited`]. Why: the loss of compression is the sharp end of a smooth
/// unloading that lasts part of `t_off`; a band whose lowest frequency is slower than that
/// sees the unloading as a whole and times the entry early. Model recordings of all five
/// tables in each of the bank's five bands, noise-free and at 20 dB, the entry timed at half
/// its rise: with `f_low·t_off ≥ 1.3` the interval is within 5 % in 189 of 238 cases, below
/// it in 34 of 119 (docs/design.md, "Timing in any band"). 2 would leave more of the
/// first group within 5 % but also makes the HIT-SM rig's correctly sized 0.54 mm fault at
/// 1200 rpm (1.39 cycles) `band_limited`.
pub const MIN_BAND_CYCLES: f32 = 1.3;
/// The systematic timing uncertainty of the entry in a band that resolves it
/// ([`timing_bias_s`]), in inverse band widths: 0.4/B is the 90th percentile of
/// the bias on model recordings where [`MIN_BAND_CYCLES`] holds; it widens the bounds.
pub const BIAS_PER_INVERSE_BAND: f32 = 0.5;
/// The trigger floor ([`IMPACT_FLOOR`] of the accepted impacts' running mean) halves every
/// this many shaft revolutions without an accepted capture: after a knock that inflated the
/// mean, or a gain drop that put every pulse under the floor, detection comes back by
/// itself. Two revolutions are ≥ 2·Z·0.4 fault periods of an outer fault and two load-zone
/// passages of an inner one, so a running fault never lets it decay; a ×0.01 gain drop
/// (floor 10× the new impacts) is undone in 4 halvings, 8 revolutions (2.7 s at 3 Hz).
pub const FLOOR_HALVING_REVS: u32 = 2;
/// Length of each of the two buckets the input checks count non-finite and clipped samples
/// in, s: [`InputProblem::NonFinite`] and [`InputProblem::Clipping`] read the last
/// 0.5–1 s (the full previous bucket and the current one), so a problem that starts after
/// hours is flagged within a second, and one that is over stops being flagged within one.
pub const HEALTH_WINDOW_S: f32 = 0.5;
/// The capture's shape is kept across a speed change while the gap it holds before the
/// impact stays within `[KEEP_SHAPE.0, KEEP_SHAPE.1]` × the needed gap (the table's largest
/// interval at the new speed, +10 %): then the template, which is in samples, stays valid,
/// and tachometer jitter (±0.5 %) does not restart it. Below 1 the needed gap is limited to
/// what the shape holds, still ≥ 1.04 × the largest interval.
pub const KEEP_SHAPE: (f32, f32) = (0.95, 1.1);
/// A capture of `PULSE` full-rate samples that cannot hold the table's longest interval at
/// the current speed (a slow shaft, a fast sample rate) becomes a *long capture*
/// ([`crate::long_capture`]): captures of up to `PULSE/2` cells, each the band-passed
/// signal's peak magnitude over `cell` samples, the smallest `cell` up to this many that
/// holds the interval. The events are timed to a cell (log-parabolic between cells), at
/// most 1/[`MIN_RESOLVED_SAMPLES`] of a resolved interval, and the bounds widen by half a
/// cell. A 6205 at 1 Hz and 48 kHz (5 mm: 0.1 s, 4 800 samples) uses cells of 10 samples.
pub const LONG_CAPTURE: u32 = 64;
/// Bands of the automatic band selection.
pub const BANK_BANDS: usize = 5;
/// Lowest frequency of the automatic band selection, Hz.
pub const BANK_LOW_HZ: f32 = 1000.0;
/// Streaming estimator with pulse capture length `PULSE`, interval history `HIST` and
/// `TEMPLATE` cells of the impact-aligned template.
#[derive(Debug, Clone)]
pub struct Estimator<
    'a,
    const PULSE: usize = DEFAULT_PULSE,
    const HIST: usize = DEFAULT_HIST,
    const TEMPLATE: usize = DEFAULT_TEMPLATE,
> {
    cfg: Config,
    table: Table<'a>,
    bank: Option<BandBank<BANK_BANDS>>,
    band_hz: Option<(f32, f32)>,
    bandpass: Cascade<4>,
    hilbert: HilbertTaps<HILBERT_TAPS>,
    /// Band-passed signal history (finite samples of the main path).
    ring: SignalRing<PULSE>,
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
    /// timed against (samples).
    template: ImpactTemplate<TEMPLATE>,
    entry: Entry,
    hist_gap: f32,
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

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE>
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
    /// the size of the estimator (10.4 KB at the default capacities) is ever needed.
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
        decimation: 1,
        dec_left: 0,
        trigger: Trigger::IDLE,
        pending: None,
        work: Work::Capture([0.0; PULSE]),
        capture_len: 0,
        template: ImpactTemplate::new(),
        entry: Entry::NotReady,
        hist_gap: 0.0,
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
        self.decimation = 1;
        self.dec_left = 0;
        self.trigger = trigger;
        self.pending = None;
        self.work.clear_capture();
        self.capture_len = 0;
        self.template.clear();
        self.entry = Entry::NotReady;
        self.hist_gap = 0.0;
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

    /// The interval history of `kind`, oldest first, speed-normalised (`T·f_shaft`, in
    /// revolutions; divide by the shaft speed for seconds).
    pub fn interval_history(&self, kind: FaultKind) -> &[f32] {
        match kind {
            FaultKind::Outer => self.outer.values(),
            FaultKind::Inner => self.inner.values(),
        }
    }

    /// The envelope decimation of pulse detection and the envelope spectrum: the envelope
    /// is evaluated every this many samples (1 until the band is chosen; see
    /// [`ENVELOPE_OVERSAMPLING`]).
    pub fn envelope_decimation(&self) -> u32 {
        self.decimation
    }

    /// Longest dual-impulse interval that can be measured now, s: the table's largest size
    /// crossed at the current surface speed (+10 %), or what the capture holds before its
    /// impact, whichever is shorter. Where `PULSE` full-rate samples do not hold the
    /// former (e.g. `PULSE = 256` at 48 kHz holds 3.96 ms, while the NU1007 table's 1.3 mm
    /// at 1.5 Hz takes 9 ms) the capture is a long one, in cells of
    /// [`Estimator::capture_cell_samples`] samples ([`LONG_CAPTURE`]), and this is what it
    /// holds; only beyond cells of `LONG_CAPTURE` samples is it the shorter, and the status
    /// [`Status::CaptureTooShort`].
    pub fn max_interval_s(&self) -> f32 {
        self.timing.max_gap_s
    }

    /// The settings in force.
    pub fn config(&self) -> &Config {
        &self.cfg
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

/// Non-finite and clipped samples counted in one input-check bucket ([`HEALTH_WINDOW_S`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Health {
    nonfinite: u32,
    clipped: u32,
}

impl Health {
    const ZERO: Self = Self {
        nonfinite: 0,
        clipped: 0,
    };
}

/// Samples per input-check bucket at `fs_hz` ([`HEALTH_WINDOW_S`]), at least 1.
fn health_span(fs_hz: f32) -> u32 {
    (HEALTH_WINDOW_S * fs_hz).clamp(1.0, 1e9) as u32
}

/// A mean over the first [`RunningMean::SPAN`] values, then an exponential mean over about
/// the last `SPAN` (it forgets a value with weight `1 − 1/SPAN` per new one): about as many
/// as the default interval history holds.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RunningMean {
    mean: f32,
    count: u32,
}

impl RunningMean {
    const SPAN: u32 = DEFAULT_HIST as u32;
    const EMPTY: Self = Self {
        mean: 0.0,
        count: 0,
    };

    /// Add `x` (a non-finite one is ignored).
    fn push(&mut self, x: f32) {
        if x.is_finite() {
            self.count = self.count.saturating_add(1);
            self.mean += (x - self.mean) / self.count.min(Self::SPAN) as f32;
        }
    }
}

/// Memory the estimator uses in turn: while the speed is searched ([`Config::speed_span`],
/// after the band is chosen) no pulse is captured; then the capture's envelope.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
enum Work<const PULSE: usize> {
    Speed(SpeedSearch),
    Capture([f32; PULSE]),
}

impl<const PULSE: usize> Work<PULSE> {
    /// Become an all-zero capture buffer, in place where it is one already.
    fn clear_capture(&mut self) {
        match self {
            Work::Capture(c) => c.fill(0.0),
            Work::Speed(_) => self.end_speed_search(),
        }
    }

    /// The end of a speed search: the memory becomes the capture buffer. Apart (and never
    /// inlined): the new variant is built on the stack (≈ 2 KB at `PULSE` 512), a frame only
    /// an estimator that searched pays, once.
    #[cold]
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    fn end_speed_search(&mut self) {
        *self = Work::Capture([0.0; PULSE]);
    }
}

/// A triggered capture: while `end` is `None` it watches the envelope until `watch_end`
/// for its anchor (the impact: the largest value after the trigger); then `end` is its last
/// full-rate sample index. `len` is its length.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pending {
    watch_end: u64,
    anchor: u64,
    anchor_value: f32,
    valley: f32,
    end: Option<u64>,
    len: usize,
}

/// The speed-dependent part of [`Estimator::set_speed_hz`]: the spectrum's bins (keeping
/// their evidence within `keep_rel` of its speed) and the trigger's refractory period for
/// `shaft_hz` (checked first; on error nothing changes). Not generic: compiled once, in
/// this crate.
#[inline(never)]
fn retune_speed(
    table: &Table<'_>,
    spectrum: &mut FaultAnalyzer,
    trigger: &mut Trigger,
    shaft_hz: f32,
    keep_rel: f32,
) -> Result<(), ConfigError> {
    check_speed(shaft_hz)?;
    let freqs = table.geometry().frequencies(f64::from(shaft_hz));
    spectrum.set_frequencies(&freqs, keep_rel)?;
    trigger.set_refractory_s(0.5 / freqs.bpfo_hz.max(freqs.bpfi_hz) as f32);
    Ok(())
}

/// The shortest dual-impulse interval a band `(low, high)` (Hz) resolves at `fs_hz`, s
/// ([`RESOLUTION_PER_INVERSE_BAND`] inverse widths, at least [`MIN_RESOLVED_SAMPLES`];
/// [`Status::BelowResolution`]).
pub fn resolution_s(fs_hz: f32, (low_hz, high_hz): (f32, f32)) -> f32 {
    (RESOLUTION_PER_INVERSE_BAND / (high_hz - low_hz)).max(MIN_RESOLVED_SAMPLES / fs_hz)
}

/// The systematic timing uncertainty of the entry in a band `(low, high)` (Hz), s: it
/// widens the size bounds. [`BIAS_PER_INVERSE_BAND`] inverse widths where the band times the
/// entry, two where it does not (`band_limited`, [`Status::BandLimited`]; model recordings:
/// up to 1.7 there).
pub fn timing_bias_s((low_hz, high_hz): (f32, f32), band_limited: bool) -> f32 {
    let per = if band_limited {
        2.0
    } else {
        BIAS_PER_INVERSE_BAND
    };
    per / (high_hz - low_hz)
}

/// The pulse trigger for an envelope at `fs_hz` (the detection rate).
fn detection_trigger(
    cfg: &Config,
    fs_hz: f32,
    freqs: &Frequencies,
) -> Result<Trigger, ConfigError> {
    let bpf = freqs.bpfo_hz.max(freqs.bpfi_hz) as f32;
    let mut dcfg = DetectorConfig::new(fs_hz, bpf);
    dcfg.threshold_k = cfg.threshold_k;
    Trigger::new(dcfg).map_err(ConfigError::Detector)
}

/// Shaft speeds the estimator (and its speed search) accepts, Hz: 1 mHz to 10 kHz, the
/// table format's speed domain. Below it the interval of a subnormal speed is infinite.
pub const SPEED_RANGE_HZ: (f32, f32) = (1e-3, 1e4);

/// The tuning fields of `cfg`, each in its range ([`ConfigError::BadParameter`] names the
/// first that is not).
fn check_tuning(cfg: &Config, hist: usize) -> Result<(), ConfigError> {
    let pos = |x: f32| x.is_finite() && x > 0.0;
    let nonneg = |x: f32| x.is_finite() && x >= 0.0;
    let fraction = |x: f32| nonneg(x) && x < 1.0;
    let checks = [
        (pos(cfg.learning_s), "learning_s"),
        (pos(cfg.snr_threshold_db + 100.0), "snr_threshold_db"),
        (pos(cfg.threshold_k), "threshold_k"),
        (pos(cfg.outlier_k), "outlier_k"),
        (nonneg(cfg.min_gap_s), "min_gap_s"),
        (cfg.min_pulses >= 1 && cfg.min_pulses <= hist, "min_pulses"),
        (cfg.clip_level.is_none_or(pos), "clip_level"),
        (fraction(cfg.load_tolerance), "load_tolerance"),
        (fraction(cfg.speed_tolerance), "speed_tolerance"),
        (nonneg(cfg.timing_tolerance_s), "timing_tolerance_s"),
        (cfg.silent_s.is_none_or(pos), "silent_s"),
        (pos(cfg.max_interval_cv), "max_interval_cv"),
        (cfg.max_decimation >= 1, "max_decimation"),
        (
            cfg.locate.fraction().is_none_or(|f| f > 0.0 && f < 1.0),
            "locate",
        ),
        (
            pos(cfg.max_evidence_age_periods),
            "max_evidence_age_periods",
        ),
        (
            cfg.speed_span
                .is_none_or(|s| pos(s) && s < crate::speed::MAX_SPAN),
            "speed_span",
        ),
    ];
    match checks.iter().find(|(ok, _)| !ok) {
        Some(&(_, name)) => Err(ConfigError::BadParameter(name)),
        None => Ok(()),
    }
}

fn check_speed(shaft_hz: f32) -> Result<(), ConfigError> {
    if shaft_hz.is_finite() && shaft_hz >= SPEED_RANGE_HZ.0 && shaft_hz <= SPEED_RANGE_HZ.1 {
        Ok(())
    } else {
        Err(ConfigError::BadSpeed)
    }
}

fn check_load(load_n: f32) -> Result<(), ConfigError> {
    if load_n.is_finite() && load_n >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::BadLoad)
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_longrun;
