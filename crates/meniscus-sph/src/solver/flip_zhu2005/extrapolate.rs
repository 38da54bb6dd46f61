//! Velocity extrapolation: faces without a velocity (in the air, away from every particle) take the mean of
//! their valid face neighbours, one layer per sweep, so particles advected near the surface and the RK2
//! midpoints beyond it read a continuous field. Each sweep reads the previous one only (deterministic).

use super::mac::{FaceField, MacGrid};
use super::solids::GridSolids;
use rayon::prelude::*;

/// Extends `u` from the `valid` faces by `layers` faces, then sets every closed face to the solids' velocity.
pub(crate) fn extrapolate(
    grid: &MacGrid,
    u: &mut FaceField,
    valid: &mut [Vec<bool>; 3],
    layers: usize,
    solids: &GridSolids,
) {
    for (a, valid) in valid.iter_mut().enumerate() {
        let dims = grid.face_dims(a);
        let steps = [
            1isize,
            -1,
            dims[0] as isize,
            -(dims[0] as isize),
            (dims[0] * dims[1]) as isize,
            -((dims[0] * dims[1]) as isize),
        ];
        for _ in 0..layers {
            let (values, ok) = (&u.comp[a], &*valid);
            let updates: Vec<(usize, f32)> = (0..values.len())
                .into_par_iter()
                .filter(|&f| !ok[f])
                .filter_map(|f| {
                    let i = [f % dims[0], (f / dims[0]) % dims[1], f / (dims[0] * dims[1])];
                    let (mut sum, mut count) = (0.0, 0);
                    for (k, &s) in steps.iter().enumerate() {
                        let (axis, up) = (k / 2, k % 2 == 0);
                        if (up && i[axis] + 1 >= dims[axis]) || (!up && i[axis] == 0) {
                            continue;
                        }
                        let g = (f as isize + s) as usize;
                        if ok[g] {
                            sum += values[g];
                            count += 1;
                        }
                    }
                    (count > 0).then(|| (f, sum / count as f32))
                })
                .collect();
            if updates.is_empty() {
                break;
            }
            for (f, v) in updates {
                u.comp[a][f] = v;
                valid[f] = true;
            }
        }
        let open = &solids.open.comp[a];
        let solid = &solids.velocity.comp[a];
        u.comp[a].par_iter_mut().enumerate().for_each(|(f, v)| {
            if open[f] == 0.0 {
                *v = solid[f];
            }
        });
    }
}
