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

/// Splats the particles on the grid: each cell's lower x, y and z faces get Σ w (vₐ + cₐ·(x_f − x_p)) / Σ w in
/// `velocity` and Σ w in `weight` (0 where no particle reaches), and its centre the marker fraction
/// F = Σ w / `per_cell` (the trilinear weights are a partition of unity, so F = ½ on a flat surface of a
/// uniform block and 1 inside it, also beside a wall: see [`scatter_centre`]; `closed_sides` marks each cell's
/// closed neighbours, `GridSolids::closed_sides`). The sums go straight into the fields (see [`scatter`]); the faces on
/// the grid's upper boundary (in the solid padding) stay zero.
pub(crate) fn particles_to_grid(
    grid: &MacGrid,
    buckets: &CellBuckets,
    markers: Markers,
    (per_cell, closed_sides): (Real, &[u8]),
    velocity: &mut FaceField,
    weight_sum: &mut FaceField,
    fraction: &mut Vec<Real>,
) {
    velocity.reset(grid);
    weight_sum.reset(grid);
    fraction.clear();
    fraction.resize(grid.cells(), 0.0);
    {
        let [vx, vy, vz] = &mut velocity.comp;
        let [wx, wy, wz] = &mut weight_sum.comp;
        let mut targets = [
            Target::faces(grid, 0, vx),
            Target::faces(grid, 0, wx),
            Target::faces(grid, 1, vy),
            Target::faces(grid, 1, wy),
            Target::faces(grid, 2, vz),
            Target::faces(grid, 2, wz),
            Target::cells(grid, fraction),
        ];
        scatter(grid, buckets, markers, closed_sides, &mut targets);
    }
    for a in 0..3 {
        let (vel, wsum) = (&mut velocity.comp[a], &weight_sum.comp[a]);
        vel.par_iter_mut().zip(wsum.par_iter()).for_each(|(v, &w)| *v = if w > 0.0 { *v / w } else { 0.0 });
    }
    let inv = 1.0 / per_cell;
    fraction.par_iter_mut().for_each(|f| *f *= inv);
}

/// The marker fraction F alone at every cell centre (see [`particles_to_grid`]).
pub(crate) fn marker_fraction(
    grid: &MacGrid,
    buckets: &CellBuckets,
    positions: &[Vec3],
    (per_cell, closed_sides): (Real, &[u8]),
    out: &mut Vec<Real>,
) {
    out.clear();
    out.resize(grid.cells(), 0.0);
    let markers = Markers { positions, velocities: &[], affine: &[] };
    scatter(grid, buckets, markers, closed_sides, &mut [Target::cells(grid, out)]);
    let inv = 1.0 / per_cell;
    out.par_iter_mut().for_each(|f| *f *= inv);
}

/// One field the markers splat into: samples x fastest, `row` per x-row and `slab` per z-layer.
struct Target<'a> {
    data: &'a mut [Real],
    row: usize,
    slab: usize,
}

impl<'a> Target<'a> {
    fn faces(grid: &MacGrid, a: usize, data: &'a mut [Real]) -> Self {
        let d = grid.face_dims(a);
        Self { data, row: d[0], slab: d[0] * d[1] }
    }

    fn cells(grid: &MacGrid, data: &'a mut [Real]) -> Self {
        Self { data, row: grid.n[0], slab: grid.n[0] * grid.n[1] }
    }
}

/// The slabs k − 1, k, k + 1 (of `layers`) of one target, for the layers k ≡ `phase` (mod 3), in order.
type LayerSlabs<'a> = [Option<&'a mut [Real]>; 3];

/// Adds every marker's trilinear weights (and weighted velocities) to `targets`: the six face sums
/// (Σ w v, Σ w per component) and the centre weight, or the centre weight alone when `targets` has one entry.
/// A marker in cell layer k reaches layers k − 1 … k + 1 only, so the layers three apart write disjoint slabs
/// and run in parallel, in three phases one after the other: every sample's sum then has one fixed order (phase,
/// layer, markers in cell order), so the sums do not depend on the thread count, and nothing is allocated but
/// the slab views.
fn scatter(grid: &MacGrid, buckets: &CellBuckets, m: Markers, closed_sides: &[u8], targets: &mut [Target]) {
    debug_assert!(targets.len() == 1 || targets.len() == 7, "the centre alone, or six face sums and the centre");
    let (layers, plane) = (grid.n[2], grid.n[0] * grid.n[1]);
    let rows: Vec<usize> = targets.iter().map(|t| t.row).collect();
    for phase in 0..3.min(layers) {
        let mut views: Vec<_> =
            targets.iter_mut().map(|t| phase_slabs(t.data, t.slab, layers, phase).into_iter()).collect();
        let tasks: Vec<(usize, Vec<LayerSlabs>)> = (phase..layers)
            .step_by(3)
            .map(|k| (k, views.iter_mut().map(|v| v.next().unwrap_or([None, None, None])).collect()))
            .collect();
        tasks.into_par_iter().for_each(|(k, mut slabs)| {
            let span = buckets.start[k * plane] as usize..buckets.start[(k + 1) * plane] as usize;
            for p in span {
                let centre = slabs.len() - 1;
                scatter_centre(grid, m.positions[p], k, closed_sides, rows[centre], &mut slabs[centre]);
                if centre > 0 {
                    scatter_faces(grid, m, p, k, &rows, &mut slabs);
                }
            }
        });
    }
}

/// The slabs of `data` (`slab` values each, the first `layers` of them) that the layers k = `phase`,
/// `phase` + 3, … reach, as [k − 1, k, k + 1] (`None` beyond the grid).
fn phase_slabs(data: &mut [Real], slab: usize, layers: usize, phase: usize) -> Vec<LayerSlabs<'_>> {
    // padded[i] is slab i − 1, so layer k's slabs are padded[k .. k + 3].
    let padded = std::iter::once(None).chain(data.chunks_mut(slab).take(layers).map(Some));
    let mut it = padded.skip(phase);
    let count = (layers - phase).div_ceil(3);
    (0..count).map(|_| [it.next().flatten(), it.next().flatten(), it.next().flatten()]).collect()
}

/// Adds marker `p` (in cell layer `k`) to the six face sums of its layer (Σ w v and Σ w per component).
#[inline]
fn scatter_faces(grid: &MacGrid, m: Markers, p: usize, k: usize, rows: &[usize], slabs: &mut [LayerSlabs]) {
    let x = m.positions[p];
    let u = (x - grid.origin) * grid.inv_dx;
    let n = [grid.n[0] as isize, grid.n[1] as isize];
    // Component q samples at offset (½, ½, ½) minus ½ along axis q.
    for q in 0..3 {
        let mut offset = Vec3::splat(0.5);
        offset[q] = 0.0;
        let t = u - offset;
        let base = crate::floor::floor3(t);
        let f = t - base;
        let b = [base.x as isize, base.y as isize, base.z as isize];
        let weights = [[1.0 - f.x, f.x], [1.0 - f.y, f.y], [1.0 - f.z, f.z]];
        let value = m.velocities[p][q];
        for oz in 0..2 {
            let slot = b[2] + oz as isize - k as isize + 1;
            if !(0..3).contains(&slot) {
                continue;
            }
            let slot = slot as usize;
            for oy in 0..2 {
                let c1 = b[1] + oy as isize;
                if c1 < 0 || c1 >= n[1] {
                    continue;
                }
                let wyz = weights[1][oy] * weights[2][oz];
                for (ox, wx) in weights[0].iter().enumerate() {
                    let c0 = b[0] + ox as isize;
                    if c0 < 0 || c0 >= n[0] {
                        continue;
                    }
                    let w = wx * wyz;
                    let (c0, c1) = (c0 as usize, c1 as usize);
                    let mut v = value;
                    if !m.affine.is_empty() {
                        let c = Vec3::new(c0 as Real, c1 as Real, (b[2] + oz as isize) as Real);
                        v += m.affine[p][q].dot(grid.origin + (c + offset) * grid.dx - x);
                    }
                    let i = c0 + rows[2 * q] * c1;
                    if let Some(s) = &mut slabs[2 * q][slot] {
                        s[i] += w * v;
                    }
                    if let Some(s) = &mut slabs[2 * q + 1][slot] {
                        s[i] += w;
                    }
                }
            }
        }
    }
}

/// Adds the trilinear weights of a marker at `x` (in cell layer `k`) to the cell centres around it. Along an
/// axis where the marker's own cell borders a closed cell (`closed_sides`: a wall on that face), the weights for
/// the layer beyond the wall fold back into the marker's own layer: what its mirror image across the wall
/// would add there. A cell beside a wall filled with markers then reads F = 1 as an interior cell does,
/// instead of about 7/8 per wall, so the surface does not dip at the walls and the density correction sees
/// the markers that crowd against them.
#[inline]
fn scatter_centre(grid: &MacGrid, x: Vec3, k: usize, closed_sides: &[u8], row: usize, slabs: &mut LayerSlabs) {
    let u = (x - grid.origin) * grid.inv_dx;
    let own = grid.cell_of(x);
    debug_assert_eq!(own[2], k, "the marker's bucket is its cell's layer");
    let t = u - Vec3::splat(0.5);
    let base = crate::floor::floor3(t);
    let f = t - base;
    let b = [base.x as isize, base.y as isize, base.z as isize];
    let weights = [[1.0 - f.x, f.x], [1.0 - f.y, f.y], [1.0 - f.z, f.z]];
    // Per axis, the stencil's layer index each of its two layers lands on (folded beyond a wall).
    let sides = closed_sides[grid.cell_index(own)];
    let layer = [0, 1, 2].map(|a| {
        let (lo, own_a) = (b[a], own[a] as isize);
        let (other, bit) = if lo == own_a { (lo + 1, 2 * a + 1) } else { (lo, 2 * a) };
        let closed = (sides >> bit) & 1 == 1;
        [lo, lo + 1].map(|l| if closed && l == other { own_a } else { l })
    });
    let n = [grid.n[0] as isize, grid.n[1] as isize];
    for oz in 0..2 {
        let slot = layer[2][oz] - k as isize + 1;
        if !(0..3).contains(&slot) {
            continue;
        }
        let Some(s) = &mut slabs[slot as usize] else { continue };
        for oy in 0..2 {
            let c1 = layer[1][oy];
            if c1 < 0 || c1 >= n[1] {
                continue;
            }
            let wyz = weights[1][oy] * weights[2][oz];
            for ox in 0..2 {
                let c0 = layer[0][ox];
                if c0 < 0 || c0 >= n[0] {
                    continue;
                }
                s[c0 as usize + row * c1 as usize] += weights[0][ox] * wyz;
            }
        }
    }
}

/// How the grid velocity goes back to the particles.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Gather<'a> {
    /// vₚ ← ratio (vₚ + Δu(xₚ)) + (1 − ratio) u(xₚ), Δu = u − `before` (Zhu & Bridson 2005).
    Flip { before: &'a FaceField, ratio: Real },
    /// vₚ ← u(xₚ), Cₚ ← Σ u ∇wᵀ (Jiang et al. 2015).
    Apic,
}

/// New particle velocities (and APIC affine rows) from the projected grid velocity `after`, and the particles
/// moved over `dt` (s) by second-order Runge–Kutta (midpoint) in it. The first stage's velocity is the gather's
/// u(xₚ), so each particle samples the grid twice, not three times.
pub(crate) fn gather_and_advect(
    grid: &MacGrid,
    after: &FaceField,
    gather: Gather,
    dt: Real,
    positions: &mut [Vec3],
    velocities: &mut [Vec3],
    affine: &mut [[Vec3; 3]],
) {
    let advect = |x: &mut Vec3, u: Vec3| {
        let mid = *x + 0.5 * dt * u;
        *x += dt * after.sample(grid, mid);
    };
    match gather {
        Gather::Flip { before, ratio } => {
            velocities.par_iter_mut().zip(positions.par_iter_mut()).for_each(|(v, x)| {
                let (u, old) = after.sample_with(before, grid, *x);
                *v = ratio * (*v + u - old) + (1.0 - ratio) * u;
                advect(x, u);
            });
        }
        Gather::Apic => {
            let markers = velocities.par_iter_mut().zip(affine.par_iter_mut()).zip(positions.par_iter_mut());
            markers.for_each(|((v, c), x)| {
                for a in 0..3 {
                    let (value, grad) = after.sample_gradient(grid, a, *x);
                    v[a] = value;
                    c[a] = grad;
                }
                advect(x, *v);
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Aabb;
    use crate::solver::flip_zhu2005::seeding;
    use crate::solver::flip_zhu2005::solids::GridSolids;

    /// Jittered markers filling a 0.1 × 0.08 × 0.06 m box of 1 cm cells, and their marker fraction.
    fn filled_box() -> (MacGrid, Vec<Real>, usize) {
        let container = Aabb::new(Vec3::ZERO, Vec3::new(0.1, 0.08, 0.06));
        let (r, dx) = (0.005, 0.01);
        let grid = MacGrid::covering(&container, dx);
        let solids = GridSolids::build(&grid, container, &[]).unwrap();
        let mut points = Vec::new();
        for k in 0..6 {
            for j in 0..8 {
                for i in 0..10 {
                    points.push(Vec3::new(i as Real + 0.5, j as Real + 0.5, k as Real + 0.5) * dx);
                }
            }
        }
        let mut x = seeding::markers(&points, r, 2);
        let (mut buckets, mut perm) = (CellBuckets::default(), Vec::new());
        buckets.sort(&grid, &x, &mut perm);
        x = perm.iter().map(|&p| x[p as usize]).collect();
        let mut fraction = Vec::new();
        marker_fraction(&grid, &buckets, &x, (8.0, &solids.closed_sides), &mut fraction);
        (grid, fraction, x.len())
    }

    #[test]
    fn a_filled_box_reads_full_cells_at_its_walls_as_inside() {
        let (grid, fraction, markers) = filled_box();
        let total: f64 = fraction.iter().map(|&f| f as f64).sum();
        assert!((total - markers as f64 / 8.0).abs() < 1.0e-3, "the weights add up to {total} cells");
        let (mut wall, mut inner) = ((0.0, 0), (0.0, 0));
        for (i, &f) in fraction.iter().enumerate() {
            let c = grid.cell_at(i);
            let padding = (0..3).any(|a| c[a] == 0 || c[a] == grid.n[a] - 1);
            if padding {
                assert_eq!(f, 0.0, "a closed cell {c:?} holds {f}");
                continue;
            }
            assert!((f - 1.0).abs() < 0.3, "cell {c:?}: F = {f}");
            let at_wall = (0..3).any(|a| c[a] == 1 || c[a] == grid.n[a] - 2);
            let sum = if at_wall { &mut wall } else { &mut inner };
            (sum.0, sum.1) = (sum.0 + f as f64, sum.1 + 1);
        }
        let (wall, inner) = (wall.0 / wall.1 as f64, inner.0 / inner.1 as f64);
        assert!((wall - 1.0).abs() < 0.02 && (inner - 1.0).abs() < 0.02, "mean F: {wall} at the walls, {inner} inside");
    }
}
