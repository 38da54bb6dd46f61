//! Implicit viscosity: Weiler, Koschier, Brand & Bender 2018, "A physically consistent implicit viscosity solver
//! for SPH fluids" (Computer Graphics Forum 37(2)), referred to as \[WKBB18\].
//!
//! The viscous part of the momentum equation, Dv/Dt = (μ/ρ) ∇²v with the dynamic viscosity μ = ρ₀ ν (ν the
//! KINEMATIC viscosity, m²/s, as everywhere in Meniscus), is integrated by backward Euler:
//!
//! ```text
//! (I − Δt (μ/ρᵢ) ∇²) v*ᵢ = vᵢ                                   (backward Euler, [WKBB18])
//! (μ/ρᵢ) ∇²vᵢ ≈ 2(d + 2) μ/ρᵢ Σⱼ (mⱼ/ρⱼ) (∇Wᵢⱼ xᵢⱼᵀ)/(|xᵢⱼ|² + 0.01 h²) (vᵢ − vⱼ)   (eqs. 13–14)
//!              + 2(d + 2) ν_b/ρᵢ Σᵦ ψᵦ βᵦ (∇Wᵢᵦ xᵢᵦᵀ)/(|xᵢᵦ|² + 0.01 h²) (vᵢ − vᵦ)    (boundary term)
//! ```
//!
//! with d = 3. Each fluid pair contributes the 3×3 block Aᵢⱼ = 10 μ mⱼ/(ρᵢ ρⱼ) ∇Wᵢⱼ xᵢⱼᵀ/(|xᵢⱼ|² + 0.01 h²): since
//! ∇Wᵢⱼ is parallel to xᵢⱼ (and points against it) every block is symmetric and negative semi-definite, and
//! Aᵢⱼ = Aⱼᵢ (with equal masses), so the system matrix I − Δt L is symmetric positive definite and conjugate
//! gradients apply, as in the paper (which also uses a 3×3 block-diagonal preconditioner). The
//! operator is applied matrix-free from the step's cached pairs m∇Wᵢⱼ ([`super::pair_blocks`]). The rows differ
//! from the explicit path's ν (mⱼ/ρⱼ) weight only by ρ₀/ρᵢ (1 in the rest lattice): that factor is what makes
//! the matrix symmetric — the paper's "physically consistent" form (the divergence of the stress divided by ρᵢ).
//!
//! The boundary term is the explicit path's wall friction (`boundary_viscosity` ν_b, no-slip boundary velocities of
//! Morris et al. 1997, `boundary::morris`): linear in vᵢ, so its 3×3 block per particle is read off the static
//! boundary's friction sum (three evaluations per particle and step) and enters the diagonal; no-slip moving
//! solids add their block and, for their velocity vᵦ, a constant to the right-hand side.
//!
//! Lattice calibration: ν and ν_b arrive multiplied by the solver's 1/`lattice_shear_response`, exactly as in
//! the explicit path's default Monaghan form (the same discrete Laplacian, so the same scale makes the rest
//! lattice diffuse a shear along its axes at ν; along its diagonals at 2.05 ν, `nonpressure`).
//!
//! The right-hand side is not vᵢ but vᵢ + Δt aᵢ, the velocity predicted by the other non-pressure accelerations
//! aᵢ (gravity, surface tension): backward Euler of the whole non-pressure ODE Dv/Dt = a + (μ/ρ)∇²v, where
//! SPlisHSPlasH solves with vᵢ and adds Δt aᵢ after the solve. The two agree while Δt is short of the viscous
//! relaxation time, but where the friction relaxes a particle's velocity faster than one step (a thin film of
//! honey on a no-slip floor) the split form lets gravity add Δt g after the damping every step, and the film
//! creeps into the wall at g Δt instead of its terminal speed g τ.
//!
//! The solve is warm-started from the previous step's v* − b (per particle, as \[WKBB18\] and SPlisHSPlasH do with
//! v* − v), stops at the relative residual `tolerance` or `max_iterations`, and v* replaces the step's
//! non-pressure update: the acceleration becomes (v* − v)/Δt. No time step limit comes from ν.

use super::chunked::{CHUNK, chunk_count, ordered_sum};
use super::pair_blocks::{Pairs, lanes_sum, splat3, sub3};
use crate::boundary::wall_tables::FRICTION_EPS;
use crate::boundary::{BoundaryParticles, MovingBoundary};
use crate::kernels::CubicSpline;
use crate::periodic::Periodicity;
use crate::{Real, Vec3};
use glam::{Mat3, Vec3A};
use rayon::prelude::*;
use wide::f32x4;

/// The coefficients of one step's viscous system.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ViscousOperator {
    /// Step length Δt (s).
    pub dt: Real,
    /// 2(d + 2) ρ₀ ν, with ν already lattice-scaled (kg/(m s)).
    pub coef: Real,
    /// 2(d + 2) ν_b, lattice-scaled (m²/s).
    pub boundary_coef: Real,
    /// The regularisation 0.01 h² (m²).
    pub eps: Real,
    /// The container's periodic axes (minimum-image xᵢⱼ).
    pub(crate) periodic: Option<Periodicity>,
}

impl ViscousOperator {
    /// The operator for kinematic viscosities `nu` and `nu_boundary` (m²/s, lattice-scaled), rest density `rho0`
    /// (kg/m³) and step `dt` (s) with `kernel`.
    pub(crate) fn new(kernel: &CubicSpline, (nu, nu_boundary): (Real, Real), rho0: Real, dt: Real) -> Self {
        let h = kernel.support();
        Self {
            dt,
            coef: 10.0 * rho0 * nu,
            boundary_coef: 10.0 * nu_boundary,
            eps: FRICTION_EPS * h * h,
            periodic: None,
        }
    }
}

/// What the operator reads per step: the pairs, positions (16-byte), densities and the boundary blocks.
#[derive(Clone, Copy)]
pub(crate) struct System<'a> {
    pub op: ViscousOperator,
    /// Fluid pairs with m∇Wᵢⱼ (kg/m⁴).
    pub pairs: Pairs<'a>,
    /// Positions (m), in the pairs' particle order.
    pub x: &'a [Vec3A],
    /// Densities ρᵢ (kg/m³).
    pub rho: &'a [Real],
    /// The boundary's acceleration block Bᵢ (1/s): its friction is Bᵢ vᵢ (+ a constant for moving solids).
    pub boundary: &'a [Mat3],
}

impl System<'_> {
    /// Σⱼ Aᵢⱼ (vᵢ − vⱼ) + Bᵢ vᵢ: the viscous acceleration (m/s²) of particle i for velocities `v` (eq. 14).
    #[inline]
    fn laplacian(&self, i: usize, v: &[Vec3]) -> Vec3 {
        let (xi, vi) = (splat3(Vec3::from(self.x[i])), splat3(v[i]));
        let inv_rho_i = self.op.coef / self.rho[i];
        let mut acc = [f32x4::ZERO; 3];
        self.pairs.for_each(i, |b| {
            let xij = sub3(xi, b.gather_vec3a(self.x));
            let xij = match &self.op.periodic {
                Some(p) => p.wrap_lanes(xij),
                None => xij,
            };
            let vij = sub3(vi, b.gather_vec3(v));
            let r2 = xij[0] * xij[0] + xij[1] * xij[1] + xij[2] * xij[2];
            let dot = vij[0] * xij[0] + vij[1] * xij[1] + vij[2] * xij[2];
            let rho_j = b.gather(|j| self.rho[j]);
            let s = dot * f32x4::splat(inv_rho_i) / (rho_j * (r2 + f32x4::splat(self.op.eps)));
            for (a, g) in acc.iter_mut().zip(b.grad) {
                *a += s * g;
            }
        });
        lanes_sum(acc) + self.boundary[i] * v[i]
    }

    /// (A v)ᵢ = vᵢ − Δt (Lv)ᵢ, the backward-Euler system matrix applied to `v` (m/s).
    #[inline]
    pub(crate) fn apply(&self, i: usize, v: &[Vec3]) -> Vec3 {
        v[i] - self.op.dt * self.laplacian(i, v)
    }

    /// The diagonal 3×3 block of A for particle i: I − Δt (Σⱼ Aᵢⱼ + Bᵢ) (the block-Jacobi preconditioner).
    pub(crate) fn diagonal(&self, i: usize) -> Mat3 {
        let xi = splat3(Vec3::from(self.x[i]));
        let inv_rho_i = self.op.coef / self.rho[i];
        let mut m = [[f32x4::ZERO; 3]; 3];
        self.pairs.for_each(i, |b| {
            let xij = sub3(xi, b.gather_vec3a(self.x));
            let xij = match &self.op.periodic {
                Some(p) => p.wrap_lanes(xij),
                None => xij,
            };
            let r2 = xij[0] * xij[0] + xij[1] * xij[1] + xij[2] * xij[2];
            let s = f32x4::splat(inv_rho_i) / (b.gather(|j| self.rho[j]) * (r2 + f32x4::splat(self.op.eps)));
            // Column c of ∇W xᵀ is ∇W x_c.
            for (col, xc) in m.iter_mut().zip(xij) {
                for (e, g) in col.iter_mut().zip(b.grad) {
                    *e += s * xc * g;
                }
            }
        });
        let l = Mat3::from_cols(lanes_sum(m[0]), lanes_sum(m[1]), lanes_sum(m[2])) + self.boundary[i];
        Mat3::IDENTITY - self.op.dt * l
    }
}

/// The boundary's block Bᵢ (1/s) and constant cᵢ (m/s²) at `xi` for density `rho_i`: its friction acceleration
/// Bᵢ vᵢ + cᵢ, the explicit path's [`super::nonpressure::NonPressureTerms::finish`] written as a matrix. Also
/// returns the static walls' share of Bᵢ (for the wall-friction impulse).
pub(crate) fn boundary_block(
    op: &ViscousOperator,
    (xi, rho_i): (Vec3, Real),
    walls: (&BoundaryParticles, &MovingBoundary),
    kernel: &CubicSpline,
) -> (Mat3, Vec3, Mat3) {
    if op.boundary_coef <= 0.0 {
        return (Mat3::ZERO, Vec3::ZERO, Mat3::ZERO);
    }
    let (boundary, moving) = walls;
    let s = op.boundary_coef / rho_i;
    // The friction sum is linear in v: its columns are the sums for the unit vectors.
    let column = |e: Vec3| s * boundary.friction_sum(xi, e, kernel);
    let statics = Mat3::from_cols(column(Vec3::X), column(Vec3::Y), column(Vec3::Z));
    let (mut block, mut constant) = (statics, Vec3::ZERO);
    if !moving.is_empty() {
        moving.grid.for_each_within(xi, kernel.support(), |b, xb| {
            let b = b as usize;
            if moving.solids[moving.solid_of[b] as usize].no_slip {
                let xib = xi - xb;
                let beta = crate::boundary::morris::beta(xi, xb, moving.frames[b]);
                let c = s * moving.psi[b] * beta / (xib.length_squared() + op.eps);
                let k = Mat3::from_cols(xib.x * kernel.grad(xib), xib.y * kernel.grad(xib), xib.z * kernel.grad(xib));
                block += c * k;
                constant -= c * (k * moving.velocities[b]);
            }
        });
    }
    (block, constant, statics)
}

/// The outcome of one solve.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct SolveReport {
    /// CG iterations made.
    pub iterations: u32,
    /// Final relative residual |b − A v*| / |b|.
    pub residual: Real,
}

/// The conjugate-gradient buffers, kept between steps (they allocate only when the fluid grows).
#[derive(Debug, Default)]
pub(crate) struct Cg {
    r: Vec<Vec3>,
    z: Vec<Vec3>,
    p: Vec<Vec3>,
    q: Vec<Vec3>,
    inv_diag: Vec<Mat3>,
    partials: Vec<f64>,
}

/// Σᵢ f(i) in fixed chunk order (bit-identical at any thread count).
fn dot_sum(n: usize, partials: &mut Vec<f64>, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    partials.resize(chunk_count(n), 0.0);
    partials.par_iter_mut().enumerate().for_each(|(c, s)| {
        *s = (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).sum();
    });
    ordered_sum(partials)
}

impl Cg {
    /// Solves A x = b for `x` (m/s, holding the initial guess on entry) by block-Jacobi preconditioned conjugate
    /// gradients until |b − A x| ≤ `tolerance` |b| or `max_iterations`.
    pub(crate) fn solve(
        &mut self,
        system: &System,
        b: &[Vec3],
        x: &mut [Vec3],
        (tolerance, max_iterations): (Real, u32),
    ) -> SolveReport {
        let n = b.len();
        let Self { r, z, p, q, inv_diag, partials } = self;
        for v in [&mut *r, &mut *z, &mut *p, &mut *q] {
            v.resize(n, Vec3::ZERO);
        }
        inv_diag.resize(n, Mat3::IDENTITY);
        inv_diag.par_iter_mut().enumerate().for_each(|(i, d)| {
            let m = system.diagonal(i);
            *d = if m.determinant().abs() > 1.0e-12 { m.inverse() } else { Mat3::IDENTITY };
        });
        let b_norm2 = dot_sum(n, partials, |i| b[i].length_squared() as f64);
        if b_norm2 == 0.0 {
            x.par_iter_mut().for_each(|v| *v = Vec3::ZERO);
            return SolveReport::default();
        }
        let goal = (tolerance as f64).powi(2) * b_norm2;
        // r = b − A x, z = M⁻¹ r, p = z.
        r.par_iter_mut().enumerate().for_each(|(i, r)| *r = b[i] - system.apply(i, x));
        z.par_iter_mut().zip(p.par_iter_mut()).enumerate().for_each(|(i, (z, p))| {
            *z = inv_diag[i] * r[i];
            *p = *z;
        });
        let mut rz = dot_sum(n, partials, |i| r[i].dot(z[i]) as f64);
        let mut r2 = dot_sum(n, partials, |i| r[i].length_squared() as f64);
        let mut iterations = 0;
        while r2 > goal && iterations < max_iterations {
            q.par_iter_mut().enumerate().for_each(|(i, q)| *q = system.apply(i, p));
            let pq = dot_sum(n, partials, |i| p[i].dot(q[i]) as f64);
            if pq <= 0.0 || !pq.is_finite() {
                break;
            }
            let alpha = (rz / pq) as Real;
            x.par_iter_mut().zip(r.par_iter_mut()).enumerate().for_each(|(i, (x, r))| {
                *x += alpha * p[i];
                *r -= alpha * q[i];
            });
            iterations += 1;
            r2 = dot_sum(n, partials, |i| r[i].length_squared() as f64);
            if r2 <= goal {
                break;
            }
            z.par_iter_mut().enumerate().for_each(|(i, z)| *z = inv_diag[i] * r[i]);
            let rz_new = dot_sum(n, partials, |i| r[i].dot(z[i]) as f64);
            let beta = (rz_new / rz) as Real;
            rz = rz_new;
            p.par_iter_mut().zip(z.par_iter()).for_each(|(p, z)| *p = *z + beta * *p);
        }
        SolveReport { iterations, residual: (r2 / b_norm2).sqrt() as Real }
    }
}

/// The implicit viscosity of one DFSPH world: the per-particle warm start and the buffers of the solve.
#[derive(Debug, Default)]
pub(crate) struct ImplicitViscosity {
    /// v* − b of the previous step (m/s; b the right-hand side), the warm start; empty until the first solve.
    pub(crate) warm: Vec<Vec3>,
    rhs: Vec<Vec3>,
    solution: Vec<Vec3>,
    boundary: Vec<Mat3>,
    walls: Vec<Mat3>,
    cg: Cg,
}

/// What one step hands the implicit solve.
pub(crate) struct StepInput<'a> {
    pub op: ViscousOperator,
    pub pairs: Pairs<'a>,
    pub x: &'a [Vec3A],
    pub positions: &'a [Vec3],
    pub rho: &'a [Real],
    pub velocities: &'a [Vec3],
    pub walls: (&'a BoundaryParticles, &'a MovingBoundary),
    pub kernel: &'a CubicSpline,
}

impl ImplicitViscosity {
    /// Solves the backward-Euler system for this step with the other non-pressure `accelerations` (m/s²) in its
    /// right-hand side and sets them to (v* − v)/Δt. Returns the solve's report
    /// and Σᵢ of the static walls' friction accelerations Bᵢ v*ᵢ (m/s², for the wall-friction impulse).
    pub(crate) fn step(
        &mut self,
        input: StepInput,
        accelerations: &mut [Vec3],
        (tolerance, max_iterations): (Real, u32),
    ) -> (SolveReport, Vec3) {
        let StepInput { op, pairs, x, positions, rho, velocities: v, walls, kernel } = input;
        let n = v.len();
        self.warm.resize(n, Vec3::ZERO);
        for buf in [&mut self.rhs, &mut self.solution] {
            buf.resize(n, Vec3::ZERO);
        }
        self.boundary.resize(n, Mat3::ZERO);
        self.walls.resize(n, Mat3::ZERO);
        // The boundary blocks and the right-hand side b = v + Δt (a + c): the velocity the other non-pressure
        // accelerations a predict (gravity included), c from moving solids' velocities.
        let dt = op.dt;
        let other = &*accelerations;
        (&mut self.boundary, &mut self.walls, &mut self.rhs).into_par_iter().enumerate().for_each(
            |(i, (block, wall, b))| {
                let (m, c, s) = boundary_block(&op, (positions[i], rho[i]), walls, kernel);
                (*block, *wall, *b) = (m, s, v[i] + dt * (other[i] + c));
            },
        );
        let rhs = &self.rhs;
        self.solution.par_iter_mut().enumerate().for_each(|(i, s)| *s = rhs[i] + self.warm[i]);
        let system = System { op, pairs, x, rho, boundary: &self.boundary };
        let report = self.cg.solve(&system, &self.rhs, &mut self.solution, (tolerance, max_iterations));
        let (solution, rhs, inv_dt) = (&self.solution, &self.rhs, 1.0 / dt);
        // v* holds every non-pressure change of the step: the acceleration becomes (v* − v)/Δt.
        self.warm.par_iter_mut().zip(accelerations.par_iter_mut()).enumerate().for_each(|(i, (w, a))| {
            *w = solution[i] - rhs[i];
            *a = inv_dt * (solution[i] - v[i]);
        });
        let wall_friction = super::chunked::chunked_vec3_sum(n, &mut Vec::new(), |i| self.walls[i] * solution[i]);
        (report, wall_friction)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Aabb;
    use crate::PairGradients;
    use crate::neighbors::{NeighborLists, UniformGrid};
    use crate::solver::nonpressure::lattice_shear_response;
    use crate::solver::pair_blocks::{PairBlocks, PairContext};

    const R: Real = 0.01;
    const RHO0: Real = 1000.0;
    /// Lattice points per axis (spacing 2r): the middle 5³ have full neighbourhoods (h = 2 spacings).
    const SIDE: usize = 9;

    /// The pairs of a cubic lattice, their positions and densities ρ₀ (kg/m³).
    fn lattice() -> (Lattice, Vec<Vec3>, Vec<Vec3A>, CubicSpline) {
        let kernel = CubicSpline::new(4.0 * R);
        let d = 2.0 * R;
        let side = SIDE as i32;
        let points: Vec<Vec3> = (0..side)
            .flat_map(|i| {
                (0..side).flat_map(move |j| (0..side).map(move |k| Vec3::new(i as Real, j as Real, k as Real)))
            })
            .map(|p| p * d)
            .collect();
        let domain = Aabb::new(Vec3::splat(-d), Vec3::splat(SIDE as Real * d));
        let mut grid = UniformGrid::new(domain, kernel.support());
        grid.rebuild(&points);
        let mut lists = NeighborLists::new();
        lists.rebuild(&grid, &points, kernel.support(), true);
        let mass = RHO0 / crate::solver::muller2003::lattice_sum(R, kernel.support(), |r2| kernel.w(r2.sqrt()));
        let x: Vec<Vec3A> = points.iter().map(|&p| p.into()).collect();
        let mut pairs = PairBlocks::default();
        pairs.lay_out(&lists, PairGradients::Cached);
        let (offsets, blocks) = pairs.parts_mut();
        for i in 0..points.len() {
            let mine = &mut blocks[offsets[i] as usize..offsets[i + 1] as usize];
            crate::solver::pair_blocks::fill(mine, (i, lists.of(i)), &x, (&kernel, mass), None, None);
        }
        (Lattice { pairs, lists, x: x.clone(), kernel, mass }, points, x, kernel)
    }

    /// The lattice's cached pair blocks and what recomputing them needs.
    struct Lattice {
        pairs: PairBlocks,
        lists: NeighborLists,
        x: Vec<Vec3A>,
        kernel: CubicSpline,
        mass: Real,
    }

    impl Lattice {
        fn view(&self) -> Pairs<'_> {
            let context =
                PairContext { lists: &self.lists, x: &self.x, kernel: self.kernel, mass: self.mass, periodic: None };
            self.pairs.view(context)
        }
    }

    fn interior(p: Vec3) -> bool {
        let d = 2.0 * R;
        let k = (p / d).round();
        k.min_element() >= 2.0 && k.max_element() <= (SIDE - 3) as Real
    }

    #[test]
    fn the_operator_gives_zero_for_a_linear_field_and_nu_for_a_shear_curvature() {
        let (pairs, points, x, kernel) = lattice();
        let n = points.len();
        let (rho, boundary) = (vec![RHO0; n], vec![Mat3::ZERO; n]);
        let nu = 0.05;
        let scaled = nu / lattice_shear_response(&kernel, R);
        let op = ViscousOperator::new(&kernel, (scaled, 0.0), RHO0, 0.01);
        let system = System { op, pairs: pairs.view(), x: &x, rho: &rho, boundary: &boundary };
        // v = G x + c: ∇²v = 0, the pairs cancel in mirror pairs on the lattice interior.
        let g = Mat3::from_cols(Vec3::new(1.0, -2.0, 0.5), Vec3::new(3.0, 0.2, -1.0), Vec3::new(-0.7, 0.4, 2.0));
        let linear: Vec<Vec3> = points.iter().map(|&p| g * p + Vec3::new(0.3, -0.1, 2.0)).collect();
        // v = (y²/2, 0, 0): ν ∇²v = (ν, 0, 0) with the lattice calibration (the explicit path's).
        let shear: Vec<Vec3> = points.iter().map(|&p| Vec3::new(0.5 * p.y * p.y, 0.0, 0.0)).collect();
        let mut checked = 0;
        for i in (0..n).filter(|&i| interior(points[i])) {
            let a = system.laplacian(i, &linear);
            assert!(a.length() < 1.0e-4 * nu * g.x_axis.length() / (2.0 * R), "linear field at {i}: {a}");
            let a = system.laplacian(i, &shear);
            assert!((a - Vec3::new(nu, 0.0, 0.0)).length() < 1.0e-3 * nu, "shear curvature at {i}: {a}, ν = {nu}");
            checked += 1;
        }
        assert_eq!(checked, 125);
    }

    /// A reproducible pseudo-random vector field (m/s).
    fn random_field(n: usize, seed: u64) -> Vec<Vec3> {
        let mut s = seed;
        let mut next = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 40) as Real / (1u64 << 24) as Real) * 2.0 - 1.0
        };
        (0..n).map(|_| Vec3::new(next(), next(), next())).collect()
    }

    #[test]
    fn cg_converges_on_a_random_right_hand_side() {
        let (pairs, points, x, kernel) = lattice();
        let n = points.len();
        // Densities vary (±5 %) and a wall-like block on some particles: the matrix stays SPD.
        let rho: Vec<Real> = random_field(n, 7).iter().map(|r| RHO0 * (1.0 + 0.05 * r.x)).collect();
        let boundary: Vec<Mat3> = points
            .iter()
            .map(|p| if p.y < 2.5 * R { Mat3::from_diagonal(Vec3::new(-30.0, -10.0, -30.0)) } else { Mat3::ZERO })
            .collect();
        // Δt ν / Δx² = 1.25: far past the explicit limit 0.1.
        let op = ViscousOperator::new(&kernel, (0.05, 0.0), RHO0, 0.01);
        let system = System { op, pairs: pairs.view(), x: &x, rho: &rho, boundary: &boundary };
        let b = random_field(n, 11);
        let mut v = vec![Vec3::ZERO; n];
        let tolerance = 1.0e-4;
        let report = Cg::default().solve(&system, &b, &mut v, (tolerance, 200));
        assert!(report.iterations > 1 && report.iterations < 200, "{report:?}");
        // The true residual, recomputed (not CG's recurrence).
        let (mut r2, mut b2) = (0.0f64, 0.0f64);
        for (i, bi) in b.iter().enumerate() {
            r2 += (*bi - system.apply(i, &v)).length_squared() as f64;
            b2 += bi.length_squared() as f64;
        }
        let residual = (r2 / b2).sqrt();
        assert!(residual < 2.0 * tolerance as f64, "true residual {residual}, {report:?}");
    }

    #[test]
    fn a_vanishing_viscosity_returns_the_input_velocity() {
        let (pairs, points, x, kernel) = lattice();
        let n = points.len();
        let (rho, boundary) = (vec![RHO0; n], vec![Mat3::ZERO; n]);
        let op = ViscousOperator::new(&kernel, (1.0e-12, 0.0), RHO0, 0.01);
        let system = System { op, pairs: pairs.view(), x: &x, rho: &rho, boundary: &boundary };
        let b = random_field(n, 3);
        // A poor initial guess (the warm start of another step).
        let mut v = random_field(n, 5);
        let report = Cg::default().solve(&system, &b, &mut v, (1.0e-5, 50));
        assert!(report.iterations <= 2, "{report:?}");
        let worst = v.iter().zip(&b).map(|(v, b)| (*v - *b).length()).fold(0.0, Real::max);
        assert!(worst < 1.0e-5, "|v* − v| up to {worst}");
    }
}
