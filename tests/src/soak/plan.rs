//! The month's truth as a function of stream time and a seed: the spall's growth, the daily
//! shifts (load and speed), the sensor chain's gain drift, and each day's knocks and dropouts.
//!
//! A run of `duration_s` is one compressed month: the spall grows over the whole run, and the
//! day (shifts, gain cycle, events) lasts [`DAY_S`], or the whole run where it is shorter (a
//! simulated hour is one day of twenty-minute shifts).

use estimator_core::testing::Lcg64;
use table_gen::schedule::{Event, Truth};

/// A day, s.
pub const DAY_S: f64 = 86_400.0;
/// The spall at the run's start, mm.
pub const SIZE_FROM_MM: f64 = 0.5;
/// The spall at the run's end, mm (inside NU1007's table, whose size axis ends at 1.5 mm).
pub const SIZE_TO_MM: f64 = 1.4;
/// Growth between held sizes, relative: 1 %, the estimator's lag behind a step stays well
/// inside the 5 % tolerance (the hour's soak of `tests/tests/scenarios.rs` steps by ~1 %).
pub const SIZE_STEP: f64 = 0.01;
/// The shifts of a day, in order, each a third of it: (load, N; speed, Hz). Inside the
/// table's axes (10–3000 N, 1–8 Hz).
pub const SHIFTS: [(f64, f64); 3] = [(1200.0, 3.0), (800.0, 3.5), (1600.0, 2.5)];
/// Peak of the daily gain cycle, dB.
pub const GAIN_DAY_DB: f64 = 1.0;
/// Peak of the run-long gain drift (a mount loosening and being tightened), dB.
pub const GAIN_RUN_DB: f64 = 3.0;
/// Events of a day: 3 knocks, a dropout, a NaN run and two NaN bursts.
pub const EVENTS_PER_DAY: usize = 7;

/// The month's conditions over `duration_s` of stream, drawn from `seed`.
#[derive(Debug, Clone, Copy)]
pub struct Plan {
    /// The run's length, s.
    pub duration_s: f64,
    /// The day's length, s: [`DAY_S`], or `duration_s` where shorter.
    pub day_s: f64,
    /// Seed of the events' times and strengths.
    pub seed: u64,
    /// Held sizes over the run.
    pub sizes: usize,
}

impl Plan {
    /// A run of `duration_s` (positive) from `seed`.
    pub fn new(duration_s: f64, seed: u64) -> Self {
        let sizes = ((SIZE_TO_MM / SIZE_FROM_MM).ln() / SIZE_STEP.ln_1p()).ceil() as usize + 1;
        Self {
            duration_s,
            day_s: DAY_S.min(duration_s),
            seed,
            sizes,
        }
    }

    /// The `k`th held size, mm.
    pub fn size_mm(&self, k: usize) -> f64 {
        let last = (self.sizes - 1).max(1) as f64;
        SIZE_FROM_MM * (SIZE_TO_MM / SIZE_FROM_MM).powf(k as f64 / last)
    }

    /// The held size's index at `t_s`, and its start and end, s.
    pub fn size_at(&self, t_s: f64) -> (usize, f64, f64) {
        let step_s = self.duration_s / self.sizes as f64;
        let k = ((t_s / step_s).floor().max(0.0) as usize).min(self.sizes - 1);
        (k, k as f64 * step_s, (k + 1) as f64 * step_s)
    }

    /// The shift's index at `t_s`, and its start and end, s.
    pub fn shift_at(&self, t_s: f64) -> (usize, f64, f64) {
        let len_s = self.day_s / SHIFTS.len() as f64;
        let n = (t_s / len_s).floor().max(0.0);
        ((n as usize) % SHIFTS.len(), n * len_s, (n + 1.0) * len_s)
    }

    /// The sensor chain's gain at `t_s`: a daily cycle of ±[`GAIN_DAY_DB`] and a run-long
    /// drift of ±[`GAIN_RUN_DB`].
    pub fn gain(&self, t_s: f64) -> f64 {
        let tau = std::f64::consts::TAU;
        let db = GAIN_DAY_DB * (tau * t_s / self.day_s).sin()
            + GAIN_RUN_DB * (tau * t_s / self.duration_s).sin();
        10f64.powf(db / 20.0)
    }

    /// The truth at `t_s`: the held stretch of size, load and speed it lies in, and the gain
    /// of that moment.
    pub fn truth_at(&self, t_s: f64) -> Truth {
        let (k, s0, s1) = self.size_at(t_s);
        let (c, c0, c1) = self.shift_at(t_s);
        let (load_n, speed_hz) = SHIFTS[c];
        Truth {
            start_s: s0.max(c0),
            end_s: s1.min(c1),
            size_m: self.size_mm(k) * 1e-3,
            load_n,
            speed_hz,
            gain: self.gain(t_s),
        }
    }

    /// The day of `t_s`, from 0.
    pub fn day_of(&self, t_s: f64) -> u64 {
        (t_s / self.day_s).floor().max(0.0) as u64
    }

    /// Day `day`'s events, in stream time: 3 knocks of 1–10 ms at 100–1000 × the signal's
    /// peak, 5 s of zeros, 3 s of NaN and two 50 ms NaN bursts 2 s apart, each at a time drawn
    /// uniformly within the day's middle 90 %.
    pub fn events_of_day(&self, day: u64) -> [Event; EVENTS_PER_DAY] {
        let mut lcg = Lcg64(self.seed ^ day.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let t0 = day as f64 * self.day_s;
        let mut at = || t0 + self.day_s * (0.05 + 0.9 * lcg.uniform());
        let knock = |at_s: f64, u: f64, v: f64| Event::Knock {
            at_s,
            duration_s: [0.001, 0.002, 0.005, 0.01][(u * 4.0) as usize % 4],
            peak: 100.0 + 900.0 * v,
        };
        let times = [at(), at(), at(), at(), at(), at()];
        let mut draws = Lcg64(
            self.seed
                .wrapping_add(day)
                .wrapping_mul(0xD1B5_4A32_D192_ED03)
                | 1,
        );
        let mut d = || draws.uniform();
        let burst = times[5];
        [
            knock(times[0], d(), d()),
            knock(times[1], d(), d()),
            knock(times[2], d(), d()),
            Event::Dropout {
                at_s: times[3],
                duration_s: 5.0,
            },
            Event::Nan {
                at_s: times[4],
                duration_s: 3.0,
            },
            Event::Nan {
                at_s: burst,
                duration_s: 0.05,
            },
            Event::Nan {
                at_s: burst + 2.0,
                duration_s: 0.05,
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_size_grows_from_the_first_to_the_last_size_in_one_percent_steps() {
        let p = Plan::new(3600.0, 1);
        assert!((p.size_mm(0) - SIZE_FROM_MM).abs() < 1e-12);
        assert!((p.size_mm(p.sizes - 1) - SIZE_TO_MM).abs() < 1e-12);
        assert!(p.size_mm(1) / p.size_mm(0) - 1.0 <= SIZE_STEP);
        let t = p.truth_at(3599.9);
        assert!((t.size_m - SIZE_TO_MM * 1e-3).abs() < 1e-12);
        assert_eq!((t.load_n, t.speed_hz), SHIFTS[2]);
    }

    #[test]
    fn a_days_events_lie_inside_it_and_are_the_same_for_a_seed() {
        let p = Plan::new(3.0 * DAY_S, 7);
        for day in 0..3 {
            for e in p.events_of_day(day) {
                let (a, d) = e.span();
                assert!(a >= day as f64 * DAY_S && a + d < (day + 1) as f64 * DAY_S);
            }
        }
        assert_eq!(p.events_of_day(1), p.events_of_day(1));
        assert_ne!(p.events_of_day(1), p.events_of_day(2));
    }
}
