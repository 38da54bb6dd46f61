//! The moving solids on the grid: poses and face velocities at each step (kinematic motions, and the dynamic
//! bodies' rigid-body states), which faces a dynamic body owns, the volume weights of the faces it reaches, and
//! the queries the two-way coupling (`flip_zhu2005/bodies.rs`) and its contacts use.

use super::{GridSolids, NO_BODY, SUB, container_distance};
use crate::boundary::MovingBoundary;
use crate::rigid::{Pose, RigidBody};
use crate::solver::flip_zhu2005::mac::MacGrid;
use crate::{Real, Vec3};
use rayon::prelude::*;

impl GridSolids {
    /// s of the moving (kinematic and dynamic) mesh solids alone at `x` (m; −∞ without any).
    pub(super) fn moving_distance(&self, x: Vec3) -> Real {
        let mut s = Real::NEG_INFINITY;
        for (m, pose) in self.meshes.iter().zip(&self.poses).filter(|(m, _)| !m.fixed()) {
            s = s.max(m.distance(pose.rotation.inverse() * (x - pose.translation)));
        }
        s
    }

    /// Moves the moving solids to time `t` (s): poses (a dynamic body's from its state in `bodies`), open
    /// fractions where a pose changed, and face velocities.
    pub(crate) fn update(&mut self, grid: &MacGrid, t: Real, bodies: &MovingBoundary) {
        if !self.moving {
            return;
        }
        let poses: Vec<Pose> = (0..self.meshes.len())
            .map(|k| match self.meshes[k].dynamic {
                true => bodies.solids.iter().find(|s| s.solid_index == k).map_or(Pose::IDENTITY, |s| s.pose(t)),
                false => self.meshes[k].motion.pose_at(t),
            })
            .collect();
        if poses != self.poses {
            self.poses = poses;
            self.open_fractions(grid);
        }
        self.face_velocities(grid, t, bodies);
    }

    /// The moving solids' velocity on every partly closed face at time `t` (s): that of the solid reaching deepest
    /// over the face, v + ω × (x − c) for a dynamic body of `bodies` (which then owns the face).
    pub(crate) fn face_velocities(&mut self, grid: &MacGrid, t: Real, bodies: &MovingBoundary) {
        let rigid: Vec<Option<RigidBody>> = (0..self.meshes.len())
            .map(|k| match self.meshes[k].dynamic {
                true => bodies.solids.iter().find(|s| s.solid_index == k).and_then(|s| s.body().copied()),
                false => None,
            })
            .collect();
        let any_body = rigid.iter().any(Option::is_some);
        for a in 0..3 {
            let dims = grid.face_dims(a);
            let (meshes, container, poses, rigid) = (&self.meshes, &self.container, &self.poses, &rigid);
            let owner = &mut self.owner[a];
            owner.clear();
            if any_body {
                owner.resize(self.open.comp[a].len(), NO_BODY);
            }
            let velocity = self.velocity.comp[a].par_iter_mut().zip(self.open.comp[a].par_iter());
            let at = move |f: usize, v: &mut Real, open: Real| -> u32 {
                *v = 0.0;
                if open >= 1.0 {
                    return NO_BODY;
                }
                let x = grid.face_position(a, [f % dims[0], (f / dims[0]) % dims[1], f / (dims[0] * dims[1])]);
                // The solid reaching deepest over the face moves it.
                let mut best = (Real::MIN, None);
                for (k, (m, pose)) in meshes.iter().zip(poses).enumerate() {
                    let s = m.distance(pose.rotation.inverse() * (x - pose.translation));
                    if s > best.0 {
                        best = (s, Some(k));
                    }
                }
                let (s, Some(k)) = best else { return NO_BODY };
                if s <= -grid.dx || s < container_distance(container, x) {
                    return NO_BODY;
                }
                match &rigid[k] {
                    Some(body) => {
                        *v = body.point_velocity(x)[a];
                        k as u32
                    }
                    None => {
                        *v = meshes[k].motion.velocity_at(x, t).0[a];
                        NO_BODY
                    }
                }
            };
            if any_body {
                velocity.zip(owner.par_iter_mut()).enumerate().for_each(|(f, ((v, &open), o))| *o = at(f, v, open));
            } else {
                velocity.enumerate().for_each(|(f, (v, &open))| {
                    at(f, v, open);
                });
            }
        }
    }

    /// The face position and the body (index in `meshes`) owning face `f` of axis `a`, if a dynamic one does.
    #[inline]
    pub(crate) fn face_owner(&self, a: usize, f: usize) -> Option<usize> {
        self.owner[a].get(f).filter(|&&o| o != NO_BODY).map(|&o| o as usize)
    }

    /// s of the container and the static solids alone at `x` (m): what the dynamic bodies' contacts push against.
    pub(crate) fn static_distance(&self, x: Vec3) -> Real {
        let fixed = self.meshes.iter().filter(|m| m.fixed()).map(|m| m.distance(x));
        fixed.fold(container_distance(&self.container, x), Real::max)
    }

    /// The weight of face `i` of axis `a` when a dynamic body reaches into its control volume (the cell-sized
    /// box centred on the face) and no other solid does: the open fraction of that volume, from `SUB`³ samples
    /// (Batty, Bertails & Bridson 2007, §5: volume weights, so that the pressure's force on a body varies
    /// continuously with its position; a face's open area would jump as a flat side crosses it). None elsewhere.
    pub(super) fn body_face_weight(&self, grid: &MacGrid, a: usize, i: [usize; 3]) -> Option<Real> {
        if !self.has_bodies() {
            return None;
        }
        let x = grid.face_position(a, i);
        let half_diagonal = 0.5 * 3.0f32.sqrt() * grid.dx;
        let (mut body, mut other) = (Real::NEG_INFINITY, container_distance(&self.container, x));
        for (m, pose) in self.meshes.iter().zip(&self.poses) {
            let s = m.distance(pose.rotation.inverse() * (x - pose.translation));
            if m.dynamic { body = body.max(s) } else { other = other.max(s) }
        }
        if body <= -half_diagonal || other > -half_diagonal {
            return None;
        }
        let h = grid.dx / SUB as Real;
        let corner = x - Vec3::splat(0.5 * grid.dx);
        let mut open = 0;
        for k in 0..SUB * SUB * SUB {
            let q = Vec3::new((k % SUB) as Real, ((k / SUB) % SUB) as Real, (k / (SUB * SUB)) as Real);
            open += usize::from(self.distance(corner + (q + 0.5) * h) <= 0.0);
        }
        Some(open as Real / (SUB * SUB * SUB) as Real)
    }

    /// The world has dynamic bodies.
    pub(crate) fn has_bodies(&self) -> bool {
        self.moved_nodes.is_some()
    }

    /// True when a dynamic body owns some face of cell `i`.
    pub(crate) fn touches_body(&self, grid: &MacGrid, i: usize) -> bool {
        Self::cell_faces(grid, i).into_iter().any(|(a, f, _)| self.face_owner(a, f).is_some())
    }

    /// The face-neighbours of cell `i` across its partly open faces.
    pub(crate) fn open_neighbours(&self, grid: &MacGrid, i: usize) -> impl Iterator<Item = usize> {
        let faces = Self::cell_faces(grid, i);
        let open = faces.map(|(a, f, _)| self.open.comp[a][f] > 0.0);
        faces.into_iter().zip(open).filter(|(_, o)| *o).filter_map(|((_, _, m), _)| m)
    }

    /// Axis, face index and the neighbour's cell index (None beyond the grid) of the six faces of cell `i`.
    fn cell_faces(grid: &MacGrid, i: usize) -> [(usize, usize, Option<usize>); 6] {
        let c = grid.cell_at(i);
        std::array::from_fn(|k| {
            let (a, plus) = (k / 2, k % 2 == 1);
            let d = grid.face_dims(a);
            let lo = c[0] + d[0] * (c[1] + d[1] * c[2]);
            let f = if plus { lo + [1, d[0], d[0] * d[1]][a] } else { lo };
            let x = c[a] as isize + if plus { 1 } else { -1 };
            let m = (x >= 0 && x < grid.n[a] as isize).then(|| {
                let mut m = c;
                m[a] = x as usize;
                grid.cell_index(m)
            });
            (a, f, m)
        })
    }
}
