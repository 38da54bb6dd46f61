//! wgpu renderer for Meniscus: particles as instanced sphere impostors colour-mapped by a field, liquid
//! surfaces as a water material (Fresnel-mixed reflection of an analytic HDR sky and screen-space refraction
//! of the opaque scene behind, Beer–Lambert absorption through an estimated thickness), solids (obstacles,
//! moving solids, rigid bodies) as opaque matte meshes at their current pose, a tiled floor and glass walls
//! around the container, sun shadows (shadow map, PCF), ACES tone mapping, the container as a wireframe, and
//! a colour-bar legend. Cameras frame the scene's box automatically ([`OrbitCamera::framing_for`]).
//!
//! The renderer draws into any texture view ([`Renderer::render`]); [`HeadlessRenderer`] owns an offscreen
//! target and reads pixels back as RGBA8. No window code and no file IO live here.
//!
//! Cost per frame, whatever the particle count: a fixed handful of draw calls plus one per solid (see
//! [`RenderStats`]) and one upload of 16 bytes per particle, into buffers that only grow (none for particles already on the
//! device, [`Renderer::set_device_particles`]); solid meshes are
//! uploaded once ([`Renderer::set_solids`]), their transforms (112 bytes per solid) only when a pose changes.

mod buffers;
pub mod camera;
pub mod camera_spec;
pub mod colormap;
pub mod compare;
mod diffuse;
pub mod globals;
mod gpu;
pub mod headless;
mod legend;
mod lines;
mod particles;
mod pipeline;
mod renderer;
pub mod settings;
pub mod shadow;
pub mod sky;
mod solid_mesh;
mod solids;
pub mod stage;
mod surface;
mod targets;

pub use camera::{Camera, CameraMatrices, FlyCamera, Movement, OrbitCamera};
pub use camera_spec::{parse_camera, parse_camera_for, turntable};
pub mod framing;
pub use colormap::{ColorField, ColorMap, ColorRange};
pub use gpu::{GpuContext, RenderError};
pub use headless::{HEADLESS_FORMAT, HeadlessRenderer, RgbaImage};
pub use lines::probe_markers;
pub use particles::DeviceParticles;
pub use renderer::{RenderStats, Renderer, SceneView};
pub use settings::{DEFAULT_SOLID_COLOR, RenderMode, RenderSettings, WaterMaterial};
pub use surface::SurfaceMeshView;
