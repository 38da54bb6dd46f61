//! The pressure projection: the liquid cells are those whose marker fraction F is at least ½ of their open
//! volume (a cell a solid cuts is full with fewer markers, not air beside the wall); the Poisson
//! equation Σ_f w_f (x_c − x_nb) = −Σ_f ±(w_f u_f + (1 − w_f) u_solid) over each liquid cell's faces, with
//! x = p Δt / (ρ₀ Δx), cut-cell face weights w_f (Batty, Bertails & Bridson 2007) and a ghost-fluid free surface
//! (Gibou, Fedkiw, Cheng & Kang 2002; Enright, Nguyen, Gibou & Fedkiw 2003): towards an air cell the pressure
//! vanishes at the fraction θ of the way where F crosses ½, which adds w_f / θ to the diagonal. Solved by
//! conjugate gradients with the modified incomplete Cholesky preconditioner MIC(0) (Bridson, "Fluid Simulation
//! for Computer Graphics", 2nd ed., §5.4) or a multigrid V-cycle (`multigrid.rs`), in f64.

use super::bodies::BodyRows;
use super::mac::{FaceField, MacGrid};
use super::multigrid::{Multigrid, Stencil, StencilView};
use super::solids::GridSolids;
use crate::FlipPreconditioner;
use crate::Real;
use rayon::prelude::*;

/// No neighbour.
const NONE: u32 = u32::MAX;
/// Smallest θ: a surface closer to a cell centre than this (in cells) is moved to it, bounding the diagonal.
const MIN_THETA: Real = 0.01;
/// Chunk of the fixed-order reductions (deterministic at any thread count).
const CHUNK: usize = 4096;

/// The system over the liquid cells, in grid order (so every cell's −x, −y, −z neighbours come before it).
#[derive(Debug, Default, Clone)]
pub(crate) struct Poisson {
    /// Grid index of each unknown.
    pub(crate) cells: Vec<u32>,
    /// Unknown of each grid cell, or [`NONE`].
    unknown: Vec<u32>,
    diag: Vec<f64>,
    /// Coefficient to the +x, +y, +z neighbour (−w_f, or 0) and that neighbour's unknown.
    plus: Vec<[f64; 3]>,
    plus_of: Vec<[u32; 3]>,
    minus_of: Vec<[u32; 3]>,
    precon: Vec<f64>,
    /// Connected groups of liquid cells that border no air (a tank filled to the lid, water trapped in a
    /// solid): each makes the system singular (its pressure is known up to a constant), so its right-hand side is
    /// made zero-mean before a solve. Each entry lists the group's unknowns.
    closed: Vec<Vec<u32>>,
    /// The dynamic bodies' low-rank terms J̃ (ρ₀ Δx³ M⁻¹) J̃ᵀ (`bodies.rs`), empty but for the pressure solve of
    /// a world with dynamic bodies.
    pub(crate) bodies: Vec<BodyRows>,
    /// Which preconditioner [`Self::assemble`] builds and the conjugate gradients apply.
    pub(crate) preconditioner: FlipPreconditioner,
    multigrid: Multigrid,
}

/// One liquid cell's row: diagonal, + neighbour coefficients, + and − neighbours, right-hand side.
type Row = (f64, [f64; 3], [u32; 3], [u32; 3], f64);

/// The ghost-fluid fraction θ from a liquid cell of fraction `inside` towards an air cell of fraction `outside`
/// (both of the cells' open volumes).
#[inline]
fn theta(inside: Real, outside: Real) -> Real {
    ((inside - 0.5) / (inside - outside).max(1.0e-6)).clamp(MIN_THETA, 1.0)
}

impl Poisson {
    /// Builds the system from the marker fractions and the solids, and the right-hand side from `u`.
    pub(crate) fn assemble(
        &mut self,
        grid: &MacGrid,
        fraction: &[Real],
        solids: &GridSolids,
        u: Option<&FaceField>,
    ) -> Vec<f64> {
        let open = &solids.open;
        let face = |a: usize, c: [usize; 3], plus: bool| {
            let d = grid.face_dims(a);
            let mut f = c;
            if plus {
                f[a] += 1;
            }
            f[0] + d[0] * (f[1] + d[1] * f[2])
        };
        self.bodies.clear();
        self.unknown.clear();
        self.unknown.resize(grid.cells(), NONE);
        self.cells.clear();
        let liquid =
            |i: usize| solids.liquid_fraction(fraction, i) >= 0.5 && solids.cell_is_open(grid, grid.cell_at(i));
        let mut mask: Vec<bool> = (0..fraction.len()).into_par_iter().map(liquid).collect();
        if solids.has_bodies() {
            self.wet_beside_bodies(grid, solids, &mut mask);
        }
        for (i, &is_liquid) in mask.iter().enumerate() {
            if is_liquid {
                self.unknown[i] = self.cells.len() as u32;
                self.cells.push(i as u32);
            }
        }
        let n = self.cells.len();
        let neighbour = |c: [usize; 3], a: usize, step: isize| -> Option<usize> {
            let x = c[a] as isize + step;
            if x < 0 || x >= grid.n[a] as isize {
                return None;
            }
            let mut m = c;
            m[a] = x as usize;
            Some(grid.cell_index(m))
        };
        let rows: Vec<Row> = self
            .cells
            .par_iter()
            .map(|&ci| {
                let c = grid.cell_at(ci as usize);
                let (mut diag, mut plus, mut plus_of, mut minus_of, mut div) =
                    (0.0f64, [0.0f64; 3], [NONE; 3], [NONE; 3], 0.0f64);
                for a in 0..3 {
                    for (sign, step) in [(1.0f64, 1isize), (-1.0, -1)] {
                        let f = face(a, c, step > 0);
                        let w = open.comp[a][f] as f64;
                        if let Some(u) = u {
                            div += sign * (w * u.comp[a][f] as f64 + (1.0 - w) * solids.velocity.comp[a][f] as f64);
                        }
                        if w == 0.0 {
                            continue;
                        }
                        let nb = neighbour(c, a, step);
                        let nb_unknown = nb.map_or(NONE, |m| self.unknown[m]);
                        if nb_unknown != NONE {
                            diag += w;
                            if step > 0 {
                                plus[a] = -w;
                                plus_of[a] = nb_unknown;
                            } else {
                                minus_of[a] = nb_unknown;
                            }
                        } else {
                            let outside = nb.map_or(0.0, |m| solids.liquid_fraction(fraction, m));
                            diag += w / theta(solids.liquid_fraction(fraction, ci as usize), outside) as f64;
                        }
                    }
                }
                (diag, plus, plus_of, minus_of, -div)
            })
            .collect();
        self.diag.clear();
        self.plus.clear();
        self.plus_of.clear();
        self.minus_of.clear();
        let mut rhs = Vec::with_capacity(n);
        for (d, p, po, mo, r) in rows {
            self.diag.push(d);
            self.plus.push(p);
            self.plus_of.push(po);
            self.minus_of.push(mo);
            rhs.push(r);
        }
        self.find_closed_pockets();
        match self.preconditioner {
            FlipPreconditioner::Mic0 => self.build_precon(),
            FlipPreconditioner::Multigrid => {
                let stencil = Stencil {
                    diag: self.diag.clone(),
                    plus: self.plus.clone(),
                    plus_of: self.plus_of.clone(),
                    minus_of: self.minus_of.clone(),
                };
                let coords = self.cells.iter().map(|&c| grid.cell_at(c as usize).map(|v| v as u32)).collect();
                self.multigrid.build(stencil, coords, grid.n);
            }
        }
        rhs
    }

    /// Marks as liquid the open cells a dynamic body cuts that hold too few markers to count as liquid but lie
    /// under the liquid's surface: beside a liquid cell, and with every neighbour across an open face liquid or
    /// such a cell too. As air they would put p = 0 against the body (a sliver under its bottom holds no
    /// marker), and the body's pressure force would lose the continuity its volume weights give it.
    fn wet_beside_bodies(&self, grid: &MacGrid, solids: &GridSolids, mask: &mut [bool]) {
        let liquid = &*mask;
        let open_cut =
            |i: usize| !liquid[i] && solids.cell_is_open(grid, grid.cell_at(i)) && solids.touches_body(grid, i);
        let candidate: Vec<bool> = (0..liquid.len())
            .into_par_iter()
            .map(|i| open_cut(i) && solids.open_neighbours(grid, i).any(|m| liquid[m]))
            .collect();
        let wet: Vec<usize> = (0..liquid.len())
            .into_par_iter()
            .filter(|&i| candidate[i] && solids.open_neighbours(grid, i).all(|m| liquid[m] || candidate[m]))
            .collect();
        wet.into_iter().for_each(|i| mask[i] = true);
    }

    /// Groups the unknowns into connected components (face neighbours) and keeps those without an air face.
    fn find_closed_pockets(&mut self) {
        let n = self.cells.len();
        let air_face: Vec<bool> = (0..n).map(|k| self.borders_air(k)).collect();
        let mut seen = vec![false; n];
        self.closed.clear();
        for start in 0..n {
            if seen[start] {
                continue;
            }
            seen[start] = true;
            let (mut group, mut stack, mut air) = (Vec::new(), vec![start], false);
            while let Some(k) = stack.pop() {
                group.push(k as u32);
                air |= air_face[k];
                for a in 0..3 {
                    for m in [self.plus_of[k][a], self.minus_of[k][a]] {
                        if m != NONE && !seen[m as usize] {
                            seen[m as usize] = true;
                            stack.push(m as usize);
                        }
                    }
                }
            }
            if !air {
                self.closed.push(group);
            }
        }
    }

    /// Whether unknown `k` has a face towards the air: its diagonal holds more than its liquid neighbours'
    /// weights (the ghost-fluid w / θ).
    fn borders_air(&self, k: usize) -> bool {
        let off: f64 = (0..3)
            .map(|a| {
                let m = self.minus_of[k][a];
                -self.plus[k][a] - if m == NONE { 0.0 } else { self.plus[m as usize][a] }
            })
            .sum();
        self.diag[k] - off > 1.0e-9
    }

    /// MIC(0) with τ = 0.97 and the safety fallback σ = 0.25 (Bridson, Figure 5.7).
    fn build_precon(&mut self) {
        let (tau, sigma) = (0.97, 0.25);
        let n = self.cells.len();
        self.precon.clear();
        self.precon.resize(n, 0.0);
        for i in 0..n {
            let mut e = self.diag[i];
            for a in 0..3 {
                let m = self.minus_of[i][a];
                if m == NONE {
                    continue;
                }
                let m = m as usize;
                let (pa, pm) = (self.plus[m][a], self.precon[m]);
                e -= (pa * pm).powi(2);
                let others: f64 = (0..3).filter(|&b| b != a).map(|b| self.plus[m][b]).sum();
                e -= tau * pa * others * pm * pm;
            }
            if e < sigma * self.diag[i] {
                e = self.diag[i];
            }
            self.precon[i] = 1.0 / e.sqrt();
        }
    }

    /// z = M⁻¹ r with the chosen preconditioner.
    fn apply_precon(&mut self, r: &[f64], z: &mut [f64]) {
        match self.preconditioner {
            FlipPreconditioner::Mic0 => self.apply_mic0(r, z),
            FlipPreconditioner::Multigrid => self.multigrid.apply(r, z),
        }
    }

    /// z = M⁻¹ r: the forward and backward triangular solves of MIC(0) (sequential by nature).
    fn apply_mic0(&self, r: &[f64], z: &mut [f64]) {
        let n = r.len();
        for i in 0..n {
            let mut t = r[i];
            for a in 0..3 {
                let m = self.minus_of[i][a];
                if m != NONE {
                    let m = m as usize;
                    t -= self.plus[m][a] * self.precon[m] * z[m];
                }
            }
            z[i] = t * self.precon[i];
        }
        for i in (0..n).rev() {
            let mut t = z[i];
            for a in 0..3 {
                let p = self.plus_of[i][a];
                if p != NONE {
                    t -= self.plus[i][a] * self.precon[i] * z[p as usize];
                }
            }
            z[i] = t * self.precon[i];
        }
    }

    /// out = A s.
    fn apply(&self, s: &[f64], out: &mut [f64]) {
        let view = StencilView { diag: &self.diag, plus: &self.plus, plus_of: &self.plus_of, minus_of: &self.minus_of };
        view.apply(s, out, 1);
        for body in &self.bodies {
            body.add_low_rank(s, out);
        }
    }

    /// Solves A x = rhs (one value per liquid cell) to max |r| ≤ `tolerance`; returns the iterations and the
    /// final max |r|.
    pub(crate) fn solve(&mut self, rhs: &[f64], tolerance: f64, max_iterations: u32, x: &mut Vec<f64>) -> (u32, f64) {
        let n = rhs.len();
        x.clear();
        x.resize(n, 0.0);
        let mut r = rhs.to_vec();
        for group in &self.closed {
            // Without a free surface only a zero net source has a solution.
            let mean = group.iter().map(|&k| r[k as usize]).sum::<f64>() / group.len() as f64;
            group.iter().for_each(|&k| r[k as usize] -= mean);
        }
        let mut residual = max_abs(&r);
        if residual <= tolerance || n == 0 {
            return (0, residual);
        }
        let (mut z, mut q) = (vec![0.0; n], vec![0.0; n]);
        self.apply_precon(&r, &mut z);
        let mut s = z.clone();
        let mut sigma = dot(&z, &r);
        let mut iterations = 0;
        while iterations < max_iterations {
            iterations += 1;
            self.apply(&s, &mut q);
            let alpha = sigma / dot(&s, &q).max(f64::MIN_POSITIVE);
            x.par_iter_mut().zip(s.par_iter()).for_each(|(x, s)| *x += alpha * s);
            r.par_iter_mut().zip(q.par_iter()).for_each(|(r, q)| *r -= alpha * q);
            residual = max_abs(&r);
            if residual <= tolerance {
                break;
            }
            self.apply_precon(&r, &mut z);
            let sigma_new = dot(&z, &r);
            let beta = sigma_new / sigma;
            sigma = sigma_new;
            s.par_iter_mut().zip(z.par_iter()).for_each(|(s, z)| *s = z + beta * *s);
        }
        (iterations, residual)
    }

    /// The right-hand side of the marker-density correction: each liquid cell's marker fraction error F − 1
    /// times Δx, the outflow that brings it back to one full cell (Kugelstadt, Longva, Thuerey & Bender 2019,
    /// "Implicit density projection for volume conserving liquids", TVCG). A cell next to the air (or a
    /// partially open one) may be less than full, so only its excess over its open volume counts there; a cell
    /// beside a wall reads F = 1 when full (the fraction folds the weights beyond the wall back, `transfer.rs`),
    /// so its error counts both ways: one-sided there it would only ever push markers off the walls.
    pub(crate) fn density_rhs(&self, fraction: &[Real], solids: &GridSolids, dx: Real) -> Vec<f64> {
        self.cells
            .par_iter()
            .enumerate()
            .map(|(k, &c)| {
                let f = fraction[c as usize];
                let full = solids.volume[c as usize];
                let interior = full == 1.0 && !self.borders_air(k);
                let error = if interior { f - 1.0 } else { (f - full).max(0.0) };
                (error * dx) as f64
            })
            .collect()
    }

    /// Subtracts the gradient of the solution `x` (ghost values towards the air) from every open face next to a
    /// liquid cell; `valid` marks those faces, the only ones that then hold a value.
    pub(crate) fn subtract_gradient(
        &self,
        grid: &MacGrid,
        fraction: &[Real],
        solids: &GridSolids,
        x: &[f64],
        u: &mut FaceField,
        valid: &mut [Vec<bool>; 3],
    ) {
        let x_of = |c: usize| {
            let k = self.unknown[c];
            if k == NONE { None } else { Some(x[k as usize] as Real) }
        };
        for a in 0..3 {
            let dims = grid.face_dims(a);
            let open = &solids.open.comp[a];
            valid[a].clear();
            valid[a].resize(u.comp[a].len(), false);
            // Row by row, so a face's (i, j, k) costs no division.
            let rows = u.comp[a].par_chunks_mut(dims[0]).zip(valid[a].par_chunks_mut(dims[0]));
            rows.enumerate().for_each(|(row, (us, oks))| {
                let (j, k) = (row % dims[1], row / dims[1]);
                for (i0, (uf, ok)) in us.iter_mut().zip(oks.iter_mut()).enumerate() {
                    let (f, i) = (row * dims[0] + i0, [i0, j, k]);
                    if open[f] == 0.0 || i[a] == 0 || i[a] == grid.n[a] {
                        continue;
                    }
                    let r = grid.cell_index(i);
                    let mut l = i;
                    l[a] -= 1;
                    let l = grid.cell_index(l);
                    let jump = match (x_of(l), x_of(r)) {
                        (Some(xl), Some(xr)) => xr - xl,
                        (Some(xl), None) => {
                            -xl / theta(solids.liquid_fraction(fraction, l), solids.liquid_fraction(fraction, r))
                        }
                        (None, Some(xr)) => {
                            xr / theta(solids.liquid_fraction(fraction, r), solids.liquid_fraction(fraction, l))
                        }
                        (None, None) => continue,
                    };
                    *uf -= jump;
                    *ok = true;
                }
            });
        }
    }

    /// Pressure (Pa) at every cell: ρ₀ Δx / Δt · x in the liquid, 0 in the air, NaN in cells closed on every
    /// side (inside a solid), which interpolation leaves out.
    pub(crate) fn pressures(
        &self,
        grid: &MacGrid,
        solids: &GridSolids,
        x: &[f64],
        rest_density: Real,
        dt: Real,
        out: &mut Vec<Real>,
    ) {
        out.clear();
        out.resize(grid.cells(), 0.0);
        let (nx, ny) = (grid.n[0], grid.n[1]);
        out.par_chunks_mut(nx).enumerate().for_each(|(row, ps)| {
            for (i, p) in ps.iter_mut().enumerate() {
                if !solids.cell_is_open(grid, [i, row % ny, row / ny]) {
                    *p = Real::NAN;
                }
            }
        });
        let scale = (rest_density * grid.dx / dt) as f64;
        for (k, &c) in self.cells.iter().enumerate() {
            out[c as usize] = (x[k] * scale) as Real;
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    let parts: Vec<f64> =
        a.par_chunks(CHUNK).zip(b.par_chunks(CHUNK)).map(|(a, b)| a.iter().zip(b).map(|(x, y)| x * y).sum()).collect();
    parts.iter().sum()
}

fn max_abs(a: &[f64]) -> f64 {
    a.par_iter().map(|v| v.abs()).reduce(|| 0.0, f64::max)
}
