//! Viscosity and no-slip wall friction against the analytic channel flows of Morris, Fox & Zhu 1997 ("Modeling
//! Low Reynolds Number Incompressible Flows Using SPH", J. Comput. Phys. 136, Sec. 4.1): a channel of width
//! L = 1 mm between two walls normal to y, periodic along x and z, ν = 1e-6 m²/s; Poiseuille flow driven by a
//! body force F = 2e-4 m/s² along x, Couette flow by the top wall moving at V₀ = 2.5e-5 m/s (Re ≈ 0.0125).
//! The walls are `[[solids]]` slabs (static; the Couette top wall a kinematic no-slip plate) whose friction is
//! the solver's `boundary_viscosity` set to the fluid's own ν: the no-slip wall, nothing tuned.
//!
//! u(y) is the mean x velocity of the particles in each lattice layer (bins 2r wide across the channel),
//! compared with the series solutions in `shared/validation/analytic_*_morris1997_params.csv` (quadratically
//! interpolated to the bin centres) at the tabulated transient times and at steady state (t = 1 s, five
//! viscous times L²/(π² ν) after the start). Error: ‖u − u_ref‖₂ / ‖u_ref‖₂ over the bins.

mod common;

use common::{Series, plot, validation_dir};
use meniscus_sph::Motion;
use meniscus_sph::{
    Aabb, DfsphParams, FluidProperties, Muller2003Params, Real, Solid, SolidMotion, SolverConfig, TimeStepParams, Vec3,
    ViscosityForm, World, WorldConfig,
};
use plotters::style::RGBColor;

/// Channel width L (m), kinematic viscosity ν (m²/s), body force F (m/s²), plate speed V₀ (m/s): Morris 1997.
const L: Real = 1.0e-3;
const NU: Real = 1.0e-6;
const FORCE: Real = 2.0e-4;
const PLATE_SPEED: Real = 2.5e-5;
/// Lattice layers across the channel.
const LAYERS: usize = 20;
/// The transient times of the reference tables (s), and the time taken as steady (s).
const TIMES: [f64; 4] = [0.0225, 0.045, 0.1125, 0.225];
const STEADY: f64 = 1.0;
/// Step length (s): the first transient time in 128 steps, so every tabulated time is a whole number of steps.
const DT: Real = 0.0225 / 128.0;

#[derive(Clone, Copy, PartialEq)]
enum Flow {
    Poiseuille,
    Couette,
}

#[derive(Clone, Copy, PartialEq)]
enum Method {
    Dfsph,
    /// DFSPH with the Morris et al. 1997 form of the fluid viscosity (`ViscosityForm::Morris`).
    DfsphMorris,
    Muller2003,
}

fn radius() -> Real {
    L / (2.0 * LAYERS as Real)
}

/// A wall slab filling `y0..y1` (m), reaching two supports and a margin past the periodic x and z faces.
fn slab(y0: Real, y1: Real, extent: Vec3, motion: SolidMotion) -> Solid {
    common::wall_slab(y0, y1, extent, radius(), motion)
}

fn config(flow: Flow, method: Method) -> WorldConfig {
    let r = radius();
    // Periodic lengths: three supports (12 r), the shortest the grid accepts.
    let extent = Vec3::new(12.0 * r, L, 12.0 * r);
    let wall = 10.0 * r;
    let container = Aabb::new(Vec3::new(0.0, -wall, 0.0), Vec3::new(extent.x, L + wall, extent.z));
    let top = match flow {
        Flow::Poiseuille => SolidMotion::Static,
        Flow::Couette => {
            SolidMotion::Kinematic(Motion::ConstantVelocity { velocity: Vec3::new(PLATE_SPEED, 0.0, 0.0), until: None })
        }
    };
    let gravity = match flow {
        Flow::Poiseuille => Vec3::new(FORCE, 0.0, 0.0),
        Flow::Couette => Vec3::ZERO,
    };
    let solver = match method {
        Method::Dfsph => SolverConfig::Dfsph(DfsphParams { boundary_viscosity: NU, ..DfsphParams::default() }),
        Method::DfsphMorris => SolverConfig::Dfsph(DfsphParams {
            boundary_viscosity: NU,
            viscosity_form: ViscosityForm::Morris,
            ..DfsphParams::default()
        }),
        // Sound speed √k = 0.01 m/s, 400 × the largest flow speed: density variations ~ Ma² stay negligible.
        Method::Muller2003 => SolverConfig::Muller2003(Muller2003Params {
            stiffness: 1.0e-4,
            boundary_viscosity: NU,
            ..Muller2003Params::default()
        }),
    };
    WorldConfig {
        particle_radius: r,
        gravity,
        container,
        periodic: [true, false, true],
        fluid: FluidProperties { rest_density: 1000.0, viscosity: NU, ..Default::default() },
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, extent)],
        fluid_meshes: Vec::new(),
        fluid_particles: Vec::new(),
        solver,
        time_step: TimeStepParams { max_dt: DT, min_dt: 1.0e-9, abort_speed: Some(1.0), ..TimeStepParams::default() },
        max_particles: 100_000,
        emitters: Vec::new(),
        outflows: Vec::new(),
        domain: None,
        device: Default::default(),
        solids: vec![slab(-wall, 0.0, extent, SolidMotion::Static), slab(L, L + wall, extent, top)],
    }
}

/// The reference table: y (m) and one column per time (transients, then steady).
fn reference(flow: Flow) -> (Vec<f64>, Vec<[f64; 5]>) {
    let name = match flow {
        Flow::Poiseuille => "analytic_poiseuille_morris1997_params.csv",
        Flow::Couette => "analytic_couette_morris1997_params.csv",
    };
    let path = validation_dir().join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (rows.iter().map(|r| r[0]).collect(), rows.iter().map(|r| [r[2], r[3], r[4], r[5], r[6]]).collect())
}

/// Column `col` of the table at `y` (m): the quadratic through the three nearest tabulated points.
fn interpolate(ys: &[f64], us: &[[f64; 5]], col: usize, y: f64) -> f64 {
    let k = ys.partition_point(|&v| v < y).clamp(1, ys.len() - 2);
    let (x0, x1, x2) = (ys[k - 1], ys[k], ys[k + 1]);
    let (u0, u1, u2) = (us[k - 1][col], us[k][col], us[k + 1][col]);
    u0 * (y - x1) * (y - x2) / ((x0 - x1) * (x0 - x2))
        + u1 * (y - x0) * (y - x2) / ((x1 - x0) * (x1 - x2))
        + u2 * (y - x0) * (y - x1) / ((x2 - x0) * (x2 - x1))
}

/// Mean x velocity (m/s) of the particles in each layer bin, at the bin centres y (m).
fn profile(world: &World) -> Vec<(f64, f64)> {
    let p = world.particles();
    let mut sums = vec![(0.0f64, 0usize); LAYERS];
    for (x, v) in p.positions.iter().zip(&p.velocities) {
        let bin = ((x.y / L * LAYERS as Real).floor().max(0.0) as usize).min(LAYERS - 1);
        sums[bin].0 += v.x as f64;
        sums[bin].1 += 1;
    }
    sums.iter()
        .enumerate()
        .map(|(k, &(s, n))| ((k as f64 + 0.5) / LAYERS as f64 * L as f64, s / n.max(1) as f64))
        .collect()
}

/// ‖u − u_ref‖₂ / ‖u_ref‖₂ over the bins.
fn l2_error(measured: &[(f64, f64)], ys: &[f64], us: &[[f64; 5]], col: usize) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for &(y, u) in measured {
        let exact = interpolate(ys, us, col, y);
        num += (u - exact) * (u - exact);
        den += exact * exact;
    }
    (num / den).sqrt()
}

/// Runs one flow with one solver; returns the L2 errors at the four transient times and at steady state.
fn run(flow: Flow, method: Method) -> [f64; 5] {
    let started = std::time::Instant::now();
    let mut world = World::new(config(flow, method)).expect("valid channel");
    let (ys, us) = reference(flow);
    let mut errors = [0.0; 5];
    let mut profiles = Vec::new();
    for (col, &t) in TIMES.iter().chain([STEADY].iter()).enumerate() {
        // Every sample time is a whole number of steps: stop half a step before it to land on it.
        world.run_until((t - 0.5 * DT as f64) as Real, |_| {}).expect("stable run");
        assert!((world.time() as f64 - t).abs() < 0.01 * t, "sampled at {} s instead of {t} s", world.time());
        let measured = profile(&world);
        errors[col] = l2_error(&measured, &ys, &us, col);
        profiles.push((t, measured));
    }
    let solver = if matches!(method, Method::DfsphMorris) { "dfsph_morris" } else { world.solver_name() };
    let flow_name = names(flow);
    eprintln!(
        "{flow_name} {solver}: {} particles, L2 errors at t = {TIMES:?} s and steady: {:.4?} ({:.1} s)",
        world.particle_count(),
        errors,
        started.elapsed().as_secs_f64()
    );
    plot_profiles(flow, solver, &profiles, &ys, &us);
    errors
}

fn names(flow: Flow) -> &'static str {
    match flow {
        Flow::Poiseuille => "poiseuille",
        Flow::Couette => "couette",
    }
}

/// u(y) of the run (markers) and of the reference (lines), y/L against u (m/s).
fn plot_profiles(flow: Flow, solver: &str, profiles: &[(f64, Vec<(f64, f64)>)], ys: &[f64], us: &[[f64; 5]]) {
    let colors = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(0, 0, 0),
    ];
    let swap = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> { pts.iter().map(|&(y, u)| (u, y / L as f64)).collect() };
    let sph: Vec<(String, Vec<(f64, f64)>)> =
        profiles.iter().map(|(t, p)| (format!("SPH t = {t} s"), swap(p))).collect();
    let exact: Vec<(String, Vec<(f64, f64)>)> = (0..5)
        .map(|col| {
            let label = if col < 4 { format!("Morris 1997 t = {} s", TIMES[col]) } else { "Morris 1997 steady".into() };
            (label, ys.iter().zip(us).map(|(&y, u)| (u[col], y / L as f64)).collect())
        })
        .collect();
    let mut series = Vec::new();
    for (k, ((ls, ps), (le, pe))) in sph.iter().zip(&exact).enumerate() {
        series.push(Series { label: le, points: pe, color: colors[k], markers: false });
        series.push(Series { label: ls, points: ps, color: colors[k], markers: true });
    }
    let name = format!("{}_{solver}.png", names(flow));
    let title = format!("{} flow, {solver}: u(y) against Morris et al. 1997", names(flow));
    let path = plot(&name, &title, "u (m/s)", "y / L", &series);
    eprintln!("plot: {}", path.display());
}

/// The targets of the issue: 5 % at the transient times, 2 % at steady state.
const TARGET: [f64; 5] = [0.05, 0.05, 0.05, 0.05, 0.02];

/// Asserts `errors` against `bounds`: the targets, except where a solver misses one, where the bound is its
/// measured error rounded up (a regression bound; the gap is reported with the measurements).
fn check(errors: [f64; 5], bounds: [f64; 5]) {
    for (k, (e, b)) in errors.iter().zip(bounds).enumerate() {
        let when = if k < 4 { format!("t = {} s", TIMES[k]) } else { "steady".into() };
        assert!(*e <= b, "{when}: L2 error {e:.4} > {b}");
    }
}

#[test]
fn poiseuille_dfsph() {
    check(run(Flow::Poiseuille, Method::Dfsph), TARGET);
}

#[test]
fn couette_dfsph() {
    check(run(Flow::Couette, Method::Dfsph), TARGET);
}

#[test]
fn poiseuille_dfsph_morris_form() {
    check(run(Flow::Poiseuille, Method::DfsphMorris), TARGET);
}

#[test]
fn couette_dfsph_morris_form() {
    check(run(Flow::Couette, Method::DfsphMorris), TARGET);
}

#[test]
fn poiseuille_muller2003() {
    check(run(Flow::Poiseuille, Method::Muller2003), TARGET);
}

#[test]
fn couette_muller2003() {
    check(run(Flow::Couette, Method::Muller2003), TARGET);
}
