//! Scenes without a wall box (SPlisHSPlasH's open domains: fluid on a floor box or plate with nothing around it,
//! e.g. the Coiling and Buckling models). SPlisHSPlasH lets the fluid fall off the plate into empty space; in
//! Meniscus the fluid needs a container box, so the import puts a wall-less one around everything and removes the
//! fluid that leaves it through a `[domain]` box just inside it.

use super::fluid::ImportedFluid;
use meniscus_sph::{Aabb, Real, Solid, Vec3};

/// How far the domain reaches beyond the solids and the fluid, in kernel supports (h = 4r): the fluid that
/// runs off a plate leaves the domain once it is this far below it.
const MARGIN_SUPPORTS: Real = 2.0;
/// How far the container reaches beyond the domain, in particle radii: the native scenes' rule, so that a
/// converted scene (which then has no `[container]`) reads back into the same box.
const CONTAINER_MARGIN_RADII: Real = crate::scene::OPEN_DOMAIN_MARGIN_RADII;

/// The open domain of a scene: the `[domain]` box and the (wall-less) container box around it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct OpenDomain {
    pub(super) domain: Aabb,
    pub(super) container: Aabb,
}

/// The open domain around `solids`, the `fluid` and the emitters' face lattice points (m) for particles of radius `r`
/// (m); `None` when there is nothing to bound.
pub(super) fn open_domain(solids: &[Solid], fluid: &ImportedFluid, emitters: &[Vec3], r: Real) -> Option<OpenDomain> {
    let mut points: Vec<Vec3> = solids.iter().flat_map(|s| s.world_mesh(r).vertices).collect();
    points.extend(fluid.blocks.iter().flat_map(|b| [b.min, b.max]));
    points.extend(fluid.meshes.iter().filter_map(|m| m.world_bounds()).flat_map(|b| [b.min, b.max]));
    points.extend(fluid.particles.iter().copied());
    points.extend(emitters.iter().copied());
    let bounds = Aabb::from_points(&points)?;
    let grow = |b: Aabb, d: Real| Aabb::new(b.min - Vec3::splat(d), b.max + Vec3::splat(d));
    let domain = grow(bounds, MARGIN_SUPPORTS * 4.0 * r);
    Some(OpenDomain { domain, container: grow(domain, CONTAINER_MARGIN_RADII * r) })
}
