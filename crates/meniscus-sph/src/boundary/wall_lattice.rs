//! The container walls' boundary particles as the tensor-product lattice they are sampled on, for exact
//! fluid→wall neighbour queries without a grid.
//!
//! [`super::sampling::container_walls`] puts a boundary particle at every point `(xs[i], ys[j], zs[k])` of three
//! per-axis coordinate lists (the layers beyond both faces plus an even subdivision of the inside) that lies
//! beyond at least one face. Each list is three arithmetic runs (low layers, inside, high layers), so the indices
//! of the coordinates within `[a, b]` follow from a division per run. A query around a fluid particle then visits
//! only the lattice rows that cross its support sphere and, in each row, only the span inside the sphere: every
//! visited point is (to rounding) a neighbour. The grid query it replaces tested ~3.4× as many candidates (27 cells
//! of the support's size) for the same neighbours. The set of neighbours and their ψ are the same; only the order
//! of summation differs.

use super::sampling::SamplingParams;
use crate::{Aabb, Real, Vec3};
use glam::Vec4;

/// An arithmetic run of coordinates `origin + t / inv_spacing`, `t = 0..count`, at lattice indices `first + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    origin: Real,
    inv_spacing: Real,
    count: usize,
    first: usize,
}

/// One axis of the lattice: `layers` coordinates below the low face, `inside` between the faces, `layers` above.
#[derive(Debug, Clone, PartialEq)]
struct Axis {
    coords: Vec<Real>,
    runs: [Run; 3],
    layers: usize,
    inside: usize,
}

impl Axis {
    /// The coordinates of [`super::sampling::container_walls`] for the faces `lo < hi` (m).
    fn new(lo: Real, hi: Real, p: &SamplingParams) -> Self {
        let inside = ((hi - lo) / p.spacing).ceil().max(1.0) as usize;
        let step = (hi - lo) / inside as Real;
        let layers = p.layers as usize;
        let deepest = p.first_depth + layers.saturating_sub(1) as Real * p.spacing;
        let runs = [
            Run { origin: lo - deepest, inv_spacing: 1.0 / p.spacing, count: layers, first: 0 },
            Run { origin: lo + 0.5 * step, inv_spacing: 1.0 / step, count: inside, first: layers },
            Run { origin: hi + p.first_depth, inv_spacing: 1.0 / p.spacing, count: layers, first: layers + inside },
        ];
        let mut coords = Vec::with_capacity(2 * layers + inside);
        coords.extend((0..layers).rev().map(|l| lo - (p.first_depth + l as Real * p.spacing)));
        coords.extend((0..inside).map(|k| lo + (k as Real + 0.5) * step));
        coords.extend((0..layers).map(|l| hi + p.first_depth + l as Real * p.spacing));
        Self { coords, runs, layers, inside }
    }

    /// A periodic axis from `lo` to `hi` (m): no layers beyond the faces (there are no walls across it), the
    /// inside subdivided evenly (spacing ≤ s) and continued by the same step for `margin(step)` (m) beyond both
    /// faces, so the walls along it reach past the seam like the periodic continuation of the lattice.
    fn periodic(lo: Real, hi: Real, p: &SamplingParams, margin: impl Fn(Real) -> Real) -> Self {
        let cells = ((hi - lo) / p.spacing).ceil().max(1.0) as usize;
        let step = (hi - lo) / cells as Real;
        let extra = (margin(step) / step).round() as usize;
        let inside = cells + 2 * extra;
        let origin = lo + (0.5 - extra as Real) * step;
        let empty = |first| Run { origin: lo, inv_spacing: 1.0 / step, count: 0, first };
        let runs = [empty(0), Run { origin, inv_spacing: 1.0 / step, count: inside, first: 0 }, empty(inside)];
        let coords = (0..inside).map(|k| origin + k as Real * step).collect();
        Self { coords, runs, layers: 0, inside }
    }

    fn len(&self) -> usize {
        self.coords.len()
    }

    /// True for the coordinates beyond a face.
    #[inline]
    fn is_outer(&self, i: usize) -> bool {
        i < self.layers || i >= self.layers + self.inside
    }

    /// Indices `start..end` of the coordinates in `[a, b]` (m), widened by a rounding tolerance (callers test the
    /// exact distance). Integer truncation instead of `floor`/`ceil`, which are library calls without SSE4.1.
    #[inline(always)]
    fn range(&self, a: Real, b: Real) -> (usize, usize) {
        let mut start = self.len();
        for run in &self.runs {
            // First t with origin + t·spacing ≥ a: ⌈v⌉ for v > 0, else 0.
            let v = (a - run.origin) * run.inv_spacing - 1.0e-3;
            let t = if v > 0.0 { (v as usize) + usize::from((v as usize as Real) < v) } else { 0 };
            if t < run.count {
                start = run.first + t;
                break;
            }
        }
        let mut end = 0;
        for run in self.runs.iter().rev() {
            // Last t with origin + t·spacing ≤ b: ⌊v⌋ for v ≥ 0.
            let v = (b - run.origin) * run.inv_spacing + 1.0e-3;
            if v >= 0.0 && run.count > 0 {
                end = run.first + (v as usize).min(run.count - 1) + 1;
                break;
            }
        }
        (start, end.max(start))
    }
}

/// The container's wall lattice with the pseudo-mass ψ of every wall particle.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WallLattice {
    axes: [Axis; 3],
    /// Index into `psi` of the first particle of each (y, z) row (`y + z · ny`).
    row_start: Vec<u32>,
    /// ψ (kg) of the wall particles in the order of [`Self::points`].
    psi: Vec<Real>,
    /// The innermost wall coordinates (m): a query ball strictly between them reaches no wall particle.
    inner_min: Vec3,
    inner_max: Vec3,
    /// The container whose faces the lattice lines (m).
    container: Aabb,
    /// The periodic axes, along which there are no walls and the others continue past the faces.
    periodic: [bool; 3],
}

impl WallLattice {
    /// The lattice of [`super::sampling::container_walls`] for `container`; ψ is zero until [`Self::set_psi`].
    #[cfg(test)]
    pub(crate) fn new(container: &Aabb, p: &SamplingParams) -> Self {
        Self::new_periodic(container, p, [false; 3], 0.0)
    }

    /// [`Self::new`] without walls across the `periodic` axes; the other walls continue along a periodic axis
    /// for [`crate::periodic::wall_margin`] of the support `h` (m) beyond its faces.
    pub(crate) fn new_periodic(container: &Aabb, p: &SamplingParams, periodic: [bool; 3], h: Real) -> Self {
        let (lo, hi) = (container.min, container.max);
        let axis = |a: usize| {
            if periodic[a] {
                Axis::periodic(lo[a], hi[a], p, |step| crate::periodic::wall_margin(h, step))
            } else {
                Axis::new(lo[a], hi[a], p)
            }
        };
        let axes = [axis(0), axis(1), axis(2)];
        let [ax, ay, az] = &axes;
        let mut row_start = Vec::with_capacity(ay.len() * az.len());
        let mut count = 0usize;
        for k in 0..az.len() {
            for j in 0..ay.len() {
                row_start.push(count as u32);
                count += if ay.is_outer(j) || az.is_outer(k) { ax.len() } else { 2 * ax.layers };
            }
        }
        let inner = |f: fn(&Axis) -> Real| Vec3::new(f(ax), f(ay), f(az));
        let inner_min = inner(|a| a.coords[..a.layers].last().map_or(Real::NEG_INFINITY, |&c| c));
        let inner_max = inner(|a| a.coords[a.layers + a.inside..].first().map_or(Real::INFINITY, |&c| c));
        Self { axes, row_start, psi: vec![0.0; count], inner_min, inner_max, container: *container, periodic }
    }

    /// The container whose inner faces the walls line (m).
    pub(crate) fn container(&self) -> Aabb {
        self.container
    }

    /// Spacing of the lattice between the faces, per axis (m).
    pub(crate) fn inside_spacing(&self) -> Vec3 {
        Vec3::from_array(self.axes.each_ref().map(|a| 1.0 / a.runs[1].inv_spacing))
    }

    /// The periodic axes (no walls across them).
    pub(crate) fn periodic(&self) -> [bool; 3] {
        self.periodic
    }

    /// Depth of the first layer beyond the low face of the first walled axis (m); the same for every face.
    pub(crate) fn first_depth(&self) -> Real {
        let a = (0..3).find(|&a| !self.periodic[a]).unwrap_or(0);
        self.container.min[a] - self.inner_min[a]
    }

    /// Number of wall particles.
    pub(crate) fn len(&self) -> usize {
        self.psi.len()
    }

    /// The wall particles' positions (m): rows of x in y-major, z-outer order, points beyond at least one face.
    pub(crate) fn points(&self) -> Vec<Vec3> {
        let [ax, ay, az] = &self.axes;
        let mut points = Vec::with_capacity(self.len());
        for (k, &z) in az.coords.iter().enumerate() {
            for (j, &y) in ay.coords.iter().enumerate() {
                let full = ay.is_outer(j) || az.is_outer(k);
                for (i, &x) in ax.coords.iter().enumerate() {
                    if full || ax.is_outer(i) {
                        points.push(Vec3::new(x, y, z));
                    }
                }
            }
        }
        points
    }

    /// Sets ψ (kg) of the particles, given in the order of [`Self::points`].
    pub(crate) fn set_psi(&mut self, psi: Vec<Real>) {
        assert_eq!(psi.len(), self.psi.len(), "one ψ per wall particle");
        self.psi = psi;
    }

    /// The frame of the wall particle at `x` (m) for the no-slip velocities ([`super::morris`]): the outward
    /// normal of the wall surface (pointing into the container) of the face it lies farthest beyond (periodic
    /// axes have none) and that distance (m).
    #[inline]
    pub(crate) fn frame_of(&self, x: Vec3) -> Vec4 {
        let (lo, hi) = (self.container.min, self.container.max);
        let mut best = Vec4::ZERO;
        for a in (0..3).filter(|&a| !self.periodic[a]) {
            let (below, above) = (lo[a] - x[a], x[a] - hi[a]);
            let (depth, sign) = if below >= above { (below, 1.0) } else { (above, -1.0) };
            if depth > best.w {
                best = Vec4::ZERO;
                best[a] = sign;
                best.w = depth;
            }
        }
        best
    }

    /// Calls `f(ψ, x)` for every wall particle within `radius` (m) of `p` (m), in a fixed order.
    #[inline]
    pub(crate) fn for_each_within(&self, p: Vec3, radius: Real, mut f: impl FnMut(Real, Vec3)) {
        let reach = Vec3::splat(radius);
        if (p - reach).cmpgt(self.inner_min).all() && (p + reach).cmplt(self.inner_max).all() {
            return; // the support reaches no wall: most fluid particles
        }
        let [ax, ay, az] = &self.axes;
        let r2 = radius * radius;
        let (y0, y1) = ay.range(p.y - radius, p.y + radius);
        let (z0, z1) = az.range(p.z - radius, p.z + radius);
        let (x0, x1) = ax.range(p.x - radius, p.x + radius);
        let inner = |a: &Axis, s: usize, e: usize| s >= a.layers && e <= a.layers + a.inside;
        let x_wall = !inner(ax, x0, x1);
        let (inner_lo, inner_hi) = (ax.layers, ax.layers + ax.inside);
        for k in z0..z1 {
            let z = az.coords[k];
            let dz2 = (p.z - z) * (p.z - z);
            let z_out = az.is_outer(k);
            if dz2 > r2 {
                continue;
            }
            for j in y0..y1 {
                let full = z_out || ay.is_outer(j);
                if !(full || x_wall) {
                    continue; // a row with only the x layers, out of reach
                }
                let y = ay.coords[j];
                let d2 = dz2 + (p.y - y) * (p.y - y);
                if d2 > r2 {
                    continue;
                }
                let half = (r2 - d2).sqrt();
                let (s, e) = ax.range(p.x - half, p.x + half);
                let base = self.row_start[j + k * ay.len()] as usize;
                let mut visit = |i: usize, slot: usize| {
                    let x = ax.coords[i];
                    if d2 + (p.x - x) * (p.x - x) <= r2 {
                        f(self.psi[slot], Vec3::new(x, y, z));
                    }
                };
                if full {
                    (s..e).for_each(|i| visit(i, base + i));
                } else {
                    (s..e.min(inner_lo)).for_each(|i| visit(i, base + i));
                    (s.max(inner_hi)..e).for_each(|i| visit(i, base + i - ax.inside));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_the_lattice_points_beyond_a_face() {
        let c = Aabb::new(Vec3::new(-0.3, 0.0, -0.1), Vec3::new(0.5, 0.4, 0.13));
        let p = SamplingParams::for_radius(0.02);
        let lattice = WallLattice::new(&c, &p);
        let points = lattice.points();
        let n = lattice.axes.each_ref().map(|a| a.len());
        let inside = lattice.axes.each_ref().map(|a| a.inside);
        assert_eq!(points.len(), n[0] * n[1] * n[2] - inside[0] * inside[1] * inside[2]);
        assert_eq!(points.len(), lattice.len());
        assert!(points.iter().all(|q| !c.contains(*q)));
        let unique: std::collections::HashSet<[u32; 3]> =
            points.iter().map(|q| q.to_array().map(|v| v.to_bits())).collect();
        assert_eq!(unique.len(), points.len());
    }

    #[test]
    fn axis_ranges_match_a_scan() {
        let p = SamplingParams::for_radius(0.02);
        let axis = Axis::new(-0.3, 0.5, &p);
        for k in 0..400 {
            let a = -0.5 + k as Real * 0.0027;
            let b = a + 0.08;
            let (s, e) = axis.range(a, b);
            let exact: Vec<usize> = (0..axis.len()).filter(|&i| (a..=b).contains(&axis.coords[i])).collect();
            if let (Some(&first), Some(&last)) = (exact.first(), exact.last()) {
                assert!(s <= first && e > last, "[{a}, {b}]: {s}..{e} misses {first}..={last}");
                assert!(s + 1 >= first && e <= last + 2, "[{a}, {b}]: {s}..{e} wider than {first}..={last} ± 1");
            } else {
                assert!(e <= s + 1, "[{a}, {b}]: {s}..{e} for no coordinate");
            }
        }
    }

    #[test]
    fn queries_find_exactly_the_particles_a_brute_force_search_finds() {
        let c = Aabb::new(Vec3::new(-0.3, 0.0, -0.1), Vec3::new(0.5, 0.4, 0.13));
        let p = SamplingParams::for_radius(0.02);
        let mut lattice = WallLattice::new(&c, &p);
        let points = lattice.points();
        lattice.set_psi((0..points.len()).map(|i| i as Real).collect());
        let h = 0.08;
        let probes = (0..2000).map(|i| {
            let t = Vec3::new((i % 13) as Real / 12.0, (i / 13 % 11) as Real / 10.0, (i / 143) as Real / 13.0);
            c.min - Vec3::splat(0.02) + t * (c.size() + Vec3::splat(0.04))
        });
        for x in probes {
            let mut found = Vec::new();
            lattice.for_each_within(x, h, |psi, y| {
                assert_eq!(points[psi as usize], y);
                found.push(psi as usize);
            });
            found.sort_unstable();
            let exact: Vec<usize> = (0..points.len()).filter(|&i| (points[i] - x).length_squared() <= h * h).collect();
            assert_eq!(found, exact, "at {x}");
        }
    }
}
