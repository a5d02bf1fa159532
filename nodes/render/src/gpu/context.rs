//! The GPU device: any Vulkan adapter, no window (headless).

use std::fmt;

/// Why no renderer could be made.
#[derive(Debug)]
pub enum GpuError {
    /// No Vulkan adapter at all (no GPU driver, and no software one).
    NoAdapter(String),
    /// The adapter refused a device with the limits the renderer needs.
    Device(String),
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GpuError::NoAdapter(e) => write!(
                f,
                "no Vulkan adapter: install mesa-vulkan-drivers (Mesa's software driver, \
                 lavapipe) or a GPU's Vulkan driver ({e})"
            ),
            GpuError::Device(e) => write!(f, "the Vulkan adapter refused a device: {e}"),
        }
    }
}

impl std::error::Error for GpuError {}

/// A wgpu instance with the Vulkan backend only. Vulkan needs no display handle at instance
/// creation (wgpu uses it for GL only), so the same instance serves headless rendering and
/// windows' surfaces.
pub fn vulkan_instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    })
}

/// A device and its queue on the first Vulkan adapter wgpu prefers (a discrete GPU over an
/// integrated one over a software driver such as Mesa's lavapipe).
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    /// What was picked: name, driver, device type.
    pub adapter_info: wgpu::AdapterInfo,
    /// The adapter itself: a window's surface asks it which formats and present modes it
    /// offers.
    pub adapter: wgpu::Adapter,
}

impl Gpu {
    /// Opens the device without any surface (frames read back to memory).
    pub fn new_headless() -> Result<Gpu, GpuError> {
        Gpu::open(&vulkan_instance(), None)
    }

    /// Opens the device on an adapter that can present to `surface` (made by `instance`, see
    /// [`vulkan_instance`]); every other window's surface of the same X display is then
    /// presentable too.
    pub fn for_surface(
        instance: &wgpu::Instance,
        surface: &wgpu::Surface<'_>,
    ) -> Result<Gpu, GpuError> {
        Gpu::open(instance, Some(surface))
    }

    /// Asks for the adapter's own limits (lavapipe allows 16384² textures; wgpu's portable
    /// defaults stop at 8192, which a wide view would pass) and no optional feature: the
    /// passes use only core formats (Rgba8Unorm, Rgba32Float read with `textureLoad`,
    /// Depth32Float).
    fn open(
        instance: &wgpu::Instance,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, GpuError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            compatible_surface,
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let adapter_info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("rigsim-render"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Gpu {
            device,
            queue,
            adapter_info,
            adapter,
        })
    }

    /// "name (driver, device type)", e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (llvmpipe, Cpu)".
    pub fn adapter_name(&self) -> String {
        let i = &self.adapter_info;
        format!("{} ({}, {:?})", i.name, i.driver, i.device_type)
    }

    /// Blocks until every submitted command has run (and buffer-map callbacks have fired).
    pub fn wait(&self) {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("GPU device lost");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_adapter_says_what_to_install() {
        let e = GpuError::NoAdapter("no adapters found".into());
        assert_eq!(
            e.to_string(),
            "no Vulkan adapter: install mesa-vulkan-drivers (Mesa's software driver, lavapipe) \
             or a GPU's Vulkan driver (no adapters found)"
        );
    }
}
