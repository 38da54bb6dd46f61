//! Probes: pressure sensors, wave gauges and force sensors read from a [`World`]. Plain data in
//! ([`ProbeSet`]), readings out ([`Readings`]); no file IO.
//!
//! - **Pressure** ([`PointProbe`], Pa, gauge): the average over the sensor face, a disc of the probe's radius
//!   (7-point quadrature), of one of two readings:
//!   - *on a wall* (the nearest container face within the kernel support h = 4r; the face then lies in that
//!     wall, flush with it, as a real sensor's): the normal force per area the fluid exerts on the wall there,
//!     p(s) = Σᵢ (Jᵢ·n̂ / Δt) W₂(sᵢ − s), with Jᵢ the impulse fluid particle i gave the static boundary in the last
//!     step through both DFSPH solves (the reaction to the Akinci 2012 boundary forces, Section 5), n̂ the wall's
//!     outward normal, sᵢ the particle's projection onto the wall and W₂ the 2D cubic spline of support h (so
//!     ∫ p dA over the wall is the total force), divided by the share of W₂'s disc that lies on the face. The particles' own pressures next to a wall are not the wall's:
//!     the boundary term of the DFSPH pressure force carries κ̃ᵢ once where a fluid pair carries κ̃ᵢ + κ̃ⱼ, so
//!     the fluid beside a wall holds a higher κ̃ to push as hard;
//!   - *in the open fluid*, or without a DFSPH solve to read: the extrapolated SPH pressure of Adami, Hu & Adams
//!     2012 (JCP 231, "A generalized wall boundary condition for smoothed particle hydrodynamics", eq. 27) at
//!     each face point q, p(q) = [Σ_f p_f W(q − x_f) + g·Σ_f ρ_f (q − x_f) W(q − x_f)] / Σ_f W(q − x_f) (a
//!     fixed sensor, a = 0): the Shepard-normalised interpolation plus the hydrostatic rise from the particles
//!     to q. The face is horizontal. 0 with no fluid particle within h.
//! - **Height** ([`HeightProbe`], m): the highest y on the vertical line through (x, z) where the SPH volume
//!   fraction φ(y) = Σ_j (m/ρ₀) W(q − x_j) / c(q) falls through ½, sampled every r/4 and interpolated linearly;
//!   c(q) is the share of the kernel inside the container, so φ is 1 inside the fluid next to a wall too. φ
//!   falls to ½ about one particle radius above the top particles' centres. A world-frame y coordinate (the depth when the floor is at y = 0); the
//!   container floor when the line holds no water.
//! - **Force** ([`ForceProbe`], N and N·m): the fluid's force on a solid during the last step (its impulse over
//!   the step, divided by Δt): the reaction to the pressure forces of its Akinci 2012 boundary particles on the
//!   fluid (both DFSPH solves) plus the reaction to the wall friction, and its moment about the solid's centroid
//!   (the volume centre of its closed mesh, where it is now). Static solids need
//!   [`World::track_static_solid_forces`], which [`Probes::new`] calls. DFSPH only.

use crate::config::invalid;
use crate::kernels::CubicSpline;
use crate::neighbors::UniformGrid;
use crate::rigid::mass_properties::mass_properties;
use crate::{ConfigError, Real, Vec3, World};

/// A pressure sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct PointProbe {
    /// Column name.
    pub name: String,
    /// Centre of the sensor face (m).
    pub position: Vec3,
    /// Radius of the sensor face (m); the reading is the average over it.
    pub radius: Real,
}

/// A wave gauge: the water height on the vertical line through `position` = (x, z) (m, y up).
#[derive(Debug, Clone, PartialEq)]
pub struct HeightProbe {
    /// Column name.
    pub name: String,
    /// The two horizontal coordinates x, z (m).
    pub position: [Real; 2],
}

/// A force sensor: the fluid's total force and moment on one solid.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceProbe {
    /// Name; the columns are `<name>.fx` … `<name>.mz`.
    pub name: String,
    /// Index of the solid in `WorldConfig::solids`.
    pub solid: usize,
}

/// Every probe of a scene.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProbeSet {
    /// Pressure sensors.
    pub points: Vec<PointProbe>,
    /// Wave gauges.
    pub heights: Vec<HeightProbe>,
    /// Force sensors.
    pub forces: Vec<ForceProbe>,
}

impl ProbeSet {
    /// True when there is no probe.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty() && self.heights.is_empty() && self.forces.is_empty()
    }

    /// The reading columns after `time`: points, heights, then six per force probe
    /// (`.fx .fy .fz .mx .my .mz`), in the order of [`Readings::values`].
    pub fn columns(&self) -> Vec<String> {
        let mut out: Vec<String> = self.points.iter().map(|p| p.name.clone()).collect();
        out.extend(self.heights.iter().map(|p| p.name.clone()));
        for f in &self.forces {
            out.extend(["fx", "fy", "fz", "mx", "my", "mz"].map(|c| format!("{}.{c}", f.name)));
        }
        out
    }
}

/// One sample of every probe.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Readings {
    /// Simulated time (s).
    pub time: f64,
    /// Pressure of each point probe (Pa).
    pub pressures: Vec<Real>,
    /// Water height of each height probe (m, world y).
    pub heights: Vec<Real>,
    /// Force (N) and moment about the solid's centroid (N·m) of each force probe.
    pub forces: Vec<(Vec3, Vec3)>,
}

impl Readings {
    /// The values in the order of [`ProbeSet::columns`].
    pub fn values(&self) -> Vec<Real> {
        let mut out = self.pressures.clone();
        out.extend(&self.heights);
        for (f, m) in &self.forces {
            out.extend(f.to_array());
            out.extend(m.to_array());
        }
        out
    }
}

/// The probes of a world, ready to sample.
#[derive(Debug)]
pub struct Probes {
    set: ProbeSet,
    /// Each pressure probe's face points with their quadrature weights, and its wall.
    faces: Vec<SensorFace>,
    /// Centroid (m) of each force probe's solid at t = 0 in world space.
    centroids: Vec<Vec3>,
    /// Each gauge's kernel share inside the container at its sample heights y = min.y + k r/4.
    gauge_cover: Vec<Vec<Real>>,
    /// Rank of each force probe's solid among the static solids, `None` for a moving one.
    static_rank: Vec<Option<usize>>,
    kernel: CubicSpline,
    grid: UniformGrid,
}

impl Probes {
    /// Checks `set` against `world` (probes inside the container, solids that exist, positive radii, unique
    /// non-empty names; DFSPH for force probes) and starts tracking the static solids' forces.
    pub fn new(set: ProbeSet, world: &mut World) -> Result<Self, ConfigError> {
        let config = world.config().clone();
        if config.device == crate::ComputeDevice::Gpu && !set.columns().is_empty() {
            // They read the particles after every step; the GPU solver keeps them on the device.
            return Err(invalid("probes", "on the GPU", "simulation.device = \"cpu\" (--device cpu) for probes"));
        }
        let container = config.container;
        let h = 4.0 * config.particle_radius;
        let mut names = std::collections::HashSet::new();
        for name in set.columns() {
            if name.is_empty() || name.starts_with('.') || !names.insert(name.clone()) {
                return Err(invalid("probes.name", format!("{name:?}"), "a non-empty name used once"));
            }
        }
        let mut faces = Vec::new();
        for p in &set.points {
            if !(p.radius.is_finite() && p.radius > 0.0) {
                return Err(invalid("probes.point.radius", p.radius, "a finite number > 0 (m)"));
            }
            if !container.contains(p.position) {
                return Err(invalid("probes.point.position", format!("{:?}", p.position), "inside the container"));
            }
            faces.push(sensor_face(p, &container, h));
        }
        for p in &set.heights {
            let [x, z] = p.position;
            let inside =
                (container.min.x..=container.max.x).contains(&x) && (container.min.z..=container.max.z).contains(&z);
            if !inside {
                return Err(invalid(
                    "probes.height.position",
                    format!("{:?}", p.position),
                    "inside the container's x and z",
                ));
            }
        }
        let spacing = crate::boundary::sampling::SamplingParams::for_radius(config.particle_radius).spacing;
        let (mut centroids, mut static_rank) = (Vec::new(), Vec::new());
        for f in &set.forces {
            let Some(solid) = config.solids.get(f.solid) else {
                return Err(invalid(
                    "probes.force.solid",
                    f.solid,
                    &format!("the index of a [[solids]] entry (0 to {})", config.solids.len() as i64 - 1),
                ));
            };
            let mesh = solid.world_mesh(spacing);
            let centre = mass_properties(&mesh.vertices, &mesh.triangles, 1.0).map(|m| m.center_of_mass);
            centroids.push(
                centre.unwrap_or_else(|| mesh.vertices.iter().sum::<Vec3>() / mesh.vertices.len().max(1) as Real),
            );
            let moving = solid.is_moving();
            static_rank.push((!moving).then(|| config.solids[..f.solid].iter().filter(|s| !s.is_moving()).count()));
        }
        let grid = UniformGrid::new(container, h);
        let on_walls = faces.iter().any(|f| f.1.is_some());
        // Wall sensors read the tracked boundary impulses where the solver has them (else the extrapolation).
        let tracked = (on_walls || !set.forces.is_empty()) && world.track_static_solid_forces();
        if !tracked && !set.forces.is_empty() {
            return Err(invalid(
                "probes.force",
                world.solver_name(),
                "solver dfsph (force probes read its pressure solves)",
            ));
        }
        let kernel = CubicSpline::new(h);
        let step = 0.25 * config.particle_radius;
        let samples = ((container.max.y - container.min.y) / step).ceil() as usize;
        let gauge_cover = set
            .heights
            .iter()
            .map(|g| {
                let [x, z] = g.position;
                let at = |k: usize| Vec3::new(x, container.min.y + k as Real * step, z);
                (0..=samples).map(|k| kernel_share(at(k), &container, &kernel).max(0.05)).collect()
            })
            .collect();
        Ok(Self { set, faces, centroids, gauge_cover, static_rank, kernel, grid })
    }

    /// The probes.
    pub fn set(&self) -> &ProbeSet {
        &self.set
    }

    /// Reads every probe from the world's current state (forces: of its last step).
    pub fn sample(&mut self, world: &World) -> Readings {
        let particles = world.particles();
        self.grid.rebuild(&particles.positions);
        let gravity = world.config().gravity;
        let impulses = world.static_boundary_impulses();
        let dt = world.last_solver_report().dt;
        let pressures = self
            .faces
            .iter()
            .map(|(face, wall)| match wall {
                Some(wall) if impulses.len() == particles.len() && dt > 0.0 => {
                    face.iter().map(|&(q, w)| w * self.wall_pressure_at(q, wall, impulses, dt, world)).sum()
                }
                _ => face.iter().map(|&(q, w)| w * self.pressure_at(q, world, gravity)).sum(),
            })
            .collect();
        let heights = (0..self.set.heights.len()).map(|g| self.height_at(g, world)).collect();
        let forces = (0..self.set.forces.len()).map(|k| self.force(k, world)).collect();
        Readings { time: world.time_f64(), pressures, heights, forces }
    }

    /// Adami et al. 2012 eq. (27) at `q` (m) with a fixed wall (Pa); 0 without fluid in the support.
    fn pressure_at(&self, q: Vec3, world: &World, gravity: Vec3) -> Real {
        let p = world.particles();
        let (mut num, mut den, mut hydro) = (0.0f64, 0.0f64, Vec3::ZERO);
        self.grid.for_each_within(q, self.kernel.support(), |j, xj| {
            let j = j as usize;
            let w = self.kernel.w((q - xj).length());
            num += (p.pressures[j] * w) as f64;
            den += w as f64;
            hydro += (p.densities[j] * w) * (q - xj);
        });
        if den <= 0.0 { 0.0 } else { ((num + gravity.dot(hydro) as f64) / den) as Real }
    }

    /// The fluid's normal force per area (Pa) on `wall` at its point `s` (m) in the last step of length `dt` (s).
    fn wall_pressure_at(&self, s: Vec3, wall: &Wall, impulses: &[Vec3], dt: Real, world: &World) -> Real {
        let h = self.kernel.support();
        let x = &world.particles().positions;
        let mut sum = 0.0f64;
        self.grid.for_each_within(s, std::f32::consts::SQRT_2 * h, |i, _| {
            let d = x[i as usize] - s;
            let normal = d.dot(wall.normal);
            if normal.abs() < h {
                let w = w2((d - normal * wall.normal).length(), h);
                sum += (impulses[i as usize].dot(wall.normal) * w) as f64;
            }
        });
        (sum / (dt * face_share(s, wall, &world.config().container, h)) as f64) as Real
    }

    /// The highest y (m) on the vertical line through `xz` where the volume fraction falls through ½.
    fn height_at(&self, g: usize, world: &World) -> Real {
        let [x, z] = self.set.heights[g].position;
        let p = world.particles();
        let container = world.config().container;
        let volume = p.mass / world.config().fluid.rest_density;
        let step = 0.25 * world.config().particle_radius;
        let fraction = |k: usize| {
            let q = Vec3::new(x, container.min.y + k as Real * step, z);
            let mut phi = 0.0;
            self.grid
                .for_each_within(q, self.kernel.support(), |_, xj| phi += volume * self.kernel.w((q - xj).length()));
            phi / self.gauge_cover[g][k]
        };
        let samples = self.gauge_cover[g].len() - 1;
        let mut above = (container.min.y + samples as Real * step, fraction(samples));
        for k in (0..samples).rev() {
            let y = container.min.y + k as Real * step;
            let phi = fraction(k);
            if phi >= 0.5 {
                let t = if above.1 < phi { (phi - 0.5) / (phi - above.1) } else { 0.0 };
                return y + t * (above.0 - y);
            }
            above = (y, phi);
        }
        container.min.y
    }

    /// Force (N) and moment about the centroid (N·m) of the fluid on force probe `k`'s solid in the last step.
    fn force(&self, k: usize, world: &World) -> (Vec3, Vec3) {
        let dt = world.last_solver_report().dt;
        if dt <= 0.0 {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        let index = self.set.forces[k].solid;
        let c0 = self.centroids[k];
        if let Some(rank) = self.static_rank[k] {
            let (j, l) = world.static_solid_impulses().get(rank).copied().unwrap_or_default();
            return (j / dt, (l - c0.cross(j)) / dt);
        }
        let Some(s) = world.moving_solids().and_then(|m| m.solids.iter().find(|s| s.solid_index == index)) else {
            return (Vec3::ZERO, Vec3::ZERO);
        };
        let j = s.fluid_impulse;
        match s.body() {
            // A rigid body's angular impulse is about its centre of mass, the centroid of its uniform volume.
            Some(_) => (j / dt, s.fluid_angular_impulse / dt),
            None => {
                let pose = s.pose(world.time());
                let c = pose.rotation * c0 + pose.translation;
                (j / dt, (s.fluid_angular_impulse - c.cross(j)) / dt)
            }
        }
    }
}

/// Quadrature points per axis of [`kernel_share`] and [`face_share`].
const SHARE_POINTS: usize = 12;

/// ∫ W(q − x) dx over the part of the support that lies in `region`: 1 far from its faces, ½ on a face.
fn kernel_share(q: Vec3, region: &crate::Aabb, kernel: &CubicSpline) -> Real {
    let h = kernel.support();
    let cell = 2.0 * h / SHARE_POINTS as Real;
    let (mut inside, mut total) = (0.0, 0.0);
    for k in 0..SHARE_POINTS.pow(3) {
        let idx = [k % SHARE_POINTS, (k / SHARE_POINTS) % SHARE_POINTS, k / (SHARE_POINTS * SHARE_POINTS)];
        let o = Vec3::from(idx.map(|i| (i as Real + 0.5) * cell - h));
        let w = kernel.w(o.length());
        total += w;
        if region.contains(q + o) {
            inside += w;
        }
    }
    inside / total
}

/// The 2D cubic spline of support `h` (m) at distance `r` (m), normalised over the plane (1/m²).
fn w2(r: Real, h: Real) -> Real {
    let q = r / h;
    let f = if q <= 0.5 {
        6.0 * (q - 1.0) * q * q + 1.0
    } else if q < 1.0 {
        2.0 * (1.0 - q).powi(3)
    } else {
        0.0
    };
    40.0 / (7.0 * std::f32::consts::PI * h * h) * f
}

/// ∫ W₂(s − x) dA over the part of `wall`'s support disc around its point `s` that lies on the container face.
fn face_share(s: Vec3, wall: &Wall, container: &crate::Aabb, h: Real) -> Real {
    let axis = wall.normal.abs().max_position();
    let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
    let cell = 2.0 * h / SHARE_POINTS as Real;
    let (mut inside, mut total) = (0.0, 0.0);
    for k in 0..SHARE_POINTS * SHARE_POINTS {
        let (u, v) = ((k % SHARE_POINTS) as Real, (k / SHARE_POINTS) as Real);
        let (du, dv) = ((u + 0.5) * cell - h, (v + 0.5) * cell - h);
        let w = w2((du * du + dv * dv).sqrt(), h);
        total += w;
        let (pa, pb) = (s[a] + du, s[b] + dv);
        if (container.min[a]..=container.max[a]).contains(&pa) && (container.min[b]..=container.max[b]).contains(&pb) {
            inside += w;
        }
    }
    inside / total
}

/// A pressure sensor's face points (m) with their quadrature weights, and the wall it sits in.
type SensorFace = (Vec<(Vec3, Real)>, Option<Wall>);

/// A container face a pressure sensor sits in.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Wall {
    /// Outward unit normal (out of the fluid, into the wall).
    normal: Vec3,
}

/// The 7-point quadrature of a disc (centre weight ¼, six points at √(2/3) of the radius, weight ⅛ each; exact
/// for polynomials to degree 5) on the face of `probe`: in the container face nearest to its centre when that is
/// within `h` (m), moved onto it, else horizontal around the centre.
fn sensor_face(probe: &PointProbe, container: &crate::Aabb, h: Real) -> SensorFace {
    let mut c = probe.position;
    let gaps = [
        c.x - container.min.x,
        container.max.x - c.x,
        c.y - container.min.y,
        container.max.y - c.y,
        c.z - container.min.z,
        container.max.z - c.z,
    ];
    let (face, gap) =
        gaps.iter().enumerate().fold((2, Real::MAX), |best, (k, &g)| if g < best.1 { (k, g) } else { best });
    let wall = (gap <= h).then(|| {
        let axis = face / 2;
        let sign = if face % 2 == 0 { -1.0 } else { 1.0 };
        c[axis] = if face % 2 == 0 { container.min[axis] } else { container.max[axis] };
        (axis, Wall { normal: sign * Vec3::AXES[axis] })
    });
    let (t1, t2) = match wall.map_or(1, |w| w.0) {
        0 => (Vec3::Y, Vec3::Z),
        1 => (Vec3::X, Vec3::Z),
        _ => (Vec3::X, Vec3::Y),
    };
    let ring = probe.radius * (2.0 as Real / 3.0).sqrt();
    let mut points = vec![(c, 0.25)];
    for k in 0..6 {
        let a = k as Real * std::f32::consts::FRAC_PI_3;
        points.push((c + ring * (a.cos() * t1 + a.sin() * t2), 0.125));
    }
    (points, wall.map(|w| w.1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Aabb;

    #[test]
    fn the_disc_rule_averages_quartics_exactly_and_lies_in_the_nearest_wall() {
        let container = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let probe = PointProbe { name: "P".into(), position: Vec3::new(0.001, 0.5, 0.5), radius: 0.1 };
        let (points, wall) = sensor_face(&probe, &container, 0.04);
        assert_eq!(wall, Some(Wall { normal: -Vec3::X }));
        assert!(points.iter().all(|(q, _)| q.x == 0.0), "the face lies in the wall");
        let probe = PointProbe { position: Vec3::new(0.0, 0.5, 0.5), ..probe };
        let mean = |f: &dyn Fn(Vec3) -> Real| points.iter().map(|&(q, w)| w * f(q - probe.position)).sum::<Real>();
        // Over a disc of radius R: ⟨y²⟩ = R²/4, ⟨y⁴⟩ = R⁴/8, ⟨y²z²⟩ = R⁴/24.
        assert!((mean(&|d| d.y * d.y) - 0.01 / 4.0).abs() < 1e-7);
        assert!((mean(&|d| d.y.powi(4)) - 1e-4 / 8.0).abs() < 1e-8);
        assert!((mean(&|d| d.y * d.y * d.z * d.z) - 1e-4 / 24.0).abs() < 1e-8);
        let open = PointProbe { position: Vec3::splat(0.5), ..probe };
        let (points, wall) = sensor_face(&open, &container, 0.04);
        assert!(wall.is_none() && points.iter().all(|(q, _)| q.y == 0.5));
    }
}
