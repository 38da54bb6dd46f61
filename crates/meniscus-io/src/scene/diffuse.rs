//! The `[diffuse]` table: spray, foam and bubbles (Ihmsen et al. 2012, `meniscus_sph::diffuse_ihmsen2012`).
//! Off unless `enabled = true` (or `meniscus run --diffuse`); every other key overrides one default.

use super::KeyedError;
use meniscus_sph::DiffuseParams;
use meniscus_sph::Real;
use serde::Deserialize;

/// `[diffuse]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DiffuseSection {
    #[serde(default)]
    enabled: bool,
    trapped_air: Option<[Real; 2]>,
    wave_crest: Option<[Real; 2]>,
    kinetic_energy: Option<[Real; 2]>,
    trapped_air_rate: Option<Real>,
    wave_crest_rate: Option<Real>,
    lifetime: Option<Real>,
    buoyancy: Option<Real>,
    drag: Option<Real>,
    spray_below: Option<u32>,
    bubble_above: Option<u32>,
    max_particles: Option<usize>,
}

impl DiffuseSection {
    /// The parameters (also when not enabled, so `meniscus run --diffuse` uses the scene's), checked; an
    /// error names the key.
    pub(super) fn params(&self) -> Result<(bool, DiffuseParams), KeyedError> {
        let d = DiffuseParams::default();
        let params = DiffuseParams {
            trapped_air: self.trapped_air.unwrap_or(d.trapped_air),
            wave_crest: self.wave_crest.unwrap_or(d.wave_crest),
            kinetic_energy: self.kinetic_energy.unwrap_or(d.kinetic_energy),
            trapped_air_rate: self.trapped_air_rate.unwrap_or(d.trapped_air_rate),
            wave_crest_rate: self.wave_crest_rate.unwrap_or(d.wave_crest_rate),
            lifetime: self.lifetime.unwrap_or(d.lifetime),
            buoyancy: self.buoyancy.unwrap_or(d.buoyancy),
            drag: self.drag.unwrap_or(d.drag),
            spray_below: self.spray_below.unwrap_or(d.spray_below),
            bubble_above: self.bubble_above.unwrap_or(d.bubble_above),
            max_particles: self.max_particles.unwrap_or(d.max_particles),
        };
        if let Some((name, value)) = params.invalid_field() {
            let expected = match name {
                "drag" => "between 0 and 1",
                "bubble_above" => "at least spray_below",
                "trapped_air" | "wave_crest" | "kinetic_energy" => "[min, max] with 0 ≤ min < max",
                _ => "finite and ≥ 0",
            };
            return Err((format!("diffuse.{name}"), format!("{value} is invalid: expected {expected}")));
        }
        Ok((self.enabled, params))
    }
}
