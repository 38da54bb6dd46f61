//! No-slip boundary velocities of Morris, Fox & Zhu 1997 ("Modeling Low Reynolds Number Incompressible Flows
//! Using SPH", J. Comput. Phys. 136, Sec. 3.3): a boundary particle B paired with fluid particle A takes the
//! velocity that continues A's velocity linearly through zero (relative to the wall) at the wall surface,
//! v_B = v_wall − (d_B/d_A)(v_A − v_wall), d_A and d_B the distances of A and B from the surface. The friction
//! then sees v_A − v_B = β (v_A − v_wall) with β = min(β_max, 1 + d_B/d_A). Morris caps β for particles close
//! to the wall; their β_max = 1.5 acts on the resting lattice itself (the first fluid layer and the first boundary
//! layer both lie r from the surface: β = 2), so the nearest pair got half the extrapolated velocity and the
//! fluid slipped. β_max = 2 leaves that pair exact and caps only closer approaches and deeper layers.
//! With v_B = v_wall instead (β = 1) no-slip holds at the boundary particles,
//! which lie below the surface (first layer at depth r): the wall acts as if moved by about that depth into the
//! solid, and the fluid slips along the surface.
//!
//! Each boundary particle carries its frame: the outward unit normal of the surface it was sampled under and its
//! depth d_B below it (m), as a `Vec4` (normal, depth); a zero normal (surface samples of thin parts, particles
//! without a known surface) gives β = 1.

use crate::{Real, Vec3};
use glam::Vec4;

/// The cap on β (dimensionless): 1 + d_B/d_A for a fluid and a boundary particle at equal distance from the
/// surface, the lattice's first layers (Morris et al. 1997 use 1.5).
pub const BETA_MAX: Real = 2.0;

/// β = min(β_max, 1 + d_B/d_A) for fluid particle A at `xa` and boundary particle B at `xb` with frame `frame`
/// (outward normal, depth d_B in m): d_A = n·(x_A − x_B) − d_B is A's distance from B's surface plane; β_max where
/// d_A ≤ 0 (A at or behind the surface).
#[inline]
pub(crate) fn beta(xa: Vec3, xb: Vec3, frame: Vec4) -> Real {
    let n = frame.truncate();
    let db = frame.w;
    if db <= 0.0 || n == Vec3::ZERO {
        return 1.0;
    }
    let da = n.dot(xa - xb) - db;
    if da * (BETA_MAX - 1.0) <= db { BETA_MAX } else { 1.0 + db / da }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beta_continues_the_velocity_through_zero_at_the_surface() {
        // Surface y = 0, normal +y; B one radius below it, A three radii above: v_B = −v_A/3, β = 4/3.
        let frame = Vec4::new(0.0, 1.0, 0.0, 0.01);
        let b = beta(Vec3::new(0.2, 0.03, 0.0), Vec3::new(0.0, -0.01, 0.0), frame);
        assert!((b - 4.0 / 3.0).abs() < 1e-5, "{b}");
        // Close to the wall the cap holds; without a frame β = 1.
        assert_eq!(beta(Vec3::new(0.0, 0.01, 0.0), Vec3::new(0.0, -0.01, 0.0), frame), BETA_MAX);
        assert_eq!(beta(Vec3::new(0.0, 0.03, 0.0), Vec3::ZERO, Vec4::ZERO), 1.0);
    }
}
