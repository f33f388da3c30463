//! PNG figures of the model's output (docs/model.md §3.1 and §9): the pulse structure of one
//! roller passage ([`plot_pulse`], Figure 5(b)-like) and the dual-impulse interval against
//! radial load ([`plot_interval_vs_load`], Figure 14(d)-like).
//!
//! Both are drawn with the chart kit [`spallgauge_plot`] (fonts, palette, axes, markers); its
//! line chart, series and error types are re-exported here for the model's other figures.

mod interval;
mod pulse;

pub use interval::{plot_interval_vs_load, plot_interval_vs_load_with_reference};
pub use pulse::{plot_pulse, EventMarks, PulseTrace};
pub use spallgauge_plot::{plot_lines, LineChart, PlotError, Series, VLine};
