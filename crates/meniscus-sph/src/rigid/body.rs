//! Rigid-body state and its time integration (semi-implicit Euler with a unit quaternion for orientation).

use super::mass_properties::MassProperties;
use crate::{Real, Vec3};
use glam::{Mat3, Quat};

/// The dynamic state of a rigid body. Positions and velocities are in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Mass (kg).
    pub mass: Real,
    /// Inertia tensor about the centre of mass in body axes (kg·m²).
    pub inertia_body: Mat3,
    /// Inverse of `inertia_body` (1/(kg·m²)).
    pub inverse_inertia_body: Mat3,
    /// Centre of mass (m).
    pub position: Vec3,
    /// Orientation: body axes to world axes.
    pub orientation: Quat,
    /// Velocity of the centre of mass (m/s).
    pub linear_velocity: Vec3,
    /// Angular velocity (rad/s).
    pub angular_velocity: Vec3,
}

impl RigidBody {
    /// A body at rest with the given mass properties, its centre of mass at `position`.
    pub(crate) fn at_rest(props: &MassProperties, position: Vec3) -> Self {
        Self {
            mass: props.mass,
            inertia_body: props.inertia,
            inverse_inertia_body: props.inertia.inverse(),
            position,
            orientation: Quat::IDENTITY,
            linear_velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
        }
    }

    /// Inverse inertia tensor in world axes: R I⁻¹ Rᵀ.
    pub fn inverse_inertia_world(&self) -> Mat3 {
        let r = Mat3::from_quat(self.orientation);
        r * self.inverse_inertia_body * r.transpose()
    }

    /// Inertia tensor in world axes: R I Rᵀ.
    pub fn inertia_world(&self) -> Mat3 {
        let r = Mat3::from_quat(self.orientation);
        r * self.inertia_body * r.transpose()
    }

    /// Velocity of the material point at world position `x` (m/s): v + ω × (x − c).
    #[inline]
    pub fn point_velocity(&self, x: Vec3) -> Vec3 {
        self.linear_velocity + self.angular_velocity.cross(x - self.position)
    }

    /// World position of a point given in body coordinates relative to the centre of mass.
    #[inline]
    pub fn to_world(&self, local: Vec3) -> Vec3 {
        self.orientation * local + self.position
    }

    /// Advances by `dt` (s) under total `force` (N) and `torque` about the centre of mass (N·m):
    /// v += dt F/m; ω += dt I⁻¹(τ − ω × Iω) (Euler's equations, gyroscopic term explicit); x += dt v;
    /// q += dt/2 (0, ω) q, renormalised.
    pub fn integrate(&mut self, force: Vec3, torque: Vec3, dt: Real) {
        self.linear_velocity += dt * force / self.mass;
        let inertia = self.inertia_world();
        let gyroscopic = self.angular_velocity.cross(inertia * self.angular_velocity);
        self.angular_velocity += dt * (self.inverse_inertia_world() * (torque - gyroscopic));
        self.position += dt * self.linear_velocity;
        let w = self.angular_velocity;
        let spin = Quat::from_xyzw(w.x, w.y, w.z, 0.0) * self.orientation;
        self.orientation = (self.orientation + spin * (0.5 * dt)).normalize();
    }

    /// Linear momentum (kg·m/s).
    pub fn momentum(&self) -> Vec3 {
        self.mass * self.linear_velocity
    }

    /// Kinetic energy (J).
    pub fn kinetic_energy(&self) -> Real {
        let w = self.angular_velocity;
        0.5 * self.mass * self.linear_velocity.length_squared() + 0.5 * w.dot(self.inertia_world() * w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_body() -> RigidBody {
        let mass = 2.0;
        let i = mass / 6.0 * 0.01;
        let props = MassProperties {
            volume: 0.001,
            mass,
            center_of_mass: Vec3::ZERO,
            inertia: Mat3::from_diagonal(Vec3::splat(i)),
        };
        RigidBody::at_rest(&props, Vec3::ZERO)
    }

    #[test]
    fn free_fall_follows_the_kinematic_formula() {
        let mut b = cube_body();
        let g = Vec3::new(0.0, -9.81, 0.0);
        let dt = 1e-3;
        for _ in 0..1000 {
            b.integrate(g * b.mass, Vec3::ZERO, dt);
        }
        // Semi-implicit Euler: y = −g dt² n(n+1)/2.
        let expected = -9.81 * dt * dt * 1000.0 * 1001.0 / 2.0;
        assert!((b.position.y - expected).abs() < 1e-3, "{} vs {expected}", b.position.y);
        assert!((b.linear_velocity.y + 9.81).abs() < 1e-3);
    }

    #[test]
    fn torque_free_spin_keeps_energy_and_a_unit_quaternion() {
        let mut b = cube_body();
        b.angular_velocity = Vec3::new(0.0, 3.0, 0.0);
        let e0 = b.kinetic_energy();
        for _ in 0..10_000 {
            b.integrate(Vec3::ZERO, Vec3::ZERO, 1e-3);
        }
        assert!((b.orientation.length() - 1.0).abs() < 1e-5);
        assert!((b.kinetic_energy() - e0).abs() < 1e-3 * e0);
        // 30 rad about y: the body x axis has turned by 30 rad.
        let x = b.orientation * Vec3::X;
        let expected = Quat::from_rotation_y(30.0) * Vec3::X;
        assert!((x - expected).length() < 2e-2, "{x} vs {expected}");
    }

    /// Torque-free precession of an asymmetric body spinning about a non-principal axis: the world angular
    /// momentum R I Rᵀ ω and the kinetic energy stay constant (checks the world-frame inertia, the gyroscopic
    /// term and the quaternion update together).
    #[test]
    fn torque_free_precession_keeps_angular_momentum_and_energy() {
        let props = MassProperties {
            volume: 1.0,
            mass: 1.0,
            center_of_mass: Vec3::ZERO,
            inertia: Mat3::from_diagonal(Vec3::new(1.0, 2.0, 3.0)),
        };
        let mut b = RigidBody::at_rest(&props, Vec3::ZERO);
        b.orientation = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 0.5).normalize(), 0.7);
        b.angular_velocity = Vec3::new(1.0, 0.3, -0.5);
        let (l0, e0) = (b.inertia_world() * b.angular_velocity, b.kinetic_energy());
        let mut worst: (Real, Real) = (0.0, 0.0);
        for _ in 0..20_000 {
            b.integrate(Vec3::ZERO, Vec3::ZERO, 1e-4);
            let l = b.inertia_world() * b.angular_velocity;
            worst.0 = worst.0.max((l - l0).length() / l0.length());
            worst.1 = worst.1.max((b.kinetic_energy() - e0).abs() / e0);
        }
        // Measured drift over 2 s at Δt = 0.1 ms: 1.3e-4 (L), 0.9e-4 (E). The axis of ω has moved (cos 0.982:
        // it precesses), so the check is not trivial.
        let w_axis = b.angular_velocity.normalize().dot(Vec3::new(1.0, 0.3, -0.5).normalize());
        assert!(w_axis < 0.999, "ω did not precess: cos {w_axis}");
        assert!(worst.0 < 1e-3 && worst.1 < 1e-3, "relative drift of L {:.2e}, of E {:.2e}", worst.0, worst.1);
    }

    #[test]
    fn point_velocity_includes_rotation() {
        let mut b = cube_body();
        b.angular_velocity = Vec3::Z;
        b.linear_velocity = Vec3::X;
        assert!((b.point_velocity(Vec3::X) - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6);
    }
}
