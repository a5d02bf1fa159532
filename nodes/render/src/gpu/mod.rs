//! The wgpu renderer: channel views drawn from meshes, then the warp-and-blend pass per
//! projector, read back as [`Image`](crate::Image)s (headless) or left on the GPU for windows
//! to show (feature `window`) (feature `gpu`).
//!
//! Vulkan only; on a machine without a GPU, Mesa's software driver lavapipe
//! (`apt-get install mesa-vulkan-drivers`) serves, as in CI.

mod context;
mod parts;
mod readback;
mod renderer;
mod view;
mod warp;

pub use context::{vulkan_instance, Gpu, GpuError};
pub use renderer::Renderer;
pub use view::{GpuMesh, ViewPass, VIEW_FORMAT};
pub use warp::{WarpPass, OUTPUT_FORMAT};
