//! A compressed month streamed at full rate (issue 34): the kit's model tiles of a spall
//! growing 0.5 → 1.4 mm, daily shifts of load and speed told as firmware would (a load
//! signal, a jittering tachometer), the sensor chain's gain drifting ±4 dB, and each day's
//! knocks and dropouts, through one estimator, every estimate checked against the truth of
//! its moment in constant memory (docs/scenarios.md, "A 30-day stream";
//! `cargo run --release -p spallgauge-tests --example soak -- --days 30`).

pub mod plan;
pub mod signal;
pub mod stream;
pub mod tally;
