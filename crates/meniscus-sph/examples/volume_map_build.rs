//! Builds a volume map and prints the build time, its size and a hash of its data (equal hashes: the same map
//! to the bit): `cargo run --release -p meniscus-sph --example volume_map_build -- <lx> <ly> <lz> <r> [sphere]`
//! (m): a box container of that size seen from inside, or with `sphere` a solid sphere of diameter `lx`.
use meniscus_sph::maps::map_context;
use meniscus_sph::maps::{DEFAULT_SPACING_IN_SUPPORTS, VolumeMap};
use meniscus_sph::{Real, Vec3, box_mesh, sphere_mesh};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let a: Vec<Real> = args.iter().take(4).map(|s| s.parse().expect("a number")).collect();
    let (size, r) = (Vec3::new(a[0], a[1], a[2]), a[3]);
    let sphere = args.get(4).is_some_and(|s| s == "sphere");
    let (mesh, inside) = if sphere { (sphere_mesh(0.5 * size.x, r), false) } else { (box_mesh(0.5 * size), true) };
    let context = map_context(r);
    let started = std::time::Instant::now();
    let map = VolumeMap::build(&mesh, inside, &context, DEFAULT_SPACING_IN_SUPPORTS * 4.0 * r).unwrap();
    let seconds = started.elapsed().as_secs_f64();
    // FNV-1a over every stored node value's bits.
    let hash = map
        .to_data()
        .nodes
        .iter()
        .flatten()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, v| (h ^ u64::from(v.to_bits())).wrapping_mul(0x0000_0100_0000_01b3));
    let shape = if sphere { "sphere" } else { "box" };
    println!(
        "{shape} {size} m, r = {r} m: built in {seconds:.2} s, {:.1} MB, data hash {hash:016x}",
        map.bytes() as f64 / 1e6
    );
}
