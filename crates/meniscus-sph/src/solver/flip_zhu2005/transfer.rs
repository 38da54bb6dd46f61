//! Particle ↔ grid transfers with trilinear weights: particle velocities to the faces (FLIP: Zhu & Bridson 2005;
//! APIC: Jiang et al. 2015, eq. 11, with the affine term), the marker fraction at the cell centres, and the grid
//! velocity back to the particles (FLIP/PIC blend, or APIC's velocity and affine matrix).

use super::mac::{CellBuckets, FaceField, MacGrid, cells_around};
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

/// Splats the particles on the grid in one gather per cell: each cell's lower x, y and z faces get
/// Σ w (vₐ + cₐ·(x_f − x_p)) / Σ w in `velocity` and Σ w in `weight` (0 where no particle reaches), and its
/// centre the marker fraction F = Σ w / `per_cell` (the trilinear weights are a partition of unity, so F = ½ on
/// a flat surface of a uniform block and 1 inside it). A cell reads the particles of its 3×3×3 cells in cell
/// order, so the sums do not depend on the thread count. The faces on the grid's upper boundary (in the solid
/// padding) stay zero.
pub(crate) fn particles_to_grid(
    grid: &MacGrid,
    buckets: &CellBuckets,
    markers: Markers,
    per_cell: Real,
    velocity: &mut FaceField,
    weight_sum: &mut FaceField,
    fraction: &mut Vec<Real>,
) {
    fraction.clear();
    fraction.resize(grid.cells(), 0.0);
    let sums: Vec<[Real; 7]> =
        (0..grid.cells()).into_par_iter().map(|c| gather_cell(grid, buckets, markers, c)).collect();
    let inv = 1.0 / per_cell;
    for a in 0..3 {
        let dims = grid.face_dims(a);
        let (vel, wsum) = (&mut velocity.comp[a], &mut weight_sum.comp[a]);
        vel.par_iter_mut().zip(wsum.par_iter_mut()).enumerate().for_each(|(f, (v, w))| {
            let i = [f % dims[0], (f / dims[0]) % dims[1], f / (dims[0] * dims[1])];
            if i[a] == grid.n[a] {
                (*v, *w) = (0.0, 0.0);
                return;
            }
            let s = &sums[grid.cell_index(i)];
            *w = s[1 + 2 * a];
            *v = if *w > 0.0 { s[2 * a] / *w } else { 0.0 };
        });
    }
    fraction.par_iter_mut().zip(sums.par_iter()).for_each(|(f, s)| *f = s[6] * inv);
}

/// For cell `c`: (Σ w v, Σ w) of its lower x, y and z faces, then Σ w at its centre.
#[inline]
fn gather_cell(grid: &MacGrid, buckets: &CellBuckets, m: Markers, c: usize) -> [Real; 7] {
    let cell = grid.cell_at(c);
    let centre = grid.cell_centre(cell);
    let r = cells_around(grid, cell, Vec3::splat(0.5));
    let mut out = [0.0; 7];
    for ck in r[2].0..=r[2].1 {
        for cj in r[1].0..=r[1].1 {
            let row = grid.cell_index([r[0].0, cj, ck]);
            let span = buckets.start[row] as usize..buckets.start[row + r[0].1 - r[0].0 + 1] as usize;
            for p in span {
                let x = m.positions[p];
                let d = (x - centre) * grid.inv_dx;
                if d.abs().max_element() >= 1.5 {
                    continue;
                }
                let tent = |t: Real| (1.0 - t.abs()).max(0.0);
                let t = [tent(d.x), tent(d.y), tent(d.z)];
                // The lower face of axis a is half a cell below the centre along a.
                let lower = [tent(d.x + 0.5), tent(d.y + 0.5), tent(d.z + 0.5)];
                out[6] += t[0] * t[1] * t[2];
                for a in 0..3 {
                    let w = match a {
                        0 => lower[0] * t[1] * t[2],
                        1 => t[0] * lower[1] * t[2],
                        _ => t[0] * t[1] * lower[2],
                    };
                    if w > 0.0 {
                        let mut v = m.velocities[p][a];
                        if !m.affine.is_empty() {
                            let mut xf = centre;
                            xf[a] -= 0.5 * grid.dx;
                            v += m.affine[p][a].dot(xf - x);
                        }
                        out[2 * a] += w * v;
                        out[2 * a + 1] += w;
                    }
                }
            }
        }
    }
    out
}

/// The marker fraction F alone at every cell centre (see [`particles_to_grid`]).
pub(crate) fn marker_fraction(
    grid: &MacGrid,
    buckets: &CellBuckets,
    positions: &[Vec3],
    per_cell: Real,
    out: &mut Vec<Real>,
) {
    out.clear();
    out.resize(grid.cells(), 0.0);
    let inv = 1.0 / per_cell;
    out.par_iter_mut().enumerate().for_each(|(c, fraction)| {
        let cell = grid.cell_at(c);
        let centre = grid.cell_centre(cell);
        let r = cells_around(grid, cell, Vec3::splat(0.5));
        let mut w = 0.0;
        for ck in r[2].0..=r[2].1 {
            for cj in r[1].0..=r[1].1 {
                let row = grid.cell_index([r[0].0, cj, ck]);
                let span = buckets.start[row] as usize..buckets.start[row + r[0].1 - r[0].0 + 1] as usize;
                for &x in &positions[span] {
                    let d = ((x - centre) * grid.inv_dx).abs();
                    if d.max_element() < 1.0 {
                        w += (1.0 - d.x) * (1.0 - d.y) * (1.0 - d.z);
                    }
                }
            }
        }
        *fraction = w * inv;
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
