//! The GPU device: which adapter, which features, and whether it was lost.
//!
//! A device can be lost under a running program (a driver reset after a dispatch ran too long,
//! the GPU removed, `Device::destroy`). airlight's own devices ([`Gpu::new`],
//! [`Gpu::with_surface`]) record why ([`Gpu::lost`], and [`lost_device`] for the process), so
//! that a read-back that fails says so and the command line can report it instead of a panic;
//! a host's device ([`Gpu::from_host`]) keeps the host's own callback.
//!
//! Uses: nothing; used by: `crate`.

use std::fmt;
use std::sync::{Arc, Mutex};

/// Why any device airlight created was lost, if one was (the latest).
static LOST: Mutex<Option<String>> = Mutex::new(None);

/// Why a device airlight created (not a host's) was lost in this process, if one was.
pub fn lost_device() -> Option<String> {
    LOST.lock().ok()?.clone()
}

/// Why no GPU could be used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GpuError(pub String);

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (use `--backend cpu`, the CPU reference, instead)", self.0)
    }
}

impl std::error::Error for GpuError {}

/// A device and its queue, with what the adapter is.
#[derive(Clone)]
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// The adapter (for a window's surface capabilities).
    pub adapter: wgpu::Adapter,
    /// Optional features this device was given where offered: timestamp queries, float32
    /// blending (the `planes` pipeline), dual-source blending (the sky's planes), float32
    /// filtering (the sky's table of view directions in f32 rather than f16).
    pub features: wgpu::Features,
    /// Why the device was lost, once it was (airlight's own devices only).
    lost: Arc<Mutex<Option<String>>>,
}

/// Storage buffers per shader stage the largest kernel binds.
const STORAGE_BUFFERS: u32 = 10;

impl Gpu {
    /// Takes the first adapter wgpu offers (high performance preferred; the backends can be
    /// narrowed with the `WGPU_BACKEND` environment variable, e.g. `vulkan` or `gl`), asking
    /// for timestamp queries, float32 blending and dual-source blending where the adapter has them.
    pub fn new() -> Result<Gpu, GpuError> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<Gpu, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError(format!("no GPU adapter found: {e}")))?;
        Self::from_adapter(adapter).await
    }

    async fn from_adapter(adapter: wgpu::Adapter) -> Result<Gpu, GpuError> {
        let info = adapter.get_info();
        // In a browser nothing may block on the GPU, and timestamps are read back by blocking.
        let timestamps = if cfg!(target_arch = "wasm32") {
            wgpu::Features::empty()
        } else {
            wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_PASSES
        };
        let features = adapter.features()
            & (timestamps
                | wgpu::Features::FLOAT32_BLENDABLE
                | wgpu::Features::DUAL_SOURCE_BLENDING
                | wgpu::Features::FLOAT32_FILTERABLE);
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("airlight device"),
                required_features: features,
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError(format!("the adapter {} refused a device: {e}", info.name)))?;
        let lost = Arc::new(Mutex::new(None));
        let record = lost.clone();
        let name = info.name.clone();
        device.set_device_lost_callback(move |reason, message| {
            let why = format!(
                "{name}: {reason:?}{}",
                if message.is_empty() { String::new() } else { format!(", {message}") }
            );
            if let Ok(mut r) = record.lock() {
                *r = Some(why.clone());
            }
            if let Ok(mut r) = LOST.lock() {
                *r = Some(why);
            }
        });
        Ok(Gpu { device, queue, info, adapter, features, lost })
    }

    /// The host's device, for embedding ([`crate::embed`]): airlight draws with the host's
    /// device and queue (shared, not copied) and uses the optional features the host's device
    /// was given among those airlight can use ([`Gpu::wanted_features`]).
    pub fn from_host(adapter: &wgpu::Adapter, device: &wgpu::Device, queue: &wgpu::Queue) -> Gpu {
        let features = device.features() & Self::wanted_features();
        Gpu {
            device: device.clone(),
            queue: queue.clone(),
            info: adapter.get_info(),
            adapter: adapter.clone(),
            features,
            lost: Arc::new(Mutex::new(None)),
        }
    }

    /// Why this device was lost, once it was (None while it works, and always for a host's
    /// device, whose loss the host's own callback hears).
    pub fn lost(&self) -> Option<String> {
        self.lost.lock().ok()?.clone()
    }

    /// What to say when the device stopped answering: the loss, if it was recorded.
    pub fn failure(&self, what: &str, error: impl fmt::Display) -> String {
        match self.lost() {
            Some(why) => format!("the GPU device was lost ({why}) during {what}"),
            None => format!("{what} failed: {error}"),
        }
    }

    /// The optional features airlight uses where a device has them: timestamp queries (frame
    /// times), float32 blending (the `planes` pipeline), dual-source blending (the sky's planes),
    /// float32 filtering (the sky's table of view directions in f32 rather than f16).
    pub fn wanted_features() -> wgpu::Features {
        wgpu::Features::TIMESTAMP_QUERY
            | wgpu::Features::TIMESTAMP_QUERY_INSIDE_PASSES
            | wgpu::Features::FLOAT32_BLENDABLE
            | wgpu::Features::DUAL_SOURCE_BLENDING
            | wgpu::Features::FLOAT32_FILTERABLE
    }

    /// The least limits a device needs for airlight's passes: wgpu's defaults but for the storage
    /// buffers one kernel binds (the scene's lights, faces, light maps, table, hierarchy and
    /// images). A host asks its device for these (or more) to embed airlight.
    pub fn required_limits() -> wgpu::Limits {
        wgpu::Limits { max_storage_buffers_per_shader_stage: STORAGE_BUFFERS, ..wgpu::Limits::default() }
    }

    /// An error that names the limit where this device has less than [`Gpu::required_limits`].
    pub fn check_limits(&self) -> Result<(), String> {
        let have = self.device.limits();
        let need = Self::required_limits();
        if have.max_storage_buffers_per_shader_stage < need.max_storage_buffers_per_shader_stage {
            return Err(format!(
                "max_storage_buffers_per_shader_stage is {}, airlight needs {} (request Gpu::required_limits())",
                have.max_storage_buffers_per_shader_stage, need.max_storage_buffers_per_shader_stage
            ));
        }
        Ok(())
    }

    /// A GPU that can draw into `window`, and the window's surface (for the viewer).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn with_surface(
        window: std::sync::Arc<impl wgpu::DisplayAndWindowHandle + 'static>,
    ) -> Result<(Gpu, wgpu::Surface<'static>), GpuError> {
        pollster::block_on(Self::with_surface_target(window.into()))
    }

    /// A GPU that can draw into `target` (a window, or on the web a canvas), and its surface.
    pub async fn with_surface_target(
        target: wgpu::SurfaceTarget<'static>,
    ) -> Result<(Gpu, wgpu::Surface<'static>), GpuError> {
        let backends = wgpu::InstanceDescriptor::new_without_display_handle_from_env().backends;
        Self::with_surface_target_on(target, backends).await
    }

    /// [`Gpu::with_surface_target`] on `backends` only (the web page picks WebGPU, or WebGL2
    /// where the browser has no WebGPU: a canvas takes one kind of context for its lifetime).
    pub async fn with_surface_target_on(
        target: wgpu::SurfaceTarget<'static>,
        backends: wgpu::Backends,
    ) -> Result<(Gpu, wgpu::Surface<'static>), GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let surface =
            instance.create_surface(target).map_err(|e| GpuError(format!("cannot draw into the window: {e}")))?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: Some(&surface),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError(format!("no GPU adapter can draw into the window: {e}")))?;
        let gpu = Self::from_adapter(adapter).await?;
        Ok((gpu, surface))
    }

    /// Whether the device runs compute shaders with storage buffers, which every renderer but
    /// the sky's fragment passes ([`crate::sky::fragment`]) needs (WebGL2 has neither).
    pub fn has_compute(&self) -> bool {
        self.adapter.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
            && self.device.limits().max_storage_buffers_per_shader_stage > 0
    }

    /// "NAME (BACKEND)", for reports.
    pub fn adapter_name(&self) -> String {
        // Browsers may hide the adapter's name; say what they do tell.
        let name = match (&self.info.name, &self.info.driver) {
            (n, _) if !n.is_empty() => n.clone(),
            (_, d) if !d.is_empty() => d.clone(),
            _ => "an unnamed adapter".to_string(),
        };
        format!("{name} ({:?})", self.info.backend)
    }

    /// For tests: the GPU, or None with a printed reason; a missing GPU is a failure instead when
    /// `AIRLIGHT_REQUIRE_GPU=1` (as CI sets it).
    pub fn for_tests() -> Option<Gpu> {
        match Gpu::new() {
            Ok(g) => {
                eprintln!("GPU test on {}", g.adapter_name());
                Some(g)
            }
            Err(e) if std::env::var("AIRLIGHT_REQUIRE_GPU").as_deref() == Ok("1") => {
                panic!("AIRLIGHT_REQUIRE_GPU=1 but {e}")
            }
            Err(e) => {
                eprintln!("skipping GPU test: {e}");
                None
            }
        }
    }
}
