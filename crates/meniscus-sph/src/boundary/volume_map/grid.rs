//! A block-sparse node grid: the volume map's values are stored only in blocks of 8³ nodes that lie near the
//! surface; every other block is a constant (all solid or all fluid), which is what keeps a map's memory
//! proportional to the surface's area rather than the container's volume.

use crate::{Real, Vec3};

/// Nodes per block edge.
pub(crate) const BLOCK: usize = 8;
/// Nodes per block.
pub(crate) const BLOCK_NODES: usize = BLOCK * BLOCK * BLOCK;
/// Table entry of a block entirely in the fluid (V = 0).
pub(crate) const FLUID: u32 = u32::MAX;
/// Table entry of a block entirely in the solid (V = 1).
pub(crate) const SOLID: u32 = u32::MAX - 1;

/// What a node holds.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Node {
    /// Signed distance to the surface (m), positive in the fluid; clamped to ± the band width far from it.
    pub(crate) phi: Real,
    /// The boundary volume V = ∫ over the solid of W(x − y) dy less a flat wall's at the same distance
    /// (dimensionless; see `planar.rs`).
    pub(crate) excess: Real,
    /// The same for the wall-friction tensor's normal and tangential coefficients (1/m⁴, see `quadrature.rs`).
    pub(crate) friction: [Real; 2],
}

/// Nodes `origin + spacing · (i, j, k)`, `0 ≤ i < nodes[0]` etc.; node counts are whole blocks.
#[derive(Debug, Clone)]
pub(crate) struct SparseGrid {
    pub(crate) origin: Vec3,
    pub(crate) spacing: Real,
    pub(crate) inv_spacing: Real,
    pub(crate) nodes: [usize; 3],
    pub(crate) blocks: [usize; 3],
    /// Per block: its slot in `values`, or [`FLUID`] / [`SOLID`].
    pub(crate) table: Vec<u32>,
    /// The stored blocks' nodes, `BLOCK_NODES` per slot, x fastest.
    pub(crate) values: Vec<Node>,
    /// |φ| of the constant blocks' nodes (m).
    pub(crate) far: Real,
}

impl SparseGrid {
    /// A grid covering `[lo, hi]` (m) with nodes `spacing` apart, every block still undecided ([`FLUID`]).
    pub(crate) fn covering(lo: Vec3, hi: Vec3, spacing: Real, far: Real) -> Self {
        let cells = ((hi - lo) / spacing).ceil().as_uvec3().to_array().map(|c| c as usize + 1);
        let blocks = cells.map(|c| c.div_ceil(BLOCK).max(1));
        Self {
            origin: lo,
            spacing,
            inv_spacing: 1.0 / spacing,
            nodes: blocks.map(|b| b * BLOCK),
            blocks,
            table: vec![FLUID; blocks[0] * blocks[1] * blocks[2]],
            values: Vec::new(),
            far,
        }
    }

    /// Index of block `b` in the table.
    #[inline]
    pub(crate) fn block_index(&self, b: [usize; 3]) -> usize {
        (b[2] * self.blocks[1] + b[1]) * self.blocks[0] + b[0]
    }

    /// The block coordinates of table index `index`.
    pub(crate) fn block_at(&self, index: usize) -> [usize; 3] {
        let (nx, ny) = (self.blocks[0], self.blocks[1]);
        [index % nx, (index / nx) % ny, index / (nx * ny)]
    }

    /// Position (m) of node `n`.
    #[inline]
    pub(crate) fn position(&self, n: [usize; 3]) -> Vec3 {
        self.origin + self.spacing * Vec3::new(n[0] as Real, n[1] as Real, n[2] as Real)
    }

    /// Offset of node `n` inside its block.
    #[inline]
    pub(crate) fn local(n: [usize; 3]) -> usize {
        ((n[2] % BLOCK) * BLOCK + n[1] % BLOCK) * BLOCK + n[0] % BLOCK
    }

    /// Node `n`, clamped into the grid (beyond it the nodes of the edge repeat).
    #[inline]
    pub(crate) fn node(&self, n: [isize; 3]) -> Node {
        let n = [0, 1, 2].map(|a| n[a].clamp(0, self.nodes[a] as isize - 1) as usize);
        let slot = self.table[self.block_index(n.map(|c| c / BLOCK))];
        match slot {
            FLUID => Node { phi: self.far, ..Node::default() },
            SOLID => Node { phi: -self.far, ..Node::default() },
            s => self.values[s as usize * BLOCK_NODES + Self::local(n)],
        }
    }

    /// The constant value of every block the nodes `lo ..= lo + 3` (per axis) touch, if they are all the same
    /// constant: the stencil of a cubic query there needs no node.
    #[inline]
    pub(crate) fn constant_over(&self, lo: [isize; 3]) -> Option<u32> {
        let range = |a: usize| {
            let clamp = |v: isize| v.clamp(0, self.nodes[a] as isize - 1) as usize / BLOCK;
            (clamp(lo[a]), clamp(lo[a] + 3))
        };
        let (x, y, z) = (range(0), range(1), range(2));
        let first = self.table[self.block_index([x.0, y.0, z.0])];
        if first != FLUID && first != SOLID {
            return None;
        }
        for bz in [z.0, z.1] {
            for by in [y.0, y.1] {
                for bx in [x.0, x.1] {
                    if self.table[self.block_index([bx, by, bz])] != first {
                        return None;
                    }
                }
            }
        }
        Some(first)
    }

    /// Trilinear interpolation of φ at `p` (m).
    #[inline]
    pub(crate) fn phi_linear(&self, p: Vec3) -> Real {
        let (b, t) = self.cell_of(p);
        trilinear(self.corners(b), t)
    }

    /// The node `b` at the lower corner of the cell holding `p` (m) and `p`'s parameters in it, `t ∈ [0, 1)³`.
    #[inline]
    fn cell_of(&self, p: Vec3) -> ([isize; 3], Vec3) {
        let u = (p - self.origin) * self.inv_spacing;
        let base = crate::floor::floor3(u);
        ([base.x as isize, base.y as isize, base.z as isize], u - base)
    }

    /// φ at the eight nodes `b + (0|1, 0|1, 0|1)`, x fastest; one table lookup when they share a block.
    #[inline]
    fn corners(&self, b: [isize; 3]) -> [Real; 8] {
        let inner = (0..3).all(|a| b[a] >= 0 && b[a] + 1 < self.nodes[a] as isize);
        let n = b.map(|c| c.max(0) as usize);
        if inner && (0..3).all(|a| n[a] % BLOCK != BLOCK - 1) {
            let slot = self.table[self.block_index(n.map(|c| c / BLOCK))];
            match slot {
                FLUID => return [self.far; 8],
                SOLID => return [-self.far; 8],
                s => {
                    let base = s as usize * BLOCK_NODES + Self::local(n);
                    let v = &self.values;
                    let (dy, dz) = (BLOCK, BLOCK * BLOCK);
                    return [0, 1, dy, dy + 1, dz, dz + 1, dz + dy, dz + dy + 1].map(|o| v[base + o].phi);
                }
            }
        }
        [0isize, 1, 2, 3, 4, 5, 6, 7].map(|k| self.node([b[0] + (k & 1), b[1] + ((k >> 1) & 1), b[2] + (k >> 2)]).phi)
    }

    /// Node range `lo .. lo + dims` copied densely (`node`'s values, so clamping and constant blocks included).
    pub(crate) fn window(&self, lo: [isize; 3], dims: [usize; 3]) -> DenseWindow<'_> {
        let mut phi = Vec::with_capacity(dims[0] * dims[1] * dims[2]);
        for k in 0..dims[2] as isize {
            for j in 0..dims[1] as isize {
                for i in 0..dims[0] as isize {
                    phi.push(self.node([lo[0] + i, lo[1] + j, lo[2] + k]).phi);
                }
            }
        }
        DenseWindow { grid: self, lo, dims, phi }
    }

    /// Bytes held by the stored blocks and the table.
    pub(crate) fn bytes(&self) -> usize {
        self.values.len() * std::mem::size_of::<Node>() + self.table.len() * 4
    }
}

/// Trilinear φ (m) at a point, from a grid or a dense window of it.
pub(crate) trait LinearPhi {
    /// Node spacing (m).
    fn spacing(&self) -> Real;
    /// Trilinear interpolation of φ at `p` (m).
    fn phi_linear(&self, p: Vec3) -> Real;
}

impl LinearPhi for SparseGrid {
    fn spacing(&self) -> Real {
        self.spacing
    }

    #[inline]
    fn phi_linear(&self, p: Vec3) -> Real {
        SparseGrid::phi_linear(self, p)
    }
}

/// φ of a box of nodes copied out of a [`SparseGrid`], so that the many trilinear samples of one block's
/// quadrature index an array instead of the block table. Same arithmetic as [`SparseGrid::phi_linear`], so the
/// same values to the bit; points whose corners leave the box fall back to the grid.
pub(crate) struct DenseWindow<'a> {
    grid: &'a SparseGrid,
    lo: [isize; 3],
    dims: [usize; 3],
    phi: Vec<Real>,
}

impl LinearPhi for DenseWindow<'_> {
    fn spacing(&self) -> Real {
        self.grid.spacing
    }

    #[inline]
    fn phi_linear(&self, p: Vec3) -> Real {
        let (b, t) = self.grid.cell_of(p);
        let d = [0, 1, 2].map(|a| b[a] - self.lo[a]);
        if (0..3).any(|a| d[a] < 0 || d[a] + 1 >= self.dims[a] as isize) {
            return self.grid.phi_linear(p);
        }
        let (nx, nxy) = (self.dims[0], self.dims[0] * self.dims[1]);
        let c = &self.phi[d[2] as usize * nxy + d[1] as usize * nx + d[0] as usize..];
        trilinear([c[0], c[1], c[nx], c[nx + 1], c[nxy], c[nxy + 1], c[nxy + nx], c[nxy + nx + 1]], t)
    }
}

/// Trilinear blend of the eight corner values `c` (x fastest) at parameters `t`: x first, then y, then z.
#[inline]
fn trilinear(c: [Real; 8], t: Vec3) -> Real {
    let lerp = |a: Real, b: Real, t: Real| a + (b - a) * t;
    let (x0, x1) = (lerp(c[0], c[1], t.x), lerp(c[2], c[3], t.x));
    let (x2, x3) = (lerp(c[4], c[5], t.x), lerp(c[6], c[7], t.x));
    lerp(lerp(x0, x1, t.y), lerp(x2, x3, t.y), t.z)
}

/// Catmull-Rom weights of the four nodes around parameter `t ∈ [0, 1)` and their derivatives in `t`: the
/// interpolating cubic whose gradient is continuous across cells.
#[inline]
pub(crate) fn catmull_rom(t: Real) -> ([Real; 4], [Real; 4]) {
    let (t2, t3) = (t * t, t * t * t);
    (
        [
            0.5 * (-t3 + 2.0 * t2 - t),
            0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
            0.5 * (-3.0 * t3 + 4.0 * t2 + t),
            0.5 * (t3 - t2),
        ],
        [
            0.5 * (-3.0 * t2 + 4.0 * t - 1.0),
            0.5 * (9.0 * t2 - 10.0 * t),
            0.5 * (-9.0 * t2 + 8.0 * t + 1.0),
            0.5 * (3.0 * t2 - 2.0 * t),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::catmull_rom;

    #[test]
    fn catmull_rom_reproduces_quadratics_and_sums_to_one() {
        for k in 0..10 {
            let t = k as f32 / 10.0;
            let (w, dw) = catmull_rom(t);
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
            assert!(dw.iter().sum::<f32>().abs() < 1e-6);
            // f(x) = x² at nodes −1, 0, 1, 2.
            let f = [1.0, 0.0, 1.0, 4.0];
            let value: f32 = w.iter().zip(f).map(|(w, f)| w * f).sum();
            let slope: f32 = dw.iter().zip(f).map(|(w, f)| w * f).sum();
            assert!((value - t * t).abs() < 1e-5 && (slope - 2.0 * t).abs() < 1e-5, "{t}: {value} {slope}");
        }
    }
}
