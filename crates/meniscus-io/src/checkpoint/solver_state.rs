//! The solver's typed state in a checkpoint (format version 3): a tag, then that solver's fields.
//!
//! ```text
//! tag u32: 0 stateless | 1 muller2003: clock f64 | 2 dfsph: κ̃ [f32], κ̃ᵛ [f32], last Δt f32, clock f64,
//!          bodies [position 3×f32, orientation xyzw 4×f32, velocity 3×f32, angular velocity 3×f32]
//!          | 3 grid: clock f64, affine [9×f32, row-major]
//!          | 4 grid with dynamic bodies: clock f64, affine [9×f32, row-major], bodies [as for dfsph]
//! ```
//!
//! A grid state without bodies keeps tag 3, so checkpoints written before tag 4 existed still read.

use super::{In, Out};
use glam::Quat;
use meniscus_sph::{BodyState, DfsphState, GridState, SolverState, Vec3};

pub(super) fn encode(o: &mut Out, state: &SolverState) {
    match state {
        SolverState::Stateless => o.u32(0),
        SolverState::Muller2003 { clock } => {
            o.u32(1);
            o.u64(clock.to_bits());
        }
        SolverState::Dfsph(d) => {
            o.u32(2);
            o.reals(&d.kappa);
            o.reals(&d.kappa_v);
            o.f32(d.last_dt);
            o.u64(d.clock.to_bits());
            encode_bodies(o, &d.bodies);
        }
        SolverState::Grid(g) => {
            o.u32(if g.bodies.is_empty() { 3 } else { 4 });
            o.u64(g.clock.to_bits());
            o.u64(g.affine.len() as u64);
            g.affine.iter().flatten().for_each(|row| row.to_array().into_iter().for_each(|x| o.f32(x)));
            if !g.bodies.is_empty() {
                encode_bodies(o, &g.bodies);
            }
        }
    }
}

pub(super) fn decode(i: &mut In) -> Result<SolverState, String> {
    Ok(match i.u32()? {
        0 => SolverState::Stateless,
        1 => SolverState::Muller2003 { clock: f64::from_bits(i.u64()?) },
        2 => {
            let (kappa, kappa_v, last_dt, clock) = (i.reals()?, i.reals()?, i.f32()?, f64::from_bits(i.u64()?));
            let bodies = decode_bodies(i)?;
            SolverState::Dfsph(DfsphState { kappa, kappa_v, last_dt, clock, bodies })
        }
        tag @ (3 | 4) => {
            let clock = f64::from_bits(i.u64()?);
            let n = i.len(9 * 4)?;
            let affine = (0..n).map(|_| Ok([vec3(i)?, vec3(i)?, vec3(i)?])).collect::<Result<_, String>>()?;
            let bodies = if tag == 4 { decode_bodies(i)? } else { Vec::new() };
            SolverState::Grid(GridState { clock, affine, bodies })
        }
        tag => return Err(format!("unknown solver state tag {tag}")),
    })
}

fn vec3(i: &mut In) -> Result<Vec3, String> {
    Ok(Vec3::new(i.f32()?, i.f32()?, i.f32()?))
}

fn encode_bodies(o: &mut Out, bodies: &[BodyState]) {
    o.u64(bodies.len() as u64);
    for b in bodies {
        let (p, q, v, w) = (b.position, b.orientation, b.linear_velocity, b.angular_velocity);
        [p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z].into_iter().for_each(|x| o.f32(x));
    }
}

fn decode_bodies(i: &mut In) -> Result<Vec<BodyState>, String> {
    let n = i.len(13 * 4)?;
    (0..n).map(|_| decode_body(i)).collect()
}

fn decode_body(i: &mut In) -> Result<BodyState, String> {
    let position = vec3(i)?;
    let orientation = Quat::from_xyzw(i.f32()?, i.f32()?, i.f32()?, i.f32()?);
    Ok(BodyState { position, orientation, linear_velocity: vec3(i)?, angular_velocity: vec3(i)? })
}
