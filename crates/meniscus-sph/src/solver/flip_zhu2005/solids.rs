//! Solids on the MAC grid: a signed distance s (m, positive inside a solid) on the cell corners from the
//! container box and every `[[solids]]` entry, the open fraction of every face from its four corners (the
//! cut-cell face weights of Batty, Bertails & Bridson 2007), the solids' velocity on the faces, and the
//! projection of particles that ended a step inside a solid back out of it.

use super::mac::{FaceField, MacGrid};
use crate::boundary::mesh_distance::ClosedMesh;
use crate::boundary::volume_map::distance_field::fill_signed_distance;
use crate::boundary::volume_map::grid::SparseGrid;
use crate::config::invalid;
use crate::rigid::Motion;
use crate::{Aabb, ConfigError, Real, Solid, SolidMotion, Vec3};
use rayon::prelude::*;

/// One mesh solid's distance, stored in the frame of its initial placement.
#[derive(Debug, Clone)]
struct MeshDistance {
    grid: SparseGrid,
    /// The grid's box (m); beyond it the solid is `outside_value`.
    lo: Vec3,
    hi: Vec3,
    /// +1: solid inside the mesh; −1: solid outside it (`inside = true`, a container seen from inside).
    sign: Real,
    /// The prescribed motion of a kinematic solid (static: `Motion::Static`).
    motion: Motion,
}

impl MeshDistance {
    fn build(solid: &Solid, key: &str, dx: Real) -> Result<Self, ConfigError> {
        let mesh = solid.world_mesh(0.5 * dx);
        let closed = ClosedMesh::new(&mesh)
            .map_err(|e| invalid(&format!("{key}.mesh"), e, "a closed, consistently wound mesh"))?;
        let band = 3.0 * dx;
        let (lo, hi) = mesh
            .vertices
            .iter()
            .fold((Vec3::splat(Real::MAX), Vec3::splat(Real::MIN)), |(l, h), &v| (l.min(v), h.max(v)));
        let (lo, hi) = (lo - Vec3::splat(band), hi + Vec3::splat(band));
        let mut grid = SparseGrid::covering(lo, hi, dx, band);
        fill_signed_distance(&mut grid, &closed, band);
        let motion = match &solid.motion {
            SolidMotion::Kinematic(m) => m.clone(),
            _ => Motion::Static,
        };
        Ok(Self { grid, lo, hi, sign: if solid.inside { -1.0 } else { 1.0 }, motion })
    }

    /// s at `x` in the initial frame (m, positive in the solid).
    #[inline]
    fn distance(&self, x: Vec3) -> Real {
        if x.cmplt(self.lo).any() || x.cmpgt(self.hi).any() {
            return -self.sign * self.grid.far;
        }
        -self.sign * self.grid.phi_linear(x)
    }
}

/// Distance of `x` into the walls of `container` (m, positive outside the box).
#[inline]
fn container_distance(container: &Aabb, x: Vec3) -> Real {
    (container.min - x).max(x - container.max).max_element()
}

/// The solids of a grid world and their current state on the grid.
#[derive(Debug, Clone)]
pub(crate) struct GridSolids {
    container: Aabb,
    meshes: Vec<MeshDistance>,
    /// s of the static mesh solids at the nodes (m; −1000 Δx without any).
    static_nodes: Vec<Real>,
    /// s of every mesh solid at the nodes, at the current time (m). The container's walls are added exactly
    /// (its distance is a maximum of planes, which trilinear interpolation would round off at edges).
    pub(crate) nodes: Vec<Real>,
    /// Open fraction of every face (1 = all fluid, 0 = inside a solid).
    pub(crate) open: FaceField,
    /// The solids' velocity on every face (m/s); zero without moving solids.
    pub(crate) velocity: FaceField,
    moving: bool,
}

impl GridSolids {
    /// The container walls and `solids` on `grid`. Errors name a mesh that is not closed.
    pub(crate) fn build(grid: &MacGrid, container: Aabb, solids: &[Solid]) -> Result<Self, ConfigError> {
        let meshes = solids
            .iter()
            .enumerate()
            .map(|(k, s)| MeshDistance::build(s, &format!("solids[{k}]"), grid.dx))
            .collect::<Result<Vec<_>, _>>()?;
        let moving = meshes.iter().any(|m| !m.motion.is_static());
        let mut out = Self {
            container,
            meshes,
            static_nodes: Vec::new(),
            nodes: Vec::new(),
            open: FaceField::zeros(grid),
            velocity: FaceField::zeros(grid),
            moving,
        };
        out.static_nodes = out.node_distances(grid, 0.0, true);
        out.nodes = out.static_nodes.clone();
        out.open_fractions(grid);
        Ok(out)
    }

    /// s at every node at time `t` (s): of the static mesh solids (`fixed`), or of every mesh solid.
    fn node_distances(&self, grid: &MacGrid, t: Real, fixed: bool) -> Vec<Real> {
        let d = grid.node_dims();
        let poses: Vec<_> = self.meshes.iter().map(|m| m.motion.pose_at(t)).collect();
        (0..d[0] * d[1] * d[2])
            .into_par_iter()
            .map(|n| {
                let x = grid.node_position([n % d[0], (n / d[0]) % d[1], n / (d[0] * d[1])]);
                let mut s = if fixed { -1.0e3 * grid.dx } else { self.static_nodes[n] };
                for (m, pose) in self.meshes.iter().zip(&poses) {
                    if m.motion.is_static() == fixed {
                        let local = pose.rotation.inverse() * (x - pose.translation);
                        s = s.max(m.distance(local));
                    }
                }
                s
            })
            .collect()
    }

    /// Moves the moving solids to time `t` (s): node distances, open fractions and face velocities.
    pub(crate) fn update(&mut self, grid: &MacGrid, t: Real) {
        if !self.moving {
            return;
        }
        self.nodes = self.node_distances(grid, t, false);
        self.open_fractions(grid);
        for a in 0..3 {
            let dims = grid.face_dims(a);
            let (meshes, container) = (&self.meshes, &self.container);
            let poses: Vec<_> = meshes.iter().map(|m| m.motion.pose_at(t)).collect();
            self.velocity.comp[a].par_iter_mut().zip(self.open.comp[a].par_iter()).enumerate().for_each(
                |(f, (v, &open))| {
                    *v = 0.0;
                    if open >= 1.0 {
                        return;
                    }
                    let x = grid.face_position(a, [f % dims[0], (f / dims[0]) % dims[1], f / (dims[0] * dims[1])]);
                    // The solid reaching deepest over the face moves it.
                    let mut best = (Real::MIN, None);
                    for (m, pose) in meshes.iter().zip(&poses) {
                        let s = m.distance(pose.rotation.inverse() * (x - pose.translation));
                        if s > best.0 {
                            best = (s, Some(m));
                        }
                    }
                    if let (s, Some(m)) = best
                        && s > -grid.dx
                        && s >= container_distance(container, x)
                    {
                        *v = m.motion.velocity_at(x, t).0[a];
                    }
                },
            );
        }
    }

    /// The open fraction of every face from s at its four corners.
    fn open_fractions(&mut self, grid: &MacGrid) {
        let nd = grid.node_dims();
        let node = |v: [usize; 3]| {
            let s = self.nodes[v[0] + nd[0] * (v[1] + nd[1] * v[2])];
            // A face on a container wall is closed however the node positions round (1.2 − 1 ulp is still wall).
            s.max(container_distance(&self.container, grid.node_position(v)) + 1.0e-3 * grid.dx)
        };
        for a in 0..3 {
            let dims = grid.face_dims(a);
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            self.open.comp[a].par_iter_mut().enumerate().for_each(|(f, w)| {
                let i = [f % dims[0], (f / dims[0]) % dims[1], f / (dims[0] * dims[1])];
                let corner = |db: usize, dc: usize| {
                    let mut v = i;
                    v[b] += db;
                    v[c] += dc;
                    node(v)
                };
                // Fluid is where s < 0: the fraction of the face with −s > 0.
                *w = fraction_inside(-corner(0, 0), -corner(1, 0), -corner(1, 1), -corner(0, 1));
            });
        }
    }

    /// True when some face of cell `c` is at least partly open to the fluid (false inside a solid).
    pub(crate) fn cell_is_open(&self, grid: &MacGrid, c: [usize; 3]) -> bool {
        (0..3).any(|a| {
            let d = grid.face_dims(a);
            let lo = c[0] + d[0] * (c[1] + d[1] * c[2]);
            let hi = lo + [1, d[0], d[0] * d[1]][a];
            self.open.comp[a][lo] > 0.0 || self.open.comp[a][hi] > 0.0
        })
    }

    /// s at `x` (m) at the current time: the container exactly, the mesh solids from the nodes (trilinear).
    pub(crate) fn distance(&self, grid: &MacGrid, x: Vec3) -> Real {
        let walls = container_distance(&self.container, x);
        if self.meshes.is_empty() {
            return walls;
        }
        let dims = grid.node_dims();
        let (b, t) = grid.stencil(x, Vec3::ZERO, dims);
        walls.max(super::mac::trilinear(&self.nodes, dims, b, t))
    }

    /// Puts every particle that ended inside a solid back at `margin` (m) from its surface along the distance's
    /// gradient, and removes its velocity into the solid (relative to a moving solid's face velocity). Returns
    /// how many it moved.
    pub(crate) fn push_out(
        &self,
        grid: &MacGrid,
        margin: Real,
        positions: &mut [Vec3],
        velocities: &mut [Vec3],
    ) -> usize {
        positions
            .par_iter_mut()
            .zip(velocities.par_iter_mut())
            .map(|(x, v)| {
                let mut moved = false;
                for _ in 0..3 {
                    let s = self.distance(grid, *x);
                    if s <= if moved { -0.5 * margin } else { 0.0 } {
                        break;
                    }
                    let n = self.gradient(grid, *x);
                    if n == Vec3::ZERO {
                        break;
                    }
                    *x -= (s + margin) * n;
                    let vs = self.velocity.sample(grid, *x);
                    let into = (*v - vs).dot(n);
                    if into > 0.0 {
                        *v -= into * n;
                    }
                    moved = true;
                }
                let inner =
                    Aabb::new(self.container.min + Vec3::splat(margin), self.container.max - Vec3::splat(margin));
                *x = x.clamp(inner.min, inner.max);
                usize::from(moved)
            })
            .sum()
    }

    /// Unit gradient of s at `x` (central differences over a tenth of a cell).
    fn gradient(&self, grid: &MacGrid, x: Vec3) -> Vec3 {
        let h = 0.1 * grid.dx;
        let g = Vec3::new(
            self.distance(grid, x + Vec3::X * h) - self.distance(grid, x - Vec3::X * h),
            self.distance(grid, x + Vec3::Y * h) - self.distance(grid, x - Vec3::Y * h),
            self.distance(grid, x + Vec3::Z * h) - self.distance(grid, x - Vec3::Z * h),
        );
        g.normalize_or_zero()
    }
}

/// The fraction of a square face where the bilinear-free linear interpolant of the corner values (counter-
/// clockwise `a, b, c, d`) is positive: the square split into four triangles about its centre, each exact for
/// a linear function (the cut-cell area fraction of Batty et al. 2007).
pub(crate) fn fraction_inside(a: Real, b: Real, c: Real, d: Real) -> Real {
    let m = 0.25 * (a + b + c + d);
    0.25 * (triangle_fraction(a, b, m)
        + triangle_fraction(b, c, m)
        + triangle_fraction(c, d, m)
        + triangle_fraction(d, a, m))
}

/// The fraction of a triangle where the linear interpolant of its corner values is positive (zero when no corner is).
fn triangle_fraction(a: Real, b: Real, c: Real) -> Real {
    let mut v = [a, b, c];
    v.sort_by(|x, y| y.total_cmp(x));
    let [p, q, r] = v;
    if p <= 0.0 {
        // Nowhere positive: a face lying on a wall (s = 0) is closed.
        0.0
    } else if r >= 0.0 {
        1.0
    } else if q <= 0.0 {
        // Only p positive: a corner triangle.
        p * p / ((p - q) * (p - r))
    } else {
        // Only r negative.
        1.0 - r * r / ((r - p) * (r - q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_fractions_are_exact_for_straight_cuts() {
        assert_eq!(fraction_inside(1.0, 1.0, 1.0, 1.0), 1.0);
        assert_eq!(fraction_inside(-1.0, -1.0, -1.0, -1.0), 0.0);
        // A cut parallel to an edge at a quarter of the face.
        let f = fraction_inside(0.25, -0.75, -0.75, 0.25);
        assert!((f - 0.25).abs() < 1e-6, "{f}");
        let f = fraction_inside(0.5, -0.5, -0.5, 0.5);
        assert!((f - 0.5).abs() < 1e-6, "{f}");
    }

    #[test]
    fn container_walls_close_the_padding_faces() {
        let container = Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.3, 0.2));
        let grid = MacGrid::covering(&container, 0.1);
        let solids = GridSolids::build(&grid, container, &[]).unwrap();
        let d = grid.face_dims(0);
        let at = |i: usize, j: usize, k: usize| solids.open.comp[0][i + d[0] * (j + d[1] * k)];
        // The x faces at the walls (i = 1 and i = 5) are closed, the ones between open.
        assert_eq!(at(1, 2, 1), 0.0);
        assert_eq!(at(5, 2, 1), 0.0);
        // A face touching a wall only at its edge is open (all but the walls' rounding margin).
        assert!(at(3, 2, 1) > 0.99, "{}", at(3, 2, 1));
        // Faces in the padding cells' rows are closed.
        assert_eq!(at(3, 0, 1), 0.0);
    }
}
