//! Sampling walls and solids with boundary particles.
//!
//! Every solid becomes a shell of boundary particles *inside* it: layers at depths `r, r + s, r + 2s` below its
//! surface (r the particle radius, s the boundary spacing, 1.5 r by default), so the first layer sits where the
//! mirror image of a fluid particle resting on the surface would be. Three layers reach the kernel support
//! (4 r), so a fluid particle sees a full neighbourhood and, with Akinci's volumes, reads ρ₀ within 0.1 % at rest
//! on a flat wall (see the tests in `akinci2012.rs`). Each layer samples the solid's inward offset surface at its
//! depth, faces shrunk at convex edges, so the layers of neighbouring faces meet along the edges and corners. Where the solid is thinner than 2 r and no layer fits, its
//! surface is sampled densely instead (spacing r), so thin plates still hold.
//!
//! Measured alternative: two layers on the fluid lattice (spacing 2 r, depths 1.1 r and 3.1 r) read ρ₀ within
//! 0.3 % with 2.7× fewer boundary particles and make a dam break 12 % faster, but a resting tank then jitters
//! at 0.14 m/s instead of 0.05 m/s.

use super::TriangleMesh;
use crate::neighbors::UniformGrid;
use crate::{Aabb, Real, Vec3};
use glam::Vec4;
use std::collections::HashSet;

/// How boundary particles are laid out, relative to the fluid particle radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplingParams {
    /// Fluid particle radius r (m).
    pub particle_radius: Real,
    /// Boundary particle spacing along and across the surface (m); 1.5 r by default.
    pub spacing: Real,
    /// Spacing of the surface sampling of thin parts (m); r by default.
    pub surface_spacing: Real,
    /// Depth of the first layer below the surface (m); r by default.
    pub first_depth: Real,
    /// Number of layers.
    pub layers: u32,
}

impl SamplingParams {
    /// The default layout for fluid particles of radius `r` (m): spacing 1.5 r, first layer at depth r,
    /// three layers (reaching the 4 r kernel support), thin parts sampled at spacing r.
    pub fn for_radius(r: Real) -> Self {
        Self { particle_radius: r, spacing: 1.5 * r, surface_spacing: r, first_depth: r, layers: 3 }
    }

    fn depth(&self, layer: u32) -> Real {
        self.first_depth + layer as Real * self.spacing
    }
}

/// Boundary particles outside the six inner faces of `container`: a lattice whose coordinates per axis are the
/// layer positions beyond both faces plus an even subdivision (spacing ≤ s) of the inside; a point is kept when
/// at least one coordinate lies beyond a face, so edges and corners are covered (see [`super::wall_lattice::WallLattice`]).
#[cfg(test)]
pub(crate) fn container_walls(container: &Aabb, p: &SamplingParams) -> Vec<Vec3> {
    super::wall_lattice::WallLattice::new(container, p).points()
}

/// Points on every triangle of `mesh` on a barycentric grid with edges at most `spacing` (m), each with its
/// triangle's unit outward normal. Points on shared edges appear once per triangle.
pub(crate) fn surface_samples(mesh: &TriangleMesh, spacing: Real) -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(t);
        let normal = (b - a).cross(c - a);
        if normal.length_squared() <= 0.0 {
            continue;
        }
        let normal = normal.normalize();
        sample_triangle([a, b, c], normal, spacing, &mut out);
    }
    out
}

/// Boundary particles of a closed solid `mesh` (see the module doc): for each layer depth, samples of the faces
/// shrunk to the offset surface ([`layer_samples`]) are pushed inward along their normal to that depth; a pushed
/// point is kept only if no surface sample is closer to it than its depth (less a tolerance), i.e. it did not come
/// out through another face. Where not even the first layer
/// fits because the solid is thinner than two first-layer depths there, dense surface samples are kept.
/// Near-duplicates (closer than a quarter of the surface spacing) are merged.
#[cfg(test)]
pub(crate) fn solid_shell(mesh: &TriangleMesh, p: &SamplingParams) -> Vec<Vec3> {
    solid_shell_with_frames(mesh, p).0
}

/// [`solid_shell`] with each particle's frame for the no-slip velocities ([`super::morris`]): the outward normal
/// of the face it was pushed in from and its depth (m); zero for the dense surface samples of thin parts.
pub(crate) fn solid_shell_with_frames(mesh: &TriangleMesh, p: &SamplingParams) -> (Vec<Vec3>, Vec<Vec4>) {
    let surface = surface_samples(mesh, 0.5 * p.surface_spacing);
    let surface_points: Vec<Vec3> = surface.iter().map(|s| s.0).collect();
    let Some(bounds) = Aabb::from_points(&surface_points) else {
        return (Vec::new(), Vec::new());
    };
    let reach = p.depth(p.layers.saturating_sub(1)).max(p.spacing);
    let mut grid = UniformGrid::new(bounds, reach);
    grid.rebuild(&surface_points);
    // A point at depth d below a flat face has no face sample closer than d; one that came out through a thin
    // part lies well closer to the far face.
    let tolerance = 0.1 * p.particle_radius;
    let clear_of_surface = |q: Vec3, depth: Real| {
        let mut clear = true;
        grid.for_each_within(q, depth - tolerance, |_, _| clear = false);
        clear
    };
    let mut dedup = HashSet::new();
    let cell = 0.25 * p.surface_spacing;
    let (mut points, mut frames) = (Vec::new(), Vec::new());
    let mut push = |q: Vec3, frame: Vec4| {
        let key = (q / cell).round().as_ivec3();
        if dedup.insert((key.x, key.y, key.z)) {
            points.push(q);
            frames.push(frame);
        }
    };
    let insets = convex_edge_insets(mesh);
    for layer in 0..p.layers {
        let depth = p.depth(layer);
        for (x, n) in layer_samples(mesh, &insets, depth, p.spacing) {
            let q = x - depth * n;
            if clear_of_surface(q, depth) {
                push(q, n.extend(depth));
            }
        }
    }
    // Thin parts (less than two first-layer depths thick along the normal, where the first layer does not fit):
    // the surface itself, sampled densely. Elsewhere (near convex edges) neighbouring faces' layers cover it.
    let d0 = p.first_depth;
    for (x, n) in surface_samples(mesh, p.surface_spacing) {
        if !clear_of_surface(x - d0 * n, d0) && mesh.first_hit(x, -n, 1e-3 * p.spacing).is_some_and(|t| t < 2.0 * d0) {
            push(x, Vec4::ZERO);
        }
    }
    (points, frames)
}

/// Per triangle and edge (a→b, b→c, c→a): how far the offset surface at depth d pulls that edge in, over d.
/// For a convex edge whose faces' normals meet at angle θ the offset planes cross d tan(θ/2) inside each face
/// (d on a box); flat, concave and unshared edges stay (0).
fn convex_edge_insets(mesh: &TriangleMesh) -> Vec<[Real; 3]> {
    use std::collections::HashMap;
    let mut owner: HashMap<(u32, u32), usize> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for e in 0..3 {
            owner.insert((tri[e], tri[(e + 1) % 3]), t);
        }
    }
    let normal = |t: usize| {
        let [a, b, c] = mesh.corners(t);
        (b - a).cross(c - a).normalize_or_zero()
    };
    let scale = Aabb::from_points(&mesh.vertices).map_or(1.0, |b| b.size().max_element());
    (0..mesh.triangles.len())
        .map(|t| {
            let tri = mesh.triangles[t];
            let n = normal(t);
            std::array::from_fn(|e| {
                // The neighbour across this edge runs it the other way.
                let Some(&u) = owner.get(&(tri[(e + 1) % 3], tri[e])) else { return 0.0 };
                let m = normal(u);
                let far = mesh.triangles[u]
                    .iter()
                    .map(|&i| mesh.vertices[i as usize])
                    .fold(0.0, |lo: Real, v| lo.min(n.dot(v - mesh.vertices[tri[e] as usize])));
                if far >= -1e-5 * scale {
                    return 0.0;
                }
                (n.cross(m).length() / (1.0 + n.dot(m)).max(0.1)).min(10.0)
            })
        })
        .collect()
}

/// Points (with the unit outward normal) on every triangle shrunk to the offset surface at `depth` (m): each
/// edge moved in by `depth` × its [`convex_edge_insets`] entry, on a barycentric grid with edges at most
/// `spacing` (m). Pushed in by `depth`, they tile that offset surface up to its edges and corners, so the
/// layers of neighbouring faces meet there with no gap. Triangles that shrink away are skipped.
fn layer_samples(mesh: &TriangleMesh, insets: &[[Real; 3]], depth: Real, spacing: Real) -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for (t, inset) in insets.iter().enumerate() {
        let corners = mesh.corners(t);
        let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
        if normal.length_squared() <= 0.0 {
            continue;
        }
        let normal = normal.normalize();
        let shift = inset.map(|k| k * depth);
        let Some([a, b, c]) = shrink_triangle(corners, normal, shift) else { continue };
        sample_triangle([a, b, c], normal, spacing, &mut out);
    }
    out
}

/// Appends points of triangle `[a, b, c]` on a barycentric grid with edges at most `spacing` (m), each paired
/// with `normal`.
fn sample_triangle([a, b, c]: [Vec3; 3], normal: Vec3, spacing: Real, out: &mut Vec<(Vec3, Vec3)>) {
    let longest = (b - a).length().max((c - b).length()).max((a - c).length());
    let n = (longest / spacing).ceil().max(1.0) as u32;
    for i in 0..=n {
        for j in 0..=(n - i) {
            let (u, v) = (i as Real / n as Real, j as Real / n as Real);
            out.push((a + u * (b - a) + v * (c - a), normal));
        }
    }
}

/// Triangle `[a, b, c]` (normal `normal`) with edge e (a→b, b→c, c→a) moved in by `shift[e]` (m) in its plane:
/// each corner moves along its two edges to where the moved lines cross. None when it turns inside out.
fn shrink_triangle(corners: [Vec3; 3], normal: Vec3, shift: [Real; 3]) -> Option<[Vec3; 3]> {
    if shift.iter().all(|&d| d == 0.0) {
        return Some(corners);
    }
    let moved: [Vec3; 3] = std::array::from_fn(|k| {
        let (p, q, r) = (corners[k], corners[(k + 1) % 3], corners[(k + 2) % 3]);
        // Corner k lies on edge k (to q) and edge k + 2 (from r).
        let (eq, er) = ((q - p).normalize(), (r - p).normalize());
        let sin = normal.cross(eq).dot(er);
        p + (shift[(k + 2) % 3] * eq + shift[k] * er) / sin
    });
    // Moved in, the lines bound a part of the triangle, or nothing: then the corners fall outside or turn over.
    let [a, b, c] = corners;
    let twice_area = (b - a).cross(c - a).dot(normal);
    let tolerance = -1e-4 * twice_area;
    let inside = |x: Vec3| [(a, b), (b, c), (c, a)].iter().all(|&(p, q)| (q - p).cross(x - p).dot(normal) >= tolerance);
    let turned = (moved[1] - moved[0]).cross(moved[2] - moved[0]).dot(normal);
    (turned > 0.0 && moved.iter().all(|&x| inside(x))).then_some(moved)
}

/// Indices of `fluid` positions to keep: outside every mesh in `solids` and at least `min_distance` (m) from
/// every boundary particle in `boundary_grid` (searched with radius `min_distance` ≤ its cell size).
pub(crate) fn fluid_to_keep(
    fluid: &[Vec3],
    solids: &[TriangleMesh],
    boundary_grid: &UniformGrid,
    min_distance: Real,
) -> Vec<bool> {
    use rayon::prelude::*;
    let boxes: Vec<Option<Aabb>> = solids.iter().map(|m| Aabb::from_points(&m.vertices)).collect();
    fluid
        .par_iter()
        .map(|&x| {
            let inside = solids
                .iter()
                .zip(&boxes)
                .any(|(m, b)| b.is_some_and(|b| b.expanded(1e-6).contains(x)) && m.contains(x));
            if inside {
                return false;
            }
            let mut near = false;
            // Strictly closer than `min_distance`: a lattice neighbour at exactly one spacing is kept.
            boundary_grid.for_each_within(x, min_distance * 0.999, |_, _| near = true);
            !near
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::primitives::box_mesh;

    #[test]
    fn container_walls_cover_faces_edges_and_corners() {
        let c = Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.5, 0.3));
        let p = SamplingParams::for_radius(0.02);
        let pts = container_walls(&c, &p);
        assert!(pts.iter().all(|q| !c.contains(*q)));
        let outer = c.expanded(p.depth(p.layers - 1) + 1e-5);
        assert!(pts.iter().all(|q| outer.contains(*q)));
        // The corner point beyond all three faces exists.
        let corner = c.min - Vec3::splat(p.first_depth);
        assert!(pts.iter().any(|q| (*q - corner).length() < 1e-6));
    }

    #[test]
    fn thick_box_gets_its_inner_layers_and_thin_plate_keeps_its_surface() {
        let r = 0.01;
        let p = SamplingParams::for_radius(r);
        let thick = box_mesh(Vec3::splat(0.1));
        let pts = solid_shell(&thick, &p);
        assert!(pts.iter().all(|q| q.abs().max_element() <= 0.1 - p.first_depth + 1e-5));
        let depths: HashSet<i32> =
            pts.iter().map(|q| ((0.1 - q.abs().max_element()) / (0.1 * r)).round() as i32).collect();
        assert!(depths.contains(&10) && depths.contains(&25) && depths.contains(&40), "{depths:?}");
        // Every layer reaches the edges and corners: its offset surface's edge and corner points are there.
        for d in [p.depth(0), p.depth(1), p.depth(2)] {
            let c = 0.1 - d;
            let near = |x: Vec3| pts.iter().any(|q| (*q - x).length() < 1e-4);
            assert!(near(Vec3::splat(c)) && near(Vec3::new(c, -c, c)), "no corner of the layer at depth {d}");
            let edge = pts.iter().filter(|q| (q.x - c).abs() < 1e-4 && (q.y - c).abs() < 1e-4).count();
            assert!(edge as Real >= 2.0 * c / p.spacing, "{edge} points on an edge of the layer at depth {d}");
        }
        let plate = box_mesh(Vec3::new(0.1, 0.1, 0.4 * r));
        let pts = solid_shell(&plate, &p);
        assert!(!pts.is_empty());
        assert!(pts.iter().all(|q| q.z.abs() <= 0.4 * r + 1e-5));
        // Dense: a point of the plate's face has a sample within 1.5 spacings.
        let probe = Vec3::new(0.033, -0.021, 0.4 * r);
        assert!(pts.iter().any(|q| (*q - probe).length() < 1.5 * p.surface_spacing));
    }
}
