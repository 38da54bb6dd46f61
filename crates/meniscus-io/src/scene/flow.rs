//! `[[emitters]]`, `[[outflows]]` and `[domain]`: where fluid enters and leaves a scene during the run.

use super::{BoxSection, KeyedError};
use meniscus_sph::{Aabb, Emitter, EmitterShape, Real, Vec3};
use serde::Deserialize;

/// One `[[emitters]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct EmitterSection {
    /// `"rectangle"` (with `width`, `height`) or `"disc"` (with `radius`).
    shape: EmitterShapeName,
    /// Rectangle extent along the face's horizontal axis (m).
    width: Option<Real>,
    /// Rectangle extent along the face's other axis (m).
    height: Option<Real>,
    /// Disc radius (m).
    radius: Option<Real>,
    /// Centre of the emitting face (m).
    position: [Real; 3],
    /// Direction the fluid leaves along.
    direction: [Real; 3],
    /// Speed of the emitted fluid (m/s).
    speed: Real,
    /// Start of the emission (s).
    #[serde(default)]
    start: Real,
    /// End of the emission (s); none: until the run ends.
    end: Option<Real>,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum EmitterShapeName {
    Rectangle,
    Disc,
}

/// The emitters of a scene.
pub(super) fn emitters(sections: &[EmitterSection]) -> Result<Vec<Emitter>, KeyedError> {
    sections.iter().enumerate().map(|(i, s)| s.emitter(&format!("emitters[{i}]"))).collect()
}

/// The outflow boxes of a scene.
pub(super) fn outflows(sections: &[BoxSection]) -> Vec<Aabb> {
    sections.iter().map(|&b| b.into()).collect()
}

impl EmitterSection {
    fn emitter(&self, key: &str) -> Result<Emitter, KeyedError> {
        let missing =
            |what: &str, shape: &str| (format!("{key}.{what}"), format!("a {shape} emitter needs `{what}` (m)"));
        let extra = |what: &str, shape: &str| {
            (format!("{key}.{what}"), format!("a {shape} emitter has no `{what}`; remove it"))
        };
        let shape = match self.shape {
            EmitterShapeName::Rectangle => {
                if self.radius.is_some() {
                    return Err(extra("radius", "rectangle"));
                }
                EmitterShape::Rectangle {
                    width: self.width.ok_or_else(|| missing("width", "rectangle"))?,
                    height: self.height.ok_or_else(|| missing("height", "rectangle"))?,
                }
            }
            EmitterShapeName::Disc => {
                if let Some(what) = [("width", self.width), ("height", self.height)].iter().find(|w| w.1.is_some()) {
                    return Err(extra(what.0, "disc"));
                }
                EmitterShape::Disc { radius: self.radius.ok_or_else(|| missing("radius", "disc"))? }
            }
        };
        Ok(Emitter {
            shape,
            position: Vec3::from(self.position),
            direction: Vec3::from(self.direction),
            speed: self.speed,
            start: self.start,
            end: self.end.unwrap_or(Real::INFINITY),
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::parse_scene;
    use meniscus_sph::EmitterShape;

    const BASE: &str = r#"format = 1
[simulation]
particle_radius = 0.01
[container]
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
[fluid]
"#;

    const JET: &str = r#"
[[emitters]]
shape = "rectangle"
width = 0.1
height = 0.06
position = [0.05, 0.5, 0.5]
direction = [1.0, 0.0, 0.0]
speed = 1.5
end = 2.0

[[emitters]]
shape = "disc"
radius = 0.05
position = [0.5, 0.9, 0.5]
direction = [0.0, -1.0, 0.0]
speed = 1.0
start = 0.5

[[outflows]]
min = [0.9, 0.0, 0.0]
max = [1.0, 1.0, 1.0]

[domain]
min = [-0.1, -0.1, -0.1]
max = [1.1, 1.1, 1.1]
"#;

    fn error(text: &str) -> String {
        parse_scene(text, "a.toml", "a", None).unwrap_err().to_string()
    }

    #[test]
    fn emitters_outflows_and_the_domain_are_read_without_fluid_blocks() {
        let scene = parse_scene(&format!("{BASE}{JET}"), "a.toml", "a", None).unwrap();
        let w = &scene.world;
        assert_eq!(w.emitters.len(), 2);
        assert_eq!(w.emitters[0].shape, EmitterShape::Rectangle { width: 0.1, height: 0.06 });
        assert_eq!((w.emitters[0].speed, w.emitters[0].start, w.emitters[0].end), (1.5, 0.0, 2.0));
        assert_eq!((w.emitters[1].start, w.emitters[1].end), (0.5, f32::INFINITY));
        assert_eq!(w.outflows.len(), 1);
        assert_eq!(w.domain.map(|d| d.max.x), Some(1.1));
        assert!(w.fluid_blocks.is_empty());
    }

    #[test]
    fn bad_emitter_keys_and_values_are_named_with_their_line() {
        let jet = format!("{BASE}{JET}");
        let e = error(&jet.replace("speed = 1.5", "speed = -1.5"));
        assert!(e.contains("emitters[0].speed") && e.starts_with("a.toml:15:"), "{e}");
        let e = error(&jet.replace("position = [0.05, 0.5, 0.5]", "position = [0.05, 0.5, 0.02]"));
        assert!(e.contains("emitters[0].position") && e.contains("container") && e.starts_with("a.toml:13:"), "{e}");
        let e = error(&jet.replace("radius = 0.05", "radius = 0.05\nwidth = 0.1"));
        assert!(e.contains("emitters[1].width") && e.contains("disc"), "{e}");
        let e = error(&jet.replace("height = 0.06\n", ""));
        assert!(e.contains("emitters[0].height"), "{e}");
        let e = error(&jet.replace("speed = 1.0", "speed = 1.0\nrate = 3.0"));
        assert!(e.contains("unknown field `rate`") && e.contains("emitters.rate"), "{e}");
        let e = error(&jet.replace("shape = \"disc\"", "shape = \"hexagon\""));
        assert!(e.contains("hexagon") && e.contains("emitters.shape"), "{e}");
        let e = error(&jet.replace("start = 0.5", "start = 0.5\nend = 0.2"));
        assert!(e.contains("emitters[1].end"), "{e}");
        let e = error(&jet.replace("min = [0.9, 0.0, 0.0]", "min = [1.2, 0.0, 0.0]"));
        assert!(e.contains("outflows[0]") && e.contains("min < max"), "{e}");
        let e = error(&jet.replace("min = [0.9, 0.0, 0.0]", "min = [0.0, 0.0, 0.0]"));
        assert!(e.contains("emitters[0].position") && e.contains("outflows[0]"), "{e}");
        let e = error(&jet.replace("max = [1.1, 1.1, 1.1]", "max = [0.3, 1.1, 1.1]"));
        assert!(e.contains("emitters") && e.contains("domain"), "{e}");
        let e = error(&jet.replace("[domain]\nmin", "[domain]\nmn"));
        assert!(e.contains("unknown field `mn`"), "{e}");
    }

    #[test]
    fn a_scene_without_emitters_still_needs_fluid() {
        let e = error(BASE);
        assert!(e.contains("fluid") && e.contains("[[emitters]]"), "{e}");
    }
}
