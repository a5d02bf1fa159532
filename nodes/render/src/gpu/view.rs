//! The channel views: per channel an off-screen colour + depth target, meshes drawn with the
//! channel's view-projection (`view.wgsl`).

use nalgebra::Matrix4;
use wgpu::util::DeviceExt;

use super::parts::{colour_attachment, pipeline, texture_desc};
use super::readback::{read_all, Readback};
use super::Gpu;
use crate::image::Image;
use crate::scene::Mesh;

/// The views' colour format: 8-bit codes in the projector's power-law encoding, written by the
/// shader (not sRGB: see `warp_pass`).
pub const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Float depth with reversed depth (cleared to 0, the greater kept): even relative resolution
/// out to the far plane (`camera::view_projection`).
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Bytes of one vertex: position then colour, 3 × f32 each (`scene::Vertex`).
const VERTEX_BYTES: u64 = 24;

/// A mesh on the GPU. Upload a static mesh once ([`GpuMesh::new`]); a mesh that changes every
/// frame (the car) is rewritten in place ([`GpuMesh::update`]), its buffers regrown only when it
/// outgrows them.
pub struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl GpuMesh {
    pub fn new(gpu: &Gpu, mesh: &Mesh) -> GpuMesh {
        let make = |label, contents: &[u8], usage| {
            gpu.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage: usage | wgpu::BufferUsages::COPY_DST,
                })
        };
        GpuMesh {
            vertices: make("vertices", &vertex_bytes(mesh), wgpu::BufferUsages::VERTEX),
            indices: make(
                "indices",
                bytemuck::cast_slice(&mesh.indices),
                wgpu::BufferUsages::INDEX,
            ),
            index_count: mesh.indices.len() as u32,
        }
    }

    /// Replaces the mesh (written at the next submission).
    pub fn update(&mut self, gpu: &Gpu, mesh: &Mesh) {
        let v = vertex_bytes(mesh);
        let i: &[u8] = bytemuck::cast_slice(&mesh.indices);
        if v.len() as u64 > self.vertices.size() || i.len() as u64 > self.indices.size() {
            *self = GpuMesh::new(gpu, mesh);
            return;
        }
        gpu.queue.write_buffer(&self.vertices, 0, &v);
        gpu.queue.write_buffer(&self.indices, 0, i);
        self.index_count = mesh.indices.len() as u32;
    }
}

/// `scene::Vertex` as bytes (its fields copied, not its memory: the type is not declared
/// plain-old-data).
fn vertex_bytes(mesh: &Mesh) -> Vec<u8> {
    let flat: Vec<[f32; 6]> = mesh
        .vertices
        .iter()
        .map(|v| {
            let (p, c) = (v.position, v.colour);
            [p[0], p[1], p[2], c[0], c[1], c[2]]
        })
        .collect();
    let mut bytes = bytemuck::cast_slice(&flat).to_vec();
    // A buffer must not be empty; wgpu also wants sizes in multiples of 4 (always true here).
    if bytes.is_empty() {
        bytes.resize(VERTEX_BYTES as usize, 0);
    }
    bytes
}

/// One channel's targets.
pub(super) struct ChannelTarget {
    pub colour: wgpu::Texture,
    pub colour_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    pub readback: Readback,
}

/// Draws meshes into every channel's view.
pub struct ViewPass {
    pipeline: wgpu::RenderPipeline,
    pub(super) channels: Vec<ChannelTarget>,
    /// View resolution (px).
    pub width: u32,
    pub height: u32,
    inv_gamma: f32,
    /// Clear colour, already encoded (the target's values).
    sky: wgpu::Color,
}

impl ViewPass {
    /// `channels` targets of `width × height`; colours are encoded with `gamma`.
    pub fn new(gpu: &Gpu, channels: usize, width: u32, height: u32, gamma: f64) -> ViewPass {
        let device = &gpu.device;
        let module = device.create_shader_module(wgpu::include_wgsl!("view.wgsl"));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let pipeline = pipeline(
            device,
            "view",
            &module,
            &layout,
            &[Some(wgpu::VertexBufferLayout {
                array_stride: VERTEX_BYTES,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
            })],
            Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            VIEW_FORMAT,
            &[],
        );
        let texture = |label, format, usage| {
            device.create_texture(&texture_desc(label, width, height, format, usage))
        };
        let channels = (0..channels)
            .map(|_| {
                let colour = texture(
                    "view colour",
                    VIEW_FORMAT,
                    wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING
                        | wgpu::TextureUsages::COPY_SRC,
                );
                let depth = texture(
                    "view depth",
                    DEPTH_FORMAT,
                    wgpu::TextureUsages::RENDER_ATTACHMENT,
                );
                let uniform = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("channel"),
                    size: UNIFORM_BYTES,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("channel"),
                    layout: &layout,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: uniform.as_entire_binding(),
                    }],
                });
                ChannelTarget {
                    colour_view: colour.create_view(&Default::default()),
                    depth_view: depth.create_view(&Default::default()),
                    readback: Readback::new(device, width, height),
                    colour,
                    uniform,
                    bind_group,
                }
            })
            .collect();
        let mut pass = ViewPass {
            pipeline,
            channels,
            width,
            height,
            inv_gamma: (1.0 / gamma) as f32,
            sky: wgpu::Color::BLACK,
        };
        pass.set_sky([0.0; 3], gamma);
        pass
    }

    /// The clear colour, linear RGB 0–1, encoded with `gamma` as the shader encodes vertices.
    pub fn set_sky(&mut self, linear: [f64; 3], gamma: f64) {
        let e = |c: f64| c.clamp(0.0, 1.0).powf(1.0 / gamma);
        self.sky = wgpu::Color {
            r: e(linear[0]),
            g: e(linear[1]),
            b: e(linear[2]),
            a: 1.0,
        };
    }

    /// Draws (see [`ViewPass::record`]), submits and waits.
    pub fn render(&self, gpu: &Gpu, meshes: &[&GpuMesh], view_projections: &[Matrix4<f32>]) {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.record(gpu, &mut encoder, meshes, view_projections);
        gpu.queue.submit([encoder.finish()]);
        gpu.wait();
    }

    /// Reads every channel's view back (after its drawing was submitted).
    pub fn read(&self, gpu: &Gpu) -> Vec<Image> {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        for ch in &self.channels {
            ch.readback.copy(&mut encoder, &ch.colour);
        }
        gpu.queue.submit([encoder.finish()]);
        let r: Vec<_> = self.channels.iter().map(|c| &c.readback).collect();
        read_all(gpu, &r)
    }

    /// Records, per channel `k`, a clear to the sky and every mesh drawn with
    /// `view_projections[k]` (clip ← the meshes' frame).
    pub fn record(
        &self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        meshes: &[&GpuMesh],
        view_projections: &[Matrix4<f32>],
    ) {
        assert_eq!(
            view_projections.len(),
            self.channels.len(),
            "one view-projection per channel"
        );
        for (ch, vp) in self.channels.iter().zip(view_projections) {
            let mut uniform = [0f32; (UNIFORM_BYTES / 4) as usize];
            // nalgebra stores column-major, as WGSL's mat4x4 expects.
            uniform[..16].copy_from_slice(vp.as_slice());
            uniform[16] = self.inv_gamma;
            gpu.queue
                .write_buffer(&ch.uniform, 0, bytemuck::cast_slice(&uniform));
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("view"),
                color_attachments: &[colour_attachment(&ch.colour_view, self.sky)],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &ch.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &ch.bind_group, &[]);
            for m in meshes {
                if m.index_count == 0 {
                    continue;
                }
                pass.set_vertex_buffer(0, m.vertices.slice(..));
                pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..m.index_count, 0, 0..1);
            }
        }
    }
}

/// The `Channel` uniform: a 4×4 matrix, 1/γ, padded to 16 bytes.
const UNIFORM_BYTES: u64 = 80;
