//! Drawing a texture into a window's surface (`blit.wgsl`): a projector's output 1:1 into its
//! window, and the channel views scaled into the desk preview.
//!
//! Why a draw and not a texture copy: a copy needs the same format on both sides, and X11
//! surfaces offer Bgra8 where the renderer's outputs are Rgba8. Drawn with nearest sampling
//! at texel centres over a viewport of the texture's own size, every code arrives unchanged
//! (a Unorm code k is k/255 in the shader and k again in any 8-bit Unorm target).

/// A rectangle of the target [px]: left, top, width, height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub x: f32,
    pub y: f32,
    pub width: f32,
    pub height: f32,
}

/// The pipeline for one target format, and its samplers.
pub struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    nearest: wgpu::Sampler,
    linear: wgpu::Sampler,
}

/// One source texture, bound for drawing.
pub struct Source {
    bind_group: wgpu::BindGroup,
}

impl Blit {
    /// A pipeline writing into targets of `format` (a window's surface view format).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Blit {
        let module = device.create_shader_module(wgpu::include_wgsl!("blit.wgsl"));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = |filter| {
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("blit"),
                address_mode_u: wgpu::AddressMode::ClampToEdge,
                address_mode_v: wgpu::AddressMode::ClampToEdge,
                mag_filter: filter,
                min_filter: filter,
                ..Default::default()
            })
        };
        Blit {
            pipeline,
            layout,
            nearest: sampler(wgpu::FilterMode::Nearest),
            linear: sampler(wgpu::FilterMode::Linear),
        }
    }

    /// Binds `texture`: `exact` samples the nearest texel (a 1:1 copy), otherwise bilinear
    /// (the preview, scaled).
    pub fn source(&self, device: &wgpu::Device, texture: &wgpu::Texture, exact: bool) -> Source {
        let view = texture.create_view(&Default::default());
        let sampler = if exact { &self.nearest } else { &self.linear };
        Source {
            bind_group: device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(sampler),
                    },
                ],
            }),
        }
    }

    /// Records one pass over `target`: cleared to black, then each source drawn over its
    /// rectangle (within the target of `target_size` px).
    pub fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        target_size: (u32, u32),
        sources: &[(&Source, Rect)],
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("blit"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        let (tw, th) = (target_size.0 as f32, target_size.1 as f32);
        for (source, r) in sources {
            // wgpu wants a viewport inside the target: a rectangle running off it is squeezed
            // into what is left (only when a window came out smaller than its projector's
            // output, which the node warns about), and an empty one is skipped.
            let (x0, y0) = (r.x.max(0.0), r.y.max(0.0));
            let (x1, y1) = ((r.x + r.width).min(tw), (r.y + r.height).min(th));
            if x1 <= x0 || y1 <= y0 {
                continue;
            }
            pass.set_viewport(x0, y0, x1 - x0, y1 - y0, 0.0, 1.0);
            pass.set_bind_group(0, &source.bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

/// Where `n` views of `view_w × view_h` px go side by side in a window of `window` px: scaled
/// by one factor to fit, centred, black around (letterbox). Empty for a zero-sized window.
pub fn panorama_layout(n: u32, view_w: u32, view_h: u32, window: (u32, u32)) -> Vec<Rect> {
    let (ww, wh) = (window.0 as f32, window.1 as f32);
    let (pw, ph) = ((n * view_w) as f32, view_h as f32);
    if n == 0 || ww <= 0.0 || wh <= 0.0 || pw <= 0.0 || ph <= 0.0 {
        return Vec::new();
    }
    let scale = (ww / pw).min(wh / ph);
    let (w, h) = (view_w as f32 * scale, ph * scale);
    let x0 = (ww - pw * scale) / 2.0;
    let y0 = (wh - h) / 2.0;
    (0..n)
        .map(|k| Rect {
            x: x0 + k as f32 * w,
            y: y0,
            width: w,
            height: h,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_views_fill_a_window_of_their_aspect() {
        // 3 × 1280 × 800 into 1920 × 400: scale 0.5 both ways (hand), no border
        let r = panorama_layout(3, 1280, 800, (1920, 400));
        let want = |x| Rect {
            x,
            y: 0.0,
            width: 640.0,
            height: 400.0,
        };
        assert_eq!(r, vec![want(0.0), want(640.0), want(1280.0)]);
    }

    #[test]
    fn a_taller_window_is_letterboxed_top_and_bottom() {
        // 3 × 1280 × 800 into 960 × 600: scale 0.25 (960 / 3840), panorama 960 × 200,
        // centred: 200 px black above and below (hand)
        let r = panorama_layout(3, 1280, 800, (960, 600));
        assert_eq!(r.len(), 3);
        assert_eq!(
            (r[0].x, r[0].y, r[0].width, r[0].height),
            (0.0, 200.0, 320.0, 200.0)
        );
        assert_eq!(r[2].x, 640.0);
    }

    #[test]
    fn a_minimised_window_draws_nothing() {
        assert!(panorama_layout(3, 1280, 800, (0, 0)).is_empty());
    }
}
