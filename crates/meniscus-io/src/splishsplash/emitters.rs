//! SPlisHSPlasH's `Emitters` array and the emitter keys of `Materials[0]`, onto `[[emitters]]`, `[domain]`
//! and `max_particles`:
//!
//! - `width`, `height`: particle counts in SPlisHSPlasH; a `type` 0 (box) emitter becomes a rectangle of
//!   `width · 2r` by `height · 2r`, a `type` 1 (circle) one a disc of radius `width · r` (its diameter is
//!   `width` particles);
//! - `translation` → `position`; the direction is the local x axis after `rotationAxis` / `rotationAngle`
//!   (radians). Meniscus puts a rectangle's width horizontal (its face axes, `Emitter::face_axes`), which is
//!   SPlisHSPlasH's local z when the rotation keeps the local y axis vertical; a rotation that rolls the face
//!   about the direction is warned about;
//! - `velocity` → `speed`, `emitStartTime` / `emitEndTime` → `start` / `end`;
//! - with `emitterReuseParticles` = true, SPlisHSPlasH takes the particles outside `emitterBoxMin` /
//!   `emitterBoxMax` away and emits them again: that box becomes `[domain]` (Meniscus removes them and emits new
//!   ones, the counts are the same). Without reuse the box does nothing in SPlisHSPlasH and is not mapped
//!   (warned about when given); `maxEmitterParticles` → `max_particles` = the fluid blocks' lattice count plus it.

use super::fluid::ImportedFluid;
use super::{Keyed, Reader, join, object};
use meniscus_sph::lattice_counts;
use meniscus_sph::{Aabb, Emitter, EmitterShape, Real, Transform, Vec3};
use serde_json::{Map, Value};

/// What the emitter keys give a scene.
#[derive(Debug, Default)]
pub(super) struct Flow {
    pub(super) emitters: Vec<Emitter>,
    pub(super) domain: Option<Aabb>,
    /// `max_particles` when `maxEmitterParticles` is given.
    pub(super) max_particles: Option<usize>,
}

/// Reads `Emitters` and the emitter keys of `Materials[0]` for particles of `radius` (m) and the initial
/// `fluid` (its blocks' and listed particles count towards `max_particles`; the meshes' fill is not counted).
pub(super) fn flow(
    root: &Map<String, Value>,
    r: &mut Reader,
    radius: Real,
    fluid: &ImportedFluid,
) -> Result<Flow, Keyed> {
    let mut out = Flow::default();
    if let Some(list) = r.get(root, "", "Emitters") {
        let list = list.as_array().ok_or(("Emitters".to_string(), "expected an array".to_string()))?;
        for (i, e) in list.iter().enumerate() {
            out.emitters.push(emitter(object(e, &format!("Emitters[{i}]"))?, &format!("Emitters[{i}]"), r, radius)?);
        }
    }
    let Some(material) = root.get("Materials").and_then(Value::as_array).and_then(|l| l.first()) else {
        return Ok(out);
    };
    let (m, path) = (object(material, "Materials[0]")?, "Materials[0]");
    let lo = r.vec3(m, path, "emitterBoxMin")?;
    let hi = r.vec3(m, path, "emitterBoxMax")?;
    let reuse = r.boolean(m, path, "emitterReuseParticles")?.unwrap_or(false);
    let domain = match (lo, hi) {
        (Some(lo), Some(hi)) => Some(Aabb::new(lo, hi)),
        (None, None) => None,
        _ => return Err((join(path, "emitterBoxMax"), "emitterBoxMin and emitterBoxMax go together".into())),
    };
    match (domain, reuse) {
        (Some(_), true) => {
            out.domain = domain;
            r.warnings.push(
                "Materials[0].emitterReuseParticles: the particles outside emitterBoxMin/Max are removed ([domain]) \
                 and the emitters emit new ones; the counts are SPlisHSPlasH's"
                    .into(),
            );
        }
        (Some(_), false) => r.warnings.push(
            "Materials[0].emitterBoxMin/Max: without emitterReuseParticles the box removes nothing in SPlisHSPlasH; \
             not mapped (no [domain])"
                .into(),
        ),
        (None, _) => {}
    }
    if let Some(extra) = r.number(m, path, "maxEmitterParticles")? {
        let blocks = fluid.blocks.iter().map(|b| lattice_counts(b, radius).iter().product::<usize>());
        let initial = blocks.sum::<usize>() + fluid.particles.len();
        out.max_particles = Some(initial + extra.max(0.0) as usize);
    }
    Ok(out)
}

fn emitter(e: &Map<String, Value>, path: &str, r: &mut Reader, radius: Real) -> Result<Emitter, Keyed> {
    let spacing = 2.0 * radius;
    let width = r.number(e, path, "width")?.unwrap_or(5.0);
    let height = r.number(e, path, "height")?.unwrap_or(5.0);
    let shape = match r.number(e, path, "type")?.unwrap_or(0.0) as i64 {
        0 => EmitterShape::Rectangle { width: width * spacing, height: height * spacing },
        1 => {
            if e.contains_key("height") {
                r.warnings.push(format!("{path}.height: a circle emitter's size is its width alone"));
            }
            EmitterShape::Disc { radius: width * radius }
        }
        t => return Err((join(path, "type"), format!("emitter type {t}: expected 0 (box) or 1 (circle)"))),
    };
    let rotation = Transform {
        rotation_axis: r.vec3(e, path, "rotationAxis")?.unwrap_or(Vec3::Y),
        rotation_angle_deg: r.number(e, path, "rotationAngle")?.unwrap_or(0.0).to_degrees(),
        ..Transform::default()
    }
    .rotation();
    let direction = rotation * Vec3::X;
    let emitter = Emitter {
        shape,
        position: r.vec3(e, path, "translation")?.unwrap_or(Vec3::ZERO),
        direction,
        speed: r.number(e, path, "velocity")?.unwrap_or(1.0),
        start: r.number(e, path, "emitStartTime")?.unwrap_or(0.0),
        end: r.number(e, path, "emitEndTime")?.unwrap_or(Real::INFINITY),
    };
    let (width_axis, _) = emitter.face_axes();
    if matches!(shape, EmitterShape::Rectangle { .. }) && width_axis.dot(rotation * Vec3::Z).abs() < 0.999 {
        r.warnings.push(format!(
            "{path}: the rotation turns the face about its direction; Meniscus keeps the rectangle's width \
             horizontal (along {:?})",
            width_axis.to_array()
        ));
    }
    Ok(emitter)
}

#[cfg(test)]
mod tests {
    use crate::splishsplash::parse_splishsplash_scene;
    use crate::{parse_scene, scene_to_native};
    use meniscus_sph::{EmitterShape, Vec3};

    /// The keys of SPlisHSPlasH's example `Emitter.json`: a box and a circle emitter, the emitter box and limit.
    const SCENE: &str = r#"{
      "Configuration": { "particleRadius": 0.025, "simulationMethod": 4 },
      "Materials": [ { "id": "Fluid", "maxEmitterParticles": 8000, "emitterReuseParticles": false,
                       "emitterBoxMin": [-2.0, -2.5, -2.0], "emitterBoxMax": [1.0, 4, 2.0] } ],
      "RigidBodies": [ { "geometryFile": "../models/UnitBox.obj", "translation": [0, 1, 0],
                         "scale": [2.6, 2.1, 1.0], "isWall": true } ],
      "Emitters": [
        { "width": 8, "height": 3, "translation": [-1.2, 0.75, 0.0], "rotationAxis": [1, 0, 0],
          "rotationAngle": 0, "velocity": 2, "type": 0, "emitEndTime": 2 },
        { "width": 7, "translation": [0.9, 0.3, 0.0], "rotationAxis": [0, 1, 0],
          "rotationAngle": 3.1415926535897932384626433832795, "velocity": 3, "type": 1,
          "emitStartTime": 2, "emitEndTime": 5 } ],
      "FluidBlocks": [ { "start": [-1.25, 0.0, -0.5], "end": [0.5, 0.2, 0.5] } ]
    }"#;

    #[test]
    fn emitters_map_onto_emitters_the_emitter_box_onto_the_domain() {
        let scene = parse_splishsplash_scene(SCENE, "e.json", "e", None).unwrap();
        let w = &scene.world;
        let [jet, disc] = w.emitters.as_slice() else { panic!("{:?}", w.emitters) };
        let EmitterShape::Rectangle { width, height } = jet.shape else { panic!("{:?}", jet.shape) };
        assert!((width - 0.4).abs() < 1e-6 && (height - 0.15).abs() < 1e-6, "8 × 3 particles: {width} × {height}");
        assert_eq!(
            (jet.position, jet.direction, jet.speed, jet.start, jet.end),
            (Vec3::new(-1.2, 0.75, 0.0), Vec3::X, 2.0, 0.0, 2.0)
        );
        assert_eq!(disc.shape, EmitterShape::Disc { radius: 0.175 });
        assert!((disc.direction - Vec3::NEG_X).length() < 1e-6, "{}", disc.direction);
        assert_eq!((disc.speed, disc.start, disc.end), (3.0, 2.0, 5.0));
        assert_eq!(w.domain, None, "without emitterReuseParticles the emitter box removes nothing");
        assert!(scene.warnings.iter().any(|m| m.contains("emitterBoxMin/Max")), "{:?}", scene.warnings);
        let reuse = SCENE.replace("\"emitterReuseParticles\": false", "\"emitterReuseParticles\": true");
        let reused = parse_splishsplash_scene(&reuse, "e.json", "e", None).unwrap().world.domain;
        assert_eq!(reused.map(|d| (d.min, d.max)), Some((Vec3::new(-2.0, -2.5, -2.0), Vec3::new(1.0, 4.0, 2.0))));
        // The initial fluid plus maxEmitterParticles.
        let initial = meniscus_sph::World::new(w.clone()).unwrap().particle_count();
        assert_eq!(w.max_particles, initial + 8000);
        assert!(scene.warnings.iter().all(|m| !m.contains("Emitters")), "{:?}", scene.warnings);
        let again = parse_scene(&scene_to_native(&scene, "e").toml, "converted", "e", None).unwrap();
        assert_eq!(again.world, scene.world);
    }

    #[test]
    fn a_scene_with_emitters_needs_no_fluid_blocks() {
        let text = SCENE.replace(r#"[ { "start": [-1.25, 0.0, -0.5], "end": [0.5, 0.2, 0.5] } ]"#, "[]");
        let scene = parse_splishsplash_scene(&text, "e.json", "e", None).unwrap();
        assert!(scene.world.fluid_blocks.is_empty() && scene.world.emitters.len() == 2);
        assert_eq!(scene.world.max_particles, 8000);
        let none = text.replace(r#""Emitters": ["#, r#""Emitters": [], "Unused": ["#);
        let e = parse_splishsplash_scene(&none, "e.json", "e", None).unwrap_err().to_string();
        assert!(e.contains("FluidBlocks"), "{e}");
    }

    #[test]
    fn bad_emitters_are_refused_by_key() {
        let e = parse_splishsplash_scene(&SCENE.replace("\"type\": 1", "\"type\": 2"), "e.json", "e", None);
        let e = e.unwrap_err().to_string();
        assert!(e.contains("Emitters[1].type"), "{e}");
        let e = parse_splishsplash_scene(&SCENE.replace("[0.9, 0.3, 0.0]", "[1.5, 0.3, 0.0]"), "e.json", "e", None);
        let e = e.unwrap_err().to_string();
        assert!(e.contains("emitters[1].position") && e.contains("container"), "{e}");
    }
}
