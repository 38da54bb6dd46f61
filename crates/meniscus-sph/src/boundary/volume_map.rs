//! Volume maps (Bender, Kugelstadt, Weiler & Koschier 2019, "Volume maps: an implicit boundary representation
//! for SPH", MIG; after the density maps of Koschier & Bender 2017): a static solid as its signed distance φ and
//! boundary volume V on a block-sparse grid, interpolated at run time with Catmull-Rom cubics. The density pass
//! takes ρ₀ V(xᵢ) and ρ₀ ∇V(xᵢ) (the gradient of the interpolant, so that the density and the pressure force see
//! the same field) in place of Akinci's sums over boundary particles, and the wall friction ρ₀ F(xᵢ) vᵢ.
//!
//! A map is built once per solid from its closed mesh (exact point–triangle distances in parallel,
//! [`super::mesh_distance`]; the integrals, `quadrature`). A solid with `inside` set is the region outside its
//! mesh: a container seen from within (SPlisHSPlasH's `mapInvert`).

pub(crate) mod distance_field;
pub(crate) mod grid;
pub(crate) mod planar;
pub(crate) mod quadrature;

use super::TriangleMesh;
use super::mesh_distance::{ClosedMesh, MeshError};
use crate::kernels::CubicSpline;
use crate::{Real, Vec3};
use grid::{BLOCK_NODES, FLUID, LinearPhi, Node, SOLID, SparseGrid, catmull_rom};
pub(crate) use planar::PlanarProfiles;
use quadrature::Quadrature;
use rayon::prelude::*;
use std::sync::Arc;

/// Node spacing of a map in kernel supports (h/4 = r), unless a scene asks otherwise: flat faces are exact at
/// any spacing (`tests::flat_faces_read_the_lattice_wall_and_the_integrals_are_exact`); parts need about two
/// nodes across (`tests::a_part_thinner_than_the_grid_is_refused_and_a_finer_grid_takes_it`).
pub const DEFAULT_SPACING_IN_SUPPORTS: Real = 0.25;

/// A static solid's volume map.
#[derive(Debug, Clone)]
pub struct VolumeMap {
    grid: SparseGrid,
    /// Kernel support h (m) the map was integrated for.
    support: Real,
    profiles: Arc<PlanarProfiles>,
}

/// The map's terms at a point, per unit ρ₀.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MapSample {
    /// Boundary volume V (dimensionless): ρ₀ V is the boundary's share of the density.
    pub volume: Real,
    /// ∇V (1/m), pointing into the solid.
    pub gradient: Vec3,
    /// Signed distance from the surface (m), positive in the fluid.
    pub distance: Real,
    /// Unit normal of the surface pointing into the fluid (∇φ).
    pub normal: Vec3,
    /// Boundary neighbours the support holds (a flat wall's count at this distance).
    pub count: Real,
}

/// A map's plain contents, for writing to and reading from a cache file.
#[derive(Debug, Clone, PartialEq)]
pub struct MapData {
    /// Grid origin (m).
    pub origin: Vec3,
    /// Node spacing (m).
    pub spacing: Real,
    /// Blocks per axis.
    pub blocks: [u32; 3],
    /// Per block its slot or `u32::MAX` (fluid) / `u32::MAX − 1` (solid).
    pub table: Vec<u32>,
    /// Per stored node: φ (m), V's excess over a flat wall, the friction coefficients' (1/m⁴).
    pub nodes: Vec<[Real; 4]>,
    /// |φ| reported in constant blocks (m).
    pub far: Real,
    /// Kernel support h (m).
    pub support: Real,
}

/// What a map is made for: the kernel and the fluid lattice (particle radius r, m, and its full-lattice kernel
/// sum, 1/m³), whose flat-wall profiles (`planar`) every map of a world shares.
#[derive(Debug, Clone)]
pub struct MapContext {
    pub(crate) kernel: CubicSpline,
    pub(crate) profiles: Arc<PlanarProfiles>,
}

impl MapContext {
    /// The context for `kernel` and fluid particles of radius `radius` (m) whose full lattice sums the kernel
    /// to `lattice_sum` (1/m³).
    pub fn new(kernel: CubicSpline, radius: Real, lattice_sum: Real) -> Self {
        Self { kernel, profiles: Arc::new(PlanarProfiles::new(&kernel, radius, lattice_sum)) }
    }
}

impl VolumeMap {
    /// Builds the map of the solid bounded by `mesh` (or, with `inside`, of everything outside it), nodes
    /// `spacing` (m) apart.
    pub fn build(mesh: &TriangleMesh, inside: bool, context: &MapContext, spacing: Real) -> Result<Self, MeshError> {
        let closed = ClosedMesh::new(mesh)?;
        let h = context.kernel.support();
        // φ must be exact wherever a cubic stencil of a point within h of the surface reaches.
        let band = h + 2.0 * spacing;
        let (lo, hi) = closed
            .triangles
            .iter()
            .flatten()
            .fold((Vec3::splat(Real::MAX), Vec3::splat(Real::MIN)), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        let margin = Vec3::splat(band + 3.0 * spacing);
        let mut grid = SparseGrid::covering(lo - margin, hi + margin, spacing, band);
        distance_field::fill_signed_distance(&mut grid, &closed, band);
        check_resolved(&grid, closed.volume)?;
        if inside {
            invert(&mut grid);
        }
        integrate(&mut grid, &Quadrature::new(context.kernel));
        Ok(Self { grid, support: h, profiles: context.profiles.clone() })
    }

    /// The map's terms at `p` (m); `None` nowhere near the solid.
    #[inline]
    pub fn sample(&self, p: Vec3) -> Option<MapSample> {
        let g = &self.grid;
        let u = (p - g.origin) * g.inv_spacing;
        let base = u.floor();
        let lo = (base - Vec3::ONE).as_ivec3().to_array().map(|c| c as isize);
        match g.constant_over(lo) {
            Some(FLUID) => return None,
            Some(_) => {
                let wall = self.profiles.lattice(-self.support);
                return Some(MapSample {
                    volume: wall.volume,
                    distance: -g.far,
                    count: wall.count,
                    ..MapSample::default()
                });
            }
            None => {}
        }
        let t = u - base;
        let (wx, dx) = catmull_rom(t.x);
        let (wy, dy) = catmull_rom(t.y);
        let (wz, dz) = catmull_rom(t.z);
        // Cubic interpolation of φ and of V's excess, with their gradients.
        let (mut phi, mut excess) = (0.0, 0.0);
        let (mut phi_grad, mut excess_grad) = (Vec3::ZERO, Vec3::ZERO);
        for k in 0..4 {
            for j in 0..4 {
                let (mut row, mut row_dx) = ([0.0; 2], [0.0; 2]);
                for i in 0..4 {
                    let n = g.node([lo[0] + i as isize, lo[1] + j as isize, lo[2] + k as isize]);
                    row[0] += wx[i] * n.phi;
                    row[1] += wx[i] * n.excess;
                    row_dx[0] += dx[i] * n.phi;
                    row_dx[1] += dx[i] * n.excess;
                }
                let (w, wdy, wdz) = (wy[j] * wz[k], dy[j] * wz[k], wy[j] * dz[k]);
                phi += w * row[0];
                excess += w * row[1];
                phi_grad += Vec3::new(w * row_dx[0], wdy * row[0], wdz * row[0]);
                excess_grad += Vec3::new(w * row_dx[1], wdy * row[1], wdz * row[1]);
            }
        }
        if phi >= self.support && excess == 0.0 {
            return None;
        }
        let (phi_grad, excess_grad) = (phi_grad * g.inv_spacing, excess_grad * g.inv_spacing);
        let wall = self.profiles.lattice(phi);
        Some(MapSample {
            volume: (wall.volume + excess).max(0.0),
            gradient: wall.slope * phi_grad + excess_grad,
            distance: phi,
            normal: phi_grad.normalize_or_zero(),
            count: wall.count,
        })
    }

    /// The friction integral F v (1/m⁴ · m/s, per unit ρ₀: multiply by ρ₀ for the particles' friction sum) for a
    /// fluid particle at `p` (m) moving at `v` (m/s) relative to the wall, `at` being [`Self::sample`] there: a
    /// flat wall's coefficients at its distance plus the node excess (trilinear), about its normal.
    #[inline]
    pub(crate) fn friction(&self, p: Vec3, v: Vec3, at: &MapSample) -> Vec3 {
        let g = &self.grid;
        let u = (p - g.origin) * g.inv_spacing;
        let base = u.floor();
        let t = u - base;
        let b = base.as_ivec3().to_array().map(|c| c as isize);
        let mut c = self.profiles.lattice(at.distance).friction;
        for corner in 0..8isize {
            let d = [corner & 1, (corner >> 1) & 1, corner >> 2];
            let w: Real = (0..3).map(|a| if d[a] == 0 { 1.0 - t[a] } else { t[a] }).product();
            let n = g.node([b[0] + d[0], b[1] + d[1], b[2] + d[2]]);
            c[0] += w * n.friction[0];
            c[1] += w * n.friction[1];
        }
        let vn = v.dot(at.normal) * at.normal;
        c[0] * vn + c[1] * (v - vn)
    }

    /// Signed distance (m) from the surface at `p`, positive in the fluid (trilinear; clamped far from it).
    pub fn distance(&self, p: Vec3) -> Real {
        self.grid.phi_linear(p)
    }

    /// Kernel support (m) the map was made for.
    pub fn support(&self) -> Real {
        self.support
    }

    /// Bytes the map holds.
    pub fn bytes(&self) -> usize {
        self.grid.bytes()
    }

    /// The map's contents, for a cache file.
    pub fn to_data(&self) -> MapData {
        let g = &self.grid;
        MapData {
            origin: g.origin,
            spacing: g.spacing,
            blocks: g.blocks.map(|b| b as u32),
            table: g.table.clone(),
            nodes: g.values.iter().map(|n| [n.phi, n.excess, n.friction[0], n.friction[1]]).collect(),
            far: g.far,
            support: self.support,
        }
    }

    /// A map from cached contents made for `context`; `None` if they are inconsistent (a table slot beyond the
    /// nodes, sizes that do not match, another kernel support).
    pub fn from_data(d: MapData, context: &MapContext) -> Option<Self> {
        let blocks = d.blocks.map(|b| b as usize);
        let slots = d.nodes.len() / BLOCK_NODES;
        let consistent = d.table.len() == blocks.iter().product::<usize>()
            && d.nodes.len().is_multiple_of(BLOCK_NODES)
            && d.table.iter().all(|&s| s == FLUID || s == SOLID || (s as usize) < slots)
            && d.spacing > 0.0
            && d.support == context.kernel.support();
        consistent.then(|| {
            let values = d.nodes.iter().map(|n| Node { phi: n[0], excess: n[1], friction: [n[2], n[3]] }).collect();
            let grid = SparseGrid {
                origin: d.origin,
                spacing: d.spacing,
                inv_spacing: 1.0 / d.spacing,
                nodes: blocks.map(|b| b * grid::BLOCK),
                blocks,
                table: d.table,
                values,
                far: d.far,
            };
            Self { grid, support: d.support, profiles: context.profiles.clone() }
        })
    }
}

/// The solid's volume as the nodes see it (a cell per node inside) must be at least half the mesh's: else a part
/// is too thin for the grid and the interpolated φ would not go negative there.
fn check_resolved(grid: &SparseGrid, mesh_volume: Real) -> Result<(), MeshError> {
    let cell = grid.spacing.powi(3) as f64;
    let stored = grid.values.iter().filter(|n| n.phi < 0.0).count() as f64;
    let solid_blocks = grid.table.iter().filter(|&&s| s == SOLID).count() as f64 * BLOCK_NODES as f64;
    let share = (stored + solid_blocks) * cell / mesh_volume.max(Real::MIN_POSITIVE) as f64;
    if share < 0.5 {
        return Err(MeshError::TooThin { spacing: grid.spacing, share: (100.0 * share) as Real });
    }
    Ok(())
}

/// The solid becomes the other side: φ changes sign, fluid and solid blocks swap.
fn invert(grid: &mut SparseGrid) {
    grid.values.iter_mut().for_each(|n| n.phi = -n.phi);
    for s in &mut grid.table {
        *s = match *s {
            FLUID => SOLID,
            SOLID => FLUID,
            other => other,
        };
    }
}

/// Each stored node's excess over the flat wall behind its tangent plane (`quadrature`): of V and of the friction
/// coefficients (the friction tensor's normal–normal component and the mean of its two tangential ones, the
/// normal being ∇φ at the node). Zero where the support does not reach the surface.
fn integrate(grid: &mut SparseGrid, quadrature: &Quadrature) {
    let h = quadrature.support();
    let g = &*grid;
    let slots: Vec<(usize, u32)> =
        g.table.iter().enumerate().filter(|(_, s)| **s != FLUID && **s != SOLID).map(|(b, s)| (b, *s)).collect();
    let results: Vec<(u32, Vec<Node>)> = slots
        .par_iter()
        .map(|&(block, slot)| {
            let b = g.block_at(block);
            // Every ray of the block's nodes stays within the support: copy φ there once (bit-identical samples).
            let margin = (h / g.spacing).ceil() as isize + 2;
            let lo = b.map(|c| (c * grid::BLOCK) as isize - margin);
            let window = g.window(lo, [grid::BLOCK + 2 * margin as usize; 3]);
            let nodes = (0..BLOCK_NODES)
                .map(|k| {
                    let l = [k % grid::BLOCK, (k / grid::BLOCK) % grid::BLOCK, k / (grid::BLOCK * grid::BLOCK)];
                    let n = [0, 1, 2].map(|a| b[a] * grid::BLOCK + l[a]);
                    let mut node = g.values[slot as usize * BLOCK_NODES + k];
                    node_integrals(g, &window, quadrature, n, &mut node, h);
                    node
                })
                .collect();
            (slot, nodes)
        })
        .collect();
    for (slot, nodes) in results {
        grid.values[slot as usize * BLOCK_NODES..(slot as usize + 1) * BLOCK_NODES].copy_from_slice(&nodes);
    }
}

fn node_integrals(g: &SparseGrid, phi: &impl LinearPhi, q: &Quadrature, n: [usize; 3], node: &mut Node, h: Real) {
    // Beyond the support, or marked flat by the distance pass (one plane within the band): no excess.
    if node.phi.abs() >= h || node.excess.is_nan() {
        (node.excess, node.friction) = (0.0, [0.0; 2]);
        return;
    }
    let ni = n.map(|c| c as isize);
    let diff = |a: usize| {
        let (mut lo, mut hi) = (ni, ni);
        lo[a] -= 1;
        hi[a] += 1;
        g.node(hi).phi - g.node(lo).phi
    };
    let normal = Vec3::new(diff(0), diff(1), diff(2)).normalize_or_zero();
    if normal == Vec3::ZERO || q.is_flat(phi, g.position(n), node.phi, normal) {
        (node.excess, node.friction) = (0.0, [0.0; 2]);
        return;
    }
    let integrals = q.integrate(phi, g.position(n), node.phi, normal);
    node.excess = integrals.volume - integrals.flat_volume;
    let excess: [Real; 6] = std::array::from_fn(|k| integrals.friction[k] - integrals.flat_friction[k]);
    node.friction = normal_and_tangential(&excess, normal);
}

/// The normal–normal component of the symmetric tensor `t` (xx, yy, zz, xy, xz, yz) about `normal` and the mean of
/// its two tangential ones (the trace's third each without a normal).
fn normal_and_tangential(t: &[Real; 6], normal: Vec3) -> [Real; 2] {
    let trace = t[0] + t[1] + t[2];
    if normal == Vec3::ZERO {
        return [trace / 3.0; 2];
    }
    let n = normal;
    let nn = n.x * n.x * t[0]
        + n.y * n.y * t[1]
        + n.z * n.z * t[2]
        + 2.0 * (n.x * n.y * t[3] + n.x * n.z * t[4] + n.y * n.z * t[5]);
    [nn, 0.5 * (trace - nn)]
}

#[cfg(test)]
mod tests;
