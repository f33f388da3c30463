//! Why a plot could not be produced.

/// Why a plot could not be produced.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// Nothing finite to draw (empty input, or every sample NaN/infinite).
    #[error("nothing to plot: {0}")]
    NoData(String),
    /// The input is inconsistent (e.g. slices of different lengths).
    #[error("invalid plot input: {0}")]
    InvalidInput(String),
    /// The embedded font could not be registered with plotters.
    #[error("the embedded DejaVu Sans font could not be loaded")]
    Font,
    /// plotters (drawing or PNG encoding/writing) failed; its message.
    #[error("plotting failed: {0}")]
    Backend(String),
}

impl PlotError {
    /// Wraps any plotters error as [`PlotError::Backend`] (plotters' drawing errors borrow
    /// the backend, so only their message is kept).
    pub fn backend<E: std::fmt::Display>(e: E) -> Self {
        PlotError::Backend(e.to_string())
    }
}
