//! Spray, foam and air bubbles as diffuse particles: Ihmsen, Akinci, Akinci & Teschner 2012, "Unified spray,
//! foam and air bubbles for particle-based fluids" (The Visual Computer 28). A secondary, one-way coupled
//! particle set: the fluid seeds it and carries it, it never acts back on the fluid.
//!
//! Per fluid particle `i`, with neighbours `j` within the support `h` and the radial weight
//! `W̃(x) = 1 − |x|/h` (eq. 2):
//! - trapped air `I_ta = Φ(Σⱼ |vᵢⱼ| (1 − v̂ᵢⱼ·x̂ᵢⱼ) W̃(xᵢⱼ))` (eq. 3): particles moving towards each other;
//! - wave crests `I_wc = Φ(κ̃ᵢ δᵢᵛⁿ)` with the curvature `κᵢ = Σⱼ (1 − n̂ᵢ·n̂ⱼ) W̃(xᵢⱼ)` over the neighbours
//!   behind the surface (`x̂ⱼᵢ·n̂ᵢ < 0`, eq. 5) and `δᵛⁿ = 1` where the particle moves along its normal
//!   (`v̂ᵢ·n̂ᵢ ≥ 0.6`, eq. 6); normals `n = −∇c/|∇c|` from the colour field `cᵢ = Σⱼ Vⱼ Wᵢⱼ`;
//! - kinetic energy `I_k = Φ(½ |vᵢ|²)` (eq. 7, per unit mass);
//! - `Φ(I, τ_min, τ_max) = (min(I, τ_max) − min(I, τ_min)) / (τ_max − τ_min)` (eq. 1).
//!
//! A fluid particle emits `n_d = I_k (k_ta I_ta + k_wc I_wc) Δt` diffuse particles per step (eq. 8), sampled in
//! the cylinder of radius `r` and height `|vᵢ| Δt` along its velocity (eq. 9), with its velocity. A diffuse
//! particle is spray with fewer than 6 fluid neighbours, a bubble with more than 20, foam otherwise (Section 5),
//! and moves as such (eqs. 10–12): spray ballistically, foam with the fluid's interpolated velocity ṽ_f, bubbles
//! by `v ← v + Δt (−k_b g) + k_d (ṽ_f − v)`. Foam ages and vanishes after its lifetime.
//!
//! Deterministic: the random numbers of fluid particle `i` in step `s` come from a hash of `(s, i)`, and new
//! particles are appended in fluid-particle order, so a run gives the same diffuse particles at any thread count.

use crate::kernels::CubicSpline;
use crate::neighbors::{NeighborLists, UniformGrid};
use crate::{Aabb, Real, Vec3};
use rayon::prelude::*;

/// What a diffuse particle is (Section 5 of the paper).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum DiffuseKind {
    /// Fewer than `spray_below` fluid neighbours: ballistic.
    Spray = 0,
    /// On the surface: carried by the fluid, ages.
    Foam = 1,
    /// More than `bubble_above` fluid neighbours: buoyant, dragged by the fluid.
    Bubble = 2,
}

/// Parameters of the diffuse particles. The thresholds and rates are the artist's controls of the paper (its
/// Table 1 gives them per scene); the defaults make a dam break at r ≈ 1 cm throw visible spray and foam.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffuseParams {
    /// `[τ_min, τ_max]` of the trapped-air potential (m/s; the paper's 5–20).
    pub trapped_air: [Real; 2],
    /// `[τ_min, τ_max]` of the wave-crest potential (dimensionless curvature; the paper's 2–8).
    pub wave_crest: [Real; 2],
    /// `[τ_min, τ_max]` of the kinetic-energy potential, per unit mass (J/kg = m²/s²).
    pub kinetic_energy: [Real; 2],
    /// `k_ta`: diffuse particles per second per fluid particle at full trapped-air and kinetic potential.
    pub trapped_air_rate: Real,
    /// `k_wc`: the same for wave crests.
    pub wave_crest_rate: Real,
    /// Foam lifetime (s); each foam particle gets between half and 1.5 times of it.
    pub lifetime: Real,
    /// Buoyancy `k_b` of bubbles (dimensionless multiple of −g).
    pub buoyancy: Real,
    /// Drag `k_d` of bubbles towards the fluid velocity per step (0–1).
    pub drag: Real,
    /// Fluid neighbours below which a diffuse particle is spray.
    pub spray_below: u32,
    /// Fluid neighbours above which it is a bubble.
    pub bubble_above: u32,
    /// Most diffuse particles alive at once; generation pauses at the limit.
    pub max_particles: usize,
}

impl Default for DiffuseParams {
    fn default() -> Self {
        Self {
            trapped_air: [5.0, 20.0],
            wave_crest: [2.0, 8.0],
            kinetic_energy: [0.5 * 0.5 * 0.5, 0.5 * 2.0 * 2.0],
            trapped_air_rate: 400.0,
            wave_crest_rate: 400.0,
            lifetime: 3.0,
            buoyancy: 2.0,
            drag: 0.8,
            spray_below: 6,
            bubble_above: 20,
            max_particles: 2_000_000,
        }
    }
}

impl DiffuseParams {
    /// The first parameter out of range, with its value.
    pub fn invalid_field(&self) -> Option<(&'static str, Real)> {
        let ranges = [
            ("trapped_air", self.trapped_air),
            ("wave_crest", self.wave_crest),
            ("kinetic_energy", self.kinetic_energy),
        ];
        for (name, [lo, hi]) in ranges {
            if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
                return Some((name, hi));
            }
        }
        let non_negative = [
            ("trapped_air_rate", self.trapped_air_rate),
            ("wave_crest_rate", self.wave_crest_rate),
            ("lifetime", self.lifetime),
            ("buoyancy", self.buoyancy),
        ];
        if let Some(&(n, v)) = non_negative.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            return Some((n, v));
        }
        if !(0.0..=1.0).contains(&self.drag) {
            return Some(("drag", self.drag));
        }
        (self.bubble_above < self.spray_below).then_some(("bubble_above", self.bubble_above as Real))
    }
}

/// The diffuse particles, one array per field.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DiffuseParticles {
    /// Positions (m).
    pub positions: Vec<Vec3>,
    /// Velocities (m/s).
    pub velocities: Vec<Vec3>,
    /// Remaining lifetime (s); only foam ages.
    pub lifetimes: Vec<Real>,
    /// Spray, foam or bubble, as of the last step.
    pub kinds: Vec<DiffuseKind>,
}

/// The fluid as the diffuse particles see it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FluidView<'a> {
    /// Fluid positions (m).
    pub positions: &'a [Vec3],
    /// Fluid velocities (m/s).
    pub velocities: &'a [Vec3],
    /// Fluid densities (kg/m³).
    pub densities: &'a [Real],
    /// Particle mass (kg).
    pub mass: Real,
    /// Rest density (kg/m³), for particles without a density of their own (the grid solver's markers).
    pub rest_density: Real,
    /// Particle radius (m): the generation cylinder's radius.
    pub radius: Real,
    /// Gravity (m/s²).
    pub gravity: Vec3,
    /// Where diffuse particles may live (m): the container.
    pub domain: Aabb,
    /// The solver's neighbour search of this step, if it keeps one: its grid (binned at the step's start, so
    /// up to one step's motion stale, which the diffuse particles do not notice) and the fluid particles'
    /// neighbour lists within `h` (self excluded). Without it the step bins the fluid itself.
    pub search: Option<(&'a UniformGrid, &'a NeighborLists)>,
}

/// How the fluid's neighbours are found: the solver's lists, or a grid binned here.
#[derive(Clone, Copy)]
enum Search<'a> {
    Lists(&'a UniformGrid, &'a NeighborLists),
    Grid(&'a UniformGrid),
}

impl Search<'_> {
    fn grid(&self) -> &UniformGrid {
        match self {
            Self::Lists(g, _) | Self::Grid(g) => g,
        }
    }

    /// Calls `f(j, xⱼ)` for every fluid neighbour `j ≠ i` of fluid particle `i` within `h`.
    #[inline]
    fn for_each_neighbor(&self, fluid: &FluidView<'_>, i: usize, h: Real, mut f: impl FnMut(usize, Vec3)) {
        let xi = fluid.positions[i];
        match self {
            Self::Lists(_, lists) => lists.of(i).iter().for_each(|&j| f(j as usize, fluid.positions[j as usize])),
            Self::Grid(grid) => grid.for_each_within(xi, h, |j, xj| {
                if j as usize != i {
                    f(j as usize, xj);
                }
            }),
        }
    }
}

impl DiffuseParticles {
    /// Number of diffuse particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there is none.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Count of each kind: (spray, foam, bubbles).
    pub fn counts(&self) -> (usize, usize, usize) {
        self.kinds.iter().fold((0, 0, 0), |(s, f, b), k| match k {
            DiffuseKind::Spray => (s + 1, f, b),
            DiffuseKind::Foam => (s, f + 1, b),
            DiffuseKind::Bubble => (s, f, b + 1),
        })
    }

    /// One step of length `dt` (s) after the fluid's step number `step`: moves, reclassifies and ages the
    /// particles, drops the expired and escaped ones, then seeds new ones from `fluid`.
    pub(crate) fn step(
        &mut self,
        fluid: &FluidView<'_>,
        kernel: &CubicSpline,
        step: u64,
        dt: Real,
        params: &DiffuseParams,
    ) {
        let h = kernel.support();
        let own;
        let search = match fluid.search {
            Some((grid, lists)) if lists.len() == fluid.positions.len() => Search::Lists(grid, lists),
            _ => {
                let mut grid = UniformGrid::new(fluid.domain, h);
                grid.rebuild(fluid.positions);
                own = grid;
                Search::Grid(&own)
            }
        };
        self.advect(fluid, search.grid(), kernel, dt, params);
        if self.len() < params.max_particles {
            let born = seed(fluid, search, kernel, step, dt, params);
            let room = params.max_particles - self.len();
            for (x, v, life) in born.into_iter().take(room) {
                self.positions.push(x);
                self.velocities.push(v);
                self.lifetimes.push(life);
                self.kinds.push(DiffuseKind::Foam);
            }
        }
    }

    /// Eqs. 10–12 and the foam's ageing; removes what expired or left the domain.
    fn advect(&mut self, fluid: &FluidView<'_>, grid: &UniformGrid, kernel: &CubicSpline, dt: Real, p: &DiffuseParams) {
        let h = kernel.support();
        let moved: Vec<Option<(Vec3, Vec3, Real, DiffuseKind)>> = (0..self.len())
            .into_par_iter()
            .map(|k| {
                let x = self.positions[k];
                let (count, fluid_velocity) = fluid_velocity_at(fluid, grid, kernel, x, h);
                let kind = classify(count, p);
                let (v, life) = match kind {
                    DiffuseKind::Spray => (self.velocities[k] + fluid.gravity * dt, self.lifetimes[k]),
                    DiffuseKind::Foam => (fluid_velocity, self.lifetimes[k] - dt),
                    DiffuseKind::Bubble => {
                        let v = self.velocities[k];
                        (v - p.buoyancy * fluid.gravity * dt + p.drag * (fluid_velocity - v), self.lifetimes[k])
                    }
                };
                let x = x + v * dt;
                (life > 0.0 && fluid.domain.contains(x)).then_some((x, v, life, kind))
            })
            .collect();
        self.positions.clear();
        self.velocities.clear();
        self.lifetimes.clear();
        self.kinds.clear();
        for (x, v, life, kind) in moved.into_iter().flatten() {
            self.positions.push(x);
            self.velocities.push(v);
            self.lifetimes.push(life);
            self.kinds.push(kind);
        }
    }
}

/// Spray, foam or bubble by the fluid neighbour count.
fn classify(count: u32, p: &DiffuseParams) -> DiffuseKind {
    if count < p.spray_below {
        DiffuseKind::Spray
    } else if count > p.bubble_above {
        DiffuseKind::Bubble
    } else {
        DiffuseKind::Foam
    }
}

/// Fluid neighbours within `h` of `x` and the fluid's velocity there, `ṽ_f = Σ vⱼ Wⱼ / Σ Wⱼ` (m/s).
fn fluid_velocity_at(fluid: &FluidView<'_>, grid: &UniformGrid, kernel: &CubicSpline, x: Vec3, h: Real) -> (u32, Vec3) {
    let (mut count, mut weight, mut sum) = (0u32, 0.0, Vec3::ZERO);
    grid.for_each_within(x, h, |j, xj| {
        let w = kernel.w((x - xj).length());
        count += 1;
        weight += w;
        sum += w * fluid.velocities[j as usize];
    });
    (count, if weight > 0.0 { sum / weight } else { Vec3::ZERO })
}

/// `Φ` of eq. 1.
fn clamp_potential(value: Real, [lo, hi]: [Real; 2]) -> Real {
    (value.min(hi) - value.min(lo)) / (hi - lo)
}

/// New diffuse particles `(x, v, lifetime)` of this step, in fluid-particle order.
fn seed(
    fluid: &FluidView<'_>,
    search: Search<'_>,
    kernel: &CubicSpline,
    step: u64,
    dt: Real,
    p: &DiffuseParams,
) -> Vec<(Vec3, Vec3, Real)> {
    let h = kernel.support();
    let n = fluid.positions.len();
    // Colour-field normals n = −∇c/|∇c|, only near the surface: in the bulk ∇c is noise, and its direction
    // would make every bulk neighbour look curved. A flat free surface has |∇c| h ≈ 1.5 on the rest lattice.
    let normals: Vec<Vec3> = (0..n)
        .into_par_iter()
        .map(|i| {
            let xi = fluid.positions[i];
            let mut grad = Vec3::ZERO;
            search.for_each_neighbor(fluid, i, h, |j, xj| {
                let rho = fluid.densities[j];
                let rho = if rho > 0.0 { rho } else { fluid.rest_density };
                grad += fluid.mass / rho * kernel.grad(xi - xj);
            });
            if grad.length() * h > SURFACE_GRADIENT { -grad.normalize() } else { Vec3::ZERO }
        })
        .collect();
    (0..n)
        .into_par_iter()
        .flat_map_iter(|i| {
            let potential = potentials(fluid, search, &normals, i, h, p);
            let rate = potential.kinetic
                * (p.trapped_air_rate * potential.trapped_air + p.wave_crest_rate * potential.wave_crest);
            let mut rng = Rng::new(step, i as u64);
            let expected = rate * dt;
            let count = expected.floor() as u32 + u32::from(rng.next() < expected.fract());
            let (xi, vi) = (fluid.positions[i], fluid.velocities[i]);
            (0..count).map(move |_| sample_cylinder(xi, vi, fluid.radius, dt, p.lifetime, &mut rng)).collect::<Vec<_>>()
        })
        .collect()
}

/// The three potentials of fluid particle `i`, each in `[0, 1]`.
struct Potentials {
    trapped_air: Real,
    wave_crest: Real,
    kinetic: Real,
}

fn potentials(
    fluid: &FluidView<'_>,
    search: Search<'_>,
    normals: &[Vec3],
    i: usize,
    h: Real,
    p: &DiffuseParams,
) -> Potentials {
    let (xi, vi, ni) = (fluid.positions[i], fluid.velocities[i], normals[i]);
    let kinetic = clamp_potential(0.5 * vi.length_squared(), p.kinetic_energy);
    if kinetic == 0.0 {
        return Potentials { trapped_air: 0.0, wave_crest: 0.0, kinetic };
    }
    let (mut diff, mut curvature) = (0.0, 0.0);
    search.for_each_neighbor(fluid, i, h, |j, xj| {
        let xij = xi - xj;
        let d = xij.length();
        if d == 0.0 {
            return;
        }
        let weight = 1.0 - d / h;
        let vij = vi - fluid.velocities[j];
        let speed = vij.length();
        if speed > 0.0 {
            diff += speed * (1.0 - (vij / speed).dot(xij / d)) * weight;
        }
        // Convex parts only: surface neighbours behind the surface (x̂ⱼᵢ·n̂ᵢ < 0).
        if ni != Vec3::ZERO && normals[j] != Vec3::ZERO && (-xij).dot(ni) < 0.0 {
            curvature += (1.0 - ni.dot(normals[j])) * weight;
        }
    });
    let moving_out = ni != Vec3::ZERO && vi.normalize_or_zero().dot(ni) >= 0.6;
    Potentials {
        trapped_air: clamp_potential(diff, p.trapped_air),
        wave_crest: if moving_out { clamp_potential(curvature, p.wave_crest) } else { 0.0 },
        kinetic,
    }
}

/// Eq. 9: a point in the cylinder of radius `radius` (m) and height `|v| dt` along `v` from `x`, with the fluid
/// particle's velocity and a foam lifetime between ½ and 3/2 of `lifetime` (s).
fn sample_cylinder(x: Vec3, v: Vec3, radius: Real, dt: Real, lifetime: Real, rng: &mut Rng) -> (Vec3, Vec3, Real) {
    let axis = v.normalize_or_zero();
    let (e1, e2) = if axis == Vec3::ZERO { (Vec3::X, Vec3::Z) } else { axis.any_orthonormal_pair() };
    let r = radius * rng.next().sqrt();
    let theta = std::f32::consts::TAU * rng.next();
    let along = rng.next() * v.length() * dt;
    let position = x + r * theta.cos() * e1 + r * theta.sin() * e2 + along * axis;
    (position, v, lifetime * (0.5 + rng.next()))
}

/// `|∇c| h` above which a fluid particle is taken to be at the surface and gets a normal (a third of the
/// rest lattice's flat free surface value).
const SURFACE_GRADIENT: Real = 0.5;

/// SplitMix64 keyed by (step, particle): reproducible at any thread count.
struct Rng(u64);

impl Rng {
    fn new(step: u64, particle: u64) -> Self {
        Self(step.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ particle.wrapping_mul(0xD1B5_4A32_D192_ED03))
    }

    /// Uniform in `[0, 1)`.
    fn next(&mut self) -> Real {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as Real / (1u64 << 24) as Real
    }
}

#[cfg(test)]
#[path = "diffuse_ihmsen2012/tests.rs"]
mod tests;
