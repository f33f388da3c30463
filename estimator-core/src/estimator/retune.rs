//! The trigger's and the spectrum's set-up for a shaft speed and a detection rate: what
//! [`Estimator::configure`](super::Estimator::configure), a speed change and the band's start
//! rebuild.

use super::{check_speed, Config, ConfigError};
use crate::fault_kind::FaultAnalyzer;
use crate::impulse::{DetectorConfig, Trigger};
use crate::kinematics::Frequencies;
use crate::table::Table;

/// The speed-dependent part of [`Estimator::set_speed_hz`]: the spectrum's bins (keeping
/// their evidence within `keep_rel` of its speed) and the trigger's refractory period for
/// `shaft_hz` (checked first; on error nothing changes). Not generic: compiled once, in
/// this crate.
#[inline(never)]
pub(super) fn retune_speed(
    table: &Table<'_>,
    spectrum: &mut FaultAnalyzer,
    trigger: &mut Trigger,
    shaft_hz: f32,
    keep_rel: f32,
) -> Result<(), ConfigError> {
    check_speed(shaft_hz)?;
    let freqs = table.geometry().frequencies(f64::from(shaft_hz));
    spectrum.set_frequencies(&freqs, keep_rel)?;
    trigger.set_refractory_s(0.5 / freqs.bpfo_hz.max(freqs.bpfi_hz) as f32);
    Ok(())
}

/// The pulse trigger for an envelope at `fs_hz` (the detection rate).
pub(super) fn detection_trigger(
    cfg: &Config,
    fs_hz: f32,
    freqs: &Frequencies,
) -> Result<Trigger, ConfigError> {
    let bpf = freqs.bpfo_hz.max(freqs.bpfi_hz) as f32;
    let mut dcfg = DetectorConfig::new(fs_hz, bpf);
    dcfg.threshold_k = cfg.threshold_k;
    Trigger::new(dcfg).map_err(ConfigError::Detector)
}
