//! Builds the volume map of a box container seen from inside and prints the time of each phase:
//! `cargo run --release -p meniscus-sph --example volume_map_build -- <lx> <ly> <lz> <r>` (m).
use meniscus_sph::box_mesh;
use meniscus_sph::maps::map_context;
use meniscus_sph::maps::{DEFAULT_SPACING_IN_SUPPORTS, VolumeMap};
use meniscus_sph::{Real, Vec3};

fn main() {
    let a: Vec<Real> = std::env::args().skip(1).map(|s| s.parse().expect("a number")).collect();
    let (size, r) = (Vec3::new(a[0], a[1], a[2]), a[3]);
    let context = map_context(r);
    let started = std::time::Instant::now();
    let map = VolumeMap::build(&box_mesh(0.5 * size), true, &context, DEFAULT_SPACING_IN_SUPPORTS * 4.0 * r).unwrap();
    println!(
        "box {size} m, r = {r} m: built in {:.2} s, {:.1} MB",
        started.elapsed().as_secs_f64(),
        map.bytes() as f64 / 1e6
    );
}
