//! The package's exceptions and the conversions from the Rust errors, with the CLI's messages.

use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    meniscus,
    SceneError,
    PyValueError,
    "A scene that cannot be used: the message names the file, line, column and key as `meniscus check` does."
);
create_exception!(
    meniscus,
    SimulationError,
    PyRuntimeError,
    "A simulation that went unstable (the CLI's exit code 1); the world keeps the state of its last good step."
);

/// A scene-file error (parse, unknown key, bad value) as [`SceneError`].
pub fn scene_error(e: meniscus_io::SceneError) -> PyErr {
    SceneError::new_err(e.to_string())
}

/// A configuration the world refused, as [`SceneError`] prefixed with the scene's origin (as the CLI does).
pub fn config_error(origin: &str, e: impl std::fmt::Display) -> PyErr {
    SceneError::new_err(format!("{origin}: {e}"))
}

/// A failed step as [`SimulationError`].
pub fn sim_error(e: meniscus_sph::SimError) -> PyErr {
    SimulationError::new_err(e.to_string())
}

/// A file error as `OSError`.
pub fn os_error(e: impl std::fmt::Display) -> PyErr {
    PyOSError::new_err(e.to_string())
}

/// Bad arguments as `ValueError`.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}
