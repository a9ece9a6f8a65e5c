//! The knobs of the GPU methods on the command line, shared by `render` and `compare`.
//!
//! Uses: nothing; used by: `crate`, `bench`, `bench::presets`, `bench::sky_table`, `bench::soak`,
//! `bench::sweeps`, `compare`, `render`, `view`.

use crate::Failure;
use airlight_core::method::Method;
use airlight_gpu::beams::quality::Boundaries;
use clap::Args;

/// The GPU methods' names, for messages.
pub fn gpu_method_names() -> String {
    Method::GPU.map(Method::name).join(", ")
}

/// Parses `AxB` as two whole numbers in `range` (sizes, table sizes); the message shows `example`.
pub fn parse_pair(s: &str, range: std::ops::RangeInclusive<u32>, example: &str) -> Result<[u32; 2], String> {
    let bad = || format!("expected {example}-style AxB with A, B in {}..={}, got {s}", range.start(), range.end());
    let (a, b) = s.split_once('x').ok_or_else(bad)?;
    match (a.parse::<u32>(), b.parse::<u32>()) {
        (Ok(a), Ok(b)) if range.contains(&a) && range.contains(&b) => Ok([a, b]),
        _ => Err(bad()),
    }
}

/// Parses `AxR` (azimuths x rows per half, each in 2..=4096) for `--view-table`.
pub fn parse_view_table(s: &str) -> Result<[u32; 2], String> {
    parse_pair(s, 2..=4096, "32x256")
}

/// Parses a method name on the command line (clap: an unknown name is a usage error, exit 2).
pub fn parse_method(s: &str) -> Result<Method, String> {
    s.parse()
}

#[derive(Args, Clone)]
pub struct GpuArgs {
    /// dobashi2002's preset: `interactive` and `high` integrate exact lit intervals with the
    /// table (ours), `exact` is the paper's sub-planes at ε = 0.001 (the check). The sub-plane
    /// knobs (--per-slab, --lattice, --show-sub-planes, --medium-edges) need `exact`.
    /// (default: high for render and compare, interactive for view)
    #[arg(long)]
    pub quality: Option<airlight_gpu::beams::quality::Quality>,
    /// dobashi2002, a diagnostic of the interactive and high presets: write counts per pixel
    /// instead of radiance. `work` (the default): R illumination samples, G table lookups, B
    /// hierarchy records read, A boundary blocks of the shadow maps decided (or with
    /// `--visibility volumes` shadow runs joined); `--show-counters=edges`, the boundary
    /// blocks' clip: R blocks clipped, G primitives clipped against, B blocks sampled
    /// instead (a scene past 2^24 primitives, which the ID maps cannot name), A shadow runs
    /// joined.
    #[arg(long, num_args = 0..=1, require_equals = true, default_missing_value = "work", value_parser = ["work", "edges"])]
    pub show_counters: Option<String>,
    /// dobashi2002 interactive and high: where the lit runs come from: `maps`, a walk of the
    /// shadow maps' min/max pyramid (the presets; its cost does not grow with the triangles),
    /// or `volumes`, every primitive's exact shadow volume through the BVH (the check; slow on
    /// meshes, and past 32 shadow runs on a ray it joins them).
    #[arg(long, default_value = "maps", value_parser = ["maps", "volumes"])]
    pub visibility: String,
    /// dobashi2002 interactive and high, `--visibility maps`: sub-pieces per shadow-map texel a
    /// ray crosses where a shadow edge lies (default: the preset's).
    #[arg(long)]
    pub boundary_samples: Option<f32>,
    /// Sampling planes (default: dobashi2002 32, dobashi2000 40, interleaved 160, as in the
    /// paper's comparison).
    #[arg(long)]
    pub planes: Option<u32>,
    /// The M x N screen lattice of the smooth part, `MxN` (`0x0`: per fragment; default:
    /// dobashi2002 per fragment, dobashi2000 60x90, interleaved 10x15).
    #[arg(long)]
    pub lattice: Option<String>,
    /// dobashi2002: the paper's per-slab sub-plane rule instead of ours, per pixel.
    #[arg(long)]
    pub per_slab: bool,
    /// dobashi2000: accumulate the planes in an 8-bit frame buffer.
    #[arg(long)]
    pub eight_bit: bool,
    /// interleaved: the k x k interleaving pattern.
    #[arg(long, default_value_t = 4)]
    pub interleave: u32,
    /// dobashi2002: sub-plane threshold, the most a sub-plane (sub-piece) may carry as a
    /// fraction of the pixel's unshadowed in-scattering (default: the preset's).
    #[arg(long)]
    pub epsilon: Option<f32>,
    /// dobashi2002 interactive and high: compute every N-th pixel in x and y first and
    /// interpolate the others where that lattice is smooth, computing the rest (1: every
    /// pixel; default: the preset's).
    #[arg(long)]
    pub coarse: Option<u32>,
    /// dobashi2002 interactive and high: how far (a fraction of the pixel's radiance) the four
    /// lattice pixels around a pixel may spread for it to be interpolated (default: the
    /// preset's).
    #[arg(long)]
    pub fill_tolerance: Option<f32>,
    /// dobashi2002, a diagnostic: write the sub-plane counts (R: Σ m_k, G: terms, B: capped
    /// terms) instead of radiance.
    #[arg(long)]
    pub show_sub_planes: bool,
    /// dobashi2002: the most sub-planes in one slab (sub-pieces in one piece; default: the
    /// preset's).
    #[arg(long)]
    pub cap: Option<u32>,
    /// raymarch: steps per ray.
    #[arg(long, default_value_t = 64)]
    pub steps: u32,
    /// raymarch: jitter the steps per pixel.
    #[arg(long)]
    pub jitter: bool,
    /// raymarch: place the steps equally in the angle seen from each point or spot light
    /// (Kulla and Fajardo 2012), `--steps` per light, instead of equally in length.
    #[arg(long)]
    pub equiangular: bool,
    /// GPU methods: surface shadows from exact shadow rays (`traced`, as the reference) or from
    /// the shadow maps the medium uses (`maps`).
    #[arg(long, default_value = "traced", value_parser = ["traced", "maps"])]
    pub surface_shadows: String,
    /// GPU methods: find each pixel's surface by tracing its ray through the BVH (`traced`, as
    /// the reference) or by rasterising the scene (`raster`, the paper's way).
    #[arg(long, default_value = "traced", value_parser = ["traced", "raster"])]
    pub camera_rays: String,
    /// dobashi2002: in the medium, answer points within a shadow-map texel of a shadow edge by
    /// an exact shadow ray (`rays`) or by the filtered map alone (`maps`, the paper's); at
    /// interactive and high, the shadow maps' boundary blocks likewise, or (`clipped`, the
    /// presets') by clipping the ray against the shadow volumes of the few
    /// primitives the block's texels saw (default: rays at exact, clipped at interactive and
    /// high).
    #[arg(long, value_parser = ["rays", "maps", "clipped"])]
    pub medium_edges: Option<String>,
    /// The sky (dobashi2002, fused): every pixel integrates its own planes (the check) instead
    /// of reading the table of view directions integrated once per frame, and from space its
    /// own sampling spheres instead of interpolating between nodes every 4 pixels.
    #[arg(long)]
    pub sky_per_pixel: bool,
    /// The sky's table of view directions, `AxR`: azimuths, and rows on each side of the
    /// horizon (default 32x256).
    #[arg(long, value_parser = parse_view_table)]
    pub view_table: Option<[u32; 2]>,
    /// GPU methods: texels along a side of each shadow face.
    #[arg(long, default_value_t = airlight_gpu::beams::Settings::default().shadow_resolution)]
    pub shadow_resolution: u32,
}

/// The settings and kernel of a GPU method from the command line.
pub fn gpu_method(
    method: Method,
    a: &GpuArgs,
) -> Result<(airlight_gpu::beams::Settings, airlight_gpu::beams::Kernel), Failure> {
    use airlight_gpu::beams::{Kernel, Settings};
    let lattice = |default: [u32; 2]| -> Result<[u32; 2], Failure> {
        match &a.lattice {
            None => Ok(default),
            Some(t) => {
                let bad = || Failure::Usage(format!("--lattice must be MxN with M, N in 0..=255, got {t}"));
                let (m, n) = t.split_once('x').ok_or_else(bad)?;
                let (m, n): (u32, u32) = (m.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
                if m > 255 || n > 255 || (m == 0) != (n == 0) {
                    return Err(bad());
                }
                Ok([m, n])
            }
        }
    };
    use airlight_gpu::beams::quality::Quality;
    let quality = a.quality.unwrap_or(Quality::High);
    if quality != Quality::Exact && method == Method::Dobashi2002 {
        let given =
            [("--per-slab", a.per_slab), ("--lattice", a.lattice.is_some()), ("--show-sub-planes", a.show_sub_planes)];
        if let Some((flag, _)) = given.iter().find(|(_, on)| *on) {
            return Err(Failure::Usage(format!(
                "{flag} is a knob of the sub-plane path: add --quality exact (now {})",
                quality
            )));
        }
    }
    if quality == Quality::Exact
        && (a.coarse.is_some() || a.fill_tolerance.is_some() || a.boundary_samples.is_some() || a.visibility != "maps")
    {
        return Err(Failure::Usage(
            "--coarse, --fill-tolerance, --visibility and --boundary-samples are knobs of the lit-interval path: \
             --quality interactive or high"
                .into(),
        ));
    }
    if a.medium_edges.as_deref() == Some("clipped") && quality == Quality::Exact {
        return Err(Failure::Usage(
            "--medium-edges clipped decides the shadow maps' boundary blocks of the lit-interval path: \
             --quality interactive or high (exact takes rays or maps)"
                .into(),
        ));
    }
    if a.coarse == Some(0) {
        return Err(Failure::Usage("--coarse must be at least 1 (1 computes every pixel)".into()));
    }
    if a.show_counters.is_some() && (quality == Quality::Exact || method != Method::Dobashi2002) {
        return Err(Failure::Usage(
            "--show-counters counts the lit-interval path: dobashi2002 with --quality interactive or high; \
             for --quality exact use --show-sub-planes"
                .into(),
        ));
    }
    let preset = quality.settings();
    let intervals = preset.intervals.map(|i| airlight_gpu::beams::quality::IntervalSettings {
        epsilon: a.epsilon.unwrap_or(i.epsilon),
        cap: a.cap.unwrap_or(i.cap),
        coarse: a.coarse.unwrap_or(i.coarse),
        tolerance: a.fill_tolerance.unwrap_or(i.tolerance),
        boundary_samples: a.boundary_samples.unwrap_or(i.boundary_samples),
        boundaries: match a.medium_edges.as_deref() {
            Some("rays") => Boundaries::Rays,
            Some("maps") => Boundaries::Lookups,
            Some(_) => Boundaries::Clipped,
            None => i.boundaries,
        },
        visibility: match a.visibility.as_str() {
            "volumes" => airlight_gpu::beams::quality::Visibility::ShadowVolumes,
            _ => airlight_gpu::beams::quality::Visibility::ShadowMaps,
        },
        ..i
    });
    let settings = Settings {
        planes: a.planes.unwrap_or(Settings::default().planes),
        epsilon: a.epsilon.unwrap_or(preset.epsilon),
        cap: a.cap.unwrap_or(preset.cap),
        intervals,
        counters: match a.show_counters.as_deref() {
            None => airlight_gpu::beams::Counters::Off,
            Some("edges") => airlight_gpu::beams::Counters::Edges,
            Some(_) => airlight_gpu::beams::Counters::Work,
        },
        show_sub_planes: a.show_sub_planes,
        per_slab: a.per_slab,
        shadow_resolution: a.shadow_resolution,
        traced_surface_shadows: a.surface_shadows == "traced",
        traced_camera_rays: a.camera_rays == "traced",
        edge_rays: a.medium_edges.as_deref() != Some("maps"),
        lattice: lattice(Settings::default().lattice)?,
        ..Default::default()
    };
    // The paper's settings, with what the command line overrides.
    let Some(kernel) = Kernel::of(method, a.steps) else {
        return Err(Failure::Other(format!("{method} is not a GPU method; expected one of {}", gpu_method_names())));
    };
    let kernel = match kernel {
        Kernel::Raymarch { steps, .. } => Kernel::Raymarch { steps, jitter: a.jitter, equiangular: a.equiangular },
        Kernel::Dobashi2000 { planes, lattice: l, .. } => {
            Kernel::Dobashi2000 { planes: a.planes.unwrap_or(planes), lattice: lattice(l)?, eight_bit: a.eight_bit }
        }
        Kernel::Interleaved { planes, lattice: l, .. } => {
            Kernel::Interleaved { planes: a.planes.unwrap_or(planes), k: a.interleave, lattice: lattice(l)? }
        }
        k => k,
    };
    Ok((settings, kernel))
}

/// Prepares `method` for `scene` with the command line's knobs (`--planes` sets the sky's
/// planes, or its sampling spheres from above the atmosphere).
pub fn gpu_frame(
    gpu: &airlight_gpu::Gpu,
    scene: &airlight_core::scene::Scene,
    method: Method,
    a: &GpuArgs,
) -> Result<airlight_gpu::frame::Frame, Failure> {
    let d = airlight_gpu::sky::SkySettings::default();
    let sky = airlight_gpu::sky::SkySettings {
        planes: a.planes.unwrap_or(d.planes),
        spheres: a.planes.unwrap_or(d.spheres),
        view_table: if a.sky_per_pixel { None } else { a.view_table.or(d.view_table) },
        ..d
    };
    let (settings, kernel) = gpu_method(method, a)?;
    airlight_gpu::frame::Frame::new(gpu, scene, &settings, kernel, &sky).map_err(Failure::Other)
}
