//! `airlight`: render scenes, compare methods, and measure them.
//!
//! Exit status: 0 on success, 2 for bad input (the scene or an asset; the message names the
//! file, the field and the line), 1 for other failures (e.g. an output file that cannot be
//! written), 130 when stopped with Ctrl-C (no output file is written).

mod bench;
mod compare;
mod gpu_args;
mod output;
mod plot;
mod progress;
mod render;
mod timing;
mod view;

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C; long work polls it and stops without writing anything.
pub static CANCEL: AtomicBool = AtomicBool::new(false);

#[derive(Parser)]
#[command(
    name = "airlight",
    version,
    about = "Atmospheric scattering: light beams with volumetric shadows, rendered and measured"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Confine every asset read (meshes, light maps, glTF files and their buffers) to the tree
    /// under this folder: a name that resolves outside it, through `..`, an absolute path or a
    /// symbolic link, is an error (exit 2). For scenes you did not write.
    #[arg(long, global = true, value_name = "DIR")]
    assets_root: Option<std::path::PathBuf>,
}

/// Where scene assets are read from: the file system, or confined by `--assets-root`.
static ASSETS: std::sync::OnceLock<Option<airlight_core::scene::Confined>> = std::sync::OnceLock::new();

fn assets() -> &'static dyn airlight_core::scene::AssetSource {
    match ASSETS.get() {
        Some(Some(confined)) => confined,
        _ => &airlight_core::scene::FileSystem,
    }
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to an OpenEXR image (linear radiance) and a PNG display copy.
    Render(render::RenderArgs),
    /// Check a scene file and print what it holds (exit status 2 if it is invalid).
    Check {
        /// Scene file (TOML, or a glTF file with its lights and camera).
        scene: std::path::PathBuf,
    },
    /// Compare methods with the reference: GPU time, relative RMSE, 99th percentile, heat maps.
    Compare(compare::CompareArgs),
    /// Benchmarks (not tests): the reference's time and convergence, the beams and the sky.
    Bench(bench::BenchArgs),
    /// An interactive window: move the camera, the lights and the sun, change the method.
    View(view::ViewArgs),
}

/// A failure and the exit status it maps to.
pub enum Failure {
    Input(airlight_core::error::InputError),
    /// A command-line value or combination that cannot be used (exit 2, as clap's own).
    Usage(String),
    Other(String),
    Cancelled,
}

impl From<airlight_core::error::InputError> for Failure {
    fn from(e: airlight_core::error::InputError) -> Self {
        Failure::Input(e)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let confined = match cli.assets_root.as_deref().map(airlight_core::scene::Confined::new).transpose() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: --assets-root {e}");
            return ExitCode::from(2);
        }
    };
    ASSETS.set(confined).expect("set once");
    // A GPU device lost under the work fails its next read-back with a panic: say it as an
    // error instead (exit 1; outputs are written whole or not at all, so none is half-written).
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| match airlight_gpu::device::lost_device() {
        Some(why) => {
            eprintln!("error: the GPU device was lost ({why}); nothing was written");
            std::process::exit(1);
        }
        None => default_hook(info),
    }));
    let _ = ctrlc::set_handler(|| {
        if CANCEL.swap(true, Ordering::SeqCst) {
            // A second Ctrl-C: stop now (outputs are written atomically, so none is half-written).
            std::process::exit(130);
        }
        eprintln!("\nstopping (Ctrl-C again to quit at once)...");
    });
    let result = match cli.command {
        Command::Render(args) => render::run(args),
        Command::Check { scene } => check(&scene),
        Command::Compare(args) => compare::run(args),
        Command::Bench(args) => bench::run(args),
        Command::View(args) => view::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(Failure::Usage(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Other(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
        Err(Failure::Cancelled) => {
            eprintln!("stopped: nothing was written");
            ExitCode::from(130)
        }
    }
}

/// The median of timings (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Loads a scene (its assets confined by `--assets-root`) and prints its warnings.
pub fn load_scene(path: &std::path::Path) -> Result<airlight_core::scene::Scene, Failure> {
    let scene = airlight_core::scene::load_with(path, assets())?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    Ok(scene)
}

/// Parses scene text read from `path`, its assets confined by `--assets-root` (the viewer's
/// edits).
pub fn parse_scene(path: &std::path::Path, text: &str) -> Result<airlight_core::scene::Scene, Failure> {
    Ok(airlight_core::scene::parse_with(path, text, assets())?)
}

fn check(path: &std::path::Path) -> Result<(), Failure> {
    let s = load_scene(path)?;
    let triangles: usize = s.primitives().len();
    println!(
        "{}: {}x{} pixels, {} light(s), {} object(s) ({} primitives), medium sigma_t {:?} per m{}",
        path.display(),
        s.camera.width,
        s.camera.height,
        s.lights.len(),
        s.objects.len(),
        triangles,
        s.medium.sigma_t.to_array(),
        if s.medium.bounds.is_some() { " (bounded)" } else { " (unbounded)" }
    );
    Ok(())
}
