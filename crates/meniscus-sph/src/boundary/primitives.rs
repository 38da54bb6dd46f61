//! Primitive solids as closed triangle meshes with outward (counter-clockwise) triangles.

use super::TriangleMesh;
use crate::{Real, Vec3};
use std::f32::consts::PI;

/// A box centred at the origin with half extents `h` (m): 8 vertices, 12 triangles.
pub fn box_mesh(h: Vec3) -> TriangleMesh {
    let vertices = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    // Faces as quads (counter-clockwise from outside): -x, +x, -y, +y, -z, +z.
    let quads: [[u32; 4]; 6] = [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]];
    let triangles = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    TriangleMesh { vertices, triangles }
}

/// Segments around a circle of radius `radius` so that chords are at most about `spacing` (m) long.
fn segments(radius: Real, spacing: Real) -> u32 {
    ((2.0 * PI * radius / spacing).ceil() as u32).clamp(12, 512)
}

/// A UV sphere of radius `radius` (m) centred at the origin, with edges of about `spacing` (m).
pub fn sphere_mesh(radius: Real, spacing: Real) -> TriangleMesh {
    let slices = segments(radius, spacing);
    let stacks = (slices / 2).max(6);
    let mut vertices = vec![Vec3::new(0.0, -radius, 0.0)];
    for s in 1..stacks {
        let theta = PI * s as Real / stacks as Real - 0.5 * PI;
        for k in 0..slices {
            let phi = 2.0 * PI * k as Real / slices as Real;
            vertices.push(radius * Vec3::new(theta.cos() * phi.cos(), theta.sin(), -theta.cos() * phi.sin()));
        }
    }
    vertices.push(Vec3::new(0.0, radius, 0.0));
    let top = vertices.len() as u32 - 1;
    let ring = |s: u32, k: u32| 1 + (s - 1) * slices + k % slices;
    let mut triangles = Vec::new();
    for k in 0..slices {
        triangles.push([0, ring(1, k + 1), ring(1, k)]);
        triangles.push([top, ring(stacks - 1, k), ring(stacks - 1, k + 1)]);
    }
    for s in 1..stacks - 1 {
        for k in 0..slices {
            let (a, b) = (ring(s, k), ring(s, k + 1));
            let (c, d) = (ring(s + 1, k), ring(s + 1, k + 1));
            triangles.push([a, b, d]);
            triangles.push([a, d, c]);
        }
    }
    TriangleMesh { vertices, triangles }
}

/// A closed cylinder along y of radius `radius` and height `height` (m), centred at the origin.
pub(crate) fn cylinder_mesh(radius: Real, height: Real, spacing: Real) -> TriangleMesh {
    let n = segments(radius, spacing);
    let y = 0.5 * height;
    let mut vertices = vec![Vec3::new(0.0, -y, 0.0), Vec3::new(0.0, y, 0.0)];
    for k in 0..n {
        let phi = 2.0 * PI * k as Real / n as Real;
        let (x, z) = (radius * phi.cos(), -radius * phi.sin());
        vertices.push(Vec3::new(x, -y, z));
        vertices.push(Vec3::new(x, y, z));
    }
    let lo = |k: u32| 2 + 2 * (k % n);
    let hi = |k: u32| 3 + 2 * (k % n);
    let mut triangles = Vec::new();
    for k in 0..n {
        triangles.push([0, lo(k + 1), lo(k)]);
        triangles.push([1, hi(k), hi(k + 1)]);
        triangles.push([lo(k), lo(k + 1), hi(k + 1)]);
        triangles.push([lo(k), hi(k + 1), hi(k)]);
    }
    TriangleMesh { vertices, triangles }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed volume by the divergence theorem; positive for outward triangles.
    fn volume(m: &TriangleMesh) -> Real {
        (0..m.triangles.len())
            .map(|t| {
                let [a, b, c] = m.corners(t);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn primitives_are_outward_and_have_the_right_volume() {
        let b = box_mesh(Vec3::new(0.5, 1.0, 1.5));
        assert!((volume(&b) - 6.0).abs() < 1e-4);
        let s = sphere_mesh(1.0, 0.05);
        let exact = 4.0 / 3.0 * PI;
        assert!((volume(&s) - exact).abs() < 0.01 * exact);
        let c = cylinder_mesh(0.5, 2.0, 0.05);
        let exact = PI * 0.25 * 2.0;
        assert!((volume(&c) - exact).abs() < 0.01 * exact);
        assert!(c.contains(Vec3::new(0.1, 0.9, -0.2)));
        assert!(!c.contains(Vec3::new(0.1, 1.1, -0.2)));
    }
}
