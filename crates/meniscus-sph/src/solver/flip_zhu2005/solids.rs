//! Solids on the MAC grid: each mesh solid's signed distance s (m, positive inside a solid) on a grid `SUB`
//! times finer than the cells, the container box exactly; the open fraction of every face (the cut-cell face
//! weights of Batty, Bertails & Bridson 2007) integrated over `SUB` × `SUB` sub-squares where a surface comes
//! near the face, so a solid thinner than a cell still closes it; the solids' velocity on the faces; and the
//! markers' paths clipped at the solids' surface, or put back out of a solid that moved over them.

use super::mac::{FaceField, MacGrid};
use crate::boundary::mesh_distance::ClosedMesh;
use crate::boundary::volume_map::distance_field::fill_signed_distance;
use crate::boundary::volume_map::grid::SparseGrid;
use crate::config::invalid;
use crate::rigid::{Motion, Pose};
use crate::{Aabb, ConfigError, Real, Solid, SolidMotion, Vec3};
use rayon::prelude::*;

mod moving;

/// Samples of the mesh solids' distance per cell edge, and sub-squares per face edge near a surface.
pub(crate) const SUB: usize = 4;
/// Depth into a solid (cells) beyond which its stored distance (3 cells deep) has no gradient to follow.
const DEEP: Real = 2.5;

/// One mesh solid's distance, stored in the frame of its initial placement.
#[derive(Debug, Clone)]
struct MeshDistance {
    grid: SparseGrid,
    /// The grid's box (m); beyond it the solid is `outside_value`.
    lo: Vec3,
    hi: Vec3,
    /// +1: solid inside the mesh; −1: solid outside it (`inside = true`, a container seen from inside).
    sign: Real,
    /// The prescribed motion of a kinematic solid (static and dynamic: `Motion::Static`).
    motion: Motion,
    /// A free rigid body: its pose and velocity come from the rigid-body state (`MovingBoundary`).
    dynamic: bool,
    /// The mesh itself, for particles deeper inside than the stored band.
    mesh: ClosedMesh,
}

impl MeshDistance {
    /// The exact distance (closest triangle, pseudonormal sign) on nodes Δx / `SUB` apart within 3 Δx of the
    /// surface, the side only beyond.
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
        let mut grid = SparseGrid::covering(lo, hi, dx / SUB as Real, band);
        fill_signed_distance(&mut grid, &closed, band);
        let motion = match &solid.motion {
            SolidMotion::Kinematic(m) => m.clone(),
            _ => Motion::Static,
        };
        let dynamic = matches!(solid.motion, SolidMotion::Dynamic { .. });
        Ok(Self { grid, lo, hi, sign: if solid.inside { -1.0 } else { 1.0 }, motion, dynamic, mesh: closed })
    }

    /// Never moves (neither kinematic nor dynamic).
    #[inline]
    fn fixed(&self) -> bool {
        !self.dynamic && self.motion.is_static()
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
    /// Every mesh's current placement (the identity for static ones).
    poses: Vec<Pose>,
    /// s at the cell corners at the current time (m): with the container's walls, and of the mesh solids alone.
    nodes: Vec<[Real; 2]>,
    /// Open fraction of every face (1 = all fluid, 0 = inside a solid).
    pub(crate) open: FaceField,
    /// The solids' velocity on every face (m/s); zero without moving solids.
    pub(crate) velocity: FaceField,
    /// Open fraction of every cell's volume.
    pub(crate) volume: Vec<Real>,
    /// Per cell, which of its six neighbours are closed (no open volume): bit 2a towards −a, bit 2a + 1 towards
    /// +a (none beyond the grid), for the marker fraction's fold at walls (`transfer.rs`).
    pub(crate) closed_sides: Vec<u8>,
    /// Per face, the index in `meshes` of the dynamic body whose velocity it took (`NO_BODY` for none); empty
    /// without dynamic bodies.
    pub(crate) owner: [Vec<u32>; 3],
    moving: bool,
    /// With dynamic bodies: the moving meshes' s at the nodes for the last poses (m), so that only the faces
    /// and cells a moving mesh comes near are computed again ([`Self::open_fractions`]).
    moved_nodes: Option<Vec<Real>>,
}

/// No dynamic body owns the face.
pub(crate) const NO_BODY: u32 = u32::MAX;

impl GridSolids {
    /// The container walls and `solids` on `grid`. Errors name a mesh that is not closed.
    pub(crate) fn build(grid: &MacGrid, container: Aabb, solids: &[Solid]) -> Result<Self, ConfigError> {
        let meshes = solids
            .iter()
            .enumerate()
            .map(|(k, s)| MeshDistance::build(s, &format!("solids[{k}]"), grid.dx))
            .collect::<Result<Vec<_>, _>>()?;
        let moving = meshes.iter().any(|m| !m.fixed());
        let poses = vec![Pose::IDENTITY; meshes.len()];
        let mut out = Self {
            container,
            meshes,
            poses,
            nodes: Vec::new(),
            open: FaceField::zeros(grid),
            velocity: FaceField::zeros(grid),
            volume: Vec::new(),
            closed_sides: Vec::new(),
            owner: [Vec::new(), Vec::new(), Vec::new()],
            moving,
            moved_nodes: None,
        };
        if solids.iter().any(|s| matches!(s.motion, SolidMotion::Dynamic { .. })) {
            out.moved_nodes = Some(Vec::new());
        }
        out.open_fractions(grid);
        Ok(out)
    }

    /// s at `x` (m) at the current time: the container's walls exactly, the mesh solids from their fine grids.
    pub(crate) fn distance(&self, x: Vec3) -> Real {
        container_distance(&self.container, x).max(self.mesh_distance(x))
    }

    /// s of the mesh solids alone at `x` (m; −∞ without any).
    fn mesh_distance(&self, x: Vec3) -> Real {
        let mut s = Real::NEG_INFINITY;
        for (m, pose) in self.meshes.iter().zip(&self.poses) {
            let local = if m.fixed() { x } else { pose.rotation.inverse() * (x - pose.translation) };
            s = s.max(m.distance(local));
        }
        s
    }

    /// s for the face fractions: a face on a container wall is closed however the positions round (1.2 − 1 ulp
    /// is still wall).
    #[inline]
    fn face_distance(&self, grid: &MacGrid, x: Vec3) -> Real {
        self.distance(x).max(container_distance(&self.container, x) + 1.0e-3 * grid.dx)
    }

    /// s at the nodes, then the open fraction of every face: from its four corners where one of them is farther
    /// than the face's diagonal from every surface (the face is then all on its side), else integrated over
    /// `SUB` × `SUB` sub-squares; near a mesh solid, at most the share of its flux lines no thin solid cuts.
    /// With dynamic bodies, a face or cell whose lower corner is more than `reach` + Δx/2 outside (or inside)
    /// the moving meshes both before and after the move keeps its value: every point its value depends on
    /// lies within `reach` of that corner, where the moving meshes then stay Δx/2 from their surface (s is a
    /// distance, clamped at 3 Δx), so they change neither a sign nor the max near another surface.
    fn open_fractions(&mut self, grid: &MacGrid) {
        let nd = grid.node_dims();
        let at = |n: usize| grid.node_position([n % nd[0], (n / nd[0]) % nd[1], n / (nd[0] * nd[1])]);
        self.nodes = (0..nd[0] * nd[1] * nd[2])
            .into_par_iter()
            .map(|n| [self.face_distance(grid, at(n)), self.mesh_distance(at(n))])
            .collect();
        // The farthest point of the two cells beside a face from the face's nearest corner.
        let reach = 3.0f32.sqrt() * grid.dx;
        let previous = self.moved_nodes.take();
        if previous.is_some() {
            self.moved_nodes =
                Some((0..self.nodes.len()).into_par_iter().map(|n| self.moving_distance(at(n))).collect());
        }
        let clear = reach + 0.5 * grid.dx;
        let keep = |n: usize| match (&previous, &self.moved_nodes) {
            (Some(old), Some(new)) if !old.is_empty() => {
                let (p, q) = (old[n], new[n]);
                (p <= -clear && q <= -clear) || (p >= clear && q >= clear)
            }
            _ => false,
        };
        let mut open = std::mem::take(&mut self.open);
        let far = std::f32::consts::SQRT_2 * grid.dx;
        for (a, comp) in open.comp.iter_mut().enumerate() {
            let dims = grid.face_dims(a);
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let this = &*self;
            comp.par_iter_mut().enumerate().for_each(|(f, w)| {
                let i = [f % dims[0], (f / dims[0]) % dims[1], f / (dims[0] * dims[1])];
                if keep(i[0] + nd[0] * (i[1] + nd[1] * i[2])) {
                    return;
                }
                let corner = |db: usize, dc: usize| {
                    let mut v = i;
                    v[b] += db;
                    v[c] += dc;
                    this.nodes[v[0] + nd[0] * (v[1] + nd[1] * v[2])]
                };
                let n = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                let s = n.map(|v| v[0]);
                if let Some(volume) = this.body_face_weight(grid, a, i) {
                    *w = volume;
                    return;
                }
                // Fluid is where s < 0: the fraction of the face with −s > 0.
                *w = if s.iter().any(|v| v.abs() >= far) {
                    fraction_inside(-s[0], -s[1], -s[2], -s[3])
                } else {
                    this.sub_sampled_fraction(grid, grid.node_position(i), b, c)
                };
                if *w > 0.0 && n.iter().all(|v| v[1].abs() < reach) {
                    *w = w.min(this.unblocked_lines(grid, grid.node_position(i), a, b, c));
                }
            });
        }
        self.open = open;
        let mut volume = std::mem::take(&mut self.volume);
        volume.resize(grid.cells(), 0.0);
        volume.par_iter_mut().enumerate().for_each(|(i, v)| {
            let c = grid.cell_at(i);
            if !keep(c[0] + nd[0] * (c[1] + nd[1] * c[2])) {
                *v = self.open_volume(grid, c);
            }
        });
        self.volume = volume;
        self.closed_sides = closed_sides(grid, &self.volume);
    }

    /// The open fraction of cell `c`'s volume: from a corner farther than the cell's diagonal from every
    /// surface, else the share of its `SUB`³ sub-cell centres outside every solid.
    fn open_volume(&self, grid: &MacGrid, c: [usize; 3]) -> Real {
        let nd = grid.node_dims();
        let corner = self.nodes[c[0] + nd[0] * (c[1] + nd[1] * c[2])][0];
        if corner.abs() >= 3.0f32.sqrt() * grid.dx {
            return if corner < 0.0 { 1.0 } else { 0.0 };
        }
        let (x0, h) = (grid.node_position(c), grid.dx / SUB as Real);
        let mut open = 0;
        for k in 0..SUB * SUB * SUB {
            let q = Vec3::new((k % SUB) as Real, ((k / SUB) % SUB) as Real, (k / (SUB * SUB)) as Real);
            open += usize::from(self.distance(x0 + (q + 0.5) * h) <= 0.0);
        }
        open as Real / (SUB * SUB * SUB) as Real
    }

    /// The marker fraction `fraction` of cell `c` as a fraction of the cell's open volume: ½ on a flat
    /// surface beside a wall that cuts the cell (min 1 % open volume).
    #[inline]
    pub(crate) fn liquid_fraction(&self, fraction: &[Real], c: usize) -> Real {
        fraction[c] / self.volume[c].max(0.01)
    }

    /// The open fraction of the face with lower corner `x0` spanning axes `b` and `c`, from `SUB` × `SUB`
    /// sub-squares (each exact for a linear s).
    fn sub_sampled_fraction(&self, grid: &MacGrid, x0: Vec3, b: usize, c: usize) -> Real {
        let h = grid.dx / SUB as Real;
        let mut s = [[0.0; SUB + 1]; SUB + 1];
        for (j, row) in s.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                let mut x = x0;
                x[b] += j as Real * h;
                x[c] += k as Real * h;
                *v = -self.face_distance(grid, x);
            }
        }
        let mut sum = 0.0;
        for j in 0..SUB {
            for k in 0..SUB {
                sum += fraction_inside(s[j][k], s[j + 1][k], s[j + 1][k + 1], s[j][k + 1]);
            }
        }
        sum / (SUB * SUB) as Real
    }

    /// The share of the `SUB` × `SUB` lines along axis `a` through the face with lower corner `x0` (spanning
    /// `b` and `c`), each across both cells beside it, that no solid cuts with fluid on both of its sides: a solid
    /// thinner than a cell that lies between two faces still closes them (the face fractions alone miss it).
    fn unblocked_lines(&self, grid: &MacGrid, x0: Vec3, a: usize, b: usize, c: usize) -> Real {
        let h = grid.dx / SUB as Real;
        let samples = 4 * SUB;
        let (step, trace) = (2.0 * grid.dx / samples as Real, self.moved_nodes.is_some());
        let mut open = 0;
        for j in 0..SUB {
            for k in 0..SUB {
                let mut x = x0;
                x[b] += (j as Real + 0.5) * h;
                x[c] += (k as Real + 0.5) * h;
                // Fluid, then solid, then fluid again along the line.
                let (mut fluid, mut solid, mut blocked) = (false, false, false);
                let mut q = 0;
                while q <= samples {
                    let mut p = x;
                    p[a] += (q as Real / samples as Real * 2.0 - 1.0) * grid.dx;
                    let s = self.distance(p);
                    if s > 0.0 {
                        solid |= fluid;
                    } else if solid {
                        blocked = true;
                        break;
                    } else {
                        fluid = true;
                    }
                    // With dynamic bodies, the samples closer than |s| / 2 have the same side (s is a distance):
                    // skipping them changes nothing above.
                    q += if trace { ((0.5 * s.abs() / step) as usize).max(1) } else { 1 };
                }
                open += usize::from(!blocked);
            }
        }
        open as Real / (SUB * SUB) as Real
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
                    let s = self.distance(*x);
                    if s <= if moved { -0.5 * margin } else { 0.0 } {
                        break;
                    }
                    let n = if s < DEEP * grid.dx { self.gradient(grid, *x) } else { Vec3::ZERO };
                    let (to, n) =
                        if n == Vec3::ZERO { self.nearest_exit(*x, margin) } else { (*x - (s + margin) * n, n) };
                    if n == Vec3::ZERO {
                        break;
                    }
                    *x = to;
                    self.stop_into(grid, *x, n, v);
                    moved = true;
                }
                let inner =
                    Aabb::new(self.container.min + Vec3::splat(margin), self.container.max - Vec3::splat(margin));
                *x = x.clamp(inner.min, inner.max);
                usize::from(moved)
            })
            .sum()
    }

    /// For a particle at `x` deeper in a mesh solid than its stored band (no gradient there): the point `margin`
    /// (m) beyond the solid's closest surface point, and the direction into the solid (zero when none is found).
    fn nearest_exit(&self, x: Vec3, margin: Real) -> (Vec3, Vec3) {
        let deepest = self.meshes.iter().zip(&self.poses).max_by(|(a, pa), (b, pb)| {
            a.distance(pa.rotation.inverse() * (x - pa.translation))
                .total_cmp(&b.distance(pb.rotation.inverse() * (x - pb.translation)))
        });
        let Some((m, pose)) = deepest else { return (x, Vec3::ZERO) };
        let local = pose.rotation.inverse() * (x - pose.translation);
        if m.distance(local) <= container_distance(&self.container, x) {
            return (x, Vec3::ZERO);
        }
        let q = pose.apply(m.mesh.closest_point_to(local));
        let out = (q - x).normalize_or_zero();
        (q + margin * out, -out)
    }

    /// Moves every particle whose straight path from `starts` to `positions` enters a solid back to just past
    /// the first crossing of the surface on its path, where [`Self::push_out`] then puts it out on the side it
    /// came from: no step carries a particle through a solid thinner than its path. Paths are sampled every
    /// Δx / (2 `SUB`), finer than the thinnest solid the distance grid resolves. A particle that starts inside
    /// (a moving solid came over it) is left to [`Self::push_out`]. Returns how many it moved.
    pub(crate) fn clip_paths(&self, grid: &MacGrid, starts: &[Vec3], positions: &mut [Vec3]) -> usize {
        let h = 0.5 * grid.dx / SUB as Real;
        positions
            .par_iter_mut()
            .zip(starts.par_iter())
            .map(|(x, &x0)| {
                let d = *x - x0;
                let len = d.length();
                let s0 = self.distance(x0);
                // s is a distance: no surface within |s0| of the start.
                if s0 > 0.0 || s0 < -(len + h) {
                    return 0;
                }
                let steps = (len / h).ceil().max(1.0) as usize;
                let at = |k: usize| k as Real / steps as Real;
                let Some(k) = (1..=steps).find(|&k| self.distance(x0 + d * at(k)) > 0.0) else {
                    return 0;
                };
                // Bisection between the last sample outside and the first inside.
                let (mut lo, mut hi) = (at(k - 1), at(k));
                for _ in 0..6 {
                    let mid = 0.5 * (lo + hi);
                    if self.distance(x0 + d * mid) > 0.0 { hi = mid } else { lo = mid }
                }
                *x = x0 + d * hi;
                1
            })
            .sum()
    }

    /// Removes the part of `v` moving into the solid along `n` (the gradient of s, into the solid) relative
    /// to the solids' face velocity at `x`.
    #[inline]
    fn stop_into(&self, grid: &MacGrid, x: Vec3, n: Vec3, v: &mut Vec3) {
        let into = (*v - self.velocity.sample(grid, x)).dot(n);
        if into > 0.0 {
            *v -= into * n;
        }
    }

    /// Removes the flow into the solids from the extrapolated velocity `u`: on every partly closed face whose
    /// centre lies inside a solid, the normal part of u relative to the solids' velocity (the velocity
    /// constraint of Batty, Bertails & Bridson 2007, §5). Markers beside a wall then read no velocity into it.
    pub(crate) fn constrain(&self, grid: &MacGrid, u: &mut FaceField) {
        let mut fixed = [Vec::new(), Vec::new(), Vec::new()];
        for (a, out) in fixed.iter_mut().enumerate() {
            let dims = grid.face_dims(a);
            let open = &self.open.comp[a];
            let field = &*u;
            *out = (0..open.len())
                .into_par_iter()
                .filter(|&f| open[f] > 0.0 && open[f] < 1.0)
                .filter_map(|f| {
                    let x = grid.face_position(a, [f % dims[0], (f / dims[0]) % dims[1], f / (dims[0] * dims[1])]);
                    if self.distance(x) <= 0.0 {
                        return None;
                    }
                    let n = self.gradient(grid, x);
                    let mut v = field.sample(grid, x);
                    self.stop_into(grid, x, n, &mut v);
                    Some((f, v[a]))
                })
                .collect();
        }
        for (a, list) in fixed.iter().enumerate() {
            for &(f, value) in list {
                u.comp[a][f] = value;
            }
        }
    }

    /// Unit gradient of s at `x` (central differences over a tenth of a cell).
    fn gradient(&self, grid: &MacGrid, x: Vec3) -> Vec3 {
        let h = 0.1 * grid.dx;
        let g = Vec3::new(
            self.distance(x + Vec3::X * h) - self.distance(x - Vec3::X * h),
            self.distance(x + Vec3::Y * h) - self.distance(x - Vec3::Y * h),
            self.distance(x + Vec3::Z * h) - self.distance(x - Vec3::Z * h),
        );
        g.normalize_or_zero()
    }
}

/// [`GridSolids::closed_sides`] from the cells' open volumes.
fn closed_sides(grid: &MacGrid, volume: &[Real]) -> Vec<u8> {
    (0..volume.len())
        .into_par_iter()
        .map(|i| {
            let c = grid.cell_at(i);
            let mut sides = 0u8;
            for a in 0..3 {
                for (bit, step) in [(2 * a, -1isize), (2 * a + 1, 1)] {
                    let x = c[a] as isize + step;
                    if x < 0 || x >= grid.n[a] as isize {
                        continue;
                    }
                    let mut nb = c;
                    nb[a] = x as usize;
                    if volume[grid.cell_index(nb)] == 0.0 {
                        sides |= 1 << bit;
                    }
                }
            }
            sides
        })
        .collect()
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
