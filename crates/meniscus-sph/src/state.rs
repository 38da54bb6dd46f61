//! The complete dynamic state of a [`crate::World`], for checkpoints: everything that, together with the
//! [`crate::WorldConfig`] it was built from, determines every later step bit for bit.

use crate::emitter::EmitterProgress;
use crate::{Real, Vec3};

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
    /// The solver's own per-particle arrays (warm starts), as [`crate::solver::Solver::save_state`] gives them.
    pub solver: Vec<Vec<Real>>,
    /// Emitters' progress and the particle bookkeeping (default for scenes without emitters or outflows).
    pub emission: EmissionState,
}

/// The emission and removal bookkeeping of a world (see [`crate::emission`]).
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
