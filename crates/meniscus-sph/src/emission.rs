//! What the world does at the end of every step when the particle count may change: particles inside an
//! `outflows` box or outside the `domain` box are removed, then the emitters' due layers (see
//! [`crate::emitter`]) are appended.
//!
//! A layer's particle is not created inside a solid (static solids' meshes, the outside of those seen from
//! inside, moving ones at their current pose)
//! or closer than [`CLEARANCE`] spacings to an existing fluid particle (brute force over the fluid near the
//! layer). A layer that would take the fluid beyond `max_particles` is skipped whole and raises
//! [`crate::SimWarning::ParticleLimit`] once a run; emission resumes when outflows have made room. Removal and
//! emission run only in steps that change the count, and then they may allocate (the per-particle arrays
//! grow; the removal compacts them in place).

use crate::boundary::MovingBoundary;
use crate::config::invalid;
use crate::emitter::EmitterProgress;
use crate::particles::FluidParticles;
use crate::state::EmissionState;
use crate::{Aabb, ConfigError, Real, TriangleMesh, Vec3, WorldConfig};
use rayon::prelude::*;

/// A new particle needs at least this many spacings (2r) to every existing fluid particle: one spacing, less
/// 10 % for a layer ahead that gravity or the fluid in front has slowed a little. Measured on a 0.1 m square
/// jet pointing up (r = 0.01 m, 0.3 s): at 2 m/s 690 of the nominal 775 particles are emitted (400 with a
/// clearance of 0.999 spacings), at 1 m/s 183 of 400 (160), at 0.5 m/s 50 of 212 (gravity stops each layer
/// before it is a spacing away: such a jet only emits when the fluid in front falls away). A weightless jet
/// emits its nominal flux (+2 %, the layers at both ends, `tests/emitters.rs`); the built-in `emitter` scene's
/// 1 m/s horizontal jet 97 % of it (1832 of 1890 particles in 2.5 s).
pub(crate) const CLEARANCE: Real = 0.9;

/// The emission and removal bookkeeping of a world.
#[derive(Debug, Default)]
pub(crate) struct Emission {
    state: EmissionState,
    /// World meshes of the static solids with their bounding boxes.
    static_meshes: Vec<SolidMesh>,
    /// Reused buffers: the removal mask, the due layers' offsets, the fluid near a layer, a layer's points.
    keep: Vec<bool>,
    due: Vec<Real>,
    nearby: Vec<Vec3>,
    layer: Vec<Vec3>,
}

/// What the emitters did at the end of one step.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Exchange {
    /// Particles emitted.
    pub(crate) emitted: usize,
    /// A layer was skipped for the particle limit, for the first time this run.
    pub(crate) limit_reached: bool,
}

impl Emission {
    /// The bookkeeping for `config`; fails when an emitter's face reaches into a static solid (the solids' world
    /// meshes for boundary `spacing`, m).
    pub(crate) fn new(config: &WorldConfig, spacing: Real) -> Result<Self, ConfigError> {
        // The static solids' meshes (with their index in `config.solids`), only needed when something is emitted.
        let fixed: Vec<(usize, SolidMesh)> = if config.emitters.is_empty() {
            Vec::new()
        } else {
            let fixed = config.solids.iter().enumerate().filter(|(_, s)| !s.is_moving());
            fixed.map(|(k, s)| (k, SolidMesh::new(s.world_mesh(spacing), s.inside))).collect()
        };
        let (solid_index, static_meshes): (Vec<usize>, Vec<SolidMesh>) = fixed.into_iter().unzip();
        for (i, e) in config.emitters.iter().enumerate() {
            let face = e.face_points(config.particle_radius);
            let hit = face.iter().find_map(|p| inside_any(&static_meshes, *p).map(|k| (*p, k)));
            if let Some((p, k)) = hit {
                let expected = format!(
                    "a face outside every solid; its lattice point {:?} lies inside solids[{}]: move the emitter's \
                     position out of the solid (e.g. onto its surface, facing away from it) or shrink the face",
                    p.to_array(),
                    solid_index[k]
                );
                let position = format!("{:?}", e.position.to_array());
                return Err(invalid(&format!("emitters[{i}].position"), position, &expected));
            }
        }
        let state =
            EmissionState { progress: vec![EmitterProgress::default(); config.emitters.len()], ..Default::default() };
        Ok(Self { state, static_meshes, ..Self::default() })
    }

    /// The state to checkpoint.
    pub(crate) fn state(&self) -> &EmissionState {
        &self.state
    }

    /// Continues from a checkpointed state; its emitter count must be the configuration's.
    pub(crate) fn restore(&mut self, state: EmissionState) -> Result<(), String> {
        if state.progress.len() != self.state.progress.len() {
            return Err(format!(
                "the state has {} emitters, the scene {}",
                state.progress.len(),
                self.state.progress.len()
            ));
        }
        self.state = state;
        Ok(())
    }

    /// Particles emitted since the start of the run.
    pub(crate) fn emitted_total(&self) -> u64 {
        self.state.emitted_total
    }

    /// Particles removed since the start of the run.
    pub(crate) fn removed_total(&self) -> u64 {
        self.state.removed_total
    }

    /// Emits every emitter's layers due over the step `[t0, t1]` (s); `moving` are the moving solids (placed
    /// for the step). The caller extends the solver's per-particle state by the count emitted.
    pub(crate) fn emit_all(
        &mut self,
        particles: &mut FluidParticles,
        config: &WorldConfig,
        step: (f64, f64),
        moving: Option<&MovingBoundary>,
    ) -> Exchange {
        let mut out = Exchange::default();
        for k in 0..config.emitters.len() {
            let (emitted, full) = self.emit(k, particles, config, step, moving);
            out.emitted += emitted;
            if full && !self.state.full_warned {
                self.state.full_warned = true;
                out.limit_reached = true;
            }
        }
        out
    }

    /// The mask of the last removal (true: kept), for the solver's per-particle state.
    pub(crate) fn kept(&self) -> &[bool] {
        &self.keep
    }

    /// Removes what lies in an outflow box or outside the domain; returns how many (the caller compacts the
    /// solver's per-particle state with [`Self::kept`] when any).
    pub(crate) fn remove(&mut self, particles: &mut FluidParticles, config: &WorldConfig) -> usize {
        if config.outflows.is_empty() && config.domain.is_none() {
            return 0;
        }
        let (outflows, domain) = (&config.outflows, config.domain);
        self.keep.resize(particles.len(), true);
        self.keep.par_iter_mut().zip(particles.positions.par_iter()).for_each(|(keep, x)| {
            *keep = !outflows.iter().any(|b| b.contains(*x)) && domain.is_none_or(|d| d.contains(*x));
        });
        if self.keep.iter().all(|&k| k) {
            return 0;
        }
        let removed = particles.retain_mask(&self.keep);
        self.state.removed_total += removed as u64;
        removed
    }

    /// Emits emitter `k`'s layers due over the step; returns the particles emitted and whether a layer was
    /// skipped for the particle limit.
    fn emit(
        &mut self,
        k: usize,
        particles: &mut FluidParticles,
        config: &WorldConfig,
        (t0, t1): (f64, f64),
        moving: Option<&MovingBoundary>,
    ) -> (usize, bool) {
        let emitter = &config.emitters[k];
        let radius = config.particle_radius;
        let spacing = 2.0 * radius;
        self.state.progress[k].advance(emitter, t0, t1, spacing, &mut self.due);
        if self.due.is_empty() {
            return (0, false);
        }
        let d = emitter.unit_direction();
        let face = emitter.face_points(radius);
        let moving_meshes = moving_meshes(moving, t1 as Real);
        let (mut emitted, mut full) = (0, false);
        let due = std::mem::take(&mut self.due);
        for &offset in &due {
            let candidates: Vec<Vec3> = face.iter().map(|&p| p + offset * d).collect();
            self.collect_nearby(particles, &candidates, spacing);
            let clear2 = (CLEARANCE * spacing) * (CLEARANCE * spacing);
            self.layer.clear();
            for &p in &candidates {
                let blocked = inside_any(&self.static_meshes, p).is_some()
                    || inside_any(&moving_meshes, p).is_some()
                    || self.nearby.iter().any(|q| (*q - p).length_squared() < clear2);
                if !blocked {
                    self.layer.push(p);
                }
            }
            if particles.len() + self.layer.len() > config.max_particles {
                full = true;
                continue;
            }
            let v = emitter.speed * d;
            for &p in &self.layer {
                particles.push(p, v, config.fluid.rest_density);
            }
            emitted += self.layer.len();
        }
        self.due = due;
        self.state.emitted_total += emitted as u64;
        (emitted, full)
    }

    /// The existing particles within one spacing of the bounding box of `points`.
    fn collect_nearby(&mut self, particles: &FluidParticles, points: &[Vec3], spacing: Real) {
        self.nearby.clear();
        let Some(region) = Aabb::from_points(points) else { return };
        let region = region.expanded(spacing);
        self.nearby.par_extend(particles.positions.par_iter().copied().filter(|x| region.contains(*x)));
    }
}

/// A solid's world mesh with its bounding box, and which side of it is solid.
#[derive(Debug)]
struct SolidMesh {
    bounds: Aabb,
    mesh: TriangleMesh,
    /// The solid is the outside of the mesh (`Solid::inside`: a container seen from inside).
    inside: bool,
}

impl SolidMesh {
    fn new(mesh: TriangleMesh, inside: bool) -> Self {
        let bounds = Aabb::from_points(&mesh.vertices).unwrap_or(Aabb::new(Vec3::ZERO, Vec3::ZERO));
        Self { bounds, mesh, inside }
    }

    /// True when `p` lies in the solid.
    fn solid_at(&self, p: Vec3) -> bool {
        let in_mesh = self.bounds.contains(p) && self.mesh.contains(p);
        in_mesh != self.inside
    }
}

/// The current world meshes of the moving solids at time `t` (s) (never seen from inside).
fn moving_meshes(moving: Option<&MovingBoundary>, t: Real) -> Vec<SolidMesh> {
    let Some(m) = moving.filter(|m| !m.is_empty()) else { return Vec::new() };
    (0..m.solids.len()).map(|k| SolidMesh::new(m.world_mesh(k, t), false)).collect()
}

/// The index of the first solid (in `meshes`) that `p` lies in.
fn inside_any(meshes: &[SolidMesh], p: Vec3) -> Option<usize> {
    meshes.iter().position(|m| m.solid_at(p))
}
