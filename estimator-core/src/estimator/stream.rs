//! The per-sample path, [`Estimator::process`]: input checks and counters, band learning
//! (its set-up and the speed search's: [`super::band`]), band-pass into the signal history,
//! the decimated detection envelope (pulse trigger, envelope spectrum, speed search), and per
//! captured pulse its full-rate envelope, handed to [`super::pulse`] (the impact-aligned
//! template and the dual-impulse timing).

use super::*;

impl<'a, const PULSE: usize, const HIST: usize, const TEMPLATE: usize, const TIMING: usize>
    Estimator<'a, PULSE, HIST, TEMPLATE, TIMING>
{
    /// Process a block of samples (any length; the result does not depend on the split).
    /// An estimator not yet configured ([`Estimator::EMPTY`]) ignores them.
    ///
    /// Per sample: counters and checks, then (once the band is chosen) the band-pass, a
    /// block at a time, into the signal history. Every `D`-th sample (see
    /// [`ENVELOPE_OVERSAMPLING`]): one envelope value for the pulse trigger and the envelope
    /// spectrum. Per captured pulse: the full-rate envelope of the capture and its timing.
    pub fn process(&mut self, samples: &[f32]) {
        if !self.is_configured() {
            return;
        }
        let mut rest = samples;
        while !rest.is_empty() {
            // The blocks end where an input-check bucket does, so that the window does not
            // depend on how the stream is split.
            let n = rest.len().min(self.health_left.max(1) as usize);
            let (part, tail) = rest.split_at_checked(n).unwrap_or((rest, &[]));
            rest = tail;
            for block in part.chunks(Self::CHUNK_LEN) {
                self.counters.samples += block.len() as u64;
                if all_finite(block) {
                    // The common case: the samples go from the caller's buffer through the
                    // band-pass straight into the signal history, uncopied.
                    self.accept(block);
                } else {
                    self.accept_substituted(block);
                }
            }
            self.health_left = self.health_left.saturating_sub(part.len() as u32);
            if self.health_left == 0 {
                self.next_health_bucket();
            }
        }
    }

    /// The input checks' window moves on by a bucket ([`HEALTH_WINDOW_S`]).
    #[cold]
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    fn next_health_bucket(&mut self) {
        self.health_prev = self.health_now;
        self.health_now = Health::ZERO;
        self.health_left = health_span(self.cfg.fs_hz);
    }

    /// `block` (at most [`CHUNK`]) with each non-finite sample replaced by the previous
    /// finite one (0 before the first), gathered on the stack, on to
    /// [`Estimator::accept`]; the replaced ones are counted. Replaced, not dropped, so time
    /// runs on and the intervals keep their time base; by the previous value rather than 0,
    /// so that a channel with an offset does not step to 0 and back (an impulse the
    /// band-pass would pass as a pulse). Apart (and never inlined): only a block with a NaN
    /// or an infinity pays for the buffer.
    #[cold]
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    fn accept_substituted(&mut self, block: &[f32]) {
        let mut buf = [0.0f32; CHUNK];
        let bad = substitute(block, self.last_bits, &mut buf);
        self.counters.nonfinite_samples += u64::from(bad);
        self.health_now.nonfinite += bad;
        self.accept(buf.get(..block.len()).unwrap_or_default());
    }

    /// Finite samples `xs` (at most [`CHUNK`], within one input-check bucket): counted and
    /// checked, then to the band selection while it learns and to the main path.
    #[inline]
    fn accept(&mut self, xs: &[f32]) {
        if xs.is_empty() {
            return;
        }
        self.admit(xs);
        let xs = if self.bank.is_some() {
            let (rest, chosen) = self.learn(xs);
            if let Some(sel) = chosen {
                self.start_band(sel);
            }
            rest
        } else {
            xs
        };
        if !xs.is_empty() {
            self.run(xs);
        }
    }

    /// Counters and input checks of finite samples `xs` (flat and clipped samples).
    #[inline]
    fn admit(&mut self, xs: &[f32]) {
        let c = &mut self.counters;
        let Some(&newest) = xs.last() else {
            return;
        };
        // Flat samples: equal to the previous finite sample (bit for bit).
        let mut prev = self.last_bits;
        let mut flat = 0u32;
        for x in xs {
            let b = x.to_bits();
            flat += u32::from(b == prev);
            prev = b;
        }
        c.flat_samples += u64::from(flat);
        // Current flat run: the samples after the last change (usually the newest one).
        let mut run = 0u64;
        let mut changed = false;
        let mut later = newest.to_bits();
        for x in xs.iter().rev().skip(1) {
            if x.to_bits() != later {
                changed = true;
                break;
            }
            run += 1;
            later = x.to_bits();
        }
        if !changed {
            let first_repeats = xs.first().is_some_and(|x| x.to_bits() == self.last_bits);
            c.flat_run = if first_repeats {
                c.flat_run + run + 1
            } else {
                run
            };
        } else {
            c.flat_run = run;
        }
        self.last_bits = newest.to_bits();
        if let Some(level) = self.cfg.clip_level {
            let clipped = xs.iter().map(|x| u32::from(x.abs() >= level)).sum::<u32>();
            c.clipped_samples += u64::from(clipped);
            self.health_now.clipped += clipped;
        }
    }

    /// Samples per chunk: a capture completes at most a chunk late, and its `PULSE +
    /// HILBERT_TAPS − 1` signal samples must still be in the `2·PULSE` ring.
    const CHUNK_LEN: usize = {
        let room = (PULSE + 2).saturating_sub(HILBERT_TAPS);
        if room < 1 {
            1
        } else if room < CHUNK {
            room
        } else {
            CHUNK
        }
    };

    /// The main path for finite samples `xs`: band-pass, history, decimated envelope
    /// (spectrum, trigger) and the captures that complete. Never inlined: its frame is
    /// the hot loop's, and the rare calls beside it (learning, the band's start) stay off
    /// it.
    #[inline(never)]
    fn run(&mut self, xs: &[f32]) {
        if matches!(self.work, Work::Capture(_)) {
            self.armed_samples += xs.len() as u64;
        }
        let first = self.ring.count();
        // Every sample, so a timing band chosen later finds the raw history (none at
        // `TIMING` 0).
        if TIMING > 0 {
            self.raw.extend(xs);
        }
        let (a, b) = self.ring.append(xs.len());
        self.bandpass.process_into(xs, (&mut *a, &mut *b));
        if self.long.is_on() {
            if let Work::Capture(buf) = &mut self.work {
                self.long.fold(a, b, buf);
            }
        }
        let stop = self.ring.count();
        let d = u64::from(self.decimation.max(1));
        let step = d as f32 * self.cfg.shaft_hz / self.cfg.fs_hz;
        let mut i = first + u64::from(self.dec_left);
        // The spectrum sees the envelope capped at SPECTRUM_CAP typical impacts: a knock is
        // one more pulse there, not a block of broadband power that outweighs the lines.
        let cap = if self.impact_level > 0.0 {
            SPECTRUM_CAP * self.impact_level
        } else {
            f32::INFINITY
        };
        while i < stop {
            self.complete_before(i);
            let e = match self.ring.window(i) {
                Some(w) => self.hilbert.at_window(&w),
                None => f32::NAN,
            };
            // NaN stays NaN (the spectrum skips it).
            self.spectrum.push(if e > cap { cap } else { e });
            if let Work::Speed(search) = &mut self.work {
                search.feed(e);
                if search.is_done() {
                    self.apply_speed_fix();
                }
            }
            self.phase += step;
            if self.phase >= 1.0 {
                self.phase -= 1.0;
                self.revolution = self.revolution.wrapping_add(1);
                if self.revolution.wrapping_sub(self.floor_rev) >= FLOOR_HALVING_REVS {
                    self.relax_floor();
                }
            }
            if let Some(p) = self.pending.as_mut().filter(|p| p.end.is_none()) {
                // Watching for the impact: the largest envelope value within `max_gap`, or a
                // later event nearly as large after a clear valley (the impact is the later
                // of the two events; under heavy load the entry can be the larger one).
                if e > p.anchor_value {
                    p.anchor = i;
                    p.anchor_value = e;
                    p.valley = e;
                } else {
                    p.valley = crate::num::min_of(p.valley, e);
                    if e >= LATER_EVENT * p.anchor_value && p.valley <= 0.3 * e {
                        p.anchor = i;
                        p.anchor_value = e;
                        p.valley = e;
                    }
                }
                if i >= p.watch_end {
                    // A long capture's last cell is complete within two cells of it.
                    let post = if self.long.is_on() {
                        (self.capture_post as u64 + 2) * u64::from(self.long.cell())
                    } else {
                        self.capture_post as u64
                    };
                    p.end = Some(p.anchor + post);
                }
            }
            let armed = self.pending.is_none() && matches!(self.work, Work::Capture(_));
            if self.trigger.process(e, armed).is_some() {
                let gap = libm::ceilf(self.timing.max_gap_s * self.cfg.fs_hz) as u64;
                self.pending = Some(Pending {
                    watch_end: i + gap,
                    anchor: i,
                    anchor_value: e,
                    valley: e,
                    end: None,
                    len: self.capture_pre + self.capture_post + 1,
                });
            }
            i += d;
        }
        self.dec_left = u32::try_from(i - stop).unwrap_or(0);
        self.complete_before(stop);
    }

    /// Complete the pending capture if its last sample is before index `limit`. The check
    /// is inlined (it runs at every detection-rate sample); the capture's work is not.
    #[inline(always)]
    fn complete_before(&mut self, limit: u64) {
        if let Some(p) = self.pending {
            if let Some(end) = p.end.filter(|&end| end < limit) {
                self.complete(p, end);
            }
        }
    }

    /// Complete capture `p`, whose last sample is `end`: its full-rate envelope, then
    /// [`Estimator::on_pulse`].
    #[inline(never)]
    pub(super) fn complete(&mut self, p: Pending, end: u64) {
        self.pending = None;
        let len = p.len.min(PULSE);
        let (held, len) = if self.long.is_on() {
            (self.capture_cells(p.anchor, len), len)
        } else {
            // Only the samples the template and the timing read: up to the latest impact
            // (the anchor's reach after it) and the one after that (its refinement). The
            // rest of the capture, the margin after the anchor, is never read.
            let used = (self.capture_pre + self.impact_reach() + 2).min(len);
            (self.capture_full_rate(end, len, used), used)
        };
        if !held {
            // Lost, but counted: a pulse that gave no interval.
            self.counters.pulses = self.counters.pulses.saturating_add(1);
            self.counters.unpaired_pulses = self.counters.unpaired_pulses.saturating_add(1);
            return;
        }
        self.capture_len = len;
        self.on_pulse(end);
    }

    /// The full-rate envelope of the first `used` of the `len` samples ending at `end` into
    /// the capture buffer, from the signal ring (false if it no longer holds them).
    #[inline(always)]
    fn capture_full_rate(&mut self, end: u64, len: usize, used: usize) -> bool {
        let n = len + HILBERT_TAPS - 1;
        let captured = match &mut self.work {
            Work::Capture(buf) if self.timing_band_hz.is_some() => {
                self.raw.banded(end, n).zip(buf.get_mut(..len))
            }
            Work::Capture(buf) => self.ring.stretch(end, n).zip(buf.get_mut(..len)),
            Work::Speed(_) => None,
        };
        let Some((x, capture)) = captured else {
            return false;
        };
        let x = x.get(..used + HILBERT_TAPS - 1).unwrap_or(x);
        let (capture, _) = capture.split_at_mut(used.min(capture.len()));
        self.hilbert.block(x, capture);
        true
    }

    /// A long capture's `len` cells around the anchor (detection index `anchor`, the
    /// envelope of the signal sample [`HilbertTaps::delay_samples`] before it) at the start of
    /// the capture memory ([`crate::long_capture`]; false if they are no longer held).
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    fn capture_cells(&mut self, anchor: u64, len: usize) -> bool {
        let delay = HilbertTaps::<HILBERT_TAPS>::delay_samples() as u64;
        let last = self.long.cell_of(anchor.saturating_sub(delay)) + self.capture_post as u64;
        match &mut self.work {
            Work::Capture(buf) => self.long.unroll(buf, last, len),
            Work::Speed(_) => false,
        }
    }

    /// [`FLOOR_HALVING_REVS`] revolutions without an accepted capture: the trigger floor
    /// halves (once per that many revolutions), so that no single event and no drop in gain
    /// keeps the trigger above every pulse for good.
    #[cold]
    #[inline(never)]
    #[cfg_attr(feature = "optimize-size", optimize(size))]
    fn relax_floor(&mut self) {
        self.impact_level *= 0.5;
        self.floor_rev = self.revolution;
        self.trigger.set_floor(IMPACT_FLOOR * self.impact_level);
    }
}

/// `block` into `buf` with each non-finite sample replaced by the previous finite one (the
/// sample of bits `last_bits` before the block, 0 if that is not finite); returns how many
/// were replaced. Not generic: compiled once, in this crate.
#[inline(never)]
fn substitute(block: &[f32], last_bits: u32, buf: &mut [f32; CHUNK]) -> u32 {
    let last = f32::from_bits(last_bits);
    let mut prev = if last.is_finite() { last } else { 0.0 };
    let mut bad = 0u32;
    for (slot, &x) in buf.iter_mut().zip(block) {
        if x.is_finite() {
            prev = x;
        } else {
            bad += 1;
        }
        *slot = prev;
    }
    bad
}

/// Whether every sample of `xs` is finite: its exponent bits are not all ones. In integer
/// operations and without a branch per sample (no FPU compare and flag transfer).
#[inline]
fn all_finite(xs: &[f32]) -> bool {
    const EXPONENT: u32 = 0x7f80_0000;
    xs.iter()
        .fold(0u32, |acc, x| acc.max(x.to_bits() & EXPONENT))
        != EXPONENT
}
