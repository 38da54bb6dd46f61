//! Smoothing kernels. `h` is always the compact support radius (m): every kernel is zero for `r >= h`.
//!
//! Müller et al. 2003, "Particle-Based Fluid Simulation for Interactive Applications" (SCA 2003),
//! eqs. (20)–(22), give poly6, spiky and viscosity; the cubic spline is Monaghan's M4 spline written over the
//! support radius as in SPlisHSPlasH (Koschier et al. 2019, "Smoothed Particle Hydrodynamics Techniques for the
//! Physics Based Simulation of Fluids and Solids", eq. 4). Each kernel integrates to one over its support.

use crate::{Real, Vec3};
use std::f32::consts::PI;
use wide::{CmpGt, CmpLe, f32x4};

/// Müller 2003 eq. (20): `W(r) = 315 / (64 π h⁹) · (h² − r²)³`. Used for density.
#[derive(Clone, Copy, Debug)]
pub struct Poly6 {
    h2: Real,
    /// Normalisation `315 / (64 π h⁹)` (1/m³ · 1/m⁶).
    norm: Real,
    /// Gradient factor `−945 / (32 π h⁹)`.
    grad_norm: Real,
}

impl Poly6 {
    /// Poly6 kernel with support radius `h` (m).
    pub fn new(h: Real) -> Self {
        let h9 = h.powi(9);
        Self { h2: h * h, norm: 315.0 / (64.0 * PI * h9), grad_norm: -945.0 / (32.0 * PI * h9) }
    }

    /// `W(r)` from the squared distance `r²` (m²); cheap, no square root. Unit 1/m³.
    #[inline]
    pub fn w_r2(&self, r2: Real) -> Real {
        if r2 >= self.h2 {
            return 0.0;
        }
        let d = self.h2 - r2;
        self.norm * d * d * d
    }

    /// `∇W(r)` for `r = xᵢ − xⱼ` (1/m⁴).
    #[inline]
    pub fn grad(&self, r: Vec3) -> Vec3 {
        let r2 = r.length_squared();
        if r2 >= self.h2 {
            return Vec3::ZERO;
        }
        let d = self.h2 - r2;
        self.grad_norm * d * d * r
    }
}

/// Müller 2003 eq. (21): `W(r) = 15 / (π h⁶) · (h − r)³`. Its gradient does not vanish at `r → 0`, which keeps
/// particles from clustering under pressure.
#[derive(Clone, Copy, Debug)]
pub struct Spiky {
    h: Real,
    /// Normalisation `15 / (π h⁶)`.
    norm: Real,
    /// Gradient factor `−45 / (π h⁶)`.
    grad_norm: Real,
}

impl Spiky {
    /// Spiky kernel with support radius `h` (m).
    pub fn new(h: Real) -> Self {
        let h6 = h.powi(6);
        Self { h, norm: 15.0 / (PI * h6), grad_norm: -45.0 / (PI * h6) }
    }

    /// `W(r)` (1/m³).
    #[inline]
    pub fn w(&self, r: Real) -> Real {
        if r >= self.h {
            return 0.0;
        }
        let d = self.h - r;
        self.norm * d * d * d
    }

    /// `∇W(r)` for `r = xᵢ − xⱼ` (1/m⁴): `−45/(π h⁶) (h − |r|)² r/|r|`; zero at `r = 0`.
    #[inline]
    pub fn grad(&self, r: Vec3) -> Vec3 {
        let len = r.length();
        if len >= self.h || len <= Real::EPSILON * self.h {
            return Vec3::ZERO;
        }
        let d = self.h - len;
        (self.grad_norm * d * d / len) * r
    }
}

/// Müller 2003 eq. (22): `W(r) = 15/(2π h³) (−r³/(2h³) + r²/h² + h/(2r) − 1)`, whose Laplacian
/// `∇²W = 45/(π h⁶) (h − r)` is positive everywhere: viscosity only ever damps relative motion.
#[derive(Clone, Copy, Debug)]
pub struct ViscosityKernel {
    h: Real,
    /// Normalisation `15 / (2π h³)`.
    norm: Real,
    /// Laplacian factor `45 / (π h⁶)`.
    lap_norm: Real,
}

impl ViscosityKernel {
    /// Viscosity kernel with support radius `h` (m).
    pub fn new(h: Real) -> Self {
        Self { h, norm: 15.0 / (2.0 * PI * h.powi(3)), lap_norm: 45.0 / (PI * h.powi(6)) }
    }

    /// `W(r)` (1/m³); singular at `r = 0` as in the paper, so `r` must be positive.
    #[inline]
    pub fn w(&self, r: Real) -> Real {
        if r >= self.h {
            return 0.0;
        }
        let h = self.h;
        self.norm * (-r * r * r / (2.0 * h * h * h) + r * r / (h * h) + h / (2.0 * r) - 1.0)
    }

    /// `∇²W(r)` (1/m⁵).
    #[inline]
    pub fn laplacian(&self, r: Real) -> Real {
        if r >= self.h {
            return 0.0;
        }
        self.lap_norm * (self.h - r)
    }
}

/// Cubic spline over the support radius `h`, `q = r/h`:
/// `W = k (6q³ − 6q² + 1)` for `q ≤ ½`, `W = 2k (1 − q)³` for `½ < q ≤ 1`, `k = 8/(π h³)`.
#[derive(Clone, Copy, Debug)]
pub struct CubicSpline {
    h: Real,
    inv_h: Real,
    /// Normalisation `8 / (π h³)`.
    k: Real,
    /// Gradient factor `48 / (π h³)`.
    l: Real,
    /// `W(0) = k`, cached for the self-contribution to density.
    w_zero: Real,
}

impl CubicSpline {
    /// Cubic spline with support radius `h` (m).
    pub fn new(h: Real) -> Self {
        let h3 = h * h * h;
        let k = 8.0 / (PI * h3);
        Self { h, inv_h: 1.0 / h, k, l: 48.0 / (PI * h3), w_zero: k }
    }

    /// Support radius (m).
    pub fn support(&self) -> Real {
        self.h
    }

    /// `W(0)` (1/m³).
    #[inline]
    pub fn w_zero(&self) -> Real {
        self.w_zero
    }

    /// `W(r)` (1/m³).
    #[inline]
    pub fn w(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        if q <= 0.5 {
            let q2 = q * q;
            self.k * (6.0 * q2 * q - 6.0 * q2 + 1.0)
        } else if q <= 1.0 {
            let f = 1.0 - q;
            self.k * 2.0 * f * f * f
        } else {
            0.0
        }
    }

    /// `(W(|r|), ∇W(r))` for `r = xᵢ − xⱼ` in one evaluation (one square root); both zero outside the support.
    #[inline]
    pub fn w_and_grad(&self, r: Vec3) -> (Real, Vec3) {
        let len = r.length();
        let q = len * self.inv_h;
        if q > 1.0 {
            return (0.0, Vec3::ZERO);
        }
        let inv_len = if len > 1.0e-9 * self.h { 1.0 / len } else { 0.0 };
        let grad_q = r * (self.inv_h * inv_len);
        if q <= 0.5 {
            let q2 = q * q;
            let w = self.k * (6.0 * q2 * q - 6.0 * q2 + 1.0);
            (w, grad_q * (self.l * q * (3.0 * q - 2.0)))
        } else {
            let f = 1.0 - q;
            (self.k * 2.0 * f * f * f, grad_q * (-self.l * f * f))
        }
    }

    /// [`Self::w_and_grad`] for four pairs at once, `d` holding the x, y and z lanes of `xᵢ − xⱼ`: the same
    /// values up to rounding, without branches (both pieces are evaluated and selected per lane).
    #[inline]
    pub fn w_and_grad_x4(&self, d: [f32x4; 3]) -> (f32x4, [f32x4; 3]) {
        let (w, scale) = self.w_and_grad_scale_x4(d);
        (w, d.map(|c| scale * c))
    }

    /// [`Self::w_and_grad_x4`] with the gradient as its factor: ∇W = `scale` · d (1/m⁵).
    #[inline(always)]
    pub fn w_and_grad_scale_x4(&self, d: [f32x4; 3]) -> (f32x4, f32x4) {
        let q = self.q_x4(d);
        let (one, zero) = (f32x4::ONE, f32x4::ZERO);
        let f = (one - q).max(zero);
        let inner = q.cmp_le(f32x4::HALF);
        let q2 = q * q;
        let six = f32x4::splat(6.0);
        let w = inner.blend(six * q2 * q - six * q2 + one, f32x4::splat(2.0) * f * f * f) * self.k;
        (w, self.grad_scale_x4(d))
    }

    /// The factor of [`Self::w_and_grad_scale_x4`] alone (the same lanes, bit for bit).
    #[inline(always)]
    pub fn grad_scale_x4(&self, d: [f32x4; 3]) -> f32x4 {
        let [dx, dy, dz] = d;
        let len = (dx * dx + dy * dy + dz * dz).sqrt();
        let q = len * self.inv_h;
        let (one, zero) = (f32x4::ONE, f32x4::ZERO);
        let inv_len = len.cmp_gt(f32x4::splat(1.0e-9 * self.h)).blend(one / len, zero);
        let f = (one - q).max(zero);
        let inner = q.cmp_le(f32x4::HALF);
        let dw = inner.blend(q * (f32x4::splat(3.0) * q - f32x4::splat(2.0)), zero - f * f);
        dw * (self.l * self.inv_h) * inv_len
    }

    /// q = |d| / h for four displacements.
    #[inline(always)]
    fn q_x4(&self, [dx, dy, dz]: [f32x4; 3]) -> f32x4 {
        (dx * dx + dy * dy + dz * dz).sqrt() * self.inv_h
    }

    /// [`Self::w`] for four distances `r` (m) at once.
    #[inline]
    pub fn w_x4(&self, r: f32x4) -> f32x4 {
        let q = r * self.inv_h;
        let (one, zero) = (f32x4::ONE, f32x4::ZERO);
        let f = (one - q).max(zero);
        let q2 = q * q;
        let six = f32x4::splat(6.0);
        q.cmp_le(f32x4::HALF).blend(six * q2 * q - six * q2 + one, f32x4::splat(2.0) * f * f * f) * self.k
    }

    /// `∇W(r)` for `r = xᵢ − xⱼ` (1/m⁴); zero at `r = 0`.
    #[inline]
    pub fn grad(&self, r: Vec3) -> Vec3 {
        let len = r.length();
        let q = len * self.inv_h;
        if q > 1.0 || len <= 1.0e-9 * self.h {
            return Vec3::ZERO;
        }
        let grad_q = r * (self.inv_h / len);
        if q <= 0.5 {
            grad_q * (self.l * q * (3.0 * q - 2.0))
        } else {
            let f = 1.0 - q;
            grad_q * (-self.l * f * f)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates a radial function over the ball of radius `h` with the midpoint rule in `r`
    /// (`∫ f 4π r² dr`), in f64 for accuracy.
    fn radial_integral(h: Real, f: impl Fn(Real) -> Real) -> f64 {
        let n = 200_000;
        let dr = h as f64 / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                f(r as Real) as f64 * 4.0 * std::f64::consts::PI * r * r * dr
            })
            .sum()
    }

    #[test]
    fn every_kernel_integrates_to_one() {
        for h in [0.04, 0.1, 1.0] {
            let poly6 = Poly6::new(h);
            let spiky = Spiky::new(h);
            let visc = ViscosityKernel::new(h);
            let cubic = CubicSpline::new(h);
            let cases: [(&str, f64); 4] = [
                ("poly6", radial_integral(h, |r| poly6.w_r2(r * r))),
                ("spiky", radial_integral(h, |r| spiky.w(r))),
                ("viscosity", radial_integral(h, |r| visc.w(r))),
                ("cubic", radial_integral(h, |r| cubic.w(r))),
            ];
            for (name, integral) in cases {
                assert!((integral - 1.0).abs() < 1e-3, "{name} with h = {h}: integral {integral}");
            }
        }
    }

    #[test]
    fn kernels_are_non_negative_and_vanish_outside_support() {
        let h = 0.1;
        let poly6 = Poly6::new(h);
        let spiky = Spiky::new(h);
        let visc = ViscosityKernel::new(h);
        let cubic = CubicSpline::new(h);
        for i in 1..=120 {
            let r = h * i as Real / 100.0;
            for w in [poly6.w_r2(r * r), spiky.w(r), visc.w(r), cubic.w(r)] {
                assert!(w >= 0.0);
                if r >= h {
                    assert_eq!(w, 0.0);
                }
            }
        }
    }

    /// Central finite difference of `w` along each axis at `x`.
    fn finite_difference(w: impl Fn(Vec3) -> Real, x: Vec3, eps: Real) -> Vec3 {
        let d = |e: Vec3| (w(x + e * eps) - w(x - e * eps)) / (2.0 * eps);
        Vec3::new(d(Vec3::X), d(Vec3::Y), d(Vec3::Z))
    }

    #[test]
    fn gradients_match_finite_differences() {
        let h = 1.0;
        let poly6 = Poly6::new(h);
        let spiky = Spiky::new(h);
        let cubic = CubicSpline::new(h);
        let points = [
            Vec3::new(0.1, 0.2, -0.05),
            Vec3::new(0.3, -0.1, 0.25),
            Vec3::new(-0.45, 0.3, 0.2),
            Vec3::new(0.6, 0.05, -0.3),
            Vec3::new(0.2, 0.2, 0.2),
        ];
        for x in points {
            let cases = [
                (poly6.grad(x), finite_difference(|p| poly6.w_r2(p.length_squared()), x, 1e-3)),
                (spiky.grad(x), finite_difference(|p| spiky.w(p.length()), x, 1e-3)),
                (cubic.grad(x), finite_difference(|p| cubic.w(p.length()), x, 1e-3)),
            ];
            for (analytic, numeric) in cases {
                let err = (analytic - numeric).length();
                assert!(err < 2e-2 * numeric.length().max(1e-2), "{analytic} vs {numeric} at {x}");
            }
        }
    }

    #[test]
    fn fused_cubic_value_and_gradient_match_the_separate_ones() {
        let cubic = CubicSpline::new(0.2);
        for r in [Vec3::ZERO, Vec3::new(0.03, -0.01, 0.02), Vec3::new(0.1, 0.05, -0.07), Vec3::X * 0.25] {
            let (w, g) = cubic.w_and_grad(r);
            assert!((w - cubic.w(r.length())).abs() <= 1e-5 * cubic.w_zero());
            assert!((g - cubic.grad(r)).length() <= 1e-5 * cubic.grad(Vec3::X * 0.05).length());
        }
    }

    #[test]
    fn viscosity_laplacian_matches_finite_differences() {
        let h = 1.0;
        let visc = ViscosityKernel::new(h);
        for r in [0.2, 0.4, 0.6, 0.8] {
            // Radial Laplacian: W'' + 2/r W' (a wide step: f32 second differences are noisy).
            let e = 2e-2;
            let d1 = (visc.w(r + e) - visc.w(r - e)) / (2.0 * e);
            let d2 = (visc.w(r + e) - 2.0 * visc.w(r) + visc.w(r - e)) / (e * e);
            let numeric = d2 + 2.0 / r * d1;
            let analytic = visc.laplacian(r);
            assert!((numeric - analytic).abs() < 2e-2 * analytic, "r = {r}: {numeric} vs {analytic}");
            assert!(analytic > 0.0);
        }
    }

    #[test]
    fn gradients_are_antisymmetric_and_point_inward() {
        let h = 0.5;
        let spiky = Spiky::new(h);
        let cubic = CubicSpline::new(h);
        let poly6 = Poly6::new(h);
        let r = Vec3::new(0.11, -0.07, 0.2);
        for g in [spiky.grad(r), cubic.grad(r), poly6.grad(r)] {
            assert!(g.dot(r) < 0.0, "gradient must point towards the centre");
        }
        assert_eq!(spiky.grad(r), -spiky.grad(-r));
        assert_eq!(cubic.grad(r), -cubic.grad(-r));
        assert_eq!(poly6.grad(r), -poly6.grad(-r));
        assert_eq!(cubic.grad(Vec3::ZERO), Vec3::ZERO);
        assert_eq!(spiky.grad(Vec3::ZERO), Vec3::ZERO);
    }

    #[test]
    fn gradient_sum_vanishes_on_a_full_lattice() {
        // Σⱼ ∇W(xᵢ − xⱼ) = 0 for a particle inside a symmetric lattice.
        let h = 0.04;
        let d = h / 2.0;
        let cubic = CubicSpline::new(h);
        let spiky = Spiky::new(h);
        let mut sum_c = Vec3::ZERO;
        let mut sum_s = Vec3::ZERO;
        for i in -3..=3 {
            for j in -3..=3 {
                for k in -3..=3 {
                    let r = -Vec3::new(i as Real, j as Real, k as Real) * d;
                    sum_c += cubic.grad(r);
                    sum_s += spiky.grad(r);
                }
            }
        }
        assert!(sum_c.length() < 1e-2 * cubic.grad(Vec3::new(d, 0.0, 0.0)).length());
        assert!(sum_s.length() < 1e-2 * spiky.grad(Vec3::new(d, 0.0, 0.0)).length());
    }
}
