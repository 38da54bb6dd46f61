use super::*;
use crate::{parse_scene, scene_to_native};

/// A scene in SPlisHSPlasH's format, written for this test: a wall box, one block, WCSPH.
const WCSPH_SCENE: &str = r#"{
  "Configuration": {
    "particleRadius": 0.02,
    "simulationMethod": 0,
    "gravitation": [0, -9.81, 0],
    "cflMethod": 1,
    "cflFactor": 0.5,
    "cflMaxTimeStepSize": 0.004,
    "stopAt": 1.5,
    "numberOfStepsPerRenderUpdate": 4,
    "WCSPH": { "stiffness": 10000, "exponent": 7 }
  },
  "Materials": [ { "id": "Fluid", "density0": 998, "viscosityMethod": 1,
                   "Standard viscosity": { "viscosity": 0.02 }, "colorMapType": 1 } ],
  "RigidBodies": [ { "geometryFile": "../models/UnitBox.obj", "translation": [0, 1, 0], "scale": [2, 2, 1],
                     "rotationAxis": [1, 0, 0], "rotationAngle": 0, "isDynamic": false, "isWall": true,
                     "mapInvert": true, "mapResolution": [20, 20, 20] } ],
  "FluidBlocks": [ { "denseMode": 0, "start": [-0.5, 0, -0.5], "end": [0.5, 1, 0.5],
                     "translation": [-0.4, 0.05, 0], "scale": [0.52, 0.8, 0.88] } ]
}"#;

fn import(text: &str) -> Result<Scene, SceneError> {
    parse_splishsplash_scene(text, "test.json", "test", None)
}

#[test]
fn wcsph_scene_maps_onto_the_world_config() {
    let scene = import(WCSPH_SCENE).unwrap();
    let w = &scene.world;
    assert_eq!(w.particle_radius, 0.02);
    assert_eq!(w.gravity, Vec3::new(0.0, -9.81, 0.0));
    assert_eq!(w.container, Aabb::new(Vec3::new(-1.0, 0.0, -0.5), Vec3::new(1.0, 2.0, 0.5)));
    assert_eq!(w.fluid, FluidProperties { rest_density: 998.0, viscosity: 0.02, ..Default::default() });
    // scale ⊙ [start, end] + translation = [-0.66, -0.14] × [0.05, 0.85] × [-0.44, 0.44], sampled as
    // SPlisHSPlasH does: round(size / 2r) − 1 = 12, 19, 21 points from min + 2r, i.e. the Meniscus block
    // [min + r, min + r + 2r·n].
    let b = w.fluid_blocks[0];
    assert!((b.min - Vec3::new(-0.64, 0.07, -0.42)).abs().max_element() < 1e-6, "{b:?}");
    assert!((b.max - Vec3::new(-0.16, 0.83, 0.42)).abs().max_element() < 1e-6, "{b:?}");
    assert_eq!(meniscus_sph::fill_box(&b, 0.02).len(), 12 * 19 * 21);
    assert_eq!(w.time_step.max_dt, 0.004);
    assert!((w.time_step.cfl_factor - 0.2).abs() < 1e-7);
    let SolverConfig::Muller2003(p) = w.solver else { panic!("{:?}", w.solver) };
    assert!((p.stiffness - 10000.0 * 7.0 / 998.0).abs() < 1e-3, "{}", p.stiffness);
    assert_eq!(scene.end_time, 1.5);
    assert_eq!(scene.fps, DEFAULT_EXPORT_FPS);
}

#[test]
fn unsupported_keys_are_listed_in_a_warning() {
    let scene = import(WCSPH_SCENE).unwrap();
    let unused = scene.warnings.iter().find(|w| w.starts_with("keys not supported")).unwrap().clone();
    let all = scene.warnings.join("\n");
    for key in
        ["Configuration.numberOfStepsPerRenderUpdate", "Materials[0].colorMapType", "RigidBodies[0].mapResolution"]
    {
        assert!(all.contains(key), "`{key}` missing from the warnings:\n{all}");
    }
    for used in ["particleRadius", "density0", "Standard viscosity.viscosity", "FluidBlocks[0].start"] {
        assert!(!unused.contains(used), "`{used}` is used but listed:\n{unused}");
    }
    assert!(all.contains("WCSPH"), "the WCSPH mapping is stated:\n{all}");
}

#[test]
fn converted_scene_parses_back_to_the_same_world() {
    let scene = import(WCSPH_SCENE).unwrap();
    let toml = scene_to_native(&scene, "test").toml;
    let again = parse_scene(&toml, "converted.toml", "test", None).unwrap();
    assert_eq!(again.world, scene.world, "{toml}");
    assert_eq!((again.end_time, again.fps), (scene.end_time, scene.fps));
}

#[test]
fn refusals_name_the_key() {
    let pbf = WCSPH_SCENE.replace("\"simulationMethod\": 0", "\"simulationMethod\": 2");
    let e = import(&pbf).unwrap_err().to_string();
    assert!(e.contains("Configuration.simulationMethod") && e.contains("not supported"), "{e}");
    // IISPH's pressure solve enforces the rest density like DFSPH's: it runs as DFSPH with its maxError.
    let iisph = WCSPH_SCENE.replace("\"simulationMethod\": 0", "\"simulationMethod\": 3");
    let scene = import(&iisph).unwrap();
    assert!(matches!(scene.world.solver, SolverConfig::Dfsph(_)), "{:?}", scene.world.solver);
    assert!(scene.warnings.iter().any(|w| w.contains("IISPH") && w.contains("dfsph")), "{:?}", scene.warnings);
    // Zorilla, Ritter et al. 2020's per-particle k becomes σ = k/(2r)²; methods without a counterpart warn.
    let zr = iisph.replace(
        "\"viscosityMethod\": 1,",
        "\"surfaceTensionMethod\": 5, \"Zorilla, Ritter, et al. 2020\": { \"surfaceTension\": 0.1 }, \"viscosityMethod\": 1,",
    );
    let scene = import(&zr).unwrap();
    assert_eq!(scene.world.fluid.surface_tension, 0.1 / (4.0 * 0.02 * 0.02));
    let jeske = zr.replace("\"surfaceTensionMethod\": 5", "\"surfaceTensionMethod\": 4");
    let scene = import(&jeske).unwrap();
    assert_eq!(scene.world.fluid.surface_tension, 0.0);
    assert!(scene.warnings.iter().any(|w| w.contains("surfaceTensionMethod 4")), "{:?}", scene.warnings);
    let wcsph = zr.replace("\"simulationMethod\": 3", "\"simulationMethod\": 0");
    assert_eq!(import(&wcsph).unwrap().world.fluid.surface_tension, 0.0);
    // A rotated wall box is a container mesh seen from inside: volume maps, which WCSPH does not have.
    let rotated = WCSPH_SCENE.replace("\"rotationAngle\": 0", "\"rotationAngle\": 0.3");
    let e = import(&rotated).unwrap_err().to_string();
    assert!(e.contains("RigidBodies") && e.contains("DFSPH"), "{e}");
    let no_walls = WCSPH_SCENE
        .replace("\"isWall\": true", "\"isWall\": false")
        .replace("\"mapInvert\": true", "\"mapInvert\": false");
    let e = import(&no_walls).unwrap_err().to_string();
    assert!(e.contains("container"), "{e}");
    let e = import("{ \"Configuration\": [1, 2").unwrap_err().to_string();
    assert!(e.contains("invalid JSON") && e.contains("test.json:1:"), "{e}");
    let e = import(&WCSPH_SCENE.replace("\"particleRadius\": 0.02", "\"particleRadius\": \"big\"")).unwrap_err();
    assert!(e.to_string().contains("Configuration.particleRadius"), "{e}");
}

/// SPlisHSPlasH's own example scenes, when `MENISCUS_SPLISHSPLASH_SCENES` names a folder holding them
/// (`tests/fetch_splishsplash_scenes.sh` extracts them from the pysplishsplash wheel; CI sets the variable).
#[test]
fn splishsplash_example_scenes_import_when_available() {
    let Some(dir) = std::env::var_os("MENISCUS_SPLISHSPLASH_SCENES") else {
        eprintln!("MENISCUS_SPLISHSPLASH_SCENES not set: SPlisHSPlasH example scenes not tested here");
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    let dam = crate::load_scene_file(&dir.join("DamBreakModel.json")).unwrap();
    assert_eq!(dam.world.container, Aabb::new(Vec3::new(-2.0, 0.0, -0.75), Vec3::new(2.0, 3.0, 0.75)));
    assert_eq!(dam.world.particle_radius, 0.025);
    assert_eq!(dam.world.fluid.viscosity, 0.01);
    assert_eq!(dam.world.fluid_blocks.len(), 1);
    let SolverConfig::Dfsph(p) = dam.world.solver else { panic!("{:?}", dam.world.solver) };
    assert_eq!((p.max_density_error, p.max_divergence_error, p.min_iterations), (0.0005, 0.001, 2));
    let double = crate::load_scene_file(&dir.join("DoubleDamBreak.json")).unwrap();
    assert_eq!(double.world.fluid_blocks.len(), 2);
    // SPlisHSPlasH's particle counts (its log's "Number of fluid particles").
    let count = |w: &WorldConfig| w.fluid_blocks.iter().map(|b| meniscus_sph::fill_box(b, 0.025).len()).sum();
    assert_eq!((count(&dam.world), count(&double.world)), (6859usize, 4732usize));
    // `"isDynamic": 1` is a boolean there.
    let objects = crate::load_scene_file(&dir.join("DamBreakWithObjects.json"));
    if dir.join("DamBreakWithObjects.json").exists() {
        assert!(objects.unwrap().warnings.iter().any(|w| w.contains("RigidBodies[1]: dynamic")));
    }
    let half = 1.55;
    assert_eq!(
        double.world.container,
        Aabb::new(Vec3::new(-half, 1.5 - half, -half), Vec3::new(half, 1.5 + half, half))
    );
    let emitter = crate::load_scene_file(&dir.join("Emitter.json")).unwrap();
    assert_eq!(emitter.world.emitters.len(), 2);
    // emitterReuseParticles is false there: the emitter box removes nothing and is not mapped.
    let initial = meniscus_sph::World::new(emitter.world.clone()).unwrap().particle_count();
    assert!(emitter.world.domain.is_none() && emitter.world.max_particles == initial + 8000);
    // The GridModel scenes' fluid is partio's `particle_grid.bgeo` (a primitive attribute before its particles).
    // The zero-gravity cube of Zorilla, Ritter et al. 2020: IISPH as DFSPH, their k as σ = k/(2r)².
    let cube = crate::load_scene_file(&dir.join("SurfaceTension_NoGravCube_ZR2020.json")).unwrap();
    assert_eq!((cube.world.gravity, cube.world.fluid.surface_tension), (Vec3::ZERO, 0.1 / (4.0 * 0.02 * 0.02)));
    let SolverConfig::Dfsph(p) = cube.world.solver else { panic!("{:?}", cube.world.solver) };
    assert_eq!((p.max_density_error, p.max_iterations), (0.0001, 100));
    // Jeske et al. 2023's scenes are emitted: the open domain holds the emitters' whole faces.
    for name in ["FluidChain", "WaterBell", "CoveredSphere"] {
        let scene = crate::load_scene_file(&dir.join(format!("SurfaceTension_{name}_JWL+23.json"))).unwrap();
        meniscus_sph::World::new(scene.world).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    for name in ["Akinci2012", "Bender2019", "Koschier2017", "NoginaSellan2026"] {
        let grid = crate::load_scene_file(&dir.join(format!("GridModel_{name}.json"))).unwrap();
        assert_eq!(grid.world.fluid_particles.len(), 400, "GridModel_{name}");
    }
    for scene in [dam, double, emitter] {
        let again = parse_scene(&scene_to_native(&scene, "x").toml, "converted", &scene.name, None).unwrap();
        assert_eq!(again.world, scene.world);
    }
}

/// Found by fuzzing: a JSON syntax error right after a multi-byte character put the error location inside
/// the character, and slicing the text there panicked.
#[test]
fn regression_error_location_inside_a_multibyte_character() {
    let e = import("{\"\u{c0}").unwrap_err().to_string();
    assert!(e.contains("invalid JSON"), "{e}");
    assert_eq!(Location::of_offset("aÀb", 2).column, 2);
}

#[test]
fn dfsph_settings_map_from_percent_to_fractions() {
    let text = WCSPH_SCENE.replace("\"simulationMethod\": 0", "\"simulationMethod\": 4").replace(
        "\"WCSPH\": { \"stiffness\": 10000, \"exponent\": 7 }",
        "\"DFSPH\": { \"maxError\": 0.02, \"maxErrorV\": 0.2, \"minIterations\": 3, \"maxIterations\": 50, \
         \"maxIterationsV\": 40, \"enableDivergenceSolver\": false }",
    );
    let scene = import(&text).unwrap();
    let SolverConfig::Dfsph(p) = scene.world.solver else { panic!("{:?}", scene.world.solver) };
    assert!((p.max_density_error - 0.0002).abs() < 1e-9 && (p.max_divergence_error - 0.002).abs() < 1e-9);
    assert_eq!((p.min_iterations, p.max_iterations, p.max_divergence_iterations), (3, 50, 40));
    assert!(!p.divergence_solve);
    let unused = scene.warnings.iter().find(|w| w.starts_with("keys not supported")).unwrap();
    assert!(!unused.contains("DFSPH"), "{unused}");
}

#[test]
fn obstacles_become_static_solids_with_radians_turned_into_degrees() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("models")).unwrap();
    let tet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::fs::write(dir.path().join("models/tet.obj"), tet).unwrap();
    let obstacles = r#"{ "geometryFile": "../models/UnitBox.obj", "translation": [0.5, 0.1, 0], "scale": [0.2, 0.2, 0.2],
        "rotationAxis": [0, 1, 0], "rotationAngle": 1.5707963, "isDynamic": true },
      { "geometryFile": "models/tet.obj", "translation": [-0.5, 0.2, 0], "scale": [0.1, 0.1, 0.1] } ],"#;
    let text = WCSPH_SCENE.replacen("] } ],", &format!("] }}, {obstacles}"), 1);
    let path = dir.path().join("scene.json");
    std::fs::write(&path, &text).unwrap();
    let scene = crate::load_scene_file(&path).unwrap();
    let solids = &scene.world.solids;
    assert_eq!(solids.len(), 2, "{text}");
    assert!(matches!(solids[0].shape, SolidShape::Box { half_extents } if half_extents == Vec3::splat(0.5)));
    assert!((solids[0].transform.rotation_angle_deg - 90.0).abs() < 1e-4);
    assert!(matches!(&solids[1].shape, SolidShape::Mesh(m) if m.triangles.len() == 4));
    assert!(
        scene.warnings.iter().any(|w| w.contains("RigidBodies[1]") && w.contains("dynamic")),
        "{:?}",
        scene.warnings
    );
    let e = import(&text).unwrap_err().to_string();
    assert!(e.contains("RigidBodies[2].geometryFile") && e.contains("tet.obj"), "{e}");
}

#[test]
fn integers_are_booleans_as_in_splishsplash() {
    use super::reader::json_bool;
    assert_eq!(json_bool(&serde_json::json!(1)), Some(true));
    assert_eq!(json_bool(&serde_json::json!(0)), Some(false));
    assert_eq!(json_bool(&serde_json::json!(-2)), Some(true));
    assert_eq!(json_bool(&serde_json::json!(false)), Some(false));
    assert_eq!(json_bool(&serde_json::json!(0.5)), None);
    assert_eq!(json_bool(&serde_json::json!("true")), None);
    let ints = WCSPH_SCENE
        .replace("\"isDynamic\": false, \"isWall\": true", "\"isDynamic\": 0, \"isWall\": 1")
        .replace("\"mapInvert\": true", "\"mapInvert\": 0")
        .replace("\"simulationMethod\": 0", "\"simulationMethod\": 4")
        .replace(
            "\"WCSPH\": { \"stiffness\": 10000, \"exponent\": 7 }",
            "\"DFSPH\": { \"enableDivergenceSolver\": 0 }",
        );
    let scene = import(&ints).unwrap();
    assert_eq!(scene.world.container, Aabb::new(Vec3::new(-1.0, 0.0, -0.5), Vec3::new(1.0, 2.0, 0.5)));
    assert!(!scene.warnings.iter().any(|w| w.contains("dynamic")), "{:?}", scene.warnings);
    let SolverConfig::Dfsph(p) = scene.world.solver else { panic!("{:?}", scene.world.solver) };
    assert!(!p.divergence_solve);
    let dynamic = ints.replace("\"isDynamic\": 0", "\"isDynamic\": 1");
    let scene = import(&dynamic).unwrap();
    assert!(
        scene.warnings.iter().any(|w| w.contains("RigidBodies[0]") && w.contains("dynamic")),
        "{:?}",
        scene.warnings
    );
    let e = import(&ints.replace("\"isWall\": 1", "\"isWall\": 0.5")).unwrap_err().to_string();
    assert!(e.contains("RigidBodies[0].isWall") && e.contains("0.5"), "{e}");
}

#[test]
fn blocks_hold_splishsplash_lattice_points() {
    use super::fluid::splishsplash_block;
    use meniscus_sph::fill_box;
    // DamBreakModel.json: a unit block at translation (-1.45, 0.05, 0), r = 0.025: 19 points per axis, the
    // first one diameter 2r inside the block (SPlisHSPlasH: 6,859; Meniscus's own lattice gave 20³).
    let b = splishsplash_block([-1.95, 0.05, -0.5], [-0.95, 1.05, 0.5], 0.025).unwrap();
    let points = fill_box(&b, 0.025);
    assert_eq!(points.len(), 6859);
    let bounds = Aabb::from_points(&points).unwrap();
    assert!((bounds.min - Vec3::new(-1.9, 0.1, -0.45)).abs().max_element() < 1e-5, "{bounds:?}");
    assert!((bounds.max - Vec3::new(-1.0, 1.0, 0.45)).abs().max_element() < 1e-5, "{bounds:?}");
    // DoubleDamBreak.json's blocks: 0.7 × 0.75 × 0.7 m, 13 × 14 × 13 points each (4,732 for both).
    let b = splishsplash_block([0.8, 0.0, 0.8], [1.5, 0.75, 1.5], 0.025).unwrap();
    assert_eq!(fill_box(&b, 0.025).len(), 13 * 14 * 13);
    // Two diameters across: round(2) − 1 = 1 point, which SPlisHSPlasH leaves out as an empty block.
    assert_eq!(splishsplash_block([0.0; 3], [0.1, 1.0, 1.0], 0.025), Err([1, 19, 19]));
    let thin = WCSPH_SCENE.replace("\"scale\": [0.52, 0.8, 0.88]", "\"scale\": [0.08, 0.8, 0.88]");
    let e = import(&thin).unwrap_err().to_string();
    assert!(e.contains("FluidBlocks") && e.contains("non-empty"), "{e}");
}

/// A scene file in a temporary folder with a cube OBJ and a BGEO particle file beside it.
fn scene_with_fluid_models(models: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let cube = meniscus_sph::box_mesh(Vec3::splat(0.5));
    std::fs::write(dir.path().join("cube.obj"), crate::scene_write::mesh_to_obj(&cube)).unwrap();
    let frame = meniscus_sph::Frame {
        positions: vec![Vec3::new(0.1, 0.0, 0.0), Vec3::new(0.0, 0.05, 0.0)],
        velocities: vec![Vec3::ZERO; 2],
        densities: vec![1000.0; 2],
        pressures: vec![0.0; 2],
        ..Default::default()
    };
    crate::bgeo::write_particles_bgeo(&dir.path().join("drops.bgeo"), &frame, crate::bgeo::BgeoCompression::Gzip)
        .unwrap();
    let start = WCSPH_SCENE.find("\"FluidBlocks\"").unwrap();
    let text = format!("{}\"FluidModels\": [{models}]\n}}", &WCSPH_SCENE[..start]);
    let path = dir.path().join("scene.json");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

#[test]
fn fluid_models_fill_meshes_and_read_particle_files() {
    let models = r#"{ "particleFile": "cube.obj", "translation": [0, 0.5, 0], "scale": [0.4, 0.4, 0.4],
        "rotationAxis": [0, 1, 0], "rotationAngle": 1.5707963267948966, "resolutionSDF": [20, 20, 20] },
      { "particleFile": "drops.bgeo", "translation": [0.5, 0.5, 0], "scale": [2, 2, 2],
        "rotationAxis": [0, 0, 1], "rotationAngle": 1.5707963267948966 }"#;
    let (_dir, path) = scene_with_fluid_models(models);
    let scene = crate::load_scene_file(&path).unwrap();
    let w = &scene.world;
    assert!(w.fluid_blocks.is_empty());
    assert_eq!(w.fluid_meshes.len(), 1);
    let m = &w.fluid_meshes[0];
    assert_eq!((m.mesh.triangles.len(), m.transform.scale), (12, Vec3::splat(0.4)));
    assert!((m.transform.rotation_angle_deg - 90.0).abs() < 1e-4);
    // 0.4 m edge, 2r = 0.04 m: 10³ voxel centres.
    assert_eq!(m.fill(w.particle_radius).len(), 1000);
    // rotation · (2 p) + translation: (0.1, 0, 0) → (0, 0.2, 0) + (0.5, 0.5, 0).
    assert_eq!(w.fluid_particles.len(), 2);
    assert!((w.fluid_particles[0] - Vec3::new(0.5, 0.7, 0.0)).abs().max_element() < 1e-6, "{:?}", w.fluid_particles);
    assert!((w.fluid_particles[1] - Vec3::new(0.4, 0.5, 0.0)).abs().max_element() < 1e-6, "{:?}", w.fluid_particles);
    let unused = scene.warnings.iter().find(|w| w.starts_with("keys not supported")).cloned().unwrap_or_default();
    assert!(!unused.contains("FluidModels"), "{unused}");
    // Written as native [[fluid.meshes]] / [[fluid.particles]] with their files, and read back the same.
    let native = scene_to_native(&scene, "conv");
    assert!(native.toml.contains("[[fluid.meshes]]") && native.toml.contains("[[fluid.particles]]"), "{}", native.toml);
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in &native.meshes {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let toml_path = dir.path().join("conv.toml");
    std::fs::write(&toml_path, &native.toml).unwrap();
    let again = crate::load_scene_file(&toml_path).unwrap();
    assert_eq!(again.world, scene.world, "{}", native.toml);
}

#[test]
fn unsupported_fluid_models_are_refused_by_key() {
    for (model, expected) in [
        (r#"{ "particleFile": "fluid.vtk" }"#, ".vtk files are not supported"),
        (r#"{ "particleFile": "fluid.ply" }"#, "PLY meshes"),
        (r#"{ "particleFile": "cube.obj", "invert": 1 }"#, "inverted"),
        (r#"{ "particleFile": "missing.obj" }"#, "missing.obj"),
        (r#"{ "translation": [0, 0, 0] }"#, "missing"),
    ] {
        let (_dir, path) = scene_with_fluid_models(model);
        let e = crate::load_scene_file(&path).unwrap_err().to_string();
        assert!(e.contains("FluidModels[0]") && e.contains(expected), "{model}: {e}");
    }
    let (_dir, path) = scene_with_fluid_models(r#"{ "particleFile": "cube.obj", "translation": [5, 0, 0] }"#);
    let e = crate::load_scene_file(&path).unwrap_err().to_string();
    assert!(e.contains("fluid.meshes[0]") && e.contains("container"), "{e}");
}

#[test]
fn two_dimensional_scenes_are_refused() {
    let e = import(&WCSPH_SCENE.replace("\"stopAt\": 1.5,", "\"stopAt\": 1.5, \"sim2D\": true,")).unwrap_err();
    assert!(e.to_string().contains("Configuration.sim2D"), "{e}");
}

#[test]
fn implicit_viscosity_methods_map_to_the_implicit_solver() {
    let with = |method: u32, block: &str| {
        WCSPH_SCENE.replace("\"simulationMethod\": 0", "\"simulationMethod\": 4").replace(
            "\"viscosityMethod\": 1,\n                   \"Standard viscosity\": { \"viscosity\": 0.02 }",
            &format!("\"viscosityMethod\": {method}, \"{block}\": {{ \"viscosity\": 0.05, \"viscoMaxError\": 0.01, \"viscoMaxIter\": 50 }}"),
        )
    };
    let solver_of = |scene: &Scene| match scene.world.solver {
        SolverConfig::Dfsph(p) => p.viscosity_solver,
        other => panic!("{other:?}"),
    };
    let weiler = import(&with(7, "Weiler et al. 2018")).unwrap();
    assert_eq!(weiler.world.fluid.viscosity, 0.05);
    assert_eq!(solver_of(&weiler), ViscositySolver::Implicit { tolerance: 0.01, max_iterations: 50 });
    assert!(!weiler.warnings.iter().any(|w| w.contains("runs as the implicit")), "{:?}", weiler.warnings);
    // Method 6 (Takahashi 2015) also runs implicitly, with a note; Standard (1) stays explicit.
    let takahashi = import(&with(6, "Takahashi et al. 2015")).unwrap();
    assert!(matches!(solver_of(&takahashi), ViscositySolver::Implicit { .. }));
    assert!(
        takahashi.warnings.iter().any(|w| w.contains("viscosityMethod 6 runs as the implicit")),
        "{:?}",
        takahashi.warnings
    );
    let standard = import(&WCSPH_SCENE.replace("\"simulationMethod\": 0", "\"simulationMethod\": 4")).unwrap();
    assert_eq!(solver_of(&standard), ViscositySolver::Explicit);
}

#[test]
fn a_scene_without_a_wall_box_gets_an_open_domain() {
    let open = WCSPH_SCENE
        .replace("\"simulationMethod\": 0", "\"simulationMethod\": 4")
        .replace("\"isWall\": true", "\"isWall\": false")
        .replace("\"mapInvert\": true", "\"mapInvert\": false")
        .replace("\"viscosityMethod\": 1,", "\"viscosityMethod\": 7,")
        .replace(
            "\"Standard viscosity\": { \"viscosity\": 0.02 }",
            "\"Weiler et al. 2018\": { \"viscosity\": 5, \"viscosityBoundary\": 4 }",
        );
    let scene = import(&open).unwrap();
    let w = &scene.world;
    // The box is now a floor-like solid; the fluid block and it lie inside the domain, the domain inside the
    // container, which has no walls.
    assert_eq!(w.solids.len(), 1);
    let domain = w.domain.expect("an open domain removes what leaves it");
    let inside = |outer: &Aabb, inner: &Aabb| outer.min.cmple(inner.min).all() && outer.max.cmpge(inner.max).all();
    let solid = Aabb::new(Vec3::new(-1.0, 0.0, -0.5), Vec3::new(1.0, 2.0, 0.5));
    assert!(inside(&domain, &solid) && inside(&domain, &w.fluid_blocks[0]), "{domain:?}");
    assert!(inside(&w.container, &domain) && w.container != domain, "{:?} {domain:?}", w.container);
    let SolverConfig::Dfsph(p) = w.solver else { panic!("{:?}", w.solver) };
    assert!(matches!(p.boundary, BoundaryModel::VolumeMaps(VolumeMapParams { container_walls: false, .. })));
    assert_eq!((w.fluid.viscosity, p.boundary_viscosity), (5.0, 4.0), "viscosityBoundary is ν_b");
    assert!(scene.warnings.iter().any(|m| m.contains("open domain")), "{:?}", scene.warnings);
    assert!(!scene.warnings.iter().any(|m| m.contains("viscosityBoundary")), "{:?}", scene.warnings);
}
