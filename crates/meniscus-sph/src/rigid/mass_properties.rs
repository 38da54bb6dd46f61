//! Mass, centre of mass and inertia tensor of a closed triangle mesh of uniform density, by the divergence
//! theorem over signed tetrahedra from the origin (Mirtich 1996, "Fast and Accurate Computation of Polyhedral
//! Mass Properties"; in the compact tetrahedron form of Tonon 2004, "Explicit exact formulas for the 3-D
//! tetrahedron inertia tensor in terms of its vertex coordinates", eqs. 2–3).

use crate::{Real, Vec3};
use glam::{DMat3, DVec3, Mat3};

/// Mass properties of a rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MassProperties {
    /// Volume (m³).
    pub volume: Real,
    /// Mass (kg).
    pub mass: Real,
    /// Centre of mass (m), in the mesh's frame.
    pub center_of_mass: Vec3,
    /// Inertia tensor about the centre of mass, in the mesh's axes (kg·m²).
    pub inertia: Mat3,
}

/// Mass properties of the closed, outward-oriented mesh (`vertices`, `triangles`) at uniform `density`
/// (kg/m³). Returns `None` when the mesh encloses no positive volume (open or inside-out).
pub(crate) fn mass_properties(vertices: &[Vec3], triangles: &[[u32; 3]], density: Real) -> Option<MassProperties> {
    let mut volume = 0.0f64;
    let mut first = DVec3::ZERO;
    // Second moments ∫ x_i x_j dV, accumulated as a symmetric matrix.
    let mut second = DMat3::ZERO;
    for t in triangles {
        let [a, b, c] = t.map(|i| vertices[i as usize].as_dvec3());
        // Signed volume of the tetrahedron (0, a, b, c).
        let v = a.dot(b.cross(c)) / 6.0;
        volume += v;
        first += v * (a + b + c) / 4.0;
        // ∫ x xᵀ over the tetrahedron with one vertex at the origin: v/20 (Σ pᵢpᵢᵀ + (Σpᵢ)(Σpᵢ)ᵀ).
        let s = a + b + c;
        let outer = |p: DVec3, q: DVec3| DMat3::from_cols(p * q.x, p * q.y, p * q.z);
        second += (outer(a, a) + outer(b, b) + outer(c, c) + outer(s, s)) * (v / 20.0);
    }
    if volume.is_nan() || volume <= 0.0 {
        return None;
    }
    let com = first / volume;
    let rho = density as f64;
    // Second moment about the centre of mass, then I = tr(C) 𝟙 − C.
    let c = (second - DMat3::from_cols(com * com.x, com * com.y, com * com.z) * volume) * rho;
    let trace = c.x_axis.x + c.y_axis.y + c.z_axis.z;
    let inertia = DMat3::from_diagonal(DVec3::splat(trace)) - c;
    Some(MassProperties {
        volume: volume as Real,
        mass: (volume * rho) as Real,
        center_of_mass: com.as_vec3(),
        inertia: inertia.as_mat3(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box `[0, s]` as 12 outward triangles.
    fn box_mesh(s: Vec3) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let v: Vec<Vec3> =
            (0..8).map(|i| Vec3::new((i & 1) as Real, ((i >> 1) & 1) as Real, ((i >> 2) & 1) as Real) * s).collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let tris = quads.iter().flat_map(|q: &[u32; 4]| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
        (v, tris)
    }

    #[test]
    fn box_matches_the_analytic_values() {
        let s = Vec3::new(0.2, 0.3, 0.5);
        let (v, t) = box_mesh(s);
        let p = mass_properties(&v, &t, 500.0).unwrap();
        let vol = s.x * s.y * s.z;
        assert!((p.volume - vol).abs() < 1e-6);
        assert!((p.mass - 500.0 * vol).abs() < 1e-4);
        assert!((p.center_of_mass - s / 2.0).length() < 1e-6);
        let m = p.mass;
        let expected = Vec3::new(s.y * s.y + s.z * s.z, s.x * s.x + s.z * s.z, s.x * s.x + s.y * s.y) * (m / 12.0);
        let diag = Vec3::new(p.inertia.x_axis.x, p.inertia.y_axis.y, p.inertia.z_axis.z);
        assert!((diag - expected).length() < 1e-5 * expected.length(), "{diag} vs {expected}");
        assert!(p.inertia.x_axis.y.abs() < 1e-6 && p.inertia.x_axis.z.abs() < 1e-6 && p.inertia.y_axis.z.abs() < 1e-6);
    }

    #[test]
    fn inside_out_mesh_has_no_mass_properties() {
        let (v, t) = box_mesh(Vec3::ONE);
        let flipped: Vec<[u32; 3]> = t.iter().map(|&[a, b, c]| [a, c, b]).collect();
        assert!(mass_properties(&v, &flipped, 1000.0).is_none());
    }

    #[test]
    fn translation_moves_only_the_centre_of_mass() {
        let (v, t) = box_mesh(Vec3::new(1.0, 2.0, 3.0));
        let a = mass_properties(&v, &t, 1.0).unwrap();
        let shifted: Vec<Vec3> = v.iter().map(|&p| p + Vec3::new(5.0, -2.0, 1.0)).collect();
        let b = mass_properties(&shifted, &t, 1.0).unwrap();
        assert!((b.center_of_mass - a.center_of_mass - Vec3::new(5.0, -2.0, 1.0)).length() < 1e-5);
        assert!((b.inertia - a.inertia).abs_diff_eq(Mat3::ZERO, 1e-3));
    }
}
