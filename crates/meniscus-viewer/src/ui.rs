//! The egui side panel: scene picker, simulation controls, solver parameters, rendering options, stats.

use crate::sim::SimUpdate;
use meniscus_render::{ColorField, ColorMap, ColorRange, RenderMode, RenderSettings, RenderStats};

/// What the user asked for this frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum UiAction {
    /// Open a built-in scene or a scene file.
    Load(String),
    /// Rebuild the current scene from its start.
    ResetScene,
    /// Toggle play / pause.
    PlayPause,
    /// One step.
    Step,
    /// New kinematic viscosity (m²/s), applied live.
    Viscosity(f32),
    /// Restart the scene with this solver method (`None`: the scene's own).
    Solver(Option<&'static str>),
    /// Move the running simulation to this device.
    Device(meniscus_sph::ComputeDevice),
    /// Switch spray, foam and bubbles on or off.
    Diffuse(bool),
    /// New simulation speed (× real time).
    Speed(f32),
    /// Save a screenshot.
    Screenshot,
    /// Start or stop recording.
    ToggleRecording,
    /// Reset the camera.
    ResetCamera,
}

/// Everything the panel shows or edits.
#[derive(Debug)]
pub(crate) struct PanelState {
    pub(crate) builtins: Vec<(String, String)>,
    pub(crate) scene: String,
    pub(crate) path_input: String,
    pub(crate) playing: bool,
    pub(crate) speed: f32,
    pub(crate) viscosity: f32,
    /// The solver method chosen in the panel (`None`: the scene's own).
    pub(crate) solver: Option<&'static str>,
    /// Where the solver runs (the scene's `simulation.device` until changed here).
    pub(crate) device: meniscus_sph::ComputeDevice,
    /// Spray, foam and bubbles simulated and drawn (the scene's `[diffuse] enabled` until changed here).
    pub(crate) diffuse: bool,
    pub(crate) settings: RenderSettings,
    pub(crate) fixed_range: (f32, f32),
    pub(crate) auto_range: bool,
    pub(crate) has_surface: bool,
    pub(crate) recording: bool,
    pub(crate) fps: f32,
    pub(crate) render_stats: RenderStats,
    pub(crate) color_range: (f32, f32),
    pub(crate) adapter: String,
    pub(crate) messages: Vec<String>,
}

/// Draws the panel and returns the actions taken.
pub(crate) fn panel(ui: &mut egui::Ui, s: &mut PanelState, latest: Option<&SimUpdate>) -> Vec<UiAction> {
    let mut actions = Vec::new();
    egui::Panel::left("meniscus-panel").resizable(true).default_size(270.0).show(ui, |ui| {
        egui::ScrollArea::vertical().show(ui, |ui| {
            ui.heading("Meniscus");
            scene_section(ui, s, &mut actions);
            ui.separator();
            simulation_section(ui, s, &mut actions);
            ui.separator();
            render_section(ui, s);
            ui.separator();
            capture_section(ui, s, &mut actions);
            ui.separator();
            stats_section(ui, s, latest);
            for m in s.messages.iter().rev().take(4) {
                ui.small(m);
            }
        });
    });
    actions
}

fn scene_section(ui: &mut egui::Ui, s: &mut PanelState, actions: &mut Vec<UiAction>) {
    ui.label(egui::RichText::new("Scene").strong());
    let current = s.scene.clone();
    egui::ComboBox::from_label("built-in").selected_text(current.as_str()).show_ui(ui, |ui| {
        for (name, description) in &s.builtins {
            if ui.selectable_label(*name == current, name.as_str()).on_hover_text(description.as_str()).clicked() {
                actions.push(UiAction::Load(name.clone()));
            }
        }
    });
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut s.path_input).hint_text("scene.toml").desired_width(160.0));
        if ui.button("Open").clicked() && !s.path_input.trim().is_empty() {
            actions.push(UiAction::Load(s.path_input.trim().to_string()));
        }
    });
}

fn simulation_section(ui: &mut egui::Ui, s: &mut PanelState, actions: &mut Vec<UiAction>) {
    ui.label(egui::RichText::new("Simulation").strong());
    ui.horizontal(|ui| {
        if ui.button(if s.playing { "Pause (Space)" } else { "Play (Space)" }).clicked() {
            actions.push(UiAction::PlayPause);
        }
        if ui.button("Step (N)").clicked() {
            actions.push(UiAction::Step);
        }
        if ui.button("Reset").clicked() {
            actions.push(UiAction::ResetScene);
        }
    });
    if ui.add(egui::Slider::new(&mut s.speed, 0.05..=4.0).logarithmic(true).text("speed (× real time)")).changed() {
        actions.push(UiAction::Speed(s.speed));
    }
    let shown = s.solver.unwrap_or("as in the scene");
    egui::ComboBox::from_label("solver").selected_text(shown).show_ui(ui, |ui| {
        if ui.selectable_label(s.solver.is_none(), "as in the scene").clicked() {
            actions.push(UiAction::Solver(None));
        }
        for method in meniscus_sph::SolverConfig::METHODS {
            if ui.selectable_label(s.solver == Some(method), method).clicked() {
                actions.push(UiAction::Solver(Some(method)));
            }
        }
    });
    egui::ComboBox::from_label("device").selected_text(s.device.name()).show_ui(ui, |ui| {
        for device in [meniscus_sph::ComputeDevice::Cpu, meniscus_sph::ComputeDevice::Gpu] {
            if ui.selectable_label(s.device == device, device.name()).clicked() && s.device != device {
                actions.push(UiAction::Device(device));
            }
        }
    });
    if ui.checkbox(&mut s.diffuse, "spray, foam and bubbles").changed() {
        actions.push(UiAction::Diffuse(s.diffuse));
    }
    let visc = ui.add(egui::Slider::new(&mut s.viscosity, 1e-6..=1e-2).logarithmic(true).text("viscosity ν (m²/s)"));
    if visc.changed() {
        actions.push(UiAction::Viscosity(s.viscosity));
    }
}

fn render_section(ui: &mut egui::Ui, s: &mut PanelState) {
    ui.label(egui::RichText::new("Rendering").strong());
    ui.horizontal(|ui| {
        for mode in RenderMode::ALL {
            ui.selectable_value(&mut s.settings.mode, mode, mode.name());
        }
    });
    if s.settings.mode.draws_surface() && !s.has_surface {
        ui.small("no surface reconstruction available: showing particles");
    }
    egui::ComboBox::from_label("colour by").selected_text(s.settings.color_field.label()).show_ui(ui, |ui| {
        for f in ColorField::ALL {
            ui.selectable_value(&mut s.settings.color_field, f, f.label());
        }
    });
    egui::ComboBox::from_label("colour map").selected_text(s.settings.color_map.name()).show_ui(ui, |ui| {
        for m in ColorMap::ALL {
            ui.selectable_value(&mut s.settings.color_map, m, m.name());
        }
    });
    ui.checkbox(&mut s.auto_range, "automatic range");
    if !s.auto_range {
        ui.horizontal(|ui| {
            ui.add(egui::DragValue::new(&mut s.fixed_range.0).speed(0.01).prefix("min "));
            ui.add(egui::DragValue::new(&mut s.fixed_range.1).speed(0.01).prefix("max "));
        });
    }
    s.settings.color_range =
        if s.auto_range { ColorRange::Auto } else { ColorRange::Fixed { min: s.fixed_range.0, max: s.fixed_range.1 } };
    ui.add(egui::Slider::new(&mut s.settings.particle_scale, 0.3..=2.0).text("sphere size"));
    ui.checkbox(&mut s.settings.show_container, "container");
    ui.checkbox(&mut s.settings.show_solids, "solids");
    ui.checkbox(&mut s.settings.show_legend, "colour bar");
    if s.settings.show_legend && s.settings.mode.draws_particles() {
        ui.small(format!("bar: {:.4} … {:.4} {}", s.color_range.0, s.color_range.1, s.settings.color_field.label()));
    }
}

fn capture_section(ui: &mut egui::Ui, s: &mut PanelState, actions: &mut Vec<UiAction>) {
    ui.horizontal(|ui| {
        if ui.button("Screenshot (F12)").clicked() {
            actions.push(UiAction::Screenshot);
        }
        if ui.button(if s.recording { "Stop recording (V)" } else { "Record (V)" }).clicked() {
            actions.push(UiAction::ToggleRecording);
        }
    });
    if ui.button("Reset camera (R)").clicked() {
        actions.push(UiAction::ResetCamera);
    }
}

fn stats_section(ui: &mut egui::Ui, s: &PanelState, latest: Option<&SimUpdate>) {
    ui.label(egui::RichText::new("Stats").strong());
    let r = &s.render_stats;
    egui::Grid::new("stats").num_columns(2).show(ui, |ui| {
        let mut row = |k: &str, v: String| {
            ui.label(k);
            ui.monospace(v);
            ui.end_row();
        };
        row("FPS", format!("{:.1}", s.fps));
        if let Some(u) = latest {
            row("steps/s", format!("{:.0}", u.steps_per_second));
            row("solver on", u.device.clone());
            row("particles", format!("{}", u.particles));
            if !u.solid_meshes.is_empty() {
                row("solids", format!("{} ({} moving)", u.solid_meshes.len(), u.frame.solids.len()));
            }
            row("time", format!("{:.4} s", u.frame.time));
            row("step", format!("{}", u.frame.step));
            row("dt", format!("{:.2e} s", u.stats.dt));
            row("max speed", format!("{:.3} m/s", u.stats.max_speed));
            row("density err", format!("{:.2} % avg", 100.0 * u.stats.avg_density_error));
            row("", format!("{:.2} % max", 100.0 * u.stats.max_density_error));
            row("outside", format!("{}", u.stats.particles_outside));
            row("wall guard", format!("{} this step", u.stats.wall_guard_hits));
        }
        row("draw calls", format!("{}", r.draw_calls));
        row("uploads", format!("{} ({:.1} MB)", r.buffer_uploads, r.bytes_uploaded as f64 / 1e6));
    });
    ui.small(s.adapter.as_str());
    if let Some(e) = latest.and_then(|u| u.error.as_deref()) {
        ui.colored_label(egui::Color32::from_rgb(230, 90, 70), e);
    }
}

/// Labels the colour bar drawn by the renderer (`legend_rect`, in physical pixels): minimum, maximum and
/// the field name above it.
pub(crate) fn legend_labels(ui: &egui::Ui, s: &PanelState, size_px: (u32, u32), pixels_per_point: f32) {
    if !(s.settings.show_legend && s.settings.mode.draws_particles()) {
        return;
    }
    let [x0, y0, x1, _] = meniscus_render::globals::legend_rect(size_px.0, size_px.1);
    let p = |x: f32, y: f32| egui::pos2(x / pixels_per_point, y / pixels_per_point);
    let painter =
        ui.ctx().layer_painter(egui::LayerId::new(egui::Order::Foreground, egui::Id::unique("meniscus-legend")));
    let font = egui::FontId::proportional(13.0);
    let color = egui::Color32::from_gray(15);
    let y = y0 - 3.0;
    painter.text(p(x0, y), egui::Align2::LEFT_BOTTOM, format!("{:.3}", s.color_range.0), font.clone(), color);
    painter.text(p(x1, y), egui::Align2::RIGHT_BOTTOM, format!("{:.3}", s.color_range.1), font.clone(), color);
    let mid = 0.5 * (x0 + x1);
    painter.text(p(mid, y), egui::Align2::CENTER_BOTTOM, s.settings.color_field.label(), font, color);
}
