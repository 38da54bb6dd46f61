//! Container walls as penalty forces (the boundary model of Müller et al. 2003, Section 3.6 / 4.1):
//! a particle closer than its radius to a wall is pushed back by a spring along the wall normal and damped
//! in the normal direction.

use crate::{Aabb, Real, Vec3};

/// Penalty walls on the six inner faces of a box.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PenaltyWalls {
    /// Inner box whose faces are the walls (m).
    pub container: Aabb,
    /// Contact distance: particles are pushed while their centre is closer than this to a face (m).
    pub contact_distance: Real,
    /// Spring constant per unit mass (1/s²).
    pub stiffness: Real,
    /// Damping per unit mass (1/s).
    pub damping: Real,
}

impl PenaltyWalls {
    /// Penalty acceleration (m/s²) on a particle at `x` moving at `v`:
    /// for each face with penetration δ = contact distance − distance to face > 0,
    /// `a += n (k δ − c min(v·n, 0))`, n the inward face normal.
    #[inline]
    pub(crate) fn acceleration(&self, x: Vec3, v: Vec3) -> Vec3 {
        let lo = self.container.min + Vec3::splat(self.contact_distance);
        let hi = self.container.max - Vec3::splat(self.contact_distance);
        let mut a = Vec3::ZERO;
        for axis in 0..3 {
            let below = lo[axis] - x[axis];
            if below > 0.0 {
                a[axis] += self.stiffness * below - self.damping * v[axis].min(0.0);
            }
            let above = x[axis] - hi[axis];
            if above > 0.0 {
                a[axis] -= self.stiffness * above + self.damping * v[axis].max(0.0);
            }
        }
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushes_inward_only_when_penetrating() {
        let walls = PenaltyWalls {
            container: Aabb::new(Vec3::ZERO, Vec3::ONE),
            contact_distance: 0.01,
            stiffness: 1000.0,
            damping: 10.0,
        };
        assert_eq!(walls.acceleration(Vec3::splat(0.5), Vec3::ZERO), Vec3::ZERO);
        let a = walls.acceleration(Vec3::new(0.005, 0.5, 0.995), Vec3::new(-1.0, 0.0, 1.0));
        assert!((a.x - (1000.0 * 0.005 + 10.0)).abs() < 1e-3);
        assert!((a.z + (1000.0 * 0.005 + 10.0)).abs() < 1e-3);
        assert_eq!(a.y, 0.0);
        // Moving away from the wall is not damped.
        let away = walls.acceleration(Vec3::new(0.005, 0.5, 0.5), Vec3::new(1.0, 0.0, 0.0));
        assert!((away.x - 5.0).abs() < 1e-3);
    }
}
