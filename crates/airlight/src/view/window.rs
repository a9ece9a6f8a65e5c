//! The viewer's window and GPU side: the surface and its device (and recovery when the device is
//! lost), drawing a frame with the panel over the tone-mapped image, the progress reports on
//! standard error, and screenshots. Methods of [`App`](super::App).
//!
//! Uses: `view`; used by: `view`.

use super::*;

impl App {
    /// A device, the window's surface and the panel's painter for `window`.
    pub(super) fn open_gfx(&mut self, window: Arc<Window>) -> Result<Gfx, String> {
        let (gpu, surface) = airlight_gpu::Gpu::with_surface(window.clone()).map_err(|e| e.to_string())?;
        // One device a window (another only after a device loss): it lives as long as the program.
        let gpu: &'static airlight_gpu::Gpu = Box::leak(Box::new(gpu));
        self.adapter = gpu.adapter_name();
        let caps = surface.get_capabilities(&gpu.adapter);
        // egui paints in gamma space: a non-sRGB target; the display pass encodes sRGB.
        let format = caps.formats.iter().copied().find(|f| !f.is_srgb()).unwrap_or(caps.formats[0]);
        let px = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: px.width.max(1),
            height: px.height.max(1),
            present_mode: wgpu::PresentMode::Fifo,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            view_formats: vec![],
            color_space: Default::default(),
        };
        surface.configure(&gpu.device, &config);
        let egui_ctx = egui::Context::default();
        let mut fonts = egui::FontDefinitions::empty();
        fonts.font_data.insert("dejavu".into(), Arc::new(egui::FontData::from_static(FONT)));
        for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
            fonts.families.entry(family).or_default().push("dejavu".into());
        }
        egui_ctx.set_fonts(fonts);
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        let egui_renderer = egui_wgpu::Renderer::new(&gpu.device, format, Default::default());
        let display = DisplayPass::new(&gpu.device, format);
        Ok(Gfx { window, gpu, surface, config, egui_ctx, egui_state, egui_renderer, display })
    }

    /// After the device was lost (a driver reset, the GPU removed): everything built on it is
    /// dropped, and a new device, surface and renderer are made for the same window and view.
    pub(super) fn recover_lost_device(&mut self, why: &str) {
        let Some(old) = self.gfx.take() else { return };
        let window = old.window.clone();
        drop(old);
        self.renderer = None;
        self.rendered = None;
        self.reference = None;
        if let Some(job) = self.job.take() {
            job.cancel.store(true, Ordering::Relaxed);
        }
        match self.open_gfx(window) {
            Ok(gfx) => {
                println!("the GPU device was lost ({why}): drawing again on a new device");
                gfx.window.request_redraw();
                self.gfx = Some(gfx);
                self.render_if_needed();
                self.status = format!("the GPU device was lost ({why}); drawing on a new device");
            }
            Err(e) => {
                self.error =
                    Some(Failure::Other(format!("the GPU device was lost ({why}) and no new one could be made: {e}")))
            }
        }
    }

    pub(super) fn draw(&mut self) {
        // A poll runs the device's callbacks, the loss's among them.
        if let Some(g) = &self.gfx {
            let _ = g.gpu.device.poll(wgpu::PollType::Poll);
        }
        if let Some(why) = self.gfx.as_ref().and_then(|g| g.gpu.lost()) {
            self.recover_lost_device(&why);
        }
        self.render_if_needed();
        let Some(gfx) = &mut self.gfx else { return };
        let input = gfx.egui_state.take_egui_input(&gfx.window);
        let ctx = gfx.egui_ctx.clone();
        let mut me = self.gfx.take().expect("gfx");
        let output = ctx.run_ui(input, |ui| self.panel(ui));
        me.egui_state.handle_platform_output(&me.window, output.platform_output.clone());
        let frame = match me.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            _ => {
                me.surface.configure(&me.gpu.device, &me.config);
                self.gfx = Some(me);
                return;
            }
        };
        let view = frame.texture.create_view(&Default::default());
        let format = me.config.format;
        self.paint(&mut me, &ctx, output, &view, format);
        me.gpu.queue.present(frame);
        self.frames += 1;
        if self.args.lose_device_after == Some(self.frames) {
            me.gpu.device.destroy();
            me.window.request_redraw();
        }
        if let Some(path) = self.args.screenshot.clone() {
            // Orbits once any refinement of the view is drawn (so that a move after one is seen).
            let refining = self.next_refinement().is_some();
            if self.args.orbit != 0.0 && self.frames < self.args.frames && self.renderer.is_some() && !refining {
                self.controls.orbit(self.args.orbit.to_radians(), 0.0);
            }
            if self.frames >= self.args.frames && self.renderer.is_some() {
                self.report_moves();
                self.report_refinements();
                if let Err(e) = self.screenshot(&mut me, &path) {
                    self.error = Some(e);
                }
                self.gfx = Some(me);
                return;
            }
            me.window.request_redraw();
        }
        self.gfx = Some(me);
    }

    pub(super) fn paint(
        &self,
        me: &mut Gfx,
        ctx: &egui::Context,
        output: egui::FullOutput,
        target: &wgpu::TextureView,
        format: wgpu::TextureFormat,
    ) {
        let d = &me.gpu.device;
        let q = &me.gpu.queue;
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("view frame") });
        let ppp = ctx.pixels_per_point();
        let (w, h) = (me.config.width as f32, me.config.height as f32);
        if let Some(r) = &self.renderer {
            let (buffer, stride) = r.image_buffer();
            let x0 = self.panel_width() * ppp;
            // Fit the image into the area right of the panel, keeping its aspect.
            let (iw, ih) = (self.image_size.0 as f32, self.image_size.1 as f32);
            let k = ((w - x0) / iw).min(h / ih).max(1e-3);
            let view = [x0, 0.0, iw * k, ih * k];
            let u = DisplayUniform {
                size: [self.image_size.0, self.image_size.1],
                stride,
                srgb_target: u32::from(format.is_srgb()),
                view,
                exposure: 2f32.powf(self.controls.exposure as f32),
                split: if self.split >= 0.0 { view[0] + self.split * view[2] } else { -1.0 },
                has_reference: u32::from(self.reference.is_some()),
                difference: u32::from(self.difference),
            };
            me.display.draw(d, q, &mut enc, target, buffer, self.reference.as_ref(), &u);
        }
        let mut textures = output.textures_delta;
        let jobs = ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [me.config.width, me.config.height],
            pixels_per_point: output.pixels_per_point,
        };
        for (id, deltas) in &textures.set {
            for delta in deltas {
                me.egui_renderer.update_texture(d, q, *id, delta);
            }
        }
        me.egui_renderer.update_buffers(d, q, &mut enc, &jobs, &screen);
        {
            let pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: if self.renderer.is_some() {
                            wgpu::LoadOp::Load
                        } else {
                            wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                        },
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            me.egui_renderer.render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        for id in &textures.free {
            me.egui_renderer.free_texture(id);
        }
        // Applied: epaint asks for the deltas to be cleared before they are dropped.
        textures.clear();
        q.submit([enc.finish()]);
    }

    /// Draws the frame once more into an offscreen texture and writes it as a PNG.
    /// Prints what the camera moves since the last build cost (--orbit).
    pub(super) fn report_moves(&self) {
        if self.args.orbit == 0.0 {
            return;
        }
        let (Some(at), now) = (self.builds_at_build, airlight_gpu::stats::builds()) else { return };
        let median = |v: &[f64]| if v.is_empty() { f64::NAN } else { crate::median(v.to_vec()) };
        let (moved, steady) = (median(&self.move_ms), median(&self.steady_ms));
        // What the refinements between the moves built is theirs (report_refinements).
        let during = self.refined.iter().fold(now.since(&at), |left, (_, _, b)| left.since(b));
        println!(
            "camera moves: {} without a rebuild; built during them: {} pipelines, {} tables, {} shadow faces; \
             move to frame {moved:.1} ms, steady frame {steady:.1} ms (median, wall clock), ratio {:.2}",
            self.moves,
            during.pipelines,
            during.tables,
            during.shadow_faces,
            moved / steady
        );
    }

    /// Prints the presets a still view refined to and what each built.
    pub(super) fn report_refinements(&self) {
        for (from, q, b) in &self.refined {
            println!(
                "refined while still: {from} -> {q}; built {} pipelines, {} tables, {} shadow faces",
                b.pipelines, b.tables, b.shadow_faces
            );
        }
    }

    pub(super) fn screenshot(&mut self, me: &mut Gfx, path: &std::path::Path) -> Result<(), Failure> {
        let d = &me.gpu.device;
        let (w, h) = (me.config.width, me.config.height);
        let texture = airlight_gpu::passes::render_target(d, "screenshot", (w, h), me.config.format);
        let ctx = me.egui_ctx.clone();
        let input = me.egui_state.take_egui_input(&me.window);
        let output = ctx.run_ui(input, |ui| self.panel(ui));
        let format = me.config.format;
        self.paint(me, &ctx, output, &texture.create_view(&Default::default()), format);
        let (bytes, row) = airlight_gpu::passes::read_texture(me.gpu, &texture);
        let row = row as u32;
        let bgra = matches!(me.config.format, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb);
        let mut img = image::RgbImage::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let p = &bytes[(y * row + x * 4) as usize..][..4];
                let rgb = if bgra { [p[2], p[1], p[0]] } else { [p[0], p[1], p[2]] };
                img.put_pixel(x, y, image::Rgb(rgb));
            }
        }
        airlight_core::image::atomic_write(path, |tmp| {
            img.save_with_format(tmp, image::ImageFormat::Png).map_err(std::io::Error::other)
        })
        .map_err(|e| Failure::Other(format!("{}: {e}", path.display())))?;
        eprintln!("wrote {} ({w}x{h}) after {} frames", path.display(), self.frames);
        Ok(())
    }
}
