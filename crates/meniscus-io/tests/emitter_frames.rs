//! Frames of a run whose particle count changes: the built-in `emitter` scene (a jet, an outflow box) written
//! through the `FrameWriter` in every particle format holds each frame's own particles, read back exactly.

use meniscus_io::bgeo::read_bgeo;
use meniscus_io::ply::read_ply_points;
use meniscus_io::vtu_read::read_particle_frame;
use meniscus_io::{FrameWriter, ParticleFormat, load_scene};
use meniscus_sph::World;

#[test]
fn every_format_writes_each_frame_with_its_own_particle_count() {
    let scene = load_scene("emitter").unwrap();
    let mut world = World::new(scene.world).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let formats = [ParticleFormat::Vtu, ParticleFormat::Ply, ParticleFormat::Bgeo, ParticleFormat::BgeoGz];
    let mut writers: Vec<FrameWriter> =
        formats.iter().map(|&f| FrameWriter::create(&dir.path().join(f.extension()), "emitter", f).unwrap()).collect();
    let mut counts = Vec::new();
    for until in [0.0, 0.1, 0.2] {
        while world.time() < until {
            world.step().unwrap();
        }
        let frame = world.frame();
        counts.push(frame.len());
        for (writer, format) in writers.iter_mut().zip(formats) {
            let path = writer.write_particles(&frame).unwrap();
            let positions = match format {
                ParticleFormat::Vtu => read_particle_frame(&path).unwrap().positions,
                ParticleFormat::Ply => read_ply_points(&path).unwrap(),
                ParticleFormat::Bgeo | ParticleFormat::BgeoGz => read_bgeo(&path).unwrap().positions,
            };
            assert_eq!(positions, frame.positions, "{} at t = {}", path.display(), frame.time);
        }
    }
    println!("frames of {counts:?} particles");
    assert!(counts[0] < counts[1] && counts[1] < counts[2], "the jet adds particles: {counts:?}");
}
