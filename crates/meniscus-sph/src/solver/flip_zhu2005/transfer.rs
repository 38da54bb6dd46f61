//! Particle ↔ grid transfers with trilinear weights: particle velocities to the faces (FLIP: Zhu & Bridson 2005;
//! APIC: Jiang et al. 2015, eq. 11, with the affine term), the marker fraction at the cell centres, and the grid
//! velocity back to the particles (FLIP/PIC blend, or APIC's velocity and affine matrix).

use super::mac::{CellBuckets, FaceField, MacGrid, cells_around, face_offset};
use crate::{Real, Vec3};
use rayon::prelude::*;

/// Particle data in cell order, read by the gathers.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Markers<'a> {
    pub(crate) positions: &'a [Vec3],
    pub(crate) velocities: &'a [Vec3],
    /// APIC's affine matrix per particle, as its three rows (one per velocity component, 1/s); empty for FLIP.
    pub(crate) affine: &'a [[Vec3; 3]],
}

/// Trilinear weight of a particle at `p` for a sample at `x` (0 beyond one cell on any axis).
#[inline]
fn weight(p: Vec3, x: Vec3, inv_dx: Real) -> Real {
    let d = ((p - x) * inv_dx).abs();
    if d.x >= 1.0 || d.y >= 1.0 || d.z >= 1.0 {
        return 0.0;
    }
    (1.0 - d.x) * (1.0 - d.y) * (1.0 - d.z)
}

/// Splats the particle velocities on the faces: `velocity` gets Σ w (vₐ + cₐ·(x_f − x_p)) / Σ w and `weight`
/// Σ w (0 where no particle reaches). Each face gathers from the particles of its 2×3×3 cells in cell order, so
/// the sums do not depend on the thread count.
pub(crate) fn particles_to_faces(
    grid: &MacGrid,
    buckets: &CellBuckets,
    markers: Markers,
    velocity: &mut FaceField,
    weight_sum: &mut FaceField,
) {
    for a in 0..3 {
        let dims = grid.face_dims(a);
        let slab = dims[0] * dims[1];
        velocity.comp[a].par_chunks_mut(slab).zip(weight_sum.comp[a].par_chunks_mut(slab)).enumerate().for_each(
            |(k, (vel, wsum))| {
                for j in 0..dims[1] {
                    for i in 0..dims[0] {
                        let (v, w) = gather_face(grid, buckets, markers, a, [i, j, k]);
                        vel[i + dims[0] * j] = if w > 0.0 { v / w } else { 0.0 };
                        wsum[i + dims[0] * j] = w;
                    }
                }
            },
        );
    }
}

/// Σ w (vₐ + cₐ·(x_f − x_p)) and Σ w over the particles near face `f` of component `a`.
#[inline]
fn gather_face(grid: &MacGrid, buckets: &CellBuckets, m: Markers, a: usize, f: [usize; 3]) -> (Real, Real) {
    let x = grid.face_position(a, f);
    let r = cells_around(grid, f, face_offset(a));
    let (mut v, mut w) = (0.0, 0.0);
    for ck in r[2].0..=r[2].1 {
        for cj in r[1].0..=r[1].1 {
            let row = grid.cell_index([r[0].0, cj, ck]);
            let span = buckets.start[row] as usize..buckets.start[row + r[0].1 - r[0].0 + 1] as usize;
            for p in span {
                let wp = weight(m.positions[p], x, grid.inv_dx);
                if wp > 0.0 {
                    let mut vp = m.velocities[p][a];
                    if !m.affine.is_empty() {
                        vp += m.affine[p][a].dot(x - m.positions[p]);
                    }
                    v += wp * vp;
                    w += wp;
                }
            }
        }
    }
    (v, w)
}

/// The marker fraction F at every cell centre: Σ w over the particles divided by `per_cell` (the markers a
/// full cell holds). The trilinear weights are a partition of unity, so F = ½ lies on a flat surface of a
/// uniform block and F = 1 inside it.
pub(crate) fn marker_fraction(
    grid: &MacGrid,
    buckets: &CellBuckets,
    positions: &[Vec3],
    per_cell: Real,
    out: &mut Vec<Real>,
) {
    out.clear();
    out.resize(grid.cells(), 0.0);
    let slab = grid.n[0] * grid.n[1];
    let inv = 1.0 / per_cell;
    out.par_chunks_mut(slab).enumerate().for_each(|(k, fraction)| {
        for j in 0..grid.n[1] {
            for i in 0..grid.n[0] {
                let c = [i, j, k];
                let x = grid.cell_centre(c);
                let r = cells_around(grid, c, Vec3::splat(0.5));
                let mut w = 0.0;
                for ck in r[2].0..=r[2].1 {
                    for cj in r[1].0..=r[1].1 {
                        let row = grid.cell_index([r[0].0, cj, ck]);
                        let span = buckets.start[row] as usize..buckets.start[row + r[0].1 - r[0].0 + 1] as usize;
                        w += positions[span].iter().map(|&p| weight(p, x, grid.inv_dx)).sum::<Real>();
                    }
                }
                fraction[i + grid.n[0] * j] = w * inv;
            }
        }
    });
}

/// How the grid velocity goes back to the particles.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Gather<'a> {
    /// vₚ ← ratio (vₚ + Δu(xₚ)) + (1 − ratio) u(xₚ), Δu = u − `before` (Zhu & Bridson 2005).
    Flip { before: &'a FaceField, ratio: Real },
    /// vₚ ← u(xₚ), Cₚ ← Σ u ∇wᵀ (Jiang et al. 2015).
    Apic,
}

/// New particle velocities (and APIC affine rows) from the projected grid velocity `after`.
pub(crate) fn faces_to_particles(
    grid: &MacGrid,
    after: &FaceField,
    gather: Gather,
    positions: &[Vec3],
    velocities: &mut [Vec3],
    affine: &mut [[Vec3; 3]],
) {
    match gather {
        Gather::Flip { before, ratio } => {
            velocities.par_iter_mut().zip(positions.par_iter()).for_each(|(v, &p)| {
                let u = after.sample(grid, p);
                let old = before.sample(grid, p);
                *v = ratio * (*v + u - old) + (1.0 - ratio) * u;
            });
        }
        Gather::Apic => {
            velocities.par_iter_mut().zip(affine.par_iter_mut()).zip(positions.par_iter()).for_each(|((v, c), &p)| {
                for a in 0..3 {
                    let (value, grad) = after.sample_gradient(grid, a, p);
                    v[a] = value;
                    c[a] = grad;
                }
            });
        }
    }
}

/// Second-order Runge–Kutta (midpoint) positions through the grid velocity over `dt` (s).
pub(crate) fn advect(grid: &MacGrid, velocity: &FaceField, dt: Real, positions: &mut [Vec3]) {
    positions.par_iter_mut().for_each(|x| {
        let mid = *x + 0.5 * dt * velocity.sample(grid, *x);
        *x += dt * velocity.sample(grid, mid);
    });
}
