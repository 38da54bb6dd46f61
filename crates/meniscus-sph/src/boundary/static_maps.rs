//! The static boundary as volume maps ([`super::volume_map`]): one map per static solid and, when the container
//! box has walls, one of the box seen from inside. Each fluid particle takes ρ₀ V and ρ₀ ∇V of every map whose
//! support it is in (where two maps overlap their volumes add, as two solids' boundary particles would).

use super::mesh_distance::MeshError;
use super::primitives::box_mesh;
use super::volume_map::{MapContext, MapSample, VolumeMap};
use super::wall_tables::WallSums;
use super::{Solid, TriangleMesh};
use crate::kernels::CubicSpline;
use crate::particles::FluidParticles;
use crate::{Aabb, ConfigError, Real, Vec3};
use rayon::prelude::*;

/// Marks the container's map in [`StaticMaps::solid_of`].
pub(crate) const CONTAINER: u32 = u32::MAX;

/// The maps with the rest density they serve.
#[derive(Debug, Clone, Default)]
pub struct StaticMaps {
    maps: Vec<VolumeMap>,
    /// Per map: the index of its solid in the `solids` it was built from, or [`CONTAINER`].
    solid_of: Vec<u32>,
    rho0: Real,
}

/// One map to build: the mesh, its side and what it stands for.
#[derive(Debug, Clone)]
pub struct MapRequest {
    /// World-space closed mesh (m).
    pub mesh: TriangleMesh,
    /// The solid is outside the mesh.
    pub inside: bool,
    /// Index into the `solids` given, or `None` for the container box.
    pub solid: Option<usize>,
}

impl StaticMaps {
    /// What to build for the container box `container` (when `walls`) and the static `solids` (indices into
    /// `solids`), primitives tessellated for particles `radius` (m) apart.
    pub fn requests(container: Option<&Aabb>, solids: &[Solid], radius: Real) -> Vec<MapRequest> {
        let mut out: Vec<MapRequest> = container
            .map(|c| MapRequest {
                mesh: box_mesh(0.5 * c.size()).mapped(|p| p + c.center()),
                inside: true,
                solid: None,
            })
            .into_iter()
            .collect();
        for (k, s) in solids.iter().enumerate().filter(|(_, s)| !s.is_moving()) {
            out.push(MapRequest { mesh: s.world_mesh(2.0 * radius), inside: s.inside, solid: Some(k) });
        }
        out
    }

    /// Builds every requested map (in parallel inside each) with nodes `spacing` (m) apart, or names the solid
    /// whose mesh cannot be mapped.
    pub fn build(requests: &[MapRequest], context: &MapContext, spacing: Real) -> Result<Vec<VolumeMap>, ConfigError> {
        requests
            .iter()
            .map(|r| VolumeMap::build(&r.mesh, r.inside, context, spacing).map_err(|e| mesh_error(r, e)))
            .collect()
    }

    /// The maps of `requests`, built already (for example read from a cache), for rest density `rho0` (kg/m³).
    pub fn new(requests: &[MapRequest], maps: Vec<VolumeMap>, rho0: Real) -> Self {
        let solid_of = requests.iter().map(|r| r.solid.map_or(CONTAINER, |k| k as u32)).collect();
        Self { maps, solid_of, rho0 }
    }

    /// True when there is no map.
    pub fn is_empty(&self) -> bool {
        self.maps.is_empty()
    }

    /// The maps.
    pub fn maps(&self) -> &[VolumeMap] {
        &self.maps
    }

    /// Adds the maps' ρ₀ V, ρ₀ ∇V and neighbour counts at `p` (m) to `sums`.
    #[inline]
    pub(crate) fn add_density_sums(&self, p: Vec3, sums: &mut WallSums) {
        for map in &self.maps {
            if let Some(s) = map.sample(p) {
                sums.density += self.rho0 * s.volume;
                sums.grad += self.rho0 * s.gradient;
                sums.count += s.count.round() as u32;
            }
        }
    }

    /// The maps' friction sum ρ₀ F(p) v (kg/(s m⁴), the counterpart of the particles' Σᵦ ψᵦ βᵢᵦ (v·xᵢᵦ)/(|xᵢᵦ|² +
    /// ε h²) ∇Wᵢᵦ) for a fluid particle at `p` (m) moving at `v` (m/s).
    #[inline]
    pub(crate) fn friction_sum(&self, p: Vec3, v: Vec3) -> Vec3 {
        let mut sum = Vec3::ZERO;
        for map in &self.maps {
            if let Some(s) = map.sample(p) {
                sum += self.rho0 * map.friction(p, v, &s);
            }
        }
        sum
    }

    /// Calls `f(solid, sample, map)` for every solid's map (not the container's) near `p` (m), with the rest
    /// density ρ₀ (kg/m³) to scale the sample's terms by.
    #[inline]
    pub(crate) fn for_each_solid_map(&self, p: Vec3, mut f: impl FnMut(usize, &MapSample, &VolumeMap, Real)) {
        for (map, &solid) in self.maps.iter().zip(&self.solid_of) {
            if solid == CONTAINER {
                continue;
            }
            if let Some(s) = map.sample(p) {
                f(solid as usize, &s, map, self.rho0);
            }
        }
    }

    /// Calls `f(sample)` for every map (the container's included) near `p` (m).
    #[inline]
    pub(crate) fn for_each_sample(&self, p: Vec3, mut f: impl FnMut(&MapSample)) {
        for map in &self.maps {
            if let Some(s) = map.sample(p) {
                f(&s);
            }
        }
    }

    /// The volume maps' last-resort guard, after advection: a fluid particle inside a map's solid (φ < 0; a thin
    /// sheet sliding fast has too little density for the pressure to hold it) is put back on the surface along
    /// the normal and loses its velocity into the wall. Returns how many were put back.
    pub(crate) fn guard(&self, particles: &mut FluidParticles) -> usize {
        if self.maps.is_empty() {
            return 0;
        }
        particles
            .positions
            .par_iter_mut()
            .zip(particles.velocities.par_iter_mut())
            .map(|(x, v)| {
                let mut guarded = 0;
                for map in &self.maps {
                    let Some(s) = map.sample(*x).filter(|s| s.distance < 0.0 && s.normal != Vec3::ZERO) else {
                        continue;
                    };
                    *x -= s.distance * s.normal;
                    *v -= v.dot(s.normal).min(0.0) * s.normal;
                    guarded = 1;
                }
                guarded
            })
            .sum()
    }

    /// The smallest signed distance (m) from any map's surface at `p`, positive in the fluid (`Real::MAX` with
    /// no map).
    pub fn distance(&self, p: Vec3) -> Real {
        self.maps.iter().map(|m| m.distance(p)).fold(Real::MAX, Real::min)
    }

    /// Bytes the maps hold.
    pub fn bytes(&self) -> usize {
        self.maps.iter().map(VolumeMap::bytes).sum()
    }
}

/// The kernel context the maps of a world share: the DFSPH kernel and the fluid lattice of radius `radius`.
pub fn map_context(radius: Real) -> MapContext {
    let kernel = CubicSpline::new(4.0 * radius);
    let sum = crate::solver::muller2003::lattice_sum(radius, kernel.support(), |r2| kernel.w(r2.sqrt()));
    MapContext::new(kernel, radius, sum)
}

fn mesh_error(r: &MapRequest, e: MeshError) -> ConfigError {
    let key = r.solid.map_or("container".to_string(), |k| format!("solids[{k}].mesh"));
    ConfigError::InvalidValue {
        key,
        value: "a mesh that cannot be a volume-map boundary".into(),
        expected: e.to_string(),
    }
}
