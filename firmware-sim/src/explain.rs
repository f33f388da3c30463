//! One sentence, for a user, on why a run gives no size (or only a bound): [`explain`].

use estimator_core::estimator::{InputProblem, Status};

use crate::report::{RunReport, RunStatus};
use crate::run::MIN_RESOLVED_SAMPLES;

/// Why the report gives no size, in one sentence from its status and the numbers behind it;
/// `None` where the status is `ok` (a size is given).
///
/// * `interval_unresolved`: the dual impulse spans fewer than 5 samples at this rate (or is
///   shorter than the envelope band resolves);
/// * `inconsistent`: how much the intervals scatter, against the accepted 15 %;
/// * `unpaired`: how many pulses have no second impulse;
/// * `outside_table`, `below_detection_limit`: the table lookup's own message (it names the
///   axis and the value), else what the bound means;
/// * `ambiguous`: two candidate entry events;
/// * `stale`: no pulse timed within the freshness bound, the last size is not current;
/// * `below_resolution`, `band_limited`: the band's resolution, or why it cannot time the
///   entry; `weak_entry`: a weak entry at a spacing a smaller pit would also show;
/// * `capture_too_short`, `measuring`, `no_fault_found`, `input_problem`: what is missing.
pub fn explain(r: &RunReport) -> Option<String> {
    let fs = r.fs_hz;
    let mm = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |x| format!("{x:.3} mm"));
    let db = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |x| format!("{x:.1} dB"));
    let ms = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |x| format!("{:.3} ms", x * 1e3));
    let s = match r.status {
        RunStatus::Estimator(Status::Ok) => return None,
        RunStatus::IntervalUnresolved => {
            let crossing = r
                .detection_limit_crossing_samples
                .filter(|n| *n < MIN_RESOLVED_SAMPLES);
            match (crossing, r.interval_samples) {
                (Some(n), _) => format!(
                    "the dual impulse spans fewer than {MIN_RESOLVED_SAMPLES:.0} samples at {fs:.0} Hz: \
                     a fault at the detection limit ({}) is crossed in {n:.1} samples, one sample is worth {:.3} mm",
                    mm(r.detection_limit_mm),
                    r.size_per_sample_mm
                ),
                (None, Some(n)) if n < MIN_RESOLVED_SAMPLES => format!(
                    "the dual impulse spans fewer than {MIN_RESOLVED_SAMPLES:.0} samples at {fs:.0} Hz \
                     (measured {n:.1} samples)"
                ),
                (None, _) => format!(
                    "the measured interval ({}) is shorter than the demodulation band resolves ({:.3} ms)",
                    r.interval_s
                        .map_or_else(|| "-".to_string(), |t| format!("{:.3} ms", t * 1e3)),
                    r.resolution_s * 1e3
                ),
            }
        }
        RunStatus::Estimator(Status::Inconsistent) => {
            let limit = 100.0 * r.max_interval_cv;
            match (r.interval_spread_s, r.interval_s) {
                (Some(sd), Some(t)) if t > 0.0 => format!(
                    "intervals scatter by {:.1} % (> {limit:.0} %): the pairs mix the dual impulse with ringing, \
                     so their median is no size",
                    100.0 * sd / t
                ),
                _ => format!("intervals scatter by more than {limit:.0} %: their median is no size"),
            }
        }
        RunStatus::Estimator(Status::Unpaired) => format!(
            "{} of {} pulses have no second impulse: the two impulses are not resolved in this signal",
            r.unpaired_pulses, r.pulses
        ),
        RunStatus::Estimator(Status::OutsideTable) => match (&r.lookup_error, r.size_mm) {
            (Some(e), _) => format!("outside the table: {e}"),
            (None, Some(_)) => format!(
                "the interval is longer than that of the table's largest size: the fault is at least {}",
                mm(r.size_mm)
            ),
            (None, None) => "outside the table (load, speed or interval)".to_string(),
        },
        RunStatus::Estimator(Status::BelowDetectionLimit) => match &r.lookup_error {
            Some(e) => format!("below the detection limit: {e}"),
            None => format!(
                "the interval is shorter than that of the smallest measurable size ({}) at this load and speed: \
                 the fault is at most {}",
                mm(r.detection_limit_mm),
                mm(r.size_mm)
            ),
        },
        RunStatus::Estimator(Status::Ambiguous) => "the averaged pulse shows two candidate entry events of similar prominence \
                        before the impact: which one is the fault's entry is not clear, so no size is given"
            .to_string(),
        RunStatus::Estimator(Status::BelowResolution) => format!(
            "the interval is shorter than the band resolves ({}): what was paired may be the impact's \
             own rise, the fault is at most {}",
            ms(r.band_resolution_s),
            mm(r.size_high_mm)
        ),
        RunStatus::Estimator(Status::BandLimited) => format!(
            "the band's lower edge is too slow for this fault's unloading (fewer than {:.1} cycles while \
             the element rolls compressed in the spall): the entry reads early by up to {}, so the size \
             lies within {} – {} and no size is given",
            estimator_core::estimator::MIN_BAND_CYCLES,
            ms(r.timing_bias_s),
            mm(r.size_low_mm),
            mm(r.size_high_mm)
        ),
        RunStatus::Estimator(Status::WeakEntry) => format!(
            "the entry is weak and the interval, read as an arc length ({}), is below the table's \
             detection limit ({}): a pit too small to unload the element shows such a pair too, so \
             the fault is at most {}",
            mm(r.naive_size_mm),
            mm(r.detection_limit_mm),
            mm(r.size_high_mm)
        ),
        RunStatus::Estimator(Status::CaptureTooShort) => format!(
            "the pulse capture is too short for the dual impulse of the table's largest size at {:.2} Hz \
             and {fs:.0} Hz sampling, even in cells of 64 samples: such a fault would pair with ringing, \
             so no size is given",
            r.shaft_hz
        ),
        RunStatus::Estimator(Status::Stale) => format!(
            "no pulse was timed for longer than the freshness bound: the last size ({}) is not a reading of the present",
            mm(r.size_mm)
        ),
        RunStatus::Estimator(Status::NotConfigured) => {
            "the estimator was never configured, so it processed no sample".to_string()
        }
        RunStatus::Estimator(Status::Measuring) => format!(
            "not enough intervals yet: {} kept from {} pulses ({} unpaired), {} needed",
            r.pulses_used, r.pulses, r.unpaired_pulses, r.min_pulses
        ),
        RunStatus::Estimator(Status::NoFaultFound) => format!(
            "no fault frequency stands out in the envelope spectrum (SNR at BPFO {}, at BPFI {})",
            db(r.snr_bpfo_db),
            db(r.snr_bpfi_db)
        ),
        RunStatus::Estimator(Status::InputProblem(_)) => match r.input_problem {
            Some(InputProblem::NonFinite) => format!(
                "the input has non-finite samples ({} of {})",
                r.nonfinite_samples, r.samples
            ),
            Some(InputProblem::Clipping) => format!(
                "the input is clipped ({} of {} samples at the clip level)",
                r.clipped_samples, r.samples
            ),
            Some(InputProblem::Silent) => "the input is silent (a flat or stuck signal)".to_string(),
            None => "input problem".to_string(),
        },
    };
    Some(s)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use estimator_core::estimator::{FaultSelect, InputProblem, Status};
    use estimator_core::table::FaultKind;

    use super::explain;
    use crate::report::{
        FaultFinding, LoadSource, RunReport, RunStatus, SpeedOrigin, SpeedProvenance, TableInfo,
    };

    fn report(status: Status) -> RunReport {
        report_as(RunStatus::Estimator(status))
    }

    fn report_as(status: RunStatus) -> RunReport {
        RunReport {
            recording: "r.mat".into(),
            signal: "x".into(),
            table: TableInfo {
                file: "t.tbl".into(),
                name: "t".into(),
                format_version: 1,
                model_version: 1,
                crc32: "00000000".into(),
            },
            fs_hz: 12_000.0,
            fs_source: crate::report::FsSource::Given,
            why: None,
            file_fs_hz: None,
            shaft_hz: 30.0,
            speed_source: SpeedProvenance {
                origin: SpeedOrigin::Given,
                nominal_hz: 30.0,
                fix: None,
            },
            load_n: 200.0,
            load_source: LoadSource::Given,
            load_known: true,
            conditions: None,
            trace: None,
            fault_select: FaultSelect::Auto,
            fault_kind: FaultFinding::Kind(FaultKind::Outer),
            status,
            estimator_status: match status {
                RunStatus::Estimator(s) => s,
                RunStatus::IntervalUnresolved => Status::Ok,
            },
            input_problem: None,
            interval_s: Some(1e-3),
            interval_spread_s: Some(0.26e-3),
            interval_samples: Some(12.0),
            resolution_s: 5.0 / 12_000.0,
            entry_prominence: Some(0.05),
            band_resolution_s: Some(0.2e-3),
            timing_bias_s: Some(0.05e-3),
            size_mm: None,
            size_low_mm: None,
            size_high_mm: None,
            load_range_n: None,
            size_at_load_range_mm: None,
            detection_limit_mm: Some(0.1),
            detection_limit_crossing_samples: Some(2.1),
            size_per_sample_mm: 0.048,
            surface_speed_m_s: 0.6,
            naive_size_mm: Some(0.6),
            lookup_error: None,
            min_pulses: 8,
            max_interval_cv: 0.15,
            pulses_used: 3,
            pulses: 40,
            unpaired_pulses: 31,
            bpfo_hz: 107.0,
            bpfi_hz: 162.0,
            snr_bpfo_db: Some(2.0),
            snr_bpfi_db: None,
            capture_cell_samples: 1,
            spectrum_blocks: 1,
            band_cycles: None,
            band_hz: None,
            estimator_ram_bytes: 1,
            block: 512,
            samples: 1000,
            nonfinite_samples: 0,
            clipped_samples: 0,
            plots: Vec::new(),
        }
    }

    #[test]
    fn one_sentence_per_status() {
        assert_eq!(explain(&report(Status::Ok)), None);
        let w = |s: Status| explain(&report(s)).unwrap();
        let unresolved = explain(&report_as(RunStatus::IntervalUnresolved)).unwrap();
        assert!(unresolved.starts_with("the dual impulse spans fewer than 5 samples at 12000 Hz"));
        assert!(unresolved.contains("2.1 samples"));
        assert!(w(Status::Inconsistent).starts_with("intervals scatter by 26.0 % (> 15 %)"));
        assert!(w(Status::Unpaired).starts_with("31 of 40 pulses have no second impulse"));
        assert!(w(Status::Measuring).contains("3 kept from 40 pulses"));
        assert!(w(Status::NotConfigured).contains("never configured"));
        assert!(w(Status::NoFaultFound).contains("BPFO 2.0 dB"));
        assert!(w(Status::CaptureTooShort).contains("30.00 Hz"));
        assert!(w(Status::Ambiguous).contains("two candidate entry events"));
        assert!(w(Status::Stale).contains("freshness bound"));
        let mut r = report(Status::OutsideTable);
        r.lookup_error = Some("speed 40 Hz outside the table's range [1, 30] Hz".into());
        assert_eq!(
            explain(&r).unwrap(),
            "outside the table: speed 40 Hz outside the table's range [1, 30] Hz"
        );
        let mut r = report(Status::InputProblem(InputProblem::Clipping));
        r.input_problem = Some(InputProblem::Clipping);
        r.clipped_samples = 7;
        assert!(explain(&r).unwrap().contains("7 of 1000 samples"));
        let mut r = report_as(RunStatus::IntervalUnresolved);
        r.detection_limit_crossing_samples = Some(9.0);
        r.interval_samples = Some(3.5);
        assert!(explain(&r).unwrap().contains("measured 3.5 samples"));
    }
}
