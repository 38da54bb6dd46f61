//! Checkpoints of a run: the complete simulation state plus what the run needs to continue (scene text,
//! run settings, frame counter, the `.pvd` series so far), in a compact binary format with a version and a
//! CRC-32, written atomically.
//!
//! ```text
//! magic "MNSCCKPT" (8 bytes) | version u32 | payload length u64 | CRC-32 (IEEE) of the payload u32 | payload
//! ```
//!
//! The payload is little endian: strings and arrays are prefixed with their length (u64), floats are IEEE
//! `f32`/`f64` bit patterns, so a state reads back bit for bit. Field order is that of [`Checkpoint`].
//! After the particle arrays come the solver's typed state (`solver_state.rs`) and the emission state (emitters'
//! progress, emitted and removed totals, the particle-limit warning flag). Versions 1 and 2 stored the solver
//! state as untyped arrays; they are refused with a message (their configuration fingerprints no longer match
//! either).

mod solver_state;

use crate::atomic::write_atomically;
use crate::output::ParticleFormat;
use crate::pvd::PvdEntry;
use meniscus_sph::EmitterProgress;
use meniscus_sph::{EmissionState, Real, Vec3, WorldConfig, WorldState};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Magic bytes at the start of every checkpoint.
pub const MAGIC: &[u8; 8] = b"MNSCCKPT";
/// The checkpoint layout this build writes and reads.
pub const VERSION: u32 = 3;
/// The oldest layout this build still reads.
pub const OLDEST_VERSION: u32 = 3;
/// File name extension of checkpoints.
pub const EXTENSION: &str = "mckpt";
const HEADER_LEN: usize = 8 + 4 + 8 + 4;

/// How the scene text is to be parsed again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SceneKind {
    /// Native TOML scene.
    Toml,
    /// SPlisHSPlasH JSON scene.
    SplishSplashJson,
}

/// Everything needed to continue a run exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// Where the scene came from (a path or built-in name), for messages.
    pub scene_origin: String,
    /// The run's name (output sub-folder and `.pvd` stem).
    pub scene_name: String,
    /// Parser for [`Self::scene_text`].
    pub scene_kind: SceneKind,
    /// The full scene text the run was started from.
    pub scene_text: String,
    /// Simulated end time of the run (s).
    pub end_time: Real,
    /// Output frames per simulated second (1/s).
    pub fps: Real,
    /// Particle file format.
    pub format: ParticleFormat,
    /// Particle limit in force.
    pub max_particles: u64,
    /// [`config_fingerprint`] of the world configuration: a build whose defaults differ is detected.
    pub config_fingerprint: u32,
    /// Index of the next frame due (frames are due at `k / fps`).
    pub next_frame: u64,
    /// Number of particle files written so far.
    pub frames_written: u64,
    /// The `.pvd` series written so far.
    pub series: Vec<PvdEntry>,
    /// The simulation state.
    pub world: WorldState,
}

/// CRC-32 of the configuration's debug text: equal configurations, equal fingerprints.
pub fn config_fingerprint(config: &WorldConfig) -> u32 {
    crc32fast::hash(format!("{config:?}").as_bytes())
}

/// Why a checkpoint cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be read.
    #[error("cannot read checkpoint {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: io::Error,
    },
    /// The file is damaged, truncated, or of another version.
    #[error("checkpoint {path} is unusable: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

struct Out(Vec<u8>);

impl Out {
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.u32(v.to_bits());
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
    fn reals(&mut self, values: &[Real]) {
        self.u64(values.len() as u64);
        values.iter().for_each(|&v| self.f32(v));
    }
    fn vectors(&mut self, values: &[Vec3]) {
        self.u64(values.len() as u64);
        values.iter().flat_map(|v| v.to_array()).for_each(|v| self.f32(v));
    }
}

/// The checkpoint's bytes (header and payload).
pub fn encode_checkpoint(c: &Checkpoint) -> Vec<u8> {
    let mut o = Out(Vec::with_capacity(64 + c.world.len() * 44 + c.scene_text.len()));
    o.str(&c.scene_origin);
    o.str(&c.scene_name);
    o.u32(match c.scene_kind {
        SceneKind::Toml => 0,
        SceneKind::SplishSplashJson => 1,
    });
    o.str(&c.scene_text);
    o.f32(c.end_time);
    o.f32(c.fps);
    o.str(c.format.extension());
    o.u64(c.max_particles);
    o.u32(c.config_fingerprint);
    o.u64(c.next_frame);
    o.u64(c.frames_written);
    o.u64(c.series.len() as u64);
    for e in &c.series {
        o.u64(e.time.to_bits());
        o.u32(e.part);
        o.str(&e.file);
    }
    let w = &c.world;
    o.u64(w.time.to_bits());
    o.u64(w.steps);
    o.f32(w.mass);
    o.vectors(&w.positions);
    o.vectors(&w.velocities);
    o.vectors(&w.accelerations);
    o.reals(&w.densities);
    o.reals(&w.pressures);
    solver_state::encode(&mut o, &w.solver);
    encode_emission(&mut o, &w.emission);
    let payload = o.0;
    let mut bytes = Vec::with_capacity(HEADER_LEN + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&VERSION.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);
    bytes
}

fn encode_emission(o: &mut Out, e: &EmissionState) {
    o.u64(e.progress.len() as u64);
    for p in &e.progress {
        o.u64(p.extruded.to_bits());
        o.u64(p.layers);
    }
    o.u64(e.emitted_total);
    o.u64(e.removed_total);
    o.u32(u32::from(e.full_warned));
}

fn decode_emission(i: &mut In) -> Result<EmissionState, String> {
    let n = i.len(16)?;
    let progress = (0..n)
        .map(|_| Ok(EmitterProgress { extruded: f64::from_bits(i.u64()?), layers: i.u64()? }))
        .collect::<Result<Vec<_>, String>>()?;
    let (emitted_total, removed_total) = (i.u64()?, i.u64()?);
    let full_warned = match i.u32()? {
        0 => false,
        1 => true,
        k => return Err(format!("emission flag {k} is neither 0 nor 1")),
    };
    Ok(EmissionState { progress, emitted_total, removed_total, full_warned })
}

struct In<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> In<'a> {
    fn take(&mut self, len: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(len).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| format!("payload ends early (byte {} of {})", self.at, self.bytes.len()))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap_or_default()))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap_or_default()))
    }
    fn f32(&mut self) -> Result<f32, String> {
        self.u32().map(f32::from_bits)
    }
    /// A length prefix for `width`-byte items, checked against the bytes left.
    fn len(&mut self, width: usize) -> Result<usize, String> {
        let n = self.u64()?;
        let left = (self.bytes.len() - self.at) as u64;
        if n.checked_mul(width.max(1) as u64).is_none_or(|b| b > left) {
            return Err(format!("length {n} exceeds the {left} bytes left"));
        }
        Ok(n as usize)
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.len(1)?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| "a text field is not UTF-8".to_string())
    }
    fn reals(&mut self) -> Result<Vec<Real>, String> {
        let n = self.len(4)?;
        Ok(self.take(4 * n)?.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap_or_default())).collect())
    }
    fn vectors(&mut self) -> Result<Vec<Vec3>, String> {
        let n = self.len(12)?;
        let raw = self.take(12 * n)?;
        let f = |c: &[u8]| f32::from_le_bytes(c.try_into().unwrap_or_default());
        Ok(raw.chunks_exact(12).map(|c| Vec3::new(f(&c[..4]), f(&c[4..8]), f(&c[8..]))).collect())
    }
}

/// Parses checkpoint bytes: checks magic, version, length and CRC before reading anything else.
pub fn parse_checkpoint(bytes: &[u8]) -> Result<Checkpoint, String> {
    if bytes.len() < HEADER_LEN || &bytes[..8] != MAGIC {
        return Err("not a Meniscus checkpoint (bad magic or shorter than the header)".into());
    }
    let mut header = In { bytes: &bytes[8..HEADER_LEN], at: 0 };
    let version = header.u32()?;
    if !(OLDEST_VERSION..=VERSION).contains(&version) {
        return Err(format!(
            "checkpoint format version {version}; this build reads versions {OLDEST_VERSION} to {VERSION} \
             (start the run again: an older build's checkpoint does not continue here)"
        ));
    }
    let len = header.u64()?;
    let crc = header.u32()?;
    let payload = &bytes[HEADER_LEN..];
    if payload.len() as u64 != len {
        return Err(format!("truncated or padded: header says {len} payload bytes, file has {}", payload.len()));
    }
    if crc32fast::hash(payload) != crc {
        return Err("checksum mismatch: the file is damaged".into());
    }
    let checkpoint = decode_payload(&mut In { bytes: payload, at: 0 })?;
    checkpoint.world.check().map_err(|e| e.to_string())?;
    Ok(checkpoint)
}

fn decode_payload(i: &mut In) -> Result<Checkpoint, String> {
    let scene_origin = i.str()?;
    let scene_name = i.str()?;
    let scene_kind = match i.u32()? {
        0 => SceneKind::Toml,
        1 => SceneKind::SplishSplashJson,
        k => return Err(format!("unknown scene kind {k}")),
    };
    let scene_text = i.str()?;
    let (end_time, fps) = (i.f32()?, i.f32()?);
    let format_name = i.str()?;
    let format = ParticleFormat::from_extension(&format_name).ok_or(format!("unknown format `{format_name}`"))?;
    let (max_particles, config_fingerprint) = (i.u64()?, i.u32()?);
    let (next_frame, frames_written) = (i.u64()?, i.u64()?);
    let entries = i.len(16)?;
    let mut series = Vec::with_capacity(entries);
    for _ in 0..entries {
        let time = f64::from_bits(i.u64()?);
        let part = i.u32()?;
        series.push(PvdEntry { time, part, file: i.str()? });
    }
    let (time, steps, mass) = (f64::from_bits(i.u64()?), i.u64()?, i.f32()?);
    let (positions, velocities, accelerations) = (i.vectors()?, i.vectors()?, i.vectors()?);
    let (densities, pressures) = (i.reals()?, i.reals()?);
    let solver = solver_state::decode(i)?;
    let emission = decode_emission(i)?;
    if i.at != i.bytes.len() {
        return Err(format!("{} unexpected bytes after the state", i.bytes.len() - i.at));
    }
    let world =
        WorldState { time, steps, mass, positions, velocities, accelerations, densities, pressures, solver, emission };
    Ok(Checkpoint {
        scene_origin,
        scene_name,
        scene_kind,
        scene_text,
        end_time,
        fps,
        format,
        max_particles,
        config_fingerprint,
        next_frame,
        frames_written,
        series,
        world,
    })
}

/// Writes `checkpoint` to `path` atomically.
pub fn write_checkpoint(path: &Path, checkpoint: &Checkpoint) -> io::Result<()> {
    let bytes = encode_checkpoint(checkpoint);
    write_atomically(path, |w| w.write_all(&bytes))
}

/// Reads and verifies the checkpoint at `path`.
pub fn read_checkpoint(path: &Path) -> Result<Checkpoint, CheckpointError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io { path: name.clone(), source })?;
    parse_checkpoint(&bytes).map_err(|message| CheckpointError::Invalid { path: name, message })
}

/// The checkpoint file for a state after `steps` steps in `dir` (names sort by step count).
pub fn checkpoint_path(dir: &Path, steps: u64) -> PathBuf {
    dir.join(format!("checkpoint-{steps:012}.{EXTENSION}"))
}

/// Checkpoint files in `dir`, newest (most steps) first.
pub fn list_checkpoints(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            name.starts_with("checkpoint-") && name.ends_with(&format!(".{EXTENSION}"))
        })
        .collect();
    paths.sort();
    paths.reverse();
    paths
}

#[cfg(test)]
mod tests {
    use super::*;
    use meniscus_sph::{BodyState, DfsphState, GridState, SolverState};

    pub(crate) fn sample() -> Checkpoint {
        let n = 3;
        Checkpoint {
            scene_origin: "tiny.toml".into(),
            scene_name: "tiny".into(),
            scene_kind: SceneKind::Toml,
            scene_text: "format = 1\n# ü\n".into(),
            end_time: 1.5,
            fps: 30.0,
            format: ParticleFormat::BgeoGz,
            max_particles: 1000,
            config_fingerprint: 0xdead_beef,
            next_frame: 7,
            frames_written: 7,
            series: vec![PvdEntry { time: 0.1, part: 0, file: "tiny/particles_00000.vtu".into() }],
            world: WorldState {
                time: 0.2,
                steps: 123,
                mass: 0.008,
                positions: (0..n).map(|i| Vec3::splat(i as f32 * 0.1)).collect(),
                velocities: vec![Vec3::new(f32::MIN_POSITIVE, -0.0, 1e-30); n],
                accelerations: vec![Vec3::Y; n],
                densities: vec![1000.5; n],
                pressures: vec![3.25; n],
                solver: SolverState::Dfsph(DfsphState {
                    kappa: vec![1.0, -2.0, 3.5],
                    kappa_v: Vec::new(),
                    last_dt: 1e-3,
                    clock: 0.1 + 0.2,
                    bodies: vec![BodyState {
                        position: Vec3::new(0.1, 0.2, 0.3),
                        orientation: glam::Quat::from_xyzw(0.1, 0.2, 0.3, 0.927_361_8),
                        linear_velocity: Vec3::new(-1.0, 0.5, 1e-7),
                        angular_velocity: Vec3::new(3.0, -0.25, 0.0),
                    }],
                }),
                emission: EmissionState {
                    progress: vec![EmitterProgress { extruded: 0.1 + 0.2, layers: 15 }, EmitterProgress::default()],
                    emitted_total: 450,
                    removed_total: 7,
                    full_warned: true,
                },
            },
        }
    }

    #[test]
    fn round_trip_is_exact_for_every_solver_state() {
        let c = sample();
        assert_eq!(parse_checkpoint(&encode_checkpoint(&c)).unwrap(), c);
        let affine = vec![[Vec3::X, Vec3::new(0.5, -1.0, 2.0), Vec3::splat(f32::MIN_POSITIVE)]; 3];
        for solver in [
            SolverState::Stateless,
            SolverState::Muller2003 { clock: 1.0 / 3.0 },
            SolverState::Grid(GridState { clock: 7.25, affine: Vec::new(), bodies: Vec::new() }),
            SolverState::Grid(GridState { clock: 1e-9, affine: affine.clone(), bodies: Vec::new() }),
            SolverState::Grid(GridState {
                clock: 0.5,
                affine,
                bodies: vec![BodyState {
                    position: Vec3::new(0.1, 0.2, -0.3),
                    orientation: glam::Quat::from_rotation_y(0.4),
                    linear_velocity: Vec3::new(0.0, -0.5, 1e-7),
                    angular_velocity: Vec3::new(3.0, 0.0, -2.0),
                }],
            }),
        ] {
            let c = Checkpoint { world: WorldState { solver, ..sample().world }, ..sample() };
            assert_eq!(parse_checkpoint(&encode_checkpoint(&c)).unwrap(), c);
        }
    }

    #[test]
    fn damage_anywhere_is_detected() {
        let bytes = encode_checkpoint(&sample());
        for i in 0..bytes.len() {
            let mut damaged = bytes.clone();
            damaged[i] ^= 0x10;
            assert!(parse_checkpoint(&damaged).is_err(), "flipped bit in byte {i} not detected");
        }
        for cut in 0..bytes.len() {
            assert!(parse_checkpoint(&bytes[..cut]).is_err(), "truncation at {cut} not detected");
        }
        for version in [1u32, 2, 4] {
            let mut other_version = bytes.clone();
            other_version[8..12].copy_from_slice(&version.to_le_bytes());
            let err = parse_checkpoint(&other_version).unwrap_err();
            assert!(err.contains(&format!("version {version}")) && err.contains("start the run again"), "{err}");
        }
    }

    #[test]
    fn listing_is_newest_first_and_ignores_other_files() {
        let dir = tempfile::tempdir().unwrap();
        for steps in [5, 120, 40] {
            write_checkpoint(&checkpoint_path(dir.path(), steps), &sample()).unwrap();
        }
        std::fs::write(dir.path().join("notes.txt"), "x").unwrap();
        let names: Vec<_> = list_checkpoints(dir.path()).iter().map(|p| p.file_name().unwrap().to_owned()).collect();
        assert_eq!(
            names,
            ["checkpoint-000000000120.mckpt", "checkpoint-000000000040.mckpt", "checkpoint-000000000005.mckpt"]
        );
    }
}
