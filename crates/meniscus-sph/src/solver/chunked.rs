//! Deterministic parallel loops over particles in fixed chunks.
//!
//! Sums over particles are formed per chunk, sequentially inside the chunk, and the chunk sums are added in
//! chunk order. The result depends only on the chunk size, never on the number of threads or on scheduling,
//! so runs are bit-identical (a requirement for resuming from checkpoints).

use crate::{Real, Vec3};
use rayon::prelude::*;

/// Particles per parallel task.
pub(crate) const CHUNK: usize = 128;

/// Number of chunks covering `n` particles.
pub(crate) fn chunk_count(n: usize) -> usize {
    n.div_ceil(CHUNK)
}

/// Sums `partials` in index order (the fixed-order second stage of a chunked reduction).
pub(crate) fn ordered_sum(partials: &[f64]) -> f64 {
    partials.iter().sum()
}

/// Calls `f(first, per, per2, pairs)` on disjoint particle ranges in parallel: `per` and `per2` are the slices of
/// two per-particle arrays for particles `first..first + per.len()` and `pairs` the slice of per-pair data for their
/// neighbours (particle i's at `offsets[i]..offsets[i + 1]`, CSR). Splits recursively, so no buffer is allocated.
pub(crate) fn for_each_with_pairs<P: Send, Q: Send, T: Send>(
    offsets: &[u32],
    per: &mut [P],
    per2: &mut [Q],
    pairs: &mut [T],
    f: &(impl Fn(usize, &mut [P], &mut [Q], &mut [T]) + Sync),
) {
    assert_eq!(per.len(), per2.len(), "two per-particle arrays of one length");
    split(offsets, 0, per, per2, pairs, f);
}

/// [`for_each_with_pairs`] one particle at a time: `f(i, (per[i], per2[i]), particle i's pairs)`.
pub(crate) fn for_each_particle_with_pairs<P: Send, Q: Send, T: Send>(
    offsets: &[u32],
    per: &mut [P],
    per2: &mut [Q],
    pairs: &mut [T],
    f: &(impl Fn(usize, (&mut P, &mut Q), &mut [T]) + Sync),
) {
    for_each_with_pairs(offsets, per, per2, pairs, &|first, per, per2, pairs| {
        let base = offsets[first] as usize;
        for (k, p) in per.iter_mut().zip(per2.iter_mut()).enumerate() {
            let i = first + k;
            f(i, p, &mut pairs[offsets[i] as usize - base..offsets[i + 1] as usize - base]);
        }
    });
}

fn split<P: Send, Q: Send, T: Send>(
    offsets: &[u32],
    first: usize,
    per: &mut [P],
    per2: &mut [Q],
    pairs: &mut [T],
    f: &(impl Fn(usize, &mut [P], &mut [Q], &mut [T]) + Sync),
) {
    if per.len() <= CHUNK {
        f(first, per, per2, pairs);
        return;
    }
    let half = (per.len() / CHUNK).div_ceil(2) * CHUNK;
    let cut = (offsets[first + half] - offsets[first]) as usize;
    let (per_lo, per_hi) = per.split_at_mut(half);
    let (per2_lo, per2_hi) = per2.split_at_mut(half);
    let (pairs_lo, pairs_hi) = pairs.split_at_mut(cut);
    rayon::join(
        || split(offsets, first, per_lo, per2_lo, pairs_lo, f),
        || split(offsets, first + half, per_hi, per2_hi, pairs_hi, f),
    );
}

/// Σᵢ `f(i)` over `0..n`: per chunk in f64, sequentially inside the chunk, then the chunk sums in chunk order
/// (`partials` is resized and reused, so nothing is allocated once it has grown).
pub(crate) fn chunked_vec3_sum(n: usize, partials: &mut Vec<[f64; 3]>, f: impl Fn(usize) -> Vec3 + Sync) -> Vec3 {
    partials.resize(chunk_count(n), [0.0; 3]);
    partials.par_iter_mut().enumerate().for_each(|(c, p)| {
        let mut acc = [0.0f64; 3];
        for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
            for (a, v) in acc.iter_mut().zip(f(i).to_array()) {
                *a += v as f64;
            }
        }
        *p = acc;
    });
    vec3_total(partials)
}

/// Σ of per-chunk vector sums in chunk order (the fixed-order second stage of a chunked reduction).
pub(crate) fn vec3_total(partials: &[[f64; 3]]) -> Vec3 {
    let t = partials.iter().fold([0.0f64; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
    Vec3::new(t[0] as Real, t[1] as Real, t[2] as Real)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbors::{NeighborLists, UniformGrid};
    use crate::{Aabb, Real, Vec3};

    #[test]
    fn pair_chunks_line_up_with_the_csr_offsets() {
        let points: Vec<Vec3> =
            (0..3000).map(|i| Vec3::new((i % 17) as Real, (i / 17 % 13) as Real, (i / 221) as Real) * 0.1).collect();
        let domain = Aabb::from_points(&points).unwrap();
        let mut grid = UniformGrid::new(domain, 0.15);
        grid.rebuild(&points);
        let mut lists = NeighborLists::new();
        lists.rebuild(&grid, &points, 0.15, true);
        let mut per = vec![0u32; points.len()];
        let mut per2 = vec![0usize; points.len()];
        let mut pairs = vec![0u32; lists.total_pairs()];
        for_each_with_pairs(lists.offsets(), &mut per, &mut per2, &mut pairs, &|first, per, per2, pairs| {
            let base = lists.offsets()[first];
            for (k, (count, second)) in per.iter_mut().zip(per2.iter_mut()).enumerate() {
                let i = first + k;
                let range = (lists.offsets()[i] - base) as usize..(lists.offsets()[i + 1] - base) as usize;
                *count = i as u32;
                *second = 2 * i;
                for (slot, &j) in pairs[range].iter_mut().zip(lists.of(i)) {
                    *slot = j;
                }
            }
        });
        let all: Vec<u32> = (0..points.len()).flat_map(|i| lists.of(i).to_vec()).collect();
        assert_eq!(pairs, all);
        assert!(per.iter().enumerate().all(|(i, &v)| v == i as u32));
        assert!(per2.iter().enumerate().all(|(i, &v)| v == 2 * i));
    }
}
