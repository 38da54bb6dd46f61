//! What lives on the device: the step's parameters, the grid, and every buffer of the solver.

use meniscus_sph::{Aabb, Real, Vec3};

/// Invocations per workgroup of the particle passes (`WG` in `shaders/common.wgsl`).
pub(crate) const WORKGROUP: u32 = 128;
/// Elements per block of the prefix scan (`shaders/scan.wgsl`).
pub(crate) const SCAN_BLOCK: u32 = 512;

/// The uniform block of `shaders/common.wgsl` (`Params`), field for field.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Params {
    pub origin_inv_cell: [f32; 4],
    pub dims_n: [u32; 4],
    pub counts: [u32; 4],
    pub kernel: [f32; 4],
    pub fluid: [f32; 4],
    pub viscous: [f32; 4],
    pub gravity: [f32; 4],
    pub box_min: [f32; 4],
    pub box_max: [f32; 4],
    pub solve: [f32; 4],
}

/// One level of the hierarchical scan (`Level` in `shaders/scan.wgsl`), padded to the uniform offset alignment.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct ScanLevel {
    pub offset: u32,
    pub len: u32,
    pub sums: u32,
    pub has_sums: u32,
}

/// The uniform grid over the container grown by one cell on every side, cells of the kernel support.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Grid {
    pub origin: Vec3,
    pub inv_cell: Real,
    pub dims: [u32; 3],
}

impl Grid {
    /// Fluid particles lie in the container, so their cells are interior ones and their 3×3×3 blocks stay on the
    /// grid; boundary particles up to one support outside the container still land on it (one cell more than
    /// that needs, against rounding in size / h).
    pub fn new(container: &Aabb, support: Real) -> Self {
        let size = container.max - container.min;
        let cells = |s: Real| (s / support).floor() as u32 + 4;
        Self { origin: container.min - Vec3::splat(support), inv_cell: 1.0 / support, dims: size.to_array().map(cells) }
    }

    pub fn cell_count(&self) -> u64 {
        self.dims.iter().map(|&d| d as u64).product()
    }

    /// The cell of `x` as the shaders compute it, or `None` off the grid.
    pub fn cell_of(&self, x: Vec3) -> Option<u32> {
        let c = ((x - self.origin) * self.inv_cell).floor();
        let [dx, dy, dz] = self.dims;
        let inside = c.cmpge(Vec3::ZERO).all() && c.x < dx as Real && c.y < dy as Real && c.z < dz as Real;
        inside.then(|| ((c.z as u32 * dy + c.y as u32) * dx) + c.x as u32)
    }
}

/// The levels of the exclusive scan of `len` counts, laid out one after the other in one buffer: level k's block
/// totals are level k + 1. Returns the levels and the buffer's length (elements).
pub(crate) fn scan_levels(len: u32) -> (Vec<ScanLevel>, u32) {
    let mut levels = Vec::new();
    let (mut offset, mut n) = (0u32, len);
    loop {
        let blocks = n.div_ceil(SCAN_BLOCK);
        let sums = offset + n;
        let has_sums = u32::from(blocks > 1);
        levels.push(ScanLevel { offset, len: n, sums, has_sums });
        if blocks <= 1 {
            return (levels, sums);
        }
        (offset, n) = (sums, blocks);
    }
}

/// Workgroups for `items` invocations of [`WORKGROUP`]: (x, y) of a 2D dispatch within `max_per_dim`.
pub(crate) fn dispatch_size(items: u32, max_per_dim: u32) -> (u32, u32) {
    let groups = items.div_ceil(WORKGROUP).max(1);
    if groups <= max_per_dim { (groups, 1) } else { (max_per_dim, groups.div_ceil(max_per_dim)) }
}

/// Boundary particles sorted by cell: positions with ψ in w, frames, velocities (w: 1 where the wall friction
/// acts, 0 for a free-slip moving solid), and each cell's first particle (`cells + 1` entries). Particles off the
/// grid are more than one support outside the container and never interact with its fluid: they are left out.
pub(crate) fn bin_boundary(grid: &Grid, particles: BoundarySlices) -> BinnedBoundary {
    let BoundarySlices { positions, psi, frames, velocities } = particles;
    let cells = grid.cell_count() as usize;
    let mut keyed: Vec<(u32, u32)> =
        positions.iter().enumerate().filter_map(|(b, &x)| grid.cell_of(x).map(|c| (c, b as u32))).collect();
    keyed.sort_unstable();
    let mut starts = vec![0u32; cells + 1];
    for &(c, _) in &keyed {
        starts[c as usize + 1] += 1;
    }
    for c in 0..cells {
        starts[c + 1] += starts[c];
    }
    let pick = |f: &dyn Fn(usize) -> [f32; 4]| keyed.iter().map(|&(_, b)| f(b as usize)).collect::<Vec<_>>();
    let pos_psi = pick(&|b| positions[b].extend(psi[b]).to_array());
    let frames = pick(&|b| frames[b]);
    let velocities = pick(&|b| velocities.map_or([0.0, 0.0, 0.0, 1.0], |v| v[b]));
    let order = keyed.iter().map(|&(_, b)| b).collect();
    BinnedBoundary { pos_psi, frames, velocities, starts, order }
}

/// The arrays [`bin_boundary`] sorts; no velocities: a static boundary (at rest, with friction).
#[derive(Debug, Clone, Copy)]
pub(crate) struct BoundarySlices<'a> {
    pub positions: &'a [Vec3],
    pub psi: &'a [Real],
    pub frames: &'a [[f32; 4]],
    pub velocities: Option<&'a [[f32; 4]]>,
}

/// See [`bin_boundary`].
#[derive(Debug)]
pub(crate) struct BinnedBoundary {
    pub pos_psi: Vec<[f32; 4]>,
    pub frames: Vec<[f32; 4]>,
    pub velocities: Vec<[f32; 4]>,
    pub starts: Vec<u32>,
    /// The particle (index into the slices) in each binned slot; those outside the grid are left out.
    pub order: Vec<u32>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scan_levels_chain_block_totals_until_one_block_is_left() {
        let (levels, total) = scan_levels(300_000);
        assert_eq!(levels.len(), 3);
        assert_eq!((levels[0].offset, levels[0].len, levels[0].sums, levels[0].has_sums), (0, 300_000, 300_000, 1));
        assert_eq!((levels[1].offset, levels[1].len), (300_000, 586));
        assert_eq!((levels[2].offset, levels[2].len, levels[2].has_sums), (300_586, 2, 0));
        assert_eq!(total, 300_588);
        let (one, _) = scan_levels(512);
        assert_eq!(one.len(), 1);
    }

    #[test]
    fn the_grid_keeps_the_container_on_interior_cells() {
        let container = Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.5, 0.3));
        let g = Grid::new(&container, 0.1);
        assert!(g.dims[0] >= 13 && g.dims[1] >= 8 && g.dims[2] >= 6, "{:?}", g.dims);
        let interior = |x: Vec3| {
            let c = ((x - g.origin) * g.inv_cell).floor();
            (0..3).all(|a| c[a] >= 1.0 && c[a] <= g.dims[a] as Real - 2.0)
        };
        assert!(interior(container.min) && interior(container.max));
        assert!(g.cell_of(container.max + Vec3::splat(0.099)).is_some());
        assert!(g.cell_of(container.min - Vec3::splat(0.099)).is_some());
        assert!(g.cell_of(container.min - Vec3::splat(0.101)).is_none());
    }
}
