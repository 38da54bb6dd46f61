//! Akinci et al. 2013 surface tension and adhesion in DFSPH (`fluid.surface_tension`, `fluid.adhesion`):
//! shapes that only surface tension can produce, in zero gravity and on a plate.
//!
//! The liquid has water's density and surface tension (σ = 0.0728 N/m) but ν = 5e-5 m²/s (50 × water's): a
//! centimetre drop of water rings for tens of seconds (the l = 2 mode of Lamb's drop oscillates at
//! ω = sqrt(8σ/(ρR³)) ≈ 17 /s for R = 12 mm and damps at 5ν/R², 0.03 /s for water, 1.6 /s here); with this ν and
//! the particles' own dissipation the 4 × 2 × 1 cm box below is round by 0.3 s and stays so (measured while
//! choosing ν: principal radii ratio 1.04 at 0.3 s, 1.05 at 1 s; with ν = 2e-4 it was still 1.21 at 1 s, creeping).
//! The explicit viscosity needs Δt well below 0.125 Δx²/ν, which the solver does not enforce: `max_dt` is
//! 0.05 Δx²/ν here.

mod common;

use meniscus_sph::surface_tension_coefficients;
use meniscus_sph::{Aabb, FluidProperties, Real, Vec3, World, WorldConfig};
use std::time::Instant;

const SIGMA: Real = 0.0728;
const NU: Real = 5.0e-5;

fn config(radius: Real, container: Aabb, block: Aabb, gravity: Vec3, fluid: FluidProperties) -> WorldConfig {
    let mut config = WorldConfig { gravity, fluid, ..common::dfsph_config(radius, container, vec![block]) };
    config.time_step.max_dt = 0.05 * (2.0 * radius).powi(2) / NU;
    config
}

fn fluid(sigma: Real, adhesion: Real) -> FluidProperties {
    FluidProperties { viscosity: NU, surface_tension: sigma, adhesion, ..Default::default() }
}

/// Steps `world` to `t_end` (s), checking that it stays finite and slow; returns the largest speed seen (m/s).
fn run(world: &mut World, t_end: Real) -> Real {
    let mut fastest: Real = 0.0;
    while world.time() < t_end {
        let stats = world.step().expect("stable");
        fastest = fastest.max(stats.max_speed);
    }
    assert!(world.particles().positions.iter().all(|p| p.is_finite()));
    fastest
}

fn centroid(x: &[Vec3]) -> Vec3 {
    x.iter().copied().sum::<Vec3>() / x.len() as Real
}

/// Eigenvalues of a symmetric 3×3 matrix (Jacobi rotations), ascending.
fn symmetric_eigenvalues(mut a: [[f64; 3]; 3]) -> [f64; 3] {
    for _ in 0..50 {
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let (c, s) = (1.0 / (t * t + 1.0).sqrt(), t / (t * t + 1.0).sqrt());
            let mut r = [[0.0; 3]; 3];
            for (k, row) in r.iter_mut().enumerate() {
                row[k] = 1.0;
            }
            (r[p][p], r[q][q], r[p][q], r[q][p]) = (c, c, s, -s);
            // a ← rᵀ a r
            let mut ar = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    ar[i][j] = (0..3).map(|k| a[i][k] * r[k][j]).sum();
                }
            }
            for i in 0..3 {
                for j in 0..3 {
                    a[i][j] = (0..3).map(|k| r[k][i] * ar[k][j]).sum();
                }
            }
        }
    }
    let mut e = [a[0][0], a[1][1], a[2][2]];
    e.sort_by(f64::total_cmp);
    e
}

/// Largest over smallest principal radius: the square root of the covariance's eigenvalue ratio.
fn principal_ratio(x: &[Vec3]) -> f64 {
    let c = centroid(x);
    let mut cov = [[0.0f64; 3]; 3];
    for p in x {
        let d = (*p - c).to_array();
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] += (d[i] * d[j]) as f64 / x.len() as f64;
            }
        }
    }
    let e = symmetric_eigenvalues(cov);
    (e[2] / e[0]).sqrt()
}

/// The outline's roughness: in each of 64 evenly spread directions the largest distance of a particle (whose
/// direction from the centroid is nearest) from the centroid; their standard deviation over their mean. A cube
/// gives ≈ 0.15 (faces at a/2, corners at a√3/2), a sphere only its lattice steps.
fn radial_spread(x: &[Vec3]) -> f64 {
    let n = 64;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let dirs: Vec<Vec3> = (0..n)
        .map(|k| {
            let z = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
            let (r, phi) = ((1.0 - z * z).sqrt(), golden * k as f64);
            Vec3::new((r * phi.cos()) as Real, (r * phi.sin()) as Real, z as Real)
        })
        .collect();
    let c = centroid(x);
    let mut far = vec![0.0f64; n];
    for p in x {
        let d = *p - c;
        let k = (0..n).max_by(|&a, &b| dirs[a].dot(d).total_cmp(&dirs[b].dot(d))).unwrap();
        far[k] = far[k].max(d.length() as f64);
    }
    let mean = far.iter().sum::<f64>() / n as f64;
    let var = far.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n as f64;
    var.sqrt() / mean
}

/// Largest distance from the centroid over the radius of the sphere of the particles' volume (N (2r)³).
fn max_over_equivalent_radius(x: &[Vec3], radius: Real) -> f64 {
    let c = centroid(x);
    let r_eq = (3.0 * x.len() as f64 / (4.0 * std::f64::consts::PI)).cbrt() * 2.0 * radius as f64;
    x.iter().map(|p| (*p - c).length() as f64).fold(0.0, f64::max) / r_eq
}

/// The particles of a lattice sphere with `count` particles or so, spacing 2 · `radius` (the round reference).
fn lattice_sphere(count: usize, radius: Real) -> Vec<Vec3> {
    let d = 2.0 * radius;
    let r = (3.0 * count as Real / (4.0 * std::f32::consts::PI)).cbrt();
    let n = r.ceil() as i32 + 1;
    let cells = (-n..=n)
        .flat_map(|i| (-n..=n).flat_map(move |j| (-n..=n).map(move |k| Vec3::new(i as Real, j as Real, k as Real))));
    cells.filter(|c| c.length() <= r).map(|c| c * d).collect()
}

struct Shape {
    ratio: f64,
    spread: f64,
    max_over_r: f64,
}

fn shape(x: &[Vec3], radius: Real) -> Shape {
    Shape { ratio: principal_ratio(x), spread: radial_spread(x), max_over_r: max_over_equivalent_radius(x, radius) }
}

fn print_shape(label: &str, s: &Shape) {
    println!(
        "{label}: principal radii max/min {:.3}, radial spread {:.3}, max distance / R_eq {:.3}",
        s.ratio, s.spread, s.max_over_r
    );
}

/// A free block of liquid in zero gravity, far from the walls, after `t_end` (s).
fn free_block(radius: Real, half: Vec3, sigma: Real, t_end: Real) -> (Shape, Shape, World) {
    let container = Aabb::new(Vec3::splat(-0.05), Vec3::splat(0.05));
    let block = Aabb::new(-half, half);
    let mut world = World::new(config(radius, container, block, Vec3::ZERO, fluid(sigma, 0.0))).unwrap();
    let before = shape(&world.particles().positions, radius);
    let start = Instant::now();
    let fastest = run(&mut world, t_end);
    let after = shape(&world.particles().positions, radius);
    let lowest = world.particles().positions.iter().map(|p| p.min_element()).fold(Real::MAX, Real::min);
    println!(
        "sigma {sigma}: {} particles, {} steps, {:.1} s wall, fastest {fastest:.3} m/s, nearest wall {:.1} mm",
        world.particle_count(),
        world.steps(),
        start.elapsed().as_secs_f64(),
        (lowest + 0.05) * 1000.0
    );
    assert!(fastest < 1.0, "surface tension should not drive speeds of {fastest} m/s");
    (before, after, world)
}

/// The mean pressure (Pa) of the particles within half the equivalent radius of the centroid, next to the
/// lattice prediction P_flat + 2σ/R_eq (printed, not asserted: DFSPH's pressure of a drop at rest is a Lagrange
/// multiplier of its compression-only solve).
fn print_laplace_check(world: &World, radius: Real) {
    let p = world.particles();
    let c = centroid(&p.positions);
    let r_eq = (3.0 * p.len() as Real / (4.0 * std::f32::consts::PI)).cbrt() * 2.0 * radius;
    let inner: Vec<Real> = p
        .positions
        .iter()
        .zip(&p.pressures)
        .filter(|(x, _)| (**x - c).length() < 0.5 * r_eq)
        .map(|(_, p)| *p)
        .collect();
    let mean = inner.iter().sum::<Real>() / inner.len() as Real;
    let k = surface_tension_coefficients(&world.config().fluid, radius);
    println!(
        "gamma {:.4}, interior pressure {mean:.2} Pa over {} particles; lattice prediction P_flat + 2 sigma/R_eq = {:.2} + {:.2} Pa",
        k.gamma,
        inner.len(),
        k.flat_pressure,
        2.0 * SIGMA / r_eq
    );
}

#[test]
fn a_cube_in_zero_gravity_becomes_round_only_with_surface_tension() {
    let radius = 0.0008;
    let half = Vec3::splat(0.01);
    let (cube, round, world) = free_block(radius, half, SIGMA, 1.0);
    let (_, still, _) = free_block(radius, half, 0.0, 1.0);
    let sphere = shape(&lattice_sphere(world.particle_count(), radius), radius);
    print_shape("t = 0 (cube)", &cube);
    print_shape("t = 1 s, sigma = 0.0728", &round);
    print_shape("t = 1 s, sigma = 0", &still);
    print_shape("lattice sphere of as many particles", &sphere);
    print_laplace_check(&world, radius);
    // A cube's covariance is isotropic; its outline is not.
    assert!(cube.ratio < 1.05 && cube.spread > 0.1 && cube.max_over_r > 1.2, "the start is a cube");
    // At least 70 % of the way from the cube's outline to the lattice sphere's.
    let target = sphere.spread + 0.3 * (cube.spread - sphere.spread);
    assert!(round.spread < target, "radial spread {:.3} ≥ {target:.3}", round.spread);
    assert!(round.max_over_r < sphere.max_over_r + 0.3 * (cube.max_over_r - sphere.max_over_r));
    // Without surface tension nothing rounds the corners.
    assert!(still.spread > 0.8 * cube.spread, "σ = 0 rounded the cube: {:.3}", still.spread);
}

#[test]
fn an_elongated_box_in_zero_gravity_becomes_round() {
    let radius = 0.0008;
    let half = Vec3::new(0.02, 0.01, 0.005);
    let (start, end, _) = free_block(radius, half, SIGMA, 1.0);
    print_shape("t = 0 (4 x 2 x 1 cm box)", &start);
    print_shape("t = 1 s, sigma = 0.0728", &end);
    assert!(start.ratio > 3.0, "the start is elongated: {:.3}", start.ratio);
    assert!(end.ratio <= 1.10, "principal radii max/min {:.3} > 1.10 after 1 s", end.ratio);
}

/// SPlisHSPlasH's zero-gravity cube (`SurfaceTension_NoGravCube_ZR2020.json`, imported as σ = 62.5 N/m at
/// r = 2 cm) at a tenth of its particles: the corners snap in at about 1 m/s within 13 steps, which the default
/// abort speed (twenty times a fall over the container height: 1 m/s without gravity) took for an instability
/// until it counted the capillary speed. The run must go on and the cube must round.
#[test]
fn a_strongly_cohesive_cube_in_zero_gravity_is_not_taken_for_an_instability() {
    let radius = 0.02;
    let container = Aabb::new(Vec3::splat(-0.6), Vec3::splat(0.6));
    let block = Aabb::new(Vec3::splat(-0.2), Vec3::splat(0.2));
    let mut config = config(radius, container, block, Vec3::ZERO, fluid(62.5, 0.0));
    config.fluid.viscosity = 0.01;
    config.time_step.max_dt = 0.005;
    let mut world = World::new(config).unwrap();
    let before = shape(&world.particles().positions, radius);
    while world.time() < 0.3 {
        world.step().unwrap_or_else(|e| panic!("t = {} s: {e}", world.time()));
    }
    let after = shape(&world.particles().positions, radius);
    print_shape("t = 0 (cube, sigma = 62.5)", &before);
    print_shape("t = 0.3 s", &after);
    assert!(after.spread < before.spread, "the corners did not pull in: {:.3} → {:.3}", before.spread, after.spread);
}

/// Footprint radius (m), height (m) and spherical-cap contact angle (degrees) of a drop on the floor `y = 0`:
/// the footprint from the particles within one spacing of the lowest, a = sqrt(2 ⟨r²⟩) (exact for a disc), the
/// height to the top particle plus its radius, θ = 2 atan(H/a).
fn cap(x: &[Vec3], radius: Real) -> (f64, f64, f64) {
    let c = centroid(x);
    let bottom = x.iter().map(|p| p.y).fold(Real::MAX, Real::min);
    let base: Vec<f64> = x
        .iter()
        .filter(|p| p.y < bottom + 2.0 * radius)
        .map(|p| ((p.x - c.x).powi(2) + (p.z - c.z).powi(2)) as f64)
        .collect();
    let a = (2.0 * base.iter().sum::<f64>() / base.len() as f64).sqrt() + radius as f64;
    let height = (x.iter().map(|p| p.y).fold(Real::MIN, Real::max) + radius) as f64;
    (a, height, 2.0 * (height / a).atan().to_degrees())
}

fn drop_on_plate(adhesion: Real) -> (f64, f64, f64) {
    let radius = 0.0003;
    let container = Aabb::new(Vec3::new(-0.016, 0.0, -0.016), Vec3::new(0.016, 0.012, 0.016));
    let block = Aabb::new(Vec3::new(-0.003, 0.0, -0.003), Vec3::new(0.003, 0.003, 0.003));
    let gravity = Vec3::new(0.0, -9.81, 0.0);
    let mut world = World::new(config(radius, container, block, gravity, fluid(SIGMA, adhesion))).unwrap();
    let start = Instant::now();
    let fastest = run(&mut world, 0.6);
    let (a, h, theta) = cap(&world.particles().positions, radius);
    println!(
        "adhesion {adhesion} (Young-Dupre: {:.0} deg): {} particles, {} steps, {:.1} s wall, fastest {fastest:.3} m/s; \
         footprint radius {:.2} mm, height {:.2} mm, cap angle {theta:.0} deg",
        (2.0 * adhesion as f64 - 1.0).clamp(-1.0, 1.0).acos().to_degrees(),
        world.particle_count(),
        world.steps(),
        start.elapsed().as_secs_f64(),
        a * 1000.0,
        h * 1000.0
    );
    assert!(fastest < 1.0, "{fastest} m/s");
    let widest = world.particles().positions.iter().map(|p| p.x.abs().max(p.z.abs())).fold(0.0, Real::max);
    assert!(widest < 0.016 - 4.0 * radius, "the drop reached the side walls ({widest} m)");
    (a, h, theta)
}

#[test]
fn adhesion_spreads_a_drop_on_a_plate() {
    let (a0, h0, theta0) = drop_on_plate(0.0);
    let (a_half, _, _) = drop_on_plate(0.5);
    let (a1, h1, theta1) = drop_on_plate(0.75);
    assert!(a_half > a0 && a1 > a_half, "footprints {a0} {a_half} {a1} for adhesion 0, 0.5, 0.75");
    assert!(a1 > 1.1 * a0, "footprint {a1} vs {a0} without adhesion");
    assert!(h1 < h0 && theta1 < theta0, "height {h1} vs {h0}, angle {theta1} vs {theta0}");
}
