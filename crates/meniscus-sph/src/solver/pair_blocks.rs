//! The fluid pairs of one step, four at a time: each particle's neighbours are packed into blocks of four
//! lanes holding the neighbour indices and the cached m∇Wᵢⱼ, lane-major (`f32x4` per component, one 64-byte
//! cache line per block), so every pair sweep of the implicit solvers runs four pairs per SIMD instruction
//! (`wide`: SSE2 on x86-64, NEON on aarch64).
//!
//! A particle with n neighbours gets ⌈n/4⌉ blocks; the unused lanes of its last block point at the particle
//! itself with a zero gradient, so they add exactly zero to every sum below (each is linear in ∇Wᵢⱼ).

use crate::PairGradients;
use crate::kernels::CubicSpline;
use crate::neighbors::NeighborLists;
use crate::periodic::Periodicity;
use crate::{Real, Vec3};
use glam::{Vec3A, Vec4};
use wide::f32x4;

/// Lanes per block.
pub(crate) const LANES: usize = 4;

/// Four fluid pairs (i, j) of one particle i.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PairBlock {
    /// Neighbour indices j; an unused lane holds i.
    pub j: [u32; LANES],
    /// The x, y and z lanes of m∇Wᵢⱼ (kg/m⁴); zero in unused lanes.
    pub grad: [f32x4; 3],
}

impl PairBlock {
    /// `f(j)` gathered into lanes.
    #[inline]
    pub(crate) fn gather(&self, f: impl Fn(usize) -> Real) -> f32x4 {
        let [a, b, c, d] = self.j;
        f32x4::new([f(a as usize), f(b as usize), f(c as usize), f(d as usize)])
    }

    /// The x, y and z lanes of `values[j]`.
    #[inline]
    pub(crate) fn gather_vec3(&self, values: &[Vec3]) -> [f32x4; 3] {
        let [a, b, c, d] = self.j;
        let (a, b, c, d) = (values[a as usize], values[b as usize], values[c as usize], values[d as usize]);
        [f32x4::new([a.x, b.x, c.x, d.x]), f32x4::new([a.y, b.y, c.y, d.y]), f32x4::new([a.z, b.z, c.z, d.z])]
    }

    /// The x, y and z lanes of `values[j]` for 16-byte vectors: four aligned loads and one 4 × 4 transpose.
    #[inline]
    pub(crate) fn gather_vec3a(&self, values: &[Vec3A]) -> [f32x4; 3] {
        let [a, b, c, d] = self.j.map(|j| f32x4::new(values[j as usize].extend(0.0).to_array()));
        let [x, y, z, _] = f32x4::transpose([a, b, c, d]);
        [x, y, z]
    }

    /// The x, y, z and w lanes of `values[j]`: four aligned loads and one 4 × 4 transpose.
    #[inline]
    pub(crate) fn gather_vec4(&self, values: &[Vec4]) -> [f32x4; 4] {
        f32x4::transpose(self.j.map(|j| f32x4::new(values[j as usize].to_array())))
    }

    /// Lanes of `a · m∇Wᵢⱼ` for a vector `a` given in lanes.
    #[inline]
    pub(crate) fn dot(&self, a: [f32x4; 3]) -> f32x4 {
        a[0] * self.grad[0] + a[1] * self.grad[1] + a[2] * self.grad[2]
    }
}

/// Blocks one particle's rebuilt pairs may take on the stack (64 neighbours); more go to the heap.
const STACK_BLOCKS: usize = 16;

/// The per-step fluid pairs of every particle, in the particle order of the neighbour lists, as
/// [`PairGradients`] says: whole blocks, one gradient factor per pair (the blocks rebuilt from it, the
/// neighbour lists and the positions in each pass), or nothing (rebuilt from the kernel in each pass).
#[derive(Debug, Default)]
pub(crate) struct PairBlocks {
    /// Particle i's blocks (or factors) are `[offsets[i]..offsets[i + 1]]`.
    offsets: Vec<u32>,
    /// [`PairGradients::Cached`]: the blocks.
    blocks: Vec<PairBlock>,
    /// [`PairGradients::Compact`]: each pair's factor s with m∇Wᵢⱼ = (s (xᵢ − xⱼ)) m (1/m⁵).
    scales: Vec<f32x4>,
    mode: PairGradients,
}

/// What rebuilding a particle's blocks needs besides the stored part: the neighbour lists, the positions as
/// 16-byte vectors, the kernel, the particle mass (kg) and the periodic axes.
#[derive(Clone, Copy)]
pub(crate) struct PairContext<'a> {
    pub lists: &'a NeighborLists,
    pub x: &'a [Vec3A],
    pub kernel: CubicSpline,
    pub mass: Real,
    pub periodic: Option<Periodicity>,
}

/// Every particle's pair blocks for one pass, whichever way they are kept.
#[derive(Clone, Copy)]
pub(crate) struct Pairs<'a> {
    store: &'a PairBlocks,
    context: PairContext<'a>,
}

impl<'a> Pairs<'a> {
    /// Calls `f` on each of particle i's blocks: the cached ones, or the same values (bit for bit) rebuilt one
    /// at a time.
    #[inline(always)]
    pub(crate) fn for_each(&self, i: usize, mut f: impl FnMut(&PairBlock)) {
        let store = self.store;
        if store.mode == PairGradients::Cached {
            store.of(i).iter().for_each(f);
            return;
        }
        let PairContext { lists, x, kernel, mass, periodic } = self.context;
        let js = lists.of(i);
        let periodic = periodic.as_ref();
        let xi = splat3(x[i].into());
        if store.mode == PairGradients::Compact {
            let scales = &store.scales[store.offsets[i] as usize..store.offsets[i + 1] as usize];
            for (chunk, &scale) in js.chunks(LANES).zip(scales) {
                let (j, d) = padded_lanes(chunk, (i, xi), x, periodic);
                f(&PairBlock { j, grad: d.map(|c| scale * c).map(|c| c * mass) });
            }
        } else {
            for chunk in js.chunks(LANES) {
                let (j, d) = padded_lanes(chunk, (i, xi), x, periodic);
                let scale = kernel.grad_scale_x4(d);
                f(&PairBlock { j, grad: d.map(|c| scale * c).map(|c| c * mass) });
            }
        }
    }

    /// Particle i's blocks, for the sweeps.
    #[inline(always)]
    pub(crate) fn of(&self, i: usize) -> PairsOf<'_, 'a> {
        PairsOf { pairs: self, i }
    }
}

/// One particle's blocks of [`Pairs`].
#[derive(Clone, Copy)]
pub(crate) struct PairsOf<'p, 'a> {
    pairs: &'p Pairs<'a>,
    i: usize,
}

/// Something whose pair blocks a sweep visits in order: a slice of blocks, or one particle's [`Pairs`].
pub(crate) trait Blocks {
    /// Calls `f` on each block, in order.
    fn each(&self, f: impl FnMut(&PairBlock));
}

impl Blocks for [PairBlock] {
    #[inline(always)]
    fn each(&self, f: impl FnMut(&PairBlock)) {
        self.iter().for_each(f);
    }
}

impl Blocks for PairsOf<'_, '_> {
    #[inline(always)]
    fn each(&self, f: impl FnMut(&PairBlock)) {
        self.pairs.for_each(self.i, f);
    }
}

/// `f` of scratch blocks for `pairs` pairs: on the stack up to [`STACK_BLOCKS`], else on the heap.
#[inline]
pub(crate) fn with_scratch<R>(pairs: usize, f: impl FnOnce(&mut [PairBlock]) -> R) -> R {
    let n = pairs.div_ceil(LANES);
    // Two sizes, so that the usual 6–9 blocks do not clear the whole buffer first.
    if n <= STACK_BLOCKS / 2 {
        let mut blocks = [PairBlock::default(); STACK_BLOCKS / 2];
        f(&mut blocks[..n])
    } else if n <= STACK_BLOCKS {
        let mut blocks = [PairBlock::default(); STACK_BLOCKS];
        f(&mut blocks[..n])
    } else {
        f(&mut vec![PairBlock::default(); n])
    }
}

impl PairBlocks {
    /// Sizes the storage of `mode` for `lists` (filled by [`fill`]) and frees the others'; reuses the buffers, so
    /// once grown it allocates nothing.
    pub(crate) fn lay_out(&mut self, lists: &NeighborLists, mode: PairGradients) {
        self.mode = mode;
        if mode != PairGradients::Cached {
            self.blocks = Vec::new();
        }
        if mode != PairGradients::Compact {
            self.scales = Vec::new();
        }
        if mode == PairGradients::Recomputed {
            self.offsets = Vec::new();
            return;
        }
        let n = lists.offsets().len().saturating_sub(1);
        self.offsets.clear();
        self.offsets.push(0);
        let mut total = 0u32;
        for w in lists.offsets().windows(2) {
            total += (w[1] - w[0]).div_ceil(LANES as u32);
            self.offsets.push(total);
        }
        debug_assert_eq!(self.offsets.len(), n + 1);
        match mode {
            PairGradients::Cached => self.blocks.resize(total as usize, PairBlock::default()),
            _ => self.scales.resize(total as usize, f32x4::ZERO),
        }
    }

    /// How the pairs are kept.
    pub(crate) fn mode(&self) -> PairGradients {
        self.mode
    }

    /// The pairs of this step for the passes, rebuilt from `context` where they are not cached.
    pub(crate) fn view<'a>(&'a self, context: PairContext<'a>) -> Pairs<'a> {
        Pairs { store: self, context }
    }

    /// Particle i's blocks (cached mode).
    #[inline]
    pub(crate) fn of(&self, i: usize) -> &[PairBlock] {
        &self.blocks[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// The block offsets and all blocks, writable (for [`super::chunked::for_each_with_pairs`]).
    pub(crate) fn parts_mut(&mut self) -> (&[u32], &mut [PairBlock]) {
        (&self.offsets, &mut self.blocks)
    }

    /// The block offsets and all factors, writable (compact mode).
    pub(crate) fn scales_mut(&mut self) -> (&[u32], &mut [f32x4]) {
        (&self.offsets, &mut self.scales)
    }
}

/// Sums of [`fill`] for one particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct FluidSums {
    /// Σⱼ m Wᵢⱼ (kg/m³), without the particle's own share.
    pub density: Real,
    /// Σⱼ m∇Wᵢⱼ (kg/m⁴).
    pub grad_sum: Vec3,
    /// Σⱼ |m∇Wᵢⱼ|² (kg²/m⁸).
    pub grad_sq: Real,
}

/// The neighbour indices of one block `chunk` (≤ 4) of particle i, at `xi` (lanes), and the lanes of xᵢ − xⱼ
/// (minimum images with `periodic`); an unused lane is i itself at distance `far`.
#[inline(always)]
fn pair_lanes(
    chunk: &[u32],
    (i, xi): (usize, [f32x4; 3]),
    x: &[Vec3A],
    far: Real,
    periodic: Option<&Periodicity>,
) -> ([u32; LANES], [f32x4; 3]) {
    let (j, d) = if let Ok(&j) = <&[u32; LANES]>::try_from(chunk) {
        // A full block: the neighbours' positions gathered into lanes (four aligned loads and a transpose).
        let [a, b, c, e] = j.map(|j| f32x4::new(x[j as usize].extend(0.0).to_array()));
        let [xx, xy, xz, _] = f32x4::transpose([a, b, c, e]);
        (j, sub3(xi, [xx, xy, xz]))
    } else {
        let xs = Vec3A::from(lanes_first(xi));
        let mut j = [i as u32; LANES];
        let mut d = [[far; LANES], [0.0; LANES], [0.0; LANES]];
        for (k, &jk) in chunk.iter().enumerate() {
            let r = xs - x[jk as usize];
            j[k] = jk;
            (d[0][k], d[1][k], d[2][k]) = (r.x, r.y, r.z);
        }
        (j, d.map(f32x4::new))
    };
    match periodic {
        Some(p) => (j, p.wrap_lanes(d)),
        None => (j, d),
    }
}

/// [`pair_lanes`] for rebuilding a block: an unused lane is i itself at distance 0, where every factor (stored:
/// zero, from `far`; recomputed: zero, as |d| = 0) gives a zero gradient, so all lanes take one gather.
#[inline(always)]
fn padded_lanes(
    chunk: &[u32],
    (i, xi): (usize, [f32x4; 3]),
    x: &[Vec3A],
    periodic: Option<&Periodicity>,
) -> ([u32; LANES], [f32x4; 3]) {
    let mut j = [i as u32; LANES];
    j[..chunk.len()].copy_from_slice(chunk);
    let [a, b, c, e] = j.map(|j| f32x4::new(x[j as usize].extend(0.0).to_array()));
    let [xx, xy, xz, _] = f32x4::transpose([a, b, c, e]);
    let d = sub3(xi, [xx, xy, xz]);
    match periodic {
        Some(p) => (j, p.wrap_lanes(d)),
        None => (j, d),
    }
}

/// The vector in the first lane of each component.
#[inline(always)]
fn lanes_first(v: [f32x4; 3]) -> Vec3 {
    Vec3::new(v[0].to_array()[0], v[1].to_array()[0], v[2].to_array()[0])
}

/// Writes particle `i`'s blocks (`blocks`, ⌈|js|/4⌉ of them) from its neighbours `js` at positions `x`, with
/// particle mass `m` (kg), and returns their density and gradient sums; with `scales`, also each pair's
/// gradient factor (for [`PairGradients::Compact`]). With `periodic`, each xᵢ − xⱼ is the minimum image.
#[inline]
pub(crate) fn fill(
    blocks: &mut [PairBlock],
    (i, js): (usize, &[u32]),
    x: &[Vec3A],
    (kernel, m): (&CubicSpline, Real),
    periodic: Option<&Periodicity>,
    mut scales: Option<&mut [f32x4]>,
) -> FluidSums {
    // An unused lane sits at twice the support: W = ∇W = 0 there.
    let far = 2.0 * kernel.support();
    let (mut rho, mut sq) = (f32x4::ZERO, f32x4::ZERO);
    let mut sum = [f32x4::ZERO; 3];
    let xi = splat3(x[i].into());
    for (k, (block, chunk)) in blocks.iter_mut().zip(js.chunks(LANES)).enumerate() {
        let (j, d) = pair_lanes(chunk, (i, xi), x, far, periodic);
        let (w, scale) = kernel.w_and_grad_scale_x4(d);
        if let Some(s) = scales.as_deref_mut() {
            s[k] = scale;
        }
        let grad = d.map(|c| scale * c).map(|c| c * m);
        rho += w;
        for (s, c) in sum.iter_mut().zip(grad) {
            *s += c;
        }
        sq += grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2];
        *block = PairBlock { j, grad };
    }
    FluidSums { density: m * rho.reduce_add(), grad_sum: lanes_sum(sum), grad_sq: sq.reduce_add() }
}

/// Σⱼ (vᵢ − vⱼ)·m∇Wᵢⱼ over `blocks` (kg/(m³ s)): the fluid part of the SPH continuity equation. `v`: the
/// velocities in x, y, z (their w is not read).
#[inline]
pub(crate) fn divergence(blocks: &(impl Blocks + ?Sized), v: &[Vec4], vi: Vec3) -> Real {
    divergence_with(blocks, v, splat3(vi), |_, _, _| {})
}

/// [`divergence`] with the lanes of vᵢ given, calling `also(block, vᵢ − vⱼ lanes, lanes of the w of vⱼ)` for each
/// block in the same sweep (for terms that need the same relative velocities, or a field kept in w).
#[inline]
pub(crate) fn divergence_with(
    blocks: &(impl Blocks + ?Sized),
    v: &[Vec4],
    vi: [f32x4; 3],
    mut also: impl FnMut(&PairBlock, [f32x4; 3], f32x4),
) -> Real {
    let mut acc = f32x4::ZERO;
    blocks.each(|b| {
        let [vx, vy, vz, w] = b.gather_vec4(v);
        let vij = sub3(vi, [vx, vy, vz]);
        acc += b.dot(vij);
        also(b, vij, w);
    });
    acc.reduce_add()
}

/// Σⱼ (kᵢ + kⱼ) m∇Wᵢⱼ over `blocks`: the symmetric pressure sum, for any per-particle stiffness `k`.
#[inline]
pub(crate) fn symmetric(blocks: &(impl Blocks + ?Sized), k: &[Real], ki: Real) -> Vec3 {
    let ki = f32x4::splat(ki);
    let mut acc = [f32x4::ZERO; 3];
    blocks.each(|b| {
        let c = ki + b.gather(|j| k[j]);
        for (a, g) in acc.iter_mut().zip(b.grad) {
            *a += c * g;
        }
    });
    lanes_sum(acc)
}

/// [`symmetric`] for two stiffness fields in one sweep.
#[inline]
pub(crate) fn symmetric2(blocks: &[PairBlock], k: [&[Real]; 2], i: usize) -> [Vec3; 2] {
    let ki = [f32x4::splat(k[0][i]), f32x4::splat(k[1][i])];
    let mut acc = [[f32x4::ZERO; 3]; 2];
    for b in blocks {
        for ((acc, kf), ki) in acc.iter_mut().zip(k).zip(ki) {
            let c = ki + b.gather(|j| kf[j]);
            for (a, g) in acc.iter_mut().zip(b.grad) {
                *a += c * g;
            }
        }
    }
    acc.map(lanes_sum)
}

/// `v` broadcast: each component in all four lanes.
#[inline]
pub(crate) fn splat3(v: Vec3) -> [f32x4; 3] {
    [f32x4::splat(v.x), f32x4::splat(v.y), f32x4::splat(v.z)]
}

/// `a − b`, component by component, per lane.
#[inline]
pub(crate) fn sub3(a: [f32x4; 3], b: [f32x4; 3]) -> [f32x4; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The vector whose components are the lane sums of `v`.
#[inline]
pub(crate) fn lanes_sum(v: [f32x4; 3]) -> Vec3 {
    Vec3::new(v[0].reduce_add(), v[1].reduce_add(), v[2].reduce_add())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbors::UniformGrid;
    use crate::{Aabb, Vec3};

    /// A jittered block of particles, its neighbour lists at support `h`, and filled pair blocks.
    fn setup(h: Real) -> (Vec<Vec3>, NeighborLists, PairBlocks, Vec<FluidSums>, CubicSpline) {
        let points: Vec<Vec3> = (0..1500)
            .map(|i| {
                let jitter = ((i * 7919 % 101) as Real / 101.0 - 0.5) * 0.01;
                Vec3::new((i % 11) as Real, (i / 11 % 12) as Real, (i / 132) as Real) * 0.05 + Vec3::splat(jitter)
            })
            .collect();
        let mut grid = UniformGrid::new(Aabb::from_points(&points).unwrap(), h);
        grid.rebuild(&points);
        let mut lists = NeighborLists::new();
        lists.rebuild(&grid, &points, h, true);
        let kernel = CubicSpline::new(h);
        let mut blocks = PairBlocks::default();
        blocks.lay_out(&lists, PairGradients::Cached);
        let mut sums = Vec::new();
        let (offsets, all) = blocks.parts_mut();
        let offsets = offsets.to_vec();
        for i in 0..points.len() {
            let mine = &mut all[offsets[i] as usize..offsets[i + 1] as usize];
            sums.push(fill(mine, (i, lists.of(i)), &lanes(&points), (&kernel, 0.125), None, None));
        }
        (points, lists, blocks, sums, kernel)
    }

    fn lanes(v: &[Vec3]) -> Vec<Vec3A> {
        v.iter().map(|&p| p.into()).collect()
    }

    #[test]
    fn both_gathers_give_the_same_lanes() {
        let (x, _, blocks, _, _) = setup(0.1);
        let x4 = lanes(&x);
        for i in 0..x.len() {
            for b in blocks.of(i) {
                let (a, c) = (b.gather_vec3(&x), b.gather_vec3a(&x4));
                assert!(a.iter().zip(c).all(|(a, c)| a.to_array() == c.to_array()), "particle {i}");
            }
        }
    }

    fn close(a: Vec3, b: Vec3, scale: Real) -> bool {
        (a - b).length() <= 1e-5 * scale
    }

    #[test]
    fn blocks_reproduce_the_scalar_kernel_sums() {
        let (x, lists, blocks, sums, kernel) = setup(0.1);
        let m = 0.125;
        assert!(lists.total_pairs() > 20_000);
        for i in 0..x.len() {
            let (mut rho, mut grad, mut sq) = (0.0, Vec3::ZERO, 0.0);
            for &j in lists.of(i) {
                let (w, g) = kernel.w_and_grad(x[i] - x[j as usize]);
                rho += m * w;
                grad += m * g;
                sq += (m * g).length_squared();
            }
            let s = sums[i];
            assert!((s.density - rho).abs() <= 1e-5 * rho.max(1.0), "particle {i}: {} vs {rho}", s.density);
            assert!(close(s.grad_sum, grad, sq.sqrt().max(1.0)), "particle {i}");
            assert!((s.grad_sq - sq).abs() <= 1e-5 * sq.max(1.0), "particle {i}");
            assert_eq!(blocks.of(i).len(), lists.of(i).len().div_ceil(LANES));
        }
    }

    #[test]
    fn unused_lanes_are_the_particle_itself_with_zero_gradient() {
        let (_, lists, blocks, _, _) = setup(0.1);
        let mut padded = 0;
        for i in 0..lists.offsets().len() - 1 {
            let used = lists.of(i).len();
            for (b, block) in blocks.of(i).iter().enumerate() {
                for lane in 0..LANES {
                    if b * LANES + lane >= used {
                        padded += 1;
                        assert_eq!(block.j[lane], i as u32);
                        assert!(block.grad.iter().all(|g| g.to_array()[lane] == 0.0));
                    } else {
                        assert_eq!(block.j[lane], lists.of(i)[b * LANES + lane]);
                    }
                }
            }
        }
        assert!(padded > 0, "the test set has no partial block");
    }

    #[test]
    fn sweeps_match_their_scalar_sums() {
        let (x, lists, blocks, _, kernel) = setup(0.1);
        let m = 0.125;
        let v: Vec<Vec3> = x.iter().map(|p| Vec3::new(p.y.sin(), p.z * p.x, -p.x)).collect();
        let k: Vec<Real> = x.iter().map(|p| 1.0 + p.x - p.y * p.z).collect();
        let k2: Vec<Real> = k.iter().map(|k| 2.0 - k).collect();
        // w carries the particle index, so each block's w lanes must be its neighbours' indices.
        let v4: Vec<Vec4> = v.iter().enumerate().map(|(j, v)| v.extend(j as Real)).collect();
        for i in 0..x.len() {
            let (mut div, mut sym, mut sym2) = (0.0, Vec3::ZERO, Vec3::ZERO);
            let mut scale = 1.0 as Real;
            for &j in lists.of(i) {
                let j = j as usize;
                let g = m * kernel.grad(x[i] - x[j]);
                div += (v[i] - v[j]).dot(g);
                sym += (k[i] + k[j]) * g;
                sym2 += (k2[i] + k2[j]) * g;
                scale += g.length();
            }
            let d = divergence(blocks.of(i), &v4, v[i]);
            let d_with = divergence_with(blocks.of(i), &v4, splat3(v[i]), |b, _, w| {
                assert_eq!(w.to_array(), b.j.map(|j| j as Real), "particle {i}");
            });
            assert_eq!(d.to_bits(), d_with.to_bits());
            assert!((d - div).abs() <= 1e-5 * scale * 4.0, "particle {i}: {d} vs {div}");
            assert!(close(symmetric(blocks.of(i), &k, k[i]), sym, 4.0 * scale), "particle {i}");
            let [a, b] = symmetric2(blocks.of(i), [&k, &k2], i);
            assert!(close(a, sym, 4.0 * scale) && close(b, sym2, 4.0 * scale), "particle {i}");
        }
    }
}
