//! Reseeding that keeps the marker count (issue 18: "reseed and relax particles to keep 8 per fluid cell"): the
//! relaxation is the marker-density correction; this moves markers from crowded interior cells into sparse
//! interior ones, so a hole in the sampling is filled without adding liquid. Adding markers instead (as FLIP
//! reseeders usually do) would add their volume, which the correction then spreads: the liquid would grow.
//!
//! Interior: all six face neighbours hold a full cell of marker fraction or are closed by a solid. A cell below
//! [`SPARSE_BELOW`] markers is topped up to a full cell's count, taking markers from the interior cells that hold
//! [`CROWDED_FROM`] or more (the most crowded first, never below a full cell's count), as many as they can give. A
//! moved marker lands on an empty octant of its new cell (jittered by a hash of the cell, the clock and the
//! octant) with the grid's velocity there (APIC: and its gradient as the affine rows). Everything goes in the
//! cells' index order: the same at any thread count.

use super::mac::{CellBuckets, FaceField, MacGrid};
use super::seeding::hash_unit;
use super::solids::GridSolids;
use crate::{Real, Vec3};
use rayon::prelude::*;

/// Cells with fewer markers than this, half a full cell's, get markers.
const SPARSE_BELOW: u32 = 4;
/// Cells with at least this many give markers.
const CROWDED_FROM: u32 = 10;

/// What the moved markers need: the grid, its solids, the marker fraction and the projected velocity.
pub(crate) struct ReseedInput<'a> {
    pub grid: &'a MacGrid,
    pub solids: &'a GridSolids,
    /// Marker fraction per cell (1 = full).
    pub fraction: &'a [Real],
    /// The velocity the markers were last gathered from.
    pub velocity: &'a FaceField,
    /// Markers a full cell holds.
    pub per_cell: u32,
    /// Keep moved markers this far from solids (m).
    pub margin: Real,
    /// Varies the jitter from step to step (the clock's bits).
    pub seed: u64,
}

/// True when every face neighbour of cell `c` is full or closed.
fn is_interior(grid: &MacGrid, fraction: &[Real], closed_sides: &[u8], c: usize) -> bool {
    let i = grid.cell_at(c);
    let sides = closed_sides[c];
    (0..3).all(|a| {
        [(2 * a, false), (2 * a + 1, true)].into_iter().all(|(bit, up)| {
            if sides & (1 << bit) != 0 {
                return true;
            }
            if (!up && i[a] == 0) || (up && i[a] + 1 == grid.n[a]) {
                return false;
            }
            let mut j = i;
            j[a] = if up { i[a] + 1 } else { i[a] - 1 };
            fraction[grid.cell_index(j)] >= 1.0
        })
    })
}

/// The markers [`reseed`] moves: their positions (m), velocities (m/s), APIC affine rows (empty for FLIP) and
/// pressures (Pa).
pub(crate) struct Markers<'a> {
    pub positions: &'a mut [Vec3],
    pub velocities: &'a mut [Vec3],
    pub affine: &'a mut [[Vec3; 3]],
    pub pressures: &'a mut [Real],
}

/// Moves markers from crowded into sparse interior cells (see the module doc); `buckets` is the binning the markers
/// are in order of (the density correction's, before its small shift: its counts decide, its ranges name the
/// markers), `pressure_at` gives a moved marker its pressure. Returns how many moved.
pub(crate) fn reseed(
    input: &ReseedInput,
    buckets: &CellBuckets,
    m: Markers,
    pressure_at: impl Fn(Vec3) -> Real,
) -> usize {
    let grid = input.grid;
    let start = &buckets.start;
    let count = |c: usize| start[c + 1] - start[c];
    let closed = &input.solids.closed_sides;
    let interior = |c: &usize| is_interior(grid, input.fraction, closed, *c);
    let cells = || (0..grid.cells()).into_par_iter();
    let sparse: Vec<usize> = cells().filter(|&c| count(c) < SPARSE_BELOW).filter(interior).collect();
    if sparse.is_empty() {
        return 0;
    }
    let mut crowded: Vec<usize> = cells().filter(|&c| count(c) >= CROWDED_FROM).filter(interior).collect();
    crowded.sort_by_key(|&c| (std::cmp::Reverse(count(c)), c));
    let present: Vec<Vec<Vec3>> =
        sparse.iter().map(|&c| m.positions[start[c] as usize..start[c + 1] as usize].to_vec()).collect();
    let targets = targets(input, &sparse, &present);
    // The crowded cells' first markers, the most crowded cells first, none left below a full cell's count.
    let mut donors = Vec::with_capacity(targets.len());
    for &c in &crowded {
        let give = ((count(c) - input.per_cell) as usize).min(targets.len() - donors.len());
        donors.extend(start[c] as usize..start[c] as usize + give);
    }
    for (&i, &x) in donors.iter().zip(&targets) {
        m.positions[i] = x;
        for a in 0..3 {
            let (value, gradient) = input.velocity.sample_gradient(grid, a, x);
            m.velocities[i][a] = value;
            if let Some(rows) = m.affine.get_mut(i) {
                rows[a] = gradient;
            }
        }
        m.pressures[i] = pressure_at(x);
    }
    donors.len()
}

/// Where markers go: in each sparse cell (in order), the octants no marker of `present` (the cell's own) lies in,
/// away from solids, until the cell would hold a full cell's count.
fn targets(input: &ReseedInput, sparse: &[usize], present: &[Vec<Vec3>]) -> Vec<Vec3> {
    let (grid, dx) = (input.grid, input.grid.dx);
    let mut out = Vec::new();
    for (&c, own) in sparse.iter().zip(present) {
        let corner = grid.origin + dx * Vec3::from_array(grid.cell_at(c).map(|v| v as Real));
        let octant_of = |x: Vec3| {
            let o = ((x - corner) * (2.0 * grid.inv_dx)).floor().clamp(Vec3::ZERO, Vec3::ONE);
            o.x as u32 + 2 * o.y as u32 + 4 * o.z as u32
        };
        let taken = own.iter().fold(0u8, |bits, &x| bits | 1 << octant_of(x));
        let mut missing = input.per_cell.saturating_sub(own.len() as u32);
        for octant in (0..8u64).filter(|&o| taken & (1 << o) == 0) {
            if missing == 0 {
                break;
            }
            let id = input.seed ^ ((c as u64) << 3 | octant);
            let jitter = Vec3::new(hash_unit(id, 4), hash_unit(id, 5), hash_unit(id, 6));
            let o = Vec3::new((octant & 1) as Real, ((octant >> 1) & 1) as Real, (octant >> 2) as Real);
            let x = corner + dx * (0.25 + 0.5 * o + 0.25 * jitter);
            if input.solids.distance(x) < -input.margin {
                out.push(x);
                missing -= 1;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Aabb;
    use crate::solver::flip_zhu2005::seeding;

    /// A 0.1 × 0.08 × 0.06 m box of 1 cm cells filled with 8 jittered markers per cell, its solids, a fraction of
    /// 1 in every open cell and a uniform velocity of 0.3 m/s along x.
    fn filled_box() -> (MacGrid, GridSolids, Vec<Real>, FaceField, Vec<Vec3>) {
        let container = Aabb::new(Vec3::ZERO, Vec3::new(0.1, 0.08, 0.06));
        let grid = MacGrid::covering(&container, 0.01);
        let solids = GridSolids::build(&grid, container, &[]).unwrap();
        let mut points = Vec::new();
        for k in 0..6 {
            for j in 0..8 {
                for i in 0..10 {
                    points.push(Vec3::new(i as Real + 0.5, j as Real + 0.5, k as Real + 0.5) * 0.01);
                }
            }
        }
        let markers = seeding::markers(&points, 0.005, 2);
        let padding = |c: [usize; 3]| (0..3).any(|a| c[a] == 0 || c[a] == grid.n[a] - 1);
        let fraction = (0..grid.cells()).map(|c| if padding(grid.cell_at(c)) { 0.0 } else { 1.0 }).collect();
        let mut velocity = FaceField::zeros(&grid);
        velocity.comp[0].iter_mut().for_each(|u| *u = 0.3);
        (grid, solids, fraction, velocity, markers)
    }

    fn counts(grid: &MacGrid, x: &[Vec3]) -> Vec<u32> {
        let mut count = vec![0; grid.cells()];
        x.iter().for_each(|&p| count[grid.cell_index(grid.cell_of(p))] += 1);
        count
    }

    /// Runs [`reseed`] on `x` (first put into cell order) with zero velocities and pressures; returns the moved
    /// count, velocities, pressures.
    fn run(
        box_: &(MacGrid, GridSolids, Vec<Real>, FaceField, Vec<Vec3>),
        x: &mut [Vec3],
    ) -> (usize, Vec<Vec3>, Vec<Real>) {
        let (grid, solids, fraction, velocity, _) = box_;
        let (mut buckets, mut perm) = (CellBuckets::default(), Vec::new());
        buckets.sort(grid, x, &mut perm);
        let sorted: Vec<Vec3> = perm.iter().map(|&p| x[p as usize]).collect();
        x.copy_from_slice(&sorted);
        let input = ReseedInput {
            grid,
            solids,
            fraction,
            velocity,
            per_cell: 8,
            margin: 0.0025 * 0.25,
            seed: 0.25f64.to_bits(),
        };
        let (mut v, mut p) = (vec![Vec3::ZERO; x.len()], vec![0.0; x.len()]);
        let markers = Markers { positions: x, velocities: &mut v, affine: &mut [], pressures: &mut p };
        (reseed(&input, &buckets, markers, |_| 7.0), v, p)
    }

    #[test]
    fn a_hole_inside_the_liquid_is_filled_from_a_crowded_cell_keeping_the_count() {
        let b = filled_box();
        let grid = &b.0;
        let (hole, beside) = (grid.cell_index([5, 4, 3]), grid.cell_index([6, 4, 3]));
        let mut x = b.4.clone();
        for p in x.iter_mut().filter(|p| grid.cell_index(grid.cell_of(**p)) == hole) {
            p.x += grid.dx;
        }
        let before = counts(grid, &x);
        assert_eq!((before[hole], before[beside]), (0, 16));
        let (moved, v, p) = run(&b, &mut x);
        let after = counts(grid, &x);
        assert_eq!(moved, 8);
        assert_eq!((after[hole], after[beside]), (8, 8), "both cells hold a full cell's markers");
        assert_eq!(x.len(), b.4.len());
        let filled: Vec<usize> = (0..x.len()).filter(|&i| grid.cell_index(grid.cell_of(x[i])) == hole).collect();
        let corner = grid.origin + grid.dx * Vec3::new(5.0, 4.0, 3.0);
        let octants: std::collections::BTreeSet<u32> = filled
            .iter()
            .map(|&i| {
                let o = ((x[i] - corner) * (2.0 * grid.inv_dx)).floor();
                o.x as u32 + 2 * o.y as u32 + 4 * o.z as u32
            })
            .collect();
        assert_eq!(octants.len(), 8, "one marker per octant");
        for &i in &filled {
            assert!(
                (v[i] - Vec3::new(0.3, 0.0, 0.0)).length() < 1e-6 && p[i] == 7.0,
                "the grid's velocity and pressure"
            );
        }
        let mut again = b.4.clone();
        for p in again.iter_mut().filter(|p| grid.cell_index(grid.cell_of(**p)) == hole) {
            p.x += grid.dx;
        }
        run(&b, &mut again);
        assert!(again == x, "the same markers land at the same places");
        assert_eq!(run(&b, &mut x).0, 0, "nothing sparse is left");
    }

    #[test]
    fn a_sparse_cell_beside_air_and_one_with_no_donor_are_left_alone() {
        let mut b = filled_box();
        let grid = b.0;
        let hole = grid.cell_index([5, 4, 3]);
        let mut x: Vec<Vec3> = b.4.iter().copied().filter(|&p| grid.cell_index(grid.cell_of(p)) != hole).collect();
        assert_eq!(run(&b, &mut x).0, 0, "no crowded cell to take markers from: nothing is added");
        let mut x = b.4.clone();
        for p in x.iter_mut().filter(|p| grid.cell_index(grid.cell_of(**p)) == hole) {
            p.x += grid.dx;
        }
        b.2[grid.cell_index([5, 5, 3])] = 0.5;
        assert_eq!(run(&b, &mut x).0, 0, "the hole borders a part-full cell: not the interior");
    }
}
