//! The signed distance φ on the volume map's nodes: exact (closest triangle, pseudonormal sign) within the band
//! of width `band` around the surface, and the side only (φ = ± band) elsewhere, found by spreading the known
//! signs to neighbouring nodes and blocks. A node farther than `band` from the surface has no surface within
//! `band` of it, so any node or block next to it is on its side.

use super::grid::{BLOCK, BLOCK_NODES, FLUID, Node, SOLID, SparseGrid};
use crate::boundary::mesh_distance::ClosedMesh;
use crate::{Real, Vec3};
use rayon::prelude::*;

/// Fills `grid` with φ of `mesh` (positive outside the mesh): stored blocks where a triangle comes within `band`
/// (m) of a block, constant blocks elsewhere.
pub(crate) fn fill_signed_distance(grid: &mut SparseGrid, mesh: &ClosedMesh, band: Real) {
    let per_block = triangles_per_block(grid, mesh, band);
    let boxes: Vec<(Vec3, Vec3)> =
        mesh.triangles.iter().map(|t| (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]))).collect();
    let g = &*grid;
    let computed: Vec<(usize, Vec<Node>)> = per_block
        .par_iter()
        .map(|(block, tris)| (*block, block_distances(g, mesh, &boxes, (*block, tris), band)))
        .collect();
    for (slot, (block, nodes)) in computed.into_iter().enumerate() {
        grid.table[block] = slot as u32;
        grid.values.extend(nodes);
    }
    spread_signs(grid, &per_block.iter().map(|(b, _)| *b).collect::<Vec<_>>(), band);
}

/// For each block some triangle comes within `band` of (its bounding box, expanded), the triangles that do.
fn triangles_per_block(grid: &SparseGrid, mesh: &ClosedMesh, band: Real) -> Vec<(usize, Vec<u32>)> {
    let span = (BLOCK as Real) * grid.spacing;
    let block_of =
        |x: Real, a: usize| (((x - grid.origin[a]) / span).floor().max(0.0) as usize).min(grid.blocks[a] - 1);
    let mut pairs: Vec<(usize, u32)> = mesh
        .triangles
        .par_iter()
        .enumerate()
        .flat_map_iter(|(t, [a, b, c])| {
            let (lo, hi) = (a.min(*b).min(*c) - Vec3::splat(band), a.max(*b).max(*c) + Vec3::splat(band));
            let (l, h) = ([0, 1, 2].map(|k| block_of(lo[k], k)), [0, 1, 2].map(|k| block_of(hi[k] + grid.spacing, k)));
            let mut out = Vec::new();
            for z in l[2]..=h[2] {
                for y in l[1]..=h[1] {
                    for x in l[0]..=h[0] {
                        out.push((grid.block_index([x, y, z]), t as u32));
                    }
                }
            }
            out
        })
        .collect();
    pairs.par_sort_unstable();
    let mut grouped: Vec<(usize, Vec<u32>)> = Vec::new();
    for (block, t) in pairs {
        match grouped.last_mut() {
            Some((b, list)) if *b == block => list.push(t),
            _ => grouped.push((block, vec![t])),
        }
    }
    grouped
}

/// φ at the nodes of one block: in each octant (4³ nodes) the candidate triangles are those whose bounding
/// box comes within `band` of the octant; a candidate is evaluated only if its box is closer than the best
/// distance so far. NaN marks a node with no surface within `band` (its side is found later).
fn block_distances(
    grid: &SparseGrid,
    mesh: &ClosedMesh,
    boxes: &[(Vec3, Vec3)],
    (block, tris): (usize, &[u32]),
    band: Real,
) -> Vec<Node> {
    let b = grid.block_at(block);
    let mut nodes = vec![Node { phi: Real::NAN, ..Node::default() }; BLOCK_NODES];
    let half = BLOCK / 2;
    let box_distance_sq = |(lo, hi): (Vec3, Vec3), p: Vec3| (lo - p).max(p - hi).max(Vec3::ZERO).length_squared();
    for octant in 0..8 {
        let o = [octant & 1, (octant >> 1) & 1, octant >> 2].map(|c| c * half);
        let first = [0, 1, 2].map(|a| b[a] * BLOCK + o[a]);
        let lo = grid.position(first);
        let hi = lo + Vec3::splat((half - 1) as Real * grid.spacing);
        let candidates: Vec<u32> = tris
            .iter()
            .copied()
            .filter(|&t| {
                let (tl, th) = boxes[t as usize];
                (tl - hi).max(lo - th).max(Vec3::ZERO).length_squared() <= band * band
            })
            .collect();
        // Only one plane within the band: the octant's nodes see a flat wall (marked for the integration).
        let flat = candidates.first().is_some_and(|&t0| {
            let (n0, d0) = mesh.plane(t0 as usize);
            candidates.iter().all(|&t| {
                let (n, d) = mesh.plane(t as usize);
                n.dot(n0) > 1.0 - 1e-6 && (d - d0).abs() < 1e-6 * (1.0 + d0.abs())
            })
        });
        for dz in 0..half {
            for dy in 0..half {
                for dx in 0..half {
                    let n = [first[0] + dx, first[1] + dy, first[2] + dz];
                    let p = grid.position(n);
                    let (mut best, mut sign) = (band * band, Real::NAN);
                    for &t in &candidates {
                        if box_distance_sq(boxes[t as usize], p) > best {
                            continue;
                        }
                        let (d2, s) = mesh.signed_distance_sq_to(t as usize, p);
                        if d2 <= best {
                            (best, sign) = (d2, s);
                        }
                    }
                    let node = &mut nodes[SparseGrid::local(n)];
                    node.phi = sign * best.sqrt();
                    if flat {
                        node.excess = Real::NAN;
                    }
                }
            }
        }
    }
    nodes
}

/// Gives every NaN node φ = ± `band` and every block without nodes its side, spreading from the known nodes
/// to face neighbours until nothing changes (forward and backward sweeps in turn).
fn spread_signs(grid: &mut SparseGrid, stored: &[usize], band: Real) {
    let mut block_side = vec![0i8; grid.table.len()];
    for &b in stored {
        block_side[b] = 2; // stored: sides per node
    }
    let mut forward = true;
    loop {
        let mut changed = false;
        let order: Vec<usize> =
            if forward { (0..grid.table.len()).collect() } else { (0..grid.table.len()).rev().collect() };
        for index in order {
            changed |= if block_side[index] == 2 {
                settle_nodes(grid, &block_side, index, band, forward)
            } else if block_side[index] == 0 {
                settle_block(grid, &mut block_side, index)
            } else {
                false
            };
        }
        forward = !forward;
        if !changed {
            break;
        }
    }
    for (index, side) in block_side.iter().enumerate() {
        match side {
            -1 => grid.table[index] = SOLID,
            1 | 0 => grid.table[index] = FLUID,
            _ => {}
        }
    }
    // Nodes still undecided lie in regions cut off from the surface: fluid.
    grid.values.iter_mut().filter(|n| n.phi.is_nan()).for_each(|n| n.phi = band);
}

/// The side (±1) of node `n` if known: its own sign, or its constant block's.
fn side_of(grid: &SparseGrid, block_side: &[i8], n: [isize; 3]) -> Option<Real> {
    if (0..3).any(|a| n[a] < 0 || n[a] >= grid.nodes[a] as isize) {
        return None;
    }
    let n = n.map(|c| c as usize);
    let index = grid.block_index(n.map(|c| c / BLOCK));
    match block_side[index] {
        2 => {
            let phi = grid.values[grid.table[index] as usize * BLOCK_NODES + SparseGrid::local(n)].phi;
            (!phi.is_nan()).then(|| phi.signum())
        }
        0 => None,
        s => Some(s as Real),
    }
}

const FACES: [[isize; 3]; 6] = [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]];

fn settle_nodes(grid: &mut SparseGrid, block_side: &[i8], index: usize, band: Real, forward: bool) -> bool {
    let b = grid.block_at(index);
    let slot = grid.table[index] as usize;
    let mut changed = false;
    for k in 0..BLOCK_NODES {
        let k = if forward { k } else { BLOCK_NODES - 1 - k };
        if !grid.values[slot * BLOCK_NODES + k].phi.is_nan() {
            continue;
        }
        let l = [k % BLOCK, (k / BLOCK) % BLOCK, k / (BLOCK * BLOCK)];
        let n = [0, 1, 2].map(|a| (b[a] * BLOCK + l[a]) as isize);
        let side = FACES.iter().find_map(|f| side_of(grid, block_side, [n[0] + f[0], n[1] + f[1], n[2] + f[2]]));
        if let Some(s) = side {
            grid.values[slot * BLOCK_NODES + k].phi = s * band;
            changed = true;
        }
    }
    changed
}

fn settle_block(grid: &SparseGrid, block_side: &mut [i8], index: usize) -> bool {
    let b = grid.block_at(index).map(|c| c as isize);
    let last = (BLOCK - 1) as isize;
    for (axis, f) in FACES.iter().enumerate() {
        let neighbour = [b[0] + f[0], b[1] + f[1], b[2] + f[2]];
        if (0..3).any(|a| neighbour[a] < 0 || neighbour[a] >= grid.blocks[a] as isize) {
            continue;
        }
        let ni = grid.block_index(neighbour.map(|c| c as usize));
        let side = match block_side[ni] {
            0 => None,
            2 => {
                // Any known node on the neighbour's face towards this block.
                let a = axis / 2;
                let fixed = if f[a] < 0 { last } else { 0 };
                (0..BLOCK * BLOCK).find_map(|k| {
                    let (u, v) = ((k % BLOCK) as isize, (k / BLOCK) as isize);
                    let mut l = [0; 3];
                    (l[a], l[(a + 1) % 3], l[(a + 2) % 3]) = (fixed, u, v);
                    side_of(grid, block_side, [0, 1, 2].map(|c| neighbour[c] * BLOCK as isize + l[c]))
                })
            }
            s => Some(s as Real),
        };
        if let Some(s) = side {
            block_side[index] = s as i8;
            return true;
        }
    }
    false
}
