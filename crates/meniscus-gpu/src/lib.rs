//! DFSPH on the GPU for Meniscus, through wgpu compute shaders (Vulkan, Metal, DX12; Mesa's lavapipe in CI).
//!
//! The step is `meniscus-sph`'s DFSPH (Bender & Koschier 2015/2017, Akinci 2012 boundary particles) as WGSL
//! passes over particles kept on the device in `f32`: a counting sort into grid cells every step (atomic
//! counts, a hierarchical prefix scan, scatter, then each cell in its previous order so that results are
//! deterministic), densities and factors, the two solves with warm starts and the CPU's stopping rules,
//! viscosity, XSPH and wall friction, the CFL step, advection. Only reduced values and the solves' state (48
//! bytes per submission) come back to the host while stepping; particles come back when a frame or checkpoint
//! is taken.
//!
//! [`attach`] puts the solver into a [`World`] built on the CPU (which samples the boundary and fills the
//! fluid), so scene files, frames, checkpoints and the CLI work as with the CPU solver.

mod buffers;
mod context;
mod display;
mod layout;
mod pipelines;
mod readback;
mod solver;

pub use context::GpuDevice;
pub use display::{DisplayInstances, DisplayValue};
pub use solver::GpuDfsph;

use meniscus_sph::backend::Solver;
use meniscus_sph::{BoundaryModel, SolverConfig, World, WorldConfig};

/// Why the GPU solver cannot run.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter at all.
    #[error(
        "no GPU adapter found ({0}); install a driver (e.g. Mesa's lavapipe: apt-get install mesa-vulkan-drivers \
         libvulkan1), set WGPU_BACKEND=vulkan|gl, or run with --device cpu"
    )]
    NoAdapter(String),
    /// The adapter has no compute shaders (e.g. an old GL driver).
    #[error("the GPU adapter {0} has no compute shaders; run with --device cpu")]
    NoCompute(String),
    /// A device limit is too small for this solver or scene.
    #[error(
        "the GPU adapter {adapter} has {limit} = {has}, this run needs {needs}; use a smaller scene or --device cpu"
    )]
    Limit {
        /// The adapter.
        adapter: String,
        /// The limit's name (as in `wgpu::Limits`).
        limit: &'static str,
        /// What the adapter offers.
        has: u64,
        /// What the run needs.
        needs: u64,
    },
    /// The container's grid has more cells than the prefix scan handles.
    #[error(
        "the container's grid has {cells} cells of one kernel support, the GPU scan handles at most {limit}; use a \
         smaller container, a larger particle_radius or --device cpu"
    )]
    GridTooLarge {
        /// Cells of the grid.
        cells: u64,
        /// The most cells.
        limit: u64,
    },
    /// The device refused to start.
    #[error("could not create a GPU device: {0}; run with --device cpu")]
    Device(String),
    /// The scene uses something the GPU solver does not do yet.
    #[error("{key}: {why} on the GPU solver yet; run with --device cpu")]
    Unsupported {
        /// The scene key.
        key: String,
        /// What is missing.
        why: String,
    },
    /// The world has already stepped on another solver.
    #[error("the world has already stepped; attach the GPU solver before the first step")]
    AlreadyStepped,
}

fn unsupported(key: impl Into<String>, why: &str) -> GpuError {
    GpuError::Unsupported { key: key.into(), why: why.into() }
}

/// Fails, naming the scene key, unless the GPU solver can run `config`: DFSPH with boundary particles (static,
/// kinematic and rigid-body solids; not no-slip rigid bodies with a boundary viscosity), no emitters, outflows,
/// domain box, periodic axes, surface tension or adhesion.
pub fn check_supported(config: &WorldConfig) -> Result<(), GpuError> {
    let SolverConfig::Dfsph(p) = config.solver else {
        return Err(unsupported("solver.method", "only \"dfsph\" runs"));
    };
    if p.boundary != BoundaryModel::Particles {
        return Err(unsupported("boundary.method", "volume maps do not run"));
    }
    if p.viscosity_solver != meniscus_sph::ViscositySolver::Explicit {
        return Err(unsupported("solver.dfsph.viscosity", "implicit viscosity does not run"));
    }
    let no_slip_body =
        |s: &meniscus_sph::Solid| s.no_slip && matches!(s.motion, meniscus_sph::SolidMotion::Dynamic { .. });
    if p.boundary_viscosity > 0.0
        && let Some(k) = config.solids.iter().position(no_slip_body)
    {
        return Err(unsupported(format!("solids[{k}].no_slip"), "the wall friction on rigid bodies does not run"));
    }
    if !config.emitters.is_empty() {
        return Err(unsupported("emitters", "emitters do not run"));
    }
    if !config.outflows.is_empty() || config.domain.is_some() {
        return Err(unsupported(if config.domain.is_some() { "domain" } else { "outflows" }, "outflows do not run"));
    }
    if config.periodic.iter().any(|&a| a) {
        return Err(unsupported("simulation.periodic", "periodic axes do not run"));
    }
    if config.fluid.surface_tension != 0.0 {
        return Err(unsupported("fluid.surface_tension", "surface tension does not run"));
    }
    if config.fluid.adhesion != 0.0 {
        return Err(unsupported("fluid.adhesion", "adhesion does not run"));
    }
    Ok(())
}

/// Replaces the CPU solver of `world` (built, not yet stepped) by [`GpuDfsph`] on the default adapter and
/// returns "name (backend), room for N particles" of the adapter.
pub fn attach(world: &mut World) -> Result<String, GpuError> {
    check_supported(world.config())?;
    attach_on(world, GpuDevice::new()?)
}

/// [`attach`] on a given device, e.g. one shared with a renderer ([`GpuDevice::shared`]) so that it draws the
/// particles from the solver's buffers ([`display`]).
pub fn attach_on(world: &mut World, gpu: GpuDevice) -> Result<String, GpuError> {
    let config = world.config().clone();
    check_supported(&config)?;
    let SolverConfig::Dfsph(params) = config.solver else { unreachable!("checked above") };
    let description = format!("{}, room for {} particles", gpu.description, gpu.particle_capacity());
    world.replace_solver(GpuError::AlreadyStepped, |old, particles, _env| {
        let boundary = old.static_boundary().ok_or_else(|| unsupported("solver.method", "only \"dfsph\" runs"))?;
        let moving = old.moving_solids().cloned().unwrap_or_else(meniscus_sph::MovingBoundary::empty);
        let lattice_sum = old.lattice_kernel_sum(config.particle_radius);
        let solver = GpuDfsph::new(gpu, &config, params, (boundary, moving), particles, lattice_sum)?;
        Ok(Box::new(solver) as Box<dyn Solver>)
    })?;
    Ok(description)
}

/// The particles of a world stepping on [`GpuDfsph`] as render instances on its device (see
/// [`GpuDfsph::display_instances`]); `None` when the world steps elsewhere or the host's particles are newer.
pub fn display(world: &mut World, value: DisplayValue) -> Option<Result<DisplayInstances, String>> {
    world.solver_as_any_mut()?.downcast_mut::<GpuDfsph>()?.display_instances(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_tension_and_adhesion_are_refused_by_name() {
        let mut config = meniscus_io::load_scene("dam_break").unwrap().world;
        check_supported(&config).unwrap();
        config.fluid.surface_tension = 0.0728;
        let e = check_supported(&config).unwrap_err().to_string();
        assert!(e.contains("fluid.surface_tension"), "{e}");
        config.fluid.adhesion = 0.5;
        config.fluid.surface_tension = 0.0;
        let e = check_supported(&config).unwrap_err().to_string();
        assert!(e.contains("fluid.adhesion"), "{e}");
    }

    #[test]
    fn implicit_viscosity_is_refused_by_name() {
        let mut config = meniscus_io::load_scene("dam_break").unwrap().world;
        let SolverConfig::Dfsph(p) = &mut config.solver else { panic!("dam_break is dfsph") };
        p.viscosity_solver = meniscus_sph::ViscositySolver::IMPLICIT;
        let e = check_supported(&config).unwrap_err().to_string();
        assert!(e.contains("solver.dfsph.viscosity"), "{e}");
    }
}
