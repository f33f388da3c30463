//! The package's exceptions: `spallgauge.Error` and one subclass per kind of failure, each
//! carrying the Rust error's message with its causes (`outer: inner: ...`).
//!
//! The subclasses also derive from the built-in exception a Python user catches: bad values
//! and bad tables from `ValueError`, files that cannot be read from `OSError` (as
//! `io.UnsupportedOperation` derives from both). `create_exception!` takes one base, so they
//! are made with `type(name, bases, dict)` when the module is initialised.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use pyo3::PyErr;

create_exception!(
    spallgauge,
    Error,
    PyException,
    "Base class of every error spallgauge raises."
);

/// One of the package's exception classes beneath `Error`.
pub struct Kind {
    /// Class name.
    pub name: &'static str,
    doc: &'static str,
    /// The class it refines within the package (`None`: `Error`).
    parent: Option<&'static Kind>,
    /// The built-in base it also derives from.
    builtin: Builtin,
    cell: PyOnceLock<Py<PyType>>,
}

#[derive(Clone, Copy)]
enum Builtin {
    None,
    Value,
    Os,
}

impl Kind {
    const fn new(
        name: &'static str,
        doc: &'static str,
        parent: Option<&'static Kind>,
        builtin: Builtin,
    ) -> Self {
        Self {
            name,
            doc,
            parent,
            builtin,
            cell: PyOnceLock::new(),
        }
    }

    /// The class (made on first use).
    pub fn get<'py>(&'static self, py: Python<'py>) -> PyResult<Bound<'py, PyType>> {
        let t = self.cell.get_or_try_init(py, || -> PyResult<Py<PyType>> {
            let parent = match self.parent {
                Some(p) => p.get(py)?,
                None => py.get_type::<Error>(),
            };
            let mut bases = vec![parent];
            match self.builtin {
                Builtin::None => {}
                Builtin::Value => bases.push(py.get_type::<PyValueError>()),
                Builtin::Os => bases.push(py.get_type::<PyOSError>()),
            }
            let dict = PyDict::new(py);
            dict.set_item("__doc__", self.doc)?;
            dict.set_item("__module__", "spallgauge")?;
            let t = py
                .get_type::<PyType>()
                .call1((self.name, PyTuple::new(py, bases)?, dict))?;
            Ok(t.cast_into::<PyType>()?.unbind())
        })?;
        Ok(t.bind(py).clone())
    }

    /// An exception of this class with message `m`.
    pub fn err(&'static self, m: impl Into<String>) -> PyErr {
        let m = m.into();
        Python::attach(|py| match self.get(py) {
            Ok(t) => PyErr::from_type(t, m),
            Err(e) => e,
        })
    }
}

/// A calibration table that is corrupt or cannot answer a lookup (a `ValueError`).
pub static TABLE_ERROR: Kind = Kind::new(
    "TableError",
    "A calibration table that is corrupt or not a table, or cannot answer a lookup; also a \
     ValueError (TableFileError: the file cannot be read).",
    None,
    Builtin::Value,
);
/// A table file that cannot be read (also an `OSError`).
pub static TABLE_FILE_ERROR: Kind = Kind::new(
    "TableFileError",
    "A table file that cannot be read (missing, no permission); a TableError and an OSError.",
    Some(&TABLE_ERROR),
    Builtin::Os,
);
/// Settings refused (a `ValueError`).
pub static CONFIG_ERROR: Kind = Kind::new(
    "ConfigError",
    "Settings refused (sample rate, speed, load, fault kind, a NaN); also a ValueError.",
    None,
    Builtin::Value,
);
/// Samples that are not a 1-D real array.
pub static ARRAY_ERROR: Kind = Kind::new(
    "ArrayError",
    "Samples or lookup arguments that are not a real array of the right shape (2-D, complex, \
     object, strings, booleans, or empty where samples are needed); a ConfigError, so also a \
     ValueError.",
    Some(&CONFIG_ERROR),
    Builtin::None,
);
/// A recording that cannot be used.
pub static RECORDING_ERROR: Kind = Kind::new(
    "RecordingError",
    "A recording that cannot be used: it lacks its sampling rate or speed, or the signal asked \
     for (RecordingFileError: it cannot be opened or read).",
    None,
    Builtin::None,
);
/// A recording file that cannot be opened or read (also an `OSError`).
pub static RECORDING_FILE_ERROR: Kind = Kind::new(
    "RecordingFileError",
    "A recording file that cannot be opened or read (missing, unreadable, malformed); a \
     RecordingError and an OSError.",
    Some(&RECORDING_ERROR),
    Builtin::Os,
);
/// A bearing definition, simulation or table build that failed.
pub static MODEL_ERROR: Kind = Kind::new(
    "ModelError",
    "A bearing definition, simulation or table build that failed.",
    None,
    Builtin::None,
);

/// Every class beneath `Error`, parents first.
pub static KINDS: [&Kind; 7] = [
    &TABLE_ERROR,
    &TABLE_FILE_ERROR,
    &CONFIG_ERROR,
    &ARRAY_ERROR,
    &RECORDING_ERROR,
    &RECORDING_FILE_ERROR,
    &MODEL_ERROR,
];

/// The error's message followed by its sources, as `anyhow`'s `{:#}` prints them.
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        s.push_str(": ");
        s.push_str(&c.to_string());
        src = c.source();
    }
    s
}

/// `TableError` from any error.
pub fn table(e: &dyn std::error::Error) -> PyErr {
    TABLE_ERROR.err(chain(e))
}

/// `ConfigError` from a message.
pub fn config(m: impl Into<String>) -> PyErr {
    CONFIG_ERROR.err(m)
}

/// `ArrayError` from a message.
pub fn array(m: impl Into<String>) -> PyErr {
    ARRAY_ERROR.err(m)
}

/// `ModelError` from any error.
pub fn model(e: &dyn std::error::Error) -> PyErr {
    MODEL_ERROR.err(chain(e))
}

/// A recording reader's error: `RecordingError` where the file lacks what is needed or has
/// no such signal, `RecordingFileError` where it cannot be opened or read.
pub fn recording(e: &firmware_sim::RecordingError, m: String) -> PyErr {
    use firmware_sim::RecordingError as R;
    match e {
        R::MissingSampleRate
        | R::InvalidSampleRate(_)
        | R::MissingVariable { .. }
        | R::WrongType { .. } => RECORDING_ERROR.err(m),
        _ => RECORDING_FILE_ERROR.err(m),
    }
}

/// The harness's errors, by kind, the message through `edit`.
pub fn run(e: &firmware_sim::run::RunError, edit: impl FnOnce(String) -> String) -> PyErr {
    use firmware_sim::run::RunError as E;
    let m = edit(chain(e));
    match e {
        E::TableIo { .. } => TABLE_FILE_ERROR.err(m),
        E::Table { .. } => TABLE_ERROR.err(m),
        E::Config { .. } | E::BadBlock => CONFIG_ERROR.err(m),
        E::Recording { source, .. } => recording(source, m),
        E::MissingSampleRate { .. } | E::UnknownSpeed { .. } | E::SampleRateConflict { .. } => {
            RECORDING_ERROR.err(m)
        }
        _ => Error::new_err(m),
    }
}
