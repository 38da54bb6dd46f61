//! A multigrid preconditioner for the pressure Poisson system (the alternative to MIC(0), issue 18): cells are
//! aggregated 2 × 2 × 2 into the cells of the next coarser grid, the coarse operators are Galerkin products
//! A_c = Pᵀ A P with the piecewise-constant prolongation P (for the 7-point stencil this is again a 7-point
//! stencil, and symmetric positive (semi-)definite whenever A is, the ghost-fluid and cut-cell terms included),
//! and one application is a V-cycle with the same damped-Jacobi sweeps before and after each coarse correction,
//! so the preconditioner is symmetric and conjugate gradients stay valid (the scheme of McAdams, Sifakis & Teran
//! 2010, "A parallel multigrid Poisson solver for fluids simulation on large grids", with aggregation in place
//! of their trilinear transfers). Every loop is per unknown with no reduction: bit-identical at any thread count.

use rayon::prelude::*;

/// No neighbour.
const NONE: u32 = u32::MAX;
/// Damped-Jacobi weight: the smoothing optimum of the 7-point Laplacian in 3D.
const OMEGA: f64 = 6.0 / 7.0;
/// Damped-Jacobi sweeps before and after each coarse correction (more save fewer iterations than they cost).
const SWEEPS: usize = 1;
/// Jacobi sweeps on the coarsest level.
const COARSEST_SWEEPS: usize = 30;
/// A level with at most this many unknowns is the coarsest.
const COARSEST_UNKNOWNS: usize = 512;
/// Most levels.
const MAX_LEVELS: usize = 10;
/// Fewest unknowns per parallel task: the coarse levels' loops are too short to pay for splitting.
const MIN_TASK: usize = 4096;

/// A symmetric 7-point operator over some cells: the diagonal and, per axis, the coefficient to the + neighbour
/// and the + and − neighbours' unknowns ([`NONE`] where there is none).
#[derive(Debug, Default, Clone)]
pub(crate) struct Stencil {
    pub(crate) diag: Vec<f64>,
    pub(crate) plus: Vec<[f64; 3]>,
    pub(crate) plus_of: Vec<[u32; 3]>,
    pub(crate) minus_of: Vec<[u32; 3]>,
}

/// A borrowed 7-point operator (the fields of a [`Stencil`], or of the pressure system itself).
#[derive(Clone, Copy)]
pub(crate) struct StencilView<'a> {
    pub(crate) diag: &'a [f64],
    pub(crate) plus: &'a [[f64; 3]],
    pub(crate) plus_of: &'a [[u32; 3]],
    pub(crate) minus_of: &'a [[u32; 3]],
}

impl StencilView<'_> {
    /// out = A s, in parallel tasks of at least `min_len` rows.
    pub(crate) fn apply(self, s: &[f64], out: &mut [f64], min_len: usize) {
        out.par_iter_mut().with_min_len(min_len).enumerate().for_each(|(i, o)| {
            let mut v = self.diag[i] * s[i];
            for a in 0..3 {
                let p = self.plus_of[i][a];
                if p != NONE {
                    v += self.plus[i][a] * s[p as usize];
                }
                let m = self.minus_of[i][a];
                if m != NONE {
                    v += self.plus[m as usize][a] * s[m as usize];
                }
            }
            *o = v;
        });
    }
}

impl Stencil {
    /// out = A s.
    pub(crate) fn apply(&self, s: &[f64], out: &mut [f64]) {
        let view = StencilView { diag: &self.diag, plus: &self.plus, plus_of: &self.plus_of, minus_of: &self.minus_of };
        view.apply(s, out, MIN_TASK);
    }

    fn len(&self) -> usize {
        self.diag.len()
    }

    /// `sweeps` damped-Jacobi sweeps on A x = b from x = 0; `scratch` holds A x.
    fn smooth_from_zero(&self, b: &[f64], x: &mut [f64], scratch: &mut [f64], sweeps: usize) {
        x.par_iter_mut().with_min_len(MIN_TASK).zip(b).zip(&self.diag).for_each(|((x, b), d)| *x = OMEGA * b / d);
        self.smooth(b, x, scratch, sweeps - 1);
    }

    /// `sweeps` damped-Jacobi sweeps on A x = b from the given x.
    fn smooth(&self, b: &[f64], x: &mut [f64], scratch: &mut [f64], sweeps: usize) {
        for _ in 0..sweeps {
            self.apply(x, scratch);
            x.par_iter_mut()
                .with_min_len(MIN_TASK)
                .zip(b)
                .zip(scratch.par_iter())
                .zip(&self.diag)
                .for_each(|(((x, b), ax), d)| *x += OMEGA * (b - ax) / d);
        }
    }
}

/// One level: its operator, how its unknowns aggregate into the next coarser level's, and its V-cycle buffers.
#[derive(Debug, Default, Clone)]
struct Level {
    a: Stencil,
    /// The cell of each unknown on this level's grid.
    coords: Vec<[u32; 3]>,
    /// The coarser level's unknown of each unknown here (empty on the coarsest).
    parent: Vec<u32>,
    /// Each coarser unknown's children here: `children[child_start[c]..child_start[c + 1]]`.
    child_start: Vec<u32>,
    children: Vec<u32>,
    /// This level's right-hand side, solution and A x in a V-cycle.
    b: Vec<f64>,
    x: Vec<f64>,
    scratch: Vec<f64>,
}

/// The level hierarchy of one assembled system.
#[derive(Debug, Default, Clone)]
pub(crate) struct Multigrid {
    levels: Vec<Level>,
}

impl Multigrid {
    /// Builds the hierarchy of `fine`, whose unknowns lie in the cells `coords` of a grid of `dims` cells.
    pub(crate) fn build(&mut self, fine: Stencil, coords: Vec<[u32; 3]>, dims: [usize; 3]) {
        self.levels.clear();
        self.levels.push(Level { a: fine, coords, ..Level::default() });
        let mut dims = dims;
        while self.levels.len() < MAX_LEVELS {
            let last = self.levels.last_mut().expect("the fine level");
            if last.a.len() <= COARSEST_UNKNOWNS {
                break;
            }
            dims = dims.map(|d| d.div_ceil(2));
            let coarse = last.coarsen(dims);
            if coarse.a.len() == last.a.len() {
                last.parent.clear();
                break;
            }
            self.levels.push(coarse);
        }
        for level in &mut self.levels {
            let n = level.a.len();
            level.b = vec![0.0; n];
            level.x = vec![0.0; n];
            level.scratch = vec![0.0; n];
        }
    }

    /// Levels in the hierarchy (for tests and reports).
    #[cfg(test)]
    pub(crate) fn depth(&self) -> usize {
        self.levels.len()
    }

    /// z = M⁻¹ r: one V-cycle from z = 0.
    pub(crate) fn apply(&mut self, r: &[f64], z: &mut [f64]) {
        let coarsest = self.levels.len() - 1;
        self.levels[0].b.copy_from_slice(r);
        for l in 0..coarsest {
            let (fine, coarse) = self.levels.split_at_mut(l + 1);
            let (level, next) = (&mut fine[l], &mut coarse[0]);
            level.a.smooth_from_zero(&level.b, &mut level.x, &mut level.scratch, SWEEPS);
            level.a.apply(&level.x, &mut level.scratch);
            let (b, residual) = (&level.b, &mut level.scratch);
            residual.par_iter_mut().with_min_len(MIN_TASK).zip(b).for_each(|(s, b)| *s = b - *s);
            let residual = &level.scratch;
            next.b.par_iter_mut().with_min_len(MIN_TASK).enumerate().for_each(|(c, out)| {
                *out = level.children_of(c).iter().map(|&i| residual[i as usize]).sum();
            });
        }
        let last = &mut self.levels[coarsest];
        last.a.smooth_from_zero(&last.b, &mut last.x, &mut last.scratch, COARSEST_SWEEPS);
        for l in (0..coarsest).rev() {
            let (fine, coarse) = self.levels.split_at_mut(l + 1);
            let (level, next) = (&mut fine[l], &coarse[0]);
            level
                .x
                .par_iter_mut()
                .with_min_len(MIN_TASK)
                .zip(&level.parent)
                .for_each(|(x, &p)| *x += next.x[p as usize]);
            level.a.smooth(&level.b, &mut level.x, &mut level.scratch, SWEEPS);
        }
        z.copy_from_slice(&self.levels[0].x);
    }
}

impl Level {
    fn children_of(&self, c: usize) -> &[u32] {
        &self.children[self.child_start[c] as usize..self.child_start[c + 1] as usize]
    }

    /// The next coarser level on a grid of `dims` cells: every 2 × 2 × 2 block of cells holding an unknown is one
    /// unknown, in grid order; its operator is Pᵀ A P.
    fn coarsen(&mut self, dims: [usize; 3]) -> Level {
        let key = |c: [u32; 3]| c[0] as u64 + dims[0] as u64 * (c[1] as u64 + dims[1] as u64 * c[2] as u64);
        let mut order: Vec<(u64, u32)> =
            self.coords.iter().enumerate().map(|(i, c)| (key(c.map(|v| v >> 1)), i as u32)).collect();
        order.par_sort_unstable();
        let (mut coords, mut child_start) = (Vec::new(), Vec::new());
        self.parent.clear();
        self.parent.resize(self.coords.len(), NONE);
        self.children.clear();
        let mut last = u64::MAX;
        for &(k, i) in &order {
            if k != last {
                child_start.push(self.children.len() as u32);
                coords.push(self.coords[i as usize].map(|v| v >> 1));
                last = k;
            }
            self.parent[i as usize] = coords.len() as u32 - 1;
            self.children.push(i);
        }
        child_start.push(self.children.len() as u32);
        self.child_start = child_start;
        let a = self.galerkin(coords.len());
        Level { a, coords, ..Level::default() }
    }

    /// Pᵀ A P over `n` coarse unknowns: a child pair inside one aggregate adds its coupling twice to the
    /// aggregate's diagonal; a pair across two aggregates (face neighbours along the pair's axis) adds it to
    /// their coupling.
    fn galerkin(&self, n: usize) -> Stencil {
        let fine = &self.a;
        let rows: Vec<(f64, [f64; 3], [u32; 3])> = (0..n)
            .into_par_iter()
            .map(|c| {
                let (mut diag, mut plus, mut plus_of) = (0.0, [0.0; 3], [NONE; 3]);
                for &i in self.children_of(c) {
                    let i = i as usize;
                    diag += fine.diag[i];
                    for a in 0..3 {
                        let j = fine.plus_of[i][a];
                        if j == NONE {
                            continue;
                        }
                        let d = self.parent[j as usize];
                        if d as usize == c {
                            diag += 2.0 * fine.plus[i][a];
                        } else {
                            plus[a] += fine.plus[i][a];
                            plus_of[a] = d;
                        }
                    }
                }
                (diag, plus, plus_of)
            })
            .collect();
        let mut out = Stencil {
            diag: rows.iter().map(|r| r.0).collect(),
            plus: rows.iter().map(|r| r.1).collect(),
            plus_of: rows.iter().map(|r| r.2).collect(),
            minus_of: vec![[NONE; 3]; n],
        };
        for c in 0..n {
            for a in 0..3 {
                let d = out.plus_of[c][a];
                if d != NONE {
                    out.minus_of[d as usize][a] = c as u32;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 7-point Laplacian on an n³ block with Dirichlet walls (diagonal 6 everywhere).
    fn laplacian(n: usize) -> (Stencil, Vec<[u32; 3]>) {
        let index = |x: usize, y: usize, z: usize| (x + n * (y + n * z)) as u32;
        let mut s = Stencil::default();
        let mut coords = Vec::new();
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    let c = [x, y, z];
                    s.diag.push(6.0);
                    let mut plus = [0.0; 3];
                    let (mut po, mut mo) = ([NONE; 3], [NONE; 3]);
                    for a in 0..3 {
                        let (mut p, mut m) = (c, c);
                        if c[a] + 1 < n {
                            p[a] += 1;
                            plus[a] = -1.0;
                            po[a] = index(p[0], p[1], p[2]);
                        }
                        if c[a] > 0 {
                            m[a] -= 1;
                            mo[a] = index(m[0], m[1], m[2]);
                        }
                    }
                    s.plus.push(plus);
                    s.plus_of.push(po);
                    s.minus_of.push(mo);
                    coords.push(c.map(|v| v as u32));
                }
            }
        }
        (s, coords)
    }

    fn dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    #[test]
    fn galerkin_coarse_operator_equals_pt_a_p() {
        let (s, coords) = laplacian(6);
        let mut mg = Multigrid::default();
        mg.levels.push(Level { a: s, coords, ..Level::default() });
        let coarse = mg.levels[0].coarsen([3, 3, 3]);
        assert_eq!(coarse.a.len(), 27);
        // xᵀ A_c y = (P x)ᵀ A (P y) for coarse vectors x, y.
        let fine = &mg.levels[0];
        let x: Vec<f64> = (0..27).map(|k| ((k * 7 % 11) as f64) - 5.0).collect();
        let y: Vec<f64> = (0..27).map(|k| ((k * 5 % 13) as f64) * 0.3).collect();
        let prolong = |v: &[f64]| fine.parent.iter().map(|&p| v[p as usize]).collect::<Vec<f64>>();
        let (px, py) = (prolong(&x), prolong(&y));
        let mut apy = vec![0.0; px.len()];
        fine.a.apply(&py, &mut apy);
        let mut acy = vec![0.0; 27];
        coarse.a.apply(&y, &mut acy);
        assert!((dot(&x, &acy) - dot(&px, &apy)).abs() < 1e-9 * dot(&px, &apy).abs().max(1.0));
    }

    #[test]
    fn the_v_cycle_is_a_symmetric_positive_preconditioner_that_reduces_the_error() {
        let n = 20;
        let (s, coords) = laplacian(n);
        let mut mg = Multigrid::default();
        mg.build(s.clone(), coords, [n; 3]);
        assert!(mg.depth() >= 3, "{} levels", mg.depth());
        let m = n * n * n;
        let u: Vec<f64> = (0..m).map(|k| ((k * 37 % 101) as f64) / 101.0 - 0.5).collect();
        let v: Vec<f64> = (0..m).map(|k| ((k * 53 % 97) as f64) / 97.0 - 0.5).collect();
        let (mut mu, mut mv) = (vec![0.0; m], vec![0.0; m]);
        mg.apply(&u, &mut mu);
        mg.apply(&v, &mut mv);
        // Symmetric: vᵀ M⁻¹ u = uᵀ M⁻¹ v; positive: uᵀ M⁻¹ u > 0.
        assert!((dot(&v, &mu) - dot(&u, &mv)).abs() < 1e-10 * dot(&u, &mu).abs());
        assert!(dot(&u, &mu) > 0.0);
        // Richardson iteration x ← x + M⁻¹ (b − A x) converges: the A-norm of the error falls each cycle.
        let exact = u.clone();
        let mut b = vec![0.0; m];
        s.apply(&exact, &mut b);
        let mut x = vec![0.0; m];
        let (mut ax, mut z) = (vec![0.0; m], vec![0.0; m]);
        let energy = |x: &[f64], ax: &mut Vec<f64>| {
            let e: Vec<f64> = x.iter().zip(&exact).map(|(a, b)| a - b).collect();
            s.apply(&e, ax);
            dot(&e, ax).sqrt()
        };
        let start = energy(&x, &mut ax);
        for _ in 0..5 {
            s.apply(&x, &mut ax);
            let r: Vec<f64> = b.iter().zip(&ax).map(|(b, a)| b - a).collect();
            mg.apply(&r, &mut z);
            x.iter_mut().zip(&z).for_each(|(x, z)| *x += z);
        }
        let end = energy(&x, &mut ax);
        assert!(end < 0.5 * start, "error {start} -> {end} in five cycles");
    }
}
