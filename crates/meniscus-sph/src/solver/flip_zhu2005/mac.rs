//! The staggered MAC grid (Harlow & Welch 1965): pressures at cell centres, each velocity component on the
//! faces normal to it, solid distances on the cell corners (nodes). Trilinear weights for every transfer.

use crate::{Aabb, Real, Vec3};
use rayon::prelude::*;

/// Cells `origin + dx · (i, j, k) … + dx`, `0 ≤ i < n[0]` etc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MacGrid {
    pub(crate) origin: Vec3,
    pub(crate) dx: Real,
    pub(crate) inv_dx: Real,
    pub(crate) n: [usize; 3],
}

impl MacGrid {
    /// A grid over `container` with cells of size `dx` (m) and one cell of solid padding beyond every face, so
    /// the container walls lie inside the grid.
    pub(crate) fn covering(container: &Aabb, dx: Real) -> Self {
        let inner = (container.size() / dx - 1.0e-3).ceil().max(Vec3::ONE);
        let n = inner.to_array().map(|c| c as usize + 2);
        Self { origin: container.min - Vec3::splat(dx), dx, inv_dx: 1.0 / dx, n }
    }

    pub(crate) fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    #[inline]
    pub(crate) fn cell_index(&self, c: [usize; 3]) -> usize {
        c[0] + self.n[0] * (c[1] + self.n[1] * c[2])
    }

    #[inline]
    pub(crate) fn cell_at(&self, index: usize) -> [usize; 3] {
        let (nx, ny) = (self.n[0], self.n[1]);
        [index % nx, (index / nx) % ny, index / (nx * ny)]
    }

    /// The cell holding `p`, clamped into the grid.
    #[inline]
    pub(crate) fn cell_of(&self, p: Vec3) -> [usize; 3] {
        let u = crate::floor::floor3((p - self.origin) * self.inv_dx);
        [0, 1, 2].map(|a| (u[a].max(0.0) as usize).min(self.n[a] - 1))
    }

    /// Face counts of component `a` (one more than the cells along `a`).
    pub(crate) fn face_dims(&self, a: usize) -> [usize; 3] {
        let mut d = self.n;
        d[a] += 1;
        d
    }

    pub(crate) fn node_dims(&self) -> [usize; 3] {
        self.n.map(|c| c + 1)
    }

    /// Centre of face `f` of component `a` (m).
    pub(crate) fn face_position(&self, a: usize, f: [usize; 3]) -> Vec3 {
        let mut u = Vec3::new(f[0] as Real, f[1] as Real, f[2] as Real) + 0.5;
        u[a] -= 0.5;
        self.origin + u * self.dx
    }

    pub(crate) fn node_position(&self, v: [usize; 3]) -> Vec3 {
        self.origin + Vec3::new(v[0] as Real, v[1] as Real, v[2] as Real) * self.dx
    }

    /// The lower corner of the 2×2×2 stencil of samples of a field whose sample `(0, 0, 0)` sits at
    /// `origin + dx · offset` with `dims` samples, and the fractions of `p` in it. `p` is clamped into the
    /// samples' span.
    #[inline]
    pub(crate) fn stencil(&self, p: Vec3, offset: Vec3, dims: [usize; 3]) -> ([usize; 3], Vec3) {
        let u = (p - self.origin) * self.inv_dx - offset;
        let mut base = [0usize; 3];
        let mut t = Vec3::ZERO;
        for a in 0..3 {
            (base[a], t[a]) = lower_sample(u[a], dims[a]);
        }
        (base, t)
    }
}

/// Along one axis of `count` samples at 0, 1, …: the lower sample of the pair around `x` (in sample spacings,
/// clamped into the span) and the fraction of `x` past it.
#[inline]
fn lower_sample(x: Real, count: usize) -> (usize, Real) {
    let x = x.clamp(0.0, (count - 1) as Real);
    let b = (crate::floor::floor(x) as usize).min(count - 2);
    (b, x - b as Real)
}

/// The sample offset (in cells from the grid origin) of face component `a`.
#[inline]
pub(crate) fn face_offset(a: usize) -> Vec3 {
    let mut o = Vec3::splat(0.5);
    o[a] = 0.0;
    o
}

/// The stencils of the three face components at one point. Along each axis the samples of the component
/// normal to it sit at offset 0 (n + 1 of them) and those of the other two at offset ½ (n of them), so two
/// clamped lookups per axis serve all three components; each is [`MacGrid::stencil`]'s, to the bit.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FaceStencils {
    /// Per axis: (lower sample, fraction) on the faces normal to it.
    on: [(usize, Real); 3],
    /// Per axis: (lower sample, fraction) between those faces.
    half: [(usize, Real); 3],
}

impl FaceStencils {
    #[inline]
    pub(crate) fn at(grid: &MacGrid, p: Vec3) -> Self {
        let u = (p - grid.origin) * grid.inv_dx;
        Self {
            on: [0, 1, 2].map(|a| lower_sample(u[a], grid.n[a] + 1)),
            half: [0, 1, 2].map(|a| lower_sample(u[a] - 0.5, grid.n[a])),
        }
    }

    /// The lower corner and fractions of component `a`'s stencil.
    #[inline]
    pub(crate) fn component(&self, a: usize) -> ([usize; 3], Vec3) {
        let pick = |ax: usize| if ax == a { self.on[ax] } else { self.half[ax] };
        let (x, y, z) = (pick(0), pick(1), pick(2));
        ([x.0, y.0, z.0], Vec3::new(x.1, y.1, z.1))
    }
}

/// One array per velocity component on its faces, x fastest.
#[derive(Debug, Clone, Default)]
pub(crate) struct FaceField {
    pub(crate) comp: [Vec<Real>; 3],
}

impl FaceField {
    pub(crate) fn zeros(grid: &MacGrid) -> Self {
        Self { comp: [0, 1, 2].map(|a| vec![0.0; grid.face_dims(a).iter().product()]) }
    }

    /// Resizes to `grid` and zeroes every face.
    pub(crate) fn reset(&mut self, grid: &MacGrid) {
        for a in 0..3 {
            let len: usize = grid.face_dims(a).iter().product();
            self.comp[a].clear();
            self.comp[a].resize(len, 0.0);
        }
    }

    /// Trilinear interpolation of the three components at `p` (m/s).
    #[inline]
    pub(crate) fn sample(&self, grid: &MacGrid, p: Vec3) -> Vec3 {
        let s = FaceStencils::at(grid, p);
        let mut out = Vec3::ZERO;
        for a in 0..3 {
            let (b, t) = s.component(a);
            out[a] = trilinear(&self.comp[a], grid.face_dims(a), b, t);
        }
        out
    }

    /// This field and `other` at `p`, from one stencil per component.
    #[inline]
    pub(crate) fn sample_with(&self, other: &FaceField, grid: &MacGrid, p: Vec3) -> (Vec3, Vec3) {
        let s = FaceStencils::at(grid, p);
        let (mut a_out, mut b_out) = (Vec3::ZERO, Vec3::ZERO);
        for a in 0..3 {
            let dims = grid.face_dims(a);
            let (b, t) = s.component(a);
            a_out[a] = trilinear(&self.comp[a], dims, b, t);
            b_out[a] = trilinear(&other.comp[a], dims, b, t);
        }
        (a_out, b_out)
    }

    #[cfg(test)]
    pub(crate) fn sample_component(&self, grid: &MacGrid, a: usize, p: Vec3) -> Real {
        let dims = grid.face_dims(a);
        let (b, t) = grid.stencil(p, face_offset(a), dims);
        trilinear(&self.comp[a], dims, b, t)
    }

    /// The component `a` at `p` and its gradient (1/s), from the trilinear weights' gradients: the affine
    /// row APIC keeps (Jiang et al. 2015, eq. 9 with multilinear weights).
    pub(crate) fn sample_gradient(&self, grid: &MacGrid, a: usize, p: Vec3) -> (Real, Vec3) {
        let dims = grid.face_dims(a);
        let (b, t) = grid.stencil(p, face_offset(a), dims);
        let f = &self.comp[a];
        let (mut value, mut grad) = (0.0, Vec3::ZERO);
        for k in 0..8 {
            let o = [k & 1, (k >> 1) & 1, k >> 2];
            let idx = (b[0] + o[0]) + dims[0] * ((b[1] + o[1]) + dims[1] * (b[2] + o[2]));
            let w = [0, 1, 2].map(|ax| if o[ax] == 1 { t[ax] } else { 1.0 - t[ax] });
            let dw = [0, 1, 2].map(|ax| if o[ax] == 1 { 1.0 } else { -1.0 });
            let v = f[idx];
            value += v * w[0] * w[1] * w[2];
            grad += v * Vec3::new(dw[0] * w[1] * w[2], w[0] * dw[1] * w[2], w[0] * w[1] * dw[2]);
        }
        (value, grad * grid.inv_dx)
    }
}

/// Trilinear interpolation in the samples `f` (x fastest, `dims`) of the cell at `b` with fractions `t`.
#[inline]
pub(crate) fn trilinear(f: &[Real], dims: [usize; 3], b: [usize; 3], t: Vec3) -> Real {
    let i = b[0] + dims[0] * (b[1] + dims[1] * b[2]);
    let (sy, sz) = (dims[0], dims[0] * dims[1]);
    let lerp = |a: Real, b: Real, t: Real| a + (b - a) * t;
    let x00 = lerp(f[i], f[i + 1], t.x);
    let x10 = lerp(f[i + sy], f[i + sy + 1], t.x);
    let x01 = lerp(f[i + sz], f[i + sz + 1], t.x);
    let x11 = lerp(f[i + sy + sz], f[i + sy + sz + 1], t.x);
    lerp(lerp(x00, x10, t.y), lerp(x01, x11, t.y), t.z)
}

/// Particles bucketed by cell: a counting sort that puts the particles into cell order (x fastest), so every
/// cell's particles are `start[c] .. start[c + 1]`.
#[derive(Debug, Clone, Default)]
pub(crate) struct CellBuckets {
    pub(crate) start: Vec<u32>,
    cell: Vec<u32>,
    /// The next free slot per cell while the permutation is filled (kept to reuse its memory).
    next: Vec<u32>,
}

impl CellBuckets {
    /// Bins `positions` and returns the permutation (`perm[new] = old`) into cell order, stable within a cell
    /// (so the order, and every sum over it, does not depend on the thread count).
    pub(crate) fn sort(&mut self, grid: &MacGrid, positions: &[Vec3], perm: &mut Vec<u32>) {
        self.cell.clear();
        self.cell.par_extend(positions.par_iter().map(|&p| grid.cell_index(grid.cell_of(p)) as u32));
        self.start.clear();
        self.start.resize(grid.cells() + 1, 0);
        for &c in &self.cell {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..grid.cells() {
            self.start[c + 1] += self.start[c];
        }
        self.next.clone_from(&self.start);
        perm.clear();
        perm.resize(positions.len(), 0);
        for (i, &c) in self.cell.iter().enumerate() {
            let slot = &mut self.next[c as usize];
            perm[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    /// The particles (indices in cell order) of cell `c`.
    #[cfg(test)]
    pub(crate) fn range(&self, c: usize) -> std::ops::Range<usize> {
        self.start[c] as usize..self.start[c + 1] as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trilinear_sampling_reproduces_a_linear_field() {
        let grid = MacGrid::covering(&Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.5, 0.7)), 0.1);
        let mut f = FaceField::zeros(&grid);
        let field = |p: Vec3| 1.0 + 2.0 * p.x - 3.0 * p.y + 0.5 * p.z;
        for a in 0..3 {
            let d = grid.face_dims(a);
            for k in 0..d[2] {
                for j in 0..d[1] {
                    for i in 0..d[0] {
                        f.comp[a][i + d[0] * (j + d[1] * k)] = field(grid.face_position(a, [i, j, k]));
                    }
                }
            }
        }
        for p in [Vec3::new(0.31, 0.12, 0.44), Vec3::new(0.05, 0.49, 0.01), Vec3::new(0.77, 0.25, 0.6)] {
            for a in 0..3 {
                let (v, g) = f.sample_gradient(&grid, a, p);
                assert!((f.sample_component(&grid, a, p) - field(p)).abs() < 1e-5);
                assert!((v - field(p)).abs() < 1e-5, "{v} against {}", field(p));
                assert!((g - Vec3::new(2.0, -3.0, 0.5)).length() < 1e-3, "{g}");
            }
        }
    }

    #[test]
    fn shared_face_stencils_equal_each_components_own() {
        let grid = MacGrid::covering(&Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.5, 0.7)), 0.1);
        let mut f = FaceField::zeros(&grid);
        for (a, comp) in f.comp.iter_mut().enumerate() {
            comp.iter_mut().enumerate().for_each(|(i, v)| *v = ((i * 7 + a * 3) % 11) as Real - 5.0);
        }
        // Inside, on sample planes, and outside the grid (clamped) on every side.
        let points = [
            Vec3::new(0.31, 0.12, 0.44),
            Vec3::new(0.3, 0.2, 0.45),
            Vec3::new(-0.5, 0.55, 0.9),
            Vec3::new(1.4, -0.3, -0.2),
            Vec3::new(0.999, 0.4999, 0.0001),
        ];
        for p in points {
            let s = FaceStencils::at(&grid, p);
            for a in 0..3 {
                let own = grid.stencil(p, face_offset(a), grid.face_dims(a));
                assert_eq!(s.component(a), own, "component {a} at {p}");
                assert_eq!(f.sample(&grid, p)[a].to_bits(), f.sample_component(&grid, a, p).to_bits());
            }
        }
    }

    #[test]
    fn buckets_put_every_particle_in_its_cell_once() {
        let grid = MacGrid::covering(&Aabb::new(Vec3::ZERO, Vec3::ONE), 0.25);
        let positions: Vec<Vec3> = (0..500)
            .map(|i| {
                let h = |k: u32| ((i as u32).wrapping_mul(2_654_435_761).wrapping_add(k * 97) % 1000) as Real / 1000.0;
                Vec3::new(h(1), h(2), h(3))
            })
            .collect();
        let (mut b, mut perm) = (CellBuckets::default(), Vec::new());
        b.sort(&grid, &positions, &mut perm);
        let mut seen = vec![false; positions.len()];
        for c in 0..grid.cells() {
            for s in b.range(c) {
                let old = perm[s] as usize;
                assert!(!seen[old]);
                seen[old] = true;
                assert_eq!(grid.cell_index(grid.cell_of(positions[old])), c);
            }
        }
        assert!(seen.iter().all(|&s| s));
    }
}
