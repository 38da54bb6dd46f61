//! Checkpoints and `--resume`: a run killed with SIGKILL mid-way and resumed writes exactly the frames of an
//! uninterrupted run, byte for byte, at a fixed thread count; a damaged newest checkpoint is refused with a
//! message and the previous one is used. With a floating body, `bodies.csv` is continued from the checkpoint
//! (rows the killed run wrote after it, and a half-written last row, are dropped).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// 750 particles, a few seconds of wall time: long enough to be killed after two checkpoints. The solver
/// table is appended by each test.
const SCENE: &str = r#"format = 1
[simulation]
particle_radius = 0.01
end_time = 1.0
fps = 50
[container]
min = [0.0, 0.0, 0.0]
max = [0.6, 0.4, 0.1]
[fluid]
viscosity = 5e-3
[[fluid.blocks]]
min = [0.0, 0.0, 0.0]
max = [0.2, 0.3, 0.1]
"#;

fn meniscus() -> Command {
    Command::new(env!("CARGO_BIN_EXE_meniscus"))
}

fn run_args(scene: &Path, out: &Path) -> Vec<String> {
    let args = ["run", &scene.display().to_string(), "--out", &out.display().to_string()];
    let more = ["-q", "--threads", "2", "--checkpoint-every", "4"];
    args.iter().chain(more.iter()).map(|s| s.to_string()).collect()
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

/// Finished checkpoints (not the temporary file of one being written), oldest first.
fn checkpoints(dir: &Path) -> Vec<PathBuf> {
    let done = |p: &PathBuf| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("checkpoint-"));
    std::fs::read_dir(dir).map_or(Vec::new(), |_| files(dir).into_iter().filter(done).collect())
}

fn checked(output: Output) -> Output {
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    output
}

#[test]
fn killed_and_resumed_dfsph_run_matches_an_uninterrupted_one_bit_for_bit() {
    kill_resume_and_compare("[solver]\nmethod = \"dfsph\"\n");
}

#[test]
fn killed_and_resumed_muller2003_run_matches_an_uninterrupted_one_bit_for_bit() {
    kill_resume_and_compare("[solver]\nmethod = \"muller2003\"\n");
}

/// A jet over the collapsing column for the whole run, and an outflow box over the far end: the particle count
/// grows and shrinks between the checkpoints.
const EMITTER: &str = r#"[solver]
method = "dfsph"
[[emitters]]
shape = "rectangle"
width = 0.06
height = 0.04
position = [0.25, 0.3, 0.05]
direction = [1.0, 0.2, 0.0]
speed = 1.2
[[outflows]]
min = [0.5, 0.0, 0.0]
max = [0.6, 0.4, 0.1]
"#;

#[test]
fn killed_and_resumed_run_with_an_emitter_and_an_outflow_matches_an_uninterrupted_one_bit_for_bit() {
    let dir = kill_resume_and_compare(EMITTER);
    let frames = files(&dir.path().join("whole").join("tank"));
    let last = frames.iter().rfind(|p| p.file_name().unwrap().to_string_lossy().starts_with("particles_")).unwrap();
    let text = String::from_utf8_lossy(&std::fs::read(last).unwrap()).into_owned();
    let count: usize =
        text.split("NumberOfPoints=\"").nth(1).and_then(|t| t.split('"').next()).unwrap().parse().unwrap();
    assert_ne!(count, 750, "the particle count did not change: {}", last.display());
}

/// A light box dropped beside the column: the wave reaches it and it floats.
const FLOATING_BOX: &str = r#"[solver]
method = "dfsph"
[time_step]
max_dt = 0.002
[[solids]]
shape = "box"
size = [0.08, 0.04, 0.06]
translation = [0.4, 0.06, 0.05]
dynamic = true
density = 500.0
"#;

#[test]
fn killed_and_resumed_run_with_a_floating_body_continues_bodies_csv_bit_for_bit() {
    let dir = kill_resume_and_compare(FLOATING_BOX);
    let whole_csv = std::fs::read_to_string(dir.path().join("whole").join("tank").join("bodies.csv")).unwrap();
    let rows = whole_csv.lines().filter(|l| l.contains(",dynamic,")).count();
    assert_eq!(rows, 51, "one row per frame for 1 s at 50 fps plus the first:\n{whole_csv}");
}

/// The floating box, a static block on the floor, and probes of every kind sampled at 100 Hz.
const PROBES: &str = r#"
[[solids]]
shape = "box"
size = [0.06, 0.04, 0.1]
translation = [0.55, 0.02, 0.05]

[probes]
rate = 100.0

[[probes.point]]
name = "wall"
position = [0.0, 0.05, 0.05]
radius = 0.0045

[[probes.point]]
name = "inside"
position = [0.1, 0.1, 0.05]
radius = 0.01

[[probes.height]]
name = "gauge"
position = [0.3, 0.05]

[[probes.force]]
name = "float"
solid = 0

[[probes.force]]
name = "block"
solid = 1
"#;

#[test]
fn killed_and_resumed_run_with_probes_continues_probes_csv_bit_for_bit() {
    let dir = kill_resume_and_compare(&format!("{FLOATING_BOX}{PROBES}"));
    let csv = std::fs::read_to_string(dir.path().join("whole").join("tank").join("probes.csv")).unwrap();
    let mut lines = csv.lines();
    let columns = "time,wall,inside,gauge,float.fx,float.fy,float.fz,float.mx,float.my,float.mz,\
                   block.fx,block.fy,block.fz,block.mx,block.my,block.mz";
    assert_eq!(lines.next(), Some(columns));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 101, "one row per 0.01 s over 1 s and one at t = 0");
    for (k, row) in rows.iter().enumerate() {
        assert!(row[0] >= k as f64 * 0.01 - 1e-9 && row[0] < k as f64 * 0.01 + 0.002 + 1e-9, "row {k} at {}", row[0]);
    }
    // The collapsing column stands on the left: the wall sensor 0.05 m up feels it, below its hydrostatic
    // ρ₀ g (0.3 − 0.05) m; the water has not reached the block at x = 0.52 m in the first 0.05 s.
    for row in &rows[1..6] {
        assert!(row[1] > 0.0 && row[1] < 1.2 * 1000.0 * 9.81 * 0.25, "wall pressure {} Pa at {} s", row[1], row[0]);
        assert!(row[10..16].iter().all(|&f| f == 0.0), "force on the dry block at {} s: {row:?}", row[0]);
    }
}

/// Runs the scene whole (into `whole/`), and killed then resumed from its second-newest checkpoint (into
/// `cut/`); every output file must match. Returns the folder holding both.
fn kill_resume_and_compare(solver: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tank.toml");
    std::fs::write(&scene, format!("{SCENE}{solver}")).unwrap();
    let (whole, cut) = (dir.path().join("whole"), dir.path().join("cut"));
    checked(meniscus().args(run_args(&scene, &whole)).output().unwrap());

    let mut child = meniscus().args(run_args(&scene, &cut)).stderr(Stdio::null()).spawn().unwrap();
    let checkpoint_dir = cut.join("checkpoints");
    let deadline = Instant::now() + Duration::from_secs(120);
    while checkpoints(&checkpoint_dir).len() < 2 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before two checkpoints: lengthen the scene");
        assert!(Instant::now() < deadline, "no checkpoints after 120 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run finished before it was killed: lengthen the scene");
    let written_before = files(&cut.join("tank")).len();
    let all_frames = files(&whole.join("tank")).len();
    assert!(written_before < all_frames, "{written_before} of {all_frames} frames before the kill");

    // A pose log cut mid-row (a writer killed without atomic writes) must be repaired, not kept.
    for (log, half_row) in [("bodies.csv", "9.9,0,dynamic,0.4"), ("probes.csv", "9.9,1000.5")] {
        let cut_csv = cut.join("tank").join(log);
        if cut_csv.exists() {
            let mut text = std::fs::read_to_string(&cut_csv).unwrap();
            text.push_str(half_row);
            std::fs::write(&cut_csv, text).unwrap();
        }
    }

    // Damage the newest checkpoint: resume must say so and fall back to the previous one.
    let newest = checkpoints(&checkpoint_dir).pop().unwrap();
    let mut bytes = std::fs::read(&newest).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x01;
    std::fs::write(&newest, bytes).unwrap();
    let resumed = checked(
        meniscus()
            .args(["run", "--resume", cut.to_str().unwrap(), "-q", "--threads", "2", "--checkpoint-every", "4"])
            .output()
            .unwrap(),
    );
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(stderr.contains("checksum mismatch") && stderr.contains("previous checkpoint"), "{stderr}");
    assert!(stderr.contains("resuming from"), "{stderr}");

    let (expected, got) = (files(&whole.join("tank")), files(&cut.join("tank")));
    let names = |v: &[PathBuf]| v.iter().map(|p| p.file_name().unwrap().to_owned()).collect::<Vec<_>>();
    assert_eq!(names(&got), names(&expected));
    for (a, b) in expected.iter().zip(&got) {
        assert!(std::fs::read(a).unwrap() == std::fs::read(b).unwrap(), "{} differs after resume", b.display());
    }
    assert_eq!(std::fs::read(whole.join("tank.pvd")).unwrap(), std::fs::read(cut.join("tank.pvd")).unwrap());
    dir
}

#[test]
fn resume_without_checkpoints_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = meniscus().args(["run", "--resume", dir.path().to_str().unwrap(), "-q"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no checkpoint"));
}
