//! `meniscus.Scene`: a scene loaded from a file, a built-in or TOML text, edited from Python, written back.

use crate::errors::{config_error, os_error, scene_error, value_error};
use meniscus_io::{BUILTIN_SCENES, parse_scene, scene_to_native};
use meniscus_sph::{Aabb, Real, Solid, SolidMotion, SolidShape, Transform, Vec3};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Three numbers (m, m/s², …) as a `Vec3`.
pub type Triple = (Real, Real, Real);

/// `(x, y, z)` as a `Vec3`, rejecting non-finite values with `what` in the message.
pub fn vec3(v: Triple, what: &str) -> PyResult<Vec3> {
    let v = Vec3::new(v.0, v.1, v.2);
    if v.is_finite() { Ok(v) } else { Err(value_error(format!("{what} must be finite, got {v}"))) }
}

/// A `Vec3` as `(x, y, z)`.
pub fn triple(v: Vec3) -> Triple {
    (v.x, v.y, v.z)
}

/// A box from its corners, checked: finite and `min < max` on every axis.
fn aabb(min: Triple, max: Triple, what: &str) -> PyResult<Aabb> {
    let (lo, hi) = (vec3(min, what)?, vec3(max, what)?);
    if !lo.cmplt(hi).all() {
        return Err(value_error(format!("{what}: min {lo} must be below max {hi} on every axis")));
    }
    Ok(Aabb::new(lo, hi))
}

/// A positive finite number, or a `ValueError` naming `what`.
fn positive(v: Real, what: &str) -> PyResult<Real> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(value_error(format!("{what} must be positive, got {v}"))) }
}

/// A simulation setup: the world configuration (SI units), its end time and frame rate. Load it with
/// `Scene.load(path)`, `Scene.builtin(name)` or `Scene.from_toml(text)`, edit its attributes, then build a
/// `World` from it. Errors raise `SceneError` with the file, line and key of the offending value.
#[pyclass(module = "meniscus", name = "Scene")]
#[derive(Debug, Clone)]
pub struct Scene {
    /// The parsed scene.
    pub inner: meniscus_io::Scene,
    /// Where it came from (path, `builtin:<name>` or `<string>`), for messages.
    pub origin: String,
}

impl Scene {
    /// The scene as native TOML text and the mesh files it refers to.
    pub fn native(&self) -> meniscus_io::NativeScene {
        scene_to_native(&self.inner, &self.inner.name)
    }
}

#[pymethods]
impl Scene {
    /// Loads a scene file (`.toml`, or a SPlisHSPlasH `.json`) or a built-in scene by name.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let origin = path.to_string_lossy().into_owned();
        let inner = meniscus_io::load_scene(&origin).map_err(scene_error)?;
        // The import notes the CLI prints as `warning: <scene>: …`.
        for w in &inner.warnings {
            crate::world::warn(py, &format!("{origin}: {w}"))?;
        }
        Ok(Self { inner, origin })
    }

    /// A built-in scene (`meniscus.builtin_scenes()` lists them).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        let Some(b) = BUILTIN_SCENES.iter().find(|b| b.name == name) else {
            return Err(scene_error(meniscus_io::SceneError::UnknownScene {
                name: name.into(),
                available: BUILTIN_SCENES.iter().map(|s| s.name).collect::<Vec<_>>().join(", "),
            }));
        };
        let origin = format!("builtin:{}", b.name);
        let inner = parse_scene(b.toml, &origin, b.name, None).map_err(scene_error)?;
        Ok(Self { inner, origin })
    }

    /// A scene from TOML text (format 1); `name` names it in messages and outputs. Mesh files the text names
    /// are read from `base_dir`; without it only the built-in meshes (`scenes/*.obj`) are found.
    #[staticmethod]
    #[pyo3(signature = (text, name = "scene", base_dir = None))]
    fn from_toml(text: &str, name: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let origin = "<string>".to_string();
        let path = base_dir.map(|d| d.join(format!("{name}.toml")));
        let inner = parse_scene(text, &origin, name, path).map_err(scene_error)?;
        Ok(Self { inner, origin })
    }

    /// The scene as native TOML text (every value written, defaults included). Mesh solids refer to OBJ files
    /// that only `save` writes.
    fn to_toml(&self) -> String {
        self.native().toml
    }

    /// Writes the scene to `path` (TOML) and its meshes (OBJ) beside it.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
        let native = scene_to_native(&self.inner, &stem);
        std::fs::write(&path, native.toml).map_err(|e| os_error(format!("writing {}: {e}", path.display())))?;
        let dir = path.parent().map(PathBuf::from).unwrap_or_default();
        for (name, text) in native.meshes {
            let mesh = dir.join(&name);
            std::fs::write(&mesh, text).map_err(|e| os_error(format!("writing {}: {e}", mesh.display())))?;
        }
        Ok(())
    }

    /// Checks the configuration as `World` would, raising `SceneError` if it is refused.
    fn validate(&self) -> PyResult<()> {
        self.inner.world.validate().map_err(|e| config_error(&self.origin, e))
    }

    /// Short name (the built-in name or the file stem).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    #[setter]
    fn set_name(&mut self, name: String) {
        self.inner.name = name;
    }

    /// One-line description.
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }

    /// Import notes (SPlisHSPlasH scenes): what was mapped approximately or not at all.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    /// Particle radius r (m); the initial lattice spacing is 2r.
    #[getter]
    fn particle_radius(&self) -> Real {
        self.inner.world.particle_radius
    }

    #[setter]
    fn set_particle_radius(&mut self, r: Real) -> PyResult<()> {
        self.inner.world.particle_radius = positive(r, "particle_radius")?;
        Ok(())
    }

    /// Simulated time to run (s), the default `until` of `World.run`.
    #[getter]
    fn end_time(&self) -> Real {
        self.inner.end_time
    }

    #[setter]
    fn set_end_time(&mut self, t: Real) -> PyResult<()> {
        self.inner.end_time = positive(t, "end_time")?;
        Ok(())
    }

    /// Output frames per simulated second (1/s).
    #[getter]
    fn fps(&self) -> Real {
        self.inner.fps
    }

    #[setter]
    fn set_fps(&mut self, fps: Real) -> PyResult<()> {
        self.inner.fps = positive(fps, "fps")?;
        Ok(())
    }

    /// Gravitational acceleration (m/s²).
    #[getter]
    fn gravity(&self) -> Triple {
        triple(self.inner.world.gravity)
    }

    #[setter]
    fn set_gravity(&mut self, g: Triple) -> PyResult<()> {
        self.inner.world.gravity = vec3(g, "gravity")?;
        Ok(())
    }

    /// The container box `(min, max)` (m); its faces are walls.
    #[getter]
    fn container(&self) -> (Triple, Triple) {
        let c = &self.inner.world.container;
        (triple(c.min), triple(c.max))
    }

    #[setter]
    fn set_container(&mut self, b: (Triple, Triple)) -> PyResult<()> {
        self.inner.world.container = aabb(b.0, b.1, "container")?;
        Ok(())
    }

    /// Rest density ρ₀ of the fluid (kg/m³).
    #[getter]
    fn rest_density(&self) -> Real {
        self.inner.world.fluid.rest_density
    }

    #[setter]
    fn set_rest_density(&mut self, rho: Real) -> PyResult<()> {
        self.inner.world.fluid.rest_density = positive(rho, "rest_density")?;
        Ok(())
    }

    /// Kinematic viscosity ν of the fluid (m²/s; water 1e-6).
    #[getter]
    fn viscosity(&self) -> Real {
        self.inner.world.fluid.viscosity
    }

    #[setter]
    fn set_viscosity(&mut self, nu: Real) -> PyResult<()> {
        if !(nu.is_finite() && nu >= 0.0) {
            return Err(value_error(format!("viscosity must be zero or positive, got {nu}")));
        }
        self.inner.world.fluid.viscosity = nu;
        Ok(())
    }

    /// Largest number of fluid particles accepted.
    #[getter]
    fn max_particles(&self) -> usize {
        self.inner.world.max_particles
    }

    #[setter]
    fn set_max_particles(&mut self, n: usize) {
        self.inner.world.max_particles = n;
    }

    /// The solver: `"dfsph"`, `"muller2003"`, `"flip"` or `"apic"`.
    #[getter]
    fn solver(&self) -> &'static str {
        self.inner.world.solver.method()
    }

    /// Whether a `World` of this scene simulates spray, foam and bubbles from its first step (`[diffuse] enabled`;
    /// the scene's other `[diffuse]` parameters apply; `World.set_diffuse` switches them later).
    #[getter]
    fn diffuse(&self) -> bool {
        self.inner.diffuse.0
    }

    #[setter]
    fn set_diffuse(&mut self, enabled: bool) {
        self.inner.diffuse.0 = enabled;
    }

    /// Where the solver runs: `"cpu"` or `"gpu"` (DFSPH on the GPU through wgpu compute; `simulation.device`).
    #[getter]
    fn device(&self) -> &'static str {
        self.inner.world.device.name()
    }

    #[setter]
    fn set_device(&mut self, device: &str) -> PyResult<()> {
        self.inner.world.device = match device {
            "cpu" => meniscus_sph::ComputeDevice::Cpu,
            "gpu" => meniscus_sph::ComputeDevice::Gpu,
            _ => return Err(value_error(format!("device must be \"cpu\" or \"gpu\", got {device:?}"))),
        };
        Ok(())
    }

    /// What DFSPH keeps of its fluid pairs during a step: `"cached"`, `"compact"` or `"recomputed"` (the same
    /// results to the bit; less memory, more time; `solver.dfsph.pair_gradients`). Only DFSPH scenes have it.
    #[getter]
    fn pair_gradients(&self) -> PyResult<&'static str> {
        match &self.inner.world.solver {
            meniscus_sph::SolverConfig::Dfsph(p) => Ok(match p.pair_gradients {
                meniscus_sph::PairGradients::Cached => "cached",
                meniscus_sph::PairGradients::Compact => "compact",
                meniscus_sph::PairGradients::Recomputed => "recomputed",
            }),
            other => Err(value_error(format!(
                "pair_gradients is a DFSPH setting; this scene's solver is {:?}",
                other.method()
            ))),
        }
    }

    #[setter]
    fn set_pair_gradients(&mut self, mode: &str) -> PyResult<()> {
        let meniscus_sph::SolverConfig::Dfsph(p) = &mut self.inner.world.solver else {
            let solver = self.inner.world.solver.method();
            return Err(value_error(format!("pair_gradients is a DFSPH setting; this scene's solver is {solver:?}")));
        };
        p.pair_gradients = match mode {
            "cached" => meniscus_sph::PairGradients::Cached,
            "compact" => meniscus_sph::PairGradients::Compact,
            "recomputed" => meniscus_sph::PairGradients::Recomputed,
            _ => {
                return Err(value_error(format!(
                    "pair_gradients must be \"cached\", \"compact\" or \"recomputed\", got {mode:?}"
                )));
            }
        };
        Ok(())
    }

    /// The boxes initially filled with fluid at rest, `[(min, max), …]` (m).
    #[getter]
    fn fluid_blocks(&self) -> Vec<(Triple, Triple)> {
        self.inner.world.fluid_blocks.iter().map(|b| (triple(b.min), triple(b.max))).collect()
    }

    /// Adds a box `min`–`max` (m) filled with fluid at rest on the lattice of spacing 2r.
    fn add_fluid_block(&mut self, min: Triple, max: Triple) -> PyResult<()> {
        let block = aabb(min, max, "fluid block")?;
        self.inner.world.fluid_blocks.push(block);
        Ok(())
    }

    /// Removes every fluid block (and the fluid meshes and listed particles), e.g. to build a new setup.
    fn clear_fluid(&mut self) {
        let w = &mut self.inner.world;
        w.fluid_blocks.clear();
        w.fluid_meshes.clear();
        w.fluid_particles.clear();
    }

    /// The solids, as `[{"shape": "box" | "sphere" | "cylinder" | "mesh", "center": (x, y, z), "motion":
    /// "static" | "kinematic" | "dynamic"}, …]` (m).
    #[getter]
    fn solids(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        self.inner.world.solids.iter().map(|s| solid_summary(py, s)).collect()
    }

    /// Adds a box solid centred at `center` (m) with half edge lengths `half_extents` (m), rotated by
    /// `angle_deg` (degrees) about `axis`. `density` (kg/m³) makes it a floating rigid body (DFSPH only);
    /// `no_slip` damps the fluid's tangential velocity at it.
    #[pyo3(signature = (center, half_extents, *, axis = (0.0, 1.0, 0.0), angle_deg = 0.0, density = None, no_slip = true))]
    fn add_box_solid(
        &mut self,
        center: Triple,
        half_extents: Triple,
        axis: Triple,
        angle_deg: Real,
        density: Option<Real>,
        no_slip: bool,
    ) -> PyResult<()> {
        let h = vec3(half_extents, "half_extents")?;
        if !h.cmpgt(Vec3::ZERO).all() {
            return Err(value_error(format!("half_extents must be positive, got {h}")));
        }
        self.push_solid(SolidShape::Box { half_extents: h }, center, axis, angle_deg, density, no_slip)
    }

    /// Adds a sphere solid of `radius` (m) centred at `center` (m); see `add_box_solid` for the options.
    #[pyo3(signature = (center, radius, *, density = None, no_slip = true))]
    fn add_sphere_solid(&mut self, center: Triple, radius: Real, density: Option<Real>, no_slip: bool) -> PyResult<()> {
        let shape = SolidShape::Sphere { radius: positive(radius, "radius")? };
        self.push_solid(shape, center, (0.0, 1.0, 0.0), 0.0, density, no_slip)
    }

    /// Adds a cylinder solid along y of `radius` and `height` (m) centred at `center` (m), rotated by
    /// `angle_deg` about `axis`; see `add_box_solid` for the options.
    #[pyo3(signature = (center, radius, height, *, axis = (0.0, 1.0, 0.0), angle_deg = 0.0, density = None, no_slip = true))]
    #[allow(clippy::too_many_arguments)]
    fn add_cylinder_solid(
        &mut self,
        center: Triple,
        radius: Real,
        height: Real,
        axis: Triple,
        angle_deg: Real,
        density: Option<Real>,
        no_slip: bool,
    ) -> PyResult<()> {
        let shape = SolidShape::Cylinder { radius: positive(radius, "radius")?, height: positive(height, "height")? };
        self.push_solid(shape, center, axis, angle_deg, density, no_slip)
    }

    /// Adds a closed OBJ mesh as a solid, scaled by `scale` then placed at `translation` (m).
    #[pyo3(signature = (path, *, translation = (0.0, 0.0, 0.0), scale = (1.0, 1.0, 1.0), density = None, no_slip = true))]
    fn add_mesh_solid(
        &mut self,
        path: PathBuf,
        translation: Triple,
        scale: Triple,
        density: Option<Real>,
        no_slip: bool,
    ) -> PyResult<()> {
        let mesh = meniscus_io::obj::load_obj(&path).map_err(|e| os_error(format!("{}: {e}", path.display())))?;
        let scale = vec3(scale, "scale")?;
        self.push_solid(SolidShape::Mesh(mesh), translation, (0.0, 1.0, 0.0), 0.0, density, no_slip)?;
        if let Some(s) = self.inner.world.solids.last_mut() {
            s.transform.scale = scale;
        }
        Ok(())
    }

    /// Removes every solid.
    fn clear_solids(&mut self) {
        self.inner.world.solids.clear();
    }

    fn __repr__(&self) -> String {
        let w = &self.inner.world;
        format!(
            "Scene({:?}, solver={}, particle_radius={}, fluid_blocks={}, solids={}, end_time={})",
            self.inner.name,
            self.solver(),
            w.particle_radius,
            w.fluid_blocks.len(),
            w.solids.len(),
            self.inner.end_time
        )
    }
}

impl Scene {
    fn push_solid(
        &mut self,
        shape: SolidShape,
        center: Triple,
        axis: Triple,
        angle_deg: Real,
        density: Option<Real>,
        no_slip: bool,
    ) -> PyResult<()> {
        let motion = match density {
            None => SolidMotion::Static,
            Some(d) => SolidMotion::Dynamic { density: positive(d, "density")? },
        };
        let transform = Transform {
            translation: vec3(center, "center")?,
            rotation_axis: vec3(axis, "axis")?,
            rotation_angle_deg: angle_deg,
            ..Transform::default()
        };
        self.inner.world.solids.push(Solid { shape, transform, motion, no_slip, inside: false });
        Ok(())
    }
}

/// A solid as a small dict for `Scene.solids`.
fn solid_summary(py: Python<'_>, s: &Solid) -> PyResult<Py<PyAny>> {
    let d = pyo3::types::PyDict::new(py);
    let shape = match s.shape {
        SolidShape::Mesh(_) => "mesh",
        SolidShape::Box { .. } => "box",
        SolidShape::Sphere { .. } => "sphere",
        SolidShape::Cylinder { .. } => "cylinder",
    };
    let motion = match s.motion {
        SolidMotion::Static => "static",
        SolidMotion::Kinematic(_) => "kinematic",
        SolidMotion::Dynamic { .. } => "dynamic",
    };
    d.set_item("shape", shape)?;
    d.set_item("center", triple(s.transform.translation))?;
    d.set_item("motion", motion)?;
    d.set_item("no_slip", s.no_slip)?;
    Ok(d.into_any().unbind())
}

/// The names of the built-in scenes.
#[pyfunction]
pub fn builtin_scenes() -> Vec<&'static str> {
    BUILTIN_SCENES.iter().map(|s| s.name).collect()
}
