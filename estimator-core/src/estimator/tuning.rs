//! The estimator's tunables: capacities, rates and thresholds, each with why it has its
//! value (the measurements behind them: docs/design.md). Re-exported from
//! [`crate::estimator`].

#[cfg(doc)]
use super::{early_entry_bias_s, timing_bias_s, Config, Estimator, InputProblem, Status};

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
/// scale of `1/B`, so sampling it at `2.4·B` still sees every pulse well above the trigger
/// threshold (on model recordings the pulse counts and sizes are the same as at the full
/// rate: `tests/tests/estimator_e2e.rs`, and `decimated_detection_matches_full_rate` in the
/// unit tests). Dual-impulse timing always uses the full-rate envelope of each captured
/// pulse. 2.4 rather than 2.5: a 4 kHz band at 48 kHz is decimated by 5, not 4, and a
/// 5 kHz one by 4, not 3; a 3 kHz band stays at 6 (at 2.0, 8, the marginal pulses of
/// `decimated_detection_matches_full_rate` go undetected).
pub const ENVELOPE_OVERSAMPLING: f32 = 2.4;
/// Margin of a pulse capture beyond [`Estimator::max_interval_s`] on either side of the
/// trigger, s: room for the rise to the envelope peak and the decay after it.
pub const CAPTURE_MARGIN_S: f32 = 1e-3;
/// Once the template holds `2·min_pulses` captures its entry is searched again every this
/// many captures only (`docs/cost.md`).
pub const ENTRY_EVERY: u32 = 8;
/// ... and at most once in this many seconds (at a high pulse rate, e.g. the 6205's BPFO of
/// 89.6 Hz, every 24th capture; the NU1007's 27.7 Hz at 4 Hz stays at every 8th).
pub const ENTRY_EVERY_S: f32 = 0.25;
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
/// The entry of a fault is read early, its interval long, by up to
/// [`EARLY_ENTRY_PER_INVERSE_BAND`] inverse band widths where the band's lower edge completes
/// fewer than this many cycles over the unloading (`f_low·(L/v − T)`), by up to
/// [`BIAS_PER_INVERSE_BAND`] above: the shorter side of the size bounds carries it
/// ([`early_entry_bias_s`]). Measured with `band_bias` (every case of the five tables in each
/// of the bank's five bands, noise-free and 20 dB, sized `ok`): on the ball tables the entry
/// is early by up to 1.8–2.0 inverse widths between 1.3 and 2.5 cycles (90th percentile
/// 1.2–1.7), by at most 0.33 from 2.5 to 3 cycles but one (1.2); the roller of NU1007 by at
/// most 0.6 anywhere. On the suite this made five `ok`s per seed whose bounds excluded the
/// truth (+4…+41 %, read 0.9–1.9 inverse widths long at 1.5–2.3 cycles) hold it.
pub const EARLY_ENTRY_CYCLES: f32 = 2.5;
/// How early the entry may be read below [`EARLY_ENTRY_CYCLES`], in inverse band widths: the
/// largest early bias measured there (2.0), as a band-limited reading's bounds carry.
pub const EARLY_ENTRY_PER_INVERSE_BAND: f32 = 2.0;
/// A timing band apart from the demodulation band ([`Config::timing_band`]) is kept only
/// where, after `2·min_pulses` captures, its impact-aligned average stands at least 1/this
/// above its floor (the mean of the template's farthest quarter over the impact): below
/// that the impact itself is hardly above the band's noise in one passage, the captures are
/// aligned on noise, and the average shows spurious entries (model recordings at 20 dB,
/// the bank's next band up: floors of 0.19–0.44 in 8 of the 9 `inconsistent`, `ambiguous`
/// or confidently wrong results, 0.15 or less in every right one but two).
pub const MAX_TIMING_FLOOR: f32 = 0.2;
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
