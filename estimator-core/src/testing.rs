//! The test-signal kit every test uses: a damped-resonance impulse ([`ring`]), a
//! deterministic noise source ([`Lcg`]) and a train of dual impulses ([`DualImpulseTrain`]),
//! the synthetic vibration of a rolling element crossing a spall once per fault period.
//!
//! Each dual impulse is an *entry* event (the element drops into the spall and loses
//! compression) followed `interval_s` later by an *exit* impact (it strikes the far edge and
//! regains compression). The exit impact is the stronger event (docs/model.md §6, and on real
//! rigs): [`DualImpulseTrain::new`] makes the entry 0.8 of it. Both excite the same housing
//! resonance, by default NU1007's 2.8 kHz mode with τ = 0.2 ms.
//!
//! `no_std` and allocation-free like the rest of the crate: samples go into a caller's
//! buffer ([`DualImpulseTrain::fill`]), come from an iterator
//! ([`DualImpulseTrain::samples`]) or one at a time ([`DualImpulseTrain::sample`]). The
//! same parameters and seed give the same samples on every target.
//!
//! For tests of the table reader, [`reseal`] recomputes a table's CRC after its bytes were
//! edited, so that the edit reaches the checks behind the CRC.
//!
//! ```
//! use estimator_core::testing::{DualImpulseTrain, Noise};
//!
//! // 1 s at 20 kHz: an outer-race fault at BPFO 27.7 Hz, 1.5 ms between entry and exit.
//! let train = DualImpulseTrain {
//!     noise: Noise::Uniform(0.03),
//!     seed: 7,
//!     ..DualImpulseTrain::new(20_000.0, 1.0 / 27.711, 1.5e-3)
//! };
//! let mut x = [0.0f32; 20_000];
//! train.fill(&mut x);
//! assert_eq!(x[1234], train.sample(1234));
//! assert!(train.samples().take(20_000).eq(x.iter().copied()));
//! ```

use core::f64::consts::PI;

/// NU1007's housing mode, the default ring frequency (Hz).
pub const RING_HZ: f64 = 2800.0;
/// The default ring's decay time constant (s).
pub const TAU_S: f64 = 0.2e-3;
/// Default time of the first entry event (s): off the sample grid at the usual rates.
pub const PHASE_S: f64 = 0.37e-3;

/// A unit impulse response of a damped resonance at `freq_hz` with decay time constant
/// `tau_s`, struck at `t0_s`, at time `t_s`: zero before `t0_s`, then
/// `exp(−(t − t0)/τ) · sin(2π f (t − t0))`.
pub fn ring(t_s: f64, t0_s: f64, freq_hz: f64, tau_s: f64) -> f64 {
    if t_s < t0_s {
        0.0
    } else {
        let d = t_s - t0_s;
        libm::exp(-d / tau_s) * libm::sin(2.0 * PI * freq_hz * d)
    }
}

/// Deterministic noise of spectral quality: Knuth's 64-bit MMIX linear congruential
/// generator (`s ← 6364136223846793005·s + 1442695040888963407 mod 2⁶⁴`), for tests that read
/// a spectrum of the noise (the speed search), where the 32-bit [`Lcg`]'s short period and
/// weak low bits would show as structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lcg64(pub u64);

impl Lcg64 {
    const A: u64 = 6_364_136_223_846_793_005;
    const C: u64 = 1_442_695_040_888_963_407;

    /// Advance and return the new state.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(Self::A).wrapping_add(Self::C);
        self.0
    }

    /// Uniform in [0, 1), from the top 53 bits of one step.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Approximately normal, zero mean, unit variance: the sum of four
    /// [`uniform`](Self::uniform) draws, centred and scaled by √3.
    pub fn normal(&mut self) -> f64 {
        (0..4).map(|_| self.uniform()).sum::<f64>() * libm::sqrt(3.0) - 2.0 * libm::sqrt(3.0)
    }
}

/// Deterministic noise: the 32-bit linear congruential generator of *Numerical Recipes*
/// (`s ← 1664525·s + 1013904223 mod 2³²`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lcg(pub u32);

impl Lcg {
    const A: u32 = 1_664_525;
    const C: u32 = 1_013_904_223;

    /// Advance and return the new state.
    pub fn next_u32(&mut self) -> u32 {
        self.0 = self.0.wrapping_mul(Self::A).wrapping_add(Self::C);
        self.0
    }

    /// Uniform in [−0.5, 0.5), from the top 24 bits of one step.
    pub fn uniform(&mut self) -> f64 {
        f64::from(self.next_u32() >> 8) / f64::from(1u32 << 24) - 0.5
    }

    /// Approximately Gaussian, zero mean, standard deviation ≈ 1: the sum of four
    /// [`uniform`](Self::uniform) draws scaled by √3 (≈ 1.732).
    pub fn gauss(&mut self) -> f64 {
        let mut s = 0.0;
        for _ in 0..4 {
            s += self.uniform();
        }
        s * 1.732
    }

    /// Jump ahead `steps` steps in O(log steps) (the same state as calling
    /// [`next_u32`](Self::next_u32) `steps` times).
    pub fn skip(&mut self, steps: u64) {
        let (mut a, mut c) = (Self::A, Self::C);
        let (mut acc_a, mut acc_c) = (1u32, 0u32);
        let mut n = steps;
        while n > 0 {
            if n & 1 == 1 {
                acc_a = acc_a.wrapping_mul(a);
                acc_c = acc_c.wrapping_mul(a).wrapping_add(c);
            }
            c = a.wrapping_add(1).wrapping_mul(c);
            a = a.wrapping_mul(a);
            n >>= 1;
        }
        self.0 = acc_a.wrapping_mul(self.0).wrapping_add(acc_c);
    }
}

/// Additive white noise of a [`DualImpulseTrain`], drawn from its [`Lcg`], one draw (or
/// four) per sample in sample order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Noise {
    /// No noise (the generator is not advanced).
    None,
    /// `scale ·` [`Lcg::uniform`]: uniform in [−scale/2, scale/2).
    Uniform(f64),
    /// `sigma ·` [`Lcg::gauss`]: approximately Gaussian with standard deviation `sigma`.
    Gauss(f64),
}

impl Noise {
    /// Generator steps per sample.
    const fn draws(self) -> u64 {
        match self {
            Noise::None => 0,
            Noise::Uniform(_) => 1,
            Noise::Gauss(_) => 4,
        }
    }

    fn draw(self, rng: &mut Lcg) -> f64 {
        match self {
            Noise::None => 0.0,
            Noise::Uniform(scale) => scale * rng.uniform(),
            Noise::Gauss(sigma) => sigma * rng.gauss(),
        }
    }
}

/// Amplitude of each dual impulse (both events are scaled alike).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Modulation {
    /// Every pulse at amplitude 1.
    Constant,
    /// Load-zone modulation of a rotating ring (an inner-race fault):
    /// `floor + |cos(π · shaft_hz · t0)|^exponent` for a pulse starting at `t0`, one
    /// maximum per shaft revolution.
    LoadZone {
        /// Shaft rotation frequency (Hz).
        shaft_hz: f64,
        /// Amplitude outside the load zone.
        floor: f64,
        /// Sharpness of the load zone.
        exponent: f64,
    },
    /// Amplitude varying from pulse to pulse with the pulse number `j`:
    /// `base + depth · (0.5 + 0.5 · sin(j · step_rad))`, so some pulses are marginal.
    PerPulse {
        /// Smallest amplitude.
        base: f64,
        /// Range above `base`.
        depth: f64,
        /// Phase step per pulse (rad).
        step_rad: f64,
    },
}

impl Modulation {
    /// The amplitude of pulse number `j` (from 0) whose entry event is at `t0_s`.
    pub fn amplitude(self, j: f64, t0_s: f64) -> f64 {
        match self {
            Modulation::Constant => 1.0,
            Modulation::LoadZone {
                shaft_hz,
                floor,
                exponent,
            } => floor + libm::pow(libm::cos(PI * shaft_hz * t0_s).abs(), exponent),
            Modulation::PerPulse {
                base,
                depth,
                step_rad,
            } => base + depth * (0.5 + 0.5 * libm::sin(j * step_rad)),
        }
    }
}

/// A train of dual impulses, one every `period_s` (the fault period: 1/BPFO, 1/BPFI, …),
/// plus noise.
///
/// Sample `i` is at time `start_s + i / fs_hz`; pulse `j = 0, 1, …` has its entry event at
/// `t0 = j · period_s + phase_s` and its exit impact at `t0 + interval_s`, each a [`ring`]
/// at `ring_hz`, `tau_s`, weighted `entry_amp` and `exit_amp`, all scaled by the pulse's
/// [`Modulation`]. A sample sums the current and the previous pulse (the tail of the one
/// before is below 10⁻⁵⁰ at any realistic period). Build one with [`new`](Self::new) and
/// struct-update syntax.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualImpulseTrain {
    /// Sample rate (Hz).
    pub fs_hz: f64,
    /// Time between successive dual impulses (s).
    pub period_s: f64,
    /// Dual-impulse interval: entry event to exit impact (s).
    pub interval_s: f64,
    /// Time of the first entry event, before `start_s` is applied (s).
    pub phase_s: f64,
    /// Weight of the entry event.
    pub entry_amp: f64,
    /// Weight of the exit impact.
    pub exit_amp: f64,
    /// Resonance excited by both events (Hz).
    pub ring_hz: f64,
    /// Its decay time constant (s).
    pub tau_s: f64,
    /// Pulse-to-pulse amplitude.
    pub modulation: Modulation,
    /// Additive noise.
    pub noise: Noise,
    /// Initial state of the noise generator.
    pub seed: u32,
    /// Time of sample 0 (s): a later stretch of the same train.
    pub start_s: f64,
}

impl DualImpulseTrain {
    /// The default kit: exit impact 1.0, entry 0.8 of it, [`RING_HZ`], [`TAU_S`],
    /// [`PHASE_S`], constant amplitude, no noise, seed 0, starting at t = 0.
    pub const fn new(fs_hz: f64, period_s: f64, interval_s: f64) -> Self {
        Self {
            fs_hz,
            period_s,
            interval_s,
            phase_s: PHASE_S,
            entry_amp: 0.8,
            exit_amp: 1.0,
            ring_hz: RING_HZ,
            tau_s: TAU_S,
            modulation: Modulation::Constant,
            noise: Noise::None,
            seed: 0,
            start_s: 0.0,
        }
    }

    /// The noise-free signal at sample `i`.
    pub fn clean(&self, i: usize) -> f64 {
        let t = self.start_s + i as f64 / self.fs_hz;
        let k = libm::floor(t / self.period_s);
        let mut x = 0.0;
        for j in [k - 1.0, k] {
            if j < 0.0 {
                continue;
            }
            let t0 = j * self.period_s + self.phase_s;
            let a = self.modulation.amplitude(j, t0);
            x += a
                * (self.entry_amp * ring(t, t0, self.ring_hz, self.tau_s)
                    + self.exit_amp * ring(t, t0 + self.interval_s, self.ring_hz, self.tau_s));
        }
        x
    }

    /// Sample `i`, noise included (the noise generator jumps ahead to it: O(log i)).
    pub fn sample(&self, i: usize) -> f32 {
        let mut rng = Lcg(self.seed);
        rng.skip((i as u64).wrapping_mul(self.noise.draws()));
        (self.clean(i) + self.noise.draw(&mut rng)) as f32
    }

    /// Samples 0, 1, … without end (`.take(n)` them).
    pub fn samples(&self) -> Samples {
        Samples {
            train: *self,
            rng: Lcg(self.seed),
            next: 0,
        }
    }

    /// Write samples `0..out.len()` into `out`.
    pub fn fill(&self, out: &mut [f32]) {
        for (o, s) in out.iter_mut().zip(self.samples()) {
            *o = s;
        }
    }
}

/// The samples of a [`DualImpulseTrain`] in order, from [`DualImpulseTrain::samples`].
#[derive(Debug, Clone)]
pub struct Samples {
    train: DualImpulseTrain,
    rng: Lcg,
    next: usize,
}

impl Iterator for Samples {
    type Item = f32;

    fn next(&mut self) -> Option<f32> {
        let x = self.train.clean(self.next) + self.train.noise.draw(&mut self.rng);
        self.next = self.next.wrapping_add(1);
        Some(x as f32)
    }
}

/// CRC-32/ISO-HDLC (zlib), the table format's checksum (`docs/table-format.md` §6).
const TABLE_CRC32: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// Re-seal an edited table: recompute the CRC-32 over `bytes[..total_len − 4]` and store it
/// little-endian in the four bytes before `total_len`, where `total_len` is the length the
/// preamble states (bytes 6..10, little-endian `u32`; `docs/table-format.md`).
///
/// Where the bytes are too short for a preamble, or the stated length is below 14 (preamble
/// and CRC) or beyond the bytes, nothing is written: the reader rejects such bytes before it
/// looks at the CRC. On an unedited preamble `total_len` is the table's length, so the CRC
/// is the trailing four bytes.
///
/// ```
/// use estimator_core::table::{Table, TableError};
/// use estimator_core::testing::reseal;
///
/// let mut b = [0u8; 14];
/// b[..6].copy_from_slice(b"SPGT\x01\x00");
/// b[6..10].copy_from_slice(&14u32.to_le_bytes());
/// assert!(matches!(Table::from_bytes(&b), Err(TableError::CrcMismatch { .. })));
/// reseal(&mut b);
/// assert!(!matches!(Table::from_bytes(&b), Err(TableError::CrcMismatch { .. })));
/// ```
pub fn reseal(bytes: &mut [u8]) {
    let Some(&[a, b, c, d]) = bytes.get(6..10) else {
        return;
    };
    let total = u32::from_le_bytes([a, b, c, d]) as usize;
    if total < 14 || total > bytes.len() {
        return;
    }
    let (body, rest) = bytes.split_at_mut(total - 4);
    let crc = TABLE_CRC32.checksum(body);
    if let Some(slot) = rest.get_mut(..4) {
        slot.copy_from_slice(&crc.to_le_bytes());
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::indexing_slicing)]
    use super::*;

    #[test]
    fn skip_matches_stepping() {
        for seed in [0u32, 7, 42, 12_345, u32::MAX] {
            let mut stepped = Lcg(seed);
            for n in 0..300u64 {
                let mut jumped = Lcg(seed);
                jumped.skip(n);
                assert_eq!(jumped, stepped, "seed {seed}, {n} steps");
                stepped.next_u32();
            }
        }
    }

    #[test]
    fn sample_fill_and_iterator_agree() {
        for noise in [Noise::None, Noise::Uniform(0.03), Noise::Gauss(0.08)] {
            let train = DualImpulseTrain {
                noise,
                seed: 9,
                modulation: Modulation::PerPulse {
                    base: 0.3,
                    depth: 0.7,
                    step_rad: 1.7,
                },
                start_s: 0.25,
                ..DualImpulseTrain::new(48_000.0, 1.0 / 27.711, 0.9e-3)
            };
            let mut x = [0.0f32; 3000];
            train.fill(&mut x);
            assert!(train.samples().take(x.len()).eq(x.iter().copied()));
            for i in [0, 1, 17, 1000, 2999] {
                assert_eq!(train.sample(i).to_bits(), x[i].to_bits(), "{noise:?} {i}");
            }
        }
    }

    #[test]
    fn exit_impact_is_the_stronger_event() {
        // Peaks of the first pulse's entry and exit rings, well apart (5 ms interval).
        let train = DualImpulseTrain::new(200_000.0, 0.1, 5e-3);
        let peak = |from_s: f64, to_s: f64| {
            let (a, b) = ((from_s * 200_000.0) as usize, (to_s * 200_000.0) as usize);
            (a..b).map(|i| train.sample(i).abs()).fold(0.0f32, f32::max)
        };
        let entry = peak(0.0, 4e-3);
        let exit = peak(5e-3, 9e-3);
        assert!((entry / exit - 0.8).abs() < 0.01, "{entry} {exit}");
        assert_eq!(train.sample(0), 0.0);
    }
}
