//! Periodic axes of the container: positions wrap into `[min, max)` and every pair uses the minimum-image
//! displacement (Allen & Tildesley, "Computer Simulation of Liquids", Sec. 1.5.2).
//!
//! Along a periodic axis the container has no walls on its two faces. A [`Periodicity`] with no periodic axis
//! changes nothing, and the solvers skip it entirely (`Option<Periodicity>` is `None` then), so non-periodic
//! scenes run the code they ran before.

use crate::{Aabb, Real, Vec3};
use wide::f32x4;

/// The periodic axes of a container and their periods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Periodicity {
    /// Which axes (x, y, z) are periodic.
    pub axes: [bool; 3],
    /// Low face of the container (m).
    pub min: Vec3,
    /// Period L per axis (m): the container's size on a periodic axis, 0 on the others.
    pub period: Vec3,
    /// 1/L on a periodic axis (1/m), 0 on the others.
    inv_period: Vec3,
}

impl Periodicity {
    /// The periodicity of `container` along `axes`, or None when no axis is periodic.
    pub(crate) fn new(container: &Aabb, axes: [bool; 3]) -> Option<Self> {
        if !axes.iter().any(|&a| a) {
            return None;
        }
        let mask = Vec3::from_array(axes.map(|a| if a { 1.0 } else { 0.0 }));
        let period = container.size() * mask;
        let inv_period = Vec3::from_array([0, 1, 2].map(|a| if axes[a] { 1.0 / container.size()[a] } else { 0.0 }));
        Some(Self { axes, min: container.min, period, inv_period })
    }

    /// The minimum image of the displacement `d` (m): `d − L round(d/L)` on each periodic axis.
    #[inline]
    pub(crate) fn wrap_displacement(&self, d: Vec3) -> Vec3 {
        d - self.period * (d * self.inv_period).round()
    }

    /// [`Self::wrap_displacement`] for four displacements in lanes.
    #[inline]
    pub(crate) fn wrap_lanes(&self, d: [f32x4; 3]) -> [f32x4; 3] {
        let mut out = d;
        for (a, o) in out.iter_mut().enumerate() {
            if self.axes[a] {
                let (l, inv) = (f32x4::splat(self.period[a]), f32x4::splat(self.inv_period[a]));
                *o -= l * (*o * inv).round();
            }
        }
        out
    }

    /// `p` wrapped into `[min, max)` on each periodic axis (m).
    #[inline]
    pub(crate) fn wrap_position(&self, mut p: Vec3) -> Vec3 {
        for a in 0..3 {
            if self.axes[a] {
                let (lo, l) = (self.min[a], self.period[a]);
                let mut x = p[a] - l * ((p[a] - lo) * self.inv_period[a]).floor();
                // Rounding can land exactly on the high face, which belongs to the next period.
                if x >= lo + l {
                    x -= l;
                }
                if x < lo {
                    x = lo;
                }
                p[a] = x;
            }
        }
        p
    }
}

/// Margin (m) by which the container's remaining walls extend beyond the faces of a periodic axis: two kernel
/// supports `h`, so every wall particle within `h` of the container has its whole neighbourhood for its Akinci
/// volume (Akinci et al. 2012, eq. 4), and a whole number of wall-lattice steps `step` (m), so the extended
/// lattice is the periodic one.
pub(crate) fn wall_margin(h: Real, step: Real) -> Real {
    (2.0 * h / step).ceil() * step
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_displacements_and_positions_on_periodic_axes_only() {
        let c = Aabb::new(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.5));
        let p = Periodicity::new(&c, [true, false, true]).unwrap();
        let d = p.wrap_displacement(Vec3::new(1.9, 0.9, -0.4));
        assert!((d - Vec3::new(-0.1, 0.9, 0.1)).length() < 1e-6, "{d}");
        let lanes = p.wrap_lanes([f32x4::splat(1.9), f32x4::splat(0.9), f32x4::splat(-0.4)]);
        assert_eq!([lanes[0].to_array()[0], lanes[1].to_array()[0], lanes[2].to_array()[0]], d.to_array());
        let x = p.wrap_position(Vec3::new(1.25, 3.0, -0.1));
        assert!((x - Vec3::new(-0.75, 3.0, 0.4)).length() < 1e-6, "{x}");
        assert_eq!(p.wrap_position(Vec3::new(1.0, 0.5, 0.5)).to_array(), [-1.0, 0.5, 0.0]);
        assert!(Periodicity::new(&c, [false; 3]).is_none());
    }
}
