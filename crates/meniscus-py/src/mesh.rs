//! `meniscus.reconstruct_surface`: a watertight triangle mesh of the liquid surface of particle positions.

use crate::arrays::vec3s_from;
use crate::errors::value_error;
use meniscus_sph::{Real, Vec3};
use meniscus_surface::{InteriorCulling, ParticleVolume, SurfaceParams, TaubinParams, TriMesh};
use numpy::{PyArray2, PyArrayMethods};
use pyo3::prelude::*;

/// Surface parameters as the CLI's `run --surface` and `render` use them: support 4r, cubes of r/2, lattice
/// volumes (2r)³ with iso value 0.5, 30 Taubin iterations (`crates/meniscus/src/surface.rs`).
pub fn frame_params(radius: Real) -> (SurfaceParams, TaubinParams) {
    let params = SurfaceParams {
        particle_radius: radius,
        particle_volume: ParticleVolume::Lattice,
        iso_value: 0.5,
        ..SurfaceParams::default()
    };
    (params, TaubinParams { iterations: 30, ..TaubinParams::default() })
}

/// Reconstructs and smooths the surface of `points`, GIL released.
pub fn mesh_of(py: Python<'_>, points: &[Vec3], params: &SurfaceParams, smoothing: &TaubinParams) -> PyResult<TriMesh> {
    py.detach(|| {
        let (mut mesh, _) = meniscus_surface::reconstruct_surface(points, params)?;
        if smoothing.iterations > 0 {
            meniscus_surface::smooth_taubin(&mut mesh, smoothing);
        }
        Ok::<_, meniscus_surface::SurfaceError>(mesh)
    })
    .map_err(value_error)
}

/// The liquid surface of particles at `points` (N × 3, m) of radius `radius` (m), by marching cubes on the
/// SPH volume fraction, then Taubin smoothing. Lengths other than `radius` are multiples of it:
/// `kernel_radius` is the compact support, `cube_size` the marching-cubes cell. `particle_volume` is
/// `"lattice"` ((2r)³ each) or `"density"` (1/Σ W, splashes stay visible). Returns `(vertices, triangles,
/// normals)`: V × 3 float32 (m), T × 3 uint32 (counter-clockwise seen from outside), V × 3 float32 unit
/// outward normals. The defaults are the CLI's (`meniscus run --surface`).
#[pyfunction]
#[pyo3(signature = (points, radius, *, kernel_radius = 4.0, cube_size = 0.5, iso_value = 0.5, smoothing_iterations = 30, particle_volume = "lattice", interior_culling = true))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn reconstruct_surface<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    radius: Real,
    kernel_radius: Real,
    cube_size: Real,
    iso_value: Real,
    smoothing_iterations: u32,
    particle_volume: &str,
    interior_culling: bool,
) -> PyResult<(Bound<'py, PyArray2<Real>>, Bound<'py, PyArray2<u32>>, Bound<'py, PyArray2<Real>>)> {
    let points = vec3s_from(points, "points")?;
    let (base, mut smoothing) = frame_params(radius);
    let particle_volume = match particle_volume {
        "lattice" => ParticleVolume::Lattice,
        "density" => ParticleVolume::FromDensity,
        other => return Err(value_error(format!("particle_volume '{other}': expected 'lattice' or 'density'"))),
    };
    let params = SurfaceParams {
        kernel_radius,
        cube_size,
        iso_value,
        particle_volume,
        interior_culling: if interior_culling { base.interior_culling } else { InteriorCulling::Off },
        ..base
    };
    params.validate().map_err(value_error)?;
    smoothing.iterations = smoothing_iterations;
    let mesh = mesh_of(py, &points, &params, &smoothing)?;
    let vertices = crate::arrays::vec3_copy(py, &mesh.vertices);
    let normals = crate::arrays::vec3_copy(py, &mesh.normals);
    let flat: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let triangles = numpy::PyArray1::from_vec(py, flat).reshape([mesh.triangles.len(), 3])?;
    Ok((vertices, triangles, normals))
}
