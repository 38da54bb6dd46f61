//! Initial fluid given other than as boxes: closed meshes filled on the fluid lattice ([`FluidMesh`]), and
//! particle positions listed one by one (`WorldConfig::fluid_particles`).
//!
//! A mesh is filled the way SPlisHSPlasH samples a `FluidModels` mesh in its regular mode
//! (`VolumeSampling::sampleMesh`, mode 0): in the mesh's own frame after scaling, a cubic lattice of spacing
//! 2r starts at the scaled mesh's bounding-box corner and places a point at the centre of every voxel,
//! `min + r + 2r·(i, j, k)`, for voxel corners up to the box's far faces; the points inside the mesh are kept
//! and then rotated and translated into the world.

use crate::boundary::{Transform, TriangleMesh};
use crate::config::{invalid, positive};
use crate::{Aabb, ConfigError, Real, Vec3};
use rayon::prelude::*;

mod rows;

/// A closed triangle mesh whose inside is initially fluid at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct FluidMesh {
    /// The mesh in its own frame (m before scaling); it must be closed (watertight) for the inside test.
    pub mesh: TriangleMesh,
    /// Placement: scale, then rotation, then translation. The lattice is aligned with the scaled mesh's
    /// frame, so a rotated mesh gives a rotated lattice.
    pub transform: Transform,
}

impl FluidMesh {
    /// The scaled mesh's bounding box in its own frame (m), `None` for a mesh without vertices.
    fn scaled_bounds(&self) -> Option<Aabb> {
        let scaled: Vec<Vec3> = self.mesh.vertices.iter().map(|&v| v * self.transform.scale).collect();
        Aabb::from_points(&scaled)
    }

    /// The bounding box of the placed mesh in the world (m), `None` for a mesh without vertices.
    pub fn world_bounds(&self) -> Option<Aabb> {
        let placed: Vec<Vec3> = self.mesh.vertices.iter().map(|&v| self.transform.apply(v)).collect();
        Aabb::from_points(&placed)
    }

    /// Number of lattice points per axis tested for particles of radius `radius` (m).
    fn lattice_counts(bounds: &Aabb, radius: Real) -> [usize; 3] {
        let spacing = 2.0 * radius;
        // Voxel corners min + 2r·i up to and including the far face, as SPlisHSPlasH's `x <= max` loop.
        let n = |e: Real| (e / spacing + 1e-4).floor().max(0.0) as usize + 1;
        let s = bounds.size();
        [n(s.x), n(s.y), n(s.z)]
    }

    /// An upper bound on the particles [`Self::fill`] creates (the lattice points of the bounding box).
    /// Saturates instead of overflowing for absurd sizes.
    pub fn lattice_points(&self, radius: Real) -> usize {
        let counts = self.scaled_bounds().map_or([0; 3], |b| Self::lattice_counts(&b, radius));
        counts.iter().fold(1usize, |n, &c| n.saturating_mul(c))
    }

    /// World positions (m) of the lattice points (spacing 2 · `radius`) inside the mesh. Each lattice row along x
    /// is tested at once against the triangles over it (`fluid_volume/rows.rs`); rows run in parallel.
    pub fn fill(&self, radius: Real) -> Vec<Vec3> {
        let Some(bounds) = self.scaled_bounds() else { return Vec::new() };
        let local = self.mesh.mapped(|v| v * self.transform.scale);
        let [nx, ny, nz] = Self::lattice_counts(&bounds, radius);
        let spacing = 2.0 * radius;
        let first = bounds.min + Vec3::splat(radius);
        let caster = rows::RowCaster::new(&local, [bounds.min.y, bounds.min.z], spacing, [ny, nz]);
        let rotation = self.transform.rotation();
        let row = |index: usize| {
            let (y, z) = (first.y + (index % ny) as Real * spacing, first.z + (index / ny) as Real * spacing);
            let crossings = if y <= bounds.max.y && z <= bounds.max.z { caster.crossings(y, z) } else { Vec::new() };
            (0..nx)
                .map(|i| Vec3::new(first.x + i as Real * spacing, y, z))
                .filter(|p| p.x <= bounds.max.x && rows::inside(&crossings, p.x))
                .map(|p| rotation * p + self.transform.translation)
                .collect::<Vec<_>>()
        };
        (0..ny * nz).into_par_iter().flat_map_iter(row).collect()
    }

    /// Checks the placement, that the mesh has triangles, and that its placed bounding box lies in
    /// `container` (touching allowed). `key` names the entry in errors (`fluid.meshes[0]`).
    pub fn validate(&self, key: &str, container: &Aabb) -> Result<(), ConfigError> {
        let t = &self.transform;
        for (a, s) in t.scale.to_array().iter().enumerate() {
            positive(&format!("{key}.scale[{a}]"), *s)?;
        }
        if !t.translation.is_finite() || !t.rotation_axis.is_finite() || !t.rotation_angle_deg.is_finite() {
            return Err(invalid(&format!("{key}.translation"), t.translation, "finite numbers"));
        }
        if t.rotation_angle_deg != 0.0 && t.rotation_axis.length() == 0.0 {
            return Err(invalid(&format!("{key}.rotation_axis"), t.rotation_axis, "a non-zero axis"));
        }
        let Some(bounds) = self.world_bounds().filter(|_| !self.mesh.triangles.is_empty()) else {
            return Err(invalid(key, "an empty mesh", "a closed mesh with triangles"));
        };
        if !container.contains_box(&bounds, 1e-6) {
            let placed = format!("a mesh placed in {{ min = {:?}, max = {:?} }}", bounds.min, bounds.max);
            return Err(invalid(key, placed, "a mesh inside the container"));
        }
        Ok(())
    }
}

/// Checks that every listed fluid particle position (m) is finite and inside `container`.
pub(crate) fn validate_particles(positions: &[Vec3], container: &Aabb) -> Result<(), ConfigError> {
    let outside = positions.iter().position(|p| !p.is_finite() || !container.expanded(1e-6).contains(*p));
    match outside {
        None => Ok(()),
        Some(i) => Err(invalid(
            "fluid.particles",
            format!("particle {i} at {}", positions[i]),
            "finite positions inside the container",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::primitives;

    fn unit_cube() -> TriangleMesh {
        primitives::box_mesh(Vec3::splat(0.5))
    }

    #[test]
    fn a_cube_fills_with_voxel_centres_from_its_corner() {
        let fluid = FluidMesh { mesh: unit_cube(), transform: Transform::default() };
        let points = fluid.fill(0.05);
        // Edge 1 m, spacing 0.1 m: voxel centres -0.45 … 0.45, ten per axis (the eleventh, 0.55, is outside).
        assert_eq!(points.len(), 1000);
        let b = Aabb::from_points(&points).unwrap();
        assert!((b.min - Vec3::splat(-0.45)).abs().max_element() < 1e-5, "{b:?}");
        assert!((b.max - Vec3::splat(0.45)).abs().max_element() < 1e-5, "{b:?}");
        assert_eq!(fluid.lattice_points(0.05), 11 * 11 * 11);
    }

    /// The row casting keeps exactly the lattice points that the per-point parity test of
    /// [`TriangleMesh::contains`] keeps, on a curved mesh turned off the lattice's axes.
    #[test]
    fn rows_agree_with_the_per_point_inside_test() {
        let transform = Transform {
            translation: Vec3::new(0.1, 0.2, 0.3),
            rotation_axis: Vec3::new(1.0, 2.0, 0.5),
            rotation_angle_deg: 37.0,
            scale: Vec3::new(1.0, 0.6, 0.8),
        };
        let mesh = primitives::sphere_mesh(0.3, 0.04);
        let radius = 0.013;
        let fluid = FluidMesh { mesh: mesh.clone(), transform };
        let fast = fluid.fill(radius);
        let local = mesh.mapped(|v| v * transform.scale);
        let bounds = Aabb::from_points(&local.vertices).unwrap();
        let [nx, ny, nz] = FluidMesh::lattice_counts(&bounds, radius);
        let mut slow = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p =
                        bounds.min + Vec3::splat(radius) + Vec3::new(i as Real, j as Real, k as Real) * 2.0 * radius;
                    if local.contains(p) {
                        slow.push(transform.rotation() * p + transform.translation);
                    }
                }
            }
        }
        assert!(slow.len() > 1000, "{}", slow.len());
        assert_eq!(fast, slow);
    }

    #[test]
    fn scale_rotation_and_translation_are_applied() {
        let transform = Transform {
            translation: Vec3::new(1.0, 2.0, 3.0),
            rotation_axis: Vec3::Z,
            rotation_angle_deg: 90.0,
            scale: Vec3::new(0.4, 0.2, 0.2),
        };
        let points = FluidMesh { mesh: unit_cube(), transform }.fill(0.05);
        assert_eq!(points.len(), 4 * 2 * 2);
        let b = Aabb::from_points(&points).unwrap();
        // Local x (4 points, ±0.15) becomes world y; local y (2 points, ±0.05) world −x.
        assert!((b.min - Vec3::new(0.95, 1.85, 2.95)).abs().max_element() < 1e-5, "{b:?}");
        assert!((b.max - Vec3::new(1.05, 2.15, 3.05)).abs().max_element() < 1e-5, "{b:?}");
    }

    #[test]
    fn a_mesh_outside_the_container_or_without_triangles_is_refused() {
        let container = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let moved = Transform { translation: Vec3::splat(0.5), ..Transform::default() };
        assert!(FluidMesh { mesh: unit_cube(), transform: moved }.validate("fluid.meshes[0]", &container).is_ok());
        let far = Transform { translation: Vec3::splat(0.9), ..Transform::default() };
        let e = FluidMesh { mesh: unit_cube(), transform: far }.validate("fluid.meshes[0]", &container).unwrap_err();
        assert!(e.to_string().contains("fluid.meshes[0]") && e.to_string().contains("container"), "{e}");
        let empty = FluidMesh { mesh: TriangleMesh::default(), transform: moved };
        assert!(empty.validate("fluid.meshes[1]", &container).unwrap_err().to_string().contains("fluid.meshes[1]"));
        let e = validate_particles(&[Vec3::splat(0.5), Vec3::new(0.5, 1.5, 0.5)], &container).unwrap_err();
        assert!(e.to_string().contains("particle 1"), "{e}");
    }
}
