//! SPH core of Meniscus: particles (one array per field), kernels, the uniform-grid neighbour search,
//! boundaries, solvers (one file per published method) and the [`World`] that steps them.
//!
//! This crate does no file IO, no GPU work and no CLI parsing, and holds no global state: two worlds can
//! run side by side in one process. Data goes out as a [`Frame`] snapshot.
//!
//! Units are SI throughout: metres, seconds, kilograms.
//!
//! # The public surface
//! - the crate root: [`World`], [`WorldConfig`] and its parts, [`Frame`], [`StepStats`], solids ([`Solid`],
//!   [`Motion`], [`box_mesh`]), probes, emitters, spray and foam ([`DiffuseParticles`]), the typed
//!   [`WorldState`] and the errors;
//! - [`kernels`]: the smoothing kernels (Müller 2003's, the cubic spline);
//! - [`maps`]: volume maps and the keys `meniscus-io` caches them on disk by;
//! - [`backend`]: what a solver outside this crate (the wgpu DFSPH of `meniscus-gpu`) implements and reads.
//!
//! Everything else (neighbour grids, boundary sampling, the solvers' passes) is `pub(crate)`; the lint below
//! keeps it so.
#![warn(unreachable_pub, unnameable_types, missing_docs)]

pub(crate) mod aabb;
pub(crate) mod boundary;
pub(crate) mod compression;
pub(crate) mod config;
pub(crate) mod diffuse_ihmsen2012;
pub(crate) mod emission;
pub(crate) mod emitter;
pub(crate) mod error;
pub(crate) mod floor;
pub(crate) mod fluid_volume;
pub(crate) mod frame;
pub mod kernels;
pub(crate) mod lattice;
pub(crate) mod neighbors;
pub(crate) mod particles;
pub(crate) mod periodic;
mod pool;
pub(crate) mod probes;
pub(crate) mod rigid;
pub(crate) mod solver;
pub(crate) mod state;
pub(crate) mod stats;
pub(crate) mod walls;
pub(crate) mod world;

/// Volume maps (Bender et al. 2019) of static solids and the keys a disk cache stores them by.
pub mod maps {
    pub use crate::boundary::static_maps::{MapRequest, StaticMaps, map_context};
    pub use crate::boundary::volume_map::{DEFAULT_SPACING_IN_SUPPORTS, MapContext, MapData, MapSample, VolumeMap};
}

/// The interface of a solver implemented outside this crate (`meniscus-gpu`'s wgpu DFSPH): the [`Solver`]
/// trait, the environment it steps in, and the constants and helpers it must share with the CPU solvers so that
/// both devices solve the same equations.
///
/// [`Solver`]: backend::Solver
pub mod backend {
    pub use crate::boundary::BoundaryParticles;
    pub use crate::boundary::morris::BETA_MAX as NO_SLIP_BETA_MAX;
    pub use crate::boundary::sampling::SamplingParams;
    pub use crate::boundary::wall_tables::{FRICTION_EPS, WallRegion};
    pub use crate::neighbors::{UniformGrid, brute_force_neighbors};
    pub use crate::rigid::coupling::{advance_free_bodies, impulses_from_boundary_particles};
    pub use crate::solver::dfsph_bender2017::MIN_NEIGHBORS_FOR_DIVERGENCE;
    pub use crate::solver::nonpressure::{lattice_laplacian_response, lattice_shear_response};
    pub use crate::solver::{Environment, FluidNeighbors, Solver, StepReport};
    pub use crate::stats::ParticleScan;
}

/// The floating-point type of the simulation.
pub type Real = f32;
pub use glam::Vec3;

pub use aabb::Aabb;
pub use boundary::mesh_distance::MeshError;
pub use boundary::moving::{MovingBoundary, MovingSolid, SolidPose};
pub use boundary::primitives::{box_mesh, sphere_mesh};
pub use boundary::{Solid, SolidMotion, SolidShape, Transform, TriangleMesh};
pub use compression::{ClosedWindow, CompressionWatch, SimWarning};
pub use config::{
    BoundaryModel, ComputeDevice, DEFAULT_MAX_PARTICLES, DfsphParams, FlipParams, FlipPreconditioner, FlipTransfer,
    FluidProperties, Muller2003Params, PairGradients, SolverConfig, TimeStepParams, ViscosityForm, ViscositySolver,
    VolumeMapParams, WorldConfig,
};
pub use diffuse_ihmsen2012::{DiffuseKind, DiffuseParams, DiffuseParticles};
pub use emitter::{Emitter, EmitterProgress, EmitterShape};
pub use error::{ConfigError, SimError};
pub use fluid_volume::FluidMesh;
pub use frame::Frame;
pub use lattice::{fill_box, lattice_counts};
pub use particles::FluidParticles;
pub use probes::{ForceProbe, HeightProbe, PointProbe, ProbeSet, Probes, Readings};
pub use rigid::body::RigidBody;
pub use rigid::{Interpolation, Keyframe, Motion, Pose};
pub use solver::flip_zhu2005::GridReport;
pub use solver::surface_tension_akinci2013::{
    Coefficients as SurfaceTensionCoefficients, coefficients as surface_tension_coefficients,
};
pub use state::{BodyState, DfsphState, EmissionState, GridState, SolverState, StateError, WorldState};
pub use stats::StepStats;
pub use world::World;
