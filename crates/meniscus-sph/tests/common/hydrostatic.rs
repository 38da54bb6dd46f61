//! The hydrostatic tank of `hydrostatic_dfsph.rs` (whose module doc says what it asserts and why), shared with
//! the GPU solver's tests (`crates/meniscus-gpu/tests`), which include this file.

use super::{Series, dfsph_config, plot};
use meniscus_sph::FluidParticles;
use meniscus_sph::backend::UniformGrid;
use meniscus_sph::kernels::CubicSpline;
use meniscus_sph::{Aabb, BoundaryModel, Real, Vec3, World};
use plotters::style::{BLACK, BLUE, GREEN, RED};

/// Probe points per horizontal axis on each level.
const PROBES: usize = 5;

/// Shepard-normalised SPH interpolation of the particle pressures at `q` (Pa); `None` without neighbours.
fn interpolated_pressure(q: Vec3, p: &FluidParticles, grid: &UniformGrid, kernel: &CubicSpline) -> Option<f64> {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    grid.for_each_within(q, kernel.support(), |j, xj| {
        let j = j as usize;
        let weight = (p.mass / p.densities[j] * kernel.w((q - xj).length())) as f64;
        num += weight * p.pressures[j] as f64;
        den += weight;
    });
    (den > 0.0).then(|| num / den)
}

/// The tank of the module doc with the static boundary as `model` and a floor of `footprint` = (width x, thickness
/// z) (m; the CPU tests use 0.2 × 0.2); `prepare` may swap the world's solver (the GPU tests put theirs in) before
/// the first step. Asserts every bound of the module doc but the one on d₀, and returns d₀ / r: where the
/// pressure vanishes depends on the footprint (the gaps along the walls lower the volume-equivalent surface
/// by more on a smaller floor), so the caller bounds it.
pub fn hydrostatic_tank(
    model: BoundaryModel,
    png: &str,
    footprint: (Real, Real),
    prepare: impl FnOnce(&mut World),
) -> f64 {
    let r: Real = 0.005;
    let ((w, thick), depth, height) = (footprint, 0.2, 0.3);
    let container = Aabb::new(Vec3::ZERO, Vec3::new(w, height, thick));
    let block = Aabb::new(Vec3::ZERO, Vec3::new(w, depth, thick));
    let mut config = dfsph_config(r, container, vec![block]);
    // Settling needs dissipation: the initial cubic lattice rearranges, and water's ν = 1e-6 m²/s would take
    // far longer than this test to damp that at this resolution.
    config.fluid.viscosity = 1.0e-3;
    config.time_step.max_dt = 0.001;
    let tolerance = 0.0001;
    if let meniscus_sph::SolverConfig::Dfsph(p) = &mut config.solver {
        p.max_density_error = tolerance;
        p.max_divergence_error = tolerance;
        p.boundary = model;
    }
    let rho0 = config.fluid.rest_density as f64;
    let rho_g = rho0 * config.gravity.length() as f64;
    let mut world = World::new(config).unwrap();
    prepare(&mut world);
    // Measured: the mid-depth pressure still rises by ~2 % between t = 1.0 and 1.05 s and is steady (±0.1 %)
    // from 1.1 s to 2 s.
    let (settled, window) = (1.1, 0.2);
    world.run_until(settled, |_| {}).unwrap();
    let h = 4.0 * r;
    let kernel = CubicSpline::new(h);
    let mut grid = UniformGrid::new(container, h);
    // Probe levels every lattice spacing; probes at least 2h from the side walls.
    let levels: Vec<Real> = (0..(depth / (2.0 * r)) as usize).map(|k| (2 * k + 1) as Real * r).collect();
    let m = 2.0 * h;
    let interior = |x: Vec3| x.x > m && x.x < w - m && x.z > m && x.z < thick - m;
    let mut probe_sums = vec![0.0f64; levels.len()];
    let mut probe_count = 0usize;
    // Per-particle pressures by lattice layer (interior particles only), for comparison: sums of y, p, count.
    let mut layers = vec![(0.0f64, 0.0f64, 0usize); levels.len() + 2];
    let (mut max_speed, mut max_error, mut scatter) = (0.0 as Real, 0.0, Vec::new());
    let particles = world.particle_count();
    let surface = (particles as Real * world.particles().mass / (rho0 as Real * w * thick)) as f64;
    while world.time() < settled + window {
        let stats = world.step().unwrap();
        max_speed = max_speed.max(stats.max_speed);
        max_error = stats.avg_density_error.max(max_error);
        // The walls alone hold a resting tank: the last-resort guard at the faces (which keeps every particle
        // inside the container by construction) must never act.
        assert_eq!(stats.wall_guard_hits, 0, "a resting particle reached a container face");
        world.sync_particles();
        let p = world.particles();
        grid.rebuild(&p.positions);
        for (level, sum) in levels.iter().zip(&mut probe_sums) {
            for (ix, iz) in (0..PROBES * PROBES).map(|k| (k % PROBES, k / PROBES)) {
                let at = |i: usize, size: Real| m + (i as Real + 0.5) * (size - 2.0 * m) / PROBES as Real;
                let q = Vec3::new(at(ix, w), *level, at(iz, thick));
                *sum += interpolated_pressure(q, p, &grid, &kernel).expect("probe inside the fluid");
            }
        }
        probe_count += PROBES * PROBES;
        scatter.clear();
        for (&x, &pressure) in p.positions.iter().zip(&p.pressures) {
            scatter.push((surface - x.y as f64, pressure as f64));
            if interior(x) {
                let layer = &mut layers[((x.y / (2.0 * r)) as usize).min(levels.len() + 1)];
                *layer = (layer.0 + x.y as f64, layer.1 + pressure as f64, layer.2 + 1);
            }
        }
    }
    let report = world.last_solver_report();
    let speeds = &world.particles().velocities;
    let mean_speed = speeds.iter().map(|v| v.length() as f64).sum::<f64>() / speeds.len() as f64;
    // At rest: against the free-fall speed √(2 g H) ≈ 2 m/s of this tank, the fastest particle below 5 %
    // and the mean below 0.5 %.
    let fall_speed = (2.0 * 9.81 * depth as f64).sqrt();
    // (depth, time-averaged probe pressure) per level, deepest last.
    let probes: Vec<(f64, f64)> =
        levels.iter().zip(&probe_sums).map(|(&y, s)| (surface - y as f64, s / probe_count as f64)).rev().collect();
    // Away from the free surface and the floor: more than 2.5h (10 r) from both. Measured at 2h: the floor
    // layers particles (the first five layers sit 0.42, 0.28, 0.14, 0.08, 0.04 r below the lattice levels), the
    // surface packs its top layers; the levels at 2.25h from floor and surface deviate by −1.0 % and +1.0 %.
    let margin = 2.5 * h as f64;
    let away = |d: f64| d > margin && surface - d > margin;
    let used: Vec<(f64, f64)> = probes.iter().copied().filter(|&(d, _)| away(d)).collect();
    let n = used.len() as f64;
    // The offset for the exact slope ρ₀g: d₀ = mean(d − p/ρ₀g); and the least-squares gradient.
    let d0 = used.iter().map(|&(d, p)| d - p / rho_g).sum::<f64>() / n;
    let (md, mp) = used.iter().fold((0.0, 0.0), |(a, b), &(d, p)| (a + d / n, b + p / n));
    let (sdp, sdd) = used.iter().fold((0.0, 0.0), |(a, b), &(d, p)| (a + (d - md) * (p - mp), b + (d - md) * (d - md)));
    let slope = sdp / sdd / rho_g;
    let rel = |d: f64, p: f64| (p - rho_g * (d - d0)) / (rho_g * (d - d0));
    for &(d, p) in &probes {
        let tag = if away(d) { "" } else { " (not asserted)" };
        println!(
            "  depth {d:.4} m: probe p {p:.1} Pa, ρ₀g(d − d₀) {:.1} Pa, {:+.2} %{tag}",
            rho_g * (d - d0),
            100.0 * rel(d, p)
        );
    }
    let worst = used.iter().map(|&(d, p)| rel(d, p).abs()).fold(0.0, f64::max);
    // The per-particle layer means over the same levels, reported only.
    let raw: Vec<(f64, f64)> =
        layers.iter().filter(|l| l.2 > 0).map(|l| (surface - l.0 / l.2 as f64, l.1 / l.2 as f64)).collect();
    let raw_worst = raw.iter().filter(|&&(d, _)| away(d)).map(|&(d, p)| rel(d, p).abs()).fold(0.0, f64::max);
    let line = [(d0, 0.0), (depth as f64, rho_g * (depth as f64 - d0))];
    let png = plot(
        png,
        "DFSPH hydrostatic tank: pressure vs depth",
        "depth d below the volume-equivalent surface (m)",
        "pressure (Pa)",
        &[
            Series { label: "particles (last step)", points: &scatter, color: BLUE, markers: true },
            Series { label: "ρ₀ g (d − d₀)", points: &line, color: RED, markers: false },
            Series { label: "per-particle layer means over 0.2 s", points: &raw, color: GREEN, markers: false },
            Series { label: "kernel-interpolated probes over 0.2 s", points: &probes, color: BLACK, markers: true },
        ],
    );
    println!(
        "hydrostatic ({model:?}): {} probe levels asserted, worst error vs ρ₀g(d − d₀) {:.3} % (per-particle layer means {:.3} %), \
         dp/dd / ρ₀g = {slope:.4}, d₀ = {:.2} r, max avg compression {:.4} %, final predicted {:.4} %, \
         max speed {max_speed:.2e} m/s, mean speed {mean_speed:.2e} m/s, plot {}",
        used.len(),
        worst * 100.0,
        raw_worst * 100.0,
        d0 / r as f64,
        max_error * 100.0,
        report.final_density_error * 100.0,
        png.display()
    );
    assert!(used.len() >= 8, "only {} probe levels away from surface and floor", used.len());
    assert!(worst < 0.01, "probe pressure error {worst}");
    assert!((slope - 1.0).abs() < 0.01, "slope {slope}");
    assert!(max_error < 2.0 * tolerance, "compression {max_error}");
    assert!(report.final_density_error <= tolerance);
    assert!((max_speed as f64) < 0.05 * fall_speed, "max speed {max_speed}");
    assert!(mean_speed < 0.005 * fall_speed, "mean speed {mean_speed}");
    d0 / r as f64
}
