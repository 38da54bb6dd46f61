//! The implicit viscosity of Weiler, Koschier, Brand & Bender 2018 (`solver::viscosity_weiler2018`, DFSPH's
//! `viscosity_solver = Implicit`) at honey-like kinematic viscosities ν = 0.05 m²/s with r = 0.01 m, where the
//! explicit Laplacian is stable only for Δt ≲ 0.1 (2r)²/ν = 8e-4 s:
//!
//! - a shear wave u = U sin(k y) in a fully periodic box decays as exp(−ν k² t) (the analytic solution of the
//!   diffusion equation), here at Δt = 12.5 × the explicit limit; the explicit path at the same Δt blows up;
//! - a falling honey block in a closed box with no-slip walls runs at the CFL step without blowing up, while the
//!   explicit path at a fixed step of 2.5 × its limit does;
//! - a one-particle-thick honey film on a no-slip floor does not creep into it (gravity in the solve's
//!   right-hand side; the regression of the floor-guard put-backs of an earlier honey_coil scene).
//!
//! The solver's unit tests (linear field → zero Laplacian, shear curvature → ν, CG on a random right-hand side,
//! ν → 0 returns the input) are in the solver file.

mod common;

use meniscus_sph::{Aabb, DfsphParams, FluidProperties, Real, SolverConfig, Vec3, ViscositySolver, World};

const R: Real = 0.01;
const NU: Real = 0.05;
const RHO0: Real = 1000.0;

/// The explicit diffusion limit 0.1 (2r)²/ν (s).
fn explicit_limit() -> Real {
    0.1 * (2.0 * R).powi(2) / NU
}

fn dfsph(viscosity_solver: ViscositySolver, boundary_viscosity: Real) -> SolverConfig {
    SolverConfig::Dfsph(DfsphParams { viscosity_solver, boundary_viscosity, ..DfsphParams::default() })
}

/// Shear wave: a box of 6 × 40 × 6 lattice spacings, periodic on every axis, no gravity.
const LAYERS: usize = 40;
const AMPLITUDE: Real = 0.01;
const WAVE_DT: Real = 0.01;
const WAVE_STEPS: usize = 40;

fn shear_wave(solver: ViscositySolver) -> World {
    let extent = Vec3::new(12.0 * R, 2.0 * R * LAYERS as Real, 12.0 * R);
    let container = Aabb::new(Vec3::ZERO, extent);
    let mut config = common::dfsph_config(R, container, vec![container]);
    config.periodic = [true; 3];
    config.gravity = Vec3::ZERO;
    config.fluid = FluidProperties { rest_density: RHO0, viscosity: NU, ..Default::default() };
    config.solver = dfsph(solver, 0.0);
    config.time_step.max_dt = WAVE_DT;
    config.time_step.min_dt = WAVE_DT;
    config.time_step.abort_speed = Some(10.0);
    let mut world = World::new(config).unwrap();
    let k = wave_number();
    let p = world.particles_mut();
    for (x, v) in p.positions.iter().zip(p.velocities.iter_mut()) {
        *v = Vec3::new(AMPLITUDE * (k * x.y).sin(), 0.0, 0.0);
    }
    world
}

fn wave_number() -> Real {
    2.0 * std::f32::consts::PI / (2.0 * R * LAYERS as Real)
}

/// The amplitude of the sin(k y) mode of uₓ (m/s): 2/N Σ uₓ sin(k y).
fn mode_amplitude(world: &World) -> f64 {
    let p = world.particles();
    let k = wave_number() as f64;
    let sum: f64 = p.positions.iter().zip(&p.velocities).map(|(x, v)| v.x as f64 * (k * x.y as f64).sin()).sum();
    2.0 * sum / p.len() as f64
}

#[test]
fn a_shear_wave_decays_at_the_analytic_rate_at_twelve_times_the_explicit_step() {
    assert!(WAVE_DT > 10.0 * explicit_limit(), "{WAVE_DT} vs {}", explicit_limit());
    let started = std::time::Instant::now();
    let mut world = shear_wave(ViscositySolver::IMPLICIT);
    let a0 = mode_amplitude(&world);
    let mut iterations = Vec::new();
    for _ in 0..WAVE_STEPS {
        let stats = world.step().expect("the implicit solve is stable");
        assert_eq!(stats.dt, WAVE_DT);
        iterations.push(world.last_solver_report().viscosity_iterations);
    }
    let t = world.time_f64();
    let k = wave_number() as f64;
    let rate = NU as f64 * k * k;
    let measured = mode_amplitude(&world) / a0;
    let exact = (-rate * t).exp();
    // Backward Euler's own decay of the mode, (1 + ν k² Δt)⁻ⁿ: the time discretisation's share of the error.
    let backward_euler = (1.0 + rate * WAVE_DT as f64).powi(WAVE_STEPS as i32).recip();
    let error = (measured - exact).abs() / exact;
    println!(
        "shear wave: Δt = {WAVE_DT} s = {:.0} × the explicit limit, t = {t:.3} s, amplitude ratio {measured:.4} vs \
         exact {exact:.4} (backward Euler {backward_euler:.4}), relative error {:.2} %, CG iterations per step {:?}, \
         {:.2} s",
        WAVE_DT / explicit_limit(),
        100.0 * error,
        iterations,
        started.elapsed().as_secs_f64()
    );
    // Stated tolerance: 10 % of the analytic amplitude after 1.2 e-folding times (backward Euler alone is 2 %
    // slow at this Δt); and the mode must have decayed (not, say, been frozen or amplified).
    assert!(error < 0.10, "amplitude ratio {measured} vs exact {exact}");
    assert!(measured < 0.5, "{measured}");
    assert!(iterations.iter().all(|&n| n > 0 && n < 100), "{iterations:?}");
    // Nothing but the x velocity: the other components stay at rounding level.
    let stray = world.particles().velocities.iter().map(|v| v.y.abs().max(v.z.abs())).fold(0.0, Real::max);
    assert!(stray < 1.0e-3 * AMPLITUDE, "stray velocity {stray}");
}

#[test]
fn the_explicit_viscosity_blows_up_on_the_same_shear_wave() {
    let mut world = shear_wave(ViscositySolver::Explicit);
    let a0 = mode_amplitude(&world);
    let mut worst = 0.0f64;
    for _ in 0..WAVE_STEPS {
        match world.step() {
            Ok(_) => worst = worst.max((mode_amplitude(&world) / a0).abs()),
            Err(_) => {
                worst = f64::INFINITY;
                break;
            }
        }
    }
    let v_max = world.particles().velocities.iter().map(|v| v.length()).fold(0.0, Real::max);
    println!("explicit shear wave at Δt = {WAVE_DT} s: largest amplitude ratio {worst:e}, v_max {v_max} m/s");
    // The exact solution only decays: a growing mode (or an aborted run) is the instability.
    assert!(worst > 10.0 || !v_max.is_finite() || v_max > 10.0 * AMPLITUDE, "{worst} {v_max}");
}

/// A 0.2 m cube of honey falling 0.1 m in a 0.4 m box with no-slip walls (ν_b = ν).
fn falling_block(solver: ViscositySolver, fixed_dt: Option<Real>) -> World {
    let container = Aabb::new(Vec3::ZERO, Vec3::splat(0.4));
    let block = Aabb::new(Vec3::new(0.1, 0.1, 0.1), Vec3::new(0.3, 0.3, 0.3));
    let mut config = common::dfsph_config(R, container, vec![block]);
    config.fluid = FluidProperties { rest_density: RHO0, viscosity: NU, ..Default::default() };
    config.solver = dfsph(solver, NU);
    config.time_step.max_dt = fixed_dt.unwrap_or(0.01);
    if let Some(dt) = fixed_dt {
        config.time_step.min_dt = dt;
    }
    config.time_step.abort_speed = Some(50.0);
    World::new(config).unwrap()
}

#[test]
fn a_falling_honey_block_is_stable_at_the_cfl_step() {
    let started = std::time::Instant::now();
    let mut world = falling_block(ViscositySolver::IMPLICIT, None);
    // Free fall from the block's top to the floor bounds every speed.
    let bound = (2.0 * 9.81 * 0.3 as Real).sqrt();
    let (mut min_dt, mut v_max, mut iterations, mut steps) = (Real::INFINITY, 0.0 as Real, 0u64, 0u64);
    let mut most = 0;
    while world.time() < 0.6 {
        let stats = world.step().expect("the implicit solve is stable");
        min_dt = min_dt.min(stats.dt);
        v_max = v_max.max(stats.max_speed);
        let n = world.last_solver_report().viscosity_iterations;
        (iterations, steps, most) = (iterations + n as u64, steps + 1, most.max(n));
    }
    let v_end = world.particles().velocities.iter().map(|v| v.length()).fold(0.0, Real::max);
    println!(
        "falling honey block ({} particles): {steps} steps to t = {:.2} s, smallest Δt {min_dt:.2e} s = {:.0} × the \
         explicit limit {:.1e} s, v_max {v_max:.3} m/s (free-fall bound {bound:.2}), v_max at the end {v_end:.3} m/s, \
         CG iterations {:.1} per step (at most {most}), {:.2} s",
        world.particle_count(),
        world.time(),
        min_dt / explicit_limit(),
        explicit_limit(),
        iterations as f64 / steps as f64,
        started.elapsed().as_secs_f64()
    );
    // The CFL step at the fall's ~1.4 m/s is 0.4 · 2r / v ≈ 6 ms: 7 × the explicit limit.
    assert!(min_dt > 5.0 * explicit_limit(), "Δt {min_dt} vs the explicit limit {}", explicit_limit());
    assert!(v_max < bound, "v_max {v_max} m/s");
    assert!(most < 100, "the CG hit its iteration limit");
    // By t = 0.6 s (0.75 viscous times L²/ν of the block) the honey lies on the floor, slowly spreading.
    assert!(v_end < 0.3, "v_max at the end {v_end}");
    let lowest = world.particles().positions.iter().map(|p| p.y).fold(Real::INFINITY, Real::min);
    assert!(lowest < 2.0 * R, "the block should have reached the floor: lowest particle at {lowest} m");
}

#[test]
fn the_explicit_viscosity_blows_up_in_the_falling_block_at_a_fixed_step() {
    // Δt = 2 ms: 25 × the explicit limit, below the CFL step of the fall (0.4 · 2r / 2.4 m/s = 3.3 ms).
    let dt = 0.002;
    let mut world = falling_block(ViscositySolver::Explicit, Some(dt));
    let bound = (2.0 * 9.81 * 0.3 as Real).sqrt();
    let mut v_max: Real = 0.0;
    let mut failed = false;
    for _ in 0..100 {
        match world.step() {
            Ok(s) => v_max = v_max.max(s.max_speed),
            Err(_) => {
                failed = true;
                break;
            }
        }
        if !v_max.is_finite() || v_max > 5.0 * bound {
            break;
        }
    }
    println!("explicit falling block at Δt = {dt} s: v_max {v_max} m/s (bound {bound:.2}), aborted: {failed}");
    assert!(failed || !v_max.is_finite() || v_max > 2.0 * bound, "v_max {v_max}");
}

/// Couette start-up between no-slip walls (the boundary term of the implicit solve: static floor, moving lid):
/// a channel of L = 40 r = 0.4 m, periodic along x and z, the lid moving at V along x from t = 0, ν = 0.05 m²/s.
/// u(y, t) = V y/L − V Σₙ 2(−1)ⁿ⁺¹/(nπ) sin(nπy/L) exp(−n²π²νt/L²) (separation of variables).
mod couette {
    use super::*;
    use meniscus_sph::Motion;
    use meniscus_sph::{Solid, SolidMotion};

    pub const LAYERS: usize = 20;
    pub const V: Real = 0.01;
    pub const DT: Real = 0.01;

    pub fn length() -> Real {
        2.0 * R * LAYERS as Real
    }

    fn slab(y0: Real, y1: Real, extent: Vec3, motion: SolidMotion) -> Solid {
        super::common::wall_slab(y0, y1, extent, R, motion)
    }

    pub fn world() -> World {
        let l = length();
        let extent = Vec3::new(12.0 * R, l, 12.0 * R);
        let wall = 10.0 * R;
        let container = Aabb::new(Vec3::new(0.0, -wall, 0.0), Vec3::new(extent.x, l + wall, extent.z));
        let mut config = common::dfsph_config(R, container, vec![Aabb::new(Vec3::ZERO, extent)]);
        config.periodic = [true, false, true];
        config.gravity = Vec3::ZERO;
        config.fluid = FluidProperties { rest_density: RHO0, viscosity: NU, ..Default::default() };
        config.solver = dfsph(ViscositySolver::IMPLICIT, NU);
        (config.time_step.max_dt, config.time_step.min_dt) = (DT, DT);
        config.time_step.abort_speed = Some(1.0);
        let lid = Motion::ConstantVelocity { velocity: Vec3::new(V, 0.0, 0.0), until: None };
        config.solids =
            vec![slab(-wall, 0.0, extent, SolidMotion::Static), slab(l, l + wall, extent, SolidMotion::Kinematic(lid))];
        World::new(config).unwrap()
    }

    pub fn analytic(y: f64, t: f64) -> f64 {
        let (l, v, nu) = (length() as f64, V as f64, NU as f64);
        let pi = std::f64::consts::PI;
        let series: f64 = (1..200)
            .map(|n| {
                let n = n as f64;
                let sign = if n as i64 % 2 == 1 { 1.0 } else { -1.0 };
                2.0 * sign / (n * pi) * (n * pi * y / l).sin() * (-(n * pi / l).powi(2) * nu * t).exp()
            })
            .sum();
        v * (y / l - series)
    }

    /// ‖u − u_exact‖₂ / ‖u_exact‖₂ over the layer means of uₓ.
    pub fn l2_error(world: &World) -> f64 {
        let (l, t) = (length(), world.time_f64());
        let mut sums = vec![(0.0f64, 0usize); LAYERS];
        let p = world.particles();
        for (x, v) in p.positions.iter().zip(&p.velocities) {
            let bin = ((x.y / l * LAYERS as Real).floor().max(0.0) as usize).min(LAYERS - 1);
            sums[bin].0 += v.x as f64;
            sums[bin].1 += 1;
        }
        let (mut e2, mut u2) = (0.0, 0.0);
        for (k, (s, n)) in sums.iter().enumerate() {
            let y = (k as f64 + 0.5) * l as f64 / LAYERS as f64;
            let exact = analytic(y, t);
            e2 += (s / *n.max(&1) as f64 - exact).powi(2);
            u2 += exact * exact;
        }
        (e2 / u2).sqrt()
    }
}

#[test]
fn couette_start_up_between_no_slip_walls_matches_the_series_solution() {
    let started = std::time::Instant::now();
    let mut world = couette::world();
    // Transients at 0.3 and 1 viscous time L²/(π²ν) = 0.32 s, then 4.6 (steady to 1e-2 of the first mode).
    let times = [0.1, 0.3, 1.5];
    // The explicit validation's targets (poiseuille_couette.rs): 5 % during the transient, 2 % steady.
    let bounds = [0.05, 0.05, 0.02];
    let mut errors = Vec::new();
    let (mut iterations, mut steps) = (0u64, 0u64);
    for t in times {
        while world.time_f64() < t - 0.5 * couette::DT as f64 {
            world.step().expect("stable");
            iterations += world.last_solver_report().viscosity_iterations as u64;
            steps += 1;
        }
        errors.push(couette::l2_error(&world));
    }
    println!(
        "Couette start-up, implicit, Δt = {} s ({:.1} × the explicit limit): L2 errors at t = {times:?} s: {errors:.4?}, \
         {:.1} CG iterations per step, {} particles, {:.1} s",
        couette::DT,
        couette::DT / explicit_limit(),
        iterations as f64 / steps as f64,
        world.particle_count(),
        started.elapsed().as_secs_f64()
    );
    for ((e, b), t) in errors.iter().zip(bounds).zip(times) {
        assert!(*e <= b, "t = {t} s: L2 error {e:.4} > {b}");
    }
}

/// Regression (the dropped honey_coil scene, whose puddle's rim was put back on the floor by the wall guard in
/// 0.48 % of its particle-steps): a one-particle-thick film of honey on a no-slip floor at Δt = 5 ms. Its
/// particles have too few neighbours for the pressure solves to hold them up before they are compressed, so the
/// friction alone sets how fast they sink. When the solve took vᵢ alone and gravity was added after it, the film
/// (whose friction relaxes it faster than one step) crept down at about g Δt = 5 cm/s and sat on the floor face
/// from t ≈ 0.15 s, put back by the guard every step; with gravity in the right-hand side it sinks at its
/// terminal speed instead, about 7 mm/s here (a limitation left: it still sinks).
#[test]
fn a_thin_honey_film_on_a_no_slip_floor_does_not_creep_into_it() {
    let container = Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.2, 0.4));
    let film = Aabb::new(Vec3::new(0.1, 0.0, 0.1), Vec3::new(0.3, 2.0 * R, 0.3));
    let mut config = common::dfsph_config(R, container, vec![film]);
    config.fluid = FluidProperties { rest_density: RHO0, viscosity: NU, ..Default::default() };
    config.solver = dfsph(ViscositySolver::IMPLICIT, NU);
    (config.time_step.max_dt, config.time_step.min_dt) = (0.005, 0.005);
    let mut world = World::new(config).unwrap();
    let (mut guard, mut lowest, mut history) = (0usize, Real::INFINITY, Vec::new());
    while world.time() < 0.5 {
        guard += world.step().expect("stable").wall_guard_hits;
        lowest = world.particles().positions.iter().map(|p| p.y).fold(lowest, Real::min);
        if world.steps().is_multiple_of(10) {
            history.push(lowest / R);
        }
    }
    println!("lowest centre / r every 0.05 s: {history:.2?}");
    let v_max = world.particles().velocities.iter().map(|v| v.length()).fold(0.0, Real::max);
    println!(
        "honey film ({} particles) at Δt = 5 ms for 0.5 s: lowest centre {:.2} r above the floor face, {guard} \
         particle-steps put back by the wall guard, v_max at the end {v_max:.2e} m/s",
        world.particle_count(),
        lowest / R
    );
    assert_eq!(guard, 0, "the film crept into the floor");
    assert!(lowest > 0.4 * R, "lowest centre {lowest} m");
}
