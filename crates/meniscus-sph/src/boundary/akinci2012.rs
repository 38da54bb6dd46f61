//! Boundary particles with the volumes of Akinci, Ihmsen, Akinci, Solenthaler & Teschner 2012, "Versatile
//! Rigid-Fluid Coupling for Incompressible SPH" (ACM TOG 31(4)):
//!
//! - eq. (4): the volume of boundary particle b is Vᵦ = 1 / Σₖ W(xᵦ − xₖ) over its boundary neighbours k
//!   (itself included), so densely or unevenly sampled walls do not over-count;
//! - eq. (5): its pseudo-mass ψᵦ = ρ₀ Vᵦ replaces the mass in the density sum
//!   ρᵢ = Σⱼ mⱼ Wᵢⱼ + Σᵦ ψᵦ Wᵢᵦ (eq. 6) and in the pressure force.
//!
//! Static geometry: positions, volumes and the search grid are computed once, when the world is built.

use super::sampling::{SamplingParams, solid_shell_with_frames};
use super::static_maps::StaticMaps;
use super::wall_lattice::WallLattice;
use super::wall_tables::{FRICTION_EPS, WallRegion, WallSums, WallTables};
use super::{Solid, TriangleMesh};
use crate::kernels::CubicSpline;
use crate::neighbors::{UniformGrid, z_order_permutation};
use crate::particles::permute_in_place;
use crate::{Aabb, Real, Vec3};
use glam::Vec4;
use rayon::prelude::*;

/// Static boundary particles: one array per field plus their own, never rebuilt, grid.
#[derive(Debug, Clone)]
pub struct BoundaryParticles {
    /// Positions (m), in Z-order for locality.
    pub positions: Vec<Vec3>,
    /// Akinci eq. (4) volumes Vᵦ (m³).
    pub volumes: Vec<Real>,
    /// Akinci eq. (5) pseudo-masses ψᵦ = ρ₀ Vᵦ (kg).
    pub psi: Vec<Real>,
    /// Each particle's surface normal and depth (m) for the no-slip velocities (Morris et al. 1997).
    pub frames: Vec<Vec4>,
    /// The grid the positions are binned in (cell size = kernel support).
    pub grid: UniformGrid,
    /// World-space meshes of the solids (for trimming fluid and for renderers).
    pub meshes: Vec<TriangleMesh>,
    /// Fast neighbour queries: the container walls as their lattice, and a grid of the other particles
    /// (see [`Self::for_each_within`]).
    queries: Queries,
    /// The static solids (and container walls) given as volume maps instead of particles.
    maps: StaticMaps,
}

/// The container's wall particles as a [`WallLattice`] (with their ψ), the remaining particles in their own grid.
#[derive(Debug, Clone)]
struct Queries {
    walls: Option<WallLattice>,
    /// Face and edge tables of the walls' sums (see [`WallTables`]), for the kernel the volumes were made with.
    tables: Option<WallTables>,
    /// Grid of the particles not in `walls`, and their ψ and frames in the order the grid reports.
    others: UniformGrid,
    others_psi: Vec<Real>,
    others_frames: Vec<Vec4>,
    /// Which entry of the `solids` given to [`BoundaryParticles::build`] each particle of `others` samples
    /// ([`NO_SOLID`] for particles given by position).
    others_solid: Vec<u32>,
}

/// The solid index of a static boundary particle that belongs to no solid.
pub(crate) const NO_SOLID: u32 = u32::MAX;

impl BoundaryParticles {
    /// Samples the inner faces of `container` (if given) and every solid, then computes Akinci volumes with
    /// `kernel` and pseudo-masses for rest density `rest_density` (kg/m³).
    pub fn build(
        container: Option<&Aabb>,
        solids: &[Solid],
        sampling: &SamplingParams,
        kernel: &CubicSpline,
        rest_density: Real,
    ) -> Self {
        Self::build_periodic((container, [false; 3]), solids, sampling, kernel, rest_density)
    }

    /// [`Self::build`] for a container with periodic axes: no walls across them, the other walls continued past
    /// their faces (`new_periodic`), and solids trimmed to the container on the walled axes only.
    pub fn build_periodic(
        (container, periodic): (Option<&Aabb>, [bool; 3]),
        solids: &[Solid],
        sampling: &SamplingParams,
        kernel: &CubicSpline,
        rest_density: Real,
    ) -> Self {
        let h = kernel.support();
        let walled = !periodic.iter().all(|&a| a);
        let walls = container.filter(|_| walled).map(|c| WallLattice::new_periodic(c, sampling, periodic, h));
        let inside = |c: &Aabb, p: Vec3| (0..3).all(|a| periodic[a] || (c.min[a]..=c.max[a]).contains(&p[a]));
        let mut positions = walls.as_ref().map_or_else(Vec::new, WallLattice::points);
        let mut frames: Vec<Vec4> =
            walls.as_ref().map_or_else(Vec::new, |w| positions.iter().map(|&x| w.frame_of(x)).collect());
        let mut solid_of = vec![NO_SOLID; positions.len()];
        let meshes: Vec<TriangleMesh> = solids.iter().map(|s| s.world_mesh(sampling.spacing)).collect();
        // A solid that reaches through a container wall keeps only its shell inside the container: beyond the
        // faces the wall's own layers stand for it, and the shell there would crowd the wall particles near the
        // junction and shrink their volumes ψ (Akinci's 1/Σ W), leaving a weak spot in both. In `wave_tank`, whose
        // beach pierces the floor and both side walls, the fluid reached the container faces 23 × less often
        // without it (to 3 s: 4 386 against 101 395 particle-steps stopped by the advection guard).
        for (k, mesh) in meshes.iter().enumerate() {
            let (shell, shell_frames) = solid_shell_with_frames(mesh, sampling);
            for (p, f) in shell.into_iter().zip(shell_frames) {
                if container.is_none_or(|c| inside(c, p)) {
                    positions.push(p);
                    frames.push(f);
                    solid_of.push(k as u32);
                }
            }
        }
        Self::with_walls((positions, frames), walls, meshes, kernel, rest_density, solid_of)
    }

    /// Boundary particles at `positions` (m) with Akinci volumes for `kernel`.
    pub fn from_positions(
        positions: Vec<Vec3>,
        meshes: Vec<TriangleMesh>,
        kernel: &CubicSpline,
        rest_density: Real,
    ) -> Self {
        let frames = vec![Vec4::ZERO; positions.len()];
        let solid_of = vec![NO_SOLID; positions.len()];
        Self::with_walls((positions, frames), None, meshes, kernel, rest_density, solid_of)
    }

    /// [`Self::from_positions`] where the first `walls.len()` positions are the points of `walls`, in order;
    /// `solid_of` names each position's solid.
    fn with_walls(
        (positions, frames): (Vec<Vec3>, Vec<Vec4>),
        walls: Option<WallLattice>,
        meshes: Vec<TriangleMesh>,
        kernel: &CubicSpline,
        rest_density: Real,
        solid_of: Vec<u32>,
    ) -> Self {
        let h = kernel.support();
        let domain = Aabb::from_points(&positions).unwrap_or(Aabb::new(Vec3::ZERO, Vec3::splat(h))).expanded(h);
        // Cells of the kernel support. (Half-support cells test 42 % fewer candidates but cost as much in cell
        // lookups: measured no faster at r = 0.025 m.)
        let mut grid = UniformGrid::new(domain, h);
        let mut positions = positions;
        grid.rebuild(&positions);
        let perm = z_order_permutation(&grid, &positions);
        permute_in_place(&mut positions, &perm);
        let mut frames = frames;
        permute_in_place(&mut frames, &perm);
        grid.rebuild(&positions);
        let volumes = akinci_volumes(&grid, &positions, kernel);
        let psi: Vec<Real> = volumes.iter().map(|v| rest_density * v).collect();
        let mut queries = Queries::new(walls, &perm, (&positions, &frames), &psi, &solid_of, (domain, h));
        let solid_boxes: Vec<Aabb> = meshes.iter().filter_map(|m| Aabb::from_points(&m.vertices)).collect();
        // The other static particles (only from `build`) are the solids' shells, inside their meshes' boxes.
        queries.tables = queries.walls.as_ref().and_then(|w| WallTables::build(w, kernel, &solid_boxes));
        Self { positions, volumes, psi, frames, grid, meshes, queries, maps: StaticMaps::default() }
    }

    /// Calls `f(ψᵦ, xᵦ)` for every boundary particle within `radius` (m) of `p`, in a fixed order: the same
    /// particles as `grid.for_each_within`, container walls found on their lattice.
    #[inline]
    pub fn for_each_within(&self, p: Vec3, radius: Real, mut f: impl FnMut(Real, Vec3)) {
        let q = &self.queries;
        if let Some(walls) = &q.walls {
            walls.for_each_within(p, radius, &mut f);
        }
        if !q.others_psi.is_empty() {
            q.others.for_each_within(p, radius, |b, xb| f(q.others_psi[b as usize], xb));
        }
    }

    /// The density pass's sums over the static boundary particles within the support of `kernel` around `p`
    /// (m): Σᵦ ψᵦ Wᵢᵦ, Σᵦ ψᵦ ∇Wᵢᵦ and the count. The container walls come from their tables where those serve
    /// `p` (to the accuracy measured in `wall_tables.rs`), else from the exact lattice query.
    #[inline]
    pub(crate) fn density_sums(&self, p: Vec3, kernel: &CubicSpline) -> WallSums {
        let h = kernel.support();
        let q = &self.queries;
        let tabled = q.tables.as_ref().filter(|t| t.support() == h).and_then(|t| t.density_sums(p));
        let mut sums = tabled.unwrap_or_default();
        let mut add = |psi: Real, xb: Vec3| {
            let (w, g) = kernel.w_and_grad(p - xb);
            sums.density += psi * w;
            sums.grad += psi * g;
            sums.count += 1;
        };
        if let (None, Some(walls)) = (tabled, &q.walls) {
            walls.for_each_within(p, h, &mut add);
        }
        if !q.others_psi.is_empty() {
            q.others.for_each_within(p, h, |b, xb| add(q.others_psi[b as usize], xb));
        }
        self.maps.add_density_sums(p, &mut sums);
        sums
    }

    /// The static boundary's friction sum Σᵦ ψᵦ βᵢᵦ (v·xᵢᵦ)/(|xᵢᵦ|² + ε h²) ∇Wᵢᵦ (kg/(s m⁴), ε = [`FRICTION_EPS`];
    /// Koschier et al. 2019, Sec. 5.1, with the no-slip boundary velocities of Morris et al. 1997: vᵢ − vᵦ =
    /// βᵢᵦ vᵢ, Morris et al. 1997) for a fluid particle at `p` (m) moving at `v` (m/s); walls from their tables
    /// where those serve `p`.
    #[inline]
    pub fn friction_sum(&self, p: Vec3, v: Vec3, kernel: &CubicSpline) -> Vec3 {
        let h = kernel.support();
        let eps = FRICTION_EPS * h * h;
        let q = &self.queries;
        let tabled = q.tables.as_ref().filter(|t| t.support() == h).and_then(|t| t.friction(p, v));
        let mut sum = tabled.unwrap_or(Vec3::ZERO);
        let mut add = |psi: Real, xb: Vec3, frame: Vec4| {
            let x = p - xb;
            let beta = super::morris::beta(p, xb, frame);
            sum += (psi * beta * v.dot(x) / (x.length_squared() + eps)) * kernel.grad(x);
        };
        if let (None, Some(walls)) = (tabled, &q.walls) {
            walls.for_each_within(p, h, |psi, xb| add(psi, xb, walls.frame_of(xb)));
        }
        if !q.others_psi.is_empty() {
            q.others.for_each_within(p, h, |b, xb| add(q.others_psi[b as usize], xb, q.others_frames[b as usize]));
        }
        if !self.maps.is_empty() {
            sum += self.maps.friction_sum(p, v);
        }
        sum
    }

    /// The same boundary with the volume maps `maps` added (their solids must not also be particles here).
    pub fn with_maps(mut self, maps: StaticMaps, meshes: Vec<TriangleMesh>) -> Self {
        self.maps = maps;
        self.meshes = meshes;
        self
    }

    /// The volume maps of the static boundary (empty with boundary particles).
    pub fn maps(&self) -> &StaticMaps {
        &self.maps
    }

    /// How the container walls' sums at `p` (m) are found for a kernel of support `h` (m): none near, a face or
    /// edge table, or the exact query (for measuring the tables' share).
    pub fn wall_region(&self, p: Vec3, h: Real) -> WallRegion {
        match (&self.queries.walls, self.queries.tables.as_ref().filter(|t| t.support() == h)) {
            (None, _) => WallRegion::Clear,
            (Some(_), None) => WallRegion::Exact,
            (Some(_), Some(t)) => t.region(p),
        }
    }

    /// Calls `f(solid, ψᵦ, xᵦ)` for every particle of a solid's shell within `radius` (m) of `p`, `solid` the
    /// index into the `solids` the boundary was built from. Container walls are skipped.
    #[inline]
    pub(crate) fn for_each_solid_particle_within(&self, p: Vec3, radius: Real, mut f: impl FnMut(usize, Real, Vec3)) {
        let q = &self.queries;
        if !q.others_psi.is_empty() {
            q.others.for_each_within(p, radius, |b, xb| {
                let solid = q.others_solid[b as usize];
                if solid != NO_SOLID {
                    f(solid as usize, q.others_psi[b as usize], xb);
                }
            });
        }
    }

    /// Number of solids the boundary was built from.
    pub fn solid_count(&self) -> usize {
        self.meshes.len()
    }

    /// The container walls' lattice (with ψ), if there is a container.
    #[cfg(test)]
    pub(crate) fn walls(&self) -> Option<&WallLattice> {
        self.queries.walls.as_ref()
    }

    /// Number of boundary particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
}

impl Queries {
    /// `perm[new] = old` took the positions (walls first) into their current order; `psi` is in that order;
    /// `solid_of` is in the order before `perm`.
    fn new(
        walls: Option<WallLattice>,
        perm: &[u32],
        (positions, frames): (&[Vec3], &[Vec4]),
        psi: &[Real],
        solid_of: &[u32],
        (domain, h): (Aabb, Real),
    ) -> Self {
        let n_walls = walls.as_ref().map_or(0, WallLattice::len);
        let mut wall_psi = vec![0.0; n_walls];
        let (mut others, mut others_psi, mut frames_in_order) = (Vec::new(), Vec::new(), Vec::new());
        let mut others_solid = Vec::new();
        for (new, &old) in perm.iter().enumerate() {
            if (old as usize) < n_walls {
                wall_psi[old as usize] = psi[new];
            } else {
                others.push(positions[new]);
                others_psi.push(psi[new]);
                frames_in_order.push(frames[new]);
                others_solid.push(solid_of[old as usize]);
            }
        }
        let walls = walls.map(|mut w| {
            w.set_psi(wall_psi);
            w
        });
        let mut grid = UniformGrid::new(domain, h);
        grid.rebuild(&others);
        // The grid reports its own indices, the positions' order here: ψ and frames are in that order already.
        Self { walls, tables: None, others: grid, others_psi, others_frames: frames_in_order, others_solid }
    }
}

/// Akinci 2012 eq. (4): Vᵦ = 1 / Σₖ W(xᵦ − xₖ), the sum over boundary particles within the support, self included.
pub(crate) fn akinci_volumes(grid: &UniformGrid, positions: &[Vec3], kernel: &CubicSpline) -> Vec<Real> {
    let h = kernel.support();
    positions
        .par_iter()
        .map(|&x| {
            let mut sum = 0.0;
            grid.for_each_within(x, h, |_, y| sum += kernel.w((x - y).length()));
            1.0 / sum
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::fill_box;
    use crate::solver::muller2003::lattice_sum;

    #[test]
    fn flat_wall_volume_matches_the_analytic_plane_integral() {
        // A single plane sampled at spacing s ≪ h: Σₖ Wᵦₖ → (1/s²) ∫ W dA = (2π/s²) ∫₀ʰ W(ρ) ρ dρ.
        let h: Real = 0.1;
        let kernel = CubicSpline::new(h);
        for s in [h / 4.0, h / 8.0] {
            let n = (3.0 * h / s) as i32;
            let positions: Vec<Vec3> =
                (-n..=n).flat_map(|i| (-n..=n).map(move |j| Vec3::new(i as Real * s, 0.0, j as Real * s))).collect();
            let meshes = Vec::new();
            let b = BoundaryParticles::from_positions(positions, meshes, &kernel, 1000.0);
            let centre = b.positions.iter().position(|p| p.length() < 1e-6).unwrap();
            let steps = 100_000;
            let dr = h as f64 / steps as f64;
            let integral: f64 = (0..steps)
                .map(|k| {
                    let rho = (k as f64 + 0.5) * dr;
                    kernel.w(rho as Real) as f64 * rho * dr
                })
                .sum();
            let analytic = (s as f64).powi(2) / (2.0 * std::f64::consts::PI * integral);
            let v = b.volumes[centre] as f64;
            assert!((v / analytic - 1.0).abs() < 0.01, "s = {s}: V = {v}, analytic {analytic}");
            assert!((b.psi[centre] as f64 / (1000.0 * v) - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn a_fluid_particle_resting_on_a_wall_reads_rest_density() {
        // Fluid fills the bottom of a container on the lattice the World uses; the boundary is the default
        // three-layer sampling. The density of particles one radius from the floor, a side wall and a corner edge
        // must be ρ₀ within 1 %.
        let r: Real = 0.01;
        let h = 4.0 * r;
        let rho0 = 1000.0;
        let kernel = CubicSpline::new(h);
        let container = Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.4, 0.4));
        let b = BoundaryParticles::build(Some(&container), &[], &SamplingParams::for_radius(r), &kernel, rho0);
        let fluid = fill_box(&Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.2, 0.4)), r);
        let mass = rho0 / lattice_sum(r, h, |r2| kernel.w(r2.sqrt()));
        let density = |x: Vec3| {
            let f: Real = fluid.iter().map(|&y| mass * kernel.w((x - y).length())).sum();
            let mut bsum = 0.0;
            b.grid.for_each_within(x, h, |j, y| {
                bsum += b.psi[j as usize] * kernel.w((x - y).length());
            });
            f + bsum
        };
        for probe in [Vec3::new(0.2 + r, r, 0.2 + r), Vec3::new(r, 0.1 + r, 0.2 + r), Vec3::new(r, r, 0.2 + r)] {
            let rho = density(probe);
            assert!((rho / rho0 - 1.0).abs() < 0.01, "density {rho} at {probe}");
        }
    }

    #[test]
    fn a_slab_through_the_walls_holds_the_fluid_like_a_plain_wall() {
        // A slab whose top is 3 cm above the floor reaches through the floor and both side walls (as `wave_tank`'s
        // beach does). A fluid particle resting on its top, in the middle and against a side wall, must read ρ₀
        // within 1.5 %, as on a plain floor. Measured: 0.02 % and 0.3 % low; with the slab's shell kept beyond the
        // walls 0.2 % and 4.3 % low (the weak spot where the fluid reached the container faces).
        let r: Real = 0.01;
        let h = 4.0 * r;
        let rho0 = 1000.0;
        let kernel = CubicSpline::new(h);
        let container = Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.4, 0.4));
        let slab = Solid {
            shape: crate::boundary::SolidShape::Box { half_extents: Vec3::new(0.1, 0.04, 0.25) },
            transform: crate::boundary::Transform { translation: Vec3::new(0.2, -0.01, 0.2), ..Default::default() },
            motion: crate::boundary::SolidMotion::Static,
            no_slip: false,
            inside: false,
        };
        let b = BoundaryParticles::build(Some(&container), &[slab], &SamplingParams::for_radius(r), &kernel, rho0);
        // Every particle outside the container is a wall particle (each of those lies beyond a face).
        let walls = b.queries.walls.as_ref().map_or(0, WallLattice::len);
        assert_eq!(b.positions.iter().filter(|p| !container.contains(**p)).count(), walls);
        let fluid = fill_box(&Aabb::new(Vec3::new(0.0, 0.03, 0.0), Vec3::new(0.4, 0.2, 0.4)), r);
        let mass = rho0 / lattice_sum(r, h, |r2| kernel.w(r2.sqrt()));
        for probe in [Vec3::new(0.2 + r, 0.03 + r, 0.2 + r), Vec3::new(0.2 + r, 0.03 + r, r)] {
            let f: Real = fluid.iter().map(|&y| mass * kernel.w((probe - y).length())).sum();
            let rho = f + b.density_sums(probe, &kernel).density;
            assert!((rho / rho0 - 1.0).abs() < 0.015, "density {rho} at {probe}");
        }
    }

    /// A static 0.08 × 0.06 × 0.1 m box standing on the floor y = 0 at (x, z) (m).
    fn box_on_floor(x: Real, z: Real) -> Solid {
        use crate::boundary::{SolidMotion, SolidShape, Transform};
        Solid {
            shape: SolidShape::Box { half_extents: Vec3::new(0.04, 0.03, 0.05) },
            transform: Transform { translation: Vec3::new(x, 0.03, z), ..Transform::default() },
            motion: SolidMotion::Static,
            no_slip: true,
            inside: false,
        }
    }

    #[test]
    fn lattice_and_grid_queries_find_the_same_particles_and_psi() {
        // Container walls (lattice) plus a solid touching the floor (grid): every query must see the same
        // (ψ, position) set as the plain grid over all particles.
        let r: Real = 0.01;
        let kernel = CubicSpline::new(4.0 * r);
        let container = Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.2, 0.25));
        let solid = box_on_floor(0.1, 0.1);
        let b = BoundaryParticles::build(Some(&container), &[solid], &SamplingParams::for_radius(r), &kernel, 1000.0);
        assert!(b.queries.walls.as_ref().is_some_and(|w| w.len() < b.len()) && !b.queries.others_psi.is_empty());
        let h = kernel.support();
        let key = |psi: Real, x: Vec3| [psi.to_bits(), x.x.to_bits(), x.y.to_bits(), x.z.to_bits()];
        for k in 0..3000 {
            let t = Vec3::new((k % 17) as Real / 16.0, (k / 17 % 13) as Real / 12.0, (k / 221) as Real / 13.0);
            let p = container.min + t * container.size();
            let mut fast = Vec::new();
            b.for_each_within(p, h, |psi, x| fast.push(key(psi, x)));
            let mut slow = Vec::new();
            b.grid.for_each_within(p, h, |j, x| slow.push(key(b.psi[j as usize], x)));
            fast.sort_unstable();
            slow.sort_unstable();
            assert_eq!(fast, slow, "at {p}");
        }
    }

    #[test]
    fn density_sums_match_the_grid_next_to_a_solid_on_the_floor() {
        // A box standing on the floor changes the ψ of the floor particles around it: the tables must not be used
        // there. Every probe's sums (tables or exact) must match the plain grid over all particles to the
        // lattice's in-plane ripple (see `wall_tables.rs`). Measured: 1.5e-3 ρ₀; 0.11 ρ₀ with the tables used next
        // to the solid too, or with the tables sampled under it.
        let r: Real = 0.01;
        let kernel = CubicSpline::new(4.0 * r);
        let h = kernel.support();
        let container = Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.2, 0.3));
        let solid = box_on_floor(0.2, 0.15);
        let b = BoundaryParticles::build(Some(&container), &[solid], &SamplingParams::for_radius(r), &kernel, 1000.0);
        let mut worst: Real = 0.0;
        for k in 0..4000 {
            let t = Vec3::new((k % 40) as Real / 39.0, (k / 40 % 10) as Real / 9.0 * 0.25, (k / 400) as Real / 9.0);
            let p = container.min + t * container.size();
            let s = b.density_sums(p, &kernel);
            let mut exact = 0.0;
            b.grid.for_each_within(p, h, |j, x| exact += b.psi[j as usize] * kernel.w((p - x).length()));
            worst = worst.max((s.density - exact).abs() / 1000.0);
        }
        assert!(worst < 3e-3, "largest |ΔS| {worst} ρ₀");
    }
}

#[cfg(test)]
mod solid_edge_tests {
    use super::*;
    use crate::boundary::sampling::fluid_to_keep;
    use crate::boundary::{SolidMotion, SolidShape, Transform};
    use crate::lattice::fill_box;
    use crate::solver::muller2003::lattice_sum;

    /// ρ₀ ∫ W(p − y) dy over the box |y − c|∞ ≤ a (kg/m³), by the midpoint rule on cells of r/10.
    fn exact_solid_density(p: Vec3, c: Vec3, a: Real, kernel: &CubicSpline, rho0: Real) -> f64 {
        let h = kernel.support();
        let d = h / 40.0;
        let mut sum = 0.0f64;
        for i in 0..80 {
            for j in 0..80 {
                for k in 0..80 {
                    let y = p - Vec3::splat(h) + (Vec3::new(i as Real, j as Real, k as Real) + 0.5) * d;
                    if (y - c).abs().max_element() <= a {
                        sum += kernel.w((p - y).length()) as f64;
                    }
                }
            }
        }
        sum * (d as f64).powi(3) * rho0 as f64
    }

    #[test]
    fn fluid_next_to_a_box_edge_or_corner_reads_rest_density() {
        // A static box with its faces on the fluid lattice's cell faces, in fluid trimmed as the World trims it.
        // A fluid particle one radius off a face, an edge and a corner must read ρ₀ within 1.5 %. Its boundary
        // sum Σ ψ W against the exact solid integral ρ₀ ∫ W over the box falls from the face to the edge and the
        // corner (the first layer sits r inside, so 2√2 r from a fluid particle over an edge): regression bounds
        // on that ratio, relative to the face's (docs/validation.md).
        let r: Real = 0.01;
        let (rho0, kernel) = (1000.0, CubicSpline::new(4.0 * r));
        let (c, a) = (Vec3::splat(0.2), 0.04);
        let solid = Solid {
            shape: SolidShape::Box { half_extents: Vec3::splat(a) },
            transform: Transform { translation: c, ..Transform::default() },
            motion: SolidMotion::Static,
            no_slip: false,
            inside: false,
        };
        let b = BoundaryParticles::build(None, &[solid], &SamplingParams::for_radius(r), &kernel, rho0);
        let lattice = fill_box(&Aabb::new(Vec3::ZERO, Vec3::splat(0.4)), r);
        let keep = fluid_to_keep(&lattice, &b.meshes, &b.grid, 2.0 * r);
        let fluid: Vec<Vec3> = lattice.iter().zip(&keep).filter(|k| *k.1).map(|k| *k.0).collect();
        let mass = rho0 / lattice_sum(r, kernel.support(), |r2| kernel.w(r2.sqrt()));
        let (face, edge, corner) = (Vec3::new(a + r, r, r), Vec3::new(a + r, a + r, r), Vec3::splat(a + r));
        let mut ratios = Vec::new();
        for (name, off) in [("face", face), ("edge", edge), ("corner", corner)] {
            let p = c + off;
            assert!(fluid.iter().any(|x| (*x - p).length() < 1e-5), "{name}: no fluid particle at {p}");
            let f: Real = fluid.iter().map(|&y| mass * kernel.w((p - y).length())).sum();
            let boundary = b.density_sums(p, &kernel).density;
            let exact = exact_solid_density(p, c, a, &kernel, rho0);
            println!("{name}: ρ = {:.1} kg/m³, Σ ψ W = {boundary:.2}, exact ρ₀ ∫ W = {exact:.2}", f + boundary);
            ratios.push((name, f + boundary, boundary as f64 / exact));
        }
        // Measured: 0.48 (edge) and 0.14 (corner) of the face's ratio, with and without the layers' gaps at the edges.
        for (&(name, rho, ratio), least) in ratios.iter().zip([1.0, 0.45, 0.13]) {
            assert!((rho / rho0 - 1.0).abs() < 0.015, "{name}: density {rho}");
            assert!(ratio >= least * ratios[0].2 - 1e-9, "{name}: Σ ψ W / exact {ratio}, face {}", ratios[0].2);
        }
    }
}

#[cfg(test)]
mod periodic_tests {
    use super::*;

    /// Along a periodic x the floor continues past the seam: its exact sums near the seam equal those one whole
    /// number of lattice steps away in the middle (no edge), the x faces have no walls, and the tables serve the
    /// seam as a plain face.
    #[test]
    fn walls_continue_across_a_periodic_axis() {
        let r = 0.01;
        let kernel = CubicSpline::new(4.0 * r);
        let h = kernel.support();
        let container = Aabb::new(Vec3::ZERO, Vec3::new(0.24, 0.3, 0.3));
        let sampling = SamplingParams::for_radius(r);
        let b = BoundaryParticles::build_periodic(
            (Some(&container), [true, false, false]),
            &[],
            &sampling,
            &kernel,
            1000.0,
        );
        // Only the y and z walls, reaching two supports past the x faces.
        assert!(b.positions.iter().all(|p| p.y < 0.0 || p.y > 0.3 || p.z < 0.0 || p.z > 0.3));
        assert!(b.positions.iter().any(|p| p.x < -2.0 * h) && b.positions.iter().any(|p| p.x > 0.24 + 2.0 * h));
        // The wall lattice's step along x: 0.24 m in 16 steps (≤ 1.5 r).
        let step = 0.015;
        let exact = |p: Vec3| {
            let mut s = 0.0;
            b.walls().unwrap().for_each_within(p, h, |psi, xb| s += psi * kernel.w((p - xb).length()));
            s
        };
        for (x, inner) in [(0.0, 8.0 * step), (0.5 * r, 0.5 * r + 8.0 * step), (0.2395, 0.2395 - 8.0 * step)] {
            let (p, q) = (Vec3::new(x, r, 0.15), Vec3::new(inner, r, 0.15));
            assert_eq!(b.wall_region(p, h), WallRegion::Face, "at {p}");
            let (at_seam, in_middle) = (exact(p), exact(q));
            assert!(in_middle > 100.0 && (at_seam - in_middle).abs() < 1e-5 * in_middle, "{at_seam} vs {in_middle}");
            let tabled = b.density_sums(p, &kernel).density;
            assert!((tabled - b.density_sums(q, &kernel).density).abs() < 1e-5 * in_middle, "tables at {p}");
        }
        // Nothing to feel near the x faces away from the floor.
        assert_eq!(b.density_sums(Vec3::new(0.0, 0.15, 0.15), &kernel).count, 0);
    }
}
