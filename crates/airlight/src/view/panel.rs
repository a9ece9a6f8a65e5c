//! The viewer's side panel (egui): the scene's knobs, the method and preset, the lights, the
//! medium and the camera, each edit handed to the state (`state.rs`). A method of
//! [`App`](super::App).
//!
//! Uses: `view`; used by: `view`.

use super::*;

impl App {
    /// The panel.
    pub(super) fn panel(&mut self, root: &mut egui::Ui) {
        if self.args.no_panel {
            return;
        }
        let adapter = self.adapter.clone();
        let mut save = false;
        let mut reference = false;
        egui::Panel::left("controls").exact_size(PANEL - 12.0).resizable(false).show(root, |ui| {
            ui.heading("airlight");
            ui.label(adapter);
            // The viewer sleeps while nothing changes: a rate over the frames of the last five
            // seconds while it draws, "idle" once it has stopped.
            let pace = {
                let now = Instant::now();
                let recent: Vec<&Instant> =
                    self.frame_times.iter().filter(|t| now.duration_since(**t) < Duration::from_secs(5)).collect();
                match (recent.first(), recent.last()) {
                    (Some(a), Some(b)) if recent.len() >= 2 && now.duration_since(**b) < Duration::from_secs(1) => {
                        format!(
                            "{:.1} frames/s",
                            (recent.len() - 1) as f64 / b.duration_since(**a).as_secs_f64().max(1e-6)
                        )
                    }
                    _ => "idle (draws when something changes)".to_string(),
                }
            };
            ui.label(match self.gpu_ms {
                Some(ms) => format!("GPU {ms:.1} ms per frame; {pace}"),
                None => format!("{pace} (no GPU timestamps)"),
            });
            if let Some(q) = self.shown {
                ui.label(match (self.next_refinement(), self.refine_target()) {
                    (Some(_), Some(t)) => format!("on screen: {q} (refines to {t} while still)"),
                    _ => format!("on screen: {q}"),
                });
            }
            ui.separator();
            let c = &mut self.controls;
            // Only the methods that draw this scene (a sky without lights: the paper's).
            let sky_only = self.sky_only;
            egui::ComboBox::from_label("method").selected_text(c.method.name()).show_ui(ui, |ui| {
                for m in Method::GPU.into_iter().filter(|m| !sky_only || m.draws_skies()) {
                    ui.selectable_value(&mut c.method, m, m.name());
                }
            });
            if c.method == Method::Dobashi2002 {
                egui::ComboBox::from_label("quality").selected_text(c.quality.name()).show_ui(ui, |ui| {
                    for q in airlight_gpu::beams::quality::Quality::ALL {
                        ui.selectable_value(&mut c.quality, q, q.name());
                    }
                });
            }
            // The planes and the sub-plane rule belong to the paper's path.
            let sub_planes =
                c.method != Method::Dobashi2002 || c.quality == airlight_gpu::beams::quality::Quality::Exact;
            if sub_planes {
                ui.add(egui::Slider::new(&mut c.planes, 1..=256).text("planes"));
                ui.add(egui::Slider::new(&mut c.epsilon, 0.0001..=0.05).logarithmic(true).text("ε"));
                ui.checkbox(&mut c.per_slab, "per-slab sub-plane rule");
            }
            if c.method == Method::Raymarch {
                ui.add(egui::Slider::new(&mut c.steps, 4..=1024).logarithmic(true).text("steps"));
            }
            ui.add(egui::Slider::new(&mut c.scale, 0.1..=4.0).text("scale"));
            ui.separator();
            ui.add(egui::Slider::new(&mut c.exposure, -6.0..=12.0).text("exposure"));
            ui.add(egui::Slider::new(&mut c.sigma_scale, 0.0..=4.0).text("σ_t ×"));
            if let Some(a) = &mut c.albedo {
                ui.add(egui::Slider::new(a, 0.0..=1.0).text("albedo"));
            }
            if let Some(g) = &mut c.g {
                ui.add(egui::Slider::new(g, -0.95..=0.95).text("phase g"));
            }
            ui.add(egui::Slider::new(&mut c.light_scale, 0.0..=8.0).text("lights ×"));
            ui.checkbox(&mut c.shadows, "shadows (off: the objects shadow neither the lights nor the sun)");
            if let Some((cone, edge)) = &mut c.cone {
                ui.add(egui::Slider::new(cone, 1.0..=89.0).text("spot cone (°)"));
                ui.add(egui::Slider::new(edge, 0.0..=30.0).text("spot edge (°)"));
            }
            if let Some((e, a)) = &mut c.sun {
                ui.add(egui::Slider::new(e, -10.0..=90.0).text("sun elevation (°)"));
                ui.add(egui::Slider::new(a, -180.0..=180.0).text("sun azimuth (°)"));
            }
            ui.separator();
            if ui.button("Save view (EXR, PNG, scene)").clicked() {
                save = true;
            }
            if ui.button("CPU reference of this view").clicked() {
                reference = true;
            }
            if let Some(job) = &self.job {
                let f = job.rows.load(Ordering::Relaxed) as f32 / job.total.max(1) as f32;
                ui.add(egui::ProgressBar::new(f).text("reference"));
            }
            if self.reference.is_some() {
                let mut on = self.split >= 0.0;
                ui.checkbox(&mut on, "A/B split (drag with shift)");
                if on && self.split < 0.0 {
                    self.split = 0.5;
                }
                if !on {
                    self.split = -1.0;
                }
                if on {
                    ui.add(egui::Slider::new(&mut self.split, 0.0..=1.0).text("split"));
                }
                ui.checkbox(&mut self.difference, "difference (heat map)");
            }
            if !self.status.is_empty() {
                ui.separator();
                ui.label(&self.status);
            }
        });
        if save {
            self.save_view();
        }
        if reference {
            self.start_reference();
        }
    }
}
