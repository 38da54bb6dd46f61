//! Velocity extrapolation: faces without a velocity (in the air, away from every liquid cell) take the mean of
//! their valid face neighbours, one layer per sweep, so particles advected near the surface and the RK2
//! midpoints beyond it read a continuous field. Each sweep visits only the front of faces next to the last
//! layer and reads the previous layer's values only, so the result does not depend on the order or the thread
//! count.

use super::mac::{FaceField, MacGrid};
use super::solids::GridSolids;
use rayon::prelude::*;

/// Extends `u` from the `valid` faces by `layers` faces, removes its flow into the solids on the partly closed
/// faces, then sets every closed face to the solids' velocity.
pub(crate) fn extrapolate(
    grid: &MacGrid,
    u: &mut FaceField,
    valid: &mut [Vec<bool>; 3],
    layers: usize,
    solids: &GridSolids,
) {
    for (a, valid) in valid.iter_mut().enumerate() {
        let dims = grid.face_dims(a);
        let at = |f: usize| [f % dims[0], (f / dims[0]) % dims[1], f / (dims[0] * dims[1])];
        let neighbours_at = |f: usize, i: [usize; 3]| {
            let strides = [1, dims[0], dims[0] * dims[1]];
            let mut out = [usize::MAX; 6];
            for axis in 0..3 {
                if i[axis] + 1 < dims[axis] {
                    out[2 * axis] = f + strides[axis];
                }
                if i[axis] > 0 {
                    out[2 * axis + 1] = f - strides[axis];
                }
            }
            out
        };
        let neighbours = |f: usize| neighbours_at(f, at(f));
        let values = &mut u.comp[a];
        let ok = &*valid;
        // The first front row by row (no division per face), in face order.
        let mut front: Vec<usize> = (0..values.len() / dims[0])
            .into_par_iter()
            .flat_map_iter(|row| {
                let (j, k) = (row % dims[1], row / dims[1]);
                (0..dims[0])
                    .map(move |i| (row * dims[0] + i, [i, j, k]))
                    .filter(|&(f, i)| !ok[f] && neighbours_at(f, i).iter().any(|&g| g != usize::MAX && ok[g]))
            })
            .map(|(f, _)| f)
            .collect();
        let mut seen = vec![false; values.len()];
        for _ in 0..layers {
            if front.is_empty() {
                break;
            }
            let (v, ok) = (&*values, &*valid);
            let means: Vec<f32> = front
                .par_iter()
                .map(|&f| {
                    let (mut sum, mut count) = (0.0, 0);
                    for g in neighbours(f) {
                        if g != usize::MAX && ok[g] {
                            sum += v[g];
                            count += 1;
                        }
                    }
                    sum / count.max(1) as f32
                })
                .collect();
            for (&f, m) in front.iter().zip(means) {
                values[f] = m;
                valid[f] = true;
            }
            let mut next = Vec::new();
            for &f in &front {
                for g in neighbours(f) {
                    if g != usize::MAX && !valid[g] && !seen[g] {
                        seen[g] = true;
                        next.push(g);
                    }
                }
            }
            front = next;
        }
    }
    solids.constrain(grid, u);
    for a in 0..3 {
        let open = &solids.open.comp[a];
        let solid = &solids.velocity.comp[a];
        u.comp[a].par_iter_mut().enumerate().for_each(|(f, v)| {
            if open[f] == 0.0 {
                *v = solid[f];
            }
        });
    }
}
