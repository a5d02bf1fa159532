//! The warp-and-blend pass on the GPU, per projector (`warp.wgsl`); the pass itself is defined
//! once, in [`crate::warp_pass`].

use super::parts::{colour_attachment, pipeline, texture_desc};
use super::readback::Readback;
use super::Gpu;
use crate::blend::max_code;
use crate::calibration::{Calibration, Region};
use wgpu::util::DeviceExt;

/// The projectors' output format: the codes sent to the projector as they are.
pub const OUTPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// One projector's map and output target.
pub(super) struct ProjectorTarget {
    map_view: wgpu::TextureView,
    pub output: wgpu::Texture,
    output_view: wgpu::TextureView,
    pub readback: Readback,
}

/// The warp pass for every region of a calibration.
pub struct WarpPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    pub(super) projectors: Vec<ProjectorTarget>,
}

impl WarpPass {
    /// Uploads each region's warp, alpha and beta as one `Rgba32Float` texture (u, v, alpha
    /// 0–1, beta 0–1; beta 0 without black-level lift): core WebGPU, read with `textureLoad`
    /// (no filtering, so no float-filtering feature), one load per pixel. NaN (off the screen)
    /// becomes (0, 0, 0, 0): alpha 0 gives black. The map's γ is the shader's `GAMMA`.
    pub fn new(gpu: &Gpu, calibration: &Calibration) -> WarpPass {
        let device = &gpu.device;
        let module = device.create_shader_module(wgpu::include_wgsl!("warp.wgsl"));
        let texture_entry = |binding, filterable| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("warp"),
            entries: &[
                texture_entry(0, false),
                texture_entry(1, true),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline = pipeline(
            device,
            "warp",
            &module,
            &layout,
            &[],
            None,
            OUTPUT_FORMAT,
            &[
                ("GAMMA", calibration.gamma),
                (
                    "LIFT",
                    f64::from(u8::from(
                        calibration.regions.iter().any(|r| r.beta.is_some()),
                    )),
                ),
            ],
        );
        // Bilinear, clamp to edge: the CPU reference's sampling.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("view"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let projectors = calibration
            .regions
            .iter()
            .map(|r| ProjectorTarget::new(gpu, r, calibration.bit_depth))
            .collect();
        WarpPass {
            pipeline,
            layout,
            sampler,
            projectors,
        }
    }

    /// Records, per projector `k`, the pass over `views[k]` (textures of
    /// [`VIEW_FORMAT`](super::VIEW_FORMAT), any size).
    pub fn record(
        &self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        views: &[&wgpu::TextureView],
    ) {
        assert_eq!(views.len(), self.projectors.len(), "one view per projector");
        for (p, view) in self.projectors.iter().zip(views) {
            let bind_group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("warp"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&p.map_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                ],
            });
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("warp"),
                color_attachments: &[colour_attachment(&p.output_view, wgpu::Color::BLACK)],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

impl ProjectorTarget {
    fn new(gpu: &Gpu, region: &Region, bit_depth: u8) -> ProjectorTarget {
        let desc =
            |label, format, usage| texture_desc(label, region.width, region.height, format, usage);
        let map = gpu.device.create_texture_with_data(
            &gpu.queue,
            &desc(
                "warp map",
                wgpu::TextureFormat::Rgba32Float,
                wgpu::TextureUsages::TEXTURE_BINDING,
            ),
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&map_texels(region, bit_depth)),
        );
        let output = gpu.device.create_texture(&desc(
            "projector output",
            OUTPUT_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
        ));
        ProjectorTarget {
            map_view: map.create_view(&Default::default()),
            output_view: output.create_view(&Default::default()),
            readback: Readback::new(&gpu.device, region.width, region.height),
            output,
        }
    }
}

/// (u, v, alpha, beta) per pixel; alpha and beta normalised as the CPU pass does (code ·
/// (1 / max code), in f32), so both compute with the same numbers.
fn map_texels(region: &Region, bit_depth: u8) -> Vec<[f32; 4]> {
    let scale = 1.0 / max_code(bit_depth) as f32;
    let beta = |i: usize| {
        region
            .beta
            .as_ref()
            .map_or(0.0, |b| f32::from(b[i]) * scale)
    };
    region
        .warp
        .iter()
        .zip(&region.alpha)
        .enumerate()
        .map(|(i, (&[u, v], &a))| {
            if u.is_nan() || v.is_nan() {
                [0.0; 4]
            } else {
                [u, v, f32::from(a) * scale, beta(i)]
            }
        })
        .collect()
}
