//! # spallgauge-plot
//!
//! The chart kit the host crates draw their PNG figures with: the embedded fonts and the
//! palette ([`style`]), tick labels and axis ranges ([`axes`]), marker shapes ([`marker`]), a
//! generic line chart ([`plot_lines`]), the error type ([`PlotError`]) and the one-sided
//! amplitude spectrum such charts show ([`amplitude_spectrum`]).
//!
//! It knows nothing of the bearing model or of the estimator: `table-gen` draws its model
//! figures and `firmware-sim` its run figures with it.
//!
//! Text is rendered with an embedded DejaVu Sans font (`assets/`, Bitstream Vera licence)
//! through plotters' pure-Rust `ab_glyph` backend, so plots work on a machine without
//! fontconfig or any system font. Non-finite samples are skipped; data with nothing finite to
//! draw gives [`PlotError::NoData`] instead of a panic.
//!
//! ```
//! let fs_hz = 1000.0;
//! let x: Vec<f64> = (0..1000)
//!     .map(|i| 3.0 * (std::f64::consts::TAU * 50.0 * i as f64 / fs_hz).sin())
//!     .collect();
//! let spec = spallgauge_plot::amplitude_spectrum(&x, fs_hz);
//! let (f, a) = spec.iter().copied().max_by(|p, q| p.1.total_cmp(&q.1)).unwrap();
//! assert_eq!(f, 50.0);
//! assert!((a - 3.0).abs() < 0.01);
//! ```

pub mod axes;
mod error;
mod lines;
pub mod marker;
mod spectrum;
pub mod style;

pub use error::PlotError;
pub use lines::{plot_lines, LineChart, Series, VLine};
pub use spectrum::amplitude_spectrum;

#[cfg(any(test, feature = "testing"))]
pub mod testing;
