//! Recordings: `run_recording` (the `firmware-sim run` harness, same report) and
//! `read_recording` (the harness's readers, into a NumPy array).

use firmware_sim::run::{self, RefineSpeed, RunOptions, DEFAULT_BLOCK};
use firmware_sim::{read_all, OpenOptions};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::table::Table;
use crate::{args, errors};

// The default `block` the signature and the stubs show.
const _: () = assert!(DEFAULT_BLOCK == 512);

/// ``json.loads(text)``.
pub fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Replay a recording through the firmware estimator, block by block, and report: the dict
/// ``firmware-sim run --json`` prints, key for key and digit for digit.
///
/// - ``recording``: a ``.wav``, ``.csv``, ``.npy`` or ``.mat`` file.
/// - ``table``: a ``Table`` or a ``.tbl`` file name.
/// - ``signal``: WAV channel, CSV column, NPY column or MAT variable (``struct.field``).
/// - ``fs_hz``: sampling rate, Hz (where the file does not state it; overrides the file).
/// - ``speed_hz`` / ``speed_rpm``: shaft speed (else from the file).
/// - ``load_n``: radial load, N (else from the file, else unknown: the table's rig load, with
///   bounds over its load axis); ``load_range_n=(low, high)``: the load lies in a range, N.
/// - ``refine_speed``: the speed is nominal: refine it from the envelope spectrum.
/// - ``fault``: ``"auto"``, ``"outer"`` or ``"inner"``; ``block``: samples per
///   ``process`` call; ``clip_level``: ``|sample|`` counted as clipped at or above it.
///
/// Sizes in the report are in mm (``size_mm``, ``size_low_mm``, ``size_high_mm``),
/// intervals in s. Releases the GIL while it runs. Raises ``RecordingError``,
/// ``TableError`` or ``ConfigError`` with the harness's message.
#[pyfunction]
#[pyo3(signature = (recording, table, *, signal=None, fs_hz=None, speed_hz=None, speed_rpm=None, load_n=None, load_range_n=None, refine_speed=false, fault="auto", block=DEFAULT_BLOCK, clip_level=None))]
#[pyo3(
    text_signature = "(recording, table, *, signal=None, fs_hz=None, speed_hz=None, speed_rpm=None, load_n=None, load_range_n=None, refine_speed=False, fault='auto', block=512, clip_level=None)"
)]
#[allow(clippy::too_many_arguments)]
pub fn run_recording<'py>(
    py: Python<'py>,
    recording: &Bound<'py, PyAny>,
    table: &Bound<'py, PyAny>,
    signal: Option<String>,
    fs_hz: Option<f64>,
    speed_hz: Option<f64>,
    speed_rpm: Option<f64>,
    load_n: Option<f64>,
    load_range_n: Option<(f64, f64)>,
    refine_speed: bool,
    fault: &str,
    block: usize,
    clip_level: Option<f32>,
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
    let opts = RunOptions {
        signal,
        fs_hz: fs_hz.map(|v| args::positive("fs_hz", v)).transpose()?,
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
        ..RunOptions::new(t.source(), args::path(recording)?)
    };
    let bytes = t.bytes().to_vec();
    let out = py
        .detach(|| run::run_with_table(&opts, bytes))
        .map_err(|e| errors::run(&e))?;
    json_to_py(py, &out.report.to_json())
}

/// Read one signal of a recording with the harness's readers: ``(samples, fs_hz, info)``,
/// ``samples`` a ``numpy.float32`` array (what the estimator is fed), ``fs_hz`` in Hz, and
/// ``info`` a dict of ``signal``, ``signals`` (every name ``signal=`` may select),
/// ``format``, ``shaft_hz`` and ``radial_load_n`` (where the file states them).
///
/// Raises ``RecordingError`` (e.g. a missing sampling rate: pass ``fs_hz``).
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
        errors::RecordingError::new_err(format!(
            "recording {}: {}",
            path.display(),
            errors::chain(&e)
        ))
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
