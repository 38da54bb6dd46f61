//! The numpy arrays behind `World.positions`, `.velocities`, `.density` and `.pressure`.
//!
//! The simulation's own buffers cannot be lent to numpy: every step reorders the particles into cell order by
//! writing a second buffer and swapping the two (`permute_into`, internal to `meniscus-sph`), and emitters or
//! outflows reallocate them, so a view straight into them would point at stale or freed memory after the next
//! step. Instead each field that Python has asked for gets one read-only numpy array owned by the `World`,
//! created on first access and overwritten in place (one copy of the field) at the end of every `step`,
//! `set_velocities` and `restore_state`. Reading the property costs nothing (the same array every time); a
//! field never read costs nothing per step. When the particle count changes the array is replaced by a new
//! one on the next access, and the old one keeps its last values.

use meniscus_sph::{FluidParticles, Real, Vec3};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The arrays handed out so far (`None`: never read, or the particle count changed since).
#[derive(Debug, Default)]
pub struct Mirrors {
    /// N × 3 positions (m).
    pub positions: Option<Py<PyArray2<Real>>>,
    /// N × 3 velocities (m/s).
    pub velocities: Option<Py<PyArray2<Real>>>,
    /// N densities (kg/m³).
    pub density: Option<Py<PyArray1<Real>>>,
    /// N pressures (Pa).
    pub pressure: Option<Py<PyArray1<Real>>>,
}

impl Mirrors {
    /// Copies the particles into every array handed out (dropping those whose length no longer fits).
    pub fn refresh(&mut self, py: Python<'_>, p: &FluidParticles) {
        refresh_vec3(py, &mut self.positions, &p.positions);
        refresh_vec3(py, &mut self.velocities, &p.velocities);
        refresh_scalar(py, &mut self.density, &p.densities);
        refresh_scalar(py, &mut self.pressure, &p.pressures);
    }
}

fn refresh_vec3(py: Python<'_>, slot: &mut Option<Py<PyArray2<Real>>>, data: &[Vec3]) {
    if let Some(array) = slot {
        let array = array.bind(py);
        if array.shape()[0] == data.len() {
            fill_vec3(array, data);
        } else {
            *slot = None;
        }
    }
}

fn refresh_scalar(py: Python<'_>, slot: &mut Option<Py<PyArray1<Real>>>, data: &[Real]) {
    if let Some(array) = slot {
        let array = array.bind(py);
        if array.len() == data.len() {
            fill_scalar(array, data);
        } else {
            *slot = None;
        }
    }
}

fn fill_vec3(array: &Bound<'_, PyArray2<Real>>, data: &[Vec3]) {
    // SAFETY: the array is one this module created (C-contiguous; it, or the owner it views, read-only to
    // Python, so no Python code writes it); the GIL is held and no Rust borrow of it exists while we write.
    if let Ok(dst) = unsafe { array.as_slice_mut() } {
        for (d, v) in dst.chunks_exact_mut(3).zip(data) {
            d.copy_from_slice(&v.to_array());
        }
    }
}

fn fill_scalar(array: &Bound<'_, PyArray1<Real>>, data: &[Real]) {
    // SAFETY: as in `fill_vec3`.
    if let Ok(dst) = unsafe { array.as_slice_mut() } {
        dst.copy_from_slice(data);
    }
}

/// A read-only view of `owner` after clearing `owner`'s WRITEABLE flag: numpy refuses writes through the view
/// and refuses to make it (or any view of it) writeable again, since the memory's owner is not. The owner
/// itself stays private (reachable only as the view's `base`), so Python cannot re-enable writes on it.
fn read_only_view<'py>(owner: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let kwargs = PyDict::new(owner.py());
    kwargs.set_item("write", false)?;
    owner.call_method("setflags", (), Some(&kwargs))?;
    owner.call_method0("view")
}

/// The N × 3 mirror of `data` in `slot`, created (filled, read-only) if there is none.
pub fn vec3_view<'py>(
    py: Python<'py>,
    slot: &mut Option<Py<PyArray2<Real>>>,
    data: &[Vec3],
) -> PyResult<Bound<'py, PyArray2<Real>>> {
    if let Some(array) = slot {
        return Ok(array.bind(py).clone());
    }
    let owner = PyArray2::<Real>::zeros(py, [data.len(), 3], false);
    fill_vec3(&owner, data);
    let view = read_only_view(owner.as_any())?.cast_into::<PyArray2<Real>>()?;
    *slot = Some(view.clone().unbind());
    Ok(view)
}

/// The N mirror of `data` in `slot`, created (filled, read-only) if there is none.
pub fn scalar_view<'py>(
    py: Python<'py>,
    slot: &mut Option<Py<PyArray1<Real>>>,
    data: &[Real],
) -> PyResult<Bound<'py, PyArray1<Real>>> {
    if let Some(array) = slot {
        return Ok(array.bind(py).clone());
    }
    let owner = PyArray1::<Real>::zeros(py, data.len(), false);
    fill_scalar(&owner, data);
    let view = read_only_view(owner.as_any())?.cast_into::<PyArray1<Real>>()?;
    *slot = Some(view.clone().unbind());
    Ok(view)
}

/// A fresh N × 3 array holding a copy of `data`.
pub fn vec3_copy<'py>(py: Python<'py>, data: &[Vec3]) -> Bound<'py, PyArray2<Real>> {
    let array = PyArray2::<Real>::zeros(py, [data.len(), 3], false);
    fill_vec3(&array, data);
    array
}

/// `obj` (any array-like of shape N × 3) as `Vec3`s, converted to float32 by numpy; `what` names it in errors.
pub fn vec3s_from(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Vec3>> {
    let np = obj.py().import("numpy")?;
    let array = np.call_method1("ascontiguousarray", (obj, "float32"))?;
    let array = array
        .cast_into::<PyArray2<Real>>()
        .map_err(|_| crate::errors::value_error(format!("{what} must be a 2-D array of shape (N, 3)")))?;
    let shape = array.shape();
    if shape[1] != 3 {
        return Err(crate::errors::value_error(format!("{what} must have shape (N, 3), got {shape:?}")));
    }
    let readonly = array.readonly();
    let flat = readonly.as_slice().map_err(crate::errors::value_error)?;
    Ok(flat.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect())
}

/// `obj` (any array-like of N numbers) as float32 values; `what` names it in errors.
pub fn scalars_from(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Real>> {
    let np = obj.py().import("numpy")?;
    let array = np.call_method1("ascontiguousarray", (obj, "float32"))?;
    let array = array
        .cast_into::<PyArray1<Real>>()
        .map_err(|_| crate::errors::value_error(format!("{what} must be a 1-D array")))?;
    let readonly = array.readonly();
    Ok(readonly.as_slice().map_err(crate::errors::value_error)?.to_vec())
}
