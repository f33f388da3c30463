//! The report of a run: the estimate, the harness's resolution checks, the size over the
//! load's range and what the run was given, as [`RunReport`] (`--json`'s object).

use estimator_core::estimator::{Estimate, Status};
use estimator_core::table::Table;

use super::setup::Settings;
use super::{load_range, resolution, FirmwareEstimator, RunOptions};
use crate::report::{FaultFinding, FsSource, RunReport, SpeedProvenance, TableInfo};

/// What the report names the input by.
#[derive(Debug, Clone)]
pub(super) struct Named {
    /// The recording (a path, or `-` for stdin).
    pub recording: String,
    /// The signal read from it.
    pub signal: String,
    /// Where the sampling rate came from.
    pub fs_source: FsSource,
    /// The rate the file states, Hz, where it states one.
    pub file_fs_hz: Option<f64>,
}

/// The report on `e`, the estimate after the stream, made with `settings` and `table`, the
/// load in use at the end `load_n`, N.
pub(super) fn report(
    opts: &RunOptions,
    named: &Named,
    settings: &Settings,
    table: &Table<'_>,
    e: &Estimate,
    load_n: f64,
) -> RunReport {
    let fs_hz = settings.fs_hz;
    // The speed in use from here on: the refined one where the signal gave it.
    let shaft_hz = f64::from(e.shaft_hz);
    let res = resolution::check(e, table, fs_hz, shaft_hz, load_n);
    let load_range = if res.unresolved {
        None
    } else {
        load_range::sizes(
            settings.load_source,
            opts.load_range_n,
            e,
            table,
            &settings.loads,
            shaft_hz,
        )
    };
    let surface_speed = res.surface_speed_m_s;
    let freqs = table.geometry().frequencies(shaft_hz);
    let keep_size = !res.unresolved;
    let mm = |x: Option<f32>| x.filter(|_| keep_size).map(|v| f64::from(v) * 1e3);
    let band = Band::of(e, fs_hz, surface_speed);
    let mut r = RunReport {
        recording: named.recording.clone(),
        signal: named.signal.clone(),
        table: TableInfo {
            file: opts.table.display().to_string(),
            name: table.bearing_name().to_string(),
            format_version: table.format_version(),
            model_version: table.model_version(),
            crc32: format!("{:08x}", table.crc32()),
        },
        fs_hz,
        fs_source: named.fs_source,
        file_fs_hz: named.file_fs_hz,
        shaft_hz,
        speed_source: SpeedProvenance {
            origin: settings.speed_origin,
            nominal_hz: settings.nominal_hz,
            fix: e.speed_fix,
        },
        load_n,
        load_source: settings.load_source,
        load_known: settings.load_source.is_known(),
        conditions: opts.conditions.as_ref().map(|p| p.display().to_string()),
        trace: None,
        fault_select: opts.fault,
        fault_kind: FaultFinding::of(e),
        status: res.status,
        why: None,
        estimator_status: e.status,
        input_problem: match e.status {
            Status::InputProblem(p) => Some(p),
            _ => None,
        },
        interval_s: e.interval_s.map(f64::from),
        interval_spread_s: e.interval_spread_s.map(f64::from),
        interval_samples: e.interval_s.map(|t| f64::from(t) * fs_hz),
        resolution_s: res.resolution_s,
        entry_prominence: e.entry_prominence.map(f64::from),
        band_resolution_s: band.resolution_s,
        timing_bias_s: band.timing_bias_s,
        size_mm: mm(e.size_m),
        size_low_mm: mm(e.size_low_m),
        size_high_mm: mm(e.size_high_m),
        load_range_n: load_range.map(|(r, _)| [r.0, r.1]),
        size_at_load_range_mm: load_range.map(|(_, s)| [s.0, s.1]),
        detection_limit_mm: res.detection_limit_m.map(|l| l * 1e3),
        detection_limit_crossing_samples: res.limit_crossing_samples,
        size_per_sample_mm: surface_speed / fs_hz * 1e3,
        surface_speed_m_s: surface_speed,
        naive_size_mm: e.interval_s.map(|t| f64::from(t) * surface_speed * 1e3),
        lookup_error: e.lookup_error.map(|l| l.to_string()),
        min_pulses: settings.min_pulses,
        max_interval_cv: settings.max_interval_cv,
        pulses_used: e.pulses_used,
        pulses: e.counters.pulses,
        unpaired_pulses: e.counters.unpaired_pulses,
        bpfo_hz: freqs.bpfo_hz,
        bpfi_hz: freqs.bpfi_hz,
        snr_bpfo_db: e.evidence.outer_snr_db.map(f64::from),
        snr_bpfi_db: e.evidence.inner_snr_db.map(f64::from),
        capture_cell_samples: e.capture_cell_samples,
        spectrum_blocks: e.evidence.blocks,
        band_hz: e.band_hz.map(|(a, b)| [f64::from(a), f64::from(b)]),
        band_cycles: band.cycles,
        estimator_ram_bytes: std::mem::size_of::<FirmwareEstimator<'static>>(),
        block: opts.block,
        samples: e.counters.samples,
        nonfinite_samples: e.counters.nonfinite_samples,
        clipped_samples: e.counters.clipped_samples,
        plots: Vec::new(),
    };
    r.why = crate::explain::explain(&r);
    r
}

/// What the band in use can time.
struct Band {
    /// Shortest interval it resolves, s (at the capture's rate).
    resolution_s: Option<f64>,
    /// Systematic timing uncertainty of the entry in it, s.
    timing_bias_s: Option<f64>,
    /// Its lower edge's cycles over the unloading for the size given.
    cycles: Option<f64>,
}

impl Band {
    fn of(e: &Estimate, fs_hz: f64, surface_speed_m_s: f64) -> Band {
        Band {
            resolution_s: e
                .band_hz
                // At the capture's rate: a long capture resolves whole cells.
                .map(|b| {
                    let rate = fs_hz as f32 / e.capture_cell_samples.max(1) as f32;
                    f64::from(estimator_core::estimator::resolution_s(rate, b))
                }),
            timing_bias_s: e.band_hz.map(|b| {
                f64::from(estimator_core::estimator::timing_bias_s(
                    b,
                    e.status == Status::BandLimited,
                ))
            }),
            cycles: e
                .band_hz
                .zip(e.size_m)
                .zip(e.interval_s)
                .map(|(((low, _), s), t)| {
                    f64::from(low) * (f64::from(s) / surface_speed_m_s - f64::from(t))
                }),
        }
    }
}
