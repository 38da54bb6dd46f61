//! Scene files: versioned TOML in SI units (see `docs/scene-format.md`), parsed into a [`Scene`] that holds a
//! [`WorldConfig`] plus output settings. Unknown keys are rejected; every error names the file, line and key.

use crate::builtin::{BUILTIN_SCENES, builtin_scene};
use crate::scene_error::{SceneError, at_key, from_toml_error};
use meniscus_sph::DEFAULT_MAX_PARTICLES;
use meniscus_sph::DiffuseParams;
use meniscus_sph::{
    Aabb, BoundaryModel, ComputeDevice, ConfigError, DfsphParams, FlipParams, FlipPreconditioner, FlipTransfer,
    FluidProperties, Muller2003Params, PairGradients, Real, SolverConfig, TimeStepParams, Vec3, ViscosityForm,
    ViscositySolver, WorldConfig,
};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The scene format version this build reads.
pub const FORMAT_VERSION: i64 = 1;

/// A parsed, validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Short name (the built-in name, or the file stem).
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The simulation to build.
    pub world: WorldConfig,
    /// Simulated time to run (s).
    pub end_time: Real,
    /// Output frames per simulated second (1/s).
    pub fps: Real,
    /// The file it came from (`None` for built-ins).
    pub path: Option<PathBuf>,
    /// Import notes for the user: what was mapped approximately or not at all (empty for native scenes).
    pub warnings: Vec<String>,
    /// Pressure, water-height and force probes (`[probes]`), and their sampling rate.
    pub probes: SceneProbes,
    /// Spray, foam and bubbles (`[diffuse]`): whether the scene switches them on, and their parameters.
    pub diffuse: (bool, DiffuseParams),
}

/// Loads a built-in scene by name, or a scene file by path.
pub fn load_scene(name_or_path: &str) -> Result<Scene, SceneError> {
    if let Some(builtin) = builtin_scene(name_or_path) {
        return parse_scene(builtin.toml, &format!("builtin:{}", builtin.name), builtin.name, None);
    }
    let path = Path::new(name_or_path);
    if !path.exists() {
        let available = BUILTIN_SCENES.iter().map(|s| s.name).collect::<Vec<_>>().join(", ");
        return Err(SceneError::UnknownScene { name: name_or_path.to_string(), available });
    }
    load_scene_file(path)
}

/// Reads and parses the scene file at `path`: a native TOML scene, or a SPlisHSPlasH JSON scene when the
/// name ends in `.json`.
pub fn load_scene_file(path: &Path) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io { path: path.to_path_buf(), source })?;
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
    let origin = path.display().to_string();
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
        return crate::splishsplash::parse_splishsplash_scene(&text, &origin, &name, Some(path.to_path_buf()));
    }
    parse_scene(&text, &origin, &name, Some(path.to_path_buf()))
}

/// Parses scene text. `origin` names the source in error messages (a path or `builtin:<name>`).
pub fn parse_scene(text: &str, origin: &str, name: &str, path: Option<PathBuf>) -> Result<Scene, SceneError> {
    let file: SceneFile = toml::from_str(text).map_err(|e| from_toml_error(origin, text, &e))?;
    if file.format != FORMAT_VERSION {
        return Err(at_key(
            origin,
            text,
            "format",
            format!("unsupported scene format {}; this version of Meniscus reads format {FORMAT_VERSION}", file.format),
        ));
    }
    let scene = file.into_scene(name, path).map_err(|(key, message)| at_key(origin, text, &key, message))?;
    scene.world.validate().map_err(|e| config_error(origin, text, e))?;
    Ok(scene)
}

fn config_error(origin: &str, text: &str, e: ConfigError) -> SceneError {
    match &e {
        ConfigError::InvalidValue { key, .. } => at_key(origin, text, key, e.to_string()),
        ConfigError::TooManyParticles { .. } => at_key(origin, text, "fluid.blocks", e.to_string()),
        ConfigError::NoParticles(_) => at_key(origin, text, "fluid.blocks", e.to_string()),
    }
}

/// Top level of a scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    format: i64,
    #[serde(default)]
    description: String,
    simulation: SimulationSection,
    #[serde(default)]
    time_step: TimeStepSection,
    container: Option<BoxSection>,
    #[serde(default)]
    boundary: boundary::BoundarySection,
    fluid: FluidSection,
    #[serde(default)]
    solver: SolverSection,
    #[serde(default)]
    solids: Vec<solids::SolidSection>,
    probes: Option<probes::ProbesSection>,
    #[serde(default)]
    diffuse: diffuse::DiffuseSection,
    #[serde(default)]
    emitters: Vec<flow::EmitterSection>,
    #[serde(default)]
    outflows: Vec<BoxSection>,
    domain: Option<BoxSection>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulationSection {
    particle_radius: Real,
    #[serde(default = "default_gravity")]
    gravity: [Real; 3],
    #[serde(default = "default_end_time")]
    end_time: Real,
    #[serde(default = "default_fps")]
    fps: Real,
    #[serde(default = "default_max_particles")]
    max_particles: usize,
    #[serde(default)]
    periodic: [bool; 3],
    #[serde(default)]
    device: DeviceName,
}

/// `simulation.device`: where the solver runs.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
enum DeviceName {
    #[default]
    Cpu,
    Gpu,
}

impl From<DeviceName> for ComputeDevice {
    fn from(d: DeviceName) -> Self {
        match d {
            DeviceName::Cpu => ComputeDevice::Cpu,
            DeviceName::Gpu => ComputeDevice::Gpu,
        }
    }
}

fn default_gravity() -> [Real; 3] {
    [0.0, -9.81, 0.0]
}
fn default_end_time() -> Real {
    2.0
}
fn default_fps() -> Real {
    30.0
}
fn default_max_particles() -> usize {
    DEFAULT_MAX_PARTICLES
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct TimeStepSection {
    cfl_factor: Option<Real>,
    max_dt: Option<Real>,
    min_dt: Option<Real>,
    abort_speed: Option<Real>,
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct BoxSection {
    min: [Real; 3],
    max: [Real; 3],
}

impl From<BoxSection> for Aabb {
    fn from(b: BoxSection) -> Self {
        Aabb::new(Vec3::from(b.min), Vec3::from(b.max))
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FluidSection {
    rest_density: Option<Real>,
    viscosity: Option<Real>,
    /// σ (N/m), 0 = off (validated by `WorldConfig::validate`, which names the key).
    surface_tension: Option<Real>,
    /// Work of adhesion in units of 2σ (dimensionless).
    adhesion: Option<Real>,
    #[serde(default)]
    blocks: Vec<BoxSection>,
    /// `[[fluid.meshes]]`: closed meshes filled with fluid.
    #[serde(default)]
    meshes: Vec<fluid_volumes::PlacedFile>,
    /// `[[fluid.particles]]`: particle files.
    #[serde(default)]
    particles: Vec<fluid_volumes::PlacedFile>,
}

/// Which solver, and per-method parameter tables.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct SolverSection {
    #[serde(default)]
    method: SolverMethod,
    #[serde(default)]
    muller2003: Option<Muller2003Section>,
    #[serde(default)]
    dfsph: Option<DfsphSection>,
    /// `[solver.flip]`: the grid solver's parameters (for `method = "flip"` and `"apic"`).
    #[serde(default)]
    flip: Option<FlipSection>,
}

#[derive(Debug, Deserialize, Default, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum SolverMethod {
    Muller2003,
    /// The default for scenes that do not name a method.
    #[default]
    Dfsph,
    /// FLIP on a MAC grid.
    Flip,
    /// APIC on a MAC grid.
    Apic,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct FlipSection {
    cell_size: Option<Real>,
    flip_ratio: Option<Real>,
    cfl_cells: Option<Real>,
    max_dt: Option<Real>,
    pressure_tolerance: Option<Real>,
    max_pressure_iterations: Option<u32>,
    preconditioner: Option<Preconditioner>,
    reseed: Option<bool>,
}

/// The grid solver's pressure preconditioner.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum Preconditioner {
    Mic0,
    Multigrid,
}

impl FlipSection {
    fn params(&self, transfer: FlipTransfer) -> FlipParams {
        let d = FlipParams::default();
        FlipParams {
            transfer,
            cell_size: self.cell_size.or(d.cell_size),
            flip_ratio: self.flip_ratio.unwrap_or(d.flip_ratio),
            cfl_cells: self.cfl_cells.unwrap_or(d.cfl_cells),
            max_dt: self.max_dt.unwrap_or(d.max_dt),
            pressure_tolerance: self.pressure_tolerance.unwrap_or(d.pressure_tolerance),
            max_pressure_iterations: self.max_pressure_iterations.unwrap_or(d.max_pressure_iterations),
            preconditioner: match self.preconditioner {
                None => d.preconditioner,
                Some(Preconditioner::Mic0) => FlipPreconditioner::Mic0,
                Some(Preconditioner::Multigrid) => FlipPreconditioner::Multigrid,
            },
            reseed: self.reseed.unwrap_or(d.reseed),
        }
    }
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct DfsphSection {
    max_density_error: Option<Real>,
    max_divergence_error: Option<Real>,
    min_iterations: Option<u32>,
    max_iterations: Option<u32>,
    max_divergence_iterations: Option<u32>,
    divergence_solve: Option<bool>,
    xsph: Option<Real>,
    walls: Option<Walls>,
    boundary_viscosity: Option<Real>,
    viscosity: Option<ViscosityMethod>,
    viscosity_tolerance: Option<Real>,
    viscosity_max_iterations: Option<u32>,
    viscosity_form: Option<FormKey>,
    pair_gradients: Option<PairGradientsKey>,
}

/// What DFSPH keeps of its fluid pairs during a step (memory against time).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum PairGradientsKey {
    Cached,
    Compact,
    Recomputed,
}

/// The explicit viscosity's SPH Laplacian between fluid particles.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum FormKey {
    Monaghan,
    Morris,
}

/// How DFSPH integrates the viscosity: explicitly, or implicitly (Weiler et al. 2018).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum ViscosityMethod {
    Explicit,
    Implicit,
}

/// Friction of the fluid against walls and solids, as physics: none, or no-slip with the fluid's own ν.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum Walls {
    FreeSlip,
    NoSlip,
}

/// The wall viscosity ν_b (m²/s) that `walls` or `boundary_viscosity` (at most one of them) gives, for a fluid
/// of kinematic viscosity `nu`; `default` when neither is set.
fn boundary_viscosity(
    table: &str,
    walls: Option<Walls>,
    explicit: Option<Real>,
    nu: Real,
    default: Real,
) -> Result<Real, KeyedError> {
    match (walls, explicit) {
        (Some(_), Some(_)) => Err((
            format!("{table}.boundary_viscosity"),
            format!(
                "{table}.walls and {table}.boundary_viscosity both set: keep one (walls = \"no_slip\" uses the fluid's own viscosity)"
            ),
        )),
        (Some(Walls::NoSlip), None) => Ok(nu),
        (Some(Walls::FreeSlip), None) => Ok(0.0),
        (None, explicit) => Ok(explicit.unwrap_or(default)),
    }
}

impl DfsphSection {
    fn params(&self, nu: Real) -> Result<DfsphParams, KeyedError> {
        let d = DfsphParams::default();
        let bvisc = boundary_viscosity("solver.dfsph", self.walls, self.boundary_viscosity, nu, d.boundary_viscosity)?;
        Ok(DfsphParams {
            max_density_error: self.max_density_error.unwrap_or(d.max_density_error),
            max_divergence_error: self.max_divergence_error.unwrap_or(d.max_divergence_error),
            min_iterations: self.min_iterations.unwrap_or(d.min_iterations),
            max_iterations: self.max_iterations.unwrap_or(d.max_iterations),
            max_divergence_iterations: self.max_divergence_iterations.unwrap_or(d.max_divergence_iterations),
            divergence_solve: self.divergence_solve.unwrap_or(d.divergence_solve),
            xsph: self.xsph.unwrap_or(d.xsph),
            boundary_viscosity: bvisc,
            boundary: d.boundary,
            viscosity_solver: self.viscosity_solver()?,
            viscosity_form: self.viscosity_form()?,
            pair_gradients: match self.pair_gradients {
                Some(PairGradientsKey::Recomputed) => PairGradients::Recomputed,
                Some(PairGradientsKey::Compact) => PairGradients::Compact,
                Some(PairGradientsKey::Cached) | None => PairGradients::Cached,
            },
        })
    }

    fn viscosity_form(&self) -> Result<ViscosityForm, KeyedError> {
        match (self.viscosity_form, self.viscosity) {
            (Some(FormKey::Morris), Some(ViscosityMethod::Implicit)) => Err((
                "solver.dfsph.viscosity_form".into(),
                "solver.dfsph.viscosity_form = \"morris\" is for the explicit viscosity; the implicit solver uses the \
                 Monaghan form: remove one of the two"
                    .into(),
            )),
            (Some(FormKey::Morris), _) => Ok(ViscosityForm::Morris),
            _ => Ok(ViscosityForm::Monaghan),
        }
    }

    fn viscosity_solver(&self) -> Result<ViscositySolver, KeyedError> {
        match self.viscosity.unwrap_or(ViscosityMethod::Explicit) {
            ViscosityMethod::Implicit => {
                let ViscositySolver::Implicit { tolerance, max_iterations } = ViscositySolver::IMPLICIT else {
                    unreachable!("the implicit default")
                };
                Ok(ViscositySolver::Implicit {
                    tolerance: self.viscosity_tolerance.unwrap_or(tolerance),
                    max_iterations: self.viscosity_max_iterations.unwrap_or(max_iterations),
                })
            }
            ViscosityMethod::Explicit => {
                let key = if self.viscosity_tolerance.is_some() {
                    "viscosity_tolerance"
                } else if self.viscosity_max_iterations.is_some() {
                    "viscosity_max_iterations"
                } else {
                    return Ok(ViscositySolver::Explicit);
                };
                Err((
                    format!("solver.dfsph.{key}"),
                    format!("solver.dfsph.{key} is set but the viscosity is explicit: add viscosity = \"implicit\""),
                ))
            }
        }
    }
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Muller2003Section {
    stiffness: Option<Real>,
    support_factor: Option<Real>,
    wall_stiffness: Option<Real>,
    wall_damping: Option<Real>,
    speed_limit: Option<Real>,
    clamp_negative_pressure: Option<bool>,
    walls: Option<Walls>,
    boundary_viscosity: Option<Real>,
}

impl Muller2003Section {
    fn params(&self, nu: Real) -> Result<Muller2003Params, KeyedError> {
        let d = Muller2003Params::default();
        let bvisc =
            boundary_viscosity("solver.muller2003", self.walls, self.boundary_viscosity, nu, d.boundary_viscosity)?;
        Ok(Muller2003Params {
            stiffness: self.stiffness.unwrap_or(d.stiffness),
            support_factor: self.support_factor.unwrap_or(d.support_factor),
            wall_stiffness: self.wall_stiffness.unwrap_or(d.wall_stiffness),
            wall_damping: self.wall_damping.unwrap_or(d.wall_damping),
            speed_limit: self.speed_limit.or(d.speed_limit),
            clamp_negative_pressure: self.clamp_negative_pressure.unwrap_or(d.clamp_negative_pressure),
            boundary_viscosity: bvisc,
        })
    }
}

type KeyedError = (String, String);

impl SceneFile {
    fn into_scene(self, name: &str, path: Option<PathBuf>) -> Result<Scene, KeyedError> {
        let sim = &self.simulation;
        check_positive("simulation.end_time", sim.end_time)?;
        check_positive("simulation.fps", sim.fps)?;
        let f = &self.fluid;
        if f.blocks.is_empty() && f.meshes.is_empty() && f.particles.is_empty() && self.emitters.is_empty() {
            return Err((
                "fluid".into(),
                "the scene needs at least one [[fluid.blocks]] table with min and max (or [[fluid.meshes]], \
                 [[fluid.particles]], [[emitters]])"
                    .into(),
            ));
        }
        let solids = solids::solids(&self.solids, path.as_deref())?;
        let domain = self.domain.map(Aabb::from);
        let (container, walls) =
            boundary::container(self.container.map(Aabb::from), &solids, 2.0 * sim.particle_radius, domain)?;
        if !walls && !solids.iter().any(|s| s.inside) && !self.boundary.uses_volume_maps() {
            return Err((
                "boundary.method".into(),
                "an open scene ([domain] without [container]) needs [boundary] method = \"volume_map\": boundary \
                 particles always close the container"
                    .into(),
            ));
        }
        let probes = match &self.probes {
            Some(p) => p.probes(&container, self.solids.len())?,
            None => SceneProbes::default(),
        };
        let diffuse = self.diffuse.params()?;
        let world = WorldConfig {
            particle_radius: sim.particle_radius,
            gravity: Vec3::from(sim.gravity),
            container,
            periodic: sim.periodic,
            fluid: self.fluid_properties(),
            fluid_blocks: self.fluid.blocks.iter().map(|&b| b.into()).collect(),
            fluid_meshes: fluid_volumes::fluid_meshes(&self.fluid.meshes, path.as_deref())?,
            fluid_particles: fluid_volumes::fluid_particles(&self.fluid.particles, path.as_deref())?,
            solver: self.solver_config(walls)?,
            time_step: self.time_step_params(),
            max_particles: sim.max_particles,
            solids,
            emitters: flow::emitters(&self.emitters)?,
            outflows: flow::outflows(&self.outflows),
            domain,
            device: self.simulation.device.into(),
        };
        Ok(Scene {
            name: name.to_string(),
            description: self.description.clone(),
            world,
            end_time: sim.end_time,
            fps: sim.fps,
            path,
            warnings: Vec::new(),
            probes,
            diffuse,
        })
    }

    fn fluid_properties(&self) -> FluidProperties {
        let d = FluidProperties::default();
        FluidProperties {
            rest_density: self.fluid.rest_density.unwrap_or(d.rest_density),
            viscosity: self.fluid.viscosity.unwrap_or(d.viscosity),
            surface_tension: self.fluid.surface_tension.unwrap_or(d.surface_tension),
            adhesion: self.fluid.adhesion.unwrap_or(d.adhesion),
        }
    }

    fn time_step_params(&self) -> TimeStepParams {
        let d = TimeStepParams::default();
        let t = &self.time_step;
        TimeStepParams {
            cfl_factor: t.cfl_factor.unwrap_or(d.cfl_factor),
            max_dt: t.max_dt.unwrap_or(d.max_dt),
            min_dt: t.min_dt.unwrap_or(d.min_dt),
            abort_speed: t.abort_speed.or(d.abort_speed),
        }
    }

    /// The solver; `container_walls` false when a solid seen from inside is the container.
    fn solver_config(&self, container_walls: bool) -> Result<SolverConfig, KeyedError> {
        let nu = self.fluid_properties().viscosity;
        let model = self.boundary.model(container_walls)?;
        if self.solver.method != SolverMethod::Dfsph && model != BoundaryModel::Particles {
            return Err(("boundary.method".into(), "volume maps need solver.method = \"dfsph\"".into()));
        }
        let grid = matches!(self.solver.method, SolverMethod::Flip | SolverMethod::Apic);
        if self.solver.flip.is_some() && !grid {
            return Err((
                "solver.flip".into(),
                "a [solver.flip] table needs solver.method = \"flip\" or \"apic\"".into(),
            ));
        }
        Ok(match self.solver.method {
            SolverMethod::Muller2003 => SolverConfig::Muller2003(match &self.solver.muller2003 {
                Some(s) => s.params(nu)?,
                None => Muller2003Params::default(),
            }),
            SolverMethod::Flip | SolverMethod::Apic => {
                let transfer =
                    if self.solver.method == SolverMethod::Apic { FlipTransfer::Apic } else { FlipTransfer::Flip };
                SolverConfig::Flip(
                    self.solver
                        .flip
                        .as_ref()
                        .map_or_else(|| FlipParams { transfer, ..FlipParams::default() }, |s| s.params(transfer)),
                )
            }
            SolverMethod::Dfsph => SolverConfig::Dfsph(DfsphParams {
                boundary: model,
                ..match &self.solver.dfsph {
                    Some(s) => s.params(nu)?,
                    None => DfsphParams::default(),
                }
            }),
        })
    }
}

fn check_positive(key: &str, v: Real) -> Result<(), KeyedError> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err((key.into(), format!("{v} is invalid: expected a number > 0"))) }
}

mod boundary;
pub(crate) use boundary::OPEN_DOMAIN_MARGIN_RADII;
mod diffuse;
mod flow;
mod fluid_volumes;
mod probes;
mod solids;
pub use probes::SceneProbes;
#[cfg(test)]
mod tests;

/// `text` (a TOML scene) with `simulation.device` set to `device` ("cpu" or "gpu"), for a command-line override
/// that checkpoints keep. Fails on text that is not TOML.
pub fn with_device(text: &str, device: &str) -> Result<String, String> {
    if !matches!(device, "cpu" | "gpu") {
        return Err(format!("unknown device '{device}': expected cpu or gpu"));
    }
    let mut table: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let simulation = table.entry("simulation").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(simulation) = simulation.as_table_mut() else { return Err("simulation is not a table".into()) };
    simulation.insert("device".into(), toml::Value::String(device.into()));
    toml::to_string(&table).map_err(|e| e.to_string())
}

/// `text` (a TOML scene) with `solver.dfsph.pair_gradients` set to `mode` (`cached`, `compact` or `recomputed`),
/// for a command-line override that checkpoints keep. Fails on text that is not TOML.
pub fn with_pair_gradients(text: &str, mode: &str) -> Result<String, String> {
    if !matches!(mode, "cached" | "compact" | "recomputed") {
        return Err(format!("unknown pair_gradients '{mode}': expected cached, compact or recomputed"));
    }
    let mut table: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let solver = table.entry("solver").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(solver) = solver.as_table_mut() else { return Err("solver is not a table".into()) };
    let dfsph = solver.entry("dfsph").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(dfsph) = dfsph.as_table_mut() else { return Err("solver.dfsph is not a table".into()) };
    dfsph.insert("pair_gradients".into(), toml::Value::String(mode.into()));
    toml::to_string(&table).map_err(|e| e.to_string())
}

/// `text` (a TOML scene) with `solver.method` set to `method` (one of `SolverConfig::METHODS`), for a command-line
/// override that checkpoints keep. The grid solver's `[solver.flip]` table is dropped when `method` is an SPH
/// one; the SPH tables stay (a method ignores the others'). Fails on text that is not TOML.
pub fn with_solver_method(text: &str, method: &str) -> Result<String, String> {
    if !SolverConfig::METHODS.contains(&method) {
        return Err(format!("unknown solver '{method}': expected one of {}", SolverConfig::METHODS.join(", ")));
    }
    let mut table: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let solver = table.entry("solver").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(solver) = solver.as_table_mut() else { return Err("solver is not a table".into()) };
    solver.insert("method".into(), toml::Value::String(method.into()));
    if !matches!(method, "flip" | "apic") {
        solver.remove("flip");
    }
    toml::to_string(&table).map_err(|e| e.to_string())
}
