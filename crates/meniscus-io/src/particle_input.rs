//! Reading particle positions from any supported file, chosen by extension. Add a format by adding a match arm
//! in [`read_particle_positions`].

use glam::Vec3;
use std::io;
use std::path::{Path, PathBuf};

/// Errors reading particle positions.
#[derive(Debug, thiserror::Error)]
pub enum ParticleReadError {
    /// The extension names no supported format.
    #[error("{0}: unknown particle file format (supported: .vtu, .ply, .xyz, .bgeo)")]
    UnknownFormat(PathBuf),
    /// The file was read but is not valid in its format.
    #[error("{0}")]
    Invalid(String),
    /// The file could not be read or parsed.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        #[source]
        source: io::Error,
    },
}

/// Reads particle positions (m) from `path`, dispatching on its extension: `.vtu` (VTK XML unstructured
/// grid), `.ply` (vertex x, y, z), `.xyz` (raw little-endian f32 triples), `.bgeo` (classic Houdini, gzipped or not).
pub fn read_particle_positions(path: &Path) -> Result<Vec<Vec3>, ParticleReadError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let io_err = |source| ParticleReadError::Io { path: path.to_path_buf(), source };
    match ext.as_deref() {
        Some("xyz") => crate::xyz::read_xyz(path).map_err(io_err),
        Some("vtu") => crate::vtu::read_vtu_points(path).map_err(|e| ParticleReadError::Invalid(e.to_string())),
        Some("ply") => crate::ply::read_ply_points(path).map_err(|e| ParticleReadError::Invalid(e.to_string())),
        Some("bgeo") => crate::bgeo::read_bgeo(path)
            .map(|points| points.positions)
            .map_err(|e| ParticleReadError::Invalid(e.to_string())),
        _ => Err(ParticleReadError::UnknownFormat(path.to_path_buf())),
    }
}
