//! Static solids and their boundary particles.
//!
//! Solids are plain data: a [`TriangleMesh`] (or a primitive box, sphere or cylinder turned into one) placed by
//! a [`Transform`]. [`sampling`] turns the container walls and every solid into boundary particles once, and
//! [`akinci2012`] gives each its volume Vᵦ and pseudo-mass ψᵦ = ρ₀ Vᵦ (Akinci et al. 2012, eqs. 4–5), stored with a
//! static grid for the fluid→boundary neighbour search.

pub(crate) mod akinci2012;
pub(crate) mod mesh_distance;
pub(crate) mod morris;
pub(crate) mod moving;
pub(crate) mod primitives;
pub(crate) mod sampling;
pub(crate) mod static_maps;
pub(crate) mod volume_map;
pub(crate) mod wall_lattice;
pub(crate) mod wall_tables;

pub use akinci2012::BoundaryParticles;
pub(crate) use moving::{MovingBoundary, SolidPose};

use crate::config::{invalid, positive};
use crate::rigid::Motion;
use crate::{ConfigError, Real, Vec3};
use glam::{Mat3, Quat};

/// A triangle mesh: vertex positions (m) and counter-clockwise triangles (outward normals) indexing them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions (m).
    pub vertices: Vec<Vec3>,
    /// Vertex indices of each triangle, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// The mesh with `f` applied to every vertex.
    pub fn mapped(&self, f: impl Fn(Vec3) -> Vec3) -> Self {
        Self { vertices: self.vertices.iter().map(|&v| f(v)).collect(), triangles: self.triangles.clone() }
    }

    /// The three corners of triangle `t`.
    #[inline]
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a as usize], self.vertices[b as usize], self.vertices[c as usize]]
    }

    /// Total surface area (m²).
    pub fn area(&self) -> Real {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// True when `p` lies inside the (closed) mesh: the parity of crossings of a fixed, slightly skewed ray.
    /// Open meshes give meaningless answers.
    pub fn contains(&self, p: Vec3) -> bool {
        let dir = Vec3::new(0.577_35, 0.577_4, 0.577_3).normalize();
        let mut crossings = 0u32;
        for t in 0..self.triangles.len() {
            if ray_hits_triangle(p, dir, self.corners(t)).is_some() {
                crossings += 1;
            }
        }
        crossings % 2 == 1
    }

    /// Distance (m) along the unit direction `dir` from `origin` to the nearest triangle hit beyond
    /// `min_distance`, if any.
    pub fn first_hit(&self, origin: Vec3, dir: Vec3, min_distance: Real) -> Option<Real> {
        (0..self.triangles.len())
            .filter_map(|t| ray_hits_triangle(origin, dir, self.corners(t)))
            .filter(|&s| s > min_distance)
            .reduce(Real::min)
    }
}

/// Möller–Trumbore ray/triangle test for the ray `origin + s·dir`, `s > 0`: the ray parameter `s` of the hit.
fn ray_hits_triangle(origin: Vec3, dir: Vec3, [a, b, c]: [Vec3; 3]) -> Option<Real> {
    let e1 = b - a;
    let e2 = c - a;
    let pv = dir.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = origin - a;
    let u = tv.dot(pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = tv.cross(e1);
    let v = dir.dot(qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let s = e2.dot(qv) * inv;
    (s > 0.0).then_some(s)
}

/// Placement of a solid: scale first, then rotate about `rotation_axis` by `rotation_angle_deg`, then translate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Translation (m).
    pub translation: Vec3,
    /// Rotation axis (any length > 0; ignored when the angle is zero).
    pub rotation_axis: Vec3,
    /// Rotation angle about the axis (degrees, right-handed).
    pub rotation_angle_deg: Real,
    /// Scale factor per axis (dimensionless, > 0).
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self { translation: Vec3::ZERO, rotation_axis: Vec3::Y, rotation_angle_deg: 0.0, scale: Vec3::ONE }
    }
}

impl Transform {
    /// The rotation as a matrix.
    pub fn rotation(&self) -> Mat3 {
        if self.rotation_angle_deg == 0.0 {
            return Mat3::IDENTITY;
        }
        let axis = self.rotation_axis.normalize();
        Mat3::from_quat(Quat::from_axis_angle(axis, self.rotation_angle_deg.to_radians()))
    }

    /// Maps a point from the solid's own frame to the world (m).
    pub fn apply(&self, p: Vec3) -> Vec3 {
        self.rotation() * (p * self.scale) + self.translation
    }
}

/// The geometry of a solid, in its own frame (before the [`Transform`]).
#[derive(Debug, Clone, PartialEq)]
pub enum SolidShape {
    /// A closed triangle mesh (e.g. loaded from an OBJ file by `meniscus-io`).
    Mesh(TriangleMesh),
    /// A box centred at the origin with these half extents (m).
    Box {
        /// Half the edge lengths (m).
        half_extents: Vec3,
    },
    /// A sphere centred at the origin (m).
    Sphere {
        /// Radius (m).
        radius: Real,
    },
    /// A cylinder along y centred at the origin (m).
    Cylinder {
        /// Radius (m).
        radius: Real,
        /// Height along y (m).
        height: Real,
    },
}

/// How a solid moves.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum SolidMotion {
    /// Fixed in place.
    #[default]
    Static,
    /// Follows a prescribed motion of its initial placement; pushes the fluid, feels nothing.
    Kinematic(Motion),
    /// A free rigid body of uniform `density` (kg/m³), two-way coupled with the fluid (Akinci et al. 2012).
    Dynamic {
        /// Density of the body (kg/m³).
        density: Real,
    },
}

/// A solid obstacle: static, moving on a prescribed path, or a free rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    /// Geometry in the solid's frame.
    pub shape: SolidShape,
    /// Placement in the world (at t = 0 for moving solids).
    pub transform: Transform,
    /// Static, kinematic or dynamic.
    pub motion: SolidMotion,
    /// No-slip (true): the fluid's tangential velocity relative to the wall is damped with the friction
    /// coefficient `solver.dfsph.boundary_viscosity` (m²/s). Free slip (false): no friction against this solid.
    /// Static solids always use `boundary_viscosity` (as before).
    pub no_slip: bool,
    /// The solid is everything outside the mesh: a container seen from inside (a bowl, a pipe, a tank with a
    /// sloping floor; SPlisHSPlasH's `mapInvert`). Needs volume maps and a static solid.
    pub inside: bool,
}

impl Solid {
    /// The solid as a world-space triangle mesh; primitives are tessellated finely enough for boundary
    /// particles `spacing` apart (m).
    pub fn world_mesh(&self, spacing: Real) -> TriangleMesh {
        let local = match &self.shape {
            SolidShape::Mesh(m) => m.clone(),
            SolidShape::Box { half_extents } => primitives::box_mesh(*half_extents),
            SolidShape::Sphere { radius } => primitives::sphere_mesh(*radius, spacing),
            SolidShape::Cylinder { radius, height } => primitives::cylinder_mesh(*radius, *height, spacing),
        };
        let mut mesh = local.mapped(|p| self.transform.apply(p));
        // A mirroring scale flips the winding; restore outward normals.
        let s = self.transform.scale;
        if s.x * s.y * s.z < 0.0 {
            for t in &mut mesh.triangles {
                t.swap(1, 2);
            }
        }
        mesh
    }

    /// Checks sizes, indices and the transform; `key` is the scene-file path of the solid (e.g. `solids[0]`).
    pub fn validate(&self, key: &str) -> Result<(), ConfigError> {
        match &self.shape {
            SolidShape::Mesh(m) => {
                if m.triangles.is_empty() {
                    return Err(invalid(&format!("{key}.mesh"), "no triangles", "a mesh with at least one triangle"));
                }
                let n = m.vertices.len() as u32;
                if m.triangles.iter().flatten().any(|&i| i >= n) {
                    return Err(invalid(
                        &format!("{key}.mesh"),
                        "a vertex index out of range",
                        "triangles indexing existing vertices",
                    ));
                }
                if m.vertices.iter().any(|v| !v.is_finite()) {
                    return Err(invalid(&format!("{key}.mesh"), "a non-finite vertex", "finite vertex coordinates"));
                }
            }
            SolidShape::Box { half_extents: h } => {
                for (axis, v) in ["x", "y", "z"].iter().zip(h.to_array()) {
                    positive(&format!("{key}.size.{axis}"), v)?;
                }
            }
            SolidShape::Sphere { radius } => positive(&format!("{key}.radius"), *radius)?,
            SolidShape::Cylinder { radius, height } => {
                positive(&format!("{key}.radius"), *radius)?;
                positive(&format!("{key}.height"), *height)?;
            }
        }
        let t = &self.transform;
        if !t.translation.is_finite() {
            return Err(invalid(&format!("{key}.translation"), t.translation, "three finite numbers (m)"));
        }
        for (axis, v) in ["x", "y", "z"].iter().zip(t.scale.to_array()) {
            positive(&format!("{key}.scale.{axis}"), v)?;
        }
        if !t.rotation_angle_deg.is_finite()
            || (t.rotation_angle_deg != 0.0 && !(t.rotation_axis.is_finite() && t.rotation_axis.length() > 0.0))
        {
            return Err(invalid(
                &format!("{key}.rotation"),
                format!("{} about {}", t.rotation_angle_deg, t.rotation_axis),
                "a finite angle (degrees) about a non-zero axis",
            ));
        }
        self.validate_motion(key)
    }

    /// True unless the solid is static.
    pub fn is_moving(&self) -> bool {
        !matches!(self.motion, SolidMotion::Static | SolidMotion::Kinematic(Motion::Static))
    }

    fn validate_motion(&self, key: &str) -> Result<(), ConfigError> {
        match &self.motion {
            SolidMotion::Static => Ok(()),
            SolidMotion::Dynamic { density } => positive(&format!("{key}.density"), *density),
            SolidMotion::Kinematic(m) => {
                let finite = match m {
                    Motion::Static => true,
                    Motion::ConstantVelocity { velocity, until } => {
                        velocity.is_finite() && until.is_none_or(|u| u.is_finite())
                    }
                    Motion::Oscillation { amplitude, frequency, phase } => {
                        amplitude.is_finite() && frequency.is_finite() && *frequency >= 0.0 && phase.is_finite()
                    }
                    Motion::Rotation { center, axis, rate } => {
                        center.is_finite() && axis.is_finite() && axis.length() > 0.0 && rate.is_finite()
                    }
                    Motion::Keyframes { keys, .. } => {
                        !keys.is_empty()
                            && keys.windows(2).all(|w| w[0].time < w[1].time)
                            && keys.iter().all(|k| k.time.is_finite() && k.translation.is_finite())
                    }
                };
                if finite {
                    Ok(())
                } else {
                    Err(invalid(
                        &format!("{key}.motion"),
                        format!("{m:?}"),
                        "finite values (a non-zero rotation axis, keyframe times increasing)",
                    ))
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_mesh_contains_its_inside_only() {
        let solid = Solid {
            shape: SolidShape::Box { half_extents: Vec3::new(0.5, 0.25, 0.1) },
            transform: Transform {
                translation: Vec3::new(1.0, 0.0, 0.0),
                rotation_axis: Vec3::Z,
                rotation_angle_deg: 90.0,
                scale: Vec3::ONE,
            },
            motion: SolidMotion::Static,
            no_slip: true,
            inside: false,
        };
        let m = solid.world_mesh(0.05);
        assert!(m.contains(Vec3::new(1.0, 0.0, 0.0)));
        assert!(m.contains(Vec3::new(1.2, 0.4, 0.05)));
        assert!(!m.contains(Vec3::new(1.0, 0.6, 0.0)));
        assert!(!m.contains(Vec3::new(1.4, 0.0, 0.0)));
        assert!((m.area() - 2.0 * (1.0 * 0.5 + 1.0 * 0.2 + 0.5 * 0.2)).abs() < 1e-4);
    }

    #[test]
    fn invalid_solids_name_their_key() {
        let solid = Solid {
            shape: SolidShape::Sphere { radius: -1.0 },
            transform: Transform::default(),
            motion: SolidMotion::Static,
            no_slip: true,
            inside: false,
        };
        let err = solid.validate("solids[2]").unwrap_err().to_string();
        assert!(err.contains("solids[2].radius"), "{err}");
    }
}
