//! The `meniscus` binary end to end: exit codes, messages and output files.

mod common;

use common::{TINY_SCENE, meniscus, write_scene};

#[test]
fn run_writes_every_frame_and_a_pvd_series() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "tiny.toml", TINY_SCENE);
    let out = dir.path().join("out");
    let result = meniscus(&["run", &scene, "--out", out.to_str().unwrap(), "--quiet", "--threads", "2"]);
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let pvd = std::fs::read_to_string(out.join("tiny.pvd")).unwrap();
    // 0.1 s at 50 frames/s: frames at t = 0, 0.02, …, 0.1.
    assert_eq!(pvd.matches("<DataSet").count(), 6, "{pvd}");
    let frames = std::fs::read_dir(out.join("tiny")).unwrap().count();
    assert_eq!(frames, 6, "one file per frame, no temporary files left");
    let stdout = String::from_utf8_lossy(&result.stdout);
    // DFSPH: "0 particles outside" would hold by construction (its last-resort guard puts particles back on the
    // container face); the guard's count can fail. Measured 0 here: in 0.1 s the surge does not reach the far wall.
    assert!(stdout.contains("particle-steps/s"), "{stdout}");
    assert!(stdout.contains("(0 particle-steps put back on a container face by the last-resort guard)"), "{stdout}");
}

#[test]
fn ply_format_writes_point_clouds() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "tiny.toml", TINY_SCENE);
    let out = dir.path().join("out");
    let result = meniscus(&["run", &scene, "--out", out.to_str().unwrap(), "-q", "--format", "ply", "--until", "0.02"]);
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    assert!(out.join("tiny/particles_00000.ply").exists());
}

#[test]
fn bad_scene_exits_2_and_names_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let bad = TINY_SCENE.replace("particle_radius = 0.02", "particle_radius = 0");
    let scene = write_scene(dir.path(), "bad.toml", &bad);
    for command in ["check", "run"] {
        let out = dir.path().join("out");
        let result =
            meniscus(&[command, &scene, "--out", out.to_str().unwrap()][..if command == "check" { 2 } else { 4 }]);
        assert_eq!(result.status.code(), Some(2), "{command}");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(stderr.contains("bad.toml:4:") && stderr.contains("simulation.particle_radius"), "{stderr}");
        assert!(!out.exists(), "nothing may be written for a rejected scene");
    }
}

#[test]
fn unknown_scene_exits_2() {
    let result = meniscus(&["check", "no_such_scene_anywhere"]);
    assert_eq!(result.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&result.stderr).contains("built-in scenes: dam_break"));
}

#[test]
fn scenes_lists_every_builtin() {
    let result = meniscus(&["scenes"]);
    assert!(result.status.success());
    let stdout = String::from_utf8_lossy(&result.stdout);
    for name in ["dam_break", "double_dam_break", "drop"] {
        assert!(stdout.contains(name), "{stdout}");
    }
}

#[test]
fn check_accepts_every_builtin() {
    for name in ["dam_break", "double_dam_break", "drop"] {
        let result = meniscus(&["check", name]);
        assert!(result.status.success(), "{name}: {}", String::from_utf8_lossy(&result.stderr));
        assert!(String::from_utf8_lossy(&result.stdout).contains("ok"));
    }
}

#[test]
fn unstable_simulation_exits_1_and_keeps_frames() {
    let dir = tempfile::tempdir().unwrap();
    let unstable = format!(
        "{TINY_SCENE}[time_step]\ncfl_factor = 50.0\nmax_dt = 0.05\nmin_dt = 0.01\n[solver]\nmethod = \"muller2003\"\n\
         [solver.muller2003]\nstiffness = 1e5\n"
    )
    .replace("end_time = 0.1", "end_time = 5.0");
    let scene = write_scene(dir.path(), "boom.toml", &unstable);
    let out = dir.path().join("out");
    let result = meniscus(&["run", &scene, "--out", out.to_str().unwrap(), "-q"]);
    assert_eq!(result.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("unstable"), "{stderr}");
    assert!(out.join("boom/particles_00000.vtu").exists(), "frames written before the failure are kept");
}

#[test]
fn mesh_turns_a_run_into_a_surface_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "tiny.toml", TINY_SCENE);
    let out = dir.path().join("out");
    let result = meniscus(&["run", &scene, "--out", out.to_str().unwrap(), "-q", "--until", "0.04"]);
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let input = out.join("tiny/particles_{}.vtu");
    let output = dir.path().join("meshes/surface_{}.obj");
    let result = meniscus(&["mesh", input.to_str().unwrap(), "-o", output.to_str().unwrap(), "--radius", "0.02"]);
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let mut names: Vec<String> = std::fs::read_dir(dir.path().join("meshes"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["surface_00000.obj", "surface_00001.obj", "surface_00002.obj"]);
    let obj = std::fs::read_to_string(dir.path().join("meshes/surface_00000.obj")).unwrap();
    assert!(obj.lines().filter(|l| l.starts_with("f ")).count() > 100, "a column of water has a real surface");
    // An output without a placeholder is bad input.
    let result = meniscus(&["mesh", input.to_str().unwrap(), "-o", "single.obj", "--radius", "0.02"]);
    assert_eq!(result.status.code(), Some(2));
}

#[test]
fn muller2003_runs_a_scene_with_static_and_moving_solids() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "{TINY_SCENE}[solver]\nmethod = \"muller2003\"\n\
         [[solids]]\nshape = \"box\"\nsize = [0.08, 0.1, 0.12]\ntranslation = [0.4, 0.05, 0.06]\n\
         [[solids]]\nshape = \"box\"\nsize = [0.04, 0.4, 0.12]\ntranslation = [0.2, 0.2, 0.06]\n\
         motion = {{ type = \"constant_velocity\", velocity = [0.3, 0.0, 0.0] }}\n"
    );
    let scene = write_scene(dir.path(), "solids.toml", &text);
    let out = dir.path().join("out");
    let result = meniscus(&["run", &scene, "--out", out.to_str().unwrap(), "--until", "0.04", "--threads", "2"]);
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(stdout.contains("0 particles outside"), "{stdout}");
    let frames = out.join("solids");
    for k in 0..3 {
        // Frames at t = 0, 0.02, 0.04: particles and the moving solid's mesh.
        assert!(
            frames.join(format!("particles_{k:05}.vtu")).exists() && frames.join(format!("solids_{k:05}.vtu")).exists()
        );
    }
    let bodies = std::fs::read_to_string(frames.join("bodies.csv")).unwrap();
    assert_eq!(bodies.lines().count(), 4, "a header and one pose per frame: {bodies}");
}

/// The tiny dam break in the Müller 2003 model with gas constant `stiffness` (m²/s²), run for 0.5 s.
fn soft_muller_scene(stiffness: f64) -> String {
    let text = TINY_SCENE.replace("end_time = 0.1", "end_time = 0.5");
    format!("{text}[solver]\nmethod = \"muller2003\"\n[solver.muller2003]\nstiffness = {stiffness:?}\n")
}

#[test]
fn a_far_too_soft_fluid_stops_like_an_instability_and_keeps_its_frames() {
    // stiffness = 1 (speed of sound 1 m/s): the mean compression over t = 0.1–0.2 s is 50.4 % (measured; the worst
    // single step 122 %), the run stops at t = 0.2 s; the next window would read more (91 % with stiffness 3).
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "soft.toml", &soft_muller_scene(1.0));
    let out = dir.path().join("out");
    let result = meniscus(&["run", &scene, "--out", out.to_str().unwrap(), "--quiet", "--threads", "2"]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("error: simulation stopped") && stderr.contains("mean compression"), "{stderr}");
    assert!(
        stderr.contains("solver.muller2003.stiffness (now 1 m²/s²") && stderr.contains("time_step.max_dt"),
        "{stderr}"
    );
    let frames = std::fs::read_dir(out.join("soft")).unwrap().count();
    assert!(frames >= 3, "the frames up to the stop are kept: {frames}");
    assert!(String::from_utf8_lossy(&result.stdout).contains("stopped:"));
}

#[test]
fn a_moderately_soft_fluid_warns_once_with_the_fix() {
    // stiffness = 30 (speed of sound 5.5 m/s, under 10 × the 2.3 m/s surge): 6.3 % mean compression over
    // t = 0.1–0.2 s (measured); it runs to its end. The default stiffness (1000) stays under 0.4 %: no warning.
    let dir = tempfile::tempdir().unwrap();
    for (stiffness, warns) in [(30.0, true), (1000.0, false)] {
        let scene = write_scene(dir.path(), "soft.toml", &soft_muller_scene(stiffness));
        let out = dir.path().join(format!("out{stiffness}"));
        let result = meniscus(&["run", &scene, "--out", out.to_str().unwrap(), "--quiet", "--threads", "2"]);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(result.status.success(), "{stderr}");
        assert_eq!(stderr.matches("warning: the fluid stays compressed").count(), usize::from(warns), "{stderr}");
        if warns {
            assert!(stderr.contains("Raise solver.muller2003.stiffness (now 30 m²/s²"), "{stderr}");
        }
    }
}

/// Linux's text for EISDIR.
#[cfg(target_os = "linux")]
#[test]
fn an_output_path_that_is_a_directory_gives_the_os_error_once() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "tiny.toml", TINY_SCENE);
    let out = dir.path().join("out");
    let run = meniscus(&["run", &scene, "--out", out.to_str().unwrap(), "-q", "--until", "0.02", "--threads", "2"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let taken = dir.path().join("taken.ply");
    std::fs::create_dir(&taken).unwrap();
    let particles = out.join("tiny/particles_00000.vtu");
    let result = meniscus(&["mesh", particles.to_str().unwrap(), "-o", taken.to_str().unwrap(), "--radius", "0.02"]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    let os_error = "Is a directory (os error 21)";
    assert_eq!(stderr.matches(os_error).count(), 1, "{stderr}");
    assert!(stderr.contains("taken.ply"), "the error names the path: {stderr}");
}

#[test]
fn check_prints_the_emitters_and_outflows_and_run_reports_the_totals() {
    let check = meniscus(&["check", "emitter"]);
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    let stdout = String::from_utf8_lossy(&check.stdout);
    assert!(stdout.contains("emitters[0]: rectangle 0.1 × 0.06 m") && stdout.contains("750 particles/s"), "{stdout}");
    assert!(stdout.contains("outflows[0]: removes the particles in"), "{stdout}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = meniscus(&["run", "emitter", "--out", out.to_str().unwrap(), "-q", "--until", "0.2", "--format", "ply"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);
    // 0.2 s of 750 particles/s in layers of 15: 11 layers (one at t = 0), nothing in the outflow box yet.
    assert!(stdout.contains("particles: 165 emitted, 0 removed"), "{stdout}");
    // A scene without emitters or outflows says nothing about them.
    let scene = write_scene(dir.path(), "tiny.toml", TINY_SCENE);
    let plain = meniscus(&["run", &scene, "--out", out.to_str().unwrap(), "-q", "--until", "0.02"]);
    assert!(!String::from_utf8_lossy(&plain.stdout).contains("emitted"));
}

#[test]
fn bench_draws_the_gpu_particles_from_the_solvers_buffers_and_refuses_draw_on_the_cpu() {
    if common::skip("GPU", "bench_draws_the_gpu_particles_from_the_solvers_buffers_and_refuses_draw_on_the_cpu") {
        return;
    }
    let o = meniscus(&["bench", "--device", "gpu", "--draw", "--particles", "3000", "--steps", "2"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for part in ["steps alone", "from the solver's buffers", "from particles copied back"] {
        assert!(stdout.contains(part), "{part}: {stdout}");
    }
    let o = meniscus(&["bench", "--draw", "--steps", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--draw needs --device gpu"));
}

#[test]
fn device_gpu_runs_a_scene_and_refuses_what_it_cannot_run() {
    if common::skip("GPU", "device_gpu_runs_a_scene_and_refuses_what_it_cannot_run") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // The built-in dam break (8 448 particles), briefly: lavapipe steps it at about 1 s per step at the start.
    let o =
        meniscus(&["run", "dam_break", "--out", out.to_str().unwrap(), "--until", "0.034", "--device", "gpu", "-q"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("GPU: ") && stderr.contains("room for"), "names the adapter: {stderr}");
    assert!(out.join("dam_break/particles_00001.vtu").is_file(), "frames at 0 and 1/30 s");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("done: 8448 particles"), "{stdout}");
    // The scene key comes in the text a checkpoint keeps; a grid solver is refused with its key and the fix.
    let flip = write_scene(dir.path(), "flip.toml", &format!("{TINY_SCENE}[solver]\nmethod = \"flip\"\n"));
    let o = meniscus(&["run", &flip, "--out", dir.path().join("f").to_str().unwrap(), "--device", "gpu", "-q"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("solver.method") && stderr.contains("--device cpu"), "{stderr}");
    // `check` names what the GPU solver would refuse, without a device.
    let emitting = TINY_SCENE.replace("end_time", "device = \"gpu\"\nend_time")
        + "[[outflows]]\nmin = [0.5, 0.0, 0.0]\nmax = [0.6, 0.1, 0.12]\n";
    let emitting = write_scene(dir.path(), "outflow.toml", &emitting);
    let o = meniscus(&["check", &emitting]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("outflows") && stderr.contains("--device cpu"), "{stderr}");
    let device = write_scene(dir.path(), "bad.toml", &TINY_SCENE.replace("end_time", "device = \"tpu\"\nend_time"));
    let o = meniscus(&["check", &device]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("bad.toml:") && stderr.contains("device"), "{stderr}");
}

#[test]
fn pair_gradients_override_gives_the_same_frames_is_kept_by_checkpoints_and_refused_off_dfsph() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path(), "tiny.toml", TINY_SCENE);
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["run", &scene, "--out", out.to_str().unwrap(), "-q", "--format", "ply", "--until", "0.04"];
        args.extend_from_slice(extra);
        let o = meniscus(&args);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let cached = run("cached", &[]);
    for mode in ["compact", "recomputed"] {
        let other = run(mode, &["--pair-gradients", mode, "--checkpoint-every", "1"]);
        for k in 0..3 {
            let frame = format!("tiny/particles_{k:05}.ply");
            let (a, b) = (std::fs::read(cached.join(&frame)).unwrap(), std::fs::read(other.join(&frame)).unwrap());
            assert!(a == b, "{mode}: {frame} differs from the cached run's");
        }
        let checkpoint = std::fs::read_dir(other.join("checkpoints")).unwrap().next().unwrap().unwrap().path();
        let bytes = std::fs::read(checkpoint).unwrap();
        let key = format!("pair_gradients = \"{mode}\"");
        assert!(bytes.windows(key.len()).any(|w| w == key.as_bytes()), "the checkpoint's scene keeps {key}");
    }
    let out = dir.path().join("m");
    let o = meniscus(&[
        "run",
        &scene,
        "--out",
        out.to_str().unwrap(),
        "--solver",
        "muller2003",
        "--pair-gradients",
        "compact",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("solver.dfsph.pair_gradients") && stderr.contains("muller2003"), "{stderr}");
    assert!(!out.join("tiny").exists(), "nothing written");
}
