//! A folder or a glob as a manifest: one row per recording file, for the common case of a
//! folder of recordings from one machine (`firmware-sim batch recordings/` or
//! `batch 'recordings/pump_*.wav'`).
//!
//! The files are those directly in the folder (or matching the glob's `*` and `?` in the
//! file name) whose extension is a recording's (`.wav`, `.csv`, `.npy`, `.mat`), but a
//! `manifest.csv`, in file-name order. A row's cells are its *sidecar*'s, `<file>.json`
//! beside it (`pump_a.wav.json`), where there is one: a JSON object whose keys are the
//! manifest's columns (`{"speed_hz": 24.5, "radial_load_n": 800}`), numbers or text; else
//! empty, and `batch`'s flags (`--fs-hz`, `--speed-hz`, `--load-n`, `--signal`, `--table`)
//! give what the row does not.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::{row_from_cells, Manifest, ManifestError, COLUMNS};
use crate::recording::Format;

/// Why a sidecar could not be read ([`ManifestError::Sidecar`]'s source).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SidecarError {
    /// The file could not be read.
    #[error("cannot read it")]
    Io(#[source] std::io::Error),
    /// Not JSON.
    #[error("not JSON")]
    Json(#[source] serde_json::Error),
    /// Not a JSON object of cells.
    #[error("not a JSON object (expected {{\"column\": value, ...}})")]
    NotObject,
    /// A key that is no manifest column.
    #[error("{0:?} is not a manifest column (columns: {cols})", cols = COLUMNS[1..].join(", "))]
    UnknownKey(String),
    /// A value that is neither a number nor text.
    #[error("{0:?}: a value must be a number or text")]
    BadValue(String),
    /// A cell the manifest refuses.
    #[error(transparent)]
    Row(Box<ManifestError>),
}

/// Whether `path` names a folder or a glob rather than a manifest file.
pub(super) fn is_folder_or_glob(path: &Path) -> bool {
    path.is_dir() || (!path.is_file() && glob_of(path).is_some())
}

/// The folder and the file-name pattern of a glob (`*` or `?` in its last component).
fn glob_of(path: &Path) -> Option<(PathBuf, String)> {
    let name = path.file_name()?.to_str()?;
    if !name.contains(['*', '?']) {
        return None;
    }
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let dir = if dir.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        dir
    };
    Some((dir, name.to_string()))
}

/// `name` matches `pattern`: `*` any run of characters, `?` any one.
fn matches(pattern: &[char], name: &[char]) -> bool {
    match (pattern.split_first(), name.split_first()) {
        (None, None) => true,
        (Some(('*', rest)), _) => {
            matches(rest, name) || name.split_first().is_some_and(|(_, n)| matches(pattern, n))
        }
        (Some(('?', rest)), Some((_, n))) => matches(rest, n),
        (Some((p, rest)), Some((c, n))) if p == c => matches(rest, n),
        _ => false,
    }
}

/// The manifest of a folder or a glob.
pub(super) fn read(path: &Path) -> Result<Manifest, ManifestError> {
    let (dir, pattern) = if path.is_dir() {
        (path.to_path_buf(), None)
    } else {
        let (d, p) = glob_of(path).ok_or_else(|| ManifestError::NoRecordings {
            pattern: path.to_path_buf(),
        })?;
        (d, Some(p.chars().collect::<Vec<char>>()))
    };
    let entries = std::fs::read_dir(&dir).map_err(|source| ManifestError::Io {
        path: dir.clone(),
        source,
    })?;
    let mut names: Vec<String> = entries
        .flatten()
        .filter(|e| e.path().is_file())
        .filter_map(|e| e.file_name().to_str().map(str::to_string))
        .filter(|n| Format::from_path(Path::new(n)).is_some() && n != "manifest.csv")
        .filter(|n| {
            pattern
                .as_ref()
                .is_none_or(|p| matches(p, &n.chars().collect::<Vec<char>>()))
        })
        .collect();
    names.sort();
    if names.is_empty() {
        return Err(ManifestError::NoRecordings {
            pattern: path.to_path_buf(),
        });
    }
    let mut rows = Vec::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        let sidecar = dir.join(format!("{name}.json"));
        let mut cells = if sidecar.is_file() {
            read_sidecar(&sidecar).map_err(|source| ManifestError::Sidecar {
                path: sidecar.clone(),
                source,
            })?
        } else {
            HashMap::new()
        };
        cells.insert("path".to_string(), name.clone());
        let get = |col: &str| cells.get(col).map_or("", |v| v.trim());
        let row = row_from_cells(i + 1, get).map_err(|e| ManifestError::Sidecar {
            path: sidecar.clone(),
            source: SidecarError::Row(Box::new(e)),
        })?;
        rows.push(row);
    }
    Ok(Manifest { root: dir, rows })
}

/// A sidecar's cells by column.
fn read_sidecar(path: &Path) -> Result<HashMap<String, String>, SidecarError> {
    let text = std::fs::read_to_string(path).map_err(SidecarError::Io)?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(SidecarError::Json)?;
    let obj = v.as_object().ok_or(SidecarError::NotObject)?;
    let mut cells = HashMap::new();
    for (k, v) in obj {
        let key = k.trim().to_ascii_lowercase();
        if key == "path" || !COLUMNS.contains(&key.as_str()) {
            return Err(SidecarError::UnknownKey(k.clone()));
        }
        let text = match v {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Number(n) => n.to_string(),
            serde_json::Value::Null => String::new(),
            _ => return Err(SidecarError::BadValue(k.clone())),
        };
        cells.insert(key, text);
    }
    Ok(cells)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::panic)]
mod tests {
    use super::{matches, read, SidecarError};
    use crate::manifest::{Manifest, ManifestError};

    fn m(p: &str, n: &str) -> bool {
        matches(
            &p.chars().collect::<Vec<_>>(),
            &n.chars().collect::<Vec<_>>(),
        )
    }

    #[test]
    fn globs_match_star_and_question_mark() {
        assert!(m("*.wav", "pump_a.wav"));
        assert!(m("pump_?.wav", "pump_b.wav"));
        assert!(m("*", "x.npy"));
        assert!(m("a*b*c", "a__b__c"));
        assert!(!m("*.wav", "pump_a.wav.json"));
        assert!(!m("pump_?.wav", "pump_ab.wav"));
        assert!(!m("a*c", "abd"));
    }

    #[test]
    fn a_folder_is_one_row_per_recording_with_its_sidecar() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        for f in ["b.wav", "a.npy", "c.wav", "notes.txt", "manifest.csv"] {
            std::fs::write(d.join(f), b"x").unwrap();
        }
        std::fs::write(
            d.join("b.wav.json"),
            r#"{"speed_hz": 24.5, "radial_load_n": 800, "fault": "outer", "Dataset": "pump"}"#,
        )
        .unwrap();
        let man = Manifest::read(d).unwrap();
        let names: Vec<String> = man
            .rows
            .iter()
            .map(|r| r.path.display().to_string())
            .collect();
        assert_eq!(names, ["a.npy", "b.wav", "c.wav"]);
        assert_eq!(man.root, d);
        let b = &man.rows[1];
        assert_eq!(
            (b.line, b.speed_hz, b.radial_load_n),
            (2, Some(24.5), Some(800.0))
        );
        assert_eq!(b.dataset, "pump");
        assert_eq!(man.rows[0].speed_hz, None);
        // A glob: the matching recordings only.
        let man = Manifest::read(d.join("?.wav")).unwrap();
        assert_eq!(man.rows.len(), 2);
        // Nothing matches: an error naming the pattern.
        let e = Manifest::read(d.join("*.mat")).unwrap_err();
        assert!(matches!(e, ManifestError::NoRecordings { .. }), "{e}");
        assert!(e.to_string().contains("*.mat"), "{e}");
    }

    #[test]
    fn a_bad_sidecar_names_the_file_and_why() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("a.wav"), b"x").unwrap();
        for (text, want) in [
            (r#"{"speed": 3}"#, "\"speed\" is not a manifest column"),
            (r#"{"speed_hz": -3}"#, "column speed_hz"),
            (r#"[1]"#, "not a JSON object"),
            (r#"{"fs_hz": [1]}"#, "a value must be a number or text"),
            ("{", "not JSON"),
        ] {
            std::fs::write(d.join("a.wav.json"), text).unwrap();
            let e = read(d).unwrap_err();
            let ManifestError::Sidecar { path, source } = &e else {
                panic!("{e:?}");
            };
            assert_eq!(path, &d.join("a.wav.json"));
            if want == "column speed_hz" {
                assert!(matches!(source, SidecarError::Row(_)));
            }
            let chain = format!("{:#}", anyhow::Error::from(e));
            assert!(chain.contains(want), "{text}: {chain}");
        }
    }
}
