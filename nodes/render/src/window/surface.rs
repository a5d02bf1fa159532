//! A window and the wgpu surface on it: format and present mode chosen for the projector's
//! codes, reconfigured when the window changes, and frames acquired without panicking.

use std::sync::Arc;

use winit::window::Window;

use crate::gpu::Gpu;

/// The formats the warp's codes can go into unchanged, best first: 8-bit Unorm, either channel
/// order (X11 offers Bgra8; the blit writes either).
const UNORM: [wgpu::TextureFormat; 2] = [
    wgpu::TextureFormat::Bgra8Unorm,
    wgpu::TextureFormat::Rgba8Unorm,
];

/// A window's surface, configured.
pub struct WindowSurface {
    pub window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The format the frame is drawn in: the surface's own if it is Unorm, else its non-sRGB
    /// view (see [`choose_format`]).
    pub view_format: wgpu::TextureFormat,
    /// The last frame was suboptimal: reconfigure before the next (not while its texture is
    /// out: a surface is configured only with no frame acquired).
    stale: bool,
}

/// Picks (surface format, view format). The warp's output is already the projector's
/// gamma-encoded codes, so they must reach the display unchanged: a Unorm surface format is
/// taken when offered. If only sRGB formats are offered, the surface is made sRGB and its
/// frames are drawn through a view of the same format without the sRGB suffix (wgpu allows
/// that reinterpretation), so no sRGB encoding is applied on top of the codes.
pub fn choose_format(
    offered: &[wgpu::TextureFormat],
) -> Option<(wgpu::TextureFormat, wgpu::TextureFormat)> {
    if let Some(f) = UNORM.iter().find(|f| offered.contains(f)) {
        return Some((*f, *f));
    }
    UNORM
        .iter()
        .map(|f| f.add_srgb_suffix())
        .find(|f| offered.contains(f))
        .map(|f| (f, f.remove_srgb_suffix()))
}

/// What became of an attempt to get a frame.
pub enum Acquired {
    /// Draw into this view of the texture, then present the texture.
    Frame(wgpu::SurfaceTexture, wgpu::TextureView),
    /// No frame this time (timeout, occluded, reconfigured): try at the next one.
    Skip(&'static str),
}

impl WindowSurface {
    /// A surface on `window`, configured to the window's size with vsync (Fifo: the display
    /// rate is the monitor's).
    pub fn new(
        gpu: &Gpu,
        surface: wgpu::Surface<'static>,
        window: Arc<Window>,
    ) -> Result<WindowSurface, String> {
        let caps = surface.get_capabilities(&gpu.adapter);
        let (format, view_format) = choose_format(&caps.formats).ok_or_else(|| {
            format!(
                "the window's surface offers no 8-bit RGBA/BGRA format (offered: {:?})",
                caps.formats
            )
        })?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or("the window's surface is not supported by the adapter")?;
        config.format = format;
        config.view_formats = if view_format == format {
            vec![]
        } else {
            vec![view_format]
        };
        config.present_mode = wgpu::PresentMode::Fifo;
        config.alpha_mode = if caps.alpha_modes.contains(&wgpu::CompositeAlphaMode::Opaque) {
            wgpu::CompositeAlphaMode::Opaque
        } else {
            caps.alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto)
        };
        surface.configure(&gpu.device, &config);
        Ok(WindowSurface {
            window,
            surface,
            config,
            view_format,
            stale: false,
        })
    }

    /// The size configured [px].
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Reconfigures to `width × height` (a zero size, a minimised window, is kept as it was).
    pub fn resize(&mut self, gpu: &Gpu, width: u32, height: u32) {
        if width == 0 || height == 0 || (width, height) == self.size() {
            return;
        }
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&gpu.device, &self.config);
    }

    /// The next frame to draw into. Lost and Outdated surfaces are reconfigured (to the
    /// window's current size) and the frame skipped; a suboptimal one is used and reconfigured
    /// before the next; a timeout or an occluded window skips the frame.
    pub fn acquire(&mut self, gpu: &Gpu) -> Acquired {
        use wgpu::CurrentSurfaceTexture as C;
        if std::mem::take(&mut self.stale) {
            self.reconfigure(gpu);
        }
        let texture = match self.surface.get_current_texture() {
            C::Success(t) => t,
            C::Suboptimal(t) => {
                // drawn and presented; reconfigured before the next frame
                self.stale = true;
                t
            }
            C::Timeout => return Acquired::Skip("timeout"),
            C::Occluded => return Acquired::Skip("occluded"),
            C::Outdated => {
                self.reconfigure(gpu);
                return Acquired::Skip("outdated");
            }
            C::Lost => {
                self.reconfigure(gpu);
                return Acquired::Skip("lost");
            }
            C::Validation => return Acquired::Skip("validation error"),
        };
        let view = texture.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.view_format),
            ..Default::default()
        });
        Acquired::Frame(texture, view)
    }

    fn reconfigure(&mut self, gpu: &Gpu) {
        let size = self.window.inner_size();
        if size.width > 0 && size.height > 0 {
            self.config.width = size.width;
            self.config.height = size.height;
        }
        self.surface.configure(&gpu.device, &self.config);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::TextureFormat as F;

    #[test]
    fn a_unorm_format_is_taken_as_it_is() {
        assert_eq!(
            choose_format(&[F::Bgra8UnormSrgb, F::Bgra8Unorm]),
            Some((F::Bgra8Unorm, F::Bgra8Unorm))
        );
        assert_eq!(
            choose_format(&[F::Rgba8Unorm]),
            Some((F::Rgba8Unorm, F::Rgba8Unorm))
        );
    }

    #[test]
    fn an_srgb_only_surface_is_drawn_through_its_unorm_view() {
        assert_eq!(
            choose_format(&[F::Bgra8UnormSrgb]),
            Some((F::Bgra8UnormSrgb, F::Bgra8Unorm))
        );
    }

    #[test]
    fn no_8_bit_format_is_none() {
        assert_eq!(choose_format(&[F::Rgb10a2Unorm, F::Rgba16Float]), None);
    }
}
