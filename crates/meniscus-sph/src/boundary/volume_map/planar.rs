//! The boundary terms of a flat wall as functions of the distance d from it, for the fluid's own lattice
//! continued into the wall: layers at depths r, 3r, 5r, … below the surface, laterally averaged, each point
//! carrying the fluid particle's m/ρ₀ = 1/Σ W of the full lattice. This is the wall a fluid lattice at rest
//! expects: its first layer, at r from the wall, reads ρ₀ — the consistency the particle mass is calibrated for
//! ([`crate::World`]) and the one boundary particles are laid out for. The solid half-space integrated exactly
//! would read 4 % more there with h = 4r (`tests::a_lattice_resting_on_a_map_floor_reads_rest_density`).
//!
//! A map stores each node's departure from the flat wall behind its tangent plane (what corners, edges and
//! curvature add or take away, from the exact integrals) and adds it to this profile at run time.

use crate::boundary::morris::BETA_MAX;
use crate::boundary::wall_tables::FRICTION_EPS;
use crate::kernels::CubicSpline;
use crate::{Real, Vec3};
use std::f64::consts::PI;

/// Table entries over d ∈ [−h, h].
const ENTRIES: usize = 512;

/// The wall terms of one flat wall, per unit ρ₀.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct WallTerms {
    /// Boundary volume V (dimensionless).
    pub(crate) volume: Real,
    /// dV/dd (1/m).
    pub(crate) slope: Real,
    /// Friction tensor's normal and tangential coefficients (1/m⁴).
    pub(crate) friction: [Real; 2],
    /// Boundary neighbours within the support.
    pub(crate) count: Real,
}

/// The lattice wall tabulated over d ∈ [−h, h].
#[derive(Debug, Clone)]
pub(crate) struct PlanarProfiles {
    h: Real,
    lattice: Vec<WallTerms>,
}

/// The in-plane integrals over a plane at normal offset z of W, and of the friction integrand's normal and
/// tangential parts (β = 1): A(z) = ∫∫ W, Tₙ(z) = ∫∫ z² W'(s)/s/(s² + ε h²), Tₜ(z) = ∫∫ (ρ²/2) W'(s)/s/(s² + ε h²).
fn in_plane(kernel: &CubicSpline, z: f64) -> [f64; 3] {
    let h = kernel.support() as f64;
    let eps = FRICTION_EPS as f64 * h * h;
    if z.abs() >= h {
        return [0.0; 3];
    }
    let reach = (h * h - z * z).sqrt();
    let n = 400;
    let dr = reach / n as f64;
    let mut out = [0.0; 3];
    for k in 0..n {
        let rho = (k as f64 + 0.5) * dr;
        let s = (rho * rho + z * z).sqrt();
        let w = kernel.w(s as Real) as f64;
        let dw = kernel.grad(Vec3::new(s as Real, 0.0, 0.0)).x as f64;
        let ring = 2.0 * PI * rho * dr;
        let rub = dw / s / (s * s + eps);
        out[0] += ring * w;
        out[1] += ring * z * z * rub;
        out[2] += ring * 0.5 * rho * rho * rub;
    }
    out
}

/// Morris's β for a point at depth `depth` below the wall, seen from distance `d` above it.
fn beta(d: f64, depth: f64) -> f64 {
    if d > 0.0 { (1.0 + depth / d).min(BETA_MAX as f64) } else { BETA_MAX as f64 }
}

impl PlanarProfiles {
    /// The profiles for `kernel` and a fluid lattice of particle radius `radius` (m) whose full-lattice kernel
    /// sum is `lattice_sum` (1/m³).
    pub(crate) fn new(kernel: &CubicSpline, radius: Real, lattice_sum: Real) -> Self {
        let h = kernel.support() as f64;
        let (r, spacing) = (radius as f64, 2.0 * radius as f64);
        let layer_weight = 1.0 / (lattice_sum as f64 * spacing * spacing);
        let at = |k: usize| -h + 2.0 * h * k as f64 / (ENTRIES - 1) as f64;
        let mut lattice = Vec::with_capacity(ENTRIES);
        for k in 0..ENTRIES {
            let d = at(k);
            // The lattice continued: layers at depths r, 3r, …
            let mut l = [0.0; 4];
            let mut depth = r;
            while d + depth < h {
                let [a, tn, tt] = in_plane(kernel, d + depth);
                let b = beta(d, depth);
                l[0] += a * layer_weight;
                l[1] += b * tn * layer_weight;
                l[2] += b * tt * layer_weight;
                l[3] += PI * (h * h - (d + depth).powi(2)) / (spacing * spacing);
                depth += spacing;
            }
            lattice.push(WallTerms {
                volume: l[0] as Real,
                slope: 0.0,
                friction: [l[1] as Real, l[2] as Real],
                count: l[3] as Real,
            });
        }
        // The lattice wall's slope from its table (its layers are discrete, so no closed form is simpler).
        let dd = (2.0 * h / (ENTRIES - 1) as f64) as Real;
        for k in 0..ENTRIES {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(ENTRIES - 1));
            lattice[k].slope = (lattice[b].volume - lattice[a].volume) / ((b - a) as Real * dd);
        }
        Self { h: h as Real, lattice }
    }

    /// The lattice wall's terms at distance `d` (m).
    pub(crate) fn lattice(&self, d: Real) -> WallTerms {
        self.lookup(&self.lattice, d)
    }

    fn lookup(&self, table: &[WallTerms], d: Real) -> WallTerms {
        if d >= self.h {
            return WallTerms::default();
        }
        let u = ((d + self.h) / (2.0 * self.h) * (ENTRIES - 1) as Real).max(0.0);
        let k = (u as usize).min(ENTRIES - 2);
        let t = (u - k as Real).min(1.0);
        let (a, b) = (table[k], table[k + 1]);
        let mix = |x: Real, y: Real| x + (y - x) * t;
        WallTerms {
            volume: mix(a.volume, b.volume),
            slope: mix(a.slope, b.slope),
            friction: [mix(a.friction[0], b.friction[0]), mix(a.friction[1], b.friction[1])],
            count: mix(a.count, b.count),
        }
    }
}
