//! Boundary particles of moving solids: kinematic ones (a prescribed [`Motion`]) and free rigid bodies
//! ([`RigidBody`]), with the volumes of Akinci et al. 2012 (eq. 4) computed once from each solid's own particles
//! (a rigid solid's sampling does not change as it moves).
//!
//! Each particle keeps its position in the solid's frame; [`MovingBoundary::place`] maps them to the world at the
//! start of every step, sets their velocities (vᵦ = v + ω × (xᵦ − c)) and rebinds only these particles in their own
//! grid — the static boundary's grid is never rebuilt.

use super::akinci2012::akinci_volumes;
use super::sampling::{SamplingParams, solid_shell_with_frames};
use super::{Solid, SolidMotion, TriangleMesh};
use crate::kernels::CubicSpline;
use crate::neighbors::UniformGrid;
use crate::rigid::{Motion, Pose, RigidBody, mass_properties};
use crate::{Aabb, BodyState, ConfigError, Real, Vec3};
use glam::{Quat, Vec4};
use rayon::prelude::*;
use std::ops::Range;

/// What drives a moving solid.
#[derive(Debug, Clone)]
pub(crate) enum Driver {
    /// A prescribed motion of the initial placement.
    Kinematic(Motion),
    /// A free body; `initial_com` is its centre of mass at t = 0 (m).
    Dynamic {
        /// The body's state.
        body: RigidBody,
        /// Centre of mass at t = 0 (m).
        initial_com: Vec3,
        /// Mass of fluid the body displaces when fully submerged, ρ₀ V (kg).
        displaced_mass: Real,
        /// Impulse (N·s) of the penalty contacts with the static boundary on the body during the last step.
        wall_impulse: Vec3,
    },
}

/// One moving solid.
#[derive(Debug, Clone)]
pub struct MovingSolid {
    /// Index of the solid in `WorldConfig::solids`.
    pub solid_index: usize,
    /// Its particles in the arrays of [`MovingBoundary`].
    pub(crate) range: Range<usize>,
    /// Motion or body.
    pub(crate) driver: Driver,
    /// Wall friction against this solid (see [`Solid::no_slip`]).
    pub no_slip: bool,
    /// Its world mesh at t = 0 (m).
    pub initial_mesh: TriangleMesh,
    /// Impulse (N·s) of the fluid's pressure on this solid during the last step (Akinci et al. 2012, Section 5:
    /// the reaction to the pressure impulses its particles gave the fluid), kinematic solids included; for no-slip
    /// rigid bodies plus the reaction to their wall friction on the fluid.
    pub fluid_impulse: Vec3,
    /// Angular impulse (N·m·s) of the same: about the centre of mass for a rigid body, about the world origin
    /// for a kinematic solid.
    pub fluid_angular_impulse: Vec3,
}

impl MovingSolid {
    /// The transform from the initial placement to the current one at time `t` (s).
    pub fn pose(&self, t: Real) -> Pose {
        match &self.driver {
            Driver::Kinematic(m) => m.pose_at(t),
            Driver::Dynamic { body, initial_com, .. } => {
                Pose { rotation: body.orientation, translation: body.position - body.orientation * *initial_com }
            }
        }
    }

    /// Impulse (N·s) of the penalty contacts with the static boundary on a rigid body during the last step (zero
    /// for kinematic solids).
    pub fn wall_contact_impulse(&self) -> Vec3 {
        match &self.driver {
            Driver::Dynamic { wall_impulse, .. } => *wall_impulse,
            Driver::Kinematic(_) => Vec3::ZERO,
        }
    }

    /// Its particles' indices in the arrays of [`MovingBoundary`].
    pub fn particle_range(&self) -> Range<usize> {
        self.range.clone()
    }

    /// The rigid body, for dynamic solids.
    pub fn body(&self) -> Option<&RigidBody> {
        match &self.driver {
            Driver::Dynamic { body, .. } => Some(body),
            Driver::Kinematic(_) => None,
        }
    }
}

/// Boundary particles of every moving solid, one array per field.
#[derive(Debug, Clone)]
pub struct MovingBoundary {
    /// The solids.
    pub solids: Vec<MovingSolid>,
    /// Positions at t = 0 (m): the solid's frame of a kinematic solid (its motion maps them).
    pub(crate) initial: Vec<Vec3>,
    /// Current world positions (m).
    pub(crate) positions: Vec<Vec3>,
    /// Current velocities (m/s).
    pub(crate) velocities: Vec<Vec3>,
    /// Akinci pseudo-masses ψᵦ = ρ₀ Vᵦ (kg).
    pub(crate) psi: Vec<Real>,
    /// Which entry of `solids` each particle belongs to.
    pub(crate) solid_of: Vec<u32>,
    /// Each particle's surface normal and depth (m) at t = 0, and currently (normal rotated with the solid), for
    /// the no-slip velocities (Morris et al. 1997).
    pub(crate) initial_frames: Vec<Vec4>,
    pub(crate) frames: Vec<Vec4>,
    /// Grid of the current positions (cell size = kernel support), rebuilt by [`MovingBoundary::place`].
    pub(crate) grid: UniformGrid,
}

impl MovingBoundary {
    /// Samples every moving solid of `solids`; the grid covers `domain` (positions beyond it are clamped into
    /// its border cells, which stays correct, only slower). Dynamic solids get mass properties from their mesh.
    pub fn build(
        solids: &[Solid],
        domain: Aabb,
        sampling: &SamplingParams,
        kernel: &CubicSpline,
        rest_density: Real,
    ) -> Result<Self, ConfigError> {
        let h = kernel.support();
        let mut out = Self {
            solids: Vec::new(),
            initial: Vec::new(),
            positions: Vec::new(),
            velocities: Vec::new(),
            psi: Vec::new(),
            solid_of: Vec::new(),
            initial_frames: Vec::new(),
            frames: Vec::new(),
            grid: UniformGrid::new(domain.expanded(h), h),
        };
        for (index, solid) in solids.iter().enumerate().filter(|(_, s)| s.is_moving()) {
            let mesh = solid.world_mesh(sampling.spacing);
            let (points, frames) = solid_shell_with_frames(&mesh, sampling);
            // Akinci eq. (4) over the solid's own particles only.
            let mut own = UniformGrid::new(
                Aabb::from_points(&points).unwrap_or(Aabb::new(Vec3::ZERO, Vec3::splat(h))).expanded(h),
                h,
            );
            own.rebuild(&points);
            let volumes = akinci_volumes(&own, &points, kernel);
            let driver = match &solid.motion {
                SolidMotion::Kinematic(m) => Driver::Kinematic(m.clone()),
                SolidMotion::Dynamic { density } => {
                    let props = mass_properties(&mesh.vertices, &mesh.triangles, *density).ok_or_else(|| {
                        crate::config::invalid(
                            &format!("solids[{index}].dynamic"),
                            "an open or inside-out mesh",
                            "a closed, outward-oriented mesh (it needs a volume)",
                        )
                    })?;
                    let body = RigidBody::at_rest(&props, props.center_of_mass);
                    Driver::Dynamic {
                        body,
                        initial_com: props.center_of_mass,
                        displaced_mass: rest_density * props.volume,
                        wall_impulse: Vec3::ZERO,
                    }
                }
                SolidMotion::Static => unreachable!("filtered above"),
            };
            let start = out.initial.len();
            out.solid_of.extend(std::iter::repeat_n(out.solids.len() as u32, points.len()));
            out.psi.extend(volumes.iter().map(|v| rest_density * v));
            out.initial.extend(points);
            out.initial_frames.extend(frames);
            let range = start..out.initial.len();
            out.solids.push(MovingSolid {
                solid_index: index,
                range,
                driver,
                no_slip: solid.no_slip,
                initial_mesh: mesh,
                fluid_impulse: Vec3::ZERO,
                fluid_angular_impulse: Vec3::ZERO,
            });
        }
        out.positions = out.initial.clone();
        out.frames = out.initial_frames.clone();
        out.velocities = vec![Vec3::ZERO; out.initial.len()];
        out.place(0.0);
        Ok(out)
    }

    /// No moving solid.
    pub fn empty() -> Self {
        Self {
            solids: Vec::new(),
            initial: Vec::new(),
            positions: Vec::new(),
            velocities: Vec::new(),
            psi: Vec::new(),
            solid_of: Vec::new(),
            initial_frames: Vec::new(),
            frames: Vec::new(),
            grid: UniformGrid::new(Aabb::new(Vec3::ZERO, Vec3::ONE), 1.0),
        }
    }

    /// Number of moving boundary particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Moves every particle to its solid's pose at time `t` (s), sets the velocities and rebins the grid.
    pub fn place(&mut self, t: Real) {
        for s in &self.solids {
            let pose = s.pose(t);
            let range = s.range.clone();
            let (xs, vs) = (&mut self.positions[range.clone()], &mut self.velocities[range.clone()]);
            xs.par_iter_mut().zip(vs.par_iter_mut()).zip(self.initial[range.clone()].par_iter()).for_each(
                |((x, v), &x0)| {
                    *x = pose.apply(x0);
                    *v = match &s.driver {
                        Driver::Kinematic(m) => m.velocity_at(*x, t).0,
                        Driver::Dynamic { body, .. } => body.point_velocity(*x),
                    };
                },
            );
            let (fs, f0) = (&mut self.frames[range.clone()], &self.initial_frames[range]);
            fs.par_iter_mut().zip(f0.par_iter()).for_each(|(f, f0)| *f = (pose.rotation * f0.truncate()).extend(f0.w));
        }
        self.grid.rebuild(&self.positions);
    }

    /// The dynamic bodies' states, 13 numbers each: centre of mass, orientation (x, y, z, w), linear and angular
    /// velocity (for checkpoints).
    pub fn dynamic_states(&self) -> Vec<BodyState> {
        self.solids
            .iter()
            .filter_map(MovingSolid::body)
            .map(|b| BodyState {
                position: b.position,
                orientation: b.orientation,
                linear_velocity: b.linear_velocity,
                angular_velocity: b.angular_velocity,
            })
            .collect()
    }

    /// Restores what [`Self::dynamic_states`] saved; fails when the number of bodies differs.
    pub fn set_dynamic_states(&mut self, states: &[BodyState]) -> Result<(), String> {
        let bodies = self.solids.iter().filter(|s| s.body().is_some()).count();
        if states.len() != bodies {
            return Err(format!("{} rigid-body states for {bodies} dynamic bodies", states.len()));
        }
        let mut saved = states.iter();
        for solid in &mut self.solids {
            if let Driver::Dynamic { body, .. } = &mut solid.driver {
                let s = saved.next().ok_or("missing rigid-body state")?;
                body.position = s.position;
                body.orientation = s.orientation;
                body.linear_velocity = s.linear_velocity;
                body.angular_velocity = s.angular_velocity;
            }
        }
        Ok(())
    }

    /// World positions (m) of every particle at the last [`Self::place`], solid after solid.
    pub fn particle_positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Velocities (m/s) of the same particles.
    pub fn particle_velocities(&self) -> &[Vec3] {
        &self.velocities
    }

    /// Akinci pseudo-masses ψᵦ = ρ₀ Vᵦ (kg) of the same particles.
    pub fn particle_psi(&self) -> &[Real] {
        &self.psi
    }

    /// Surface normal (xyz) and depth (w, m) of the same particles, rotated with their solids.
    pub fn particle_frames(&self) -> &[Vec4] {
        &self.frames
    }

    /// True when some solid is a free rigid body.
    pub fn has_bodies(&self) -> bool {
        self.solids.iter().any(|s| s.body().is_some())
    }

    /// The largest particle speed (m/s), for the CFL condition.
    pub fn max_speed(&self) -> Real {
        self.velocities.par_iter().map(|v| v.length_squared()).reduce(|| 0.0, Real::max).sqrt()
    }

    /// The current world mesh of moving solid `k` at time `t` (s).
    pub fn world_mesh(&self, k: usize, t: Real) -> TriangleMesh {
        let pose = self.solids[k].pose(t);
        self.solids[k].initial_mesh.mapped(|p| pose.apply(p))
    }
}

/// The current placement of one moving solid, for frames and exporters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidPose {
    /// Index of the solid in `WorldConfig::solids` (and in the frame's meshes).
    pub solid_index: usize,
    /// Rotation of the initial placement.
    pub rotation: Quat,
    /// Translation applied after the rotation (m): current x = rotation · x₀ + translation.
    pub translation: Vec3,
    /// Centre of mass (m) for dynamic bodies, the translated origin otherwise.
    pub position: Vec3,
    /// Orientation (body axes to world; the rotation for kinematic solids).
    pub orientation: Quat,
    /// Linear velocity of the centre of mass (m/s); for kinematic solids that of the translated origin.
    pub linear_velocity: Vec3,
    /// Angular velocity (rad/s).
    pub angular_velocity: Vec3,
    /// True for a free rigid body.
    pub dynamic: bool,
}

impl SolidPose {
    /// A kinematic solid `solid_index` at rest, placed by `rotation` then `translation` (m).
    pub fn at_rest(solid_index: usize, rotation: Quat, translation: Vec3) -> Self {
        Self {
            solid_index,
            rotation,
            translation,
            position: translation,
            orientation: rotation,
            linear_velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            dynamic: false,
        }
    }
}

impl MovingBoundary {
    /// The pose of every moving solid at time `t` (s).
    pub fn poses(&self, t: Real) -> Vec<SolidPose> {
        self.solids
            .iter()
            .map(|s| {
                let pose = s.pose(t);
                match &s.driver {
                    Driver::Kinematic(m) => {
                        let (v, w) = m.velocity_at(pose.translation, t);
                        SolidPose {
                            solid_index: s.solid_index,
                            rotation: pose.rotation,
                            translation: pose.translation,
                            position: pose.translation,
                            orientation: pose.rotation,
                            linear_velocity: v,
                            angular_velocity: w,
                            dynamic: false,
                        }
                    }
                    Driver::Dynamic { body, .. } => SolidPose {
                        solid_index: s.solid_index,
                        rotation: pose.rotation,
                        translation: pose.translation,
                        position: body.position,
                        orientation: body.orientation,
                        linear_velocity: body.linear_velocity,
                        angular_velocity: body.angular_velocity,
                        dynamic: true,
                    },
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::{SolidShape, Transform};

    fn moving(motion: SolidMotion) -> MovingBoundary {
        let solid = Solid {
            shape: SolidShape::Box { half_extents: Vec3::new(0.05, 0.1, 0.05) },
            transform: Transform { translation: Vec3::new(0.5, 0.5, 0.5), ..Transform::default() },
            motion,
            no_slip: true,
            inside: false,
        };
        let r = 0.01;
        let domain = Aabb::new(Vec3::ZERO, Vec3::ONE);
        MovingBoundary::build(&[solid], domain, &SamplingParams::for_radius(r), &CubicSpline::new(4.0 * r), 1000.0)
            .unwrap()
    }

    #[test]
    fn kinematic_particles_follow_the_motion_with_its_velocity() {
        let motion = Motion::Rotation { center: Vec3::new(0.5, 0.0, 0.5), axis: Vec3::Y, rate: 2.0 };
        let mut m = moving(SolidMotion::Kinematic(motion.clone()));
        assert!(!m.is_empty());
        let t = 0.3;
        m.place(t);
        let pose = motion.pose_at(t);
        for k in 0..m.len() {
            assert!((m.positions[k] - pose.apply(m.initial[k])).length() < 1e-5);
            // Finite-difference velocity of the material point.
            let dt = 1e-3;
            let fd =
                (motion.pose_at(t + dt).apply(m.initial[k]) - motion.pose_at(t - dt).apply(m.initial[k])) / (2.0 * dt);
            assert!((m.velocities[k] - fd).length() < 1e-3, "{} vs {fd}", m.velocities[k]);
        }
        // The grid finds the moved particles.
        let mut found = 0;
        m.grid.for_each_within(m.positions[0], 1e-4, |_, _| found += 1);
        assert!(found >= 1);
        // Volumes (ψ) do not change with the pose.
        let psi = m.psi.clone();
        m.place(1.0);
        assert_eq!(psi, m.psi);
    }

    #[test]
    fn dynamic_solid_gets_the_mesh_mass_and_centre() {
        let m = moving(SolidMotion::Dynamic { density: 500.0 });
        let body = m.solids[0].body().unwrap();
        assert!((body.mass - 500.0 * 0.1 * 0.2 * 0.1).abs() < 1e-4, "{}", body.mass);
        assert!((body.position - Vec3::splat(0.5)).length() < 1e-5);
        let poses = m.poses(0.0);
        assert!(poses[0].dynamic && poses[0].translation.length() < 1e-5);
    }
}
