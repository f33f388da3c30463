//! `spallgauge.Table`: a calibration table (`.tbl`), validated once, held as bytes the
//! estimator reads in place (as firmware reads it from flash).

use std::sync::Arc;

use estimator_core::table::Table as CoreTable;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::{args, errors};

/// A calibration table: the speed-normalised dual-impulse interval over fault kind × load ×
/// speed × size for one bearing, with its geometry and a CRC-32.
///
/// Load one with ``Table.load(path_or_bytes)``. The bytes are validated (magic, version,
/// CRC, axes) once; a corrupt table raises ``TableError`` with the reader's message.
#[pyclass(module = "spallgauge", frozen)]
pub struct Table {
    bytes: Arc<[u8]>,
    /// Where it was read from (``None``: given as bytes).
    source: Option<String>,
}

impl Table {
    /// The validated bytes.
    pub fn bytes(&self) -> Arc<[u8]> {
        Arc::clone(&self.bytes)
    }

    /// The file it came from, or `<bytes>`.
    pub fn source(&self) -> String {
        self.source.clone().unwrap_or_else(|| "<bytes>".into())
    }

    /// The parsed view (already validated in [`Table::new`]).
    fn view(&self) -> PyResult<CoreTable<'_>> {
        CoreTable::from_bytes(&self.bytes).map_err(|e| errors::table(&e))
    }

    fn new(bytes: Vec<u8>, source: Option<String>) -> PyResult<Self> {
        CoreTable::from_bytes(&bytes).map_err(|e| {
            let what = source.as_deref().unwrap_or("<bytes>");
            errors::TableError::new_err(format!("invalid table {what}: {e}"))
        })?;
        Ok(Self {
            bytes: bytes.into(),
            source,
        })
    }

    /// A `Table` argument given as a `Table`, a file name or bytes.
    pub fn from_arg(obj: &Bound<'_, PyAny>) -> PyResult<Py<Table>> {
        if let Ok(t) = obj.cast::<Table>() {
            return Ok(t.clone().unbind());
        }
        Py::new(obj.py(), Self::load(obj)?)
    }
}

#[pymethods]
impl Table {
    /// Load a table from a file name (``str`` or ``os.PathLike``) or from ``bytes``.
    ///
    /// Raises ``TableError`` if the file cannot be read or is not a valid table.
    #[staticmethod]
    fn load(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(b) = source.cast::<PyBytes>() {
            return Self::new(b.as_bytes().to_vec(), None);
        }
        let path = args::path(source)?;
        let bytes = std::fs::read(&path).map_err(|e| {
            errors::TableError::new_err(format!("cannot read table {}: {e}", path.display()))
        })?;
        Self::new(bytes, Some(path.display().to_string()))
    }

    /// The table's bytes, exactly as stored (what ``table-gen build`` writes).
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.bytes)
    }

    /// The file the table was read from (``None``: loaded from bytes).
    #[getter]
    fn path(&self) -> Option<String> {
        self.source.clone()
    }

    /// Bearing type name stored in the table, e.g. ``"NU1007"``.
    #[getter]
    fn bearing_name(&self) -> PyResult<String> {
        Ok(self.view()?.bearing_name().to_string())
    }

    /// Byte-layout version of the table format.
    #[getter]
    fn format_version(&self) -> PyResult<u16> {
        Ok(self.view()?.format_version())
    }

    /// Version of the model that produced the values.
    #[getter]
    fn model_version(&self) -> PyResult<u32> {
        Ok(self.view()?.model_version())
    }

    /// CRC-32 of the table.
    #[getter]
    fn crc32(&self) -> PyResult<u32> {
        Ok(self.view()?.crc32())
    }

    /// Fault kinds with values: ``["outer", "inner"]`` or a subset.
    #[getter]
    fn kinds(&self) -> PyResult<Vec<&'static str>> {
        Ok(self.view()?.kinds().map(args::kind_str).collect())
    }

    /// Load axis, N.
    #[getter]
    fn load_axis_n(&self) -> PyResult<Vec<f64>> {
        Ok(self.view()?.load_axis_n().iter().collect())
    }

    /// Speed axis, Hz.
    #[getter]
    fn speed_axis_hz(&self) -> PyResult<Vec<f64>> {
        Ok(self.view()?.speed_axis_hz().iter().collect())
    }

    /// Size axis, mm.
    #[getter]
    fn size_axis_mm(&self) -> PyResult<Vec<f64>> {
        Ok(self.view()?.size_axis_m().iter().map(|s| s * 1e3).collect())
    }

    /// The rig load of the bearing definition, N (``None`` if it gives none).
    #[getter]
    fn rig_load_n(&self) -> PyResult<Option<f64>> {
        Ok(self.view()?.rig_load_n())
    }

    /// Fault frequencies at shaft speed ``speed_hz``: a dict of ``shaft_hz``, ``ftf_hz``,
    /// ``bpfo_hz``, ``bpfi_hz``, ``bsf_hz`` and ``surface_speed_m_s`` (raceway speed relative
    /// to the elements).
    fn frequencies<'py>(&self, py: Python<'py>, speed_hz: f64) -> PyResult<Bound<'py, PyDict>> {
        let speed_hz = args::positive("speed_hz", speed_hz)?;
        let g = self.view()?.geometry();
        let f = g.frequencies(speed_hz);
        let d = PyDict::new(py);
        d.set_item("shaft_hz", f.shaft_hz)?;
        d.set_item("ftf_hz", f.ftf_hz)?;
        d.set_item("bpfo_hz", f.bpfo_hz)?;
        d.set_item("bpfi_hz", f.bpfi_hz)?;
        d.set_item("bsf_hz", f.bsf_hz)?;
        d.set_item("surface_speed_m_s", g.surface_speed_m_s(speed_hz))?;
        Ok(d)
    }

    /// The dual-impulse interval of a ``size_mm`` fault on the ``kind`` ring (``"outer"`` or
    /// ``"inner"``) at ``load_n`` and ``speed_hz``, s (the table's forward lookup).
    ///
    /// Raises ``TableError`` outside the table or below the detection limit.
    fn interval_s(&self, kind: &str, load_n: f64, speed_hz: f64, size_mm: f64) -> PyResult<f64> {
        self.view()?
            .interval_s(args::kind(kind)?, load_n, speed_hz, size_mm * 1e-3)
            .map_err(|e| errors::table(&e))
    }

    /// The fault size that gives a dual-impulse interval ``interval_s`` (s) on the ``kind``
    /// ring at ``load_n`` and ``speed_hz``, mm (the inverse lookup the estimator uses).
    ///
    /// Raises ``TableError`` outside the table or below the detection limit.
    fn size_mm(&self, kind: &str, load_n: f64, speed_hz: f64, interval_s: f64) -> PyResult<f64> {
        self.view()?
            .size_m(args::kind(kind)?, load_n, speed_hz, interval_s)
            .map(|s| s.size_m * 1e3)
            .map_err(|e| errors::table(&e))
    }

    /// Smallest measurable size on the ``kind`` ring at ``load_n`` and ``speed_hz``, mm
    /// (``inf`` where the element never unloads).
    fn detection_limit_mm(&self, kind: &str, load_n: f64, speed_hz: f64) -> PyResult<f64> {
        self.view()?
            .detection_limit_m(args::kind(kind)?, load_n, speed_hz)
            .map(|s| s * 1e3)
            .map_err(|e| errors::table(&e))
    }

    fn __len__(&self) -> usize {
        self.bytes.len()
    }

    fn __repr__(&self) -> PyResult<String> {
        let t = self.view()?;
        Ok(format!(
            "Table({:?}, {} bytes, crc32={:08x}, from {})",
            t.bearing_name(),
            t.len_bytes(),
            t.crc32(),
            self.source()
        ))
    }
}
