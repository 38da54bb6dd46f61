//! The `meniscus` Python package's native module (`meniscus._meniscus`): scenes, worlds with numpy views of
//! their particles, surface reconstruction, headless rendering and particle files, over the Rust crates.
//! The Python-side docs and type stubs are in `python/meniscus/`; the tests in `tests/python_api/`.
//!
//! Built by maturin (`pip install .` at the repository root). Without the `extension-module` feature (plain
//! `cargo build/test --workspace`) it compiles as an ordinary library and links no Python.

// pyo3's #[pymodule]/#[pyclass]/#[pymethods] macros expand to unsafe FFI code; nothing here writes `unsafe` itself.
#![allow(unsafe_code)]

mod arrays;
mod errors;
mod files;
mod mesh;
mod render;
mod scene;
mod state;
mod world;

use pyo3::prelude::*;

/// The native module; `meniscus/__init__.py` re-exports everything in it.
#[pymodule]
fn _meniscus(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SceneError", py.get_type::<errors::SceneError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<world::World>()?;
    m.add_class::<world::StepStats>()?;
    m.add_class::<state::State>()?;
    m.add_class::<render::Renderer>()?;
    m.add_function(wrap_pyfunction!(mesh::reconstruct_surface, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(files::write_vtu, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_particles, m)?)?;
    m.add_function(wrap_pyfunction!(scene::builtin_scenes, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
