//! Emitters: faces that inject fluid at a fixed speed (plain data, SI units).
//!
//! An emitter is a flat face (a rectangle or a disc) centred on [`Emitter::position`] whose normal is the
//! direction the fluid leaves along. Its particles sit on the face's square lattice of spacing 2r (r the particle
//! radius). The fluid is thought of as a column extruded through the face at [`Emitter::speed`]: each step the
//! extruded length grows by `speed · Δt` (while `start ≤ t ≤ end`), and a new layer of particles is emitted
//! every time it grows by another 2r — as soon as the previous layer has moved one spacing away — placed
//! where the column's layer would be by then. The flux is thus `speed · (face lattice area) / (2r)³`
//! particles per second. What the world does with the layers (solids, existing fluid, the particle limit) is in
//! [`crate::emission`].

use crate::config::{invalid, positive};
use crate::{Aabb, ConfigError, Real, Vec3};

/// The outline of an emitting face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EmitterShape {
    /// A `width` × `height` rectangle (m): `width` along the horizontal axis of the face, `height` along the
    /// other one (see [`Emitter::face_axes`]).
    Rectangle {
        /// Extent along the face's first axis (m).
        width: Real,
        /// Extent along the face's second axis (m).
        height: Real,
    },
    /// A disc of `radius` (m).
    Disc {
        /// Radius (m).
        radius: Real,
    },
}

/// A face that emits fluid particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Emitter {
    /// Outline of the face.
    pub shape: EmitterShape,
    /// Centre of the emitting face (m).
    pub position: Vec3,
    /// Direction the fluid leaves along (unit vector; normalised where used).
    pub direction: Vec3,
    /// Speed of the emitted fluid (m/s).
    pub speed: Real,
    /// Time the emission starts (s).
    pub start: Real,
    /// Time the emission ends (s); `Real::INFINITY` for never.
    pub end: Real,
}

impl Emitter {
    /// The unit direction of emission.
    pub fn unit_direction(&self) -> Vec3 {
        self.direction.normalize_or(Vec3::X)
    }

    /// Two unit axes spanning the face, `(u, v)`: `u` (the rectangle's width) is horizontal, `Y × d`
    /// normalised (X for a vertical direction), `v = d × u` (the height; vertical for a horizontal jet).
    pub fn face_axes(&self) -> (Vec3, Vec3) {
        let d = self.unit_direction();
        let u = Vec3::Y.cross(d);
        let u = if u.length_squared() > 1e-8 { u.normalize() } else { Vec3::X };
        (u, d.cross(u).normalize())
    }

    /// The face's lattice points (m, world space) for particles of radius `radius` (m): a square lattice of
    /// spacing 2r centred on the face. A rectangle holds the whole cells that fit (`⌊width / 2r⌋` by
    /// `⌊height / 2r⌋`), a disc the cell centres within its radius (on a lattice that puts a point at its centre
    /// when the count across is odd, so that the points are symmetric).
    pub fn face_points(&self, radius: Real) -> Vec<Vec3> {
        let spacing = 2.0 * radius;
        let (u, v) = self.face_axes();
        let cells = |extent: Real| ((extent / spacing) + 1e-3).floor().max(0.0) as usize;
        let mut points = Vec::new();
        let mut grid = |nu: usize, nv: usize, keep: &dyn Fn(Real, Real) -> bool| {
            for j in 0..nv {
                for i in 0..nu {
                    let a = (i as Real - 0.5 * (nu as Real - 1.0)) * spacing;
                    let b = (j as Real - 0.5 * (nv as Real - 1.0)) * spacing;
                    if keep(a, b) {
                        points.push(self.position + a * u + b * v);
                    }
                }
            }
        };
        match self.shape {
            EmitterShape::Rectangle { width, height } => grid(cells(width), cells(height), &|_, _| true),
            EmitterShape::Disc { radius: disc } => {
                let n = cells(2.0 * disc);
                let limit = disc * disc * (1.0 + 1e-4);
                grid(n, n, &|a, b| a * a + b * b <= limit);
            }
        }
        points
    }

    /// The face's area (m²) from its outline (not its lattice).
    pub fn area(&self) -> Real {
        match self.shape {
            EmitterShape::Rectangle { width, height } => width * height,
            EmitterShape::Disc { radius } => std::f32::consts::PI * radius * radius,
        }
    }

    /// True while the emitter emits at time `t` (s).
    pub fn active_at(&self, t: f64) -> bool {
        t >= self.start as f64 && t <= self.end as f64
    }

    /// Checks sizes, direction, speed and times, and that the face lies inside `container` and `domain`;
    /// `key` is the scene-file path (e.g. `emitters[0]`), `radius` the particle radius (m).
    pub fn validate(
        &self,
        key: &str,
        radius: Real,
        container: &Aabb,
        domain: Option<&Aabb>,
    ) -> Result<(), ConfigError> {
        let spacing = 2.0 * radius;
        match self.shape {
            EmitterShape::Rectangle { width, height } => {
                positive(&format!("{key}.width"), width)?;
                positive(&format!("{key}.height"), height)?;
                for (name, v) in [("width", width), ("height", height)] {
                    if v < spacing * (1.0 - 1e-3) {
                        let expected = format!("at least one particle spacing (2 × particle_radius = {spacing} m)");
                        return Err(invalid(&format!("{key}.{name}"), v, &expected));
                    }
                }
            }
            EmitterShape::Disc { radius: disc } => {
                positive(&format!("{key}.radius"), disc)?;
                if disc < 0.5 * spacing * (1.0 - 1e-3) {
                    let expected = format!("at least half a particle spacing (particle_radius = {radius} m)");
                    return Err(invalid(&format!("{key}.radius"), disc, &expected));
                }
            }
        }
        if !(self.direction.is_finite() && self.direction.length() > 1e-6) {
            return Err(invalid(&format!("{key}.direction"), self.direction, "a non-zero vector (the flow direction)"));
        }
        positive(&format!("{key}.speed"), self.speed)?;
        if !(self.start.is_finite() && self.start >= 0.0) {
            return Err(invalid(&format!("{key}.start"), self.start, "a finite time ≥ 0 (s)"));
        }
        if self.end.is_nan() || self.end <= self.start {
            return Err(invalid(&format!("{key}.end"), self.end, &format!("a time after start = {} s", self.start)));
        }
        if !self.position.is_finite() {
            return Err(invalid(&format!("{key}.position"), self.position, "three finite numbers (m)"));
        }
        self.validate_placement(key, radius, container, domain)
    }

    /// Every face point must lie inside the container and the domain.
    fn validate_placement(
        &self,
        key: &str,
        radius: Real,
        container: &Aabb,
        domain: Option<&Aabb>,
    ) -> Result<(), ConfigError> {
        let points = self.face_points(radius);
        let place = format!("{:?}", self.position.to_array());
        for (what, b) in [("container", Some(container)), ("domain", domain)] {
            let Some(b) = b else { continue };
            if let Some(p) = points.iter().find(|p| !b.contains(**p)) {
                let expected = format!(
                    "a face inside the {what} (min = {:?}, max = {:?}); its lattice point {:?} is outside: move \
                     the emitter's position inwards or make it smaller",
                    b.min.to_array(),
                    b.max.to_array(),
                    p.to_array()
                );
                return Err(invalid(&format!("{key}.position"), &place, &expected));
            }
        }
        Ok(())
    }
}

/// How far one emitter has got: the column length extruded through its face and the layers emitted.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EmitterProgress {
    /// Length of fluid column extruded through the face since `start` (m).
    pub extruded: f64,
    /// Layers emitted (or skipped for the particle limit) so far.
    pub layers: u64,
}

impl EmitterProgress {
    /// Advances over the step `[t0, t1]` (s) of `emitter` and returns the offsets (m, along the direction from
    /// the face) of the layers due, each `spacing` (m) behind the one before: layer k is due once the column is
    /// `k · spacing` long, and sits `extruded − k · spacing` in front of the face.
    pub fn advance(&mut self, emitter: &Emitter, t0: f64, t1: f64, spacing: Real, due: &mut Vec<Real>) {
        due.clear();
        let (start, end) = (emitter.start as f64, emitter.end as f64);
        let (from, to) = (t0.max(start), t1.min(end));
        if to < from || t1 < start {
            return;
        }
        self.extruded += emitter.speed as f64 * (to - from);
        let spacing = spacing as f64;
        while self.layers as f64 * spacing <= self.extruded + 1e-9 * spacing {
            due.push((self.extruded - self.layers as f64 * spacing).max(0.0) as Real);
            self.layers += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jet(shape: EmitterShape) -> Emitter {
        Emitter { shape, position: Vec3::ONE, direction: Vec3::X, speed: 1.0, start: 0.0, end: Real::INFINITY }
    }

    #[test]
    fn rectangles_hold_whole_cells_and_discs_their_inner_points() {
        let e = jet(EmitterShape::Rectangle { width: 0.1, height: 0.04 });
        let p = e.face_points(0.01);
        assert_eq!(p.len(), 5 * 2);
        assert!(p.iter().all(|q| (q.x - 1.0).abs() < 1e-6));
        let b = Aabb::from_points(&p).unwrap();
        assert!((b.size() - Vec3::new(0.0, 0.02, 0.08)).length() < 1e-5, "{b:?}");
        let d = jet(EmitterShape::Disc { radius: 0.05 }).face_points(0.005);
        let ideal = std::f32::consts::PI * 0.05 * 0.05 / (0.01 * 0.01);
        assert!((d.len() as f32 - ideal).abs() / ideal < 0.05, "{} points, ideal {ideal}", d.len());
    }

    #[test]
    fn layers_are_due_every_spacing_of_extruded_column() {
        let e = Emitter { start: 0.1, end: 0.5, ..jet(EmitterShape::Disc { radius: 0.01 }) };
        let mut progress = EmitterProgress::default();
        let mut due = Vec::new();
        progress.advance(&e, 0.0, 0.05, 0.02, &mut due);
        assert!(due.is_empty());
        progress.advance(&e, 0.05, 0.11, 0.02, &mut due);
        assert_eq!(due.len(), 1);
        assert!((due[0] - 0.01).abs() < 1e-6, "{due:?}");
        progress.advance(&e, 0.11, 0.165, 0.02, &mut due);
        // A column 0.065 m long: layers 1, 2 and 3 are due, 0.045, 0.025 and 0.005 m out.
        assert_eq!(due.len(), 3, "{due:?}");
        assert!((due[2] - 0.005).abs() < 1e-6, "{due:?}");
        let mut total = progress.layers;
        let mut t = 0.165;
        while t < 1.0 {
            progress.advance(&e, t, t + 0.003, 0.02, &mut due);
            total += due.len() as u64;
            t += 0.003;
        }
        // 0.4 s at 1 m/s: a 0.4 m column, 21 layers (one at each end).
        assert_eq!(total, 21);
    }
}
