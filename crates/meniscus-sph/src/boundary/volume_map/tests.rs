use super::*;
use crate::boundary::primitives::{box_mesh, sphere_mesh};
use crate::solver::muller2003::lattice_sum;

const H: Real = 0.1;
const R: Real = H / 4.0;

fn context() -> MapContext {
    let kernel = CubicSpline::new(H);
    MapContext::new(kernel, R, lattice_sum(R, H, |r2| kernel.w(r2.sqrt())))
}

/// V of the half-space below a plane at signed height `d` (m) beneath the point, by a fine midpoint sum:
/// ∫ over z ≤ −d of A(z), A(z) = 2π ∫_{|z|}^{h} W(s) s ds.
fn plane_volume(kernel: &CubicSpline, d: Real) -> Real {
    let n = 1500;
    let dz = 2.0 * H as f64 / n as f64;
    let area = |z: f64| {
        let m = 600;
        let (lo, ds) = (z.abs(), (H as f64 - z.abs()) / m as f64);
        (0..m).map(|k| lo + (k as f64 + 0.5) * ds).map(|s| kernel.w(s as Real) as f64 * s * ds).sum::<f64>()
            * 2.0
            * std::f64::consts::PI
    };
    (0..n).map(|k| -(H as f64) + (k as f64 + 0.5) * dz).filter(|&z| z <= -(d as f64)).map(|z| area(z) * dz).sum::<f64>()
        as Real
}

fn slab_map(spacing: Real) -> VolumeMap {
    // A slab 0.8 m wide, its top face at y = 0.
    let mesh = box_mesh(Vec3::new(0.4, 0.2, 0.4)).mapped(|p| p - Vec3::new(0.0, 0.2, 0.0));
    VolumeMap::build(&mesh, false, &context(), spacing).unwrap()
}

/// The node integrals reproduce the exact half-space volume, so a flat face's excess vanishes and the map reads
/// the lattice wall there, with its slope as the gradient.
#[test]
fn flat_faces_read_the_lattice_wall_and_the_integrals_are_exact() {
    let kernel = CubicSpline::new(H);
    let map = slab_map(DEFAULT_SPACING_IN_SUPPORTS * H);
    let quadrature = Quadrature::new(kernel);
    let (mut worst_quadrature, mut worst_v, mut worst_g) = (0.0 as Real, 0.0 as Real, 0.0 as Real);
    for k in 0..=40 {
        let d = -H + k as Real * 0.05 * H;
        let x = Vec3::new(0.013 * k as Real % 0.05, d, 0.031 * k as Real % 0.07);
        let integrals = quadrature.integrate(&map.grid, x, d, Vec3::Y);
        worst_quadrature = worst_quadrature.max((integrals.flat_volume - plane_volume(&kernel, d)).abs());
        assert!((integrals.volume - integrals.flat_volume).abs() < 1e-5, "{d}: {integrals:?}");
        let sample = map.sample(x).unwrap_or_default();
        let wall = map.profiles.lattice(d);
        worst_v = worst_v.max((sample.volume - wall.volume).abs());
        worst_g = worst_g.max((sample.gradient.y - wall.slope).abs() * H);
        assert!(sample.gradient.x.abs() < 1e-3 / H && sample.gradient.z.abs() < 1e-3 / H, "{d}: {:?}", sample);
    }
    eprintln!("flat face: quadrature {worst_quadrature:.1e}, map V {worst_v:.1e}, h ∇V {worst_g:.1e}");
    assert!(worst_quadrature < 3.0e-2, "quadrature off by {worst_quadrature}");
    assert!(worst_v < 2.0e-3, "V off by {worst_v}");
    assert!(worst_g < 2.0e-2, "h ∇V off by {worst_g}");
}

#[test]
fn sphere_and_container_maps_have_the_right_sides() {
    let c = context();
    let spacing = DEFAULT_SPACING_IN_SUPPORTS * H;
    let ball = VolumeMap::build(&sphere_mesh(0.3, 0.02), false, &c, spacing).unwrap();
    assert!(ball.sample(Vec3::ZERO).unwrap().volume > 0.95);
    assert!(ball.sample(Vec3::new(0.0, 0.3 + 1.6 * H, 0.0)).is_none());
    assert!(ball.sample(Vec3::new(0.0, 0.3 + 1.02 * H, 0.0)).map_or(0.0, |s| s.volume) < 1e-3);
    assert!((ball.distance(Vec3::new(0.35, 0.0, 0.0)) - 0.05).abs() < 2e-3);
    // A convex solid holds less than a flat wall at the same distance.
    let near = ball.sample(Vec3::new(0.0, 0.3 + R, 0.0)).unwrap();
    assert!(near.volume < c.profiles.lattice(R).volume, "{near:?}");
    // Seen from inside, a 0.6 m box: empty in the middle, solid outside, the lattice wall at its faces and more
    // in its corners.
    let tank = VolumeMap::build(&box_mesh(Vec3::splat(0.3)), true, &c, spacing).unwrap();
    assert!(tank.sample(Vec3::ZERO).is_none());
    assert!(tank.sample(Vec3::new(0.0, 0.6, 0.0)).unwrap().volume > 0.95);
    let wall = tank.sample(Vec3::new(0.1, -0.3 + R, 0.1)).unwrap();
    assert!((wall.volume - c.profiles.lattice(R).volume).abs() < 2e-3, "{wall:?}");
    assert!(wall.gradient.y < 0.0 && wall.gradient.x.abs() < 1e-2 / H && (wall.normal.y - 1.0).abs() < 1e-3);
    let corner = tank.sample(Vec3::new(0.3 - R, -0.3 + R, 0.3 - R)).unwrap();
    assert!(corner.volume > 2.5 * wall.volume, "{corner:?} against {wall:?}");
    assert!(tank.distance(Vec3::new(0.0, 0.25, 0.0)) > 0.0 && tank.distance(Vec3::new(0.0, 0.35, 0.0)) < 0.0);
}

#[test]
fn cached_contents_rebuild_the_same_map() {
    let map = slab_map(0.05);
    let again = VolumeMap::from_data(map.to_data(), &context()).unwrap();
    for p in [Vec3::new(0.1, 0.02, 0.3), Vec3::new(-0.4, -0.05, 0.0)] {
        assert_eq!(map.sample(p), again.sample(p));
    }
    let mut broken = map.to_data();
    broken.table[0] = 1_000_000;
    assert!(VolumeMap::from_data(broken, &context()).is_none());
}

/// A fluid lattice resting on the map's floor (first layer at r) reads ρ₀ at each of its bottom layers: the
/// map's flat wall is the lattice continued (the continuum half-space would read 4 % more at the first layer).
#[test]
fn a_lattice_resting_on_a_map_floor_reads_rest_density() {
    let kernel = CubicSpline::new(H);
    let map = slab_map(DEFAULT_SPACING_IN_SUPPORTS * H);
    let spacing = 2.0 * R;
    let mass = 1.0 / lattice_sum(R, H, |r2| kernel.w(r2.sqrt()));
    for layer in 0..3 {
        let x = Vec3::new(0.01, R + layer as Real * spacing, -0.02);
        let fluid: Real = lattice_points(spacing, 3)
            .map(|p| p + x)
            .filter(|p| p.y > 0.0)
            .map(|p| mass * kernel.w((x - p).length()))
            .sum();
        let sample = map.sample(x).unwrap_or_default();
        let continuum = plane_volume(&kernel, x.y);
        eprintln!(
            "layer {layer}: fluid {fluid:.4} + map {:.4} = {:.4} ρ₀ (continuum wall: {:.4})",
            sample.volume,
            fluid + sample.volume,
            fluid + continuum
        );
        assert!((fluid + sample.volume - 1.0).abs() < 0.005, "layer {layer}: {}", fluid + sample.volume);
    }
}

fn lattice_points(spacing: Real, n: i32) -> impl Iterator<Item = Vec3> {
    (-n..=n).flat_map(move |i| {
        (-n..=n).flat_map(move |j| (-n..=n).map(move |k| Vec3::new(i as Real, j as Real, k as Real) * spacing))
    })
}

/// The node integrals' friction tensor against a direct fine integral of the continuum friction over a
/// half-space, ∫ β (v·(x − y)) ∇W(x − y) / (|x − y|² + ε h²) dy (within 3 % of its value at d = r); the map's
/// flat face reads the lattice wall's, which is within 1.5 % of the wall particles' sum (measured; printed).
#[test]
fn friction_integrals_match_the_continuum_and_flat_faces_the_lattice_wall() {
    use crate::boundary::BoundaryParticles;
    use crate::boundary::sampling::SamplingParams;
    let kernel = CubicSpline::new(H);
    let container = crate::Aabb::new(Vec3::ZERO, Vec3::new(2.0, 1.0, 2.0));
    let particles = BoundaryParticles::build(Some(&container), &[], &SamplingParams::for_radius(R), &kernel, 1.0);
    let map = slab_map(DEFAULT_SPACING_IN_SUPPORTS * H);
    let quadrature = Quadrature::new(kernel);
    let v = Vec3::new(0.3, 0.0, 0.1);
    let scale = continuum_friction(&kernel, R, v).length();
    for d in [R, 2.0 * R, 3.0 * R] {
        let p = Vec3::new(0.0, d, 0.0);
        let t = quadrature.integrate(&map.grid, p, d, Vec3::Y).flat_friction;
        let integrated = Vec3::new(t[0] * v.x + t[3] * v.y + t[4] * v.z, 0.0, t[4] * v.x + t[5] * v.y + t[2] * v.z);
        let want = continuum_friction(&kernel, d, v);
        assert!((integrated - want).length() < 0.03 * scale, "at {d}: {integrated}, continuum {want}");
        let sample = map.sample(p).unwrap();
        let got = map.friction(p, v, &sample);
        let flat = map.profiles.lattice(d).friction[1] * v;
        assert!(
            (got - flat).length() < 0.02 * (map.profiles.lattice(R).friction[1] * v).length(),
            "at {d}: map {got}, lattice wall {flat}"
        );
        let beads = particles.friction_sum(Vec3::new(1.0, d, 1.0), v, &kernel);
        eprintln!("friction at d = {:.0} r: map {got}, continuum {want}, wall particles {beads}", d / R);
    }
}

fn continuum_friction(kernel: &CubicSpline, d: Real, v: Vec3) -> Vec3 {
    let n = 120;
    let step = 2.0 * H / n as Real;
    let eps = crate::boundary::wall_tables::FRICTION_EPS * H * H;
    let mut sum = Vec3::ZERO;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n / 2 {
                let y =
                    Vec3::new(-H + (i as Real + 0.5) * step, -(k as Real + 0.5) * step, -H + (j as Real + 0.5) * step);
                let x = Vec3::new(0.0, d, 0.0) - y;
                let beta = (1.0 + -y.y / d).min(crate::boundary::morris::BETA_MAX);
                sum += beta * v.dot(x) / (x.length_squared() + eps) * kernel.grad(x) * step.powi(3);
            }
        }
    }
    sum
}

#[test]
fn a_part_thinner_than_the_grid_is_refused_and_a_finer_grid_takes_it() {
    // A plate 0.4 r thick between two node planes r apart: no node falls inside it.
    let plate = box_mesh(Vec3::new(0.2 * R, 0.1, 0.1)).mapped(|p| p + Vec3::new(0.5 * R, 0.0, 0.0));
    let Err(err) = VolumeMap::build(&plate, false, &context(), R) else { panic!("a plate 0.4 r thick was mapped") };
    assert!(matches!(err, MeshError::TooThin { .. }), "{err}");
    assert!(err.to_string().contains("map_spacing"), "{err}");
    assert!(VolumeMap::build(&plate, false, &context(), 0.2 * R).is_ok());
}
