//! Two-way coupling of free rigid bodies with the grid's pressure, after Batty, Bertails & Bridson 2007 ("A fast
//! variational framework for accurate solid-fluid coupling", SIGGRAPH, §4–5): each body's six velocity
//! components join the pressure solve. With the solve's unknown x = p Δt / (ρ₀ Δx) per liquid cell, the body's
//! generalised velocity U = (v, ω) after the step is U* + ρ₀ Δx³ M⁻¹ J̃ᵀ x, where row c of J̃ (6 numbers)
//! is Σ_f ±(1 − w_f) (e_a, (x_f − c_b) × e_a) over the faces of cell c the body closes (outward sign, w_f the
//! face's open fraction, x_f its centre, c_b the centre of mass): J̃ U is the flux the body's rigid motion
//! v + ω × (x − c_b) drives out of the cell through its closed parts, and Δx² J̃ᵀ p the pressure force and
//! torque on it (the discrete ∮ p n dA, its adjoint). Cell c's divergence then holds J̃ U, and the Poisson
//! matrix A becomes A + ρ₀ Δx³ J̃ M⁻¹ J̃ᵀ, still symmetric positive definite: the low-rank term is applied
//! matrix-free inside the conjugate gradients (MIC(0) stays that of A).
//!
//! Why implicit: the weak (staggered) coupling, which steps the body with the last solve's pressure, loses
//! stability for bodies lighter than the fluid they move (added mass); here the fluid's pressure and the body's
//! response are solved together, stable at any density ratio. Gravity and the penalty contacts (the rigid
//! module's, against the container and static solids through their signed distance) stay explicit.

use super::mac::MacGrid;
use super::solids::GridSolids;
use crate::boundary::MovingBoundary;
use crate::rigid::coupling::ContactWalls;
use crate::{Real, Vec3};
use glam::{DMat3, DVec3};
use rayon::prelude::*;

/// One body's rows of J̃ and its scaled inverse mass matrix ρ₀ Δx³ M⁻¹.
#[derive(Debug, Clone)]
pub(crate) struct BodyRows {
    /// (unknown, row of J̃: linear part (dimensionless), angular part (m)) for every liquid cell the body closes
    /// a face of, in unknown order.
    rows: Vec<(u32, [f64; 6])>,
    /// ρ₀ Δx³ / m (dimensionless).
    inverse_mass: f64,
    /// ρ₀ Δx³ I⁻¹ in world axes (1/m²).
    inverse_inertia: DMat3,
    /// ρ₀ Δx³ (kg): J̃ᵀ x times this is the pressure's impulse on the body (N·s, N·m·s).
    scale: f64,
}

impl BodyRows {
    /// J̃ᵀ s: a fixed-order sum over the rows (deterministic at any thread count).
    fn transpose_times(&self, s: &[f64]) -> [f64; 6] {
        let mut y = [0.0; 6];
        for (k, j) in &self.rows {
            let v = s[*k as usize];
            for (y, j) in y.iter_mut().zip(j) {
                *y += j * v;
            }
        }
        y
    }

    /// ρ₀ Δx³ M⁻¹ y.
    fn solve_mass(&self, y: [f64; 6]) -> [f64; 6] {
        let w = self.inverse_inertia * DVec3::new(y[3], y[4], y[5]);
        let m = self.inverse_mass;
        [m * y[0], m * y[1], m * y[2], w.x, w.y, w.z]
    }

    /// out += J̃ (ρ₀ Δx³ M⁻¹) J̃ᵀ s.
    pub(crate) fn add_low_rank(&self, s: &[f64], out: &mut [f64]) {
        let z = self.solve_mass(self.transpose_times(s));
        for (k, j) in &self.rows {
            out[*k as usize] += j.iter().zip(&z).map(|(a, b)| a * b).sum::<f64>();
        }
    }

    /// The pressure's impulse (N·s) and angular impulse about the centre of mass (N·m·s) on the body for the
    /// solution `x`: ρ₀ Δx³ J̃ᵀ x = Δt Δx² J̃ᵀ p.
    pub(crate) fn impulse(&self, x: &[f64]) -> (Vec3, Vec3) {
        let y = self.transpose_times(x).map(|v| v * self.scale);
        (DVec3::new(y[0], y[1], y[2]).as_vec3(), DVec3::new(y[3], y[4], y[5]).as_vec3())
    }
}

/// Each dynamic body of `bodies` on the grid: its rows of J̃ over the liquid cells `cells` (grid indices, in
/// unknown order) from the faces `solids` says it owns, and its mass matrix; `rest_density` ρ₀ (kg/m³).
pub(crate) fn body_rows(
    grid: &MacGrid,
    solids: &GridSolids,
    cells: &[u32],
    bodies: &MovingBoundary,
    rest_density: Real,
) -> Vec<BodyRows> {
    let dynamic: Vec<_> = bodies.solids.iter().filter_map(|s| s.body().map(|b| (s.solid_index, *b))).collect();
    let scale = rest_density as f64 * (grid.dx as f64).powi(3);
    let mut out: Vec<BodyRows> = dynamic
        .iter()
        .map(|(_, b)| BodyRows {
            rows: Vec::new(),
            inverse_mass: scale / b.mass as f64,
            inverse_inertia: b.inverse_inertia_world().as_dmat3() * scale,
            scale,
        })
        .collect();
    if dynamic.is_empty() {
        return out;
    }
    let slot = |mesh: usize| dynamic.iter().position(|(k, _)| *k == mesh);
    let entries: Vec<(usize, u32, [f64; 6])> = cells
        .par_iter()
        .enumerate()
        .flat_map_iter(|(k, &ci)| {
            let c = grid.cell_at(ci as usize);
            let mut found: Vec<(usize, u32, [f64; 6])> = Vec::new();
            for a in 0..3 {
                let d = grid.face_dims(a);
                for (sign, step) in [(1.0f64, 1usize), (-1.0, 0)] {
                    let mut fi = c;
                    fi[a] += step;
                    let f = fi[0] + d[0] * (fi[1] + d[1] * fi[2]);
                    let closed = 1.0 - solids.open.comp[a][f] as f64;
                    let Some(b) = solids.face_owner(a, f).and_then(slot).filter(|_| closed > 0.0) else {
                        continue;
                    };
                    let arm = (grid.face_position(a, fi) - dynamic[b].1.position).as_dvec3();
                    let axis = DVec3::AXES[a];
                    let torque = arm.cross(axis);
                    let row = [axis.x, axis.y, axis.z, torque.x, torque.y, torque.z].map(|v| sign * closed * v);
                    match found.iter_mut().find(|e| e.0 == b) {
                        Some(e) => e.2.iter_mut().zip(row).for_each(|(x, r)| *x += r),
                        None => found.push((b, k as u32, row)),
                    }
                }
            }
            found
        })
        .collect();
    for (b, k, row) in entries {
        out[b].rows.push((k, row));
    }
    out
}

/// The container and static solids push the bodies' boundary particles back through their signed distance: one
/// wall point a particle radius beyond the surface along the distance's gradient, as for volume-map walls.
impl ContactWalls for GridSolids {
    fn for_each_wall_point(&self, x: Vec3, radius: Real, f: &mut dyn FnMut(Vec3)) {
        let s = self.static_distance(x);
        if -s >= radius {
            return;
        }
        let h = 0.1 * radius;
        let d = |e: Vec3| self.static_distance(x + e * h) - self.static_distance(x - e * h);
        let into = Vec3::new(d(Vec3::X), d(Vec3::Y), d(Vec3::Z)).normalize_or_zero();
        if into != Vec3::ZERO {
            f(x + (radius - s) * into);
        }
    }
}
