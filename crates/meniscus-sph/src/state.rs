//! The complete dynamic state of a [`crate::World`], for checkpoints: everything that, together with the
//! [`crate::WorldConfig`] it was built from, determines every later step bit for bit.

use crate::emitter::EmitterProgress;
use crate::{Real, Vec3};
use glam::Quat;

/// A world's state at the end of a step. Rebuild the world from its configuration, then
/// [`crate::World::restore_state`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WorldState {
    /// Simulated time (s), in f64 (as the world may accumulate it).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Particle mass (kg).
    pub mass: Real,
    /// Positions (m), in the world's current (reordered) particle order.
    pub positions: Vec<Vec3>,
    /// Velocities (m/s).
    pub velocities: Vec<Vec3>,
    /// Accelerations (m/s²).
    pub accelerations: Vec<Vec3>,
    /// Densities (kg/m³).
    pub densities: Vec<Real>,
    /// Pressures (Pa).
    pub pressures: Vec<Real>,
    /// The solver's own state (warm starts, clock, rigid bodies), as [`crate::solver::Solver::save_state`] gives it.
    pub solver: SolverState,
    /// Emitters' progress and the particle bookkeeping (default for scenes without emitters or outflows).
    pub emission: EmissionState,
}

/// A solver's state beyond the particles: what its next step depends on besides [`WorldState`]'s arrays.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum SolverState {
    /// Nothing (Müller 2003 without moving solids).
    #[default]
    Stateless,
    /// Müller 2003 with moving solids: the clock of their prescribed motions (s).
    Muller2003 {
        /// Simulated time of the kinematic motions (s).
        clock: f64,
    },
    /// DFSPH (Bender & Koschier 2017), on the CPU or the GPU.
    Dfsph(DfsphState),
    /// The grid solvers (FLIP, APIC).
    Grid(GridState),
}

impl SolverState {
    /// The solver family the state belongs to, for error messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Stateless => "no solver state",
            Self::Muller2003 { .. } => "muller2003 state",
            Self::Dfsph(_) => "dfsph state",
            Self::Grid(_) => "flip/apic state",
        }
    }
}

/// DFSPH's warm starts, step size, clock and dynamic bodies.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DfsphState {
    /// Per particle, the constant-density solve's Σ κ̃ᵢ of the last step (m⁵/(kg s²)): the next step's warm
    /// start; empty before the first step.
    pub kappa: Vec<Real>,
    /// Per particle, the divergence solve's Σ κ̃ᵛᵢ of the last step (m⁵/(kg s²)); empty before the first step.
    pub kappa_v: Vec<Real>,
    /// The last step's size (s): it seeds the next step's divergence solve.
    pub last_dt: Real,
    /// Simulated time of the kinematic motions (s), kept in f64.
    pub clock: f64,
    /// Each dynamic rigid body's state, in `[[solids]]` order of the dynamic ones.
    pub bodies: Vec<BodyState>,
}

/// A dynamic rigid body's state in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyState {
    /// Centre of mass (m).
    pub position: Vec3,
    /// Orientation (unit quaternion, body → world).
    pub orientation: Quat,
    /// Velocity of the centre of mass (m/s).
    pub linear_velocity: Vec3,
    /// Angular velocity (rad/s, world frame).
    pub angular_velocity: Vec3,
}

/// FLIP/APIC state beyond the markers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GridState {
    /// Simulated time of the kinematic motions (s).
    pub clock: f64,
    /// APIC only: each marker's affine velocity matrix C (1/s, rows of ∇v; Jiang et al. 2015), empty for FLIP.
    pub affine: Vec<[Vec3; 3]>,
    /// Each dynamic rigid body's state, in `[[solids]]` order of the dynamic ones (as [`DfsphState::bodies`]).
    pub bodies: Vec<BodyState>,
}

/// The emission and removal bookkeeping of a world (see `emission`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EmissionState {
    /// Each emitter's progress, in `WorldConfig::emitters` order.
    pub progress: Vec<EmitterProgress>,
    /// Particles emitted since the start of the run.
    pub emitted_total: u64,
    /// Particles removed (outflow boxes, domain) since the start of the run.
    pub removed_total: u64,
    /// The particle-limit warning was raised.
    pub full_warned: bool,
}

/// Why a state does not fit a world.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    /// The per-particle arrays have different lengths.
    #[error("the particle arrays have different lengths ({0})")]
    Inconsistent(String),
    /// The solver refused its saved arrays.
    #[error("solver state does not fit: {0}")]
    Solver(String),
}

impl WorldState {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Checks that every per-particle array has one entry per particle.
    pub fn check(&self) -> Result<(), StateError> {
        let n = self.len();
        let lens = [self.velocities.len(), self.accelerations.len(), self.densities.len(), self.pressures.len()];
        if lens.iter().any(|&l| l != n) {
            return Err(StateError::Inconsistent(format!("{n} positions, then {lens:?}")));
        }
        Ok(())
    }
}
