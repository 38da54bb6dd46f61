//! Scene parser tests: every built-in parses, and bad files are rejected with the file, line and key.

use super::*;
use crate::BUILTIN_SCENES;

const GOOD: &str = r#"format = 1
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

fn error_of(text: &str) -> String {
    match parse_scene(text, "bad.toml", "bad", None) {
        Ok(_) => panic!("scene should have been rejected:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn every_builtin_scene_parses_and_validates() {
    for b in BUILTIN_SCENES {
        let scene = load_scene(b.name).unwrap_or_else(|e| panic!("{}: {e}", b.name));
        assert_eq!(scene.name, b.name);
        assert_eq!(scene.description, b.description, "description in {}.toml and builtin.rs differ", b.name);
    }
}

#[test]
fn minimal_scene_gets_documented_defaults() {
    let scene = parse_scene(GOOD, "good.toml", "good", None).unwrap();
    assert_eq!(scene.world.gravity, Vec3::new(0.0, -9.81, 0.0));
    assert_eq!(scene.world.fluid.rest_density, 1000.0);
    assert_eq!(scene.fps, 30.0);
    assert_eq!(scene.end_time, 2.0);
    assert_eq!(scene.world.fluid_blocks.len(), 1);
}

#[test]
fn unknown_key_is_named_with_its_line() {
    let text = GOOD.replace("particle_radius = 0.01", "particle_radius = 0.01\nparticle_radus = 0.02");
    let e = error_of(&text);
    assert!(e.starts_with("bad.toml:4:"), "{e}");
    assert!(e.contains("particle_radus"), "{e}");
}

#[test]
fn wrong_type_names_the_key() {
    let e = error_of(&GOOD.replace("particle_radius = 0.01", "particle_radius = \"small\""));
    assert!(e.starts_with("bad.toml:3:"), "{e}");
    assert!(e.contains("key `simulation.particle_radius`"), "{e}");
}

#[test]
fn non_positive_radius_is_rejected_at_its_line() {
    let e = error_of(&GOOD.replace("particle_radius = 0.01", "particle_radius = -0.01"));
    assert!(e.starts_with("bad.toml:3:"), "{e}");
    assert!(e.contains("simulation.particle_radius"), "{e}");
    assert!(e.contains("> 0"), "{e}");
}

#[test]
fn fluid_outside_the_container_is_rejected() {
    let e = error_of(&GOOD.replace("max = [0.2, 0.4, 0.2]", "max = [0.2, 1.4, 0.2]"));
    assert!(e.contains("fluid.blocks[0]"), "{e}");
    assert!(e.contains("inside the container"), "{e}");
    assert!(e.starts_with("bad.toml:8:"), "{e}");
}

#[test]
fn missing_required_key_is_reported() {
    let e = error_of(&GOOD.replace("particle_radius = 0.01\n", ""));
    assert!(e.contains("particle_radius"), "{e}");
}

#[test]
fn wrong_format_version_is_rejected() {
    let e = error_of(&GOOD.replace("format = 1", "format = 7"));
    assert!(e.starts_with("bad.toml:1:"), "{e}");
    assert!(e.contains("format 7"), "{e}");
}

#[test]
fn syntax_error_has_a_location() {
    let e = error_of(&GOOD.replace("[container]", "[container"));
    assert!(e.starts_with("bad.toml:4:"), "{e}");
}

#[test]
fn unknown_solver_method_is_rejected() {
    let e = error_of(&format!("{GOOD}[solver]\nmethod = \"magic\"\n"));
    assert!(e.contains("magic"), "{e}");
    assert!(e.contains("bad.toml:12:"), "{e}");
}

#[test]
fn too_many_particles_is_rejected_before_running() {
    let text = GOOD.replace("particle_radius = 0.01", "particle_radius = 0.0001");
    let scene = parse_scene(&text, "big.toml", "big", None).unwrap();
    let err = meniscus_sph::World::new(scene.world).unwrap_err();
    assert!(err.to_string().contains("limit of 50000000"), "{err}");
}

#[test]
fn unknown_scene_name_lists_the_builtins() {
    let e = load_scene("no_such_scene").unwrap_err().to_string();
    assert!(e.contains("dam_break"), "{e}");
}

/// The DFSPH wall viscosity of `GOOD` with `extra` lines added to `[solver.dfsph]` (and `[fluid] viscosity`).
fn dfsph_wall_viscosity(nu: &str, extra: &str) -> Real {
    let text = GOOD.replace("[fluid]\n", &format!("[fluid]\nviscosity = {nu}\n"))
        + &format!("[solver]\nmethod = \"dfsph\"\n[solver.dfsph]\n{extra}\n");
    match parse_scene(&text, "good.toml", "good", None).unwrap().world.solver {
        SolverConfig::Dfsph(p) => p.boundary_viscosity,
        other => panic!("expected DFSPH, got {other:?}"),
    }
}

#[test]
fn no_slip_walls_use_the_fluids_own_viscosity() {
    assert_eq!(dfsph_wall_viscosity("2.0e-6", "walls = \"no_slip\""), 2.0e-6);
    assert_eq!(dfsph_wall_viscosity("2.0e-6", "walls = \"free_slip\""), 0.0);
    assert_eq!(dfsph_wall_viscosity("2.0e-6", ""), 0.0, "free slip is the default");
    let text = GOOD.to_string() + "[solver]\nmethod = \"muller2003\"\n[solver.muller2003]\nwalls = \"no_slip\"\n";
    match parse_scene(&text, "good.toml", "good", None).unwrap().world.solver {
        SolverConfig::Muller2003(p) => assert_eq!(p.boundary_viscosity, 1.0e-6),
        other => panic!("expected Müller 2003, got {other:?}"),
    }
}

#[test]
fn walls_and_an_explicit_wall_viscosity_conflict() {
    let text = GOOD.to_string() + "[solver.dfsph]\nwalls = \"no_slip\"\nboundary_viscosity = 1.0e-3\n";
    let e = error_of(&text);
    assert!(e.contains("solver.dfsph.boundary_viscosity") && e.contains("both set"), "{e}");
    let e = error_of(&(GOOD.to_string() + "[solver.dfsph]\nwalls = \"sticky\"\n"));
    assert!(e.contains("walls") && e.contains("no_slip"), "{e}");
}

#[test]
fn the_viscosity_method_is_read_checked_and_written_back() {
    let dfsph = |extra: &str| {
        GOOD.replace("[fluid]\n", "[fluid]\nviscosity = 0.05\n")
            + &format!("[solver]\nmethod = \"dfsph\"\n[solver.dfsph]\n{extra}\n")
    };
    let solver_of = |text: &str| match parse_scene(text, "good.toml", "good", None).unwrap().world.solver {
        SolverConfig::Dfsph(p) => p.viscosity_solver,
        other => panic!("expected DFSPH, got {other:?}"),
    };
    assert_eq!(solver_of(&dfsph("")), ViscositySolver::Explicit, "explicit is the default");
    assert_eq!(solver_of(&dfsph("viscosity = \"explicit\"")), ViscositySolver::Explicit);
    assert_eq!(solver_of(&dfsph("viscosity = \"implicit\"")), ViscositySolver::IMPLICIT);
    let custom = dfsph("viscosity = \"implicit\"\nviscosity_tolerance = 1e-4\nviscosity_max_iterations = 40");
    let expected = ViscositySolver::Implicit { tolerance: 1.0e-4, max_iterations: 40 };
    assert_eq!(solver_of(&custom), expected);
    // Written back and read again: the same world.
    let scene = parse_scene(&custom, "good.toml", "good", None).unwrap();
    let native = crate::scene_write::scene_to_native(&scene, "good");
    let again = parse_scene(&native.toml, "good.toml", "good", None).unwrap();
    assert_eq!(again.world, scene.world, "{}", native.toml);
    // Errors name the key.
    let e = error_of(&dfsph("viscosity = \"implicit\"\nviscosity_tolerance = 0.5"));
    assert!(e.contains("solver.dfsph.viscosity_tolerance"), "{e}");
    let e = error_of(&dfsph("viscosity = \"implicit\"\nviscosity_max_iterations = 0"));
    assert!(e.contains("solver.dfsph.viscosity_max_iterations"), "{e}");
    let e = error_of(&dfsph("viscosity_tolerance = 1e-4"));
    assert!(e.contains("solver.dfsph.viscosity_tolerance") && e.contains("implicit"), "{e}");
    let e = error_of(&dfsph("viscosity = \"sticky\""));
    assert!(e.contains("viscosity") && e.contains("implicit"), "{e}");
}

/// [`GOOD`] with DFSPH and `extra` lines in `[solver.dfsph]`.
fn dfsph(extra: &str) -> String {
    GOOD.to_string() + &format!("[solver]\nmethod = \"dfsph\"\n[solver.dfsph]\n{extra}\n")
}

/// The DFSPH parameters of scene `text`.
fn dfsph_params(text: &str) -> meniscus_sph::DfsphParams {
    match parse_scene(text, "good.toml", "good", None).unwrap().world.solver {
        SolverConfig::Dfsph(p) => p,
        other => panic!("expected DFSPH, got {other:?}"),
    }
}

/// Scene `text` written back by `scene_to_native` parses to the same world.
fn assert_written_back(text: &str) {
    let scene = parse_scene(text, "good.toml", "good", None).unwrap();
    let native = crate::scene_write::scene_to_native(&scene, "good");
    assert_eq!(parse_scene(&native.toml, "good.toml", "good", None).unwrap().world, scene.world, "{}", native.toml);
}

#[test]
fn the_viscosity_form_is_read_checked_and_written_back() {
    let form_of = |text: &str| dfsph_params(text).viscosity_form;
    assert_eq!(form_of(&dfsph("")), meniscus_sph::ViscosityForm::Monaghan, "Monaghan is the default");
    let morris = dfsph("viscosity_form = \"morris\"");
    assert_eq!(form_of(&morris), meniscus_sph::ViscosityForm::Morris);
    assert_written_back(&morris);
    let e = error_of(&dfsph("viscosity_form = \"morris\"\nviscosity = \"implicit\""));
    assert!(e.contains("solver.dfsph.viscosity_form") && e.contains("explicit"), "{e}");
    let e = error_of(&dfsph("viscosity_form = \"brookshaw\""));
    assert!(e.contains("viscosity_form") && e.contains("morris"), "{e}");
}

const PROBES: &str = r#"
[[solids]]
shape = "box"
size = [0.1, 0.1, 0.1]
translation = [0.5, 0.5, 0.5]

[probes]
rate = 1000.0

[[probes.point]]
name = "P1"
position = [0.61, 0.003, 0.3]
radius = 0.0045

[[probes.height]]
name = "H1"
position = [0.3, 0.3]

[[probes.force]]
name = "box"
solid = 0
"#;

#[test]
fn probes_parse_in_the_documented_syntax() {
    let scene = parse_scene(&format!("{GOOD}{PROBES}"), "good.toml", "good", None).unwrap();
    let p = &scene.probes;
    assert_eq!(p.rate, Some(1000.0));
    assert_eq!(p.set.points[0].name, "P1");
    assert_eq!(p.set.points[0].position, Vec3::new(0.61, 0.003, 0.3));
    assert_eq!(p.set.points[0].radius, 0.0045);
    assert_eq!(p.set.heights[0].position, [0.3, 0.3]);
    assert_eq!((p.set.forces[0].name.as_str(), p.set.forces[0].solid), ("box", 0));
    assert!(parse_scene(GOOD, "good.toml", "good", None).unwrap().probes.set.is_empty());
}

#[test]
fn bad_probes_are_rejected_with_file_line_and_key() {
    let cases = [
        ("solid = 0", "solid = 3", "probes.force[0].solid", "does not exist"),
        ("name = \"H1\"", "name = \"P1\"", "probes.height[0].name", "used twice"),
        ("name = \"box\"", "name = \"  \"", "probes.force[0].name", "non-empty"),
        ("radius = 0.0045", "radius = 0.0", "probes.point[0].radius", "radius > 0"),
        ("position = [0.61, 0.003, 0.3]", "position = [1.61, 0.003, 0.3]", "probes.point[0].position", "outside"),
        ("position = [0.3, 0.3]", "position = [0.3, -0.3]", "probes.height[0].position", "outside"),
        ("rate = 1000.0", "rate = -1.0", "probes.rate", "samples per second"),
    ];
    for (from, to, key, what) in cases {
        let text = format!("{GOOD}{PROBES}");
        let line = text[..text.find(from).unwrap()].matches('\n').count() + 1;
        let text = text.replacen(from, to, 1);
        let e = error_of(&text);
        assert!(e.starts_with(&format!("bad.toml:{line}:")), "{to}: {e}");
        assert!(e.contains(&format!("key `{key}`")) && e.contains(what), "{to}: {e}");
    }
    let e = error_of(&format!("{GOOD}[probes]\n[[probes.point]]\nname = \"P\"\nposition = [0.1, 0.1, 0.1]\n"));
    assert!(e.contains("radius"), "a missing radius is named: {e}");
}

#[test]
fn periodic_axes_parse_and_default_to_none() {
    assert_eq!(parse_scene(GOOD, "good.toml", "good", None).unwrap().world.periodic, [false; 3]);
    let text = GOOD.replace("particle_radius = 0.01", "particle_radius = 0.01\nperiodic = [true, false, true]");
    assert_eq!(parse_scene(&text, "good.toml", "good", None).unwrap().world.periodic, [true, false, true]);
}

#[test]
fn periodic_axes_are_rejected_at_their_line_when_the_length_does_not_fit() {
    // 1.01 m is not a whole number of 0.02 m spacings.
    let text = GOOD
        .replace("particle_radius = 0.01", "particle_radius = 0.01\nperiodic = [true, false, false]")
        .replace("max = [1.0, 1.0, 1.0]", "max = [1.01, 1.0, 1.0]");
    let e = error_of(&text);
    assert!(e.starts_with("bad.toml:4:") && e.contains("simulation.periodic") && e.contains("whole number"), "{e}");
    // 0.1 m along z is shorter than three supports (3 × 0.04 m).
    let text = GOOD
        .replace("particle_radius = 0.01", "particle_radius = 0.01\nperiodic = [false, false, true]")
        .replace("max = [1.0, 1.0, 1.0]", "max = [1.0, 1.0, 0.1]")
        .replace("max = [0.2, 0.4, 0.2]", "max = [0.2, 0.4, 0.1]");
    let e = error_of(&text);
    assert!(e.contains("simulation.periodic") && e.contains("three kernel supports"), "{e}");
    let e = error_of(&GOOD.replace("particle_radius = 0.01", "particle_radius = 0.01\nperiodic = [true, false]"));
    assert!(e.contains("periodic"), "{e}");
}

#[test]
fn fluid_meshes_and_particle_files_are_read_relative_to_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let cube = meniscus_sph::box_mesh(Vec3::splat(0.5));
    std::fs::write(dir.path().join("cube.obj"), crate::scene_write::mesh_to_obj(&cube)).unwrap();
    std::fs::write(dir.path().join("drops.ply"), crate::scene_write::points_to_ply(&[Vec3::new(0.1, 0.2, 0.3)]))
        .unwrap();
    let base = "format = 1\n[simulation]\nparticle_radius = 0.01\n[container]\nmin = [0.0, 0.0, 0.0]\n\
                max = [1.0, 1.0, 1.0]\n[fluid]\n";
    let text = format!(
        "{base}[[fluid.meshes]]\nfile = \"cube.obj\"\ntranslation = [0.5, 0.5, 0.5]\nscale = [0.2, 0.2, 0.2]\n\
         [[fluid.particles]]\nfile = \"drops.ply\"\ntranslation = [0.1, 0.0, 0.0]\n"
    );
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, &text).unwrap();
    let scene = crate::load_scene_file(&path).unwrap();
    assert!(scene.world.fluid_blocks.is_empty());
    assert_eq!(scene.world.fluid_meshes[0].fill(0.01).len(), 1000);
    assert_eq!(scene.world.fluid_particles, vec![Vec3::new(0.2, 0.2, 0.3)]);
    std::fs::write(&path, text.replace("\"cube.obj\"", "\"nope.obj\"")).unwrap();
    let e = crate::load_scene_file(&path).unwrap_err().to_string();
    assert!(e.contains("fluid.meshes[0].file") && e.contains("nope.obj"), "{e}");
    std::fs::write(&path, text.replace("[0.5, 0.5, 0.5]", "[0.95, 0.5, 0.5]")).unwrap();
    let e = crate::load_scene_file(&path).unwrap_err().to_string();
    assert!(e.contains("fluid.meshes[0]") && e.contains("inside the container"), "{e}");
    std::fs::write(&path, base).unwrap();
    assert!(crate::load_scene_file(&path).unwrap_err().to_string().contains("[[fluid.blocks]]"));
}

#[test]
fn surface_tension_and_adhesion_are_read_and_checked() {
    let with = |extra: &str| GOOD.replace("[fluid]\n", &format!("[fluid]\n{extra}\n"));
    let scene = parse_scene(&with("surface_tension = 0.0728\nadhesion = 0.5"), "a.toml", "a", None).unwrap();
    assert_eq!((scene.world.fluid.surface_tension, scene.world.fluid.adhesion), (0.0728, 0.5));
    let plain = parse_scene(GOOD, "a.toml", "a", None).unwrap();
    assert_eq!((plain.world.fluid.surface_tension, plain.world.fluid.adhesion), (0.0, 0.0));
    for (extra, key) in [
        ("surface_tension = -0.1", "fluid.surface_tension"),
        ("surface_tension = nan", "fluid.surface_tension"),
        ("surface_tension = inf", "fluid.surface_tension"),
        ("surface_tension = 0.07\nadhesion = -1.0", "fluid.adhesion"),
        ("surface_tension = 0.07\nadhesion = nan", "fluid.adhesion"),
        ("adhesion = 0.5", "fluid.adhesion"),
    ] {
        let e = error_of(&with(extra));
        assert!(e.contains(key) && e.contains("bad.toml"), "{extra}: {e}");
    }
    // The other solvers refuse rather than ignore it.
    for method in ["muller2003", "flip"] {
        let text = format!("{}[solver]\nmethod = \"{method}\"\n", with("surface_tension = 0.0728"));
        let e = error_of(&text);
        assert!(e.contains("fluid.surface_tension") && e.contains("dfsph"), "{method}: {e}");
    }
}

#[test]
fn surface_tension_survives_the_scene_writer() {
    let text = GOOD.replace("[fluid]\n", "[fluid]\nsurface_tension = 0.0728\nadhesion = 0.25\n");
    let scene = parse_scene(&text, "a.toml", "a", None).unwrap();
    let written = crate::scene_to_native(&scene, "a").toml;
    let again = parse_scene(&written, "b.toml", "b", None).unwrap();
    assert_eq!(again.world.fluid, scene.world.fluid);
    let plain = crate::scene_to_native(&parse_scene(GOOD, "a.toml", "a", None).unwrap(), "a").toml;
    assert!(!plain.contains("surface_tension") && !plain.contains("adhesion"), "{plain}");
}

/// An open scene: fluid on a plate, no `[container]`, a `[domain]` that removes what leaves it.
const OPEN: &str = r#"format = 1
[simulation]
particle_radius = 0.01
[domain]
min = [-0.3, -0.2, -0.3]
max = [0.3, 0.4, 0.3]
[boundary]
method = "volume_map"
[[solids]]
shape = "box"
size = [0.3, 0.05, 0.3]
translation = [0.0, 0.0, 0.0]
[fluid]
[[fluid.blocks]]
min = [-0.05, 0.05, -0.05]
max = [0.05, 0.15, 0.05]
"#;

#[test]
fn an_open_scene_gets_a_wall_less_container_around_its_domain() {
    let scene = parse_scene(OPEN, "open.toml", "open", None).unwrap();
    let w = &scene.world;
    let margin = OPEN_DOMAIN_MARGIN_RADII * 0.01;
    let domain = w.domain.unwrap();
    assert!((w.container.min - (domain.min - Vec3::splat(margin))).length() < 1e-6, "{:?}", w.container);
    assert!((w.container.max - (domain.max + Vec3::splat(margin))).length() < 1e-6, "{:?}", w.container);
    let SolverConfig::Dfsph(d) = &w.solver else { panic!("dfsph expected") };
    assert!(matches!(d.boundary, BoundaryModel::VolumeMaps(m) if !m.container_walls), "{:?}", d.boundary);
    let particles = OPEN.replace("method = \"volume_map\"", "method = \"particles\"");
    let err = error_of(&particles);
    assert!(err.contains("boundary.method") && err.contains("volume_map"), "{err}");
    let closed = OPEN.replace("[domain]\nmin = [-0.3, -0.2, -0.3]\nmax = [0.3, 0.4, 0.3]\n", "");
    assert!(error_of(&closed).contains("[domain]"), "no container, no inside solid, no domain");
}

#[test]
fn the_grid_solvers_preconditioner_is_chosen_and_survives_the_scene_writer() {
    let flip = |extra: &str| format!("{GOOD}[solver]\nmethod = \"flip\"\n[solver.flip]\n{extra}");
    let params = |text: &str| match parse_scene(text, "a.toml", "a", None).unwrap().world.solver {
        meniscus_sph::SolverConfig::Flip(p) => p,
        other => panic!("{other:?}"),
    };
    assert_eq!(params(&flip("")).preconditioner, FlipPreconditioner::Multigrid);
    let scene = parse_scene(&flip("preconditioner = \"mic0\"\n"), "a.toml", "a", None).unwrap();
    let written = crate::scene_to_native(&scene, "a").toml;
    assert_eq!(params(&written).preconditioner, FlipPreconditioner::Mic0, "{written}");
    let e = error_of(&flip("preconditioner = \"jacobi\"\n"));
    assert!(e.contains("solver.flip.preconditioner") && e.contains("bad.toml:"), "{e}");
}

#[test]
fn the_pair_gradients_key_is_read_checked_and_written_back() {
    let mode_of = |text: &str| dfsph_params(text).pair_gradients;
    assert_eq!(mode_of(&dfsph("")), meniscus_sph::PairGradients::Cached, "cached is the default");
    for (key, mode) in
        [("recomputed", meniscus_sph::PairGradients::Recomputed), ("compact", meniscus_sph::PairGradients::Compact)]
    {
        let text = dfsph(&format!("pair_gradients = \"{key}\""));
        assert_eq!(mode_of(&text), mode);
        assert_written_back(&text);
    }
    let e = error_of(&dfsph("pair_gradients = \"none\""));
    assert!(e.contains("pair_gradients") && e.contains("recomputed"), "{e}");
}
