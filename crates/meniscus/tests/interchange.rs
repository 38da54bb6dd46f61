//! `meniscus convert` and the Houdini output end to end.

mod common;

use common::meniscus;

const JSON_SCENE: &str = r#"{
  "Configuration": { "particleRadius": 0.02, "simulationMethod": 0, "stopAt": 0.02, "cameraPosition": [0, 2, 5] },
  "Materials": [ { "density0": 1000, "viscosityMethod": 1, "Standard viscosity": { "viscosity": 0.005 } } ],
  "RigidBodies": [ { "geometryFile": "../models/UnitBox.obj", "translation": [0.3, 0.2, 0.06],
                     "scale": [0.6, 0.4, 0.12], "isWall": true } ],
  "FluidBlocks": [ { "start": [0, 0, 0], "end": [0.16, 0.32, 0.12] } ]
}"#;

#[test]
fn convert_writes_a_native_scene_and_warns_about_unused_keys() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("tank.json");
    std::fs::write(&json, JSON_SCENE).unwrap();
    let toml = dir.path().join("tank.toml");
    let out = meniscus(&["convert", json.to_str().unwrap(), "-o", toml.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("Configuration.cameraPosition"), "{stderr}");
    let text = std::fs::read_to_string(&toml).unwrap();
    assert!(text.contains("max = [0.6, 0.4, 0.12]") && text.contains("viscosity = 0.005"), "{text}");
    let check = meniscus(&["check", toml.to_str().unwrap()]);
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    // 0.16 × 0.32 × 0.12 m at spacing 0.04 m, sampled as SPlisHSPlasH does (round(size / 0.04) − 1 per axis,
    // from one spacing inside the faces): 3 × 7 × 2 particles.
    assert!(
        String::from_utf8_lossy(&check.stdout).contains("42 particles"),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
}

#[test]
fn bgeo_frames_are_written_plain_and_gzipped() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("tank.json");
    std::fs::write(&json, JSON_SCENE).unwrap();
    for (format, ext) in [("bgeo", "bgeo"), ("bgeo-gz", "bgeo.gz")] {
        let out_dir = dir.path().join(format);
        let out =
            meniscus(&["run", json.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "-q", "--format", format]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let first = out_dir.join(format!("tank/particles_00000.{ext}"));
        let points = meniscus_io::bgeo::read_bgeo(&first).unwrap();
        assert_eq!(points.positions.len(), 42);
    }
}
