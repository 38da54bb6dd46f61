//! How deep fluid particles lie inside closed solid meshes, shared by the particle-loss tests.
#![allow(dead_code)]

use meniscus_sph::{TriangleMesh, Vec3};

/// The point of triangle `[a, b, c]` closest to `p` (Ericson, Real-Time Collision Detection, 2005, §5.1.5).
pub fn closest_on_triangle(p: Vec3, [a, b, c]: [Vec3; 3]) -> Vec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 >= d3 && d5 >= d6 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// How deep (m) the deepest fluid particle centre lies inside one of `meshes` (closed; bounding boxes
/// first), 0 when none is inside, and how many are inside.
pub fn deepest_inside(positions: &[Vec3], meshes: &[TriangleMesh]) -> (f32, usize) {
    let mut deepest = (0.0f32, 0);
    for mesh in meshes {
        let lo = mesh.vertices.iter().copied().fold(Vec3::splat(f32::MAX), Vec3::min);
        let hi = mesh.vertices.iter().copied().fold(Vec3::splat(f32::MIN), Vec3::max);
        let candidates = positions.iter().filter(|p| p.cmpge(lo).all() && p.cmple(hi).all());
        for &p in candidates.filter(|&&p| mesh.contains(p)) {
            let depth = (0..mesh.triangles.len())
                .map(|t| (closest_on_triangle(p, mesh.corners(t)) - p).length())
                .fold(f32::MAX, f32::min);
            deepest = (deepest.0.max(depth), deepest.1 + 1);
        }
    }
    deepest
}
