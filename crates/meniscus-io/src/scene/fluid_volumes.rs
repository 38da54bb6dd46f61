//! `[[fluid.meshes]]` (closed OBJ meshes filled with fluid on the particle lattice) and `[[fluid.particles]]`
//! (fluid particles read from a particle file) tables, each a file placed by a transform like `[[solids]]`.

use super::KeyedError;
use super::solids::mesh;
use meniscus_sph::{FluidMesh, Real, Transform, Vec3};
use serde::Deserialize;
use std::path::Path;

/// A file placed in the scene: scale first, then the rotation, then the translation.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlacedFile {
    /// Relative to the scene file (built-in scenes: a mesh shipped in `scenes/`).
    file: String,
    /// Translation (m).
    #[serde(default)]
    translation: [Real; 3],
    #[serde(default = "default_axis")]
    rotation_axis: [Real; 3],
    /// Degrees about `rotation_axis`.
    #[serde(default)]
    rotation_angle: Real,
    /// Scale per axis (dimensionless).
    #[serde(default = "default_scale")]
    scale: [Real; 3],
}

fn default_axis() -> [Real; 3] {
    [0.0, 1.0, 0.0]
}

fn default_scale() -> [Real; 3] {
    [1.0; 3]
}

impl PlacedFile {
    fn transform(&self) -> Transform {
        Transform {
            translation: Vec3::from(self.translation),
            rotation_axis: Vec3::from(self.rotation_axis),
            rotation_angle_deg: self.rotation_angle,
            scale: Vec3::from(self.scale),
        }
    }
}

/// The fluid meshes; `scene_path` is the scene file (`None` for built-ins) that paths are relative to.
pub(super) fn fluid_meshes(sections: &[PlacedFile], scene_path: Option<&Path>) -> Result<Vec<FluidMesh>, KeyedError> {
    let one = |(i, s): (usize, &PlacedFile)| {
        let mesh = mesh(&s.file, scene_path).map_err(|m| (format!("fluid.meshes[{i}].file"), m))?;
        Ok(FluidMesh { mesh, transform: s.transform() })
    };
    sections.iter().enumerate().map(one).collect()
}

/// The particles of every `[[fluid.particles]]` file (`.vtu`, `.ply`, `.xyz`, `.bgeo`), placed (m).
pub(super) fn fluid_particles(sections: &[PlacedFile], scene_path: Option<&Path>) -> Result<Vec<Vec3>, KeyedError> {
    let mut out = Vec::new();
    for (i, s) in sections.iter().enumerate() {
        let key = format!("fluid.particles[{i}].file");
        let scene = scene_path.ok_or_else(|| (key.clone(), "a particle file needs a scene read from a file".into()))?;
        let path = scene.parent().unwrap_or(Path::new(".")).join(&s.file);
        let points = crate::particle_input::read_particle_positions(&path).map_err(|e| (key, e.to_string()))?;
        let t = s.transform();
        out.extend(points.into_iter().map(|p| t.apply(p)));
    }
    Ok(out)
}
