//! Tests of the speed search on synthetic envelopes.
#![allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]

use super::*;
use crate::testing::Lcg64;
extern crate std;
use core::f64::consts::PI;
use std::println;

/// CWRU / HIT-SM 6205: 9 balls, 7.94 mm, pitch 39.04 mm, 0°.
fn ratios() -> FaultRatios {
    FaultRatios::from_geometry(&Geometry::new(9, 7.94e-3, 39.04e-3, 0.0).unwrap())
}

/// 51.2 kHz accelerometer, envelope every D = 8 samples.
const ENV_FS: f64 = 51_200.0 / 8.0;

/// A synthetic envelope at `ENV_FS`.
#[derive(Clone, Copy)]
struct Signal {
    /// True shaft speed, Hz.
    shaft_hz: f64,
    /// Impulse rate per Hz of shaft (BPFO or BPFI ratio; 0: no impulses).
    rate_ratio: f64,
    /// Peak of each decaying impulse (time constant 1 ms).
    pulse: f64,
    /// Depth of the 1× amplitude modulation of the impulses (inner race).
    modulation: f64,
    /// Timing jitter of each impulse, fraction of the period (uniform ±).
    jitter: f64,
    /// Amplitudes of the 1× and 2× shaft lines.
    shaft_lines: (f64, f64),
    /// A fixed tone (frequency Hz, amplitude), unrelated to the speed.
    tone: (f64, f64),
    /// Standard deviation of the white noise.
    noise: f64,
    seed: u64,
}

impl Signal {
    fn new(shaft_hz: f64, rate_ratio: f64) -> Self {
        Self {
            shaft_hz,
            rate_ratio,
            pulse: 0.5,
            modulation: 0.0,
            jitter: 0.005,
            shaft_lines: (0.0, 0.0),
            tone: (0.0, 0.0),
            noise: 0.2,
            seed: 7,
        }
    }

    /// Feed `seconds` of it to `s`.
    fn feed<const C: usize>(&self, s: &mut SpeedSearch<C>, seconds: f64) {
        let mut rng = Lcg64(self.seed);
        let rate = self.rate_ratio * self.shaft_hz;
        let period = if rate > 0.0 {
            1.0 / rate
        } else {
            f64::INFINITY
        };
        // Per-pulse jitter from a hash of the pulse index (deterministic, any order).
        let jit = |k: i64| {
            let mut h = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ self.seed;
            h ^= h >> 29;
            h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
            h ^= h >> 32;
            ((h >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * self.jitter * period
        };
        let n = (seconds * ENV_FS) as usize;
        for i in 0..n {
            let t = i as f64 / ENV_FS;
            let mut e = 1.0 + self.noise * rng.normal();
            if rate > 0.0 {
                let k = libm::floor(t / period) as i64;
                for j in [k - 1, k, k + 1] {
                    let t0 = j as f64 * period + jit(j);
                    let since = t - t0;
                    if since >= 0.0 {
                        let m = 1.0 + self.modulation * libm::cos(2.0 * PI * self.shaft_hz * t0);
                        e += self.pulse * m * libm::exp(-since / 1e-3);
                    }
                }
            }
            let ph = 2.0 * PI * self.shaft_hz * t;
            e += self.shaft_lines.0 * libm::cos(ph + 0.3)
                + self.shaft_lines.1 * libm::cos(2.0 * ph + 1.1)
                + self.tone.1 * libm::cos(2.0 * PI * self.tone.0 * t);
            s.push(e as f32);
        }
    }
}

fn search(nominal: f32) -> SpeedSearch {
    SpeedSearch::new(SpeedConfig::new(nominal), ENV_FS as f32, ratios()).unwrap()
}

fn run(nominal: f32, sig: Signal) -> (SpeedFix, [Option<FamilyScore>; 3]) {
    run_q(nominal, sig, false)
}

fn run_q(nominal: f32, sig: Signal, quiet: bool) -> (SpeedFix, [Option<FamilyScore>; 3]) {
    run_cfg(SpeedConfig::new(nominal), sig, quiet)
}

fn run_cfg(cfg: SpeedConfig, sig: Signal, quiet: bool) -> (SpeedFix, [Option<FamilyScore>; 3]) {
    let nominal = cfg.nominal_hz;
    let mut s = SpeedSearch::<16>::new(cfg, ENV_FS as f32, ratios()).unwrap();
    let secs = s.observation_samples() as f64 / ENV_FS + 0.01;
    sig.feed(&mut s, secs);
    assert!(s.is_done(), "not done after {secs} s");
    let fix = s.fix().unwrap();
    if quiet {
        return (fix, s.families());
    }
    for l in s.lines.iter() {
        if let Some(c) = l.normalised() {
            let v: std::vec::Vec<std::string::String> = c
                .iter()
                .map(|x| std::format!("{:5.1}", 10.0 * x.log10()))
                .collect();
            println!(
                "  {:?} blocks {} len {}: {}",
                l.family,
                l.valid,
                l.window.len(),
                v.join(" ")
            );
        }
    }
    println!(
        "nominal {nominal} true {:.4}: {fix:?}\n  {:?}",
        sig.shaft_hz,
        s.families()
    );
    (fix, s.families())
}

fn rel(fix: &SpeedFix, truth: f64) -> f64 {
    (f64::from(fix.shaft_hz) - truth).abs() / truth
}

/// Seeds 1..=5 of `sig`; every fix from `source` within `tol` of the truth.
fn check(nominal: f32, sig: Signal, source: SpeedSource, tol: f64) {
    for seed in 1..=5 {
        let (fix, _) = run(nominal, Signal { seed, ..sig });
        assert_eq!(fix.source, source, "seed {seed}: {fix:?}");
        assert!(rel(&fix, sig.shaft_hz) < tol, "seed {seed}: {fix:?}");
        assert!(fix.strength_db >= DEFAULT_MIN_STRENGTH_DB);
        assert_eq!(fix.kept, None);
    }
}

#[test]
fn outer_race_six_percent_slow() {
    let truth = 20.0 * 0.94;
    let mut sig = Signal::new(truth, f64::from(ratios().bpfo));
    sig.shaft_lines = (0.1, 0.0);
    check(20.0, sig, SpeedSource::OuterHarmonics, 0.003);
}

#[test]
fn inner_race_seven_percent_fast() {
    let truth = 20.0 * 1.07;
    let mut sig = Signal::new(truth, f64::from(ratios().bpfi));
    sig.modulation = 0.8;
    check(20.0, sig, SpeedSource::InnerHarmonics, 0.003);
}

#[test]
fn exactly_nominal() {
    // A clearer signal than the other cases (noise 0.1, lines ≈ 15–20 dB): the error
    // scales with the noise (docs/design.md).
    let mut sig = Signal::new(20.0, f64::from(ratios().bpfo));
    sig.noise = 0.1;
    check(20.0, sig, SpeedSource::OuterHarmonics, 0.002);
}

#[test]
fn shaft_lines_alone() {
    // 1× and 2× only (no fault), 4 % fast, at 10 Hz with a 6 s observation (the 1×
    // line needs 28 revolutions).
    let mut sig = Signal::new(10.4, 0.0);
    sig.shaft_lines = (0.05, 0.03);
    let mut cfg = SpeedConfig::new(10.0);
    cfg.observe_s = 6.0;
    let (fix, _) = run_cfg(cfg, sig, false);
    assert_eq!(fix.source, SpeedSource::ShaftLines);
    assert!(rel(&fix, 10.4) < 0.003, "{fix:?}");
    // With the default 2 s the shaft family has too few lines: nothing is claimed.
    let (fix, fam) = run(10.0, sig);
    assert_eq!(fix.source, SpeedSource::Nominal);
    assert!(fam[2].is_none());
}

#[test]
fn one_tone_cannot_move_the_speed() {
    // A strong fixed tone inside the 2× shaft line's span (e.g. mains), nothing else:
    // one line of one family, so the nominal speed is kept.
    for seed in 1..=5 {
        let mut sig = Signal::new(20.0, 0.0);
        sig.tone = (42.7, 0.2);
        sig.seed = seed;
        let (fix, _) = run(20.0, sig);
        assert_eq!(fix.source, SpeedSource::Nominal, "seed {seed}");
        assert_eq!(fix.shaft_hz, 20.0);
    }
    // The same tone next to an outer-race fault does not disturb it.
    let mut sig = Signal::new(19.0, f64::from(ratios().bpfo));
    sig.tone = (42.7, 0.2);
    check(20.0, sig, SpeedSource::OuterHarmonics, 0.003);
}

#[test]
fn garbage_input_does_not_panic() {
    let mut s = search(20.0);
    let mut rng = Lcg64(11);
    let specials = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MAX,
        -f32::MAX,
        0.0,
        1e30,
        -1e-30,
    ];
    let n = 2 * s.observation_samples() as usize;
    for i in 0..n {
        let e = if i % 7 == 0 {
            specials[(rng.uniform() * specials.len() as f64) as usize % specials.len()]
        } else {
            (rng.normal() * 1e20) as f32
        };
        s.push(e);
    }
    let fix = s.fix().unwrap();
    assert!(fix.shaft_hz.is_finite());
    assert_eq!(fix.source, SpeedSource::Nominal, "{fix:?}");
    // A silent stream: no evidence at all.
    let mut s = search(20.0);
    for _ in 0..s.observation_samples() {
        s.push(0.0);
    }
    assert_eq!(s.fix().unwrap().kept, Some(KeptBecause::NoEvidence));
    // Restart observes again.
    s.restart();
    assert!(!s.is_done());
    let secs = s.observation_samples() as f64 / ENV_FS + 0.01;
    Signal::new(20.0, f64::from(ratios().bpfo)).feed(&mut s, secs);
    assert_eq!(s.fix().unwrap().source, SpeedSource::OuterHarmonics);
}

#[test]
fn pure_noise_keeps_nominal() {
    for seed in 1..=20 {
        let mut sig = Signal::new(20.0, 0.0);
        sig.seed = seed;
        let (fix, _) = run(20.0, sig);
        assert_eq!(fix.source, SpeedSource::Nominal, "seed {seed}");
        assert_eq!(fix.shaft_hz, 20.0);
        assert_eq!(fix.kept, Some(KeptBecause::Weak));
    }
}

#[test]
fn bad_config_is_a_typed_error() {
    let r = ratios();
    let fs = ENV_FS as f32;
    let with = |f: &dyn Fn(&mut SpeedConfig)| {
        let mut c = SpeedConfig::new(20.0);
        f(&mut c);
        SpeedSearch::<16>::new(c, fs, r).err()
    };
    assert_eq!(
        with(&|c| c.nominal_hz = f32::NAN),
        Some(SpeedError::NominalHz)
    );
    assert_eq!(with(&|c| c.nominal_hz = 0.0), Some(SpeedError::NominalHz));
    assert_eq!(with(&|c| c.nominal_hz = -5.0), Some(SpeedError::NominalHz));
    assert_eq!(with(&|c| c.span = 1.0), Some(SpeedError::Span));
    assert_eq!(with(&|c| c.span = 0.25), Some(SpeedError::Span));
    assert_eq!(with(&|c| c.span = 0.0), Some(SpeedError::Span));
    assert_eq!(with(&|c| c.span = f32::NAN), Some(SpeedError::Span));
    assert_eq!(with(&|c| c.observe_s = 0.0), Some(SpeedError::ObserveS));
    assert_eq!(
        with(&|c| c.observe_s = f32::INFINITY),
        Some(SpeedError::ObserveS)
    );
    assert_eq!(
        with(&|c| c.min_strength_db = f32::NAN),
        Some(SpeedError::MinStrengthDb)
    );
    assert_eq!(
        with(&|c| c.observe_s = 0.05),
        Some(SpeedError::ObservationTooShort)
    );
    let c = SpeedConfig::new(20.0);
    let bad = FaultRatios {
        bpfo: f32::NAN,
        bpfi: 5.4,
    };
    assert_eq!(
        SpeedSearch::<16>::new(c, fs, bad).err(),
        Some(SpeedError::Ratios)
    );
    let zero = FaultRatios::from_frequencies(
        &Geometry::new(9, 7.94e-3, 39.04e-3, 0.0)
            .unwrap()
            .frequencies(0.0),
    );
    assert_eq!(
        SpeedSearch::<16>::new(c, fs, zero).err(),
        Some(SpeedError::Ratios)
    );
    assert_eq!(
        SpeedSearch::<16>::new(c, 0.0, r).err(),
        Some(SpeedError::EnvelopeRate)
    );
    assert_eq!(
        SpeedSearch::<16>::new(c, f32::NAN, r).err(),
        Some(SpeedError::EnvelopeRate)
    );
    assert_eq!(
        SpeedSearch::<16>::new(c, 500.0, r).err(),
        Some(SpeedError::EnvelopeRate)
    );
    assert_eq!(
        SpeedSearch::<4>::new(c, fs, r).err(),
        Some(SpeedError::Candidates)
    );
}

/// The accuracy docs/design.md states ("Accuracy on synthetic envelopes": 6205, 20 Hz
/// nominal, 2 s, 20 seeds per case, true speeds 0.90-1.10 of nominal): at noise σ 0.2 the
/// error is at most rms 0.17 %, worst 0.6 %; at σ 0.3 rms 0.32 %, worst 1.2 %; pure noise
/// keeps the nominal speed 120/120. The envelopes are seeded, so each figure is held to half
/// its last stated digit. A fault case's fix comes from its own family or keeps the nominal
/// speed (never a wrong family), and keeps it at most once in 20.
#[test]
fn accuracy_on_synthetic_envelopes_as_documented() {
    let bpfo = f64::from(ratios().bpfo);
    let bpfi = f64::from(ratios().bpfi);
    // (name, impulse rate ratio, modulation, noise σ, the family that must find it,
    // documented (rms, worst) error %)
    let cases = [
        (
            "outer",
            bpfo,
            0.0,
            0.3,
            SpeedSource::OuterHarmonics,
            (0.32, 1.2),
        ),
        (
            "outer",
            bpfo,
            0.0,
            0.2,
            SpeedSource::OuterHarmonics,
            (0.17, 0.6),
        ),
        (
            "inner",
            bpfi,
            0.8,
            0.3,
            SpeedSource::InnerHarmonics,
            (0.32, 1.2),
        ),
        (
            "inner",
            bpfi,
            0.8,
            0.2,
            SpeedSource::InnerHarmonics,
            (0.17, 0.6),
        ),
    ];
    let factors = [0.90, 0.94, 1.0, 1.03, 1.07, 1.10];
    let fix_at = |truth: f64, ratio: f64, m: f64, noise: f64, seed: u64| {
        let mut sig = Signal::new(truth, ratio);
        sig.modulation = m;
        sig.noise = noise;
        sig.seed = seed;
        run_cfg(SpeedConfig::new(20.0), sig, true).0
    };
    for (name, ratio, m, noise, family, (rms_doc, worst_doc)) in cases {
        for factor in factors {
            let truth = 20.0 * factor;
            let mut errs = std::vec::Vec::new();
            let mut kept = 0;
            for seed in 1..=20 {
                let fix = fix_at(truth, ratio, m, noise, seed);
                if fix.source == SpeedSource::Nominal {
                    kept += 1;
                    continue;
                }
                assert_eq!(fix.source, family, "{name} σ {noise} x{factor} seed {seed}");
                errs.push(100.0 * (f64::from(fix.shaft_hz) / truth - 1.0));
            }
            let worst = errs.iter().fold(0.0f64, |a, &e| a.max(e.abs()));
            let rms = libm::sqrt(errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64);
            println!(
                "{name} σ {noise} x{factor}: kept nominal {kept}/20, err rms {rms:.3} % worst {worst:.3} %"
            );
            assert!(
                kept <= 1,
                "{name} σ {noise} x{factor}: nominal kept {kept}/20"
            );
            assert!(
                rms <= rms_doc + 0.005 && worst <= worst_doc + 0.05,
                "{name} σ {noise} x{factor}: rms {rms:.3} %, worst {worst:.3} % (docs: {rms_doc} / {worst_doc} %)"
            );
        }
    }
    for factor in factors {
        for seed in 1..=20 {
            let fix = fix_at(20.0 * factor, 0.0, 0.0, 0.3, seed);
            assert_eq!(
                fix.source,
                SpeedSource::Nominal,
                "noise x{factor} seed {seed}"
            );
            assert_eq!(fix.shaft_hz, 20.0);
        }
    }
}

/// The sizes docs/design.md states ("Cost": `SpeedSearch<16>` 2 400 B, `<12>` 1 888 B), and
/// the observation the default 2 s gives at this envelope rate.
#[test]
fn sizes_and_cost() {
    let s = search(20.0);
    println!(
        "size_of SpeedSearch<16> {} B, <12> {} B; decimation {} (internal {:.0} Hz), {} bins, observation {} envelope samples",
        core::mem::size_of::<SpeedSearch<16>>(),
        core::mem::size_of::<SpeedSearch<12>>(),
        s.decimation(),
        ENV_FS / f64::from(s.decimation()),
        s.bins(),
        s.observation_samples(),
    );
    assert_eq!(core::mem::size_of::<SpeedSearch<16>>(), 2400);
    assert_eq!(core::mem::size_of::<SpeedSearch<12>>(), 1888);
    assert_eq!(s.bins(), 16 * 8, "16 candidates, 8 lines");
    // The default 2 s at 6.4 kHz is 12 800 envelope samples; the observation is the longest
    // line's whole blocks within it (12 719 here, 99.4 %), never more and not much less.
    let obs = s.observation_samples() as f64;
    assert!((0.98 * 2.0 * ENV_FS..=2.0 * ENV_FS).contains(&obs), "{obs}");
}
