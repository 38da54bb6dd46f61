//! A run's output folder: one particle file per frame under `<out>/<name>/`, and a `<out>/<name>.pvd`
//! collection listing every frame with its time (rewritten after each frame).

use crate::bgeo::{BgeoCompression, write_particles_bgeo};
use crate::pvd::{PvdCollection, PvdEntry};
use crate::{ply, vtu};
use meniscus_sph::DiffuseParticles;
use meniscus_sph::Frame;
use std::io;
use std::path::{Path, PathBuf};

/// Particle file format of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ParticleFormat {
    /// VTK XML unstructured grid, listed in the `.pvd` series (ParaView).
    #[default]
    Vtu,
    /// Binary PLY point clouds (Blender, MeshLab); the `.pvd` is not written.
    Ply,
    /// Houdini classic binary geometry `.bgeo` (Houdini, partio); the `.pvd` is not written.
    Bgeo,
    /// gzip-compressed `.bgeo.gz`.
    BgeoGz,
}

impl ParticleFormat {
    /// File extension without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Self::Vtu => "vtu",
            Self::Ply => "ply",
            Self::Bgeo => "bgeo",
            Self::BgeoGz => "bgeo.gz",
        }
    }

    /// The format whose [`Self::extension`] is `ext`.
    pub fn from_extension(ext: &str) -> Option<Self> {
        [Self::Vtu, Self::Ply, Self::Bgeo, Self::BgeoGz].into_iter().find(|f| f.extension() == ext)
    }
}

/// Writes the frames of one run.
#[derive(Debug)]
pub struct FrameWriter {
    frames_dir: PathBuf,
    dir_name: String,
    format: ParticleFormat,
    pvd: PvdCollection,
    next_index: usize,
}

impl FrameWriter {
    /// Creates `<out_dir>/<name>/` (and `out_dir`) for a run called `name`.
    pub fn create(out_dir: &Path, name: &str, format: ParticleFormat) -> io::Result<Self> {
        let frames_dir = out_dir.join(name);
        std::fs::create_dir_all(&frames_dir)?;
        Ok(Self {
            frames_dir,
            dir_name: name.to_string(),
            format,
            pvd: PvdCollection::new(out_dir.join(format!("{name}.pvd"))),
            next_index: 0,
        })
    }

    /// Continues a run whose first `frames_written` files and `.pvd` entries `series` already exist (resume
    /// from a checkpoint): the next file is number `frames_written`, and the collection is rewritten at once
    /// without entries for frames written after the checkpoint.
    pub fn resume(
        out_dir: &Path,
        name: &str,
        format: ParticleFormat,
        frames_written: usize,
        series: Vec<PvdEntry>,
    ) -> io::Result<Self> {
        let mut writer = Self::create(out_dir, name, format)?;
        writer.next_index = frames_written;
        for entry in series {
            writer.pvd.push_without_writing(entry);
        }
        if format == ParticleFormat::Vtu {
            writer.pvd.write()?;
        }
        Ok(writer)
    }

    /// The `.pvd` entries written so far.
    pub fn series(&self) -> &[PvdEntry] {
        self.pvd.entries()
    }

    /// Path of the `.pvd` collection.
    pub fn pvd_path(&self) -> &Path {
        self.pvd.path()
    }

    /// Folder holding the per-frame files.
    pub fn frames_dir(&self) -> &Path {
        &self.frames_dir
    }

    /// The particle file format.
    pub fn format(&self) -> ParticleFormat {
        self.format
    }

    /// Frames written so far.
    pub fn frames_written(&self) -> usize {
        self.next_index
    }

    /// Writes `frame` as the next particle file; returns its path.
    pub fn write_particles(&mut self, frame: &Frame) -> io::Result<PathBuf> {
        let file = format!("particles_{:05}.{}", self.next_index, self.format.extension());
        let path = self.frames_dir.join(&file);
        match self.format {
            ParticleFormat::Vtu => {
                vtu::write_particles_vtu(&path, frame)?;
                self.pvd.push(PvdEntry {
                    time: frame.time as f64,
                    part: 0,
                    file: format!("{}/{file}", self.dir_name),
                })?;
            }
            ParticleFormat::Ply => ply::write_particles_ply(&path, frame)?,
            ParticleFormat::Bgeo => write_particles_bgeo(&path, frame, BgeoCompression::None)?,
            ParticleFormat::BgeoGz => write_particles_bgeo(&path, frame, BgeoCompression::Gzip)?,
        }
        self.next_index += 1;
        Ok(path)
    }

    /// Writes the diffuse particles of the frame just written (`diffuse_NNNNN.<ext>`, the same number, in the
    /// run's particle format) with their velocity, remaining lifetime and `type` (0 spray, 1 foam, 2 bubble);
    /// a `.vtu` joins the `.pvd` series as part 3. Returns the path.
    pub fn write_diffuse(&mut self, time: f64, diffuse: &DiffuseParticles) -> io::Result<PathBuf> {
        let index = self.next_index.saturating_sub(1);
        let file = format!("diffuse_{index:05}.{}", self.format.extension());
        let path = self.frames_dir.join(&file);
        match self.format {
            ParticleFormat::Vtu => {
                vtu::write_diffuse_vtu(&path, time as f32, diffuse)?;
                self.pvd.push(PvdEntry { time, part: 3, file: format!("{}/{file}", self.dir_name) })?;
            }
            ParticleFormat::Ply => ply::write_diffuse_ply(&path, time, diffuse)?,
            ParticleFormat::Bgeo => crate::bgeo::write_diffuse_bgeo(&path, diffuse, BgeoCompression::None)?,
            ParticleFormat::BgeoGz => crate::bgeo::write_diffuse_bgeo(&path, diffuse, BgeoCompression::Gzip)?,
        }
        Ok(path)
    }

    /// Adds an extra dataset (e.g. a surface mesh already written into [`Self::frames_dir`]) to the series.
    pub fn add_to_series(&mut self, time: f64, part: u32, file_name: &str) -> io::Result<()> {
        if self.format != ParticleFormat::Vtu {
            return Ok(());
        }
        self.pvd.push(PvdEntry { time, part, file: format!("{}/{file_name}", self.dir_name) })
    }
}
