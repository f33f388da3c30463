//! The month's samples, cheaply: the kit's model tiles ([`table_gen::schedule::render`]) of
//! the held size at each shift's load and speed, repeated as the kit repeats them; white
//! noise read at a random offset from a precomputed buffer; the gain of the moment; and the
//! day's events laid over (a knock's shape is the kit's, taken from a render).

use estimator_core::table::FaultKind;
use estimator_core::testing::Lcg64;
use rayon::prelude::*;
use table_gen::bearing::Bearing;
use table_gen::schedule::{self, Event, Schedule, Stretch};

use super::plan::{Plan, EVENTS_PER_DAY, SHIFTS};

/// Model time per tile, s: a whole number of BPFO periods (the kit renders 4 s by default;
/// 1 s renders the 105 sizes × 3 shifts in a quarter of the time, and an outer fault's
/// signal at a held point repeats at the BPFO period anyway).
pub const TILE_S: f64 = 1.0;
/// White noise this far below the first tile's signal power, dB (the scenario suite's).
pub const SNR_DB: f64 = 6.0;
/// Samples of the precomputed noise (2²⁰, 52 s at 20 kHz, 4 MiB); each fill reads it from
/// a random offset.
pub const NOISE_LEN: usize = 1 << 20;
/// The knock lengths a day's knocks take, s (the shapes rendered once).
pub const KNOCK_S: [f64; 4] = [0.001, 0.002, 0.005, 0.01];

/// Why the signal could not be made.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// A held stretch at `size_mm`, `load_n`, `speed_hz` for `duration_s`, gain 1.
fn held(duration_s: f64, size_mm: f64, load_n: f64, speed_hz: f64) -> Stretch {
    Stretch {
        duration_s,
        size_mm,
        load_n,
        speed_hz,
        gain: 1.0,
        to_size_mm: None,
        to_load_n: None,
        to_speed_hz: None,
        to_gain: None,
        steps: 1,
    }
}

/// A clean outer-fault schedule of `stretches` and `events` at `fs_hz`.
fn clean(fs_hz: f64, stretches: Vec<Stretch>, events: Vec<Event>) -> Schedule {
    Schedule {
        fault: FaultKind::Outer,
        fs_hz,
        snr_db: None,
        seed: 0,
        tile_s: TILE_S,
        stretches,
        events,
    }
}

/// One tile of the model at `size_mm`, `load_n`, `speed_hz`: the kit's render of a stretch
/// exactly one tile long (a whole number of BPFO periods, as `render` cuts it).
pub fn tile(
    b: &Bearing,
    fs_hz: f64,
    size_mm: f64,
    load_n: f64,
    speed_hz: f64,
) -> Result<Vec<f32>, Error> {
    let period_s = 1.0 / b.geometry.frequencies(speed_hz).bpfo_hz;
    let periods = (TILE_S / period_s).floor().max(1.0);
    let n = ((periods * period_s * fs_hz).round() as usize).max(1);
    let s = clean(
        fs_hz,
        vec![held(n as f64 / fs_hz, size_mm, load_n, speed_hz)],
        Vec::new(),
    );
    let r = schedule::render(b, &s)?;
    Ok(r.signal.iter().map(|&v| v as f32).collect())
}

/// The knock shapes of [`KNOCK_S`] at a peak of 1 × the clean signal's peak at
/// `size_mm`, `load_n`, `speed_hz`: a render with the knocks less the same render without.
pub fn knock_shapes(
    b: &Bearing,
    fs_hz: f64,
    size_mm: f64,
    load_n: f64,
    speed_hz: f64,
) -> Result<Vec<Vec<f32>>, Error> {
    let at = |i: usize| 0.05 + 0.1 * i as f64;
    let knocks = KNOCK_S
        .iter()
        .enumerate()
        .map(|(i, &duration_s)| Event::Knock {
            at_s: at(i),
            duration_s,
            peak: 1.0,
        })
        .collect();
    let stretch = vec![held(0.5, size_mm, load_n, speed_hz)];
    let with = schedule::render(b, &clean(fs_hz, stretch.clone(), knocks))?;
    let without = schedule::render(b, &clean(fs_hz, stretch, Vec::new()))?;
    Ok(KNOCK_S
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            let a = (at(i) * fs_hz).round() as usize;
            let e = ((at(i) + d) * fs_hz).round() as usize;
            (a..e)
                .map(|j| (with.signal[j] - without.signal[j]) as f32)
                .collect()
        })
        .collect())
}

/// The tiles of the held size in use, one per shift, and where each continues.
struct Tiles {
    size: Option<usize>,
    tiles: Vec<Vec<f32>>,
    phase: [usize; SHIFTS.len()],
}

/// The month's sample source: [`Source::fill`] writes any stretch of the stream.
pub struct Source {
    bearing: Bearing,
    plan: Plan,
    fs_hz: f64,
    tiles: Tiles,
    noise: Vec<f32>,
    knocks: Vec<Vec<f32>>,
    rng: Lcg64,
    day: Option<(u64, [Event; EVENTS_PER_DAY])>,
    /// Wall time spent rendering tiles, s.
    pub render_s: f64,
}

impl Source {
    /// The source of `plan`'s stream at `fs_hz` on `bearing`.
    pub fn new(bearing: Bearing, plan: Plan, fs_hz: f64) -> Result<Self, Error> {
        let (load_n, speed_hz) = SHIFTS[0];
        let size_mm = plan.size_mm(0);
        let first = tile(&bearing, fs_hz, size_mm, load_n, speed_hz)?;
        let power = first.iter().map(|&v| f64::from(v).powi(2)).sum::<f64>() / first.len() as f64;
        let sigma = (power / 10f64.powf(SNR_DB / 10.0)).sqrt();
        let mut lcg = Lcg64(plan.seed.wrapping_mul(6_364_136_223_846_793_005) | 1);
        let noise = (0..NOISE_LEN)
            .map(|_| (sigma * lcg.normal()) as f32)
            .collect();
        let knocks = knock_shapes(&bearing, fs_hz, size_mm, load_n, speed_hz)?;
        Ok(Self {
            bearing,
            plan,
            fs_hz,
            tiles: Tiles {
                size: None,
                tiles: Vec::new(),
                phase: [0; SHIFTS.len()],
            },
            noise,
            knocks,
            rng: lcg,
            day: None,
            render_s: 0.0,
        })
    }

    /// Render the tiles of held size `k` (the shifts in parallel) unless in use.
    fn ensure(&mut self, k: usize) -> Result<(), Error> {
        if self.tiles.size == Some(k) {
            return Ok(());
        }
        let t0 = std::time::Instant::now();
        self.tiles.tiles.clear();
        let size_mm = self.plan.size_mm(k);
        let (b, fs) = (&self.bearing, self.fs_hz);
        self.tiles.tiles = SHIFTS
            .par_iter()
            .map(|&(load_n, speed_hz)| tile(b, fs, size_mm, load_n, speed_hz))
            .collect::<Result<_, _>>()?;
        self.tiles.size = Some(k);
        self.tiles.phase = [0; SHIFTS.len()];
        self.render_s += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// Write samples `n0..n0 + out.len()` of the stream into `out`.
    pub fn fill(&mut self, n0: u64, out: &mut [f32]) -> Result<(), Error> {
        let mut i = 0;
        while i < out.len() {
            let n = n0 + i as u64;
            let t = n as f64 / self.fs_hz;
            let (k, _, size_end_s) = self.plan.size_at(t);
            let (c, _, shift_end_s) = self.plan.shift_at(t);
            self.ensure(k)?;
            let end = ((size_end_s.min(shift_end_s) * self.fs_hz).ceil() as u64).max(n + 1);
            let m = ((end - n) as usize).min(out.len() - i);
            let g = self.plan.gain(t) as f32;
            let off = (self.rng.next_u64() >> 16) as usize % (NOISE_LEN - m);
            let tile = &self.tiles.tiles[c];
            let p = &mut self.tiles.phase[c];
            for (o, w) in out[i..i + m].iter_mut().zip(&self.noise[off..off + m]) {
                *o = g * (tile[*p] + w);
                *p += 1;
                if *p == tile.len() {
                    *p = 0;
                }
            }
            i += m;
        }
        self.events(n0, out);
        Ok(())
    }

    /// Lay the day's events over samples `n0..` in `out`.
    fn events(&mut self, n0: u64, out: &mut [f32]) {
        let fs = self.fs_hz;
        let day = self.plan.day_of(n0 as f64 / fs);
        if self.day.map(|(d, _)| d) != Some(day) {
            self.day = Some((day, self.plan.events_of_day(day)));
        }
        let Some((_, events)) = self.day else { return };
        let n1 = n0 + out.len() as u64;
        let g = self.plan.gain(n0 as f64 / fs) as f32;
        for e in &events {
            let (at_s, duration_s) = e.span();
            let a = (at_s * fs).round() as u64;
            let b = ((at_s + duration_s) * fs).round() as u64;
            if b <= n0 || a >= n1 {
                continue;
            }
            let (lo, hi) = (a.max(n0), b.min(n1));
            let span = &mut out[(lo - n0) as usize..(hi - n0) as usize];
            match *e {
                Event::Knock {
                    duration_s, peak, ..
                } => {
                    let which = KNOCK_S.iter().position(|&d| d == duration_s).unwrap_or(0);
                    let shape = &self.knocks[which];
                    for (j, v) in span.iter_mut().enumerate() {
                        let at = (lo - a) as usize + j;
                        *v += g * peak as f32 * shape.get(at).copied().unwrap_or(0.0);
                    }
                }
                Event::Dropout { .. } => span.fill(0.0),
                Event::Nan { .. } => span.fill(f32::NAN),
                Event::Clip { .. } => {}
            }
        }
    }
}
