//! The viewer's state over time: what to render and when (a change rebuilds only what it
//! touches; a still view refines to a better preset), the CPU reference on demand, and saving
//! the view as a scene file. Methods of [`App`](super::App).
//!
//! Uses: `output`, `view`; used by: `view`.

use super::*;

impl App {
    pub(super) fn panel_width(&self) -> f32 {
        if self.args.no_panel {
            0.0
        } else {
            PANEL
        }
    }

    /// The scene of the current controls.
    pub(super) fn current_scene(&self) -> Result<(airlight_core::scene::Scene, String), Failure> {
        let table = self.controls.apply(&self.base, &self.dir, self.scene_size);
        let text = toml::to_string(&table).map_err(|e| Failure::Other(e.to_string()))?;
        let scene = crate::parse_scene(&self.args.scene, &text)?;
        Ok((scene, text))
    }

    /// The command-line knobs of the current controls at dobashi2002's preset `quality`.
    pub(super) fn gpu_args(&self, quality: Quality) -> GpuArgs {
        let k = self.controls.knobs();
        GpuArgs {
            quality: Some(quality),
            planes: k.planes,
            epsilon: (quality == Quality::Exact).then_some(k.epsilon),
            steps: k.steps,
            per_slab: k.per_slab && quality == Quality::Exact,
            // The lit-interval knobs do not reach the check.
            visibility: if quality == Quality::Exact { "maps".into() } else { self.args.gpu.visibility.clone() },
            boundary_samples: self.args.gpu.boundary_samples.filter(|_| quality != Quality::Exact),
            ..self.args.gpu.clone()
        }
    }

    /// The preset a still view refines to (None: off).
    pub(super) fn refine_target(&self) -> Option<Quality> {
        let software = self.gfx.as_ref().is_some_and(|g| g.gpu.info.device_type == wgpu::DeviceType::Cpu);
        match self.args.refine.as_deref() {
            Some("off") => None,
            Some("high") => Some(Quality::High),
            Some(_) => Some(Quality::Exact),
            None if self.args.screenshot.is_some() => None,
            None if software => Some(Quality::High),
            None => Some(Quality::Exact),
        }
    }

    /// How long the view must be still before it refines (none in a scripted run, so that its
    /// frames are deterministic).
    pub(super) fn still_delay(&self) -> Duration {
        if self.args.screenshot.is_some() {
            Duration::ZERO
        } else {
            Duration::from_millis(300)
        }
    }

    /// The next preset a still view refines to, if any.
    pub(super) fn next_refinement(&self) -> Option<Quality> {
        let target = self.refine_target()?;
        let next = self.shown?.finer()?;
        let rank = |q: Quality| Quality::ALL.iter().position(|p| *p == q);
        (self.renderer.is_some() && rank(next) <= rank(target)).then_some(next)
    }

    /// Whether the picture is a dragged sun's, its sky's smaller table
    /// (`airlight_gpu::frame::Frame::is_dragged`): a still view draws it once more, in full.
    pub(super) fn settling(&self) -> bool {
        self.renderer.as_ref().is_some_and(|r| r.is_dragged())
    }

    /// Re-renders when the controls changed since the last render, and refines a still view.
    pub(super) fn render_if_needed(&mut self) {
        if self.rendered.as_ref() == Some(&self.controls) {
            self.refine_if_still();
            return;
        }
        if self.gfx.is_none() {
            return;
        }
        let change = self.rendered.as_ref().map(|r| self.controls.change_from(r));
        if change.is_some_and(|c| !c.redraws()) {
            // The exposure: the display pass applies it when it paints.
            self.rendered = Some(self.controls.clone());
            return;
        }
        // A camera move, a knob, the lights' power: uniforms rewritten (a method's passes built
        // at most) and one frame drawn; anything else, or what the renderer refuses (a view the
        // scene's table does not reach), builds the renderer anew.
        if let Some(c) = change.filter(|c| !c.scene) {
            if self.renderer.is_some() && self.update_in_place(c) {
                return;
            }
        }
        self.build();
    }

    /// Applies `c` to the renderer without building it again and draws; false (the renderer
    /// possibly half changed, to be built anew) where it refuses.
    pub(super) fn update_in_place(&mut self, c: airlight_gpu::controls::Change) -> bool {
        // Typed edits of what the renderer was built from: no scene file written or parsed, but
        // for a light dragged or its cone changed (whose frame the scene's validation derives).
        let Some((built_camera, built_lights)) = &self.built else { return false };
        let camera = self.controls.camera(built_camera);
        let lights = match c.light_power && !c.lights {
            true => match self.controls.light_power(built_lights, &self.file_power) {
                Some(l) => Some(l),
                None => return false,
            },
            false => None,
        };
        let moved_lights = match c.lights {
            true => match self.current_scene() {
                Ok((scene, _)) => Some(scene),
                Err(_) => return false,
            },
            false => None,
        };
        let base = self.controls.quality;
        // A move after a refinement draws the interactive preset again (its passes are kept).
        let settings = if c.knobs || self.shown.is_some_and(|q| q != base) {
            match gpu_method(self.controls.method, &self.gpu_args(base)) {
                Ok(sk) => Some(sk),
                Err(_) => return false,
            }
        } else {
            None
        };
        let Some(gfx) = &self.gfx else { return false };
        let r = self.renderer.as_mut().expect("checked by the caller");
        let start = Instant::now();
        let edit = airlight_gpu::frame::Edit {
            settings,
            lights: moved_lights.as_ref(),
            power: lights.as_deref(),
            camera: c.camera.then_some(&camera),
        };
        if r.apply(&edit).is_err() {
            return false;
        }
        let wait = || gfx.gpu.device.poll(wgpu::PollType::wait_indefinitely()).map(|_| ());
        self.gpu_ms = r.frame();
        let _ = wait();
        if c.camera {
            self.move_ms.push(start.elapsed().as_secs_f64() * 1e3);
            if self.args.orbit != 0.0 {
                let again = Instant::now();
                r.frame();
                let _ = wait();
                self.steady_ms.push(again.elapsed().as_secs_f64() * 1e3);
            }
            self.moves += 1;
        }
        self.shown = (self.controls.method == Method::Dobashi2002).then_some(base);
        // The lights as the renderer now has them (typed power edits start there).
        if let (Some(built), Some(scene)) = (&mut self.built, moved_lights) {
            built.1 = scene.lights;
        } else if let (Some(built), Some(l)) = (&mut self.built, lights) {
            built.1 = l;
        }
        self.drawn();
        true
    }

    /// Draws the next preset where the view has been still long enough.
    pub(super) fn refine_if_still(&mut self) {
        // A dragged sun's sky (its smaller table): once still, drawn with the full table.
        if self.settling() {
            if self.changed_at.elapsed() >= self.still_delay() {
                let r = self.renderer.as_ref().expect("checked by settling");
                self.gpu_ms = r.frame();
                self.frame_times.push(Instant::now());
                self.changed_at = Instant::now();
            }
            return;
        }
        let Some(next) = self.next_refinement() else { return };
        if self.changed_at.elapsed() < self.still_delay() {
            return;
        }
        let Ok((s, k)) = gpu_method(self.controls.method, &self.gpu_args(next)) else {
            self.shown = None;
            return;
        };
        let r = self.renderer.as_mut().expect("checked by next_refinement");
        let before = airlight_gpu::stats::builds();
        if r.set_settings(&s, k).is_err() {
            // A sky without lights: its settings are built in; nothing to refine.
            self.shown = None;
            return;
        }
        self.gpu_ms = r.frame();
        let from = self.shown.unwrap_or(next);
        self.refined.push((from, next, airlight_gpu::stats::builds().since(&before)));
        self.shown = Some(next);
        self.frame_times.push(Instant::now());
        self.changed_at = Instant::now();
    }

    /// Bookkeeping after the picture changed: a new view (a stale reference is dropped).
    pub(super) fn drawn(&mut self) {
        self.frame_times.push(Instant::now());
        self.changed_at = Instant::now();
        if let Some(job) = self.job.take() {
            job.cancel.store(true, Ordering::Relaxed);
        }
        self.reference = None;
        self.rendered = Some(self.controls.clone());
    }

    /// Builds the renderer of the current controls and draws.
    pub(super) fn build(&mut self) {
        let Some(gfx) = &self.gfx else { return };
        self.renderer = None;
        self.refined.clear();
        let base = self.controls.quality;
        self.built = None;
        match self.current_scene().and_then(|(scene, _)| {
            let r = gpu_frame(gfx.gpu, &scene, self.controls.method, &self.gpu_args(base))?;
            Ok((r, scene))
        }) {
            Ok((r, scene)) => {
                let size = (scene.camera.width, scene.camera.height);
                self.built = Some((scene.camera, scene.lights));
                self.builds_at_build = Some(airlight_gpu::stats::builds());
                self.gpu_ms = r.frame();
                self.image_size = size;
                self.renderer = Some(r);
                self.shown = (self.controls.method == Method::Dobashi2002).then_some(base);
                self.status.clear();
            }
            Err(Failure::Input(e)) => self.status = e.to_string(),
            Err(Failure::Other(e) | Failure::Usage(e)) => self.status = e,
            Err(Failure::Cancelled) => {}
        }
        self.drawn();
    }

    pub(super) fn start_reference(&mut self) {
        let Ok((scene, _)) = self.current_scene() else { return };
        let rows = Arc::new(AtomicUsize::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, rx) = std::sync::mpsc::channel();
        let (r2, c2) = (rows.clone(), cancel.clone());
        let total = scene.camera.height as usize;
        std::thread::spawn(move || {
            let reference = airlight_core::reference::Reference::new(&scene, scene.render.tolerance);
            let out = reference.render(&c2, &|done| r2.store(done, Ordering::Relaxed)).ok().map(|o| o.image);
            let _ = tx.send(out);
        });
        self.job = Some(ReferenceJob { rows, total, cancel, result: rx });
    }

    pub(super) fn save_view(&mut self) {
        let (Some(r), Ok((_, text))) = (&self.renderer, self.current_scene()) else { return };
        self.saved += 1;
        let stem = self.args.scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let base = self.args.out.join(format!("{stem}-view-{}", self.saved));
        let image = r.image();
        let result =
            crate::output::write_both(&image, &base.with_extension("png"), self.controls.exposure, ToneMap::Aces)
                .and_then(|_| {
                    let toml_path = base.with_extension("toml");
                    airlight_core::image::atomic_write(&toml_path, |tmp| std::fs::write(tmp, &text))
                        .map_err(|e| Failure::Other(format!("{}: {e}", toml_path.display())))
                });
        self.status = match result {
            Ok(()) => format!("saved {}.exr, .png and .toml", base.display()),
            Err(Failure::Other(e) | Failure::Usage(e)) => e,
            Err(_) => "could not save".into(),
        };
    }
}
