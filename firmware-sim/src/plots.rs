//! Host-side plots of a run (PNG via the chart kit [`spallgauge_plot`]).
//!
//! These are computed on the host from the whole recording, for accuracy rather than cost:
//!
//! * `envelope_spectrum.png`: FFT band-pass in the estimator's chosen band and analytic
//!   (Hilbert) envelope in one step, then the kit's amplitude spectrum of the envelope (a
//!   sinusoid of amplitude A reads A, [`spallgauge_plot::amplitude_spectrum`]), with BPFO/BPFI
//!   harmonics and the BPFI ± shaft sidebands marked.
//! * `pulse.png`: the averaged fault pulse: the envelope is cut into fault periods, each
//!   period's window is aligned on its largest envelope sample, the windows are averaged, and
//!   the two impulses are timed on the average with the estimator's own
//!   [`dual_impulse`].
//! * `size_over_time.png`: the estimate and its bound after every block.

use std::path::{Path, PathBuf};

use estimator_core::estimator::DEFAULT_PULSE;
use estimator_core::impulse::{dual_impulse, TimingConfig};
use estimator_core::table::FaultKind;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;
use spallgauge_plot::{amplitude_spectrum, plot_lines, LineChart, PlotError, Series, VLine};

use crate::run::{RunOutcome, Trace};

/// Errors from writing plots.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotsError {
    /// The output folder could not be created.
    #[error("cannot create {}", path.display())]
    Dir {
        /// The folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The run kept no trace (samples) to plot.
    #[error("the run kept no samples to plot (keep_trace was off)")]
    NoTrace,
    /// Drawing failed.
    #[error("plot {}", path.display())]
    Plot {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: PlotError,
    },
}

/// Write all plots of a run into `dir`; returns the files written. A plot with nothing to
/// draw (e.g. no size estimate ever) is skipped, not an error.
pub fn write_all(dir: &Path, out: &RunOutcome) -> Result<Vec<PathBuf>, PlotsError> {
    let trace = out.trace.as_ref().ok_or(PlotsError::NoTrace)?;
    std::fs::create_dir_all(dir).map_err(|source| PlotsError::Dir {
        path: dir.to_path_buf(),
        source,
    })?;
    let r = &out.report;
    let fs = r.fs_hz;
    let band = r
        .band_hz
        .map(|[a, b]| (a, b))
        .unwrap_or((1000.0, 0.45 * fs));
    let env = envelope(&trace.samples, fs, band);
    let mut files = Vec::new();
    let mut keep = |path: PathBuf, res: Result<(), PlotError>| match res {
        Ok(()) => {
            files.push(path);
            Ok(())
        }
        Err(PlotError::NoData(_)) => Ok(()),
        Err(source) => Err(PlotsError::Plot { path, source }),
    };

    let p = dir.join("envelope_spectrum.png");
    let res = plot_spectrum(&p, &env, fs, r.bpfo_hz, r.bpfi_hz, r.shaft_hz, band);
    keep(p, res)?;

    let kind = match r.fault_kind.as_str() {
        "outer" => Some(FaultKind::Outer),
        "inner" => Some(FaultKind::Inner),
        _ => None,
    };
    let f_fault = match kind {
        Some(FaultKind::Outer) => r.bpfo_hz,
        Some(FaultKind::Inner) => r.bpfi_hz,
        None => r.bpfo_hz.max(r.bpfi_hz),
    };
    let p = dir.join("pulse.png");
    let res = plot_pulse_average(&p, &env, fs, f_fault, r.interval_s);
    keep(p, res)?;

    let p = dir.join("size_over_time.png");
    let res = plot_size_over_time(&p, trace, r.load_known);
    keep(p, res)?;
    Ok(files)
}

/// Band-pass `[lo, hi]` Hz and analytic envelope of `x` in one FFT round trip.
pub fn envelope(x: &[f32], fs: f64, (lo, hi): (f64, f64)) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let mut planner = FftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(n);
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .map(|&v| Complex::new(if v.is_finite() { f64::from(v) } else { 0.0 }, 0.0))
        .collect();
    fwd.process(&mut buf);
    for (k, c) in buf.iter_mut().enumerate() {
        let f = k as f64 * fs / n as f64;
        // Positive frequencies in the band, doubled; everything else (incl. negative) zero.
        let keep = 2 * k < n && f >= lo && f <= hi;
        *c = if keep {
            *c * 2.0
        } else {
            Complex::new(0.0, 0.0)
        };
    }
    inv.process(&mut buf);
    buf.iter().map(|c| c.norm() / n as f64).collect()
}

fn plot_spectrum(
    path: &Path,
    env: &[f64],
    fs: f64,
    bpfo: f64,
    bpfi: f64,
    fr: f64,
    band: (f64, f64),
) -> Result<(), PlotError> {
    const HARMONICS: usize = 4;
    let f_max = (1.15 * HARMONICS as f64 * bpfo.max(bpfi)).min(0.5 * fs);
    let spec: Vec<(f64, f64)> = amplitude_spectrum(env, fs)
        .into_iter()
        .take(env.len() / 2)
        .take_while(|&(f, _)| f <= f_max)
        .collect();
    let mut marks: Vec<(f64, String)> = Vec::new();
    for h in 1..=HARMONICS {
        let hf = h as f64;
        marks.push((hf * bpfo, format!("{h}xBPFO")));
        marks.push((hf * bpfi, format!("{h}xBPFI")));
        marks.push((hf * bpfi - fr, String::new()));
        marks.push((hf * bpfi + fr, String::new()));
    }
    let vlines: Vec<VLine<'_>> = marks
        .iter()
        .filter(|(x, _)| *x > 0.0 && *x <= f_max)
        .map(|(x, l)| VLine { x: *x, label: l })
        .collect();
    let title = format!(
        "Envelope spectrum, band {:.0}-{:.0} Hz (unlabelled lines: BPFI ± shaft {fr:.2} Hz)",
        band.0, band.1
    );
    let series = [Series {
        label: "",
        points: &spec,
    }];
    plot_lines(
        path,
        &LineChart {
            title: &title,
            x_label: "frequency (Hz)",
            y_label: "envelope amplitude",
            series: &series,
            vlines: &vlines,
            x_range: Some((0.0, f_max)),
            ..Default::default()
        },
    )
}

/// Average of envelope windows aligned on the largest sample of every fault period:
/// `(time from the alignment point s, mean envelope)`, and the number of windows.
pub fn average_pulse(env: &[f64], fs: f64, f_fault: f64) -> (Vec<(f64, f64)>, usize) {
    let period = (fs / f_fault).floor() as usize;
    let win = DEFAULT_PULSE.min(period.max(16));
    let pre = win / 2;
    let mut acc = vec![0.0; win];
    let mut count = 0;
    if period == 0 {
        return (Vec::new(), 0);
    }
    for seg in 0..env.len() / period {
        let start = seg * period;
        let Some(chunk) = env.get(start..start + period) else {
            continue;
        };
        let Some((m, _)) = chunk.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)) else {
            continue;
        };
        let at = start + m;
        let Some(w) = at.checked_sub(pre).and_then(|s| env.get(s..s + win)) else {
            continue;
        };
        for (a, v) in acc.iter_mut().zip(w) {
            *a += v;
        }
        count += 1;
    }
    if count == 0 {
        return (Vec::new(), 0);
    }
    let pts = acc
        .iter()
        .enumerate()
        .map(|(i, a)| ((i as f64 - pre as f64) / fs, a / count as f64))
        .collect();
    (pts, count)
}

fn plot_pulse_average(
    path: &Path,
    env: &[f64],
    fs: f64,
    f_fault: f64,
    estimator_interval_s: Option<f64>,
) -> Result<(), PlotError> {
    let (pts, count) = average_pulse(env, fs, f_fault);
    if pts.is_empty() {
        return Err(PlotError::NoData("no complete fault period".into()));
    }
    let t0 = pts.first().map_or(0.0, |p| p.0);
    let capture: Vec<f32> = pts.iter().map(|p| p.1 as f32).collect();
    let mut timing = TimingConfig::new(fs as f32);
    timing.max_gap_s = capture.len() as f32 / fs as f32;
    let mut labels: Vec<(f64, String)> = Vec::new();
    let est = estimator_interval_s
        .map(|t| format!("{:.3} ms", t * 1e3))
        .unwrap_or_else(|| "-".into());
    let title = match dual_impulse(&capture, &timing) {
        Ok(d) => {
            labels.push((t0 + f64::from(d.first_s), "first impulse".into()));
            labels.push((t0 + f64::from(d.second_s), "second impulse".into()));
            format!(
                "Averaged pulse ({count} periods): T {:.3} ms on the average, estimator median {est}",
                f64::from(d.interval_s) * 1e3
            )
        }
        Err(_) => format!(
            "Averaged pulse ({count} periods): no dual impulse on it, estimator median {est}"
        ),
    };
    let vlines: Vec<VLine<'_>> = labels
        .iter()
        .map(|(x, l)| VLine {
            x: x * 1e3,
            label: l,
        })
        .collect();
    let ms: Vec<(f64, f64)> = pts.iter().map(|&(t, v)| (t * 1e3, v)).collect();
    let series = [Series {
        label: "",
        points: &ms,
    }];
    plot_lines(
        path,
        &LineChart {
            title: &title,
            x_label: "time from the period's largest envelope sample (ms)",
            y_label: "mean envelope",
            series: &series,
            vlines: &vlines,
            ..Default::default()
        },
    )
}

fn plot_size_over_time(path: &Path, trace: &Trace, load_known: bool) -> Result<(), PlotError> {
    let pick =
        |f: &dyn Fn(&estimator_core::estimator::Estimate) -> Option<f32>| -> Vec<(f64, f64)> {
            trace
                .estimates
                .iter()
                .filter_map(|(t, e)| f(e).map(|v| (*t, f64::from(v) * 1e3)))
                .collect()
        };
    let size = pick(&|e| e.size_m);
    let low = pick(&|e| e.size_low_m);
    let high = pick(&|e| e.size_high_m);
    let title = if load_known {
        "Size estimate after every block".to_string()
    } else {
        "Size estimate after every block (load UNKNOWN: at the table's rig load)".to_string()
    };
    let series = [
        Series {
            label: "size",
            points: &size,
        },
        Series {
            label: "low (median - spread)",
            points: &low,
        },
        Series {
            label: "high (median + spread)",
            points: &high,
        },
    ];
    plot_lines(
        path,
        &LineChart {
            title: &title,
            x_label: "time (s)",
            y_label: "fault size (mm)",
            series: &series,
            ..Default::default()
        },
    )
}
