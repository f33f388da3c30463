//! Arithmetic the firmware build needs to be panic-free and cheap: a clamp that cannot
//! panic, a slice copy without a length assertion, and the square root in one instruction
//! where the FPU has one.
//!
//! `f32::clamp` and `f64::clamp` assert `min <= max` (and that neither is NaN); with bounds
//! known only at run time the compiler keeps that check, and with it a panic path in the
//! image. `copy_from_slice` likewise asserts equal lengths. `libm::sqrtf` is a software
//! routine on ARM (libm has no ARM path), ≈ 20 instructions per envelope sample on an M4F;
//! `vsqrt.f32` is one. Both round correctly (IEEE 754), so the results are the same bits.

/// `x` limited to `[lo, hi]`: the same value as `x.clamp(lo, hi)` wherever that does not
/// panic (a NaN `x` stays NaN); with `lo > hi` or a NaN bound, whichever bound `x` crosses.
#[inline]
pub fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// Copy `src` into the start of `dst`, as far as both reach (no length assertion).
#[inline]
pub fn copy(dst: &mut [f32], src: &[f32]) {
    dst.iter_mut().zip(src).for_each(|(d, s)| *d = *s);
}

/// `x` if it is finite, else `None`: the gate before a filter's state, which a NaN or an
/// infinity would never leave.
#[inline(always)]
pub fn finite(x: f32) -> Option<f32> {
    x.is_finite().then_some(x)
}

/// Square root, correctly rounded: `vsqrt.f32` on ARM with a hardware FPU.
#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[inline]
#[allow(unsafe_code)]
pub fn sqrtf(x: f32) -> f32 {
    let r: u32;
    // The value travels in a core register (`sreg` operands need the `vfp2` feature, which
    // this single-precision target does not name), through s14, which the asm declares
    // clobbered by writing it as an operand.
    // SAFETY: FPU instructions on registers only; no memory, stack or flags are touched.
    unsafe {
        core::arch::asm!(
            "vmov s14, {x}",
            "vsqrt.f32 s14, s14",
            "vmov {r}, s14",
            x = in(reg) x.to_bits(),
            r = lateout(reg) r,
            out("s14") _,
            options(pure, nomem, nostack, preserves_flags)
        );
    }
    f32::from_bits(r)
}

/// Square root, correctly rounded (`libm::sqrtf`: an SSE instruction on x86-64).
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
#[inline]
pub fn sqrtf(x: f32) -> f32 {
    libm::sqrtf(x)
}

/// `acc.min(x)` for a running minimum `acc` that is never NaN (a NaN `x` is ignored, as
/// [`f32::min`] does): one compare and select, where `f32::min` on an FPU without `vminnm`
/// (the Cortex-M4F's FPv4) checks both operands for NaN first (three compares).
#[inline(always)]
pub fn min_of(acc: f32, x: f32) -> f32 {
    if x < acc {
        x
    } else {
        acc
    }
}

/// `acc.max(x)` for a running maximum `acc` that is never NaN (see [`min_of`]).
#[inline(always)]
pub fn max_of(acc: f32, x: f32) -> f32 {
    if x > acc {
        x
    } else {
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamp_matches_the_standard_one() {
        for x in [
            -3.0f32,
            -0.5,
            0.0,
            0.25,
            0.5,
            7.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ] {
            assert_eq!(clamp(x, -0.5, 0.5).to_bits(), x.clamp(-0.5, 0.5).to_bits());
        }
        assert!(clamp(f32::NAN, 0.0, 1.0).is_nan());
        // Where the standard one panics, this one answers.
        assert_eq!(clamp(2.0, 1.0, 0.0), 0.0);
        assert_eq!(clamp(0.5, f32::NAN, 1.0), 0.5);
    }

    #[test]
    fn copy_stops_at_the_shorter() {
        let mut d = [0.0f32; 3];
        copy(&mut d, &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(d, [1.0, 2.0, 3.0]);
        copy(&mut d, &[9.0]);
        assert_eq!(d, [9.0, 2.0, 3.0]);
    }

    #[test]
    fn sqrtf_is_correctly_rounded() {
        for x in [0.0f32, 1.0, 2.0, 1e-30, 3.4e38, 0.1, 12345.678] {
            let r = sqrtf(x);
            assert_eq!(
                r.to_bits(),
                (libm::sqrt(f64::from(x)) as f32).to_bits(),
                "{x}"
            );
        }
        assert!(sqrtf(-1.0).is_nan());
    }
}
