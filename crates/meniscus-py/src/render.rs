//! `meniscus.render` and `meniscus.Renderer`: headless frames of a world or of particle positions as numpy
//! RGBA images (wgpu; Mesa's lavapipe software Vulkan where there is no GPU).

use crate::arrays::vec3s_from;
use crate::errors::value_error;
use crate::scene::{Triple, vec3};
use crate::world::World;
use meniscus_render::{
    Camera, ColorField, ColorMap, HeadlessRenderer, OrbitCamera, RenderMode, RenderSettings, SceneView,
    SurfaceMeshView, camera_spec,
};
use meniscus_sph::DiffuseParticles;
use meniscus_sph::{Aabb, Frame, Real, Vec3};
use numpy::{PyArray3, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::Mutex;

/// An offscreen renderer of a fixed size; keep one to render many frames (creating the GPU device costs
/// most of a first frame).
#[pyclass(module = "meniscus", name = "Renderer")]
#[derive(Debug)]
pub struct Renderer {
    // Never locked (methods take `&mut self`); makes the class shareable as pyo3 requires.
    inner: Mutex<HeadlessRenderer>,
}

/// How to draw: the `render` keywords parsed.
struct Style {
    settings: RenderSettings,
}

fn style(mode: &str, color_by: &str, colormap: &str) -> PyResult<Style> {
    let mode: RenderMode = mode.parse().map_err(value_error)?;
    let color_field = match color_by {
        "speed" => ColorField::Speed,
        "density" => ColorField::Density,
        "pressure" => ColorField::Pressure,
        other => return Err(value_error(format!("color_by '{other}': expected speed, density or pressure"))),
    };
    let color_map = ColorMap::ALL
        .into_iter()
        .find(|m| m.name() == colormap)
        .ok_or_else(|| value_error(format!("colormap '{colormap}': expected viridis, turbo or ice")))?;
    Ok(Style { settings: RenderSettings { mode, color_field, color_map, ..Default::default() } })
}

/// `camera`: a preset name, `"ex,ey,ez,tx,ty,tz"`, or `((ex, ey, ez), (tx, ty, tz))` (eye, target; m).
fn camera_of(camera: &Bound<'_, PyAny>, bounds: &Aabb) -> PyResult<Camera> {
    if let Ok(spec) = camera.extract::<String>() {
        return camera_spec::parse_camera(&spec, bounds).map_err(value_error);
    }
    let (eye, target): (Triple, Triple) = camera.extract().map_err(|_| {
        value_error("camera must be a preset (iso, front, side, top), 'ex,ey,ez,tx,ty,tz' or (eye, target)")
    })?;
    let framing = OrbitCamera::framing(bounds.center(), bounds.size());
    camera_spec::look_at(vec3(eye, "camera eye")?, vec3(target, "camera target")?, &framing)
        .ok_or_else(|| value_error("camera: eye and target must differ"))
}

/// What to draw: a frame, its solid meshes (and which are seen from inside), the box to frame and the spray,
/// foam and bubbles.
type Drawable = (Frame, (Vec<meniscus_sph::TriangleMesh>, Vec<bool>), Aabb, Option<DiffuseParticles>);

/// The frame (and solid meshes, diffuse particles) to draw: a world's current state, or points of radius
/// `radius`.
fn frame_of(source: &Bound<'_, PyAny>, radius: Option<Real>) -> PyResult<Drawable> {
    if let Ok(world) = source.cast::<World>() {
        let mut world = world.borrow_mut();
        let w = world.inner();
        let frame = w.frame();
        let inside = w.config().solids.iter().map(|s| s.inside).collect();
        return Ok((frame, (w.initial_solid_meshes(), inside), w.config().container, w.diffuse().cloned()));
    }
    let radius = radius.ok_or_else(|| value_error("rendering points needs radius= (the particle radius, m)"))?;
    if !(radius.is_finite() && radius > 0.0) {
        return Err(value_error(format!("radius must be positive, got {radius}")));
    }
    let positions = vec3s_from(source, "points")?;
    if positions.is_empty() {
        return Err(value_error("no points to render"));
    }
    let (lo, hi) = positions.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    let bounds = Aabb::new(lo - Vec3::splat(radius), hi + Vec3::splat(radius));
    let n = positions.len();
    let frame = Frame {
        particle_radius: radius,
        rest_density: 1000.0,
        velocities: vec![Vec3::ZERO; n],
        densities: vec![1000.0; n],
        pressures: vec![0.0; n],
        positions,
        ..Frame::default()
    };
    Ok((frame, (Vec::new(), Vec::new()), bounds, None))
}

impl Renderer {
    fn draw<'py>(
        &mut self,
        py: Python<'py>,
        source: &Bound<'py, PyAny>,
        style: &Style,
        camera: &Bound<'py, PyAny>,
        radius: Option<Real>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (frame, (solids, inside), bounds, diffuse) = frame_of(source, radius)?;
        let camera = camera_of(camera, &bounds)?;
        let renderer = self.inner.get_mut().unwrap_or_else(|e| e.into_inner());
        let settings = &style.settings;
        let image = py.detach(|| {
            let (width, height) = renderer.size();
            let matrices = camera.matrices(width as f32 / height as f32);
            let mesh = if settings.mode.draws_surface() && !frame.is_empty() {
                let (params, smoothing) = crate::mesh::frame_params(frame.particle_radius);
                // Inside the frame's container, as the CLI's `render` meshes it.
                let container = frame.container.map(|c| meniscus_surface::ContainerBox { min: c.min, max: c.max });
                let params = meniscus_surface::SurfaceParams { container, ..params };
                meniscus_surface::reconstruct_surface(&frame.positions, &params).ok().map(|(mut m, _)| {
                    let support = params.kernel_radius * params.particle_radius;
                    smoothing.apply_in(&mut m, &frame.positions, support, container.as_ref());
                    let indices: Vec<u32> = m.triangles.iter().flatten().copied().collect();
                    (m.vertices, m.normals, indices)
                })
            } else {
                None
            };
            let surface = mesh.as_ref().map(|(p, n, i)| SurfaceMeshView { positions: p, normals: n, indices: i });
            renderer.set_solids(&solids);
            renderer.set_solids_inside(&inside);
            renderer.render(&SceneView {
                frame: &frame,
                surface,
                camera: matrices,
                settings,
                diffuse: diffuse.as_ref(),
            })
        });
        let image = image.map_err(|e| PyRuntimeError::new_err(format!("rendering failed: {e}")))?;
        let (w, h) = (image.width as usize, image.height as usize);
        numpy::PyArray1::from_vec(py, image.pixels).reshape([h, w, 4])
    }
}

#[pymethods]
impl Renderer {
    /// An offscreen renderer of `width` × `height` pixels.
    #[new]
    #[pyo3(signature = (width = 1280, height = 720))]
    fn new(py: Python<'_>, width: u32, height: u32) -> PyResult<Self> {
        let inner =
            py.detach(|| HeadlessRenderer::new(width, height)).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(Self { inner: Mutex::new(inner) })
    }

    /// The GPU adapter in use (e.g. `llvmpipe` for Mesa's software Vulkan).
    #[getter]
    fn adapter(&mut self) -> String {
        self.inner.get_mut().unwrap_or_else(|e| e.into_inner()).gpu.adapter_description()
    }

    /// Renders `source` (a `World`, or points N × 3 with `radius`); see `meniscus.render`.
    #[pyo3(signature = (source, *, mode = "surface", camera = None, color_by = "speed", colormap = "viridis", radius = None))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        source: &Bound<'py, PyAny>,
        mode: &str,
        camera: Option<&Bound<'py, PyAny>>,
        color_by: &str,
        colormap: &str,
        radius: Option<Real>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let style = style(mode, color_by, colormap)?;
        let iso = pyo3::types::PyString::new(py, "iso").into_any();
        self.draw(py, source, &style, camera.unwrap_or(&iso), radius)
    }
}

/// Renders a `World` (its particles, surface and solids) or particle positions (N × 3, m; `radius` = particle
/// radius, m) into an `height × width × 4` uint8 RGBA array. `mode`: `"particles"`, `"surface"` (the liquid
/// surface reconstructed as the CLI does) or `"both"`; `camera`: a preset (`iso`, `front`, `side`, `top`),
/// `"ex,ey,ez,tx,ty,tz"` or `((ex, ey, ez), (tx, ty, tz))` (eye and target, m); `color_by`: speed, density or
/// pressure; `colormap`: viridis, turbo or ice. Creates a renderer per call: use `Renderer` for many frames.
#[pyfunction]
#[pyo3(signature = (source, width = 1280, height = 720, *, mode = "surface", camera = None, color_by = "speed", colormap = "viridis", radius = None))]
#[allow(clippy::too_many_arguments)]
pub fn render<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    width: u32,
    height: u32,
    mode: &str,
    camera: Option<&Bound<'py, PyAny>>,
    color_by: &str,
    colormap: &str,
    radius: Option<Real>,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let mut renderer = Renderer::new(py, width, height)?;
    renderer.render(py, source, mode, camera, color_by, colormap, radius)
}
