//! Frames taken without stopping the solver: [`World::request_frame`] records a frame's time and solids and,
//! where the particles live on a device, starts their copy back; [`World::take_frames`] hands over the frames
//! whose particles have arrived, in the order they were asked for. On the host the particles are copied at once.

use super::World;
use crate::{Frame, SimError};

/// A frame asked for and not yet taken.
#[derive(Debug)]
pub(super) struct Requested {
    /// The frame, its particle arrays still empty while `arriving`.
    frame: Frame,
    /// The solver is copying the particles back ([`crate::backend::Solver::begin_read_back`]).
    arriving: bool,
}

impl World {
    /// Asks for a frame of the state as it stands now. On the host it is taken at once; where the solver keeps
    /// its particles on a device, their copy back starts and stepping may go on before
    /// [`Self::take_frames`] hands the frame over.
    pub fn request_frame(&mut self) {
        let arriving = self.solver.begin_read_back();
        let frame = if arriving { self.frame_without_particles() } else { self.frame() };
        self.requested.push_back(Requested { frame, arriving });
    }

    /// The requested frames whose particles are on the host, oldest first, stopping at the first still on its
    /// way (with `wait`, waits for all). A failed copy stops the run like a failed step.
    pub fn take_frames(&mut self, wait: bool) -> Result<Vec<Frame>, SimError> {
        let mut ready = Vec::new();
        while let Some(front) = self.requested.front_mut() {
            if front.arriving {
                match self.solver.finish_read_back(wait) {
                    None => break,
                    Some(Err(message)) => {
                        self.requested.clear();
                        return Err(SimError::DeviceFault {
                            time: self.time as crate::Real,
                            step: self.steps,
                            message,
                        });
                    }
                    Some(Ok(p)) => {
                        let f = &mut front.frame;
                        (f.positions, f.velocities, f.densities, f.pressures) =
                            (p.positions, p.velocities, p.densities, p.pressures);
                        front.arriving = false;
                    }
                }
            }
            ready.extend(self.requested.pop_front().map(|r| r.frame));
        }
        Ok(ready)
    }

    /// Frames requested and not yet taken.
    pub fn frames_pending(&self) -> usize {
        self.requested.len()
    }

    /// The solver as `Any` ([`crate::backend::Solver::as_any_mut`]), to reach a solver of another crate by its type.
    pub fn solver_as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        self.solver.as_any_mut()
    }

    /// [`Self::frame`] without the particle arrays (no read-back), e.g. for a viewer that draws the particles
    /// from the GPU solver's buffers.
    pub fn frame_without_particles(&self) -> Frame {
        Frame {
            time: self.time as crate::Real,
            step: self.steps,
            particle_radius: self.particle_radius(),
            rest_density: self.config.fluid.rest_density,
            container: Some(self.config.container),
            positions: Vec::new(),
            velocities: Vec::new(),
            densities: Vec::new(),
            pressures: Vec::new(),
            solids: self.solver.solid_poses(),
        }
    }
}
