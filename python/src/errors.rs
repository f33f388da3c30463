//! The package's exceptions: `spallgauge.Error` and one subclass per kind of failure, each
//! carrying the Rust error's message with its causes (`outer: inner: ...`).

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::PyErr;

create_exception!(
    spallgauge,
    Error,
    PyException,
    "Base class of every error spallgauge raises."
);
create_exception!(
    spallgauge,
    TableError,
    Error,
    "A calibration table that cannot be read, is corrupt, or cannot answer a lookup."
);
create_exception!(
    spallgauge,
    ConfigError,
    Error,
    "Estimator settings it refuses (sample rate, speed, load, fault kind, a NaN)."
);
create_exception!(
    spallgauge,
    RecordingError,
    Error,
    "A recording that cannot be opened or read, or lacks its sampling rate or speed."
);
create_exception!(
    spallgauge,
    ModelError,
    Error,
    "A bearing definition, simulation or table build that failed."
);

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
    TableError::new_err(chain(e))
}

/// `ConfigError` from a message.
pub fn config(m: impl Into<String>) -> PyErr {
    ConfigError::new_err(m.into())
}

/// `ModelError` from any error.
pub fn model(e: &dyn std::error::Error) -> PyErr {
    ModelError::new_err(chain(e))
}

/// The harness's errors, by kind.
pub fn run(e: &firmware_sim::run::RunError) -> PyErr {
    use firmware_sim::run::RunError as E;
    let m = chain(e);
    match e {
        E::TableIo { .. } | E::Table { .. } => TableError::new_err(m),
        E::Config { .. } | E::BadBlock => ConfigError::new_err(m),
        E::Recording { .. } | E::MissingSampleRate { .. } | E::UnknownSpeed { .. } => {
            RecordingError::new_err(m)
        }
        _ => Error::new_err(m),
    }
}
