//! Volume maps cached on disk: one file per map, `<dir>/<key>.vmap`, the key a 64-bit FNV-1a hash of everything
//! the map depends on (the world-space mesh, its side, the node spacing, the particle radius and the rest of
//! the kernel context), so a second run of the same scene reads its maps instead of building them and a changed
//! scene never reads a stale one.
//!
//! Format (little-endian): magic `MNSCVMAP`, version u32, key u64, origin 3×f32, spacing f32, blocks 3×u32, far
//! f32, support f32, table length u64 and u32s, node count u64 and 4×f32 per node, then a CRC-32 of everything
//! before it. Written atomically; a file that does not verify is rebuilt (and rewritten), never trusted.

use crate::atomic::write_atomically;
use meniscus_sph::maps::{MapData, VolumeMap};
use meniscus_sph::maps::{MapRequest, StaticMaps, map_context};
use meniscus_sph::{ConfigError, Real, Vec3, World, WorldConfig};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"MNSCVMAP";
/// 2: the maps' friction field with the no-slip cap β_max = 2 (1 had Morris's 1.5).
const VERSION: u32 = 2;

/// What [`load_or_build`] did.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct CacheReport {
    /// Maps read from the cache.
    pub read: usize,
    /// Maps built (and written to the cache).
    pub built: usize,
}

/// The maps, what the cache did, and a warning if it could not be written.
pub type CachedMaps = (Vec<VolumeMap>, CacheReport, Option<String>);

/// The volume maps of `config` (in [`World::map_requests`] order), read from `dir` where a valid file exists and
/// built (then written there) otherwise; `None` when the world has no volume maps. A cache that cannot be
/// written only costs the next run the build: the error is returned beside the maps as a warning.
pub fn load_or_build(config: &WorldConfig, dir: &Path) -> Result<Option<CachedMaps>, ConfigError> {
    let Some((requests, spacing)) = World::map_requests(config) else { return Ok(None) };
    let context = map_context(config.particle_radius);
    let mut report = CacheReport::default();
    let mut warning = None;
    let mut maps = Vec::with_capacity(requests.len());
    for request in &requests {
        let key = key(request, spacing, config.particle_radius);
        let path = dir.join(format!("{key:016x}.vmap"));
        if let Some(map) = read(&path, key).and_then(|d| VolumeMap::from_data(d, &context)) {
            report.read += 1;
            maps.push(map);
            continue;
        }
        let built = StaticMaps::build(std::slice::from_ref(request), &context, spacing)?.remove(0);
        report.built += 1;
        if let Err(e) = std::fs::create_dir_all(dir).and_then(|_| write(&path, key, &built.to_data())) {
            warning = Some(format!("cannot write the volume-map cache {}: {e}", path.display()));
        }
        maps.push(built);
    }
    Ok(Some((maps, report, warning)))
}

/// What [`build_world`] did with the cache: the counts and a warning if it could not be written.
pub type CacheOutcome = (CacheReport, Option<String>);

/// The world of `config`, its volume maps (if it has any) read from or written to the cache folder `dir`
/// ([`load_or_build`]); with `dir` `None` they are built and not kept. The outcome is `None` when nothing was
/// cached (no maps, or no folder). Shared by `meniscus run` and the Python package.
pub fn build_world(config: &WorldConfig, dir: Option<&Path>) -> Result<(World, Option<CacheOutcome>), ConfigError> {
    let cached = match dir {
        Some(dir) => load_or_build(config, dir)?,
        None => None,
    };
    match cached {
        None => Ok((World::new(config.clone())?, None)),
        Some((maps, report, warning)) => Ok((World::with_maps(config.clone(), Some(maps))?, Some((report, warning)))),
    }
}

/// The cache folder of a run writing to `out`.
pub fn cache_dir(out: &Path) -> PathBuf {
    out.join("volume_maps")
}

/// FNV-1a over the map's inputs.
fn key(request: &MapRequest, spacing: Real, radius: Real) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    h.bytes(&VERSION.to_le_bytes());
    h.bytes(&[u8::from(request.inside)]);
    for v in [spacing, radius] {
        h.bytes(&v.to_le_bytes());
    }
    for v in &request.mesh.vertices {
        h.vec3(*v);
    }
    for t in &request.mesh.triangles {
        for i in t {
            h.bytes(&i.to_le_bytes());
        }
    }
    h.0
}

struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ *b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn vec3(&mut self, v: Vec3) {
        for c in v.to_array() {
            self.bytes(&c.to_le_bytes());
        }
    }
}

fn write(path: &Path, key: u64, d: &MapData) -> io::Result<()> {
    let mut body = Vec::with_capacity(64 + d.table.len() * 4 + d.nodes.len() * 16);
    body.extend_from_slice(MAGIC);
    body.extend_from_slice(&VERSION.to_le_bytes());
    body.extend_from_slice(&key.to_le_bytes());
    for v in d.origin.to_array().into_iter().chain([d.spacing]) {
        body.extend_from_slice(&v.to_le_bytes());
    }
    for b in d.blocks {
        body.extend_from_slice(&b.to_le_bytes());
    }
    for v in [d.far, d.support] {
        body.extend_from_slice(&v.to_le_bytes());
    }
    body.extend_from_slice(&(d.table.len() as u64).to_le_bytes());
    d.table.iter().for_each(|s| body.extend_from_slice(&s.to_le_bytes()));
    body.extend_from_slice(&(d.nodes.len() as u64).to_le_bytes());
    d.nodes.iter().flatten().for_each(|v| body.extend_from_slice(&v.to_le_bytes()));
    let crc = crc32fast::hash(&body);
    write_atomically(path, |w| {
        w.write_all(&body)?;
        w.write_all(&crc.to_le_bytes())
    })
}

/// The file's contents if it exists, verifies (magic, version, key, CRC, lengths) and is for `key`.
fn read(path: &Path, key: u64) -> Option<MapData> {
    let bytes = std::fs::read(path).ok()?;
    let (body, crc) = bytes.split_at_checked(bytes.len().checked_sub(4)?)?;
    if crc32fast::hash(body).to_le_bytes() != crc || !body.starts_with(MAGIC) {
        return None;
    }
    let mut r = Reader { bytes: &body[MAGIC.len()..] };
    if r.u32()? != VERSION || r.u64()? != key {
        return None;
    }
    let origin = Vec3::new(r.f32()?, r.f32()?, r.f32()?);
    let spacing = r.f32()?;
    let blocks = [r.u32()?, r.u32()?, r.u32()?];
    let (far, support) = (r.f32()?, r.f32()?);
    let table_len = usize::try_from(r.u64()?).ok()?;
    let table = (0..table_len).map(|_| r.u32()).collect::<Option<Vec<_>>>()?;
    let node_len = usize::try_from(r.u64()?).ok()?;
    let nodes = (0..node_len).map(|_| Some([r.f32()?, r.f32()?, r.f32()?, r.f32()?])).collect::<Option<Vec<_>>>()?;
    r.bytes.is_empty().then_some(MapData { origin, spacing, blocks, table, nodes, far, support })
}

struct Reader<'a> {
    bytes: &'a [u8],
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.bytes.split_at_checked(N)?;
        self.bytes = rest;
        head.try_into().ok()
    }
    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }
    fn f32(&mut self) -> Option<f32> {
        self.take().map(f32::from_le_bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use meniscus_sph::{Aabb, BoundaryModel, DfsphParams, SolverConfig, VolumeMapParams};

    fn config() -> WorldConfig {
        let scene = crate::load_scene("dam_break").unwrap();
        let mut c = scene.world;
        c.particle_radius = 0.02;
        c.container = Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.4, 0.2));
        c.fluid_blocks = vec![Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.2, 0.2))];
        let model = BoundaryModel::VolumeMaps(VolumeMapParams::default());
        c.solver = SolverConfig::Dfsph(DfsphParams { boundary: model, ..DfsphParams::default() });
        c
    }

    #[test]
    fn a_second_run_reads_the_maps_and_a_damaged_file_is_rebuilt() {
        let dir = std::env::temp_dir().join(format!("meniscus-map-cache-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let c = config();
        let (first, report, warning) = load_or_build(&c, &dir).unwrap().unwrap();
        assert_eq!((report, warning), (CacheReport { read: 0, built: 1 }, None));
        let (second, report, _) = load_or_build(&c, &dir).unwrap().unwrap();
        assert_eq!(report, CacheReport { read: 1, built: 0 });
        let p = Vec3::new(0.1, 0.03, 0.1);
        assert_eq!(first[0].sample(p), second[0].sample(p));
        // The world built from cached maps is the world built from scratch.
        let a = World::with_maps(c.clone(), Some(second)).unwrap();
        let b = World::new(c.clone()).unwrap();
        assert_eq!(a.particles().positions, b.particles().positions);
        // A flipped byte fails the CRC: the map is rebuilt, not read.
        let file = std::fs::read_dir(&dir).unwrap().next().unwrap().unwrap().path();
        let mut bytes = std::fs::read(&file).unwrap();
        bytes[100] ^= 1;
        std::fs::write(&file, bytes).unwrap();
        let (_, report, _) = load_or_build(&c, &dir).unwrap().unwrap();
        assert_eq!(report, CacheReport { read: 0, built: 1 });
        // Another radius is another key.
        let mut other = c;
        other.particle_radius = 0.025;
        let (_, report, _) = load_or_build(&other, &dir).unwrap().unwrap();
        assert_eq!(report.built, 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
