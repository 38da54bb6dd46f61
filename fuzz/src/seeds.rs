//! Valid inputs to start mutating from, made by Meniscus's own writers, and per-target dictionaries.

use meniscus_sph::{Frame, Vec3};
use std::path::PathBuf;

fn sample_frame(n: usize) -> Frame {
    Frame {
        time: 0.25,
        positions: (0..n).map(|i| Vec3::new(i as f32 * 0.1, 0.5, -1.0)).collect(),
        velocities: (0..n).map(|i| Vec3::new(0.0, -(i as f32), 1.0)).collect(),
        densities: vec![1000.0; n],
        pressures: (0..n).map(|i| i as f32).collect(),
        ..Frame::default()
    }
}

/// Writes with `write` into a scratch file and returns its bytes.
fn via_file(name: &str, write: impl FnOnce(&std::path::Path) -> std::io::Result<()>) -> Vec<u8> {
    let path: PathBuf = std::env::temp_dir().join(format!("meniscus-fuzz-{}-{name}", std::process::id()));
    let bytes = write(&path).and_then(|_| std::fs::read(&path)).unwrap_or_default();
    let _ = std::fs::remove_file(&path);
    bytes
}

/// Seed inputs for `target`.
pub fn seeds(target: &str) -> Vec<Vec<u8>> {
    let frames = [sample_frame(0), sample_frame(1), sample_frame(3)];
    match target {
        "scene_toml" => meniscus_io::BUILTIN_SCENES.iter().map(|s| s.toml.as_bytes().to_vec()).collect(),
        "scene_json" => vec![JSON_SCENE.to_vec(), JSON_SCENE_WCSPH.to_vec()],
        "vtu" => {
            let mut v: Vec<Vec<u8>> =
                frames.iter().map(|f| via_file("p.vtu", |p| meniscus_io::vtu::write_particles_vtu(p, f))).collect();
            v.push(ASCII_VTU.to_vec());
            v
        }
        "ply" => {
            let mut v: Vec<Vec<u8>> =
                frames.iter().map(|f| via_file("p.ply", |p| meniscus_io::ply::write_particles_ply(p, f))).collect();
            v.push(ASCII_PLY.to_vec());
            v
        }
        "checkpoint" | "checkpoint_payload" => sample_checkpoints(),
        "xyz" => frames
            .iter()
            .map(|f| f.positions.iter().flat_map(|p| p.to_array()).flat_map(f32::to_le_bytes).collect())
            .collect(),
        "bgeo" => {
            use meniscus_io::bgeo::{BgeoCompression, encode_bgeo, write_particles_bgeo};
            let mut v: Vec<Vec<u8>> = frames
                .iter()
                .map(|f| {
                    let mut bytes = Vec::new();
                    let _ = encode_bgeo(&mut bytes, f);
                    bytes
                })
                .collect();
            v.push(via_file("p.bgeo.gz", |p| write_particles_bgeo(p, &frames[2], BgeoCompression::Gzip)));
            v
        }
        _ => Vec::new(),
    }
}

const JSON_SCENE: &[u8] = br#"{"Configuration": {"particleRadius": 0.05, "simulationMethod": 4, "cflFactor": 1,
 "cflMaxTimeStepSize": 0.005, "stopAt": 1, "DFSPH": {"maxIterations": 100}},
 "Materials": [{"id": "Fluid", "density0": 1000, "viscosityMethod": 1, "Standard viscosity": {"viscosity": 0.01}}],
 "RigidBodies": [{"geometryFile": "../models/UnitBox.obj", "translation": [0, 1, 0], "scale": [2, 2, 1],
   "rotationAxis": [1, 0, 0], "rotationAngle": 0, "isWall": true, "mapInvert": true},
   {"geometryFile": "../models/Dragon.obj", "isDynamic": true}],
 "FluidBlocks": [{"denseMode": 0, "start": [-0.5, 0, -0.5], "end": [0.5, 1, 0.5], "translation": [-0.4, 0, 0],
   "scale": [0.5, 0.8, 0.9]}]}"#;

const JSON_SCENE_WCSPH: &[u8] = br#"{"Configuration": {"particleRadius": 0.1, "simulationMethod": 0, "cflMethod": 0,
 "timeStepSize": 0.001, "WCSPH": {"stiffness": 50000, "exponent": 7}},
 "Materials": [{"density0": 998, "viscosity": 0.02, "viscosityMethod": 2}, {"id": "Other"}],
 "RigidBodies": [{"geometryFile": "UnitBox.obj", "scale": [3, 3, 3], "translation": [0, 1.5, 0], "isWall": true}],
 "FluidBlocks": [{"start": [-1, 0, -1], "end": [0, 1, 0], "initialVelocity": [1, 0, 0], "denseMode": 1}]}"#;

const ASCII_VTU: &[u8] =
    br#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32">
<UnstructuredGrid><Piece NumberOfPoints="2" NumberOfCells="0"><Points>
<DataArray type="Float64" NumberOfComponents="3" format="ascii">0 1 2 3 4 5</DataArray>
</Points></Piece></UnstructuredGrid></VTKFile>
"#;

const ASCII_PLY: &[u8] = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty double y\n\
property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n1 2 3\n4 5 6\n";

/// Keywords the mutator inserts for `target`.
pub fn dictionary(target: &str) -> Vec<&'static [u8]> {
    let words: &[&str] = match target {
        "scene_toml" => &[
            "format = 1\n",
            "[simulation]\n",
            "particle_radius = ",
            "[[fluid.blocks]]\n",
            "min = [0,0,0]\n",
            "max = [1,1,1]\n",
            "[container]\n",
            "[solver]\n",
            "method = ",
            "[time_step]\n",
            "max_dt = ",
            "1e-30",
            "-0.0",
            "nan",
            "inf",
            "1e38",
            "[solver.muller2003]\n",
            "support_factor = ",
            "max_particles = ",
        ],
        "vtu" => &[
            "<AppendedData encoding=\"raw\">_",
            " NumberOfPoints=\"",
            " offset=\"",
            " header_type=\"UInt32\"",
            " type=\"Float64\"",
            " format=\"ascii\"",
            " format=\"appended\"",
            "<Points>",
            "<DataArray",
            "\">",
            "UnstructuredGrid",
            "</DataArray>",
        ],
        "ply" => &[
            "element vertex ",
            "property float x\n",
            "property double y\n",
            "property list uchar int i\n",
            "format ascii 1.0\n",
            "format binary_big_endian 1.0\n",
            "end_header\n",
            "element face ",
            "property uchar z\n",
        ],
        "bgeo" => &["Bgeo", "V", "\u{7f}NSJ", "\u{1f}\u{8b}"],
        "scene_json" => &[
            "\"Configuration\": {",
            "\"particleRadius\": ",
            "\"simulationMethod\": ",
            "\"FluidBlocks\": [{",
            "\"start\": [0,0,0]",
            "\"end\": [1,1,1]",
            "\"scale\": [",
            "\"RigidBodies\": [{",
            "\"isWall\": true",
            "\"rotationAngle\": ",
            "\"Materials\": [{",
            "\"viscosityMethod\": ",
            "\"viscosity\": ",
            "1e308",
            "-1e308",
            "null",
            "{}",
            "[]",
            "\"cflMethod\": 0",
            "\"stopAt\": ",
        ],
        _ => &[],
    };
    words.iter().map(|w| w.as_bytes()).collect()
}

fn sample_checkpoints() -> Vec<Vec<u8>> {
    use meniscus_io::checkpoint::{Checkpoint, SceneKind, encode_checkpoint};
    let frame = sample_frame(3);
    let world = meniscus_sph::WorldState {
        time: 0.5f64,
        steps: 99,
        mass: 0.008,
        positions: frame.positions.clone(),
        velocities: frame.velocities.clone(),
        accelerations: frame.velocities.clone(),
        densities: frame.densities.clone(),
        pressures: frame.pressures.clone(),
        solver: meniscus_sph::SolverState::Dfsph(meniscus_sph::DfsphState {
            kappa: vec![1.0; 3],
            kappa_v: vec![-0.5; 3],
            last_dt: 1e-3,
            clock: 0.5,
            bodies: vec![meniscus_sph::BodyState::default()],
        }),
        emission: meniscus_sph::EmissionState {
            progress: vec![meniscus_sph::EmitterProgress { extruded: 0.25, layers: 13 }],
            emitted_total: 195,
            removed_total: 12,
            full_warned: false,
        },
    };
    let c = Checkpoint {
        scene_origin: "dam_break".into(),
        scene_name: "dam_break".into(),
        scene_kind: SceneKind::Toml,
        scene_text: "format = 1".into(),
        end_time: 2.0,
        fps: 30.0,
        format: meniscus_io::ParticleFormat::Vtu,
        max_particles: 100,
        config_fingerprint: 7,
        next_frame: 3,
        frames_written: 3,
        series: vec![meniscus_io::pvd::PvdEntry { time: 0.0, part: 0, file: "a/b.vtu".into() }],
        world,
    };
    let empty = Checkpoint { world: meniscus_sph::WorldState::default(), series: Vec::new(), ..c.clone() };
    vec![encode_checkpoint(&c), encode_checkpoint(&empty)]
}

/// Rewrites the payload length and CRC-32 of checkpoint-like bytes (24-byte header) to match the payload.
pub fn fix_checkpoint_crc(data: &[u8]) -> Vec<u8> {
    let mut bytes = data.to_vec();
    if bytes.len() >= 24 {
        let len = (bytes.len() - 24) as u64;
        let crc = crc32fast::hash(&bytes[24..]);
        bytes[12..20].copy_from_slice(&len.to_le_bytes());
        bytes[20..24].copy_from_slice(&crc.to_le_bytes());
    }
    bytes
}
