//! Tabulated fluid→wall sums of the container walls: the exact lattice query replaced by a table look-up away
//! from the container's corners.
//!
//! Idea. The walls are a regular lattice whose spacing along a face (≤ 1.5 r) is far below the kernel support
//! h = 4 r, and their Akinci volumes (`akinci2012.rs`, eq. 4) are the same for every wall particle whose own
//! support sees only its face. For a fluid particle whose support reaches only such particles of ONE face, every
//! wall sum the solver needs is then, up to the lattice's in-plane noise, a function of the signed distance d
//! (m, positive inside) of the particle from the face plane alone:
//!
//! - S(d) = Σᵦ ψᵦ W(x − xᵦ) (kg/m³), the walls' share of the density (Akinci 2012, eq. 6);
//! - G(d) = Σᵦ ψᵦ ∇W(x − xᵦ) (kg/m⁴), along the face normal (the in-plane parts cancel);
//! - c(d), the number of wall neighbours (only compared with a threshold by the divergence solve);
//! - the friction sum F = Σᵦ ψᵦ βᵢᵦ (v·xᵢᵦ)/(|xᵢᵦ|² + ε h²) ∇W(xᵢᵦ) (kg/(s m⁴), Koschier et al. 2019, Sec. 5.1,
//!   with the no-slip velocities of Morris et al. 1997, [`super::morris`]; βᵢᵦ depends on the distances only):
//!   ∇W(x) ∥ x, so F = M v with the symmetric M = Σᵦ ψᵦ βᵢᵦ xᵢᵦ ∇W(xᵢᵦ)ᵀ / (|xᵢᵦ|² + ε h²), which
//!   after in-plane averaging is diagonal in the face frame (normal and two tangential entries).
//!
//! Near one of the twelve edges (two faces within reach, or one face whose wall particles near the other have
//! different volumes) the same sums are functions of the two distances (d₁, d₂), with M gaining the one
//! off-diagonal entry of the two normals. The tables are sampled when the world is built, from the ACTUAL
//! lattice and ψ: each entry is the exact lattice query at reference points with those distances, near the
//! middle of the face (edge) and clear of static solids, averaged over offsets spanning one lattice cell in the
//! free direction(s). Only the low faces and their edges are sampled: the lattice is mirror-symmetric about the
//! container's mid-planes. Look-ups interpolate linearly (faces, spacing h/256) or bilinearly (edges, spacing
//! h/128 within a face's reach, h/32 beyond).
//!
//! Which table: ψᵦ differs from the face value only for wall particles within h of another face's particles
//! (or of the lattice's irregular rows beyond the faces), so a fluid particle farther than about 1.8 h from
//! every other face sees only face-value ψ; `far` = 2.05 h. (Because W is small near the edge of its support,
//! the difference is negligible sooner: measured with the tests below, a face table from 1.5 h on is as accurate
//! as the interpolation, 1e-5 ρ₀ in S; from 1.25 h 2.7e-5 ρ₀, from h 3.6e-4 ρ₀. But with 1.5 h the hydrostatic
//! test's fitted dp/dd came out 0.986, outside its 1 %: more particles then lose the lattice's ripple along the
//! nearer wall too, and the tank settles differently; not investigated further.) Particles within `far` of
//! three faces (the corners), deeper than half a first-layer depth beyond a face, or within 2.1 h of a static
//! solid's box (its particles change the walls' ψ near it) take the exact query; so does every query if the
//! container is narrower than 2 `far` (4.1 h) plus two lattice cells.
//!
//! Measured accuracy (tests at the end of this file): against the exact query averaged over one lattice cell,
//! faces agree to 1e-5 ρ₀ in S and 1.2e-4 of max |G|, edges to 5e-5 ρ₀ and 3.3e-4; against the exact query at
//! the point itself they differ by the lattice's in-plane ripple, up to 1.7e-3 ρ₀ in S, 1.3 % of max |G| and
//! 5.3 % of max |F| at the face (the exact sums ripple by that much as a particle slides along the wall).

use super::wall_lattice::WallLattice;
use crate::kernels::CubicSpline;
use crate::{Aabb, Real, Vec3};
use glam::Mat3;
use rayon::prelude::*;

/// ε of the viscosity and friction denominators |xᵢⱼ|² + ε h² (dimensionless; Koschier et al. 2019, Sec. 5.1).
pub const FRICTION_EPS: Real = 0.01;

/// Face-table samples per support radius.
const FACE_SAMPLES_PER_H: Real = 256.0;
/// Edge-table samples per support radius (per axis) within a face's reach, and beyond it (where only the
/// other face's ψ changes, slowly).
const EDGE_SAMPLES_PER_H: Real = 128.0;
const EDGE_FAR_SAMPLES_PER_H: Real = 32.0;
/// Reference points per lattice cell and free axis, averaged into each entry.
const OFFSETS: usize = 4;

/// The sums of the density pass over the static boundary particles near one point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct WallSums {
    /// Σᵦ ψᵦ Wᵢᵦ (kg/m³).
    pub density: Real,
    /// Σᵦ ψᵦ ∇Wᵢᵦ (kg/m⁴).
    pub grad: Vec3,
    /// Number of boundary neighbours (from a table: rounded, the value in the middle of the face or edge).
    pub count: u32,
}

/// Where a point's wall sums come from (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallRegion {
    /// No wall particle within the support.
    Clear,
    /// A face table.
    Face,
    /// An edge table.
    Edge,
    /// The exact lattice query.
    Exact,
}

/// One table entry: the sums at one distance (pair), in world axes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Entry {
    density: Real,
    count: Real,
    grad: Vec3,
    /// Diagonal of the friction matrix M (kg/m⁵; M v is the friction sum in kg/(s m⁴)).
    m_diag: Vec3,
    /// M's entry of the edge's two normal axes (zero for faces).
    m_off: Real,
}

impl Entry {
    fn scaled(self, w: Real) -> Self {
        Self {
            density: w * self.density,
            count: w * self.count,
            grad: w * self.grad,
            m_diag: w * self.m_diag,
            m_off: w * self.m_off,
        }
    }

    fn plus(self, o: Self) -> Self {
        Self {
            density: self.density + o.density,
            count: self.count + o.count,
            grad: self.grad + o.grad,
            m_diag: self.m_diag + o.m_diag,
            m_off: self.m_off + o.m_off,
        }
    }

    fn lerp(self, o: Self, t: Real) -> Self {
        self.scaled(1.0 - t).plus(o.scaled(t))
    }
}

/// A face (one distance) or an edge (two) with its samples.
#[derive(Debug, Clone, PartialEq)]
struct Feature {
    /// The normal axes (faces: both the same).
    axes: [usize; 2],
    /// Samples: faces by distance, edges row-major (first distance outer).
    entries: Vec<Entry>,
}

/// The face and edge tables of one container's wall lattice, for one kernel.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WallTables {
    h: Real,
    container: Aabb,
    /// Distance of the first sample (m, negative: beyond the face).
    start: Real,
    /// Beyond this distance (m) from a face none of its particles is within h.
    reach: Real,
    /// Faces farther than this (m) do not change the sums (see the module doc).
    far: Real,
    face_inv_step: Real,
    face_len: usize,
    /// Edge samples: spacing 1/`edge_inv_step` up to `edge_knee` (m, sample `edge_fine`), 1/`edge_far_inv_step`
    /// beyond; `edge_len` per axis.
    edge_inv_step: Real,
    edge_far_inv_step: Real,
    edge_fine: usize,
    edge_knee: Real,
    edge_len: usize,
    /// The low faces, by axis.
    faces: Vec<Feature>,
    /// The edges of two low faces, by pair: (x, y), (x, z), (y, z).
    edges: Vec<Feature>,
    /// Boxes (m) within which the exact query is used (near static solids).
    excluded: Vec<Aabb>,
    /// Periodic axes: no faces across them.
    open: [bool; 3],
}

/// The exact wall sums at `p` (m) from the lattice, with M's `(a, b)` entry.
fn exact_entry(lattice: &WallLattice, kernel: &CubicSpline, p: Vec3, [a, b]: [usize; 2]) -> Entry {
    let h = kernel.support();
    let eps = FRICTION_EPS * h * h;
    let mut e = Entry::default();
    let mut m = Mat3::ZERO;
    lattice.for_each_within(p, h, |psi, xb| {
        let x = p - xb;
        let (w, g) = kernel.w_and_grad(x);
        e.density += psi * w;
        e.grad += psi * g;
        e.count += 1.0;
        // The no-slip factor β of Morris et al. 1997 ([`super::morris`]) is part of the friction matrix.
        let c = psi * super::morris::beta(p, xb, lattice.frame_of(xb)) / (x.length_squared() + eps);
        m += Mat3::from_cols(g * (c * x.x), g * (c * x.y), g * (c * x.z));
    });
    e.m_diag = Vec3::new(m.x_axis.x, m.y_axis.y, m.z_axis.z);
    if a != b {
        e.m_off = 0.5 * (m.col(b)[a] + m.col(a)[b]);
    }
    e
}

impl WallTables {
    /// Samples the tables of `lattice` (with its ψ set) for `kernel`; `solids` are the static solids' boxes (m),
    /// near which the exact query is kept. None when the container is too narrow or the lattice has no layers.
    pub(crate) fn build(lattice: &WallLattice, kernel: &CubicSpline, solids: &[Aabb]) -> Option<Self> {
        let h = kernel.support();
        let container = lattice.container();
        let depth = lattice.first_depth();
        // Where the other faces stop mattering (see the module doc).
        let far = 2.05 * h;
        let spacing = lattice.inside_spacing();
        let open = lattice.periodic();
        let narrowest = (0..3).filter(|&a| !open[a]).map(|a| container.size()[a] - 2.0 * spacing[a]).reduce(Real::min);
        if !depth.is_finite() || depth <= 0.0 || depth >= h || narrowest.is_none_or(|w| w < 2.0 * far) {
            return None;
        }
        let (start, reach) = (-0.5 * depth, h - depth);
        let face_inv_step = FACE_SAMPLES_PER_H / h;
        let face_len = ((reach - start) * face_inv_step).ceil() as usize + 2;
        let (edge_inv_step, edge_far_inv_step) = (EDGE_SAMPLES_PER_H / h, EDGE_FAR_SAMPLES_PER_H / h);
        let edge_fine = ((reach - start) * edge_inv_step).ceil() as usize;
        let edge_knee = start + edge_fine as Real / edge_inv_step;
        let edge_len = edge_fine + ((far - edge_knee) * edge_far_inv_step).ceil() as usize + 2;
        let mut t = Self {
            h,
            container,
            start,
            reach,
            far,
            face_inv_step,
            face_len,
            edge_inv_step,
            edge_far_inv_step,
            edge_fine,
            edge_knee,
            edge_len,
            faces: Vec::new(),
            edges: Vec::new(),
            excluded: solids.iter().map(|b| b.expanded(2.0 * h + 0.1 * h)).collect(),
            open,
        };
        // The lattice is mirror-symmetric about the container's mid-planes: only the low faces and the edges of
        // two low faces are sampled; the others are their mirror images (see [`Self::entry`]).
        t.faces = (0..3).map(|axis| t.sample_face(lattice, kernel, axis, 0, spacing)).collect();
        t.edges = (0..3).map(|pair| t.sample_edge(lattice, kernel, 4 * pair, spacing)).collect();
        Some(t)
    }

    /// The support radius (m) the tables were made for.
    pub(crate) fn support(&self) -> Real {
        self.h
    }

    /// The point at distance `d` (m) inside the face `side` of `axis`, other coordinates from `p`.
    fn at_distance(&self, mut p: Vec3, axis: usize, side: usize, d: Real) -> Vec3 {
        p[axis] = if side == 0 { self.container.min[axis] + d } else { self.container.max[axis] - d };
        p
    }

    /// A base point for sampling a feature with normal axes `normals` (axis, side): its reference points (the
    /// base plus up to one lattice cell along the `free` axes, any distance up to `far` from the faces) must be
    /// at least `far` from the other faces and clear of the boxes around static solids (whose particles change
    /// the walls' ψ). Near the container's centre if that works, else the first clear point of a coarse scan;
    /// None if there is none (the feature then keeps the exact query).
    fn reference(&self, normals: &[(usize, usize)], free: &[usize], spacing: Vec3) -> Option<Vec3> {
        const SCAN: usize = 8;
        let (lo, hi) = (self.container.min, self.container.max);
        let order: Vec<usize> = std::iter::once(SCAN / 2).chain((0..=SCAN).filter(|&t| t != SCAN / 2)).collect();
        let candidates = order.len().pow(free.len() as u32);
        (0..candidates).find_map(|k| {
            let (mut base, mut rest) = (self.container.center(), k);
            let (mut min, mut max) = (lo, hi);
            for &a in free {
                let t = order[rest % order.len()] as Real / SCAN as Real;
                rest /= order.len();
                let span = hi[a] - lo[a] - 2.0 * (self.far + spacing[a]);
                base[a] += (t - 0.5) * span.max(0.0);
                (min[a], max[a]) = (base[a], base[a] + spacing[a]);
            }
            for &(a, side) in normals {
                (min[a], max[a]) = if side == 0 {
                    (lo[a] + self.start, lo[a] + self.far)
                } else {
                    (hi[a] - self.far, hi[a] - self.start)
                };
            }
            let clear = self.excluded.iter().all(|b| b.min.cmpgt(max).any() || b.max.cmplt(min).any());
            clear.then_some(base)
        })
    }

    /// Mean of `f` over the reference points from `base`: `OFFSETS` per lattice cell along each `free` axis.
    fn averaged(&self, base: Vec3, free: &[usize], spacing: Vec3, f: impl Fn(Vec3) -> Entry) -> Entry {
        let n = OFFSETS.pow(free.len() as u32);
        let mut sum = Entry::default();
        for k in 0..n {
            let mut p = base;
            let mut rest = k;
            for &a in free {
                p[a] += (rest % OFFSETS) as Real / OFFSETS as Real * spacing[a];
                rest /= OFFSETS;
            }
            sum = sum.plus(f(p));
        }
        sum.scaled(1.0 / n as Real)
    }

    /// The low (`side` 0) or high face of `axis`; no entries if no reference point is clear of the solids.
    fn sample_face(
        &self,
        lattice: &WallLattice,
        kernel: &CubicSpline,
        axis: usize,
        side: usize,
        spacing: Vec3,
    ) -> Feature {
        let free: Vec<usize> = (0..3).filter(|&a| a != axis).collect();
        let Some(base) = self.reference(&[(axis, side)], &free, spacing) else {
            return Feature { axes: [axis, axis], entries: Vec::new() };
        };
        let entries = (0..self.face_len)
            .into_par_iter()
            .map(|i| {
                let d = self.start + i as Real / self.face_inv_step;
                self.averaged(base, &free, spacing, |p| {
                    exact_entry(lattice, kernel, self.at_distance(p, axis, side, d), [axis, axis])
                })
            })
            .collect();
        Feature { axes: [axis, axis], entries }
    }

    /// Edge `k` (index as in [`Self::locate`]); no entries if no reference point is clear of the solids.
    fn sample_edge(&self, lattice: &WallLattice, kernel: &CubicSpline, k: usize, spacing: Vec3) -> Feature {
        let [a, b] = [[0, 1], [0, 2], [1, 2]][k / 4];
        let (sa, sb) = (k / 2 % 2, k % 2);
        let free = [3 - a - b];
        let Some(base) = self.reference(&[(a, sa), (b, sb)], &free, spacing) else {
            return Feature { axes: [a, b], entries: Vec::new() };
        };
        let n = self.edge_len;
        let entries = (0..n * n)
            .into_par_iter()
            .map(|ij| {
                let (da, db) = (self.edge_distance(ij / n), self.edge_distance(ij % n));
                self.averaged(base, &free, spacing, |p| {
                    let p = self.at_distance(self.at_distance(p, a, sa, da), b, sb, db);
                    exact_entry(lattice, kernel, p, [a, b])
                })
            })
            .collect();
        Feature { axes: [a, b], entries }
    }

    /// The distance (m) of edge sample `i`.
    fn edge_distance(&self, i: usize) -> Real {
        if i <= self.edge_fine {
            self.start + i as Real / self.edge_inv_step
        } else {
            self.edge_knee + (i - self.edge_fine) as Real / self.edge_far_inv_step
        }
    }

    /// The (fractional) edge sample at distance `d` (m).
    #[inline]
    fn edge_sample(&self, d: Real) -> Real {
        if d <= self.edge_knee {
            (d - self.start) * self.edge_inv_step
        } else {
            self.edge_fine as Real + (d - self.edge_knee) * self.edge_far_inv_step
        }
    }

    /// Which table serves `p` (m), with the feature (faces `2 · axis + side`, edges `4 · pair + 2 · side₁ +
    /// side₂`, pairs (x, y), (x, z), (y, z), side 0 the low face) and its distances (m).
    #[inline]
    fn locate(&self, p: Vec3) -> (WallRegion, usize, [Real; 2]) {
        let exact = (WallRegion::Exact, 0, [0.0; 2]);
        if self.excluded.iter().any(|b| b.contains(p)) {
            return exact;
        }
        let (lo, hi) = (self.container.min, self.container.max);
        let mut near = [(0usize, 0usize, 0.0); 3];
        let mut n = 0;
        for a in (0..3).filter(|&a| !self.open[a]) {
            let (dlo, dhi) = (p[a] - lo[a], hi[a] - p[a]);
            let (side, d) = if dlo <= dhi { (0, dlo) } else { (1, dhi) };
            if d < self.far {
                if d < self.start {
                    return exact;
                }
                near[n] = (a, side, d);
                n += 1;
            }
        }
        if n == 3 {
            // A corner: the exact query, unless out of every face's reach.
            return if near.iter().all(|f| f.2 >= self.reach) { (WallRegion::Clear, 0, [0.0; 2]) } else { exact };
        }
        let [(a, sa, da), (b, sb, db), _] = near;
        match n {
            0 => (WallRegion::Clear, 0, [0.0; 2]),
            1 if da >= self.reach => (WallRegion::Clear, 0, [0.0; 2]),
            1 => (WallRegion::Face, 2 * a + sa, [da, 0.0]),
            _ if da >= self.reach && db >= self.reach => (WallRegion::Clear, 0, [0.0; 2]),
            _ => (WallRegion::Edge, 4 * (a + b - 1) + 2 * sa + sb, [da, db]),
        }
    }

    /// The interpolated entry at `p`, or None where the exact query is needed. A high face (side 1) is the
    /// mirror image x_a → −x_a of the low one: G_a changes sign, and M's entry of the edge's two axes does
    /// when exactly one of them is mirrored (M → R M R with R the reflection).
    #[inline]
    fn entry(&self, p: Vec3) -> Option<(Entry, [usize; 2])> {
        let (region, k, [d1, d2]) = self.locate(p);
        match region {
            WallRegion::Clear => Some((Entry::default(), [0, 0])),
            WallRegion::Exact => None,
            WallRegion::Face => {
                let (axis, side) = (k / 2, k % 2);
                let f = &self.faces[axis];
                if f.entries.is_empty() {
                    return None;
                }
                let (i, t) = cell((d1 - self.start) * self.face_inv_step, self.face_len);
                let mut e = f.entries[i].lerp(f.entries[i + 1], t);
                if side == 1 {
                    e.grad[axis] = -e.grad[axis];
                }
                Some((e, f.axes))
            }
            WallRegion::Edge => {
                let (pair, sa, sb) = (k / 4, k / 2 % 2, k % 2);
                let f = &self.edges[pair];
                if f.entries.is_empty() {
                    return None;
                }
                let n = self.edge_len;
                let (i, s) = cell(self.edge_sample(d1), n);
                let (j, t) = cell(self.edge_sample(d2), n);
                let e = &f.entries;
                let low = e[i * n + j].lerp(e[i * n + j + 1], t);
                let high = e[(i + 1) * n + j].lerp(e[(i + 1) * n + j + 1], t);
                let mut e = low.lerp(high, s);
                let [a, b] = f.axes;
                if sa == 1 {
                    e.grad[a] = -e.grad[a];
                }
                if sb == 1 {
                    e.grad[b] = -e.grad[b];
                }
                if sa != sb {
                    e.m_off = -e.m_off;
                }
                Some((e, f.axes))
            }
        }
    }

    /// Which kind of look-up serves `p` (m).
    pub(crate) fn region(&self, p: Vec3) -> WallRegion {
        match self.entry(p) {
            Some(_) => self.locate(p).0,
            None => WallRegion::Exact,
        }
    }

    /// The wall sums of the density pass at `p` (m) from the tables, or None where the exact query is needed.
    #[inline]
    pub(crate) fn density_sums(&self, p: Vec3) -> Option<WallSums> {
        self.entry(p).map(|(e, _)| WallSums { density: e.density, grad: e.grad, count: (e.count + 0.5) as u32 })
    }

    /// The walls' friction sum Σᵦ ψᵦ (v·xᵢᵦ)/(|xᵢᵦ|² + ε h²) ∇Wᵢᵦ = M v (kg/(s m⁴)) at `p` (m) for the fluid
    /// velocity `v` (m/s), or None where the exact query is needed.
    #[inline]
    pub(crate) fn friction(&self, p: Vec3, v: Vec3) -> Option<Vec3> {
        self.entry(p).map(|(e, [a, b])| {
            let mut f = e.m_diag * v;
            if a != b {
                f[a] += e.m_off * v[b];
                f[b] += e.m_off * v[a];
            }
            f
        })
    }
}

/// The sample index `i` (so that `i + 1 < len`) and the fraction `t` in [0, 1] of the position `u` (samples).
#[inline]
fn cell(u: Real, len: usize) -> (usize, Real) {
    let i = (u.max(0.0) as usize).min(len - 2);
    (i, (u - i as Real).clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests;
