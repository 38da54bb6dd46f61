//! Two-way rigid–fluid coupling after Akinci et al. 2012 ("Versatile Rigid-Fluid Coupling for Incompressible
//! SPH", ACM TOG 31(4), Section 5): the pressure force a fluid particle receives from a body's boundary particle
//! b acts on b with the opposite sign, and the body sums these into a force and a torque about its centre of mass.
//!
//! In DFSPH terms: both solves change vᵢ by −Δt κ̃ᵢ ψᵦ ∇Wᵢᵦ through boundary particle b, so b receives the
//! impulse m Δt κ̃ᵢ ψᵦ ∇Wᵢᵦ (κ̃ᵢ summed over warm start and iterations). No-slip bodies also receive the reaction
//! to the wall friction their particles exert on the fluid ([`friction_impulses`]), so the exchange conserves
//! momentum. The body then integrates with these impulses spread over the step, gravity, and penalty contacts against the static boundary (container walls and
//! static solids) and the other moving solids, in sub-steps.

use crate::boundary::BoundaryParticles;
use crate::boundary::moving::{Driver, MovingBoundary};
use crate::kernels::CubicSpline;
use crate::solver::chunked::CHUNK;
use crate::{Aabb, Real, Vec3};
use rayon::prelude::*;

/// Contact stiffness per particle pair, as an acceleration per metre of overlap of the body's mass share m/N
/// (1/s²). With ~0.3 contact pairs per body particle resting on a wall the overlap under 1 g is ~0.2 mm.
pub(crate) const CONTACT_STIFFNESS: Real = 2.0e5;

/// Contact damping per particle pair, an acceleration per m/s of normal approach speed (1/s): near critical
/// for the stiffness above.
pub(crate) const CONTACT_DAMPING: Real = 900.0;

/// Rigid-body sub-steps per fluid step (at least): the contact period is ~25 ms, the fluid step ≤ 2 ms.
const MIN_SUBSTEPS: u32 = 4;

/// The κ̃ᵢ the two solves applied this step, with their step lengths.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Impulses<'a> {
    /// Fluid particle mass (kg).
    pub mass: Real,
    /// Step length (s) and total κ̃ᵢ of the divergence solve.
    pub divergence: (Real, &'a [Real]),
    /// Step length (s) and total κ̃ᵢ of the constant-density solve.
    pub pressure: (Real, &'a [Real]),
}

/// What the bodies need from the solver.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CouplingInput<'a> {
    /// The applied pressure stiffnesses.
    pub impulses: Impulses<'a>,
    /// The solver's kernel.
    pub kernel: &'a CubicSpline,
}

/// Impulse (N·s) and angular impulse (N·m·s) of the fluid's pressure on every moving solid, from the fluid
/// positions `x` (m): about the centre of mass for rigid bodies, about the world origin for kinematic solids.
/// Fluid particles for which `near(i)` is false (no moving boundary neighbour) are skipped.
pub(crate) fn fluid_impulses(
    moving: &MovingBoundary,
    x: &[Vec3],
    input: &CouplingInput,
    near: impl Fn(usize) -> bool + Sync,
) -> Vec<(Vec3, Vec3)> {
    let n = moving.solids.len();
    let imp = input.impulses;
    let centres: Vec<Vec3> = moving.solids.iter().map(|s| s.body().map_or(Vec3::ZERO, |b| b.position)).collect();
    let h = input.kernel.support();
    let chunk = |range: std::ops::Range<usize>| {
        let mut acc = vec![(Vec3::ZERO, Vec3::ZERO); n];
        for i in range {
            if !near(i) {
                continue;
            }
            let c = imp.mass * (imp.divergence.0 * imp.divergence.1[i] + imp.pressure.0 * imp.pressure.1[i]);
            if c == 0.0 {
                continue;
            }
            moving.grid.for_each_within(x[i], h, |b, xb| {
                let k = moving.solid_of[b as usize] as usize;
                let j = (c * moving.psi[b as usize]) * input.kernel.grad(x[i] - xb);
                acc[k].0 += j;
                acc[k].1 += (xb - centres[k]).cross(j);
            });
        }
        acc
    };
    sum_in_chunks(x.len(), n, chunk)
}

/// The fluid's impulse (N·s) and angular impulse (N·m·s) on every moving solid (about the centre of mass for rigid
/// bodies, the world origin for kinematic solids, as the CPU solver sums them), summed from the impulse on each of their
/// boundary particles, for a solver that reduces those itself (the GPU's): `per_particle` holds (b, Jᵦ), b the
/// index into `moving`'s particles and Jᵦ = Σᵢ m (Δt_div κ̃ᵢᵛ + Δt κ̃ᵢ) ψᵦ ∇Wᵢᵦ (Akinci et al. 2012, §5), added in
/// the order given.
pub fn impulses_from_boundary_particles(moving: &MovingBoundary, per_particle: &[(u32, Vec3)]) -> Vec<(Vec3, Vec3)> {
    let centres: Vec<Vec3> = moving.solids.iter().map(|s| s.body().map_or(Vec3::ZERO, |b| b.position)).collect();
    let mut total = vec![(Vec3::ZERO, Vec3::ZERO); moving.solids.len()];
    for &(b, j) in per_particle {
        let k = moving.solid_of[b as usize] as usize;
        total[k].0 += j;
        total[k].1 += (moving.positions[b as usize] - centres[k]).cross(j);
    }
    total
}

/// The CPU DFSPH solver's rigid-body step for other crates' solvers: every dynamic body of `moving` over `dt` (s)
/// with the fluid impulses its solids hold, gravity and the contacts with `boundary`.
pub fn advance_free_bodies(
    moving: &mut MovingBoundary,
    boundary: &BoundaryParticles,
    gravity: Vec3,
    dt: Real,
    radius: Real,
) {
    advance_bodies(moving, boundary, gravity, dt, radius);
}

/// Runs `chunk` over fixed chunks of `particles` in parallel and adds its per-solid results in chunk order: the
/// sum does not depend on the thread count or scheduling.
fn sum_in_chunks(
    particles: usize,
    solids: usize,
    chunk: impl Fn(std::ops::Range<usize>) -> Vec<(Vec3, Vec3)> + Sync,
) -> Vec<(Vec3, Vec3)> {
    let partials: Vec<Vec<(Vec3, Vec3)>> = (0..particles.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| chunk(c * CHUNK..((c + 1) * CHUNK).min(particles)))
        .collect();
    let mut total = vec![(Vec3::ZERO, Vec3::ZERO); solids];
    for part in partials {
        for (t, p) in total.iter_mut().zip(part) {
            t.0 += p.0;
            t.1 += p.1;
        }
    }
    total
}

/// The fluid state friction needs: positions (m), velocities (m/s) and densities (kg/m³) before this step's
/// non-pressure update, and the particle mass (kg).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FluidState<'a> {
    /// Positions (m).
    pub x: &'a [Vec3],
    /// Velocities (m/s).
    pub v: &'a [Vec3],
    /// Densities (kg/m³).
    pub rho: &'a [Real],
    /// Particle mass (kg).
    pub mass: Real,
}

/// Impulse (N·s) and angular impulse (N·m·s, about the same points as [`fluid_impulses`]) of the wall friction
/// of the fluid on every no-slip rigid body (zero for the other solids) during a step of `dt` (s): the reaction to the friction
/// acceleration the fluid gets from each of its particles b in `NonPressure` (Koschier et al. 2019, Sec. 5.1
/// with ψᵦ/ρᵢ as the weight): aᵢ = 10 ν_b Σᵦ (ψᵦ/ρᵢ) (vᵢᵦ·xᵢᵦ)/(|xᵢᵦ|² + 0.01 h²) ∇Wᵢᵦ, so b receives −m Δt aᵢᵦ.
/// `boundary_viscosity` is ν_b (m²/s); particles with `near(i)` false are skipped.
pub(crate) fn friction_impulses(
    moving: &MovingBoundary,
    fluid: FluidState,
    kernel: &CubicSpline,
    boundary_viscosity: Real,
    dt: Real,
    near: impl Fn(usize) -> bool + Sync,
) -> Vec<(Vec3, Vec3)> {
    let n = moving.solids.len();
    let centres: Vec<Vec3> = moving.solids.iter().map(|s| s.body().map_or(Vec3::ZERO, |b| b.position)).collect();
    let h = kernel.support();
    let eps = 0.01 * h * h;
    let bvisc = 10.0 * boundary_viscosity;
    let feels: Vec<bool> = moving.solids.iter().map(|s| s.no_slip && s.body().is_some()).collect();
    let chunk = |range: std::ops::Range<usize>| {
        let mut acc = vec![(Vec3::ZERO, Vec3::ZERO); n];
        for i in range {
            if !near(i) {
                continue;
            }
            let (xi, vi) = (fluid.x[i], fluid.v[i]);
            let scale = -fluid.mass * dt * bvisc / fluid.rho[i];
            moving.grid.for_each_within(xi, h, |b, xb| {
                let b = b as usize;
                let k = moving.solid_of[b] as usize;
                if feels[k] {
                    let (xib, vib) = (xi - xb, vi - moving.velocities[b]);
                    let beta = crate::boundary::morris::beta(xi, xb, moving.frames[b]);
                    let c = scale * moving.psi[b] * beta * vib.dot(xib) / (xib.length_squared() + eps);
                    let j = c * kernel.grad(xib);
                    acc[k].0 += j;
                    acc[k].1 += (xb - centres[k]).cross(j);
                }
            });
        }
        acc
    };
    sum_in_chunks(fluid.x.len(), n, chunk)
}

/// The static boundary that penalty contacts push the bodies away from: the SPH solvers' boundary particles
/// (and volume maps), or the grid solver's signed distance of the container and the static solids.
pub(crate) trait ContactWalls: Sync {
    /// Calls `f` with every static wall point a body particle at `x` (m) touches: within a particle diameter
    /// 2 `radius` (m) of it.
    fn for_each_wall_point(&self, x: Vec3, radius: Real, f: &mut dyn FnMut(Vec3));
}

impl ContactWalls for BoundaryParticles {
    fn for_each_wall_point(&self, xb: Vec3, radius: Real, f: &mut dyn FnMut(Vec3)) {
        self.grid.for_each_within(xb, 2.0 * radius, |_, xs| f(xs));
        // Volume-map solids: a wall particle one radius below the surface.
        self.maps().for_each_sample(xb, |s| {
            if s.normal != Vec3::ZERO && s.distance < radius {
                f(xb - (s.distance + radius) * s.normal);
            }
        });
    }
}

/// Penalty contact force and torque (N, N·m) on dynamic solid `k`: a damped spring between each of its
/// particles and every static boundary particle or particle of another solid closer than a particle diameter.
/// Returns the total force, its torque about the centre of mass and the part of the force from the static
/// boundary. `placed` holds the bounds of every solid's particles in the moving grid: the other solids are
/// searched only when one of them comes within 1.5 d of this body (the search over the body's own particles
/// is what costs; skipping it changes no sum).
fn contact_force<W: ContactWalls + ?Sized>(
    moving: &MovingBoundary,
    k: usize,
    boundary: &W,
    radius: Real,
    placed: &[Option<Aabb>],
) -> [Vec3; 3] {
    let s = &moving.solids[k];
    let Driver::Dynamic { body, initial_com, .. } = &s.driver else {
        return [Vec3::ZERO; 3];
    };
    let d = 2.0 * radius;
    let world = |x0: Vec3| body.orientation * (x0 - *initial_com) + body.position;
    let own = moving.initial[s.range.clone()].iter().fold(None::<Aabb>, |b, &x0| {
        let x = world(x0);
        Some(b.map_or(Aabb::new(x, x), |b| Aabb::new(b.min.min(x), b.max.max(x))))
    });
    let near_other = own.is_some_and(|own| {
        let own = own.expanded(1.5 * d);
        placed
            .iter()
            .enumerate()
            .any(|(j, b)| j != k && b.is_some_and(|b| own.min.cmple(b.max).all() && own.max.cmpge(b.min).all()))
    });
    let share = |solid: usize| {
        let other = &moving.solids[solid];
        let own = body.mass / s.range.len() as Real;
        other.body().map_or(own, |o| own.min(o.mass / other.range.len() as Real))
    };
    let spring = |xb: Vec3, vb: Vec3, xs: Vec3, vs: Vec3, scale: Real| -> Vec3 {
        let r = xb - xs;
        let dist = r.length();
        if dist >= d || dist < 1e-9 {
            return Vec3::ZERO;
        }
        let n = r / dist;
        let f = CONTACT_STIFFNESS * (d - dist) - CONTACT_DAMPING * (vb - vs).dot(n);
        scale * f.max(0.0) * n
    };
    let own_share = body.mass / s.range.len() as Real;
    moving.initial[s.range.clone()]
        .par_iter()
        .map(|&x0| {
            let xb = world(x0);
            let vb = body.point_velocity(xb);
            let mut walls = Vec3::ZERO;
            boundary.for_each_wall_point(xb, radius, &mut |xs| walls += spring(xb, vb, xs, Vec3::ZERO, own_share));
            let mut f = walls;
            if near_other {
                moving.grid.for_each_within(xb, d * 1.5, |j, xs| {
                    let other = moving.solid_of[j as usize] as usize;
                    if other != k {
                        f += spring(xb, vb, xs, moving.velocities[j as usize], share(other));
                    }
                });
            }
            [f, (xb - body.position).cross(f), walls]
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold([Vec3::ZERO; 3], |a, b| [a[0] + b[0], a[1] + b[1], a[2] + b[2]])
}

/// Stabilisation of light bodies in the fluid: the fluid's impulse is computed as if the body did not move
/// during the solves (explicit coupling), which overshoots when the body is lighter than the fluid it pushes (the
/// added-mass instability). While a body touches the fluid, all forces on it are scaled by
/// min(1, 2 m / (ρ₀ V)): bodies of density ≥ ρ₀/2 are untouched; lighter ones respond as if their inertia were
/// that of half the displaced fluid. Equilibria (the floating draft) are unchanged, the approach to them slower.
pub(crate) fn light_body_relaxation(mass: Real, displaced_mass: Real) -> Real {
    (2.0 * mass / displaced_mass).min(1.0)
}

/// Advances every dynamic body by `dt` (s): the fluid's impulses of this step (`fluid_impulse` and
/// `fluid_angular_impulse` of each solid, spread evenly over the step), gravity and penalty contacts, in
/// sub-steps short enough that no body moves more than a fifth of a particle radius per sub-step. Kinematic
/// solids are untouched.
pub(crate) fn advance_bodies(
    moving: &mut MovingBoundary,
    boundary: &BoundaryParticles,
    gravity: Vec3,
    dt: Real,
    radius: Real,
) {
    advance_bodies_with(moving, boundary, gravity, dt, radius, true);
}

/// [`advance_bodies`] against any static boundary; `relax` applies [`light_body_relaxation`] (the explicit
/// coupling's stabilisation; an implicit coupling, whose fluid impulse already holds the added mass, passes false).
pub(crate) fn advance_bodies_with<W: ContactWalls + ?Sized>(
    moving: &mut MovingBoundary,
    boundary: &W,
    gravity: Vec3,
    dt: Real,
    radius: Real,
    relax: bool,
) {
    let impulses: Vec<(Vec3, Vec3)> =
        moving.solids.iter().map(|s| (s.fluid_impulse, s.fluid_angular_impulse)).collect();
    let fastest =
        moving.solids.iter().filter_map(|s| s.body()).map(|b| b.linear_velocity.length()).fold(0.0, Real::max);
    let substeps = MIN_SUBSTEPS.max((fastest * dt / (0.2 * radius)).ceil() as u32).min(64);
    let h = dt / substeps as Real;
    let placed: Vec<Option<Aabb>> =
        moving.solids.iter().map(|s| Aabb::from_points(&moving.positions[s.range.clone()])).collect();
    for s in &mut moving.solids {
        if let Driver::Dynamic { wall_impulse, .. } = &mut s.driver {
            *wall_impulse = Vec3::ZERO;
        }
    }
    for _ in 0..substeps {
        let contacts: Vec<[Vec3; 3]> =
            (0..moving.solids.len()).map(|k| contact_force(moving, k, boundary, radius, &placed)).collect();
        for (k, s) in moving.solids.iter_mut().enumerate() {
            if let Driver::Dynamic { body, displaced_mass, wall_impulse, .. } = &mut s.driver {
                let scale = if !relax || impulses[k].0 == Vec3::ZERO {
                    1.0
                } else {
                    light_body_relaxation(body.mass, *displaced_mass)
                };
                let force = impulses[k].0 / dt + body.mass * gravity + contacts[k][0];
                let torque = impulses[k].1 / dt + contacts[k][1];
                body.integrate(scale * force, scale * torque, h);
                *wall_impulse += (scale * h) * contacts[k][2];
            }
        }
    }
}

/// Impulse (N·s) and angular impulse about the world origin (N·m·s) of the fluid on every static solid of
/// `boundary` during a step, in the order of the solids it was built from: the reaction to the pressure
/// impulses of both solves when `pressure` is given (Akinci et al. 2012, Section 5, as [`fluid_impulses`]) and
/// to the wall friction when `friction` = (fluid state before the constant-density solve, ν_b (m²/s), Δt (s))
/// is (as [`friction_impulses`] with vᵦ = 0). Fluid particles with `near(i)` false are skipped.
pub(crate) fn static_solid_impulses(
    boundary: &BoundaryParticles,
    x: &[Vec3],
    kernel: &CubicSpline,
    pressure: Option<Impulses>,
    friction: Option<(FluidState, Real, Real)>,
    near: impl Fn(usize) -> bool + Sync,
) -> Vec<(Vec3, Vec3)> {
    let n = boundary.solid_count();
    let h = kernel.support();
    let eps = crate::boundary::wall_tables::FRICTION_EPS * h * h;
    let chunk = |range: std::ops::Range<usize>| {
        let mut acc = vec![(Vec3::ZERO, Vec3::ZERO); n];
        for i in range {
            if !near(i) {
                continue;
            }
            let c = pressure.map_or(0.0, |imp| {
                imp.mass * (imp.divergence.0 * imp.divergence.1[i] + imp.pressure.0 * imp.pressure.1[i])
            });
            // The friction's reaction on b: −m Δt · 10 ν_b (ψᵦ/ρᵢ) (vᵢ·xᵢᵦ)/(|xᵢᵦ|² + ε h²) ∇Wᵢᵦ.
            let rub = friction.map(|(f, nu, dt)| (f.v[i], -f.mass * dt * 10.0 * nu / f.rho[i]));
            boundary.for_each_solid_particle_within(x[i], h, |k, psi, xb| {
                let xib = x[i] - xb;
                let grad = kernel.grad(xib);
                let mut j = (c * psi) * grad;
                if let Some((vi, scale)) = rub {
                    j += (scale * psi * vi.dot(xib) / (xib.length_squared() + eps)) * grad;
                }
                acc[k].0 += j;
                acc[k].1 += xb.cross(j);
            });
            // Volume-map solids: Σᵦ ψᵦ ∇Wᵢᵦ is ρ₀ ∇V and the friction sum ρ₀ F v, applied at the nearest surface point.
            boundary.maps().for_each_solid_map(x[i], |k, s, map, rho0| {
                let mut j = (c * rho0) * s.gradient;
                if let Some((vi, scale)) = rub {
                    j += (scale * rho0) * map.friction(x[i], vi, s);
                }
                acc[k].0 += j;
                acc[k].1 += (x[i] - s.distance * s.normal).cross(j);
            });
        }
        acc
    };
    sum_in_chunks(x.len(), n, chunk)
}
