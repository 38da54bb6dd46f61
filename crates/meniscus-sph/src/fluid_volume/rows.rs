//! Inside tests of a whole lattice row at once. The row's line along +x is intersected with the mesh once, and a
//! point on it is inside when an odd number of crossings lie beyond it: the parity rule of
//! [`TriangleMesh::contains`], with one ray per row instead of one per point. Triangles are binned by the (y, z)
//! extent of their projection, so a row meets only the triangles over its cell.

use crate::{Real, TriangleMesh};

/// The line of a row is moved by these fractions of the cell size in y and z, different from each other, so that
/// it does not pass exactly through a mesh edge or vertex that lies on the lattice (a box face's diagonal, say),
/// which would count one crossing twice or not at all.
const NUDGE: [f64; 2] = [1.37e-4, 2.91e-4];

/// Triangles of a mesh binned by the (y, z) cells their projection's bounding box covers.
pub(super) struct RowCaster<'m> {
    mesh: &'m TriangleMesh,
    /// Lower (y, z) corner of the binned region (m).
    origin: [f64; 2],
    /// Cell edge (m).
    cell: f64,
    /// Cells along y and z.
    dims: [usize; 2],
    /// Triangle indices per cell, y fastest.
    bins: Vec<Vec<u32>>,
}

impl<'m> RowCaster<'m> {
    /// Bins `mesh` over the (y, z) rectangle from `origin` with `dims` cells of edge `cell` (m).
    pub(super) fn new(mesh: &'m TriangleMesh, origin: [Real; 2], cell: Real, dims: [usize; 2]) -> Self {
        let (origin, cell) = ([origin[0] as f64, origin[1] as f64], cell as f64);
        let mut bins = vec![Vec::new(); dims[0] * dims[1]];
        let clamp = |v: f64, a: usize| (((v - origin[a]) / cell).floor().max(0.0) as usize).min(dims[a] - 1);
        for t in 0..mesh.triangles.len() {
            let c = mesh.corners(t);
            let lo = |a: usize| c.iter().map(|p| p[a + 1] as f64).fold(f64::INFINITY, f64::min);
            let hi = |a: usize| c.iter().map(|p| p[a + 1] as f64).fold(f64::NEG_INFINITY, f64::max);
            for k in clamp(lo(1), 1)..=clamp(hi(1), 1) {
                for j in clamp(lo(0), 0)..=clamp(hi(0), 0) {
                    bins[k * dims[0] + j].push(t as u32);
                }
            }
        }
        Self { mesh, origin, cell, dims, bins }
    }

    /// The x coordinates (m), ascending, where the line through `(y, z)` along x (nudged, see [`NUDGE`]) crosses
    /// the mesh. `(y, z)` must lie in the binned region.
    pub(super) fn crossings(&self, y: Real, z: Real) -> Vec<f64> {
        let p = [y as f64 + NUDGE[0] * self.cell, z as f64 + NUDGE[1] * self.cell];
        let cell = |a: usize| (((p[a] - self.origin[a]) / self.cell).floor().max(0.0) as usize).min(self.dims[a] - 1);
        let mut xs: Vec<f64> =
            self.bins[cell(1) * self.dims[0] + cell(0)].iter().filter_map(|&t| self.crossing(t as usize, p)).collect();
        xs.sort_by(f64::total_cmp);
        xs
    }

    /// The x where the line through `p` = (y, z) along x meets triangle `t`, if it does.
    fn crossing(&self, t: usize, p: [f64; 2]) -> Option<f64> {
        let [a, b, c] = self.mesh.corners(t).map(|v| [v.x as f64, v.y as f64, v.z as f64]);
        // Twice the signed area of (u, v, p) in the (y, z) plane.
        let edge = |u: [f64; 3], v: [f64; 3]| (v[1] - u[1]) * (p[1] - u[2]) - (v[2] - u[2]) * (p[0] - u[1]);
        let (wa, wb, wc) = (edge(b, c), edge(c, a), edge(a, b));
        let sum = wa + wb + wc;
        let same_side = (wa >= 0.0 && wb >= 0.0 && wc >= 0.0) || (wa <= 0.0 && wb <= 0.0 && wc <= 0.0);
        (sum != 0.0 && same_side).then(|| (wa * a[0] + wb * b[0] + wc * c[0]) / sum)
    }
}

/// True when an odd number of `crossings` (ascending) lie beyond `x`.
pub(super) fn inside(crossings: &[f64], x: Real) -> bool {
    let beyond = crossings.len() - crossings.partition_point(|&c| c <= x as f64);
    beyond % 2 == 1
}
