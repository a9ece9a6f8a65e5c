//! Benchmarks (never tests: times depend on the machine).
//!
//! `airlight bench beams`: the equal-error study of dobashi2002 against raymarch (below).
//!
//! `airlight bench rays`: the lattice against epipolar lines, on the reference's rays
//! ([`rays`]).
//!
//! `airlight bench reference`: how fast the CPU reference converges.
//!
//! Renders the scene once as the "truth": at a tight tolerance and with every smooth piece cut
//! into `--truth-refine` parts before the adaptive quadrature starts, a differently discretised
//! answer to the same integral. Then renders at each requested tolerance and reports for each
//! the wall time and the per-pixel relative error against the truth (maximum, 99th percentile,
//! RMSE). This is a benchmark, never a test: times depend on
//! the machine.
//!
//! Uses: `gpu_args`, `render`; used by: `crate`, `bench::presets`, `bench::sky_table`,
//! `bench::sweeps`.

use crate::render::render_reference;
use crate::Failure;
use airlight_core::image::HdrImage;
use airlight_gpu::Gpu;
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};
use sweeps::{beams, frame_times, reference, sky, Sweep};

mod presets;
mod rays;
mod sky_table;
mod soak;
mod sweeps;

#[derive(Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

// The doc comments are the command line's help, where `[atmosphere]` names a TOML table, not
// a link.
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(Subcommand)]
pub enum BenchWhat {
    /// The equal-error study of the light-beam methods: sweep dobashi2002's planes and
    /// raymarch's steps, record (GPU time, error) against the reference.
    Beams {
        /// Scene file (TOML, or a glTF file with its lights and camera).
        scene: PathBuf,
        /// The reference image (EXR); rendered when absent.
        #[arg(long)]
        reference: Option<PathBuf>,
        /// dobashi2002 plane counts to sweep.
        #[arg(long, value_delimiter = ',', default_values_t = vec![8, 16, 32, 64])]
        planes: Vec<u32>,
        /// raymarch step counts to sweep.
        #[arg(long, value_delimiter = ',', default_values_t = vec![32, 64, 128, 256, 512])]
        steps: Vec<u32>,
        /// Timed frames per configuration (after one warm-up frame).
        #[arg(long, default_value_t = 3)]
        frames: usize,
        /// dobashi2002 sub-plane thresholds to sweep (at `--epsilon-planes` planes).
        #[arg(long, value_delimiter = ',', default_values_t = vec![0.016, 0.004, 0.001])]
        epsilons: Vec<f32>,
        /// The planes of the ε sweep.
        #[arg(long, default_value_t = airlight_gpu::beams::Settings::default().planes)]
        epsilon_planes: u32,
        /// Write the sweep as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Plot the 99th-percentile error against GPU time into this PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// The sky: GPU time and error against the number of planes (or sampling spheres, for a
    /// camera above the atmosphere), for the fused and the blended-layers pipelines.
    Sky {
        /// Scene file with an [atmosphere] (TOML).
        scene: PathBuf,
        /// The reference image (EXR); rendered when absent.
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Plane (or sphere) counts to sweep.
        #[arg(long, value_delimiter = ',', default_values_t = vec![10, 30, 100, 300])]
        planes: Vec<u32>,
        /// Timed frames per configuration (after one warm-up frame).
        #[arg(long, default_value_t = 5)]
        frames: usize,
        /// Write the sweep as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Plot the relative RMSE against GPU time into this PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// The sky through the table of view directions (from space, the table of rays, beside the
    /// nodes on the pixels) against every pixel integrating its own planes: times at each size
    /// (the table's build and a steady frame apart), and the paths' errors against the
    /// references for each plane count.
    SkyTable(sky_table::Plan),
    /// Frame times of scenes at one size with a method (default dobashi2002), no reference:
    /// what the viewer costs per frame.
    Frames {
        /// Scene files (TOML).
        scenes: Vec<PathBuf>,
        #[arg(long, default_value_t = 1280)]
        width: u32,
        #[arg(long, default_value_t = 720)]
        height: u32,
        #[arg(long, default_value = "dobashi2002", value_parser = crate::gpu_args::parse_method)]
        method: airlight_core::method::Method,
        /// Timed frames per scene (after one warm-up frame).
        #[arg(long, default_value_t = 3)]
        frames: usize,
    },
    /// A soak: one renderer draws many frames of a small orbiting view (a camera move before
    /// each), and the process's resident memory is sampled: it must stay flat.
    Soak {
        /// Scene file (TOML).
        #[arg(default_value = "scenes/stage.toml")]
        scene: PathBuf,
        #[arg(long, default_value_t = 10_000)]
        frames: usize,
        #[arg(long, default_value_t = 64)]
        width: u32,
        #[arg(long, default_value_t = 48)]
        height: u32,
        #[arg(long, default_value = "dobashi2002", value_parser = crate::gpu_args::parse_method)]
        method: airlight_core::method::Method,
        #[command(flatten)]
        gpu: crate::gpu_args::GpuArgs,
    },
    /// The presets against the yardsticks, side by side in one run: for each scene, the trivial
    /// kernel (the frame alone), raymarch and dobashi2002 at each preset, timed by the wall
    /// clock around submit and wait (minimum and median), with the error against the reference
    /// (both metrics) and the work counters of the lit-interval path.
    Presets {
        /// Scene files (TOML).
        scenes: Vec<PathBuf>,
        /// Reference images (EXR), one per scene in the same order; rendered when absent (and
        /// skipped with --no-errors).
        #[arg(long, value_delimiter = ',')]
        references: Vec<PathBuf>,
        /// Render at this size instead of the scene's (the references must match it).
        #[arg(long)]
        width: Option<u32>,
        #[arg(long)]
        height: Option<u32>,
        /// The presets to time (the exact one takes some 30 s a frame on lavapipe).
        #[arg(long, value_delimiter = ',', default_values_t = vec![airlight_gpu::beams::quality::Quality::Interactive, airlight_gpu::beams::quality::Quality::High])]
        qualities: Vec<airlight_gpu::beams::quality::Quality>,
        /// raymarch step counts to time beside them, each with uniform and with equiangular
        /// steps.
        #[arg(long, value_delimiter = ',', default_values_t = vec![64])]
        steps: Vec<u32>,
        /// Also time each lit-interval preset on every pixel (`--coarse 1`), to show what the
        /// adaptive subset saves.
        #[arg(long)]
        every_pixel: bool,
        /// Also time each lit-interval preset at these shadow-map resolutions (texels a side),
        /// comma separated (default: the preset's alone).
        #[arg(long, value_delimiter = ',')]
        shadow_resolutions: Vec<u32>,
        /// Also time each lit-interval preset with its lit runs from the primitives' shadow
        /// volumes (`--visibility volumes`, the check whose cost grows with the triangles).
        #[arg(long)]
        volumes: bool,
        /// Plot the energy-weighted error against the median time into this PNG (one per scene,
        /// named after it, when there are several).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Untimed frames first.
        #[arg(long, default_value_t = 1)]
        warmup: usize,
        /// Timed frames per configuration.
        #[arg(long, default_value_t = 5)]
        frames: usize,
        /// Time only: no reference, no errors.
        #[arg(long)]
        no_errors: bool,
        /// Write the records as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Which view rays to integrate, on the CPU reference's exact rays: the presets' screen
    /// lattice against epipolar lines from each light (Yusov 2013), the rays each integrates
    /// against its error (both metrics). No GPU; a study of the rays' count, not a timing.
    Rays(rays::Plan),
    /// Time and convergence of the CPU reference renderer.
    Reference {
        /// Scene file (TOML, or a glTF file with its lights and camera).
        scene: PathBuf,
        /// Tolerances to time, comma separated.
        #[arg(long, value_delimiter = ',', default_values_t = vec![1e-2, 1e-3, 1e-4])]
        tolerances: Vec<f64>,
        /// Tolerance of the render taken as the truth.
        #[arg(long, default_value_t = 1e-8)]
        truth: f64,
        /// Parts each smooth piece of the truth is cut into before adapting.
        #[arg(long, default_value_t = 4)]
        truth_refine: usize,
        /// Write the table as JSON too.
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

pub fn run(a: BenchArgs) -> Result<(), Failure> {
    match a.what {
        BenchWhat::Reference { scene, tolerances, truth, truth_refine, json } => {
            reference(scene, tolerances, truth, truth_refine, json)
        }
        BenchWhat::Sky { scene, reference, planes, frames, json, plot } => {
            sky(scene, reference, planes, frames, json, plot)
        }
        BenchWhat::SkyTable(plan) => sky_table::run(plan),
        BenchWhat::Rays(plan) => rays::run(plan),
        BenchWhat::Frames { scenes, width, height, method, frames } => {
            frame_times(scenes, width, height, method, frames)
        }
        BenchWhat::Soak { scene, frames, width, height, method, gpu } => {
            soak::run(soak::Plan { scene, frames, width, height, method, gpu })
        }
        BenchWhat::Presets {
            scenes,
            references,
            width,
            height,
            qualities,
            steps,
            every_pixel,
            shadow_resolutions,
            volumes,
            plot,
            warmup,
            frames,
            no_errors,
            json,
        } => presets::run(presets::Plan {
            scenes,
            references,
            size: width.zip(height),
            qualities,
            steps,
            every_pixel,
            shadow_resolutions,
            volumes,
            plot,
            warmup,
            frames,
            errors: !no_errors,
            json,
        }),
        BenchWhat::Beams { scene, reference, planes, steps, epsilons, epsilon_planes, frames, json, plot } => {
            beams(scene, reference, Sweep { planes, steps, epsilons, epsilon_planes }, frames, json, plot)
        }
    }
}

/// `WxH` as a size in pixels.
pub(crate) fn parse_size(s: &str) -> Result<(u32, u32), String> {
    crate::gpu_args::parse_pair(s, 1..=airlight_core::scene::MAX_SIZE as u32, "1280x720").map(|[w, h]| (w, h))
}

/// The reference image: read from `path`, or rendered now.
fn reference_image(path: Option<PathBuf>, s: &airlight_core::scene::Scene) -> Result<HdrImage, Failure> {
    match path {
        Some(p) => HdrImage::read_exr(&p).map_err(|e| Failure::Other(format!("{}: {e}", p.display()))),
        None => Ok(render_reference(s, s.render.tolerance, 1, "reference")?.image),
    }
}

/// A sweep's JSON: the scene, the adapter, the frames timed and one record per point.
fn write_sweep(path: &Path, scene: &Path, gpu: &Gpu, frames: usize, points: &[String]) -> Result<(), Failure> {
    let text = format!(
        "{{\"scene\": {:?}, \"adapter\": {:?}, \"frames\": {frames}, \"points\": [\n  {}\n]}}\n",
        scene.display().to_string(),
        gpu.adapter_name(),
        points.join(",\n  ")
    );
    airlight_core::image::atomic_write(path, |tmp| std::fs::write(tmp, &text))
        .map_err(|e| Failure::Other(format!("{}: cannot write: {e}", path.display())))
}

/// "SCENE WxH on ADAPTER", a plot's title.
pub(crate) fn plot_title(scene: &Path, s: &airlight_core::scene::Scene, gpu: &Gpu) -> String {
    format!(
        "{} {}x{} on {}",
        scene.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        s.camera.width,
        s.camera.height,
        gpu.adapter_name()
    )
}
