//! `meniscus.write_vtu` and `meniscus.read_particles`: particle files through `meniscus-io`.

use crate::arrays::{scalars_from, vec3s_from};
use crate::errors::{os_error, value_error};
use crate::world::World;
use meniscus_sph::{Frame, Real};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Writes particles to a VTK XML `.vtu` file (binary, the CLI's frames: point arrays `velocity`, `density`,
/// `pressure`). `source` is a `World` (its current particles) or positions (N × 3, m) with optional
/// `velocities` (m/s, N × 3), `density` (kg/m³, N) and `pressure` (Pa, N); missing fields are written as zeros.
/// The write is atomic (temporary file, then rename).
#[pyfunction]
#[pyo3(signature = (path, source, *, velocities = None, density = None, pressure = None, time = 0.0))]
pub fn write_vtu(
    py: Python<'_>,
    path: PathBuf,
    source: &Bound<'_, PyAny>,
    velocities: Option<&Bound<'_, PyAny>>,
    density: Option<&Bound<'_, PyAny>>,
    pressure: Option<&Bound<'_, PyAny>>,
    time: Real,
) -> PyResult<()> {
    let frame = if let Ok(world) = source.cast::<World>() {
        world.borrow_mut().inner().frame()
    } else {
        let positions = vec3s_from(source, "positions")?;
        let n = positions.len();
        let velocities = match velocities {
            Some(v) => vec3s_from(v, "velocities")?,
            None => vec![meniscus_sph::Vec3::ZERO; n],
        };
        let scalars = |a: Option<&Bound<'_, PyAny>>, what: &str| match a {
            Some(a) => scalars_from(a, what),
            None => Ok(vec![0.0; n]),
        };
        let (densities, pressures) = (scalars(density, "density")?, scalars(pressure, "pressure")?);
        if velocities.len() != n || densities.len() != n || pressures.len() != n {
            return Err(value_error(format!("every field must have one row per particle ({n})")));
        }
        Frame { time, positions, velocities, densities, pressures, ..Frame::default() }
    };
    py.detach(|| meniscus_io::vtu::write_particles_vtu(&path, &frame))
        .map_err(|e| os_error(format!("writing {}: {e}", path.display())))
}

/// Reads a particle file, chosen by extension: `.vtu` (VTK XML, as `meniscus run` writes) gives a dict with
/// `positions` (N × 3, m) and, when the file has them, `velocities` (m/s), `density` (kg/m³), `pressure` (Pa)
/// and `time` (s); `.ply`, `.xyz` and `.bgeo` give `positions` only.
#[pyfunction]
pub fn read_particles<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let is_vtu = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("vtu"));
    if is_vtu {
        let frame = meniscus_io::vtu_read::read_particle_frame(&path).map_err(os_error)?;
        let n = frame.len();
        d.set_item("positions", crate::arrays::vec3_copy(py, &frame.positions))?;
        if frame.velocities.len() == n {
            d.set_item("velocities", crate::arrays::vec3_copy(py, &frame.velocities))?;
        }
        if frame.densities.len() == n {
            d.set_item("density", numpy::PyArray1::from_slice(py, &frame.densities))?;
        }
        if frame.pressures.len() == n {
            d.set_item("pressure", numpy::PyArray1::from_slice(py, &frame.pressures))?;
        }
        d.set_item("time", frame.time)?;
    } else {
        let positions = meniscus_io::particle_input::read_particle_positions(&path).map_err(os_error)?;
        d.set_item("positions", crate::arrays::vec3_copy(py, &positions))?;
    }
    Ok(d)
}
