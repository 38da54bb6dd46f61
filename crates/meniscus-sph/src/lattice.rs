//! Filling boxes with particles on a regular lattice.

use crate::{Aabb, Real, Vec3};

/// Centres of a cubic lattice of spacing `2 · radius` that fills `block`: each particle owns a cube of edge
/// `2 · radius`, and the cubes tile the block from its lower corner, so the outermost centres lie half a spacing
/// inside the block's faces (only whole cubes are placed).
pub fn fill_box(block: &Aabb, radius: Real) -> Vec<Vec3> {
    let spacing = 2.0 * radius;
    let counts = lattice_counts(block, radius);
    let mut points = Vec::with_capacity(counts[0] * counts[1] * counts[2]);
    for k in 0..counts[2] {
        for j in 0..counts[1] {
            for i in 0..counts[0] {
                let offset = Vec3::new(i as Real, j as Real, k as Real) * spacing + Vec3::splat(radius);
                points.push(block.min + offset);
            }
        }
    }
    points
}

/// Number of lattice cubes of edge `2 · radius` that fit in `block` along each axis
/// (a small tolerance accepts blocks whose size is a whole number of spacings up to rounding).
pub fn lattice_counts(block: &Aabb, radius: Real) -> [usize; 3] {
    let spacing = 2.0 * radius;
    let n = |e: Real| ((e / spacing) + 1e-3).floor().max(0.0) as usize;
    let s = block.size();
    [n(s.x), n(s.y), n(s.z)]
}

/// The offsets of the rest lattice (spacing `2 · radius`) from one of its particles, the centre included, out to
/// ⌈h / 2r⌉ spacings per axis: every neighbour a support of radius `h` (m) can reach, for lattice sums.
pub(crate) fn rest_lattice_offsets(radius: Real, h: Real) -> Vec<Vec3> {
    let d = 2.0 * radius;
    let n = (h / d).ceil() as i32;
    let offsets = (-n..=n).flat_map(|i| (-n..=n).flat_map(move |j| (-n..=n).map(move |k| (i, j, k))));
    offsets.map(|(i, j, k)| Vec3::new(i as Real, j as Real, k as Real) * d).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_whole_cubes_half_a_spacing_inside() {
        let block = Aabb::new(Vec3::ZERO, Vec3::new(0.1, 0.2, 0.05));
        let pts = fill_box(&block, 0.025);
        assert_eq!(pts.len(), 2 * 4);
        let b = Aabb::from_points(&pts).unwrap();
        assert!((b.min - Vec3::splat(0.025)).length() < 1e-6);
        assert!((b.max - Vec3::new(0.075, 0.175, 0.025)).length() < 1e-6);
    }
}
