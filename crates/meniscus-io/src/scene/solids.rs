//! `[[solids]]` tables: static obstacles given as a primitive shape or an OBJ mesh, placed by a transform.

use super::KeyedError;
use crate::builtin::builtin_mesh;
use crate::obj::{load_obj, parse_obj};
use glam::Quat;
use meniscus_sph::{Interpolation, Keyframe, Motion};
use meniscus_sph::{Real, Solid, SolidMotion, SolidShape, Transform, TriangleMesh, Vec3};
use serde::Deserialize;
use std::path::Path;

/// One `[[solids]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SolidSection {
    /// `"box"`, `"sphere"` or `"cylinder"`; exclusive with `mesh`.
    shape: Option<ShapeName>,
    /// An OBJ file, relative to the scene file (built-in scenes: a mesh shipped in `scenes/`).
    mesh: Option<String>,
    /// Box edge lengths (m).
    size: Option<[Real; 3]>,
    /// Sphere or cylinder radius (m).
    radius: Option<Real>,
    /// Cylinder height along its local y (m).
    height: Option<Real>,
    #[serde(default)]
    translation: [Real; 3],
    #[serde(default = "default_axis")]
    rotation_axis: [Real; 3],
    /// Degrees about `rotation_axis`.
    #[serde(default)]
    rotation_angle: Real,
    #[serde(default = "default_scale")]
    scale: [Real; 3],
    /// A prescribed motion (kinematic solid); exclusive with `dynamic`.
    motion: Option<MotionSection>,
    /// A free rigid body of uniform `density`, two-way coupled with the fluid.
    #[serde(default)]
    dynamic: bool,
    /// Density of a dynamic body (kg/m³).
    density: Option<Real>,
    /// `"no_slip"` (default) or `"free_slip"`.
    #[serde(default)]
    boundary: SlipName,
    /// The solid is everything outside the mesh: a container seen from inside (needs volume maps).
    #[serde(default)]
    inside: bool,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
enum SlipName {
    #[default]
    NoSlip,
    FreeSlip,
}

/// `motion = { type = "...", ... }` of a kinematic solid.
#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
enum MotionSection {
    /// Translation at `velocity` (m/s) until `until` (s, optional).
    ConstantVelocity { velocity: [Real; 3], until: Option<Real> },
    /// Translation `amplitude · sin(2π frequency t + phase)` (m, Hz, rad).
    Oscillation {
        amplitude: [Real; 3],
        frequency: Real,
        #[serde(default)]
        phase: Real,
    },
    /// Rotation at `rate` (rad/s, right-handed) about `axis` through `center` (m).
    Rotation { axis: [Real; 3], center: [Real; 3], rate: Real },
    /// Poses at times, relative to the initial placement.
    Keyframes {
        keys: Vec<KeySection>,
        #[serde(default)]
        interpolation: InterpolationName,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct KeySection {
    time: Real,
    #[serde(default)]
    translation: [Real; 3],
    #[serde(default = "default_axis")]
    rotation_axis: [Real; 3],
    #[serde(default)]
    rotation_angle_deg: Real,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
enum InterpolationName {
    #[default]
    Linear,
    Smooth,
}

impl MotionSection {
    fn motion(&self) -> Motion {
        match self {
            Self::ConstantVelocity { velocity, until } => {
                Motion::ConstantVelocity { velocity: Vec3::from(*velocity), until: *until }
            }
            Self::Oscillation { amplitude, frequency, phase } => {
                Motion::Oscillation { amplitude: Vec3::from(*amplitude), frequency: *frequency, phase: *phase }
            }
            Self::Rotation { axis, center, rate } => {
                Motion::Rotation { center: Vec3::from(*center), axis: Vec3::from(*axis), rate: *rate }
            }
            Self::Keyframes { keys, interpolation } => Motion::Keyframes {
                keys: keys
                    .iter()
                    .map(|k| {
                        let axis = Vec3::from(k.rotation_axis).normalize_or(Vec3::Y);
                        Keyframe {
                            time: k.time,
                            translation: Vec3::from(k.translation),
                            rotation: Quat::from_axis_angle(axis, k.rotation_angle_deg.to_radians()),
                        }
                    })
                    .collect(),
                interpolation: match interpolation {
                    InterpolationName::Linear => Interpolation::Linear,
                    InterpolationName::Smooth => Interpolation::Smooth,
                },
            },
        }
    }
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum ShapeName {
    Box,
    Sphere,
    Cylinder,
}

fn default_axis() -> [Real; 3] {
    [0.0, 1.0, 0.0]
}

fn default_scale() -> [Real; 3] {
    [1.0; 3]
}

/// The solids of a scene; `scene_path` is the scene file (`None` for built-ins) that mesh paths are relative to.
pub(super) fn solids(sections: &[SolidSection], scene_path: Option<&Path>) -> Result<Vec<Solid>, KeyedError> {
    sections.iter().enumerate().map(|(i, s)| s.solid(&format!("solids[{i}]"), scene_path)).collect()
}

impl SolidSection {
    fn solid(&self, key: &str, scene_path: Option<&Path>) -> Result<Solid, KeyedError> {
        let missing = |what: &str, shape: &str| (format!("{key}.{what}"), format!("a {shape} needs `{what}`"));
        let shape = match (self.shape, &self.mesh) {
            (Some(_), Some(_)) => {
                return Err((format!("{key}.mesh"), "give either `shape` or `mesh`, not both".into()));
            }
            (None, None) => {
                return Err((
                    key.into(),
                    "a solid needs `shape = \"box\"|\"sphere\"|\"cylinder\"` or `mesh = \"file.obj\"`".into(),
                ));
            }
            (None, Some(file)) => SolidShape::Mesh(mesh(file, scene_path).map_err(|m| (format!("{key}.mesh"), m))?),
            (Some(ShapeName::Box), None) => {
                let size = self.size.ok_or_else(|| missing("size", "box"))?;
                SolidShape::Box { half_extents: 0.5 * Vec3::from(size) }
            }
            (Some(ShapeName::Sphere), None) => {
                SolidShape::Sphere { radius: self.radius.ok_or_else(|| missing("radius", "sphere"))? }
            }
            (Some(ShapeName::Cylinder), None) => SolidShape::Cylinder {
                radius: self.radius.ok_or_else(|| missing("radius", "cylinder"))?,
                height: self.height.ok_or_else(|| missing("height", "cylinder"))?,
            },
        };
        let transform = Transform {
            translation: Vec3::from(self.translation),
            rotation_axis: Vec3::from(self.rotation_axis),
            rotation_angle_deg: self.rotation_angle,
            scale: Vec3::from(self.scale),
        };
        let motion = match (&self.motion, self.dynamic, self.density) {
            (Some(_), true, _) => {
                return Err((format!("{key}.dynamic"), "a solid is either kinematic (`motion`) or `dynamic`".into()));
            }
            (_, false, Some(_)) => {
                return Err((format!("{key}.density"), "`density` needs `dynamic = true`".into()));
            }
            (None, true, None) => {
                return Err((format!("{key}.density"), "a dynamic solid needs `density` (kg/m³)".into()));
            }
            (None, true, Some(density)) => SolidMotion::Dynamic { density },
            (Some(m), false, None) => SolidMotion::Kinematic(m.motion()),
            (None, false, None) => SolidMotion::Static,
        };
        Ok(Solid { shape, transform, motion, no_slip: self.boundary == SlipName::NoSlip, inside: self.inside })
    }
}

/// Loads `file` relative to the scene's folder, or from the meshes built into the binary for built-in scenes.
pub(super) fn mesh(file: &str, scene_path: Option<&Path>) -> Result<TriangleMesh, String> {
    match scene_path {
        Some(scene) => {
            let dir = scene.parent().unwrap_or(Path::new("."));
            load_obj(&dir.join(file)).map_err(|e| e.to_string())
        }
        None => {
            let text = builtin_mesh(file).ok_or_else(|| format!("no built-in mesh named {file}"))?;
            parse_obj(text).map_err(|e| e.to_string())
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::parse_scene;
    use meniscus_sph::{SolidShape, SolverConfig};

    const BASE: &str = r#"format = 1
[simulation]
particle_radius = 0.01
[container]
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
[fluid]
[[fluid.blocks]]
min = [0.0, 0.0, 0.0]
max = [0.2, 0.4, 0.2]
"#;

    #[test]
    fn dfsph_is_the_default_and_its_table_is_read() {
        let scene = parse_scene(BASE, "a.toml", "a", None).unwrap();
        assert!(matches!(scene.world.solver, SolverConfig::Dfsph(_)));
        let text = format!("{BASE}[solver.dfsph]\nmax_density_error = 0.0002\nxsph = 0.05\n");
        match parse_scene(&text, "a.toml", "a", None).unwrap().world.solver {
            SolverConfig::Dfsph(p) => assert_eq!((p.max_density_error, p.xsph), (0.0002, 0.05)),
            other => panic!("{other:?}"),
        }
        let e = parse_scene(&format!("{BASE}[solver.dfsph]\nmax_density_error = 0.00001\n"), "a.toml", "a", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("solver.dfsph.max_density_error") && e.starts_with("a.toml:12:"), "{e}");
    }

    #[test]
    fn primitive_solids_are_parsed_and_bad_ones_named() {
        let text = format!(
            "{BASE}[[solids]]\nshape = \"box\"\nsize = [0.2, 0.1, 0.2]\ntranslation = [0.5, 0.05, 0.5]\n\
             [[solids]]\nshape = \"cylinder\"\nradius = 0.05\nheight = 0.3\nrotation_angle = 90.0\n\
             rotation_axis = [1.0, 0.0, 0.0]\n"
        );
        let scene = parse_scene(&text, "a.toml", "a", None).unwrap();
        assert_eq!(scene.world.solids.len(), 2);
        assert!(matches!(scene.world.solids[0].shape, SolidShape::Box { half_extents } if half_extents.x == 0.1));
        assert_eq!(scene.world.solids[1].transform.rotation_angle_deg, 90.0);
        let e = parse_scene(&format!("{BASE}[[solids]]\nshape = \"sphere\"\n"), "a.toml", "a", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("solids[0].radius"), "{e}");
        let e = parse_scene(&format!("{BASE}[[solids]]\nshape = \"sphere\"\nradius = -1.0\n"), "a.toml", "a", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("solids[0].radius") && e.starts_with("a.toml:13:"), "{e}");
    }

    #[test]
    fn moving_and_dynamic_solids_are_parsed() {
        use meniscus_sph::Motion;
        use meniscus_sph::SolidMotion;
        let text = format!(
            "{BASE}[[solids]]\nshape = \"box\"\nsize = [0.1, 0.1, 0.1]\nboundary = \"free_slip\"\n\
             motion = {{ type = \"oscillation\", amplitude = [0.1, 0.0, 0.0], frequency = 0.5 }}\n\
             [[solids]]\nshape = \"box\"\nsize = [0.1, 0.1, 0.1]\n\
             motion = {{ type = \"keyframes\", interpolation = \"smooth\", keys = [{{ time = 0.0 }}, \
             {{ time = 1.0, translation = [0.1, 0.0, 0.0], rotation_axis = [0.0, 0.0, 1.0], rotation_angle_deg = 30.0 }}] }}\n\
             [[solids]]\nshape = \"box\"\nsize = [0.1, 0.1, 0.1]\ndynamic = true\ndensity = 500.0\n"
        );
        let scene = parse_scene(&text, "a.toml", "a", None).unwrap();
        let s = &scene.world.solids;
        assert!(
            matches!(s[0].motion, SolidMotion::Kinematic(Motion::Oscillation { frequency, .. }) if frequency == 0.5)
        );
        assert!(!s[0].no_slip && s[1].no_slip);
        assert!(matches!(&s[1].motion, SolidMotion::Kinematic(Motion::Keyframes { keys, .. }) if keys.len() == 2));
        assert_eq!(s[2].motion, SolidMotion::Dynamic { density: 500.0 });
        let e = parse_scene(
            &format!("{BASE}[[solids]]\nshape = \"box\"\nsize = [0.1, 0.1, 0.1]\ndynamic = true\n"),
            "a.toml",
            "a",
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("solids[0].density"), "{e}");
        let muller = format!(
            "{BASE}[solver]\nmethod = \"muller2003\"\n[[solids]]\nshape = \"box\"\nsize = [0.1, 0.1, 0.1]\ndynamic = true\ndensity = 500.0\n"
        );
        let e = parse_scene(&muller, "a.toml", "a", None).unwrap_err().to_string();
        assert!(e.contains("solids[0].dynamic") && e.contains("dfsph") && e.starts_with("a.toml:16:"), "{e}");
    }

    #[test]
    fn muller2003_takes_static_and_kinematic_solids() {
        use meniscus_sph::SolidMotion;
        let text = format!(
            "{BASE}[solver]\nmethod = \"muller2003\"\n[solver.muller2003]\nboundary_viscosity = 0.001\n\
             [[solids]]\nshape = \"box\"\nsize = [0.1, 0.1, 0.1]\ntranslation = [0.6, 0.05, 0.5]\n\
             [[solids]]\nshape = \"box\"\nsize = [0.1, 0.1, 0.1]\ntranslation = [0.6, 0.5, 0.5]\n\
             motion = {{ type = \"constant_velocity\", velocity = [0.0, -0.1, 0.0], until = 1.0 }}\n"
        );
        let scene = parse_scene(&text, "a.toml", "a", None).unwrap();
        let SolverConfig::Muller2003(p) = scene.world.solver else { panic!("{:?}", scene.world.solver) };
        assert_eq!(p.boundary_viscosity, 0.001);
        assert!(matches!(scene.world.solids[1].motion, SolidMotion::Kinematic(_)));
        let mut world = meniscus_sph::World::new(scene.world).unwrap();
        world.step().unwrap();
        assert_eq!(world.solid_poses().len(), 1);
        let e = parse_scene(
            &format!("{BASE}[solver]\nmethod = \"muller2003\"\n[solver.muller2003]\nboundary_viscosity = -1.0\n"),
            "a.toml",
            "a",
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("solver.muller2003.boundary_viscosity"), "{e}");
    }

    #[test]
    fn mesh_paths_are_relative_to_the_scene_file() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("meshes")).unwrap();
        std::fs::write(
            dir.path().join("meshes/tet.obj"),
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        )
        .unwrap();
        let scene_path = dir.path().join("scene.toml");
        std::fs::write(&scene_path, format!("{BASE}[[solids]]\nmesh = \"meshes/tet.obj\"\nscale = [0.1, 0.1, 0.1]\n"))
            .unwrap();
        let scene = crate::scene::load_scene_file(&scene_path).unwrap();
        assert!(matches!(&scene.world.solids[0].shape, SolidShape::Mesh(m) if m.triangles.len() == 4));
        std::fs::write(&scene_path, format!("{BASE}[[solids]]\nmesh = \"missing.obj\"\n")).unwrap();
        let e = crate::scene::load_scene_file(&scene_path).unwrap_err().to_string();
        assert!(e.contains("solids[0].mesh") && e.contains("missing.obj"), "{e}");
    }

    #[test]
    fn the_builtin_blob_mesh_is_closed_and_outward() {
        let mesh = crate::obj::parse_obj(crate::builtin::builtin_mesh("blob.obj").unwrap()).unwrap();
        let volume: f32 = (0..mesh.triangles.len())
            .map(|t| {
                let [a, b, c] = mesh.corners(t);
                a.dot(b.cross(c)) / 6.0
            })
            .sum();
        assert!(volume > 0.05, "signed volume {volume}");
        assert!(mesh.contains(meniscus_sph::Vec3::ZERO));
    }
}
