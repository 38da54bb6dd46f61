//! The integrals a volume map stores at each node near the surface (Bender, Kugelstadt, Weiler & Koschier 2019,
//! "Volume maps: an implicit boundary representation for SPH", MIG, Sec. 4):
//!
//! - the boundary volume V(x) = ∫_solid W(x − y) dy (dimensionless; 1 deep inside, 0 beyond the support), so that
//!   the boundary's density contribution is ρ₀ V(x) and its gradient term ρ₀ ∇V(x), the continuous limit of
//!   Akinci's Σᵦ ψᵦ Wᵢᵦ and Σᵦ ψᵦ ∇Wᵢᵦ;
//! - the wall-friction tensor F(x) = ∫_solid β(y) (x − y) ⊗ ∇W(x − y) / (|x − y|² + ε h²) dy (1/m⁴), the continuous
//!   form of the particles' friction sum Σᵦ ψᵦ βᵢᵦ (v·xᵢᵦ)/(|xᵢᵦ|² + ε h²) ∇Wᵢᵦ = ρ₀ F v, with the Morris et al. 1997
//!   factor β(y) = min(1.5, 1 + depth(y)/φ(x)) of the point's depth below the surface.
//!
//! Both are integrated in spherical coordinates about the node: a product rule over directions (Gauss–Legendre
//! in cos θ, uniform in φ) and, along each ray, the inside intervals of the piecewise-linear signed distance
//! sampled at `RAY_SAMPLES` points; V's radial integral is then exact (the cubic spline's ∫ W s² ds in closed
//! form), the friction's by three-point Gauss–Legendre per interval. The same rays and segments integrate the
//! half-space behind the node's tangent plane, and the map keeps the difference ([`NodeIntegrals`]).

use super::grid::LinearPhi;
use crate::boundary::morris::BETA_MAX;
use crate::boundary::wall_tables::FRICTION_EPS;
use crate::kernels::CubicSpline;
use crate::{Real, Vec3};
use std::f64::consts::PI;

/// Gauss–Legendre nodes in cos θ.
const POLAR: usize = 8;
/// Uniform azimuths.
const AZIMUTHS: usize = 16;
/// Signed-distance samples along a ray, beyond the node itself.
const RAY_SAMPLES: usize = 8;

/// The direction set and the kernel.
#[derive(Debug, Clone)]
pub(crate) struct Quadrature {
    /// Unit directions and their solid-angle weights (sum 4π).
    directions: Vec<(Vec3, Real)>,
    kernel: CubicSpline,
    /// Per radial segment k: the friction integral of segments k.. of a ray all solid with β = β_max.
    capped_friction: [Real; RAY_SAMPLES],
}

/// A node's integrals over the solid and over the half-space behind its tangent plane (the flat wall at the same
/// distance, normal ∇φ), both with the same rays and radial segments, so that their difference vanishes where
/// the surface is flat whatever the angular rule: V, and the friction tensor F (xx, yy, zz, xy, xz, yz).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct NodeIntegrals {
    pub(crate) volume: Real,
    pub(crate) friction: [Real; 6],
    pub(crate) flat_volume: Real,
    pub(crate) flat_friction: [Real; 6],
}

impl Quadrature {
    pub(crate) fn new(kernel: CubicSpline) -> Self {
        let mut q = Self { directions: Self::directions(), kernel, capped_friction: [0.0; RAY_SAMPLES] };
        let ds = kernel.support() / RAY_SAMPLES as Real;
        // A ray all solid from segment k on, with β at its cap (φ far below −depth/(β_max − 1)).
        for k in (0..RAY_SAMPLES).rev() {
            let deep = -1.0e6 * kernel.support();
            let next = q.capped_friction.get(k + 1).copied().unwrap_or(0.0);
            q.capped_friction[k] = next + q.segment(k, ds, (deep, deep), 1.0e-6 * kernel.support()).1;
        }
        q
    }

    fn directions() -> Vec<(Vec3, Real)> {
        let (mu, w) = gauss_legendre(POLAR);
        let mut directions = Vec::with_capacity(POLAR * AZIMUTHS);
        for (m, wm) in mu.iter().zip(&w) {
            let sin = (1.0 - m * m).max(0.0).sqrt();
            for a in 0..AZIMUTHS {
                let phi = 2.0 * PI * (a as f64 + 0.5) / AZIMUTHS as f64;
                let u = Vec3::new((sin * phi.cos()) as Real, (sin * phi.sin()) as Real, *m as Real);
                directions.push((u, (wm * 2.0 * PI / AZIMUTHS as f64) as Real));
            }
        }
        directions
    }

    /// The integrals at `x` (m), whose signed distance is `phi_x` (m, positive in the fluid) and surface normal
    /// `normal` (unit, into the fluid), from `grid`'s φ.
    pub(crate) fn integrate(&self, grid: &impl LinearPhi, x: Vec3, phi_x: Real, normal: Vec3) -> NodeIntegrals {
        let ds = self.kernel.support() / RAY_SAMPLES as Real;
        let mut out = NodeIntegrals::default();
        for &(u, weight) in &self.directions {
            let actual = self.ray(phi_x, |k| grid.phi_linear(x + (k as Real * ds) * u));
            let flat = self.ray(phi_x, |k| phi_x + k as Real * ds * u.dot(normal));
            out.volume += weight * actual.0;
            out.flat_volume += weight * flat.0;
            add_outer(&mut out.friction, u, weight * actual.1);
            add_outer(&mut out.flat_friction, u, weight * flat.1);
        }
        out
    }

    /// One ray's ∫ W s² ds and friction integral over its inside part, φ at sample k given by `phi(k)`. The march
    /// stops once the rest of the ray cannot reach the surface (φ is 1-Lipschitz): beyond it the ray is all fluid,
    /// or all solid deep enough for β to be at its cap, whose integrals are known.
    fn ray(&self, phi_x: Real, phi: impl Fn(usize) -> Real) -> (Real, Real) {
        let h = self.kernel.support();
        let ds = h / RAY_SAMPLES as Real;
        let (mut volume, mut rub) = (0.0, 0.0);
        let mut p0 = phi_x;
        for k in 0..RAY_SAMPLES {
            let rest = h - k as Real * ds;
            if p0 >= rest {
                break;
            }
            if p0 <= -rest && (phi_x <= 0.0 || -p0 - rest >= (BETA_MAX - 1.0) * phi_x) {
                volume += self.radial_volume(h) - self.radial_volume(k as Real * ds);
                rub += self.capped_friction[k];
                break;
            }
            let p1 = phi(k + 1);
            let (v, f) = self.segment(k, ds, (p0, p1), phi_x);
            (volume, rub) = (volume + v, rub + f);
            p0 = p1;
        }
        (volume, rub)
    }

    /// True when φ around `x` (m) is the flat wall of its tangent plane (distance `phi_x`, unit `normal`) at 26
    /// directions × 3 radii within the support: then the node's excess is zero and its quadrature is skipped (most
    /// nodes of a tank lie against one face only). Within the support the two must agree to 1 % of a node spacing;
    /// farther out only their sign matters.
    pub(crate) fn is_flat(&self, grid: &impl LinearPhi, x: Vec3, phi_x: Real, normal: Vec3) -> bool {
        let h = self.kernel.support();
        let tolerance = 0.01 * grid.spacing();
        (0..27).filter(|&k| k != 13).all(|k| {
            let u = Vec3::new((k % 3) as Real - 1.0, ((k / 3) % 3) as Real - 1.0, (k / 9) as Real - 1.0).normalize();
            [h / 3.0, 2.0 * h / 3.0, h].iter().all(|&s| {
                let flat = phi_x + s * u.dot(normal);
                let actual = grid.phi_linear(x + s * u);
                if flat.abs() < h { (flat - actual).abs() < tolerance } else { (flat < 0.0) == (actual < 0.0) }
            })
        })
    }

    /// Radial segment `k` (length `ds`, m) of a ray whose φ goes linearly from `p.0` to `p.1`: its inside part's
    /// ∫ W s² ds and ∫ β s³ W'(s)/(s² + ε h²) ds (β from the depth −φ, seen from a node at distance `phi_x`).
    fn segment(&self, k: usize, ds: Real, (p0, p1): (Real, Real), phi_x: Real) -> (Real, Real) {
        let Some((a, b)) = inside_part(p0, p1) else { return (0.0, 0.0) };
        let eps = FRICTION_EPS * self.kernel.support() * self.kernel.support();
        let (sa, sb) = ((k as Real + a) * ds, (k as Real + b) * ds);
        let volume = self.radial_volume(sb) - self.radial_volume(sa);
        let phi_at = |s: Real| p0 + (p1 - p0) * (s / ds - k as Real);
        let rub = gauss3(sa, sb, |s| {
            let depth = (-phi_at(s)).max(0.0);
            let beta = if phi_x > 0.0 { (1.0 + depth / phi_x).min(BETA_MAX) } else { BETA_MAX };
            beta * s * s * s * self.dw(s) / (s * s + eps)
        });
        (volume, rub)
    }

    /// Kernel support h (m).
    pub(crate) fn support(&self) -> Real {
        self.kernel.support()
    }

    /// ∫₀^s W(σ) σ² dσ (dimensionless) in closed form for the cubic spline; 4π times it is 1 at s = h.
    pub(crate) fn radial_volume(&self, s: Real) -> Real {
        let h = self.kernel.support() as f64;
        let k = 8.0 / PI; // the spline's constant times h³
        let q = (s as f64 / h).clamp(0.0, 1.0);
        let inner = |q: f64| k * (q.powi(6) - 1.2 * q.powi(5) + q.powi(3) / 3.0);
        let outer = |q: f64| q.powi(3) / 3.0 - 0.75 * q.powi(4) + 0.6 * q.powi(5) - q.powi(6) / 6.0;
        let value = if q <= 0.5 { inner(q) } else { inner(0.5) + 2.0 * k * (outer(q) - outer(0.5)) };
        value as Real
    }

    /// dW/dr at distance `s` (1/m⁴, ≤ 0).
    fn dw(&self, s: Real) -> Real {
        self.kernel.grad(Vec3::new(s, 0.0, 0.0)).x
    }
}

/// The part `[a, b]` of the unit interval where the linear function from `p0` to `p1` is negative (inside).
fn inside_part(p0: Real, p1: Real) -> Option<(Real, Real)> {
    match (p0 < 0.0, p1 < 0.0) {
        (false, false) => None,
        (true, true) => Some((0.0, 1.0)),
        (true, false) => Some((0.0, p0 / (p0 - p1))),
        (false, true) => Some((p0 / (p0 - p1), 1.0)),
    }
}

/// Adds `f u ⊗ u` to the upper triangle `t` (xx, yy, zz, xy, xz, yz).
fn add_outer(t: &mut [Real; 6], u: Vec3, f: Real) {
    t[0] += f * u.x * u.x;
    t[1] += f * u.y * u.y;
    t[2] += f * u.z * u.z;
    t[3] += f * u.x * u.y;
    t[4] += f * u.x * u.z;
    t[5] += f * u.y * u.z;
}

/// Three-point Gauss–Legendre rule for ∫ₐᵇ f.
fn gauss3(a: Real, b: Real, f: impl Fn(Real) -> Real) -> Real {
    const X: Real = 0.774_596_7;
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    half * (5.0 / 9.0 * f(mid - half * X) + 8.0 / 9.0 * f(mid) + 5.0 / 9.0 * f(mid + half * X))
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton iteration on Pₙ).
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut nodes, mut weights) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut derivative = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                (p0, p1) = (p1, ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64);
            }
            derivative = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / derivative;
            x -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        nodes.push(x);
        weights.push(2.0 / ((1.0 - x * x) * derivative * derivative));
    }
    (nodes, weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rules_integrate_what_they_should() {
        let (x, w) = gauss_legendre(POLAR);
        assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-12);
        let x4: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(4)).sum();
        assert!((x4 - 0.4).abs() < 1e-12, "{x4}");
        let q = Quadrature::new(CubicSpline::new(0.1));
        let total: Real = q.directions.iter().map(|d| d.1).sum();
        assert!((total - 4.0 * std::f32::consts::PI).abs() < 1e-4);
        // 4π ∫₀ʰ W s² ds = ∫ W = 1, and the closed form matches a fine midpoint sum halfway.
        assert!((4.0 * std::f32::consts::PI * q.radial_volume(0.1) - 1.0).abs() < 1e-5);
        let n = 20_000;
        let sum: f64 = (0..n)
            .map(|i| {
                let s = (i as f64 + 0.5) * 0.07 / n as f64;
                q.kernel.w(s as Real) as f64 * s * s * 0.07 / n as f64
            })
            .sum();
        assert!((q.radial_volume(0.07) as f64 - sum).abs() < 1e-6 * sum.max(1e-3), "{sum}");
    }
}
