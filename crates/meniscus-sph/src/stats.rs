//! Per-step statistics.

use crate::particles::FluidParticles;
use crate::{Real, WorldConfig};
use rayon::prelude::*;

/// What one step did and where the fluid stands after it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepStats {
    /// Time step used (s).
    pub dt: Real,
    /// Simulated time after the step (s).
    pub time: Real,
    /// Largest particle speed after the step (m/s).
    pub max_speed: Real,
    /// Mean compression `max(ρᵢ − ρ₀, 0) / ρ₀` over all particles, from the step's last density evaluation.
    /// Free-surface particles lack neighbours and read below ρ₀; counting their deficit as error would
    /// hide real compression, so only compression counts (as in the DFSPH literature).
    pub avg_density_error: Real,
    /// Largest compression `max(ρᵢ − ρ₀, 0) / ρ₀`.
    pub max_density_error: Real,
    /// Particles outside the container box after the step (must stay 0; with DFSPH's last-resort guard at the
    /// faces it always does, see `wall_guard_hits`).
    pub particles_outside: usize,
    /// Particles the solver's last-resort guard put back on a container face this step: the boundary did not
    /// stop them before the face (DFSPH; 0 for `muller2003`, whose penalty walls have no guard).
    pub wall_guard_hits: usize,
    /// Pressure-solver iterations this step (0 for explicit solvers).
    pub pressure_iterations: u32,
    /// Divergence-solver iterations this step (0 where the solver has none).
    pub divergence_iterations: u32,
    /// Particles the emitters added at the end of this step.
    pub emitted: usize,
    /// Particles removed at the end of this step (in an outflow box or outside the domain).
    pub removed: usize,
}

/// Particles per chunk of [`ParticleScan::of`] (fixed, so its sums do not depend on the thread count).
const SCAN_CHUNK: usize = 2048;

/// What the world checks after every step, found in one parallel pass over the particles.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ParticleScan {
    /// The first particle with a non-finite position (over all particles), else the first with a non-finite
    /// velocity, and which field.
    pub non_finite: Option<(usize, &'static str)>,
    /// Largest speed (m/s).
    pub max_speed: Real,
    /// Mean of `max(ρ − ρ₀, 0)/ρ₀`, over the particles.
    pub avg_compression: Real,
    /// Its maximum.
    pub max_compression: Real,
    /// Particles outside the container box.
    pub outside: usize,
    /// Σ max(ρ − ρ₀, 0)/ρ₀ of a chunk, before the chunks are combined.
    compression_sum: f64,
}

impl ParticleScan {
    /// Scans `particles` against `config`'s rest density and container, per fixed chunk in parallel into the
    /// reused `chunks`, combined in chunk order (deterministic).
    pub fn of(particles: &FluidParticles, config: &WorldConfig, chunks: &mut Vec<ParticleScan>) -> Self {
        let n = particles.len();
        let (rho0, container) = (config.fluid.rest_density, config.container);
        chunks.resize(n.div_ceil(SCAN_CHUNK), Self::default());
        chunks.par_iter_mut().enumerate().for_each(|(c, out)| {
            let range = c * SCAN_CHUNK..((c + 1) * SCAN_CHUNK).min(n);
            let (x, v, rho) = (
                &particles.positions[range.clone()],
                &particles.velocities[range.clone()],
                &particles.densities[range.clone()],
            );
            let bad_x = x.iter().position(|p| !p.is_finite()).map(|k| (range.start + k, "position"));
            let bad_v = v.iter().position(|u| !u.is_finite()).map(|k| (range.start + k, "velocity"));
            let (sum, max) = rho.iter().fold((0.0f64, 0.0 as Real), |(s, m), &r| {
                let e = ((r - rho0) / rho0).max(0.0);
                (s + e as f64, m.max(e))
            });
            *out = Self {
                non_finite: bad_x.or(bad_v),
                max_speed: v.iter().map(|u| u.length_squared()).fold(0.0, Real::max),
                avg_compression: 0.0,
                max_compression: max,
                outside: x.iter().filter(|p| !container.contains(**p)).count(),
                compression_sum: sum,
            };
        });
        Self::combine(chunks, n)
    }

    /// A scan made elsewhere (e.g. on a GPU): `compression_sum` is Σ max(ρ − ρ₀, 0)/ρ₀ over the `n` particles.
    pub fn from_parts(
        non_finite: Option<(usize, &'static str)>,
        max_speed: Real,
        (compression_sum, max_compression): (f64, Real),
        outside: usize,
        n: usize,
    ) -> Self {
        let avg_compression = if n == 0 { 0.0 } else { (compression_sum / n as f64) as Real };
        Self { non_finite, max_speed, avg_compression, max_compression, outside, compression_sum }
    }

    fn combine(chunks: &[ParticleScan], n: usize) -> Self {
        let bad_x = chunks.iter().filter_map(|c| c.non_finite).find(|&(_, f)| f == "position");
        let bad_v = chunks.iter().filter_map(|c| c.non_finite).find(|&(_, f)| f == "velocity");
        let sum: f64 = chunks.iter().map(|c| c.compression_sum).sum();
        Self {
            non_finite: bad_x.or(bad_v),
            max_speed: chunks.iter().map(|c| c.max_speed).fold(0.0, Real::max).sqrt(),
            avg_compression: if n == 0 { 0.0 } else { (sum / n as f64) as Real },
            max_compression: chunks.iter().map(|c| c.max_compression).fold(0.0, Real::max),
            outside: chunks.iter().map(|c| c.outside).sum(),
            compression_sum: sum,
        }
    }
}
