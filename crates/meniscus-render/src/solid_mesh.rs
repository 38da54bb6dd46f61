//! CPU-side geometry of the solid pass: triangle meshes turned into shaded vertices (crease-angle
//! normals), and solid poses turned into model and normal matrices.

use glam::{Mat3, Mat4, Quat, Vec3};
use meniscus_sph::SolidPose;
use meniscus_sph::TriangleMesh;

/// Interleaved vertex: position (m) then unit normal.
pub(crate) type SolidVertex = [f32; 6];

/// Faces meeting at a vertex at less than this angle share a smoothed normal; sharper edges stay crisp
/// (a box keeps flat faces, a tessellated sphere or cylinder side looks round).
pub(crate) const CREASE_ANGLE_DEG: f32 = 35.0;

/// One vertex per triangle corner (so faces across a crease keep their own normals): the normal of a
/// corner is the area-weighted sum of the face normals at that vertex that lie within
/// [`CREASE_ANGLE_DEG`] of its own face's normal. Degenerate triangles are dropped.
pub(crate) fn shaded_vertices(mesh: &TriangleMesh, out: &mut Vec<SolidVertex>) {
    let n = mesh.vertices.len();
    let valid = |t: &[u32; 3]| t.iter().all(|&i| (i as usize) < n);
    // Face normals scaled by twice the area (the cross product), and their unit directions.
    let weighted: Vec<Vec3> = mesh
        .triangles
        .iter()
        .map(|t| {
            if !valid(t) {
                return Vec3::ZERO;
            }
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            (b - a).cross(c - a)
        })
        .collect();
    let unit: Vec<Vec3> = weighted.iter().map(|w| w.normalize_or_zero()).collect();
    // Faces around each vertex, compressed rows.
    let mut start = vec![0u32; n + 1];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if unit[t] != Vec3::ZERO {
            for &i in tri {
                start[i as usize + 1] += 1;
            }
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut faces = vec![0u32; start[n] as usize];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if unit[t] != Vec3::ZERO {
            for &i in tri {
                faces[fill[i as usize] as usize] = t as u32;
                fill[i as usize] += 1;
            }
        }
    }
    let cos_crease = CREASE_ANGLE_DEG.to_radians().cos();
    out.reserve(3 * mesh.triangles.len());
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if unit[t] == Vec3::ZERO {
            continue;
        }
        for &i in tri {
            let around = &faces[start[i as usize] as usize..start[i as usize + 1] as usize];
            let sum: Vec3 = around
                .iter()
                .filter(|&&f| unit[f as usize].dot(unit[t]) >= cos_crease)
                .map(|&f| weighted[f as usize])
                .sum();
            let normal = sum.normalize_or(unit[t]);
            let p = mesh.vertices[i as usize];
            out.push([p.x, p.y, p.z, normal.x, normal.y, normal.z]);
        }
    }
}

/// Per-solid instance data, laid out as the vertex attributes 2..=8 of `shaders/solids.wgsl`: the four
/// columns of the model matrix, then the three columns of the normal matrix (w unused).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct SolidInstance {
    model: [[f32; 4]; 4],
    normal: [[f32; 4]; 3],
}

impl SolidInstance {
    /// The identity placement (static solids: their mesh is already in the world).
    pub(crate) fn identity() -> Self {
        Self::from_matrix(Mat4::IDENTITY)
    }

    /// Instance data for the model matrix `model`: the normal matrix is the inverse transpose of its
    /// upper 3 × 3 block, which keeps normals perpendicular to surfaces under any invertible linear map
    /// (for the rigid poses of solids it equals the rotation).
    pub(crate) fn from_matrix(model: Mat4) -> Self {
        let normal = normal_matrix(model);
        let n = normal.to_cols_array_2d();
        Self {
            model: model.to_cols_array_2d(),
            normal: [
                [n[0][0], n[0][1], n[0][2], 0.0],
                [n[1][0], n[1][1], n[1][2], 0.0],
                [n[2][0], n[2][1], n[2][2], 0.0],
            ],
        }
    }
}

/// The model matrix of a solid pose: its meshes are given at the initial placement, and the pose maps
/// such a point x₀ to R x₀ + T (`SolidPose::rotation`, `SolidPose::translation`).
pub(crate) fn pose_matrix(pose: &SolidPose) -> Mat4 {
    rigid_matrix(pose.rotation, pose.translation)
}

/// x ↦ R x + T as a 4 × 4 matrix.
pub(crate) fn rigid_matrix(rotation: Quat, translation: Vec3) -> Mat4 {
    Mat4::from_rotation_translation(rotation.normalize(), translation)
}

/// Inverse transpose of the upper 3 × 3 block of `model` (identity when that block is singular).
pub(crate) fn normal_matrix(model: Mat4) -> Mat3 {
    let m = Mat3::from_mat4(model);
    let det = m.determinant();
    if det.abs() < 1e-20 || !det.is_finite() { Mat3::IDENTITY } else { m.inverse().transpose() }
}

/// The instance of every solid for `count` meshes: identity unless `poses` moves it (poses naming a
/// solid index outside `0..count` are ignored).
pub(crate) fn instances_for(count: usize, poses: &[SolidPose], out: &mut Vec<SolidInstance>) {
    out.clear();
    out.resize(count, SolidInstance::identity());
    for pose in poses {
        if let Some(slot) = out.get_mut(pose.solid_index) {
            *slot = SolidInstance::from_matrix(pose_matrix(pose));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> TriangleMesh {
        meniscus_sph::box_mesh(Vec3::splat(0.5))
    }

    fn pose(index: usize, rotation: Quat, translation: Vec3) -> SolidPose {
        SolidPose::at_rest(index, rotation, translation)
    }

    #[test]
    fn a_box_keeps_flat_outward_face_normals() {
        let mesh = unit_box();
        let mut v = Vec::new();
        shaded_vertices(&mesh, &mut v);
        assert_eq!(v.len(), 3 * mesh.triangles.len());
        for corner in &v {
            let (p, n) = (Vec3::new(corner[0], corner[1], corner[2]), Vec3::new(corner[3], corner[4], corner[5]));
            assert!((n.length() - 1.0).abs() < 1e-5);
            // Flat: the normal is one axis, and points out of the box through the face the corner is on.
            let axis = n.abs().max_element();
            assert!((axis - 1.0).abs() < 1e-5, "not axis-aligned: {n}");
            assert!((p.dot(n) - 0.5).abs() < 1e-5, "corner {p} normal {n}");
        }
    }

    #[test]
    fn a_finely_tessellated_sphere_gets_smooth_radial_normals() {
        let r = 0.3;
        let mesh = meniscus_sph::sphere_mesh(r, 0.02);
        let mut v = Vec::new();
        shaded_vertices(&mesh, &mut v);
        let worst = v
            .iter()
            .map(|c| Vec3::new(c[0], c[1], c[2]).normalize().dot(Vec3::new(c[3], c[4], c[5])))
            .fold(1.0f32, f32::min);
        // Flat faces of this tessellation deviate from the radius by several degrees at their corners;
        // smoothed normals come within ~1°, unless the mesh has unshared seam vertices.
        assert!(worst > 0.995, "least radial normal: cos = {worst}");
    }

    #[test]
    fn degenerate_and_out_of_range_triangles_are_dropped() {
        let mesh = TriangleMesh {
            vertices: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::X * 2.0],
            triangles: vec![[0, 1, 2], [0, 1, 3], [0, 1, 9]],
        };
        let mut v = Vec::new();
        shaded_vertices(&mesh, &mut v);
        assert_eq!(v.len(), 3);
        assert!(v.iter().all(|c| (c[5] - 1.0).abs() < 1e-6), "+z normal of the ccw triangle");
    }

    #[test]
    fn pose_matrix_maps_points_as_the_pose_does() {
        let q = Quat::from_axis_angle(Vec3::new(1.0, 2.0, -0.5).normalize(), 0.7);
        let t = Vec3::new(0.3, -1.0, 2.0);
        let p = pose(0, q, t);
        let m = pose_matrix(&p);
        for x in [Vec3::ZERO, Vec3::X, Vec3::new(0.2, -0.7, 1.3)] {
            let expected = meniscus_sph::Pose { rotation: q, translation: t }.apply(x);
            assert!((m.transform_point3(x) - expected).length() < 1e-5);
        }
    }

    #[test]
    fn normal_matrix_of_a_rigid_pose_is_its_rotation() {
        let q = Quat::from_rotation_z(0.9) * Quat::from_rotation_x(-0.4);
        let n = normal_matrix(rigid_matrix(q, Vec3::new(5.0, 6.0, 7.0)));
        assert!(n.abs_diff_eq(Mat3::from_quat(q), 1e-5), "{n}");
    }

    #[test]
    fn normal_matrix_keeps_normals_perpendicular_under_non_uniform_scale() {
        let m = Mat4::from_scale_rotation_translation(Vec3::new(3.0, 0.5, 1.0), Quat::from_rotation_y(0.3), Vec3::ONE);
        let n = normal_matrix(m);
        // A plane through the origin with normal (1, 1, 0) contains the tangent (1, -1, 0).
        let (normal, tangent) = (Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.0, -1.0, 0.0));
        let (nn, tt) = (n * normal, m.transform_vector3(tangent));
        assert!(nn.dot(tt).abs() < 1e-5, "{}", nn.dot(tt));
        // Without the inverse transpose the transformed normal would not stay perpendicular.
        assert!(m.transform_vector3(normal).dot(tt).abs() > 0.1);
        assert_eq!(normal_matrix(Mat4::ZERO), Mat3::IDENTITY);
    }

    #[test]
    fn instances_default_to_identity_and_follow_poses_by_solid_index() {
        let t = Vec3::new(0.0, 1.0, 0.0);
        let mut out = Vec::new();
        instances_for(3, &[pose(2, Quat::IDENTITY, t), pose(7, Quat::IDENTITY, t)], &mut out);
        assert_eq!(out.len(), 3);
        assert_eq!(out[0], SolidInstance::identity());
        assert_eq!(out[1], SolidInstance::identity());
        assert_eq!(out[2].model[3], [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(std::mem::size_of::<SolidInstance>(), 112);
    }
}
