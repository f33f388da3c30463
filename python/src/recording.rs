//! Recordings: `run_recording` (the `firmware-sim run` harness, same report) and
//! `read_recording` (the harness's readers, into a NumPy array).

use firmware_sim::run::{self, RefineSpeed, RunOptions, DEFAULT_BLOCK};
use firmware_sim::{read_all, OpenOptions};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use std::io::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

use pyo3::types::{PyDict, PyTuple};

use crate::table::Table;
use crate::{args, errors, samples};

// The default `block` the signature and the stubs show.
const _: () = assert!(DEFAULT_BLOCK == 512);

/// ``json.loads(text)``.
pub fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Replay a recording through the firmware estimator, block by block, and report: the dict
/// ``firmware-sim run --json`` prints, key for key and digit for digit.
///
/// - ``recording``: a ``.wav``, ``.csv``, ``.npy`` or ``.mat`` file, or samples in memory:
///   ``(samples, fs_hz)``, or an array with ``fs_hz=``. Samples are any real 1-D array-like
///   (as ``Estimator.process``: ``float32``, ``float64``, integer ADC codes times ``scale``,
///   any strides), converted once to ``float32`` and written to a temporary ``.npy`` file
///   that the harness replays (4 bytes per sample, removed afterwards); the report names the
///   recording ``<array>``. An empty array raises ``ArrayError``.
/// - ``table``: a ``Table`` or a ``.tbl`` file name.
/// - ``signal``: WAV channel, CSV column, NPY column or MAT variable (``struct.field``).
/// - ``fs_hz``: sampling rate, Hz (required where the file does not state it; where the file
///   states another rate, ``RecordingError`` naming both, unless ``fs_hz_override=True``
///   says it is meant). The report's ``fs_source`` and ``file_fs_hz`` say which was used.
/// - ``speed_hz`` / ``speed_rpm``: shaft speed (else from the file).
/// - ``load_n``: radial load, N (else from the file, else unknown: the table's rig load, with
///   bounds over its load axis); ``load_range_n=(low, high)``: the load lies in a range, N.
/// - ``refine_speed``: the speed is nominal: refine it from the envelope spectrum.
/// - ``fault``: ``"auto"``, ``"outer"`` or ``"inner"``; ``block``: samples per
///   ``process`` call; ``clip_level``: ``|sample|`` counted as clipped at or above it.
///
/// Sizes in the report are in mm (``size_mm``, ``size_low_mm``, ``size_high_mm``),
/// intervals in s. Releases the GIL while it runs. Raises ``RecordingFileError`` (an
/// ``OSError``: the file cannot be read), ``RecordingError``, ``TableError`` or
/// ``ConfigError`` (both ``ValueError``) with the harness's message.
#[pyfunction]
#[pyo3(signature = (recording, table, *, signal=None, fs_hz=None, fs_hz_override=false, speed_hz=None, speed_rpm=None, load_n=None, load_range_n=None, refine_speed=false, fault="auto", block=DEFAULT_BLOCK, clip_level=None, scale=None))]
#[pyo3(
    text_signature = "(recording, table, *, signal=None, fs_hz=None, fs_hz_override=False, speed_hz=None, speed_rpm=None, load_n=None, load_range_n=None, refine_speed=False, fault='auto', block=512, clip_level=None, scale=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn run_recording<'py>(
    py: Python<'py>,
    recording: &Bound<'py, PyAny>,
    table: &Bound<'py, PyAny>,
    signal: Option<String>,
    fs_hz: Option<f64>,
    fs_hz_override: bool,
    speed_hz: Option<f64>,
    speed_rpm: Option<f64>,
    load_n: Option<f64>,
    load_range_n: Option<(f64, f64)>,
    refine_speed: bool,
    fault: &str,
    block: usize,
    clip_level: Option<f32>,
    scale: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let table = Table::from_arg(table)?;
    let t = table.get();
    if speed_hz.is_some() && speed_rpm.is_some() {
        return Err(errors::config("give speed_hz or speed_rpm, not both"));
    }
    if load_n.is_some() && load_range_n.is_some() {
        return Err(errors::config("give load_n or load_range_n, not both"));
    }
    let speed_hz = speed_hz
        .map(|v| args::positive("speed_hz", v))
        .transpose()?
        .or(speed_rpm
            .map(|v| args::positive("speed_rpm", v))
            .transpose()?
            .map(|r| r / 60.0));
    let mut fs_hz = fs_hz.map(|v| args::positive("fs_hz", v)).transpose()?;
    let source = Source::of(recording, &mut fs_hz, scale)?;
    if let Source::Array(_) = source {
        if signal.is_some() {
            return Err(errors::config("signal= selects in a file, not in an array"));
        }
        if speed_hz.is_none() {
            return Err(errors::config(
                "an array states no shaft speed: pass speed_hz or speed_rpm",
            ));
        }
    }
    let opts = RunOptions {
        signal,
        fs_hz,
        fs_hz_override,
        speed_hz,
        load_n: load_n
            .map(|v| args::non_negative("load_n", v))
            .transpose()?,
        load_range_n: args::load_range(load_range_n)?,
        refine_speed: if refine_speed {
            RefineSpeed::Yes
        } else {
            RefineSpeed::No
        },
        fault: args::select(fault)?,
        block,
        clip_level,
        ..RunOptions::new(t.source(), source.path())
    };
    let bytes = t.bytes().to_vec();
    let out = py.detach(|| run::run_with_table(&opts, bytes));
    let out = match &source {
        Source::File(_) => out.map_err(|e| errors::run(&e, String::from))?,
        // The temporary file is no one's business: the report and errors say `<array>`.
        Source::Array(tmp) => {
            let name = tmp.0.display().to_string();
            let mut out = out.map_err(|e| errors::run(&e, |m| m.replace(&name, ARRAY_NAME)))?;
            out.report.recording = ARRAY_NAME.into();
            out
        }
    };
    drop(source);
    json_to_py(py, &out.report.to_json())
}

/// How the report names a recording given as an array.
const ARRAY_NAME: &str = "<array>";
/// The temporary files' name prefix.
const TMP_PREFIX: &str = "spallgauge-array-";

/// A temporary `.npy` file, removed when dropped.
struct TempNpy(PathBuf);

impl Drop for TempNpy {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

impl TempNpy {
    /// `x` as a 1-D little-endian `float32` NPY (format 1.0) in the temporary directory.
    fn write(x: &[f32]) -> PyResult<Self> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!("{TMP_PREFIX}{}-{n}.npy", std::process::id()));
        let mut header = format!(
            "{{'descr': '<f4', 'fortran_order': False, 'shape': ({},), }}",
            x.len()
        );
        // Magic (6) + version (2) + length (2) + header + '\n', a multiple of 64.
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let len = u16::try_from(header.len()).map_err(|_| errors::array("npy header"))?;
        let mut bytes = Vec::with_capacity(10 + header.len() + 4 * x.len());
        bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
        bytes.extend_from_slice(&len.to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        for v in x {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        let tmp = TempNpy(path);
        std::fs::File::create_new(&tmp.0)
            .and_then(|mut f| f.write_all(&bytes))
            .map_err(|e| {
                errors::RECORDING_FILE_ERROR.err(format!(
                    "cannot write the samples to {}: {e}",
                    tmp.0.display()
                ))
            })?;
        Ok(tmp)
    }
}

/// What `run_recording` replays: a file, or an array written to a temporary one.
enum Source {
    File(PathBuf),
    Array(TempNpy),
}

impl Source {
    /// A path, `(samples, fs_hz)` (its rate into `fs_hz`), or an array (`fs_hz` required).
    fn of(obj: &Bound<'_, PyAny>, fs_hz: &mut Option<f64>, scale: Option<f64>) -> PyResult<Self> {
        if let Ok(p) = args::path(obj) {
            if scale.is_some() {
                return Err(errors::config(
                    "scale applies to samples given as an array, not to a file",
                ));
            }
            return Ok(Source::File(p));
        }
        let samples = match obj.cast::<PyTuple>() {
            Ok(t) if t.len() == 2 => {
                let (x, fs): (Bound<'_, PyAny>, f64) = t.extract()?;
                if fs_hz.is_some() {
                    return Err(errors::config(
                        "give the sampling rate once: (samples, fs_hz) or fs_hz=, not both",
                    ));
                }
                *fs_hz = Some(args::positive("fs_hz", fs)?);
                x
            }
            _ => {
                if fs_hz.is_none() {
                    return Err(errors::config(
                        "samples in memory need their sampling rate: (samples, fs_hz) or fs_hz=",
                    ));
                }
                obj.clone()
            }
        };
        let x = samples::samples(&samples, scale)?;
        let x = x.as_slice();
        if x.is_empty() {
            return Err(errors::array("run_recording: the array holds no samples"));
        }
        Ok(Source::Array(TempNpy::write(x)?))
    }

    fn path(&self) -> PathBuf {
        match self {
            Source::File(p) => p.clone(),
            Source::Array(t) => t.0.clone(),
        }
    }
}

/// Read one signal of a recording with the harness's readers: ``(samples, fs_hz, info)``,
/// ``samples`` a ``numpy.float32`` array (what the estimator is fed), ``fs_hz`` in Hz, and
/// ``info`` a dict of ``signal``, ``signals`` (every name ``signal=`` may select),
/// ``format``, ``shaft_hz`` and ``radial_load_n`` (where the file states them).
///
/// Raises ``RecordingFileError`` (an ``OSError``) where the file cannot be opened or read,
/// ``RecordingError`` where it lacks what is asked (e.g. a sampling rate: pass ``fs_hz``).
#[pyfunction]
#[pyo3(signature = (recording, *, signal=None, fs_hz=None))]
pub fn read_recording<'py>(
    py: Python<'py>,
    recording: &Bound<'py, PyAny>,
    signal: Option<String>,
    fs_hz: Option<f64>,
) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, Bound<'py, PyDict>)> {
    let path = args::path(recording)?;
    let opts = OpenOptions {
        signal,
        fs_hz: fs_hz.map(|v| args::positive("fs_hz", v)).transpose()?,
    };
    let (meta, samples) = py.detach(|| read_all(&path, &opts)).map_err(|e| {
        let m = format!("recording {}: {}", path.display(), errors::chain(&e));
        errors::recording(&e, m)
    })?;
    let info = PyDict::new(py);
    info.set_item("signal", &meta.signal_name)?;
    info.set_item("signals", &meta.signals)?;
    info.set_item("format", format!("{:?}", meta.format).to_lowercase())?;
    info.set_item("shaft_hz", meta.shaft_hz)?;
    info.set_item("radial_load_n", meta.radial_load_n)?;
    let fs = meta.fs_hz.unwrap_or(f64::NAN);
    Ok((samples.into_pyarray(py), fs, info))
}
