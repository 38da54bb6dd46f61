//! `meniscus render` and `meniscus view` end to end. Rendering needs a GPU adapter (lavapipe in CI): these
//! tests fail when there is none unless `MENISCUS_SKIP_GPU_TESTS=1`. The MP4 test needs ffmpeg/ffprobe
//! (`apt-get install ffmpeg`) and fails without them unless `MENISCUS_SKIP_FFMPEG_TESTS=1`; the windowed
//! test needs a display (Xvfb in CI) and fails without one unless `MENISCUS_SKIP_DISPLAY_TESTS=1`.

use std::path::Path;
use std::process::Command;

mod common;

use common::{TINY_SCENE, have_display, have_ffmpeg, meniscus, skip, write_scene};

fn scene_file(dir: &Path) -> String {
    write_scene(dir, "tiny.toml", TINY_SCENE)
}

#[test]
fn render_writes_one_png_per_frame_and_an_h264_mp4() {
    if skip("GPU", "the PNG and MP4 render test") {
        return;
    }
    let have_ffmpeg = have_ffmpeg();
    assert!(
        have_ffmpeg || skip("FFMPEG", "the MP4 part of the render test"),
        "ffmpeg/ffprobe not found: apt-get install ffmpeg, or set MENISCUS_SKIP_FFMPEG_TESTS=1"
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_file(dir.path());
    let out = dir.path().join("frames");
    let mp4 = dir.path().join("clip.mp4");
    // A stale frame from a longer earlier run must not end up in the new sequence or the MP4.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("frame_000009.png"), b"stale").unwrap();
    let mut args = vec!["render", &scene, "--out", out.to_str().unwrap(), "--width", "161", "--height", "97"];
    args.extend(["--until", "0.1", "--fps", "50", "--quiet", "--threads", "2", "--diffuse"]);
    if have_ffmpeg {
        args.extend(["--mp4", mp4.to_str().unwrap()]);
    }
    let result = meniscus(&args);
    assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
    // t = 0, 0.02, …, 0.1: six frames.
    for i in 0..6 {
        let png = out.join(format!("frame_{i:06}.png"));
        let (w, h, _) = meniscus_io::image::read_png_rgba8(&png).unwrap();
        assert_eq!((w, h), (161, 97));
    }
    assert!(!out.join("frame_000006.png").exists());
    assert!(!out.join("frame_000009.png").exists(), "stale frame left behind");
    if !have_ffmpeg {
        return;
    }
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
        .args(["-show_entries", "stream=codec_name,width,height,pix_fmt,nb_read_frames", "-of", "csv=p=0"])
        .arg(&mp4)
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&probe.stdout);
    // Odd sizes are padded to even for yuv420p.
    assert_eq!(info.trim(), "h264,162,98,yuv420p,6", "ffprobe: {info}");
}

/// Terracotta-like pixels (the default solid colour): clearly redder than green, greener than blue.
fn solid_coloured_pixels(png: &Path) -> usize {
    let (_, _, pixels) = meniscus_io::image::read_png_rgba8(png).unwrap();
    pixels.chunks(4).filter(|c| c[0] as i32 > c[1] as i32 + 25 && c[1] > c[2] && c[0] > 60).count()
}

#[test]
fn render_draws_the_solids_of_the_scene() {
    if skip("GPU", "the solids render test") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let with_box = format!(
        "{TINY_SCENE}[solver]\nmethod = \"dfsph\"\n[[solids]]\nshape = \"box\"\nsize = [0.1, 0.2, 0.08]\ntranslation = [0.42, 0.1, 0.06]\n"
    );
    let mut counts = Vec::new();
    for (name, text) in [("plain", TINY_SCENE.to_string()), ("obstacle", with_box)] {
        let scene = dir.path().join(format!("{name}.toml"));
        std::fs::write(&scene, text).unwrap();
        let out = dir.path().join(name);
        let args = ["render", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--width", "160"];
        let result =
            meniscus(&[&args[..], &["--height", "120", "--until", "0.01", "--camera", "front", "--quiet"]].concat());
        assert!(result.status.success(), "{}", String::from_utf8_lossy(&result.stderr));
        counts.push(solid_coloured_pixels(&out.join("frame_000000.png")));
    }
    assert_eq!(counts[0], 0, "no solid, no solid-coloured pixel");
    assert!(counts[1] > 100, "the box shows: {} px", counts[1]);
}

#[test]
fn render_rejects_bad_arguments_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_file(dir.path());
    let out = dir.path().join("o");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["render", &scene, "--out", o, "--camera", "1,2"], "six numbers"),
        (vec!["render", &scene, "--out", o, "--until=-1"], "--until"),
        (vec!["render", "no_such_scene", "--out", o], "no_such_scene"),
        (vec!["render", &scene, "--out", o, "--color-by", "colour"], "speed, density or pressure"),
    ] {
        let r = meniscus(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&r.stderr).contains(needle),
            "{args:?}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
    }
    assert!(!out.exists(), "nothing is written for bad input");
}

#[test]
fn view_without_a_display_says_so_and_points_at_render() {
    let r = Command::new(env!("CARGO_BIN_EXE_meniscus"))
        .args(["view", "dam_break"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("cannot open a window") && err.contains("meniscus render"), "{err}");
}

/// `meniscus view` of the tiny scene for 10 scripted frames with `extra` arguments, under a display; the run's
/// output and whether its screenshot reads back as a PNG. `None` when the GPU or display tests are skipped.
fn view_ten_frames(test: &str, extra: &[&str]) -> Option<(std::process::Output, bool)> {
    if skip("GPU", test) || skip("DISPLAY", test) {
        return None;
    }
    assert!(
        have_display(),
        "no DISPLAY: start Xvfb (Xvfb :99 & export DISPLAY=:99), or set MENISCUS_SKIP_DISPLAY_TESTS=1"
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_file(dir.path());
    let shot = dir.path().join("shot.png");
    let mut args = vec!["view", &scene, "--frames", "10", "--screenshot", shot.to_str().unwrap()];
    args.extend(extra);
    let r = meniscus(&args);
    let png = meniscus_io::image::read_png_rgba8(&shot).is_ok();
    Some((r, png))
}

#[test]
fn view_runs_scripted_frames_under_a_display() {
    let Some((r, png)) = view_ten_frames("the windowed viewer test", &["--diffuse"]) else { return };
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(png);
}

#[test]
fn view_runs_the_gpu_solver_with_device_gpu_under_a_display() {
    let Some((r, png)) = view_ten_frames("the windowed GPU viewer test", &["--device", "gpu"]) else { return };
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    assert!(!stderr.contains("running on the CPU"), "the GPU solver attached: {stderr}");
    assert!(png);
    let r = meniscus(&["view", "dam_break", "--device", "tpu"]);
    assert_eq!(r.status.code(), Some(2));
}

/// A headless render that succeeds says nothing with "error" in it, also where `XDG_RUNTIME_DIR` is unset (a
/// server, a container): Mesa's Vulkan device-select layer then made libwayland print
/// `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` twice.
#[test]
fn a_successful_headless_render_prints_no_error_without_xdg_runtime_dir() {
    if skip("GPU", "the quiet headless render test") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_file(dir.path());
    let out = dir.path().join("frames");
    let r = Command::new(env!("CARGO_BIN_EXE_meniscus"))
        .args(["render", &scene, "--out", out.to_str().unwrap(), "--width", "64", "--height", "48"])
        .args(["--until", "0.02", "--quiet", "--threads", "2"])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&r.stdout), String::from_utf8_lossy(&r.stderr));
    assert!(r.status.success(), "{stderr}");
    assert!(out.join("frame_000001.png").exists());
    let noisy: Vec<&str> =
        stdout.lines().chain(stderr.lines()).filter(|l| l.to_lowercase().contains("error")).collect();
    assert!(noisy.is_empty(), "lines saying 'error' in a run that succeeded: {noisy:?}");
}
