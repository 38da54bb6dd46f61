//! Fixed-radius neighbour search on a uniform grid whose cell size equals the search radius.
//!
//! Particles are binned by a stable counting sort over linear cell indices (x fastest), run in parallel (each
//! part of the particles counts its cells, a blocked parallel scan turns the counts into slots, each part
//! scatters its particles), so the particles of a row of three cells along x are contiguous: a query visits 9
//! contiguous ranges instead of 27 cells. The sorted copy of the positions lives in the grid, also as one array
//! per axis, so the list sweep streams memory and tests four candidates per SIMD instruction. Neighbour lists
//! are rebuilt in parallel with rayon, one buffer per chunk of particles that stays where the sweep wrote it
//! (CSR offsets index into the chunks), reusing their buffers.
//!
//! [`brute_force_neighbors`] is the O(N²) oracle the grid is tested against.

use crate::{Aabb, Real, Vec3};
use glam::Vec3A;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};
use wide::{CmpLe, f32x4, u32x4};

/// Particles per rayon task when building neighbour lists.
const CHUNK: usize = 256;

/// At most this many parts in the grid's parallel counting sort, each of at least `MIN_PART` particles.
const MAX_PARTS: usize = 8;
const MIN_PART: usize = 2048;

/// Cells per rayon task in the counting sort's scan.
const CELL_BLOCK: usize = 4096;

/// Candidates tested at once by the list sweep (SIMD lanes).
const LANES: usize = 4;

/// Candidates tested per batch in [`UniformGrid::for_each_within`] (a power of two).
const BATCH: usize = 64;

/// A uniform grid over a domain, rebuilt every step from the current positions.
#[derive(Debug, Clone)]
pub struct UniformGrid {
    origin: Vec3,
    cell_size: Real,
    /// Cell edge per axis (m): `cell_size`, except on a periodic axis (its period over a whole number of cells).
    cell: Vec3,
    dims: [usize; 3],
    /// The periodic axes and their periods (m), if any (see [`UniformGrid::new_periodic`]).
    periodic: Option<([bool; 3], Vec3)>,
    /// `cell_start[c]..cell_start[c + 1]` are the sorted slots of cell `c`.
    cell_start: Vec<u32>,
    /// Original particle index of each sorted slot.
    sorted_index: Vec<u32>,
    /// Positions in sorted order, 16-byte aligned so the distance tests use SIMD.
    sorted_position: Vec<Vec3A>,
    /// The x, y and z coordinates of the sorted positions, each followed by [`LANES`] padding entries at
    /// infinity, so the list sweep loads four candidates at a time without a bounds case.
    sorted_lanes: [Vec<Real>; 3],
    /// Linear cell index of each sorted slot (non-decreasing).
    sorted_cell: Vec<u32>,
    cell_of: Vec<u32>,
    /// Counting-sort counts, then cursors, of each part of the particles for each cell (part-major; scratch).
    part_cursors: Shared,
    /// The original index of each sorted slot, as the parts' scatter writes it (scratch).
    scattered: Shared,
    /// Particles per block of [`CELL_BLOCK`] cells, then the block's first slot (scratch).
    block_first: Vec<u32>,
}

/// Scratch counters that several threads fill at once, each entry written by one thread only (relaxed atomic
/// loads and stores, plain moves on x86-64 and aarch64), for the grid's parallel counting sort.
#[derive(Debug, Default)]
struct Shared(Vec<AtomicU32>);

impl Shared {
    /// The first `n` entries (grown if needed; values left as they are).
    fn first(&mut self, n: usize) -> &[AtomicU32] {
        if self.0.len() < n {
            self.0.resize_with(n, AtomicU32::default);
        }
        &self.0[..n]
    }
}

impl Clone for Shared {
    /// Scratch: a clone starts empty.
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// Adds `by` to a [`Shared`] entry that only this thread writes.
#[inline]
fn bump(counter: &AtomicU32, by: u32) -> u32 {
    let value = counter.load(Ordering::Relaxed);
    counter.store(value + by, Ordering::Relaxed);
    value
}

impl UniformGrid {
    /// A grid covering `domain` plus one cell of margin on each side, cells of `cell_size` (m).
    /// Particles outside the domain are binned into the nearest boundary cell, so queries stay correct.
    pub fn new(domain: Aabb, cell_size: Real) -> Self {
        let origin = domain.min - Vec3::splat(cell_size);
        let extent = domain.size() + Vec3::splat(2.0 * cell_size);
        let dim = |e: Real| ((e / cell_size).ceil() as usize).max(1);
        let dims = [dim(extent.x), dim(extent.y), dim(extent.z)];
        let cells = dims[0] * dims[1] * dims[2];
        Self {
            origin,
            cell_size,
            cell: Vec3::splat(cell_size),
            dims,
            periodic: None,
            cell_start: vec![0; cells + 1],
            sorted_index: Vec::new(),
            sorted_position: Vec::new(),
            sorted_lanes: Default::default(),
            sorted_cell: Vec::new(),
            cell_of: Vec::new(),
            part_cursors: Shared::default(),
            scattered: Shared::default(),
            block_first: Vec::new(),
        }
    }

    /// Cell edge length (m).
    pub fn cell_size(&self) -> Real {
        self.cell_size
    }

    /// Number of cells along x, y and z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Integer cell coordinates of `p`, clamped into the grid (NaN maps to cell 0).
    #[inline]
    pub fn cell_coords(&self, p: Vec3) -> [usize; 3] {
        let rel = (p - self.origin) / self.cell;
        let clamp = |v: Real, n: usize| (v.max(0.0) as usize).min(n - 1);
        [clamp(rel.x, self.dims[0]), clamp(rel.y, self.dims[1]), clamp(rel.z, self.dims[2])]
    }

    #[inline]
    fn linear(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Bins `positions` by a stable counting sort over cells (particles of a cell in index order), in
    /// parallel: the particles are split into one contiguous part per thread, each part counts its cells, a
    /// scan over the cells turns the counts into every part's cursors (and the cell starts), and each part
    /// scatters its particles' indices; the sorted copies are then gathered slot by slot.
    pub fn rebuild(&mut self, positions: &[Vec3]) {
        let n = positions.len();
        let mut cell_of = std::mem::take(&mut self.cell_of);
        cell_of.resize(n, 0);
        cell_of
            .par_iter_mut()
            .zip(positions.par_iter())
            .for_each(|(c, &p)| *c = self.linear(self.cell_coords(p)) as u32);
        let parts = rayon::current_num_threads().clamp(1, MAX_PARTS).min(n.div_ceil(MIN_PART)).max(1);
        let part_len = n.div_ceil(parts).max(1);
        let cells = self.cell_start.len() - 1;
        let counts = self.part_cursors.first(parts * cells);
        let part = |p: usize| &cell_of[(p * part_len).min(n)..((p + 1) * part_len).min(n)];
        counts.par_chunks(cells).enumerate().for_each(|(p, counts)| {
            counts.iter().for_each(|c| c.store(0, Ordering::Relaxed));
            for &c in part(p) {
                bump(&counts[c as usize], 1);
            }
        });
        scan_cells(counts, &mut self.cell_start, &mut self.block_first);
        let slots = self.scattered.first(n);
        counts.par_chunks(cells).enumerate().for_each(|(p, cursor)| {
            for (k, &c) in part(p).iter().enumerate() {
                let slot = bump(&cursor[c as usize], 1);
                slots[slot as usize].store((p * part_len + k) as u32, Ordering::Relaxed);
            }
        });
        self.sorted_index.resize(n, 0);
        self.sorted_position.resize(n, Vec3A::ZERO);
        self.sorted_cell.resize(n, 0);
        let [xs, ys, zs] = &mut self.sorted_lanes;
        for lane in [&mut *xs, &mut *ys, &mut *zs] {
            lane.resize(n + LANES, Real::INFINITY);
            lane[n..].fill(Real::INFINITY);
        }
        let lanes = xs[..n].par_chunks_mut(CHUNK).zip(ys[..n].par_chunks_mut(CHUNK)).zip(zs[..n].par_chunks_mut(CHUNK));
        let sorted = self.sorted_index.par_chunks_mut(CHUNK).zip(self.sorted_position.par_chunks_mut(CHUNK));
        sorted.zip(self.sorted_cell.par_chunks_mut(CHUNK)).zip(lanes).zip(slots.par_chunks(CHUNK)).for_each(
            |((((index, position), cell), ((x, y), z)), slots)| {
                for (k, slot) in slots.iter().enumerate() {
                    let i = slot.load(Ordering::Relaxed);
                    let p = positions[i as usize];
                    (index[k], position[k], cell[k]) = (i, p.into(), cell_of[i as usize]);
                    (x[k], y[k], z[k]) = (p.x, p.y, p.z);
                }
            },
        );
        self.cell_of = cell_of;
    }

    /// The binned positions in slot order, as 16-byte vectors.
    pub fn sorted_positions(&self) -> &[Vec3A] {
        &self.sorted_position
    }

    /// Original particle index of each sorted slot: the permutation (`perm[slot] = old index`) that puts the
    /// particles in the grid's cell order.
    pub fn sorted_index(&self) -> &[u32] {
        &self.sorted_index
    }

    /// Declares the binned particles to be stored in slot order from now on (the caller applied
    /// [`UniformGrid::sorted_index`] to them): queries then report slot indices.
    pub fn mark_sorted(&mut self) {
        self.sorted_index.iter_mut().enumerate().for_each(|(slot, i)| *i = slot as u32);
    }

    /// Pushes onto `ranges` the contiguous slot ranges of the cells within `reach` cells of cell `c` along each
    /// axis (clamped to the grid): one range per row of cells along x.
    fn rows_around(&self, c: usize, reach: usize, ranges: &mut Vec<(usize, usize)>) {
        ranges.clear();
        let [nx, ny, nz] = self.dims;
        let (x, y, z) = (c % nx, c / nx % ny, c / (nx * ny));
        let (x0, x1) = (x.saturating_sub(reach), (x + reach).min(nx - 1));
        for zz in z.saturating_sub(reach)..=(z + reach).min(nz - 1) {
            for yy in y.saturating_sub(reach)..=(y + reach).min(ny - 1) {
                let start = self.cell_start[self.linear([x0, yy, zz])] as usize;
                let end = self.cell_start[self.linear([x1, yy, zz]) + 1] as usize;
                if start < end {
                    ranges.push((start, end));
                }
            }
        }
    }

    /// The periodic axes and their periods (m), if the grid wraps.
    pub fn periodic(&self) -> Option<([bool; 3], Vec3)> {
        self.periodic
    }

    /// Calls `f(j, xⱼ)` for every binned particle `j` with `|xⱼ − p|² ≤ radius²`, on a periodic grid for the
    /// nearest image of xⱼ (`xⱼ` itself is reported unshifted). Visits the cells overlapping
    /// the query box `p ± radius` (3 per axis when the radius equals the cell size; with cells of half the
    /// radius, 5 per axis but 42 % less volume to test).
    #[inline]
    pub fn for_each_within(&self, p: Vec3, radius: Real, mut f: impl FnMut(u32, Vec3)) {
        let Some((axes, period)) = self.periodic else {
            return self.for_each_within_box(p, radius, f);
        };
        // The query at every image of p whose box crosses a periodic face (the images are more than 2 radii
        // apart, so no particle is reported twice).
        let lo = self.origin;
        let images = |a: usize| -> [Option<Real>; 3] {
            if !axes[a] {
                return [Some(0.0), None, None];
            }
            let hi = lo[a] + period[a];
            [Some(0.0), (p[a] - radius < lo[a]).then_some(period[a]), (p[a] + radius >= hi).then_some(-period[a])]
        };
        for sz in images(2).into_iter().flatten() {
            for sy in images(1).into_iter().flatten() {
                for sx in images(0).into_iter().flatten() {
                    self.for_each_within_box(p + Vec3::new(sx, sy, sz), radius, &mut f);
                }
            }
        }
    }

    /// [`Self::for_each_within`] without wrapping: the cells of the box `p ± radius`, clamped to the grid.
    #[inline]
    fn for_each_within_box(&self, p: Vec3, radius: Real, mut f: impl FnMut(u32, Vec3)) {
        let r2 = radius * radius;
        let pa = Vec3A::from(p);
        let lo = self.cell_coords(p - Vec3::splat(radius));
        let hi = self.cell_coords(p + Vec3::splat(radius));
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let start = self.cell_start[self.linear([lo[0], y, z])] as usize;
                let end = self.cell_start[self.linear([hi[0], y, z]) + 1] as usize;
                // Candidates in batches: the hits of a batch are collected without branching (the distance test
                // is unpredictable), then reported in slot order.
                for first in (start..end).step_by(BATCH) {
                    let last = (first + BATCH).min(end);
                    let mut hits = [0u32; BATCH];
                    let mut n = 0;
                    for (slot, q) in (first..last).zip(&self.sorted_position[first..last]) {
                        hits[n & (BATCH - 1)] = slot as u32;
                        n += usize::from((*q - pa).length_squared() <= r2);
                    }
                    for &slot in &hits[..n] {
                        f(self.sorted_index[slot as usize], self.sorted_position[slot as usize].into());
                    }
                }
            }
        }
    }
}

/// Turns the parts' per-cell counts (`counts`, part-major, one row of cells per part) into cursors: part p's
/// first slot in cell c is the number of particles in lower cells plus those of the parts before p in cell c.
/// Writes `cell_start` (cells + 1 entries) too. Parallel over blocks of [`CELL_BLOCK`] cells: the blocks'
/// totals first, then each block's running sum from its first slot (`block_first`, reused).
fn scan_cells(counts: &[AtomicU32], cell_start: &mut [u32], block_first: &mut Vec<u32>) {
    let cells = cell_start.len() - 1;
    let parts = counts.len() / cells.max(1);
    block_first.resize(cells.div_ceil(CELL_BLOCK), 0);
    block_first.par_iter_mut().enumerate().for_each(|(b, total)| {
        let range = b * CELL_BLOCK..((b + 1) * CELL_BLOCK).min(cells);
        *total = (0..parts)
            .map(|p| {
                counts[p * cells + range.start..p * cells + range.end]
                    .iter()
                    .map(|c| c.load(Ordering::Relaxed))
                    .sum::<u32>()
            })
            .sum();
    });
    let mut running = 0;
    for first in block_first.iter_mut() {
        (*first, running) = (running, running + *first);
    }
    cell_start[cells] = running;
    cell_start[..cells].par_chunks_mut(CELL_BLOCK).zip(block_first.par_iter()).enumerate().for_each(
        |(b, (starts, &first))| {
            let mut running = first;
            for (k, start) in starts.iter_mut().enumerate() {
                let c = b * CELL_BLOCK + k;
                *start = running;
                for p in 0..parts {
                    let count = &counts[p * cells + c];
                    let k = count.load(Ordering::Relaxed);
                    count.store(running, Ordering::Relaxed);
                    running += k;
                }
            }
        },
    );
}

/// Neighbour lists in compressed form: particle `i`'s neighbours are pairs `offsets[i]..offsets[i + 1]` (CSR
/// offsets over all particles), stored per chunk of `CHUNK` particles as the parallel build wrote them (not
/// copied into one array: at 59 k particles that copy moved 6.5 MB per step). A particle is never its own
/// neighbour.
#[derive(Debug, Clone, Default)]
pub(crate) struct NeighborLists {
    offsets: Vec<u32>,
    /// Per-chunk lists, kept between rebuilds to avoid allocation.
    scratch: Vec<ChunkLists>,
    /// Per-chunk buffers of the cell sweep ([`Self::rebuild_sorted`]): row ranges and candidate slots.
    sweep: Vec<SweepScratch>,
    /// Index of each chunk's first pair (reused).
    bases: Vec<u32>,
}

/// Row ranges `(start, end)` of the cells around the current one, and the same candidates as [`Group`]s.
type SweepScratch = (Vec<(usize, usize)>, Vec<Group>);

/// Four consecutive candidate slots from `first`, and the mask of those that belong to the row (the last
/// group of a row may reach into the next one).
type Group = (u32, u32);

/// The candidate groups of `rows`, in slot order.
fn groups_of(rows: &[(usize, usize)], groups: &mut Vec<Group>) {
    groups.clear();
    for &(start, stop) in rows {
        for first in (start..stop).step_by(LANES) {
            let valid = (stop - first).min(LANES);
            groups.push((first as u32, 0b1111 >> (LANES - valid)));
        }
    }
}

/// The lists of one chunk of query points: their neighbour counts and `indices[..used]`, concatenated (the
/// buffer beyond `used` is scratch, kept to avoid allocation and refilling).
#[derive(Debug, Clone, Default)]
struct ChunkLists {
    counts: Vec<u32>,
    indices: Vec<u32>,
    used: usize,
}

impl NeighborLists {
    /// Empty lists.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// Number of particles the lists describe.
    pub(crate) fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Neighbours of particle `i`.
    #[inline]
    pub(crate) fn of(&self, i: usize) -> &[u32] {
        let c = i / CHUNK;
        let base = self.bases[c];
        &self.scratch[c].indices[(self.offsets[i] - base) as usize..(self.offsets[i + 1] - base) as usize]
    }

    /// The CSR offsets: particle `i`'s neighbours are at `offsets()[i]..offsets()[i + 1]` of the flat index
    /// array, so per-pair data can be stored alongside.
    #[inline]
    pub(crate) fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// Total number of (directed) neighbour pairs.
    pub(crate) fn total_pairs(&self) -> usize {
        self.offsets.last().map_or(0, |&n| n as usize)
    }

    /// For every query point, finds the points of `grid` within `radius`, skipping `j == i` when `exclude_self`
    /// (use it when the queries are the binned points themselves).
    pub(crate) fn rebuild(&mut self, grid: &UniformGrid, queries: &[Vec3], radius: Real, exclude_self: bool) {
        let chunks = queries.len().div_ceil(CHUNK);
        self.scratch.resize_with(chunks, Default::default);
        self.scratch.par_iter_mut().enumerate().for_each(|(c, chunk)| {
            let ChunkLists { counts, indices: idx, used } = chunk;
            counts.clear();
            idx.clear();
            let begin = c * CHUNK;
            for (i, &p) in queries[begin..(begin + CHUNK).min(queries.len())].iter().enumerate() {
                let before = idx.len();
                let me = (begin + i) as u32;
                grid.for_each_within(p, radius, |j, _| {
                    if !(exclude_self && j == me) {
                        idx.push(j);
                    }
                });
                counts.push((idx.len() - before) as u32);
            }
            *used = idx.len();
        });
        self.gather_scratch(queries.len());
    }

    /// The CSR offsets of the per-chunk lists for `queries` points. The chunks hold `CHUNK` points each (the
    /// last one the rest); their offsets are written in parallel from each chunk's first pair.
    fn gather_scratch(&mut self, queries: usize) {
        let mut base = 0u32;
        self.bases.clear();
        self.bases.extend(self.scratch.iter().map(|chunk| {
            let first = base;
            base += chunk.used as u32;
            first
        }));
        self.offsets.resize(queries + 1, 0);
        self.offsets[0] = 0;
        self.offsets[1..].par_chunks_mut(CHUNK).zip(self.scratch.par_iter()).zip(self.bases.par_iter()).for_each(
            |((offsets, chunk), &first)| {
                let mut total = first;
                for (o, &n) in offsets.iter_mut().zip(&chunk.counts) {
                    total += n;
                    *o = total;
                }
            },
        );
    }
}

impl NeighborLists {
    /// Neighbour lists of the binned points themselves, indexed by sorted slot (self excluded); the neighbours
    /// of each point are in ascending slot order. The points are swept in cell order, so the row ranges of the
    /// neighbouring cells are found once per cell, not once per point.
    pub(crate) fn rebuild_sorted(&mut self, grid: &UniformGrid, radius: Real) {
        if grid.periodic.is_some() {
            return self.rebuild_sorted_periodic(grid, radius);
        }
        let pos = &grid.sorted_position;
        let n = pos.len();
        let r2 = radius * radius;
        let reach = (radius / grid.cell_size).ceil().max(1.0) as usize;
        let chunks = n.div_ceil(CHUNK);
        self.scratch.resize_with(chunks, Default::default);
        self.sweep.resize_with(chunks, Default::default);
        self.scratch.par_iter_mut().zip(self.sweep.par_iter_mut()).enumerate().for_each(|(c, (chunk, sweep))| {
            let (ranges, groups) = sweep;
            let ChunkLists { counts, indices: idx, used } = chunk;
            counts.clear();
            *used = 0;
            let mut current = u32::MAX;
            let mut candidates = 0;
            let begin = c * CHUNK;
            let end = (begin + CHUNK).min(n);
            for (me, (&p, &cell)) in pos[begin..end].iter().zip(&grid.sorted_cell[begin..end]).enumerate() {
                let me = begin + me;
                if cell != current {
                    current = cell;
                    grid.rows_around(cell as usize, reach, ranges);
                    candidates = ranges.iter().map(|&(start, stop)| stop - start).sum();
                    groups_of(ranges, groups);
                }
                // The hits are written straight after the chunk's previous lists.
                // Grown by half at a time (kept between steps, so it settles after a few; by a quarter it still grew
                // late in `tests/soak.rs`): doubling left up to half of the largest buffer unused.
                if idx.len() < *used + candidates + LANES {
                    idx.resize((*used + candidates + LANES).max(idx.len() + idx.len() / 2), 0);
                }
                let end = sweep_groups(&grid.sorted_lanes, groups, p, r2, &mut idx[*used..]);
                // The point itself is a hit (unless its position is NaN) and is removed here instead of being
                // tested for each candidate.
                let found = &mut idx[*used..*used + end];
                let kept = without_self(found, me as u32);
                *used += kept;
                counts.push(kept as u32);
            }
        });
        self.gather_scratch(n);
    }
}

/// Removes `me` from the ascending hits `found` (shifting the rest down) and returns how many remain.
#[inline]
fn without_self(found: &mut [u32], me: u32) -> usize {
    match found.binary_search(&me) {
        Ok(at) => {
            found.copy_within(at + 1.., at);
            found.len() - 1
        }
        Err(_) => found.len(),
    }
}

/// Writes into `out` the candidate slots of `groups` whose positions in `lanes` lie within √`r2` of `p`, in
/// slot order, and returns their count; `out` must hold the candidates plus [`LANES`]. Four candidates are
/// tested per SIMD instruction; the hits are appended without branching (the test is unpredictable: the
/// support sphere, 4.2 h³, fills about one sixth of the 27 h³ of candidate rows): every lane is written, the
/// end advances only for hits. One loop over all the groups of the 9 rows, not a loop per row: the rows'
/// varying lengths made each row's loop exit a mispredicted branch.
#[inline]
fn sweep_groups(lanes: &[Vec<Real>; 3], groups: &[Group], p: Vec3A, r2: Real, out: &mut [u32]) -> usize {
    let [xs, ys, zs] = lanes;
    let (px, py, pz, r2) = (f32x4::splat(p.x), f32x4::splat(p.y), f32x4::splat(p.z), f32x4::splat(r2));
    let load = |v: &[Real], k: usize| f32x4::new(v[k..k + LANES].try_into().expect("four lanes"));
    let mut end = 0;
    for &(first, valid) in groups {
        let k = first as usize;
        let (dx, dy, dz) = (load(xs, k) - px, load(ys, k) - py, load(zs, k) - pz);
        let hit = (dx * dx + dy * dy + dz * dz).cmp_le(r2).move_mask() as usize & valid as usize;
        // The hit lanes' slots, packed to the front by a table lookup, stored as one vector.
        let packed = u32x4::splat(first) + u32x4::new(PACK[hit]);
        out[end..end + LANES].copy_from_slice(&packed.to_array());
        end += PACK_COUNT[hit];
    }
    end
}

/// For each 4-bit hit mask, the indices of its set bits, packed to the front (the rest: don't care).
const PACK: [[u32; LANES]; 16] = {
    let mut table = [[0; LANES]; 16];
    let mut mask = 0;
    while mask < 16 {
        let (mut n, mut lane) = (0, 0);
        while lane < LANES {
            if mask >> lane & 1 == 1 {
                table[mask][n] = lane as u32;
                n += 1;
            }
            lane += 1;
        }
        mask += 1;
    }
    table
};

/// The number of set bits of each 4-bit mask.
const PACK_COUNT: [usize; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];

/// O(N²) reference: for each query, the indices of `points` within `radius` (`|x − p|² ≤ radius²`), ascending.
pub fn brute_force_neighbors(points: &[Vec3], queries: &[Vec3], radius: Real, exclude_self: bool) -> Vec<Vec<u32>> {
    let r2 = radius * radius;
    queries
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            (0..points.len() as u32)
                .filter(|&j| !(exclude_self && j as usize == i) && (points[j as usize] - p).length_squared() <= r2)
                .collect()
        })
        .collect()
}

/// Spreads the lower 10 bits of `v` so that two zero bits follow each bit (for Morton codes).
fn spread_bits(v: u32) -> u64 {
    let mut x = (v & 0x3ff) as u64;
    x = (x | (x << 16)) & 0x0300_00ff;
    x = (x | (x << 8)) & 0x0300_f00f;
    x = (x | (x << 4)) & 0x030c_30c3;
    x = (x | (x << 2)) & 0x0924_9249;
    x
}

/// Z-order (Morton) code of integer cell coordinates (10 bits per axis, wrapping beyond 1024 cells).
pub(crate) fn morton_code(c: [usize; 3]) -> u64 {
    spread_bits(c[0] as u32) | (spread_bits(c[1] as u32) << 1) | (spread_bits(c[2] as u32) << 2)
}

/// The permutation that sorts `positions` along the Z-order curve of `grid`'s cells: `perm[new] = old`.
/// Applying it keeps particles that are close in space close in memory.
pub(crate) fn z_order_permutation(grid: &UniformGrid, positions: &[Vec3]) -> Vec<u32> {
    let (mut keyed, mut perm) = (Vec::new(), Vec::new());
    z_order_permutation_into(grid, positions, &mut keyed, &mut perm);
    perm
}

/// [`z_order_permutation`] into reused buffers: `keyed` is scratch, `perm` receives the permutation.
pub(crate) fn z_order_permutation_into(
    grid: &UniformGrid,
    positions: &[Vec3],
    keyed: &mut Vec<(u64, u32)>,
    perm: &mut Vec<u32>,
) {
    keyed.resize(positions.len(), (0, 0));
    keyed.par_iter_mut().zip(positions.par_iter()).enumerate().for_each(|(i, (k, &p))| {
        *k = (morton_code(grid.cell_coords(p)), i as u32);
    });
    keyed.par_sort_unstable();
    perm.clear();
    perm.extend(keyed.iter().map(|&(_, i)| i));
}

mod periodic;
#[cfg(test)]
pub(crate) mod tests;
