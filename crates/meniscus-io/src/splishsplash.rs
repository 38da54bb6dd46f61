//! Import of SPlisHSPlasH JSON scenes (the `Configuration`, `Materials`, `FluidBlocks`, `FluidModels` and
//! `RigidBodies` blocks of its scene format) into a [`Scene`]. What maps, and how, is documented in
//! `docs/scene-format.md` ("Importing SPlisHSPlasH scenes"); in short:
//!
//! - `particleRadius`, `gravitation`, `stopAt` (→ `end_time`), `dataExportFPS` (→ `fps`) map directly;
//! - `cflFactor` f → our CFL number λ = 0.4 f, because SPlisHSPlasH's step is `f · 0.4 · 2r / v_max` and ours
//!   `λ · 2r / v`; `cflMaxTimeStepSize` (or `timeStepSize` when `cflMethod` is 0) → `max_dt`,
//!   `cflMinTimeStepSize` → `min_dt`;
//! - `simulationMethod` 0 (WCSPH, Becker & Teschner 2007, Tait equation p = B((ρ/ρ₀)^γ − 1)) → `muller2003`
//!   with the linearised stiffness k = B γ / ρ₀ (same speed of sound, linear instead of Tait equation);
//!   4 (DFSPH) → `dfsph` (Bender & Koschier 2017, as SPlisHSPlasH's), `maxError`/`maxErrorV` (percent) →
//!   `max_density_error`/`max_divergence_error` (fractions), iteration limits and `enableDivergenceSolver`
//!   unchanged; 1 (PCISPH) and 3 (IISPH), whose pressure solves also enforce ρ = ρ₀ to `maxError`, → `dfsph`
//!   the same way, with a warning; every other method (PBF, PF, ICSPH) is refused;
//! - `density0` → `rest_density`; the viscosity coefficient of the `Standard` (1) and implicit (3–7)
//!   methods is a kinematic viscosity ν (m²/s) in SPlisHSPlasH and maps to ours unchanged (the
//!   discretisation differs); XSPH (2) is a dimensionless smoothing factor and is not mapped;
//! - `FluidBlocks`: the particles SPlisHSPlasH samples in the box `[scale ⊙ start, scale ⊙ end] + translation`
//!   (see `splishsplash/fluid.rs`: the block is shrunk so that Meniscus's lattice holds exactly those points);
//!   `FluidModels`: an OBJ mesh becomes a `WorldConfig::fluid_meshes` entry filled on SPlisHSPlasH's lattice,
//!   a `.bgeo` particle file `WorldConfig::fluid_particles`; `sim2D` is refused;
//! - booleans are read as SPlisHSPlasH reads them (`true`/`false` or an integer, 0 = false; see
//!   `splishsplash/reader.rs`);
//! - a `RigidBodies` entry that is a wall box (`isWall` or `mapInvert`, a unit-box geometry, no rotation) is
//!   the container: `translation ± scale / 2`. Every other rigid body is a static solid: a unit box becomes a
//!   `box` primitive, any other geometry an OBJ mesh read relative to the scene file, placed by its scale,
//!   rotation (`rotationAngle` in radians → degrees) and translation. Dynamic bodies are kept static, with a
//!   warning (animated and dynamic solids are a later issue). A `mapInvert` body that is not an unrotated unit
//!   box is a solid seen from inside (`inside = true`: a bowl, a rotated tank), and the container box its bounds;
//! - `boundaryHandlingMethod` 0 (Akinci particles) and absent → boundary particles; 1, 2 (density and volume
//!   maps; 2 in most examples) and 3 (Nogina & Sellan 2026, not implemented) → volume maps when the scene has a
//!   mesh solid or a mapInvert mesh container (with 0 too, warned), boundary particles for scenes of boxes
//!   (warned; measured faster there and closer to SPlisHSPlasH, docs/validation.md "Volume maps").
//!
//! - `Emitters` and the emitter keys of `Materials[0]` → `[[emitters]]`, `[domain]` and `max_particles` (see
//!   `splishsplash/emitters.rs`);
//! - a DFSPH scene with no wall box and no mapInvert solid (an open domain: fluid on a plate) gets a container
//!   without walls around everything and a `[domain]` two supports beyond the solids and the fluid, with volume
//!   maps for its solids (see `splishsplash/open_domain.rs`).
//!
//! Every key that is not used is listed in [`Scene::warnings`]; nothing is dropped silently.

use crate::scene::Scene;
use crate::scene_error::{Location, SceneError};
use meniscus_sph::DEFAULT_MAX_PARTICLES;
use meniscus_sph::{
    Aabb, BoundaryModel, DfsphParams, FluidProperties, Muller2003Params, Real, Solid, SolidMotion, SolidShape,
    SolverConfig, TimeStepParams, Transform, Vec3, ViscositySolver, VolumeMapParams, WorldConfig,
};
use reader::{Keyed, Reader, join, object};
use serde_json::{Map, Value};
use std::path::PathBuf;

/// SPlisHSPlasH's default `dataExportFPS` (1/s).
const DEFAULT_EXPORT_FPS: Real = 25.0;
/// Simulated time when the scene has no positive `stopAt` (s).
const DEFAULT_END_TIME: Real = 5.0;
/// SPlisHSPlasH's CFL step is `cflFactor · 0.4 · 2r / v_max` (TimeStep::computeCFL); ours is `λ · 2r / v`.
const CFL_SCALE: Real = 0.4;

/// Parses SPlisHSPlasH scene JSON. `origin` names the source in error messages.
pub fn parse_splishsplash_scene(
    text: &str,
    origin: &str,
    name: &str,
    path: Option<PathBuf>,
) -> Result<Scene, SceneError> {
    let root: Value = serde_json::from_str(text).map_err(|e| {
        let location = (e.line() > 0).then(|| {
            let offset: usize = text.lines().take(e.line() - 1).map(|l| l.len() + 1).sum::<usize>() + e.column();
            Location::of_offset(text, offset.saturating_sub(1).min(text.len()))
        });
        SceneError::Invalid { origin: origin.into(), location, key: None, message: format!("invalid JSON: {e}") }
    })?;
    let invalid = |(key, message): Keyed| SceneError::Invalid {
        origin: origin.into(),
        location: None,
        key: (!key.is_empty()).then_some(key),
        message,
    };
    let mut reader = Reader::new();
    let mut scene = build_scene(&root, &mut reader, name, path.clone()).map_err(invalid)?;
    let mut unused = Vec::new();
    reader.unused(&root, "", &mut unused);
    if !unused.is_empty() {
        reader.warnings.push(format!("keys not supported by Meniscus, ignored: {}", unused.join(", ")));
    }
    scene.world.validate().map_err(|e| SceneError::Invalid {
        origin: origin.into(),
        location: None,
        key: None,
        message: e.to_string(),
    })?;
    scene.warnings = reader.warnings;
    Ok(scene)
}

fn build_scene(root: &Value, r: &mut Reader, name: &str, path: Option<PathBuf>) -> Result<Scene, Keyed> {
    let root = object(root, "")?;
    let empty = Value::Object(Map::new());
    let config = object(r.get(root, "", "Configuration").unwrap_or(&empty), "Configuration")?;
    let radius_f64 = r.number_f64(config, "Configuration", "particleRadius")?.unwrap_or(0.025);
    let radius = radius_f64 as Real;
    if r.boolean(config, "Configuration", "sim2D")?.unwrap_or(false) {
        return Err(("Configuration.sim2D".into(), "a 2D simulation: Meniscus simulates in 3D only".into()));
    }
    let gravity = r.vec3(config, "Configuration", "gravitation")?.unwrap_or(Vec3::new(0.0, -9.81, 0.0));
    let end_time = r.number(config, "Configuration", "stopAt")?.filter(|t| *t > 0.0).unwrap_or(DEFAULT_END_TIME);
    let fps = r.number(config, "Configuration", "dataExportFPS")?.unwrap_or(DEFAULT_EXPORT_FPS);
    let time_step = time_step(config, r)?;
    let (mut fluid, viscosity_solver, boundary_viscosity) = material(root, radius, r)?;
    let mut solver = solver(config, fluid.rest_density, r)?;
    match &mut solver {
        SolverConfig::Dfsph(p) => {
            p.viscosity_solver = viscosity_solver;
            p.boundary_viscosity = boundary_viscosity.unwrap_or(p.boundary_viscosity);
        }
        _ if viscosity_solver != ViscositySolver::Explicit => {
            r.warnings.push("an implicit viscosityMethod with WCSPH: muller2003's viscosity is explicit".into())
        }
        _ => {}
    }
    if fluid.surface_tension > 0.0 && !matches!(solver, SolverConfig::Dfsph(_)) {
        r.warnings.push("surface tension with WCSPH: muller2003 has none; imported without it".into());
        fluid.surface_tension = 0.0;
    }
    let (container, solids) = rigid_bodies(root, r, path.as_deref())?;
    // A scene with emitters may start without fluid.
    let emits = root.get("Emitters").and_then(Value::as_array).is_some_and(|a| !a.is_empty());
    let imported = match fluid::fluid(root, r, radius_f64, path.as_deref()) {
        Err((key, message)) if emits && key == "FluidBlocks" && message.contains("needs at least one") => {
            fluid::ImportedFluid::default()
        }
        imported => imported?,
    };
    let mut flow = emitters::flow(root, r, radius, &imported)?;
    let open = match container {
        None if !solids.iter().any(|s| s.inside) => {
            let faces: Vec<Vec3> = flow.emitters.iter().flat_map(|e| e.face_points(radius)).collect();
            open_domain::open_domain(&solids, &imported, &faces, radius)
        }
        _ => None,
    };
    if let Some(o) = open {
        r.warnings.push(format!(
            "no wall box: an open domain; fluid leaving [{:?}, {:?}] is removed ([domain]) and the container \
             around it has no walls",
            o.domain.min.to_array(),
            o.domain.max.to_array()
        ));
        flow.domain = Some(flow.domain.map_or(o.domain, |d| intersection(d, o.domain)));
    }
    let container =
        boundary_model(config, r, &mut solver, container.or(open.map(|o| o.container)), &solids, open.is_some())?;
    let world = WorldConfig {
        particle_radius: radius,
        gravity,
        container,
        periodic: [false; 3],
        fluid,
        fluid_blocks: imported.blocks,
        fluid_meshes: imported.meshes,
        fluid_particles: imported.particles,
        solver,
        time_step,
        max_particles: flow.max_particles.unwrap_or(DEFAULT_MAX_PARTICLES),
        solids,
        emitters: flow.emitters,
        outflows: Vec::new(),
        domain: flow.domain,
        device: Default::default(),
    };
    let description = format!("imported from SPlisHSPlasH scene {name}");
    Ok(Scene {
        name: name.into(),
        description,
        world,
        end_time,
        fps,
        path,
        warnings: Vec::new(),
        probes: Default::default(),
        diffuse: (false, Default::default()),
    })
}

mod emitters;
mod open_domain;

/// The overlap of two boxes (m); an empty overlap gives a box with `min > max`, which the domain check names.
fn intersection(a: Aabb, b: Aabb) -> Aabb {
    Aabb::new(a.min.max(b.min), a.max.min(b.max))
}

fn time_step(config: &Map<String, Value>, r: &mut Reader) -> Result<TimeStepParams, Keyed> {
    let d = TimeStepParams::default();
    let p = "Configuration";
    let method = r.number(config, p, "cflMethod")?.unwrap_or(1.0);
    let initial = r.number(config, p, "timeStepSize")?;
    let max = r.number(config, p, "cflMaxTimeStepSize")?;
    let factor = r.number(config, p, "cflFactor")?.unwrap_or(1.0);
    let min = r.number(config, p, "cflMinTimeStepSize")?;
    let max_dt = if method == 0.0 {
        r.warnings
            .push("cflMethod 0 (fixed time step): Meniscus always adapts the step; timeStepSize becomes max_dt".into());
        initial.unwrap_or(0.001)
    } else {
        max.unwrap_or(0.005)
    };
    if method == 2.0 {
        r.warnings.push("cflMethod 2 (iteration-count control): the plain CFL condition is used".into());
    }
    Ok(TimeStepParams { cfl_factor: CFL_SCALE * factor, max_dt, min_dt: min.unwrap_or(d.min_dt), ..d })
}

fn solver(config: &Map<String, Value>, rest_density: Real, r: &mut Reader) -> Result<SolverConfig, Keyed> {
    let method = r.number(config, "Configuration", "simulationMethod")?.unwrap_or(4.0);
    let params = Muller2003Params::default();
    match method as i64 {
        0 => {
            let (wc, path) = match config.get("WCSPH").and_then(Value::as_object) {
                Some(block) => (block, "Configuration.WCSPH"),
                None => (config, "Configuration"),
            };
            let b = r.number(wc, path, "stiffness")?.unwrap_or(50_000.0);
            let gamma = r.number(wc, path, "exponent")?.unwrap_or(7.0);
            r.warnings.push(format!(
                "simulationMethod 0 (WCSPH, Tait equation, stiffness {b} Pa, exponent {gamma}) runs as muller2003 \
                 with the linearised stiffness k = stiffness·exponent/density0 = {} m²/s²",
                b * gamma / rest_density
            ));
            Ok(SolverConfig::Muller2003(Muller2003Params { stiffness: b * gamma / rest_density, ..params }))
        }
        4 => dfsph(config, "DFSPH", r).map(SolverConfig::Dfsph),
        m @ (1 | 3) => {
            let name = if m == 1 { "PCISPH" } else { "IISPH" };
            r.warnings.push(format!(
                "simulationMethod {m} ({name}) runs as dfsph: the same constant-density pressure solve to its \
                 maxError, plus DFSPH's divergence-free solve"
            ));
            dfsph(config, name, r).map(SolverConfig::Dfsph)
        }
        m => Err((
            "Configuration.simulationMethod".into(),
            format!(
                "method {m} is not supported; Meniscus imports 0 (WCSPH), 4 (DFSPH), and 1 (PCISPH) and 3 (IISPH) \
                 as DFSPH"
            ),
        )),
    }
}

/// SPlisHSPlasH ≥ 2.10 keeps the DFSPH settings in a `DFSPH` block, older scenes in `Configuration` itself.
/// PCISPH and IISPH keep theirs in a `PCISPH` / `IISPH` block (`name`) with the same keys.
fn dfsph(config: &Map<String, Value>, name: &str, r: &mut Reader) -> Result<DfsphParams, Keyed> {
    let nested = format!("Configuration.{name}");
    let (block, path) = match config.get(name).and_then(Value::as_object) {
        Some(block) => (block, nested.as_str()),
        None => (config, "Configuration"),
    };
    let d = DfsphParams::default();
    let count = |v: Option<Real>, default: u32| v.map_or(default, |v| v.max(0.0) as u32);
    Ok(DfsphParams {
        // Percent in SPlisHSPlasH, fractions here.
        max_density_error: r.number(block, path, "maxError")?.map_or(d.max_density_error, |e| e / 100.0),
        max_divergence_error: r.number(block, path, "maxErrorV")?.map_or(d.max_divergence_error, |e| e / 100.0),
        min_iterations: count(r.number(block, path, "minIterations")?, d.min_iterations),
        max_iterations: count(r.number(block, path, "maxIterations")?, d.max_iterations),
        max_divergence_iterations: count(r.number(block, path, "maxIterationsV")?, d.max_divergence_iterations),
        divergence_solve: r.boolean(block, path, "enableDivergenceSolver")?.unwrap_or(d.divergence_solve),
        ..d
    })
}

/// The fluid's properties and how DFSPH integrates its viscosity: the implicit methods (3–7) run as the implicit
/// solve of Weiler et al. 2018 (7 exactly; 3–6 with an import note: their discretisations differ).
fn material(root: &Map<String, Value>, radius: Real, r: &mut Reader) -> Result<Material, Keyed> {
    let d = FluidProperties::default();
    let explicit = ViscositySolver::Explicit;
    let Some(materials) = r.get(root, "", "Materials") else { return Ok((d, explicit, None)) };
    let list = materials.as_array().ok_or(("Materials".to_string(), "expected an array".to_string()))?;
    if list.len() > 1 {
        r.warnings.push(format!("{} materials: Meniscus has one fluid; only Materials[0] is used", list.len()));
    }
    let Some(first) = list.first() else { return Ok((d, explicit, None)) };
    let path = "Materials[0]";
    let m = object(first, path)?;
    r.get(m, path, "id");
    let rest_density = r.number(m, path, "density0")?.unwrap_or(d.rest_density);
    let method = r.number(m, path, "viscosityMethod")?.unwrap_or(1.0) as i64;
    let (block, block_path) = method_block(m, path, "viscosity")?;
    let coefficient = r.number(block, &block_path, "viscosity")?;
    let solver = match (method, coefficient) {
        (3..=7, Some(_)) => {
            let ViscositySolver::Implicit { tolerance, max_iterations } = ViscositySolver::IMPLICIT else {
                unreachable!("the implicit default")
            };
            // Weiler 2018's CG stops at the relative residual `viscoMaxError` (SPlisHSPlasH's default 0.01).
            let tolerance = r.number(block, &block_path, "viscoMaxError")?.unwrap_or(tolerance).clamp(1.0e-8, 0.1);
            let max_iterations =
                r.number(block, &block_path, "viscoMaxIter")?.map_or(max_iterations, |n| n.max(1.0) as u32);
            if method != 7 {
                r.warnings.push(format!(
                    "viscosityMethod {method} runs as the implicit viscosity of Weiler et al. 2018 (method 7): the same \
                     ν, a different discretisation"
                ));
            }
            ViscositySolver::Implicit { tolerance, max_iterations }
        }
        _ => explicit,
    };
    let viscosity = match (method, coefficient) {
        (0, _) | (_, None) => 0.0,
        (2, Some(c)) => {
            r.warnings.push(format!("viscosityMethod 2 (XSPH, factor {c}) is not a physical viscosity; ν = 0 used"));
            0.0
        }
        (_, Some(c)) => c,
    };
    // The implicit methods' wall coefficient is a kinematic ν_b like ours (SPlisHSPlasH's μ_b = ρ₀ ν_b).
    let boundary = r.number(block, &block_path, "viscosityBoundary")?.map(|b| b.max(0.0));
    let surface_tension = surface_tension(m, path, radius, r)?;
    Ok((FluidProperties { rest_density, viscosity, surface_tension, ..Default::default() }, solver, boundary))
}

/// The block of material `m` (at `path`) that holds `key`: SPlisHSPlasH ≥ 2.10 nests a method's coefficients in a
/// block named after the method ("Standard viscosity", "Zorilla, Ritter, et al. 2020"), older scenes keep them in
/// the material itself. Returns the block and its key path.
fn method_block<'m>(
    m: &'m Map<String, Value>,
    path: &str,
    key: &str,
) -> Result<(&'m Map<String, Value>, String), Keyed> {
    match m.iter().find(|(_, v)| v.get(key).is_some()) {
        Some((name, value)) => Ok((object(value, &join(path, name))?, join(path, name))),
        None => Ok((m, path.to_string())),
    }
}

/// σ (N/m) of the material's surface tension. Zorilla, Ritter et al. 2020 (`surfaceTensionMethod` 5) push each
/// surface particle by k κ n (N), so k is σ times the surface a particle stands for, (2r)² on the lattice:
/// σ = k / (2r)². The other methods' coefficients have no such counterpart and are dropped with a warning.
fn surface_tension(m: &Map<String, Value>, path: &str, radius: Real, r: &mut Reader) -> Result<Real, Keyed> {
    let method = r.number(m, path, "surfaceTensionMethod")?.unwrap_or(0.0) as i64;
    let (block, block_path) = method_block(m, path, "surfaceTension")?;
    let Some(k) = r.number(block, &block_path, "surfaceTension")?.filter(|k| *k > 0.0 && method != 0) else {
        return Ok(0.0);
    };
    if method != 5 {
        r.warnings.push(format!(
            "surfaceTensionMethod {method} (coefficient {k}) has no counterpart in Meniscus; imported without \
             surface tension (Meniscus has Akinci et al. 2013 with σ in N/m: [fluid] surface_tension)"
        ));
        return Ok(0.0);
    }
    let sigma = k / (4.0 * radius * radius);
    r.warnings.push(format!(
        "surfaceTensionMethod 5 (Zorilla, Ritter et al. 2020, k = {k} N·m per particle) runs as Akinci et al. 2013 \
         with σ = k/(2r)² = {sigma} N/m"
    ));
    Ok(sigma)
}

/// The fluid, its viscosity solver and the wall viscosity ν_b (m²/s) when the material gives one.
type Material = (FluidProperties, ViscositySolver, Option<Real>);

/// `boundaryHandlingMethod` 0 (Akinci 2012 particles) → boundary particles; 1 (Koschier & Bender 2017 density
/// maps) and 2 (Bender et al. 2019 volume maps) → Meniscus's volume maps. A `mapInvert` mesh (the container
/// seen from inside) needs maps: it gets them, with a warning, whatever the method. Returns the container box:
/// the wall box, else the inside solids' bounds.
fn boundary_model(
    config: &Map<String, Value>,
    r: &mut Reader,
    solver: &mut SolverConfig,
    container: Option<Aabb>,
    solids: &[Solid],
    open: bool,
) -> Result<Aabb, Keyed> {
    let method = r.number(config, "Configuration", "boundaryHandlingMethod")?.unwrap_or(0.0) as i64;
    let inside = solids.iter().any(|s| s.inside);
    let SolverConfig::Dfsph(p) = solver else {
        if inside || open {
            let what =
                if open { "no wall box to use as the container: an open domain" } else { "a mapInvert mesh container" };
            return Err(("RigidBodies".into(), format!("{what} needs simulationMethod 4 (DFSPH)")));
        }
        return container.ok_or_else(|| ("RigidBodies".into(), "no wall box to use as the container".into()));
    };
    // Maps where they are measured to be better (meshes: DamBreakModelDragons builds in 15 s against 183 s) or
    // needed (a container seen from inside); boxes keep boundary particles, whose walls are tables and which
    // agree better with SPlisHSPlasH on DoubleDamBreak (docs/validation.md, "Volume maps").
    let meshes = solids.iter().any(|s| matches!(s.shape, SolidShape::Mesh(_)));
    let maps = match method {
        // Only volume maps leave a container box without walls.
        _ if open => true,
        0 if inside => {
            r.warnings.push("boundaryHandlingMethod 0 with a mapInvert mesh container: volume maps are used".into());
            true
        }
        0 => false,
        1..=3 if inside || meshes => {
            if method == 3 {
                r.warnings.push(
                    "boundaryHandlingMethod 3 (Nogina & Sellan 2026) is not implemented: volume maps are used".into(),
                );
            }
            true
        }
        1..=3 => {
            r.warnings.push(format!(
                "boundaryHandlingMethod {method} on a scene of boxes: boundary particles are used (measured faster \
                 here and closer to SPlisHSPlasH; [boundary] method = \"volume_map\" after `meniscus convert` \
                 for maps)"
            ));
            false
        }
        m => return Err(("Configuration.boundaryHandlingMethod".into(), format!("method {m} is not 0, 1, 2 or 3"))),
    };
    let walls = container.is_some() && !inside && !open;
    if maps {
        p.boundary =
            BoundaryModel::VolumeMaps(VolumeMapParams { container_walls: walls, ..VolumeMapParams::default() });
    }
    let hull = solids
        .iter()
        .filter(|s| s.inside)
        .filter_map(|s| Aabb::from_points(&s.world_mesh(0.01).vertices))
        .reduce(|a, b| Aabb::new(a.min.min(b.min), a.max.max(b.max)));
    container
        .or(hull)
        .ok_or_else(|| ("RigidBodies".into(), "no wall box (isWall or mapInvert) to use as the container".into()))
}

/// The container (the first wall box among the rigid bodies) and the other rigid bodies as static solids; a
/// `mapInvert` body that is not an unrotated unit box becomes a solid seen from inside.
fn rigid_bodies(
    root: &Map<String, Value>,
    r: &mut Reader,
    scene_path: Option<&std::path::Path>,
) -> Result<(Option<Aabb>, Vec<Solid>), Keyed> {
    let Some(bodies) = r.get(root, "", "RigidBodies") else { return Ok((None, Vec::new())) };
    let list = bodies.as_array().ok_or(("RigidBodies".to_string(), "expected an array".to_string()))?;
    let (mut container, mut solids) = (None, Vec::new());
    for (i, body) in list.iter().enumerate() {
        let path = format!("RigidBodies[{i}]");
        let b = object(body, &path)?;
        let geometry = r.string(b, &path, "geometryFile")?.unwrap_or_default();
        let is_wall = r.boolean(b, &path, "isWall")?.unwrap_or(false);
        let inverted = r.boolean(b, &path, "mapInvert")?.unwrap_or(false);
        let unit_box = geometry.to_ascii_lowercase().contains("unitbox");
        if r.boolean(b, &path, "isDynamic")?.unwrap_or(false) {
            r.warnings.push(format!("{path}: dynamic rigid bodies are not simulated; it stays where it starts"));
        }
        let transform = Transform {
            translation: r.vec3(b, &path, "translation")?.unwrap_or(Vec3::ZERO),
            rotation_axis: r.vec3(b, &path, "rotationAxis")?.unwrap_or(Vec3::Y),
            rotation_angle_deg: r.number(b, &path, "rotationAngle")?.unwrap_or(0.0).to_degrees(),
            scale: r.vec3(b, &path, "scale")?.unwrap_or(Vec3::ONE),
        };
        let turns = transform.rotation_angle_deg / 360.0;
        let unrotated = (turns - turns.round()).abs() <= 1e-6;
        if (is_wall || inverted) && unit_box && unrotated && container.is_none() {
            let half = 0.5 * transform.scale.abs();
            container = Some(Aabb::new(transform.translation - half, transform.translation + half));
            continue;
        }
        let shape = if unit_box {
            SolidShape::Box { half_extents: Vec3::splat(0.5) }
        } else {
            SolidShape::Mesh(fluid::rigid_mesh(&geometry, scene_path).map_err(|m| (join(&path, "geometryFile"), m))?)
        };
        solids.push(Solid { shape, transform, motion: SolidMotion::Static, no_slip: true, inside: inverted });
    }
    Ok((container, solids))
}

mod fluid;
mod reader;
#[cfg(test)]
mod tests;
