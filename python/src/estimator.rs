//! `spallgauge.Estimator`: the firmware's streaming estimator (`estimator-core`), the same
//! instance type the `firmware-sim` harness runs (`Estimator<'_, 1024>`), fed NumPy
//! `float32` blocks without copying them.

use std::sync::Arc;

use estimator_core::estimator::{Config, Estimator as CoreEstimator, DEFAULT_SILENT_S};
use estimator_core::table::Table as CoreTable;
use firmware_sim::run::FirmwareEstimator;
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;

use crate::estimate::Estimate;
use crate::table::Table;
use crate::{args, errors};

type Est<'a> = FirmwareEstimator<'a>;

// The default `silent_s` the signature and the stubs show.
const _: () = assert!(DEFAULT_SILENT_S == 0.5);

self_cell::self_cell!(
    /// The table's bytes and the estimator that reads them in place.
    struct Cell {
        owner: Arc<[u8]>,
        #[covariant]
        dependent: Est,
    }
);

/// The streaming spall-size estimator, as firmware runs it.
///
/// ``Estimator(table, fs_hz, speed_hz, load_n, *, load_range_n=None, refine_speed=False,
/// fault="auto", clip_level=None, silent_s=0.5)``
///
/// - ``table``: a ``Table``, a ``.tbl`` file name or its bytes.
/// - ``fs_hz``: sampling rate, Hz. ``speed_hz``: shaft speed, Hz. ``load_n``: radial load, N.
/// - ``load_range_n``: ``(low, high)``, N, where the load is only known to lie in a range:
///   the bounds cover it and ``Estimate.size_range_mm`` gives the size at both ends.
/// - ``refine_speed``: the speed is nominal (no tachometer): refine it (±12 %) from the
///   envelope spectrum.
/// - ``fault``: ``"auto"`` (decide from the envelope spectrum), ``"outer"`` or ``"inner"``.
/// - ``clip_level``: ``|sample|`` at or above this counts as clipped.
/// - ``silent_s``: report ``input_problem``/``silent`` after this many seconds of identical
///   samples (``None``: off).
///
/// Feed it with ``process(block)`` (a 1-D C-contiguous ``numpy.float32`` array, any length,
/// any number of calls; the estimate does not depend on how the signal is cut into blocks)
/// and read ``estimate()`` at any time. NaN or
/// infinite samples are skipped and counted (more than 1 % gives ``input_problem`` /
/// ``non_finite``), as the firmware does; NaN settings raise ``ConfigError``.
#[pyclass(module = "spallgauge")]
pub struct Estimator {
    cell: Cell,
    table: Py<Table>,
}

fn core_err(e: impl std::fmt::Display) -> PyErr {
    errors::config(format!("estimator settings: {e}"))
}

#[pymethods]
impl Estimator {
    #[new]
    #[pyo3(signature = (table, fs_hz, speed_hz, load_n, *, load_range_n=None, refine_speed=false, fault="auto", clip_level=None, silent_s=Some(DEFAULT_SILENT_S)))]
    #[pyo3(
        text_signature = "(table, fs_hz, speed_hz, load_n, *, load_range_n=None, refine_speed=False, fault='auto', clip_level=None, silent_s=0.5)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        table: &Bound<'_, PyAny>,
        fs_hz: f64,
        speed_hz: f64,
        load_n: f64,
        load_range_n: Option<(f64, f64)>,
        refine_speed: bool,
        fault: &str,
        clip_level: Option<f32>,
        silent_s: Option<f32>,
    ) -> PyResult<Self> {
        let table = Table::from_arg(table)?;
        let fs_hz = args::positive("fs_hz", fs_hz)?;
        let speed_hz = args::positive("speed_hz", speed_hz)?;
        let load_n = args::non_negative("load_n", load_n)?;
        let load_range_n = args::load_range(load_range_n)?;
        let mut cfg = Config::new(fs_hz as f32, speed_hz as f32, load_n as f32);
        cfg.load_range_n = load_range_n.map(|(a, b)| (a as f32, b as f32));
        cfg.speed_span = refine_speed.then_some(estimator_core::speed::DEFAULT_SPAN);
        cfg.fault = args::select(fault)?;
        cfg.clip_level = clip_level;
        cfg.silent_s = silent_s;
        let bytes = table.get().bytes();
        let cell = Cell::try_new(bytes, |b| {
            let t = CoreTable::from_bytes(b).map_err(|e| errors::table(&e))?;
            CoreEstimator::new(cfg, t).map_err(core_err)
        })?;
        Ok(Self { cell, table })
    }

    /// Feed a block of samples (1-D C-contiguous ``numpy.float32``, any length; read in
    /// place, not copied).
    fn process(&mut self, samples: PyReadonlyArray1<'_, f32>) -> PyResult<()> {
        let x = samples.as_slice().map_err(|_| {
            errors::config(
                "samples must be a C-contiguous 1-D float32 array (use np.ascontiguousarray)",
            )
        })?;
        self.cell.with_dependent_mut(|_, est| est.process(x));
        Ok(())
    }

    /// The estimate now (cheap: a copy of the running state).
    fn estimate(&self) -> Estimate {
        Estimate::from(&self.cell.borrow_dependent().estimate())
    }

    /// Change the shaft speed, Hz (a tachometer's new reading).
    fn set_speed_hz(&mut self, speed_hz: f64) -> PyResult<()> {
        let v = args::positive("speed_hz", speed_hz)? as f32;
        self.cell
            .with_dependent_mut(|_, est| est.set_speed_hz(v))
            .map_err(core_err)
    }

    /// Change the radial load, N.
    fn set_load_n(&mut self, load_n: f64) -> PyResult<()> {
        let v = args::non_negative("load_n", load_n)? as f32;
        self.cell
            .with_dependent_mut(|_, est| est.set_load_n(v))
            .map_err(core_err)
    }

    /// The table the estimator reads.
    #[getter]
    fn table(&self, py: Python<'_>) -> Py<Table> {
        self.table.clone_ref(py)
    }

    /// The estimator's whole state in RAM, bytes (``size_of`` the firmware's instance).
    #[getter]
    fn ram_bytes(&self) -> usize {
        std::mem::size_of::<Est<'static>>()
    }

    /// The longest dual-impulse interval the pulse capture holds at the current settings, s.
    #[getter]
    fn max_interval_s(&self) -> f64 {
        f64::from(self.cell.borrow_dependent().max_interval_s())
    }

    fn __repr__(&self) -> String {
        let c = self.cell.borrow_dependent().config();
        format!(
            "Estimator(fs_hz={}, speed_hz={}, load_n={}, {})",
            c.fs_hz,
            c.shaft_hz,
            c.load_n,
            self.estimate().__repr__()
        )
    }
}
