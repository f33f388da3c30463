//! [`Real`]: the float type a table lookup computes in.
//!
//! The lookup (`lookup.rs`) is written once, over `Real`. Host tools look up in `f64`, the
//! reference. The estimator looks up in `f32`: on a Cortex-M4F `f32` is the FPU's and `f64` is
//! a software routine of 50–150 instructions per operation, and the lookup is most of
//! [`Estimator::estimate`](crate::estimator::Estimator::estimate). `f32` keeps 24 bits: a
//! size of a few mm to within about 1e-10 m, far inside the table's own quantisation of
//! `e` (its `resolution_m`, 1e-12 … 1e-5 m; 0.032–0.128 µm in the shipped tables, which
//! round to half of it). Test `f32_lookup_is_the_f64_lookup_to_a_twentieth_of_the_resolution`
//! bounds the difference over every shipped table (the worst is 0.016 of a resolution).
//!
//! The axes and the resolution are stored as `f64` and rounded to `R` when read. Rounding
//! is monotone, so a rounded axis is still non-decreasing; two nodes closer than `f32`'s
//! precision may round to one value, which the lookup treats as a zero-width step (weight 0)
//! rather than dividing by zero.

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Sub};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// `f32` or `f64`: the precision of a table lookup ([`Table::at`](super::Table::at)).
pub trait Real:
    Copy
    + PartialOrd
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + sealed::Sealed
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 0.5.
    const HALF: Self;
    /// 2.
    const TWO: Self;
    /// Positive infinity.
    const INFINITY: Self;
    /// `x` rounded to this type (to nearest).
    fn from_f64(x: f64) -> Self;
    /// `x` in this type (exact).
    fn from_f32(x: f32) -> Self;
    /// `self` as `f64` (exact).
    fn to_f64(self) -> f64;
    /// `self` rounded to `f32` (to nearest).
    fn to_f32(self) -> f32;
    /// Neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// The larger of the two (the other if one is NaN), as `f64::max`.
    fn max(self, other: Self) -> Self;
    /// The smaller of the two (the other if one is NaN), as `f64::min`.
    fn min(self, other: Self) -> Self;
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const HALF: Self = 0.5;
    const TWO: Self = 2.0;
    const INFINITY: Self = f64::INFINITY;
    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn from_f32(x: f32) -> Self {
        f64::from(x)
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn to_f32(self) -> f32 {
        self as f32
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const HALF: Self = 0.5;
    const TWO: Self = 2.0;
    const INFINITY: Self = f32::INFINITY;
    #[inline]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn from_f32(x: f32) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        f32::max(self, other)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        f32::min(self, other)
    }
}
