//! The Martin & Moyce 1952 dam break (column a wide, 2a high, n² = 2) as a quasi-2D DFSPH slab, and its surge
//! front, shared by the validation test and the convergence example. Nothing here is fitted to the data.
#![allow(dead_code)]

use crate::common::dfsph_config;
use meniscus_sph::{Aabb, FlipParams, Real, SolverConfig, Vec3, World};

/// One dam-break setup. Lengths in m, times in s.
#[derive(Debug, Clone, Copy)]
pub struct Setup {
    /// Particles across the column width a.
    pub across: usize,
    /// Particles across the slab depth (front to back wall).
    pub deep: usize,
    /// Column width a (m).
    pub width: Real,
    /// Largest step (s): resolves the column's start-up loading (at rest the CFL bound allows any step).
    pub max_dt: Real,
    /// Wall viscosity ν_b (m²/s): 0 for free-slip walls, the fluid's ν for no-slip ones.
    pub wall_viscosity: Real,
    /// The grid solver instead of DFSPH (its cells as wide as DFSPH's particle spacing, `across` cells).
    pub grid: Option<FlipParams>,
}

impl Setup {
    /// The validation setup: a = 0.12 m, a slab 8 particles deep, free-slip walls, steps of at most
    /// 1 ms · min(1, 24 / across) (the cap shrinks with the spacing beyond 24 across).
    pub fn validation(across: usize) -> Self {
        let max_dt = 0.001 * (24.0 / across as Real).min(1.0);
        Self { across, deep: 8, width: 0.12, max_dt, wall_viscosity: 0.0, grid: None }
    }
}

/// One simulated dam break: the surge front Z(T) and what the assertions need.
pub struct Run {
    /// (T = t √(2g/a), Z = z/a) after every step.
    pub series: Vec<(f64, f64)>,
    /// The particle positions (x/a, y/a) at the first step with T ≥ the requested snapshot time.
    pub snapshot: Vec<(f64, f64)>,
    pub particles: usize,
    /// The column width measured from the particles (m).
    pub a: Real,
    /// Most particles outside the container in any step.
    pub outside: usize,
    /// Particles the last-resort guard put back on a container face, summed over the steps.
    pub guarded: u64,
    /// Particle-steps simulated (for the guard's share).
    pub particle_steps: u64,
    /// Largest compression (ρ − ρ₀)/ρ₀ of any step.
    pub compression: Real,
}

/// The surge front (m from the back wall at x = 0): the largest x such that at least `deep` particles (one
/// particle across the slab) of the lower quarter of the column height lie at or beyond it, plus r (the
/// particle's extent). Up to `deep − 1` splashing particles ahead of the toe are ignored.
pub fn surge_front(positions: &[Vec3], radius: Real, a: Real, deep: usize) -> Real {
    let mut xs: Vec<Real> = positions.iter().filter(|p| p.y < 0.25 * a).map(|p| p.x).collect();
    xs.sort_by(|a, b| b.total_cmp(a));
    xs.get(deep - 1).copied().unwrap_or(0.0) + radius
}

/// Linear interpolation of the simulated Z at time T.
pub fn interpolate(series: &[(f64, f64)], t: f64) -> f64 {
    let k = series.partition_point(|&(tt, _)| tt < t).clamp(1, series.len() - 1);
    let ((t0, z0), (t1, z1)) = (series[k - 1], series[k]);
    z0 + (z1 - z0) * (t - t0) / (t1 - t0)
}

/// Largest relative deviation of `series` from the reference points with T in `range`, and its signed value.
pub fn max_deviation(
    series: &[(f64, f64)],
    reference: &[(f64, f64)],
    range: std::ops::RangeInclusive<f64>,
) -> (f64, f64) {
    reference.iter().filter(|(t, _)| range.contains(t)).fold((0.0, 0.0), |(worst, signed), &(t, z_ref)| {
        let dev = (interpolate(series, t) - z_ref) / z_ref;
        if dev.abs() > worst { (dev.abs(), dev) } else { (worst, signed) }
    })
}

/// The reference points of `reference` up to `t_max`.
pub fn up_to(reference: Vec<(f64, f64)>, t_max: f64) -> Vec<(f64, f64)> {
    reference.into_iter().filter(|&(t, _)| t <= t_max).collect()
}

/// Runs the dam break of `setup` up to T = `t_end_scaled`, keeping a snapshot at T = `snapshot_at`.
pub fn simulate(setup: &Setup, t_end_scaled: f64, snapshot_at: f64) -> Run {
    let r = setup.width / setup.across as Real / 2.0;
    let d = 2.0 * r;
    let width = setup.across as Real * d;
    let depth = setup.deep as Real * d;
    let container = Aabb::new(Vec3::ZERO, Vec3::new(5.0 * width, 2.5 * width, depth));
    let column = Aabb::new(Vec3::ZERO, Vec3::new(width, 2.0 * width, depth));
    let mut config = dfsph_config(r, container, vec![column]);
    if let SolverConfig::Dfsph(p) = &mut config.solver {
        p.boundary_viscosity = setup.wall_viscosity;
    }
    config.time_step.max_dt = setup.max_dt;
    if let Some(p) = setup.grid {
        config.solver = SolverConfig::Flip(p);
    }
    let g = config.gravity.length() as f64;
    let mut world = World::new(config).unwrap();
    // The grid solver's markers are smaller than the SPH particles: more of them across the slab.
    let r = world.particle_radius();
    let deep = (setup.deep as Real * d / (2.0 * r)).round() as usize;
    // a and the initial front from the water's extent (particle centres + r).
    let a = world.particles().positions.iter().map(|p| p.x).fold(0.0, Real::max) + r;
    let time_scale = (2.0 * g / a as f64).sqrt();
    let t_end = t_end_scaled / time_scale;
    let front = |w: &World| (surge_front(&w.particles().positions, r, a, deep) / a) as f64;
    let mut series = vec![(0.0, front(&world))];
    let (mut outside, mut guarded, mut particle_steps) = (0, 0, 0);
    let (mut snapshot, mut compression) = (Vec::new(), 0.0 as Real);
    while (world.time() as f64) < t_end {
        let stats = world.step().unwrap();
        outside = outside.max(stats.particles_outside);
        guarded += stats.wall_guard_hits as u64;
        particle_steps += world.particle_count() as u64;
        compression = compression.max(stats.max_density_error);
        let t = world.time() as f64 * time_scale;
        if snapshot.is_empty() && t >= snapshot_at {
            snapshot = world.particles().positions.iter().map(|p| ((p.x / a) as f64, (p.y / a) as f64)).collect();
        }
        series.push((t, front(&world)));
    }
    Run { series, snapshot, particles: world.particle_count(), a, outside, guarded, particle_steps, compression }
}
