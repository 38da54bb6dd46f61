//! Everything in Meniscus that reads or writes files: scene TOML, particle and mesh exporters, importers,
//! checkpoints. Writes are atomic (temporary file, then rename).

pub mod atomic;
pub mod bgeo;
pub mod builtin;
pub mod checkpoint;
pub mod csv_log;
pub mod image;
pub mod map_cache;
pub mod mesh_export;
pub mod obj;
pub mod output;
pub mod particle_input;
pub mod ply;
pub mod probe_csv;
pub mod pvd;
pub mod read_error;
pub mod rigid_csv;
pub mod scene;
pub mod scene_error;
pub mod scene_write;
pub mod splishsplash;
pub mod video;
pub mod vtu;
pub mod vtu_read;
pub mod xyz;

pub use builtin::{BUILTIN_SCENES, BuiltinScene, default_scene};
pub use output::{FrameWriter, ParticleFormat};
pub use scene::{Scene, load_scene, load_scene_file, parse_scene};
pub use scene_error::SceneError;
pub use scene_write::{NativeScene, scene_to_native};
