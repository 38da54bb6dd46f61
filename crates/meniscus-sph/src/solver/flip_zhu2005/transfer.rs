//! Particle ↔ grid transfers with trilinear weights: particle velocities to the faces (FLIP: Zhu & Bridson 2005;
//! APIC: Jiang et al. 2015, eq. 11, with the affine term), the marker fraction at the cell centres, and the grid
//! velocity back to the particles (FLIP/PIC blend, or APIC's velocity and affine matrix).

use super::mac::{CellBuckets, FaceField, MacGrid};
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

/// Quantities splatted per cell: (Σ w v, Σ w) of the lower x, y and z faces, then Σ w at the centre.
const SPLAT: usize = 7;

/// Splats the particles on the grid: each cell's lower x, y and z faces get Σ w (vₐ + cₐ·(x_f − x_p)) / Σ w in
/// `velocity` and Σ w in `weight` (0 where no particle reaches), and its centre the marker fraction
/// F = Σ w / `per_cell` (the trilinear weights are a partition of unity, so F = ½ on a flat surface of a
/// uniform block and 1 inside it). The markers of each z-layer of cells scatter into a private buffer of the
/// three layers they reach, in cell order; the layers' buffers are then summed in a fixed order, so the sums do
/// not depend on the thread count. The faces on the grid's upper boundary (in the solid padding) stay zero.
pub(crate) fn particles_to_grid(
    grid: &MacGrid,
    buckets: &CellBuckets,
    markers: Markers,
    per_cell: Real,
    velocity: &mut FaceField,
    weight_sum: &mut FaceField,
    fraction: &mut Vec<Real>,
) {
    let sums = scatter_layers(grid, buckets, markers, true);
    fraction.clear();
    fraction.resize(grid.cells(), 0.0);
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
            let s = sums.at(grid, i);
            *w = s[1 + 2 * a];
            *v = if *w > 0.0 { s[2 * a] / *w } else { 0.0 };
        });
    }
    fraction.par_iter_mut().enumerate().for_each(|(c, f)| *f = sums.at(grid, grid.cell_at(c))[6] * inv);
}

/// Per z-layer of cells, the sums its markers scattered into the layers below, at and above it.
struct LayerSums {
    /// `layers[k]`: layer k's markers' contributions to layers k − 1, k, k + 1 (`SPLAT` values per cell).
    layers: Vec<Vec<[Real; SPLAT]>>,
}

impl LayerSums {
    /// The total of cell `c`: from layers c_z + 1, c_z, c_z − 1, in that fixed order.
    #[inline]
    fn at(&self, grid: &MacGrid, c: [usize; 3]) -> [Real; SPLAT] {
        let plane = grid.n[0] * grid.n[1];
        let local = c[0] + grid.n[0] * c[1];
        let mut out = [0.0; SPLAT];
        for (source, slot) in [(c[2] + 1, 0usize), (c[2], 1), (c[2].wrapping_sub(1), 2)] {
            if let Some(layer) = self.layers.get(source)
                && !layer.is_empty()
            {
                let v = &layer[slot * plane + local];
                for q in 0..SPLAT {
                    out[q] += v[q];
                }
            }
        }
        out
    }
}

/// The scatter of every layer's markers (with velocities when `velocities`, else the centre weight only).
fn scatter_layers(grid: &MacGrid, buckets: &CellBuckets, m: Markers, velocities: bool) -> LayerSums {
    let plane = grid.n[0] * grid.n[1];
    let layers = (0..grid.n[2])
        .into_par_iter()
        .map(|k| {
            let span = buckets.start[k * plane] as usize..buckets.start[(k + 1) * plane] as usize;
            if span.is_empty() {
                return Vec::new();
            }
            let mut buffer = vec![[0.0; SPLAT]; 3 * plane];
            for p in span {
                scatter_marker(grid, m, p, k, velocities, &mut buffer);
            }
            buffer
        })
        .collect();
    LayerSums { layers }
}

/// Adds marker `p` (in cell layer `k`) to `buffer` (layers k − 1, k, k + 1).
#[inline]
fn scatter_marker(grid: &MacGrid, m: Markers, p: usize, k: usize, velocities: bool, buffer: &mut [[Real; SPLAT]]) {
    let x = m.positions[p];
    let plane = grid.n[0] * grid.n[1];
    let u = (x - grid.origin) * grid.inv_dx;
    // Quantity q samples at offset (½, ½, ½) minus ½ along axis q (faces) or nothing (q = 3, the centre).
    for q in (if velocities { 0 } else { 3 })..4 {
        let mut offset = Vec3::splat(0.5);
        if q < 3 {
            offset[q] = 0.0;
        }
        let t = u - offset;
        let base = crate::floor::floor3(t);
        let f = t - base;
        let b = [base.x as isize, base.y as isize, base.z as isize];
        let value = if q < 3 { m.velocities[p][q] } else { 0.0 };
        for corner in 0..8 {
            let o = [corner & 1, (corner >> 1) & 1, corner >> 2];
            let c = [b[0] + o[0] as isize, b[1] + o[1] as isize, b[2] + o[2] as isize];
            if c[0] < 0 || c[1] < 0 || c[0] >= grid.n[0] as isize || c[1] >= grid.n[1] as isize {
                continue;
            }
            let slot = c[2] - k as isize + 1;
            if !(0..3).contains(&slot) {
                continue;
            }
            let w = (if o[0] == 1 { f.x } else { 1.0 - f.x })
                * (if o[1] == 1 { f.y } else { 1.0 - f.y })
                * (if o[2] == 1 { f.z } else { 1.0 - f.z });
            let cell = &mut buffer[slot as usize * plane + c[0] as usize + grid.n[0] * c[1] as usize];
            if q == 3 {
                cell[6] += w;
                continue;
            }
            let mut v = value;
            if !m.affine.is_empty() {
                let xf = grid.origin + (Vec3::new(c[0] as Real, c[1] as Real, c[2] as Real) + offset) * grid.dx;
                v += m.affine[p][q].dot(xf - x);
            }
            cell[2 * q] += w * v;
            cell[2 * q + 1] += w;
        }
    }
}

/// The marker fraction F alone at every cell centre (see [`particles_to_grid`]).
pub(crate) fn marker_fraction(
    grid: &MacGrid,
    buckets: &CellBuckets,
    positions: &[Vec3],
    per_cell: Real,
    out: &mut Vec<Real>,
) {
    let markers = Markers { positions, velocities: &[], affine: &[] };
    let sums = scatter_layers(grid, buckets, markers, false);
    out.clear();
    out.resize(grid.cells(), 0.0);
    let inv = 1.0 / per_cell;
    out.par_iter_mut().enumerate().for_each(|(c, f)| *f = sums.at(grid, grid.cell_at(c))[6] * inv);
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
                let (u, old) = after.sample_with(before, grid, p);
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
