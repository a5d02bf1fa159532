//! The whole frame: views, warp, and a readback (headless) or not (windows).

use nalgebra::Matrix4;

use super::readback::read_all;
use super::{Gpu, GpuError, GpuMesh, ViewPass, WarpPass};
use crate::calibration::Calibration;
use crate::image::Image;
use crate::scene::Mesh;

/// A headless renderer for one room: one view per channel (region), one warped and blended
/// output per projector.
pub struct Renderer {
    pub gpu: Gpu,
    pub views: ViewPass,
    pub warp: WarpPass,
    gamma: f64,
}

impl Renderer {
    /// Opens a Vulkan device and uploads `calibration`'s maps; each channel's view is
    /// `view_width × view_height` px (about the projector's resolution is enough: the warp
    /// samples it near one texel per projector pixel).
    pub fn new_headless(
        calibration: &Calibration,
        view_width: u32,
        view_height: u32,
    ) -> Result<Renderer, GpuError> {
        Ok(Renderer::with_gpu(
            Gpu::new_headless()?,
            calibration,
            view_width,
            view_height,
        ))
    }

    /// The same on a device already open (one that can present to windows:
    /// [`Gpu::for_surface`]).
    pub fn with_gpu(
        gpu: Gpu,
        calibration: &Calibration,
        view_width: u32,
        view_height: u32,
    ) -> Renderer {
        let views = ViewPass::new(
            &gpu,
            calibration.regions.len(),
            view_width,
            view_height,
            calibration.gamma,
        );
        let warp = WarpPass::new(&gpu, calibration);
        Renderer {
            gpu,
            views,
            warp,
            gamma: calibration.gamma,
        }
    }

    /// The adapter in use, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (llvmpipe, Cpu)".
    pub fn adapter_name(&self) -> String {
        self.gpu.adapter_name()
    }

    /// Uploads a mesh (the static world once; a per-frame mesh then with [`GpuMesh::update`]).
    pub fn upload(&self, mesh: &Mesh) -> GpuMesh {
        GpuMesh::new(&self.gpu, mesh)
    }

    /// Sets the sky (clear) colour, linear RGB 0–1.
    pub fn set_sky(&mut self, linear: [f64; 3]) {
        self.views.set_sky(linear, self.gamma);
    }

    /// Draws `meshes` into every channel's view, channel `k` with `view_projections[k]`
    /// (clip ← the meshes' frame), and waits for it.
    pub fn render_views(&self, meshes: &[&GpuMesh], view_projections: &[Matrix4<f32>]) {
        self.views.render(&self.gpu, meshes, view_projections);
    }

    /// The channel views as last rendered.
    pub fn read_views(&self) -> Vec<Image> {
        self.views.read(&self.gpu)
    }

    /// The warp-and-blend pass over the views as last rendered: one image per projector.
    pub fn warp(&self) -> Vec<Image> {
        let mut encoder = self.encoder();
        self.record_warp(&mut encoder);
        self.finish_outputs(encoder)
    }

    /// A whole frame in one submission: views, warp, readback of the projectors' outputs.
    pub fn frame(&self, meshes: &[&GpuMesh], view_projections: &[Matrix4<f32>]) -> Vec<Image> {
        let mut encoder = self.encoder();
        self.views
            .record(&self.gpu, &mut encoder, meshes, view_projections);
        self.record_warp(&mut encoder);
        self.finish_outputs(encoder)
    }

    /// Records a whole frame (views, then the warp) into `encoder` without reading anything
    /// back: the outputs stay in [`Renderer::output_textures`] and the views in
    /// [`Renderer::view_textures`] for windows to show.
    pub fn record_frame(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        meshes: &[&GpuMesh],
        view_projections: &[Matrix4<f32>],
    ) {
        self.views
            .record(&self.gpu, encoder, meshes, view_projections);
        self.record_warp(encoder);
    }

    /// Each projector's output texture ([`OUTPUT_FORMAT`](super::OUTPUT_FORMAT), the
    /// projector's resolution), in the calibration's order.
    pub fn output_textures(&self) -> Vec<&wgpu::Texture> {
        self.warp.projectors.iter().map(|p| &p.output).collect()
    }

    /// Each channel's rendered view ([`VIEW_FORMAT`](super::VIEW_FORMAT)), in the
    /// calibration's order.
    pub fn view_textures(&self) -> Vec<&wgpu::Texture> {
        self.views.channels.iter().map(|c| &c.colour).collect()
    }

    /// A new command encoder on this renderer's device.
    pub fn encoder(&self) -> wgpu::CommandEncoder {
        self.gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None })
    }

    /// The warp pass only, without reading back (for timing the pass itself).
    pub fn warp_no_readback(&self) {
        let mut encoder = self.encoder();
        self.record_warp(&mut encoder);
        self.gpu.queue.submit([encoder.finish()]);
        self.gpu.wait();
    }

    fn record_warp(&self, encoder: &mut wgpu::CommandEncoder) {
        let views: Vec<_> = self.views.channels.iter().map(|c| &c.colour_view).collect();
        self.warp.record(&self.gpu, encoder, &views);
    }

    fn finish_outputs(&self, mut encoder: wgpu::CommandEncoder) -> Vec<Image> {
        for p in &self.warp.projectors {
            p.readback.copy(&mut encoder, &p.output);
        }
        self.gpu.queue.submit([encoder.finish()]);
        let r: Vec<_> = self.warp.projectors.iter().map(|p| &p.readback).collect();
        read_all(&self.gpu, &r)
    }
}
