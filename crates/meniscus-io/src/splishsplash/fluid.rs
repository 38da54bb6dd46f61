//! The fluid of a SPlisHSPlasH scene: `FluidBlocks` (boxes) and `FluidModels` (closed meshes or particle
//! files), sampled so that Meniscus starts from the particles SPlisHSPlasH starts from.
//!
//! SPlisHSPlasH fills a block (`SimulatorBase::createFluidBlocks`, dense mode 0) with the lattice points
//! `min + 2r·(1 + i)` for `i = 0 … n − 2` per axis, where `n = round((max − min) / 2r)`: the outermost
//! particles sit one diameter 2r inside the faces, and a block with `n − 1 ≤ 1` on any axis stays empty.
//! Meniscus's own blocks put their outermost particles r inside the faces and fit `floor(size / 2r)` per
//! axis, so the import shrinks each block to `[min + r, min + r + 2r·(n − 1)]`, which holds exactly
//! SPlisHSPlasH's points.

use super::reader::{Keyed, Reader, join, object};
use meniscus_sph::{Aabb, FluidMesh, Real, Transform, TriangleMesh, Vec3};
use serde_json::{Map, Value};
use std::path::Path;

/// The imported initial fluid: boxes, meshes to fill and explicit particles (m).
#[derive(Debug, Default)]
pub(super) struct ImportedFluid {
    pub(super) blocks: Vec<Aabb>,
    pub(super) meshes: Vec<FluidMesh>,
    pub(super) particles: Vec<Vec3>,
}

/// Reads `FluidBlocks` and `FluidModels` for particles of radius `radius` (m, the scene's double value).
pub(super) fn fluid(
    root: &Map<String, Value>,
    r: &mut Reader,
    radius: f64,
    scene_path: Option<&Path>,
) -> Result<ImportedFluid, Keyed> {
    let mut out = ImportedFluid { blocks: fluid_blocks(root, r, radius)?, ..ImportedFluid::default() };
    fluid_models(root, r, scene_path, &mut out)?;
    if out.blocks.is_empty() && out.meshes.is_empty() && out.particles.is_empty() {
        return Err((
            "FluidBlocks".into(),
            "the scene needs at least one non-empty FluidBlocks or FluidModels entry".into(),
        ));
    }
    Ok(out)
}

/// The Meniscus block whose lattice is SPlisHSPlasH's mode-0 lattice of the block `[min, max]` (m, in double
/// precision as SPlisHSPlasH computes: a size of exactly 12.5 diameters rounds the same way), or the per-axis
/// point counts when SPlisHSPlasH leaves it empty.
pub(super) fn splishsplash_block(min: [f64; 3], max: [f64; 3], radius: f64) -> Result<Aabb, [i64; 3]> {
    let diameter = 2.0 * radius;
    let steps = |a: usize| ((max[a] - min[a]) / diameter).round() as i64 - 1;
    let n = [steps(0), steps(1), steps(2)];
    if n.iter().any(|&k| k <= 1) {
        return Err(n);
    }
    let lo = |a: usize| (min[a] + radius) as Real;
    let hi = |a: usize| (min[a] + radius + diameter * n[a] as f64) as Real;
    Ok(Aabb::new(Vec3::new(lo(0), lo(1), lo(2)), Vec3::new(hi(0), hi(1), hi(2))))
}

fn fluid_blocks(root: &Map<String, Value>, r: &mut Reader, radius: f64) -> Result<Vec<Aabb>, Keyed> {
    let Some(blocks) = r.get(root, "", "FluidBlocks") else { return Ok(Vec::new()) };
    let list = blocks.as_array().ok_or(("FluidBlocks".to_string(), "expected an array".to_string()))?;
    let mut out = Vec::new();
    for (i, block) in list.iter().enumerate() {
        let path = format!("FluidBlocks[{i}]");
        let b = object(block, &path)?;
        let start = r.vec3_f64(b, &path, "start")?.ok_or((join(&path, "start"), "missing".to_string()))?;
        let end = r.vec3_f64(b, &path, "end")?.ok_or((join(&path, "end"), "missing".to_string()))?;
        let translation = r.vec3_f64(b, &path, "translation")?.unwrap_or([0.0; 3]);
        let scale = r.vec3_f64(b, &path, "scale")?.unwrap_or([1.0; 3]);
        let place = |p: [f64; 3]| [0, 1, 2].map(|a| scale[a] * p[a] + translation[a]);
        dense_mode(b, r, &path)?;
        initial_velocity(b, r, &path)?;
        r.get(b, &path, "id");
        match splishsplash_block(place(start), place(end), radius) {
            Ok(aabb) => out.push(aabb),
            Err(n) => r.warnings.push(format!(
                "{path} is empty in SPlisHSPlasH ({}×{}×{} particles: it needs at least 2 per axis); left out",
                n[0].max(0),
                n[1].max(0),
                n[2].max(0)
            )),
        }
    }
    Ok(out)
}

fn dense_mode(b: &Map<String, Value>, r: &mut Reader, path: &str) -> Result<(), Keyed> {
    let mode = r.number(b, path, "denseMode")?.unwrap_or(0.0);
    if mode != 0.0 {
        r.warnings.push(format!("{path}.denseMode {mode}: Meniscus fills fluid on a cubic lattice (mode 0)"));
    }
    Ok(())
}

fn initial_velocity(b: &Map<String, Value>, r: &mut Reader, path: &str) -> Result<(), Keyed> {
    for key in ["initialVelocity", "initialAngularVelocity"] {
        if let Some(v) = r.vec3(b, path, key)?.filter(|v| *v != Vec3::ZERO) {
            r.warnings.push(format!("{path}.{key} {v}: initial velocities are not supported, fluid at rest"));
        }
    }
    Ok(())
}

fn fluid_models(
    root: &Map<String, Value>,
    r: &mut Reader,
    scene_path: Option<&Path>,
    out: &mut ImportedFluid,
) -> Result<(), Keyed> {
    let Some(models) = r.get(root, "", "FluidModels") else { return Ok(()) };
    let list = models.as_array().ok_or(("FluidModels".to_string(), "expected an array".to_string()))?;
    for (i, model) in list.iter().enumerate() {
        let path = format!("FluidModels[{i}]");
        let m = object(model, &path)?;
        let file = r.string(m, &path, "particleFile")?.filter(|f| !f.is_empty());
        let file = file.ok_or((join(&path, "particleFile"), "missing: a mesh or particle file".to_string()))?;
        let transform = Transform {
            translation: r.vec3(m, &path, "translation")?.unwrap_or(Vec3::ZERO),
            rotation_axis: r.vec3(m, &path, "rotationAxis")?.unwrap_or(Vec3::Y),
            rotation_angle_deg: r.number(m, &path, "rotationAngle")?.unwrap_or(0.0).to_degrees(),
            scale: r.vec3(m, &path, "scale")?.unwrap_or(Vec3::ONE),
        };
        r.get(m, &path, "id");
        dense_mode(m, r, &path)?;
        initial_velocity(m, r, &path)?;
        if r.boolean(m, &path, "invert")?.unwrap_or(false) {
            return Err((join(&path, "invert"), "an inverted fluid mesh (fluid outside it) is not supported".into()));
        }
        // SPlisHSPlasH tests lattice points against a signed distance field of this resolution; Meniscus
        // tests them against the mesh itself.
        r.get(m, &path, "resolutionSDF");
        let key = join(&path, "particleFile");
        let resolved = resolve(&file, scene_path).map_err(|e| (key.clone(), e))?;
        match extension(&file).as_str() {
            "obj" => {
                let mesh = crate::obj::load_obj(&resolved).map_err(|e| (key.clone(), e.to_string()))?;
                out.meshes.push(FluidMesh { mesh, transform });
            }
            "ply" => {
                return Err((key, format!("{file}: PLY meshes are not read for fluid volumes; convert it to OBJ")));
            }
            "bgeo" => out.particles.extend(particle_file(&resolved, &transform, r, &path).map_err(|e| (key, e))?),
            other => {
                return Err((
                    key,
                    format!("{file}: .{other} files are not supported; Meniscus reads OBJ meshes and .bgeo particles"),
                ));
            }
        }
    }
    Ok(())
}

/// The lower-case extension of `file`, `bgeo` for `.bgeo.gz`.
fn extension(file: &str) -> String {
    let lower = file.to_ascii_lowercase();
    let lower = lower.strip_suffix(".gz").unwrap_or(&lower);
    Path::new(lower).extension().and_then(|e| e.to_str()).unwrap_or("").to_string()
}

/// `file` relative to the scene file's folder (absolute paths unchanged).
pub(super) fn resolve(file: &str, scene_path: Option<&Path>) -> Result<std::path::PathBuf, String> {
    // Without a scene file (text given directly) there is no folder to resolve the path against; refusing
    // also keeps parsing text free of file reads.
    let scene = scene_path.ok_or_else(|| format!("cannot load {file}: the scene was not read from a file"))?;
    Ok(scene.parent().unwrap_or(Path::new(".")).join(file))
}

/// The positions of a particle file, placed as SPlisHSPlasH's `PartioReaderWriter::readParticles` does:
/// `rotation · (scale_x · p) + translation` (only the first scale component is used).
fn particle_file(file: &Path, t: &Transform, r: &mut Reader, path: &str) -> Result<Vec<Vec3>, String> {
    let points = crate::bgeo::read_bgeo(file).map_err(|e| e.to_string())?;
    if t.scale.y != t.scale.x || t.scale.z != t.scale.x {
        r.warnings.push(format!("{path}.scale {}: SPlisHSPlasH scales particle files by its x component", t.scale));
    }
    if points.attribute("velocity").is_some_and(|a| a.values.iter().any(|&v| v != 0.0)) {
        r.warnings.push(format!("{path}: the particle velocities in the file are not used, fluid at rest"));
    }
    let placed = Transform { scale: Vec3::splat(t.scale.x), ..*t };
    Ok(points.positions.iter().map(|&p| placed.apply(p)).collect())
}

/// An OBJ geometry file of a rigid body, relative to the scene file.
pub(super) fn rigid_mesh(file: &str, scene_path: Option<&Path>) -> Result<TriangleMesh, String> {
    if file.is_empty() {
        return Err("a rigid body needs a geometryFile".into());
    }
    crate::obj::load_obj(&resolve(file, scene_path)?).map_err(|e| e.to_string())
}
