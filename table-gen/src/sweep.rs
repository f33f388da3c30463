//! Sweeping the model over a bearing's calibration grid, in parallel, into a table.
//!
//! Every grid point is an independent simulation, so the result (and the table's bytes) is the
//! same whatever the number of threads or shards.

use estimator_core::table::{self, FaultKind, TableSpec};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bearing::Bearing;
use crate::model::{Excitation, FaultSpec, Integrator, Model, ModelError, Scenario, MODEL_VERSION};

/// One grid point of a table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridPoint {
    /// Fault kind.
    pub kind: FaultKind,
    /// Radial load, N.
    pub load_n: f64,
    /// Shaft speed, Hz.
    pub speed_hz: f64,
    /// Fault size, m.
    pub size_m: f64,
}

/// All grid points of a bearing's table, in storage order: kind, load, speed, size (fastest).
pub fn grid(b: &Bearing) -> Vec<GridPoint> {
    let mut points = Vec::new();
    for kind in ordered_kinds(b) {
        for &load_n in &b.grid_load_n {
            for &speed_hz in &b.grid_speed_hz {
                for &size_m in &b.grid_size_m {
                    points.push(GridPoint {
                        kind,
                        load_n,
                        speed_hz,
                        size_m,
                    });
                }
            }
        }
    }
    points
}

/// The bearing's kinds in the table's canonical order (outer, then inner).
pub fn ordered_kinds(b: &Bearing) -> Vec<FaultKind> {
    FaultKind::ALL
        .into_iter()
        .filter(|k| b.grid_kinds.contains(k))
        .collect()
}

/// The dual-impulse interval at one grid point as the table defines it (the bearing's
/// `table_integrator` and `table_dt_s`), s (`None`: the element never unloads).
pub fn table_interval(model: &Model, p: &GridPoint) -> Result<Option<f64>, ModelError> {
    let b = model.bearing();
    interval_at(model, p, b.table_dt_s, b.table_integrator)
}

/// The dual-impulse interval at one grid point with a given integrator (and RK4 step
/// `dt_s`), s (`None`: the element never unloads).
pub fn interval_at(
    model: &Model,
    p: &GridPoint,
    dt_s: f64,
    integrator: Integrator,
) -> Result<Option<f64>, ModelError> {
    Ok(model
        .passage_events(&grid_scenario(p, dt_s, integrator))?
        .interval_s())
}

/// The scenario of a grid point as the table defines it: the paper's pivot path, no impact
/// force, with the given integrator (and RK4 step `dt_s`).
pub fn grid_scenario(p: &GridPoint, dt_s: f64, integrator: Integrator) -> Scenario {
    Scenario {
        fault: Some(FaultSpec {
            kind: p.kind,
            size_m: p.size_m,
            excitation: Excitation::Paper,
        }),
        load_n: p.load_n,
        speed_hz: p.speed_hz,
        impact: false,
        dt_s,
        integrator,
    }
}

/// Why a sweep or its table failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The model failed at a grid point.
    #[error(
        "model failed at {} {:.3} mm, {} N, {} Hz: {error}",
        point.kind,
        point.size_m * 1e3,
        point.load_n,
        point.speed_hz
    )]
    Model {
        /// The point.
        point: GridPoint,
        /// The failure.
        #[source]
        error: ModelError,
    },
    /// The values could not be encoded.
    #[error("cannot encode the table: {0}")]
    Encode(#[source] table::EncodeError),
    /// A shard does not belong to this bearing or the shards do not tile the grid.
    #[error("{0}")]
    Shards(String),
}

/// Simulate `points` on the current rayon pool as the table defines them
/// (`table_interval`), calling `tick` after each point. Output order is the input order.
pub fn sweep(
    model: &Model,
    points: &[GridPoint],
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<Option<f64>>, SweepError> {
    points
        .par_iter()
        .map(|p| {
            let r =
                table_interval(model, p).map_err(|error| SweepError::Model { point: *p, error });
            tick();
            r
        })
        .collect()
}

/// Encode the intervals of every grid point (storage order) into table bytes.
pub fn encode_table(b: &Bearing, intervals_s: &[Option<f64>]) -> Result<Vec<u8>, SweepError> {
    let kinds = ordered_kinds(b);
    let spec = TableSpec {
        bearing_name: &b.name,
        geometry: b.geometry,
        definition_hash: b.definition_hash(),
        model_version: MODEL_VERSION,
        rig_load_n: b.rig_load_n,
        kinds: &kinds,
        load_axis_n: &b.grid_load_n,
        speed_axis_hz: &b.grid_speed_hz,
        size_axis_m: &b.grid_size_m,
    };
    let mut out = vec![0u8; table::encoded_len(&spec)];
    let n = table::encode(&spec, intervals_s, &mut out).map_err(SweepError::Encode)?;
    out.truncate(n);
    Ok(out)
}

/// Sweep the whole grid of `b` on the current rayon pool, calling `tick` after each point,
/// and encode the table: the bytes `table-gen build` writes for `b`.
pub fn build_table(b: &Bearing, tick: &(dyn Fn() + Sync)) -> Result<Vec<u8>, SweepError> {
    let model = Model::new(b);
    let values = sweep(&model, &grid(b), tick)?;
    encode_table(b, &values)
}

/// A slice of a sweep, for sharing a build between CI jobs (`--shard K/N`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shard {
    /// Always `SHARD_MAGIC`.
    pub magic: [u8; 4],
    /// Bearing name.
    pub bearing: String,
    /// Definition hash of the bearing (shards of different definitions do not merge).
    pub definition_hash: u64,
    /// Model version.
    pub model_version: u32,
    /// Number of grid points in the whole table.
    pub total: u64,
    /// Index of this shard's first grid point.
    pub start: u64,
    /// Intervals, s, of grid points `start..start + values.len()`.
    pub values: Vec<Option<f64>>,
}

/// Magic bytes of a shard file.
pub const SHARD_MAGIC: [u8; 4] = *b"SPGS";

/// The grid-point range of shard `k` (0-based) of `n`.
pub fn shard_range(total: usize, k: usize, n: usize) -> std::ops::Range<usize> {
    let start = total * k / n;
    let end = total * (k + 1) / n;
    start..end
}

/// Join shards (any order) into the full list of intervals, checking they tile the grid.
pub fn merge(b: &Bearing, mut shards: Vec<Shard>) -> Result<Vec<Option<f64>>, SweepError> {
    let total = grid(b).len() as u64;
    shards.sort_by_key(|s| s.start);
    let mut values = Vec::with_capacity(total as usize);
    for s in &shards {
        if s.magic != SHARD_MAGIC {
            return Err(SweepError::Shards("not a shard file".into()));
        }
        if s.definition_hash != b.definition_hash()
            || s.model_version != MODEL_VERSION
            || s.total != total
        {
            return Err(SweepError::Shards(format!(
                "shard of {} (hash {:016x}) does not belong to {} (hash {:016x})",
                s.bearing,
                s.definition_hash,
                b.name,
                b.definition_hash()
            )));
        }
        if s.start != values.len() as u64 {
            return Err(SweepError::Shards(format!(
                "shards leave a gap or overlap at grid point {} (next shard starts at {})",
                values.len(),
                s.start
            )));
        }
        values.extend_from_slice(&s.values);
    }
    if values.len() as u64 != total {
        return Err(SweepError::Shards(format!(
            "shards cover {} of {total} grid points",
            values.len()
        )));
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use std::error::Error;

    use super::*;

    #[test]
    fn a_failed_point_keeps_the_model_error_as_its_source() {
        let b = Bearing::load("../tables/NU1007.toml".as_ref()).unwrap();
        let model = Model::new(&b);
        let bad = GridPoint {
            kind: FaultKind::Outer,
            load_n: -1.0,
            speed_hz: 4.0,
            size_m: 0.48e-3,
        };
        let e = sweep(&model, &[bad], &|| {}).unwrap_err();
        assert!(matches!(e, SweepError::Model { .. }), "{e}");
        let source = e.source().expect("the model error is the source");
        let model_error = source.downcast_ref::<ModelError>().unwrap();
        assert!(
            matches!(model_error, ModelError::BadScenario(_)),
            "{model_error}"
        );
    }
}
