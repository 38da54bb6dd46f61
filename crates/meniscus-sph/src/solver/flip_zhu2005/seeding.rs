//! Marker particles of the grid solver: every fluid lattice point of the scene (spacing 2r, as the SPH solvers
//! fill their blocks, meshes and particle lists) becomes m³ markers on a sub-lattice of spacing 2r / m, with
//! m chosen for two markers per cell edge (eight per cell), each jittered by up to a quarter of its spacing so
//! the markers do not alias with the grid (Zhu & Bridson 2005, §4).

use crate::{Real, Vec3};

/// Markers per fluid lattice point along each axis for cells of `dx` (m) and particles of `radius` (m).
pub(crate) fn markers_per_axis(radius: Real, dx: Real) -> usize {
    ((4.0 * radius / dx).round() as usize).max(1)
}

/// A deterministic value in [−½, ½) from `i` and `k` (SplitMix64 finaliser).
pub(crate) fn hash_unit(i: u64, k: u64) -> Real {
    let mut z = i.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(k.wrapping_mul(0xBF58_476D_1CE4_E5B9));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 40) as Real / (1u64 << 24) as Real - 0.5
}

/// The markers of the lattice points `points` (spacing 2 · `radius`), `per_axis` per axis each.
pub(crate) fn markers(points: &[Vec3], radius: Real, per_axis: usize) -> Vec<Vec3> {
    let s = 2.0 * radius / per_axis as Real;
    let mut out = Vec::with_capacity(points.len() * per_axis.pow(3));
    for (n, &p) in points.iter().enumerate() {
        let corner = p - Vec3::splat(radius);
        for k in 0..per_axis {
            for j in 0..per_axis {
                for i in 0..per_axis {
                    let id = (n * per_axis.pow(3) + i + per_axis * (j + per_axis * k)) as u64;
                    let jitter = Vec3::new(hash_unit(id, 1), hash_unit(id, 2), hash_unit(id, 3)) * (0.5 * s);
                    let cell = Vec3::new(i as Real, j as Real, k as Real) + 0.5;
                    out.push(corner + cell * s + jitter);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markers_fill_the_lattice_cube_of_each_point() {
        let r = 0.01;
        let points = [Vec3::ZERO, Vec3::new(0.02, 0.0, 0.0)];
        let m = markers(&points, r, markers_per_axis(r, 2.0 * r));
        assert_eq!(m.len(), 16);
        for (k, x) in m.iter().enumerate() {
            let p = points[k / 8];
            assert!(((*x - p).abs()).max_element() < r, "{x} from {p}");
        }
        let centroid = m[..8].iter().copied().sum::<Vec3>() / 8.0;
        assert!(centroid.length() < 0.5 * r);
        assert!((-0.5..0.5).contains(&hash_unit(7, 3)));
    }
}
