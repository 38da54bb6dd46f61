//! Writes a [`Scene`] as a native TOML scene file (format 1) that parses back to the same [`WorldConfig`]:
//! every value is written, defaults included, with Rust's shortest round-trip float formatting. Mesh solids
//! are written as OBJ files beside the scene (exact coordinates), referenced by relative path.
//!
//! [`WorldConfig`]: meniscus_sph::WorldConfig

use crate::scene::{FORMAT_VERSION, Scene};
use meniscus_sph::DiffuseParams;
use meniscus_sph::{
    Aabb, EmitterShape, Real, Solid, SolidMotion, SolidShape, SolverConfig, Transform, TriangleMesh, Vec3, WorldConfig,
};
use meniscus_sph::{Interpolation, Motion};
use std::fmt::Write;

/// A float as TOML: shortest text that reads back to the same `f32`, always with a `.` or exponent.
fn num(v: Real) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) || !v.is_finite() { s.to_lowercase() } else { format!("{s}.0") }
}

fn vec3(v: Vec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

fn boxed(b: &Aabb) -> String {
    format!("min = {}\nmax = {}\n", vec3(b.min), vec3(b.max))
}

fn quoted(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A scene in native form: the TOML text and the OBJ files it refers to.
#[derive(Debug, Clone, PartialEq)]
pub struct NativeScene {
    /// The scene file's text.
    pub toml: String,
    /// `(file name, text)` of every mesh solid and fluid mesh (OBJ) and of the listed fluid particles (ASCII
    /// PLY), to be written beside the scene file.
    pub meshes: Vec<(String, String)>,
}

/// The scene as TOML text (format 1); mesh solids become `<mesh_stem>_solid<i>.obj` files.
pub fn scene_to_native(scene: &Scene, mesh_stem: &str) -> NativeScene {
    let mut meshes = Vec::new();
    let mut toml = scene_to_toml(scene);
    write_fluid_volumes(&mut toml, &scene.world, mesh_stem, &mut meshes);
    for (i, solid) in scene.world.solids.iter().enumerate() {
        let mesh_file = match &solid.shape {
            SolidShape::Mesh(m) => {
                let name = format!("{mesh_stem}_solid{i}.obj");
                meshes.push((name.clone(), mesh_to_obj(m)));
                Some(name)
            }
            _ => None,
        };
        write_solid(&mut toml, solid, mesh_file.as_deref());
    }
    NativeScene { toml, meshes }
}

/// `[[fluid.meshes]]` (each mesh as `<mesh_stem>_fluid<i>.obj`) and `[[fluid.particles]]` (all listed particles
/// in `<mesh_stem>_fluid_particles.ply`, ASCII, round-trip precision), their files added to `files`. Written
/// after the other tables, which TOML allows (the `fluid` table is still the same table).
fn write_fluid_volumes(t: &mut String, w: &WorldConfig, mesh_stem: &str, files: &mut Vec<(String, String)>) {
    for (i, m) in w.fluid_meshes.iter().enumerate() {
        let name = format!("{mesh_stem}_fluid{i}.obj");
        files.push((name.clone(), mesh_to_obj(&m.mesh)));
        write_placed_file(t, "fluid.meshes", &name, &m.transform);
    }
    if !w.fluid_particles.is_empty() {
        let name = format!("{mesh_stem}_fluid_particles.ply");
        files.push((name.clone(), points_to_ply(&w.fluid_particles)));
        write_placed_file(t, "fluid.particles", &name, &Transform::default());
    }
}

fn write_placed_file(t: &mut String, table: &str, file: &str, tr: &Transform) {
    let _ = writeln!(t, "\n[[{table}]]\nfile = {}", quoted(file));
    let _ = writeln!(t, "translation = {}", vec3(tr.translation));
    let _ = writeln!(t, "rotation_axis = {}", vec3(tr.rotation_axis));
    let _ = writeln!(t, "rotation_angle = {}", num(tr.rotation_angle_deg));
    let _ = writeln!(t, "scale = {}", vec3(tr.scale));
}

/// An ASCII PLY point cloud of `points` (m) with round-trip float precision.
pub fn points_to_ply(points: &[Vec3]) -> String {
    let mut t = format!(
        "ply\nformat ascii 1.0\ncomment Meniscus fluid particles (m)\nelement vertex {}\nproperty float x\n\
         property float y\nproperty float z\nend_header\n",
        points.len()
    );
    for p in points {
        let _ = writeln!(t, "{} {} {}", num(p.x), num(p.y), num(p.z));
    }
    t
}

/// OBJ text of `mesh` with round-trip float precision (1-based indices).
pub fn mesh_to_obj(mesh: &TriangleMesh) -> String {
    let mut t = String::new();
    for v in &mesh.vertices {
        let _ = writeln!(t, "v {} {} {}", num(v.x), num(v.y), num(v.z));
    }
    for [a, b, c] in &mesh.triangles {
        let _ = writeln!(t, "f {} {} {}", a + 1, b + 1, c + 1);
    }
    t
}

fn write_solid(t: &mut String, solid: &Solid, mesh_file: Option<&str>) {
    let _ = writeln!(t, "\n[[solids]]");
    match (&solid.shape, mesh_file) {
        (SolidShape::Box { half_extents }, _) => {
            let _ = writeln!(t, "shape = \"box\"\nsize = {}", vec3(2.0 * *half_extents));
        }
        (SolidShape::Sphere { radius }, _) => {
            let _ = writeln!(t, "shape = \"sphere\"\nradius = {}", num(*radius));
        }
        (SolidShape::Cylinder { radius, height }, _) => {
            let _ = writeln!(t, "shape = \"cylinder\"\nradius = {}\nheight = {}", num(*radius), num(*height));
        }
        (SolidShape::Mesh(_), file) => {
            let _ = writeln!(t, "mesh = {}", quoted(file.unwrap_or("mesh.obj")));
        }
    }
    let tr = &solid.transform;
    let _ = writeln!(t, "translation = {}", vec3(tr.translation));
    let _ = writeln!(t, "rotation_axis = {}", vec3(tr.rotation_axis));
    let _ = writeln!(t, "rotation_angle = {}", num(tr.rotation_angle_deg));
    let _ = writeln!(t, "scale = {}", vec3(tr.scale));
    if !solid.no_slip {
        let _ = writeln!(t, "boundary = \"free_slip\"");
    }
    if solid.inside {
        let _ = writeln!(t, "inside = true");
    }
    match &solid.motion {
        SolidMotion::Static => {}
        SolidMotion::Dynamic { density } => {
            let _ = writeln!(t, "dynamic = true\ndensity = {}", num(*density));
        }
        SolidMotion::Kinematic(motion) => {
            let _ = writeln!(t, "motion = {}", motion_table(motion));
        }
    }
}

/// A prescribed motion as an inline TOML table, in the keys `[[solids]]` reads.
fn motion_table(motion: &Motion) -> String {
    match motion {
        Motion::Static => "{ type = \"constant_velocity\", velocity = [0.0, 0.0, 0.0] }".into(),
        Motion::ConstantVelocity { velocity, until } => {
            let until = until.map(|u| format!(", until = {}", num(u))).unwrap_or_default();
            format!("{{ type = \"constant_velocity\", velocity = {}{until} }}", vec3(*velocity))
        }
        Motion::Oscillation { amplitude, frequency, phase } => format!(
            "{{ type = \"oscillation\", amplitude = {}, frequency = {}, phase = {} }}",
            vec3(*amplitude),
            num(*frequency),
            num(*phase)
        ),
        Motion::Rotation { center, axis, rate } => format!(
            "{{ type = \"rotation\", axis = {}, center = {}, rate = {} }}",
            vec3(*axis),
            vec3(*center),
            num(*rate)
        ),
        Motion::Keyframes { keys, interpolation } => {
            let keys: Vec<String> = keys
                .iter()
                .map(|k| {
                    let (axis, angle) = k.rotation.to_axis_angle();
                    format!(
                        "{{ time = {}, translation = {}, rotation_axis = {}, rotation_angle_deg = {} }}",
                        num(k.time),
                        vec3(k.translation),
                        vec3(axis),
                        num(angle.to_degrees())
                    )
                })
                .collect();
            let interpolation = match interpolation {
                Interpolation::Linear => "linear",
                Interpolation::Smooth => "smooth",
            };
            format!("{{ type = \"keyframes\", interpolation = \"{interpolation}\", keys = [{}] }}", keys.join(", "))
        }
    }
}

/// The scene as TOML text (format 1), without its solids (see [`scene_to_native`]).
fn scene_to_toml(scene: &Scene) -> String {
    let w = &scene.world;
    let mut t = String::new();
    let _ = writeln!(t, "format = {FORMAT_VERSION}");
    let _ = writeln!(t, "description = {}", quoted(&scene.description));
    let _ = writeln!(t, "\n[simulation]");
    let _ = writeln!(t, "particle_radius = {}", num(w.particle_radius));
    let _ = writeln!(t, "gravity = {}", vec3(w.gravity));
    let _ = writeln!(t, "end_time = {}", num(scene.end_time));
    let _ = writeln!(t, "fps = {}", num(scene.fps));
    let _ = writeln!(t, "max_particles = {}", w.max_particles);
    let _ = writeln!(t, "periodic = [{}]", w.periodic.map(|a| a.to_string()).join(", "));
    let _ = writeln!(t, "device = \"{}\"", w.device.name());
    let ts = &w.time_step;
    let _ = writeln!(t, "\n[time_step]");
    let _ = writeln!(t, "cfl_factor = {}", num(ts.cfl_factor));
    let _ = writeln!(t, "max_dt = {}", num(ts.max_dt));
    let _ = writeln!(t, "min_dt = {}", num(ts.min_dt));
    if let Some(v) = ts.abort_speed {
        let _ = writeln!(t, "abort_speed = {}", num(v));
    }
    // An open scene (a wall-less container around its [domain], no solid seen from inside) has no [container].
    let open = w.domain.is_some()
        && !w.solids.iter().any(|s| s.inside)
        && matches!(&w.solver, SolverConfig::Dfsph(d) if matches!(d.boundary, meniscus_sph::BoundaryModel::VolumeMaps(m) if !m.container_walls));
    if !open {
        let _ = write!(t, "\n[container]\n{}", boxed(&w.container));
    }
    let _ = writeln!(t, "\n[fluid]");
    let _ = writeln!(t, "rest_density = {}", num(w.fluid.rest_density));
    let _ = writeln!(t, "viscosity = {}", num(w.fluid.viscosity));
    if w.fluid.surface_tension != 0.0 {
        let _ = writeln!(t, "surface_tension = {}", num(w.fluid.surface_tension));
    }
    if w.fluid.adhesion != 0.0 {
        let _ = writeln!(t, "adhesion = {}", num(w.fluid.adhesion));
    }
    for b in &w.fluid_blocks {
        let _ = write!(t, "\n[[fluid.blocks]]\n{}", boxed(b));
    }
    write_solver(&mut t, &w.solver, w.fluid.viscosity);
    if let SolverConfig::Dfsph(meniscus_sph::DfsphParams {
        boundary: meniscus_sph::BoundaryModel::VolumeMaps(m), ..
    }) = &w.solver
    {
        let _ = writeln!(t, "\n[boundary]\nmethod = \"volume_map\"\nmap_spacing = {}", num(m.spacing));
    }
    write_flow(&mut t, w);
    write_probes(&mut t, &scene.probes);
    write_diffuse(&mut t, &scene.diffuse);
    t
}

/// `[probes]`, when the scene has any.
fn write_probes(t: &mut String, probes: &crate::scene::SceneProbes) {
    let set = &probes.set;
    if set.is_empty() {
        return;
    }
    let _ = writeln!(t, "\n[probes]");
    if let Some(rate) = probes.rate {
        let _ = writeln!(t, "rate = {}", num(rate));
    }
    for p in &set.points {
        let _ = writeln!(t, "\n[[probes.point]]\nname = {}", quoted(&p.name));
        let _ = writeln!(t, "position = {}\nradius = {}", vec3(p.position), num(p.radius));
    }
    for g in &set.heights {
        let [x, z] = g.position;
        let _ = writeln!(t, "\n[[probes.height]]\nname = {}\nposition = [{}, {}]", quoted(&g.name), num(x), num(z));
    }
    for f in &set.forces {
        let _ = writeln!(t, "\n[[probes.force]]\nname = {}\nsolid = {}", quoted(&f.name), f.solid);
    }
}

/// `[diffuse]`: every parameter, so the written scene simulates the same spray, foam and bubbles.
fn write_diffuse(t: &mut String, (enabled, p): &(bool, DiffuseParams)) {
    if !enabled && *p == DiffuseParams::default() {
        return;
    }
    let pair = |[a, b]: [Real; 2]| format!("[{}, {}]", num(a), num(b));
    let _ = writeln!(t, "\n[diffuse]\nenabled = {enabled}");
    let _ = writeln!(t, "trapped_air = {}\nwave_crest = {}", pair(p.trapped_air), pair(p.wave_crest));
    let _ = writeln!(t, "kinetic_energy = {}", pair(p.kinetic_energy));
    let _ = writeln!(t, "trapped_air_rate = {}\nwave_crest_rate = {}", num(p.trapped_air_rate), num(p.wave_crest_rate));
    let _ = writeln!(t, "lifetime = {}\nbuoyancy = {}\ndrag = {}", num(p.lifetime), num(p.buoyancy), num(p.drag));
    let _ = writeln!(t, "spray_below = {}\nbubble_above = {}", p.spray_below, p.bubble_above);
    let _ = writeln!(t, "max_particles = {}", p.max_particles);
}

/// `[[emitters]]`, `[[outflows]]` and `[domain]`, when the scene has them.
fn write_flow(t: &mut String, w: &meniscus_sph::WorldConfig) {
    for e in &w.emitters {
        let _ = writeln!(t, "\n[[emitters]]");
        let _ = match e.shape {
            EmitterShape::Rectangle { width, height } => {
                writeln!(t, "shape = \"rectangle\"\nwidth = {}\nheight = {}", num(width), num(height))
            }
            EmitterShape::Disc { radius } => writeln!(t, "shape = \"disc\"\nradius = {}", num(radius)),
        };
        let _ = writeln!(t, "position = {}\ndirection = {}", vec3(e.position), vec3(e.direction));
        let _ = writeln!(t, "speed = {}\nstart = {}", num(e.speed), num(e.start));
        if e.end.is_finite() {
            let _ = writeln!(t, "end = {}", num(e.end));
        }
    }
    for b in &w.outflows {
        let _ = write!(t, "\n[[outflows]]\n{}", boxed(b));
    }
    if let Some(d) = &w.domain {
        let _ = write!(t, "\n[domain]\n{}", boxed(d));
    }
}

/// `walls = "no_slip"` or `"free_slip"` where the wall viscosity is one of those, else the explicit value.
fn write_walls(t: &mut String, boundary_viscosity: Real, nu: Real) {
    let _ = if boundary_viscosity == 0.0 {
        writeln!(t, "walls = \"free_slip\"")
    } else if boundary_viscosity == nu {
        writeln!(t, "walls = \"no_slip\"")
    } else {
        writeln!(t, "boundary_viscosity = {}", num(boundary_viscosity))
    };
}

fn write_solver(t: &mut String, solver: &SolverConfig, nu: Real) {
    match solver {
        SolverConfig::Muller2003(p) => {
            let _ = writeln!(t, "\n[solver]\nmethod = \"muller2003\"\n\n[solver.muller2003]");
            let _ = writeln!(t, "stiffness = {}", num(p.stiffness));
            let _ = writeln!(t, "support_factor = {}", num(p.support_factor));
            let _ = writeln!(t, "wall_stiffness = {}", num(p.wall_stiffness));
            let _ = writeln!(t, "wall_damping = {}", num(p.wall_damping));
            if let Some(v) = p.speed_limit {
                let _ = writeln!(t, "speed_limit = {}", num(v));
            }
            let _ = writeln!(t, "clamp_negative_pressure = {}", p.clamp_negative_pressure);
            write_walls(t, p.boundary_viscosity, nu);
        }
        SolverConfig::Dfsph(p) => {
            let _ = writeln!(t, "\n[solver]\nmethod = \"dfsph\"\n\n[solver.dfsph]");
            let _ = writeln!(t, "max_density_error = {}", num(p.max_density_error));
            let _ = writeln!(t, "max_divergence_error = {}", num(p.max_divergence_error));
            let _ = writeln!(t, "min_iterations = {}", p.min_iterations);
            let _ = writeln!(t, "max_iterations = {}", p.max_iterations);
            let _ = writeln!(t, "max_divergence_iterations = {}", p.max_divergence_iterations);
            let _ = writeln!(t, "divergence_solve = {}", p.divergence_solve);
            let _ = writeln!(t, "xsph = {}", num(p.xsph));
            write_walls(t, p.boundary_viscosity, nu);
            if let meniscus_sph::ViscositySolver::Implicit { tolerance, max_iterations } = p.viscosity_solver {
                let _ = writeln!(t, "viscosity = \"implicit\"\nviscosity_tolerance = {}", num(tolerance));
                let _ = writeln!(t, "viscosity_max_iterations = {max_iterations}");
            }
            if p.viscosity_form == meniscus_sph::ViscosityForm::Morris {
                let _ = writeln!(t, "viscosity_form = \"morris\"");
            }
            match p.pair_gradients {
                meniscus_sph::PairGradients::Cached => {}
                meniscus_sph::PairGradients::Compact => {
                    let _ = writeln!(t, "pair_gradients = \"compact\"");
                }
                meniscus_sph::PairGradients::Recomputed => {
                    let _ = writeln!(t, "pair_gradients = \"recomputed\"");
                }
            }
        }
        SolverConfig::Flip(p) => {
            let method = solver.method();
            let _ = writeln!(t, "\n[solver]\nmethod = \"{method}\"\n\n[solver.flip]");
            if let Some(dx) = p.cell_size {
                let _ = writeln!(t, "cell_size = {}", num(dx));
            }
            let _ = writeln!(t, "flip_ratio = {}", num(p.flip_ratio));
            let _ = writeln!(t, "cfl_cells = {}", num(p.cfl_cells));
            let _ = writeln!(t, "max_dt = {}", num(p.max_dt));
            let _ = writeln!(t, "pressure_tolerance = {}", num(p.pressure_tolerance));
            let _ = writeln!(t, "max_pressure_iterations = {}", p.max_pressure_iterations);
            let preconditioner = match p.preconditioner {
                meniscus_sph::FlipPreconditioner::Mic0 => "mic0",
                meniscus_sph::FlipPreconditioner::Multigrid => "multigrid",
            };
            let _ = writeln!(t, "preconditioner = \"{preconditioner}\"");
            let _ = writeln!(t, "reseed = {}", p.reseed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BUILTIN_SCENES, load_scene, parse_scene};

    #[test]
    fn floats_keep_every_bit() {
        for v in [0.1f32, 1e-7, 0.0075, 3.0e5, 1.0 / 3.0, -9.81, 123456.79, 1e-30] {
            let text = num(v);
            assert_eq!(text.parse::<f32>().unwrap().to_bits(), v.to_bits(), "{text}");
            assert!(toml::from_str::<toml::Table>(&format!("x = {text}")).is_ok(), "{text} is not TOML");
        }
    }

    /// Every built-in scene (solids and meshes included) is written to a folder and read back from there.
    #[test]
    fn builtin_scenes_round_trip_to_the_same_world() {
        let dir = tempfile::tempdir().unwrap();
        for builtin in BUILTIN_SCENES {
            let scene = load_scene(builtin.name).unwrap();
            let native = scene_to_native(&scene, builtin.name);
            for (name, obj) in &native.meshes {
                std::fs::write(dir.path().join(name), obj).unwrap();
            }
            let path = dir.path().join(format!("{}.toml", builtin.name));
            std::fs::write(&path, &native.toml).unwrap();
            let again = crate::load_scene_file(&path).unwrap();
            assert_eq!(again.world, scene.world, "{}", native.toml);
            assert_eq!((again.end_time, again.fps), (scene.end_time, scene.fps));
        }
        let _ = parse_scene;
    }

    #[test]
    fn periodic_axes_round_trip() {
        let mut scene = load_scene("dam_break").unwrap();
        // 2 m and 1.5 m along x and z are whole numbers of spacings at the built-in's radius.
        scene.world.container = meniscus_sph::Aabb::new(
            meniscus_sph::Vec3::ZERO,
            meniscus_sph::Vec3::new(40.0, 20.0, 30.0) * 2.0 * scene.world.particle_radius,
        );
        scene.world.fluid_blocks = vec![scene.world.container];
        scene.world.periodic = [true, false, true];
        scene.world.device = meniscus_sph::ComputeDevice::Gpu;
        scene.world.validate().unwrap();
        let native = scene_to_native(&scene, "periodic");
        assert!(native.toml.contains("periodic = [true, false, true]"), "{}", native.toml);
        let again = parse_scene(&native.toml, "periodic.toml", "periodic", None).unwrap();
        assert_eq!(again.world.device, meniscus_sph::ComputeDevice::Gpu, "the device round-trips");
        assert_eq!(again.world, scene.world);
    }

    #[test]
    fn an_open_scene_round_trips_without_a_container() {
        let text = "format = 1\n[simulation]\nparticle_radius = 0.01\n[domain]\nmin = [-0.3, -0.2, -0.3]\n\
                    max = [0.3, 0.4, 0.3]\n[boundary]\nmethod = \"volume_map\"\n[[solids]]\nshape = \"box\"\n\
                    size = [0.3, 0.05, 0.3]\n[[fluid.blocks]]\nmin = [-0.05, 0.05, -0.05]\nmax = [0.05, 0.15, 0.05]\n";
        let scene = parse_scene(text, "open.toml", "open", None).unwrap();
        let native = scene_to_native(&scene, "open");
        assert!(!native.toml.contains("[container]"), "{}", native.toml);
        let again = parse_scene(&native.toml, "open.toml", "open", None).unwrap();
        assert_eq!(again.world, scene.world, "{}", native.toml);
    }

    #[test]
    fn probes_and_diffuse_parameters_round_trip() {
        let mut scene = load_scene("dam_break_impact").unwrap();
        assert!(!scene.probes.set.is_empty(), "the impact scene has its sensors");
        scene.probes.rate = Some(2500.0);
        scene.diffuse =
            (true, DiffuseParams { lifetime: 1.25, trapped_air: [3.0, 12.5], spray_below: 4, ..Default::default() });
        let native = scene_to_native(&scene, "impact");
        let again = parse_scene(&native.toml, "impact.toml", "impact", None).unwrap();
        assert_eq!(again.probes.set, scene.probes.set, "{}", native.toml);
        assert_eq!(again.probes.rate, scene.probes.rate);
        assert_eq!(again.diffuse, scene.diffuse, "{}", native.toml);
        let plain = load_scene("dam_break").unwrap();
        let text = scene_to_native(&plain, "plain").toml;
        assert!(!text.contains("[diffuse]") && !text.contains("[probes]"), "nothing to write: {text}");
    }

    #[test]
    fn emitters_outflows_and_the_domain_round_trip() {
        use meniscus_sph::{Emitter, Vec3};
        let mut scene = load_scene("dam_break").unwrap();
        let c = scene.world.container;
        let jet = Emitter {
            shape: EmitterShape::Rectangle { width: 0.1, height: 0.05 },
            position: c.center() + Vec3::new(0.0, 0.3, 0.0),
            direction: Vec3::new(0.6, -0.8, 0.0),
            speed: 1.25,
            start: 0.1,
            end: f32::INFINITY,
        };
        let disc = Emitter { shape: EmitterShape::Disc { radius: 0.04 }, end: 0.7, ..jet };
        scene.world.emitters = vec![jet, disc];
        scene.world.outflows = vec![Aabb::new(c.max - Vec3::splat(0.1), c.max)];
        scene.world.domain = Some(c.expanded(0.05));
        scene.world.validate().unwrap();
        let native = scene_to_native(&scene, "jet");
        assert!(native.toml.contains("[[emitters]]") && native.toml.contains("[domain]"), "{}", native.toml);
        let again = parse_scene(&native.toml, "jet.toml", "jet", None).unwrap();
        assert_eq!(again.world, scene.world, "{}", native.toml);
    }
}
