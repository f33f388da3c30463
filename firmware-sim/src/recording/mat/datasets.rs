//! What the shared recordings' MAT-files mean: a MAT-file read as a
//! [recording](crate::recording).
//!
//! - the signal by default: CWRU's drive-end `*_DE_time` (the one whose record also has an
//!   `X###RPM` variable), else a struct's `gs` (MFPT's `bearing.gs`), else the only vector;
//! - the sampling rate: a struct sibling `sr`/`fs`/`Fs` (MFPT), else a top-level scalar
//!   `fs`/`Fs`/`sr`/`fs_hz`/`sample_rate` (CWRU files state none);
//! - the shaft speed: a struct sibling `rate` (Hz) or `rpm`/`RPM` (MFPT), else the record's
//!   `X###RPM` (CWRU), else the only top-level `*RPM` scalar;
//! - the radial load: a struct sibling `load`, in pounds-force (MFPT).
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic
)]

use std::path::Path;

use super::{lookup, parse, signal_names, MatData, MatVar};
use crate::recording::{Format, Opened, RecordingError, LBF_TO_N};

const F: Format = Format::Mat;

/// The CWRU record number prefix of a name like `X234_DE_time` (`X234`).
fn cwru_prefix(name: &str) -> Option<&str> {
    let rest = name.strip_prefix('X')?;
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    if digits == 0 {
        return None;
    }
    name.get(..digits.checked_add(1)?)
}

/// The default signal: CWRU drive-end `*_DE_time`, else a struct's `gs` (MFPT), else the only
/// vector in the file.
fn default_signal(vars: &[MatVar], signals: &[String]) -> Result<String, RecordingError> {
    let de: Vec<&MatVar> = vars
        .iter()
        .filter(|v| v.name.ends_with("_DE_time") && v.is_vector())
        .collect();
    // Prefer the DE channel whose record also has an RPM variable.
    let with_rpm = de.iter().find(|v| {
        cwru_prefix(&v.name).is_some_and(|p| vars.iter().any(|r| r.name == format!("{p}RPM")))
    });
    if let Some(v) = with_rpm.or(de.first()) {
        return Ok(v.name.clone());
    }
    for v in vars {
        if v.field("gs").is_some_and(MatVar::is_vector) {
            return Ok(format!("{}.gs", v.name));
        }
    }
    if let [only] = signals {
        return Ok(only.clone());
    }
    Err(RecordingError::MissingVariable {
        name: "*_DE_time".to_string(),
        available: signals.to_vec(),
    })
}

/// Sample source for a MAT-file: the selected variable, loaded whole.
pub(crate) struct MatSource {
    values: Vec<f64>,
    pos: usize,
}

fn scalar_named<'a>(vars: impl IntoIterator<Item = &'a MatVar>, names: &[&str]) -> Option<f64> {
    let vars: Vec<&MatVar> = vars.into_iter().collect();
    names
        .iter()
        .find_map(|n| vars.iter().find(|v| v.name == *n).and_then(|v| v.scalar()))
}

impl MatSource {
    pub(crate) fn open(
        path: &Path,
        signal: Option<&str>,
    ) -> Result<(Opened, MatSource), RecordingError> {
        let bytes = std::fs::read(path).map_err(|e| RecordingError::io(path, e))?;
        let vars = parse(&bytes)?;
        drop(bytes);
        let signals = signal_names(&vars);
        let name = match signal {
            Some(s) => s.trim().to_string(),
            None => default_signal(&vars, &signals)?,
        };
        let (var, parent) =
            lookup(&vars, &name).ok_or_else(|| RecordingError::MissingVariable {
                name: name.clone(),
                available: signals.clone(),
            })?;
        if !var.is_vector() || var.numel() < 2 {
            return Err(RecordingError::WrongType {
                name: name.clone(),
                found: var.describe(),
                expected: "a real numeric vector".to_string(),
            });
        }
        let MatData::Numeric { values, .. } = &var.data else {
            return Err(RecordingError::WrongType {
                name,
                found: var.describe(),
                expected: "a real numeric vector".to_string(),
            });
        };
        if values.is_empty() {
            return Err(RecordingError::empty(
                F,
                format!("variable {name:?} is empty"),
            ));
        }

        // Metadata: siblings inside the struct (MFPT), else top-level variables (CWRU).
        let (file_fs_hz, shaft_hz, radial_load_n) = match parent {
            Some(p) => {
                let fields = match &p.data {
                    MatData::Struct { elements, .. } => {
                        elements.first().map(Vec::as_slice).unwrap_or_default()
                    }
                    _ => &[],
                };
                let rpm = scalar_named(fields, &["rpm", "RPM"]).map(|r| r / 60.0);
                (
                    scalar_named(fields, &["sr", "fs", "Fs"]),
                    scalar_named(fields, &["rate"]).or(rpm),
                    scalar_named(fields, &["load"]).map(|lbs| lbs * LBF_TO_N),
                )
            }
            None => {
                let rpm = cwru_prefix(&name)
                    .and_then(|p| scalar_named(&vars, &[format!("{p}RPM").as_str()]))
                    .or_else(|| {
                        let rpms: Vec<f64> = vars
                            .iter()
                            .filter(|v| v.name.to_ascii_uppercase().ends_with("RPM"))
                            .filter_map(MatVar::scalar)
                            .collect();
                        match rpms.as_slice() {
                            [only] => Some(*only),
                            _ => None,
                        }
                    });
                (
                    scalar_named(&vars, &["fs", "Fs", "sr", "fs_hz", "sample_rate"]),
                    rpm.map(|r| r / 60.0),
                    None,
                )
            }
        };
        let samples = values.len() as u64;
        let values = values.clone();
        let opened = Opened {
            file_fs_hz,
            shaft_hz,
            radial_load_n,
            signal_name: name,
            samples: Some(samples),
            signals,
        };
        Ok((opened, MatSource { values, pos: 0 }))
    }

    pub(crate) fn read_block(&mut self, buf: &mut [f32]) -> usize {
        let rest = self.values.get(self.pos..).unwrap_or_default();
        let n = rest.len().min(buf.len());
        for (dst, src) in buf.iter_mut().zip(rest) {
            *dst = *src as f32;
        }
        self.pos = self.pos.saturating_add(n);
        n
    }
}
