//! Reading an Rgba8Unorm texture back into an [`Image`].

use crate::image::Image;

/// A mappable buffer the size of one texture, kept between frames. GPU copies put each row at
/// a multiple of 256 bytes (`COPY_BYTES_PER_ROW_ALIGNMENT`), so rows are padded there and
/// un-padded on the way into the [`Image`].
pub struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
}

impl Readback {
    /// A buffer for a `width × height` Rgba8 texture.
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Readback {
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (width * 4).div_ceil(align) * align;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Readback {
            buffer,
            width,
            height,
            padded_row,
        }
    }

    /// Records the copy of `texture` (same size) into the buffer.
    pub fn copy(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) {
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }
}

/// Maps every buffer (after their copies were submitted), waits once for all, and returns their
/// images in order.
pub fn read_all(gpu: &super::Gpu, readbacks: &[&Readback]) -> Vec<Image> {
    for r in readbacks {
        r.buffer
            .map_async(wgpu::MapMode::Read, .., |res| res.expect("map readback"));
    }
    gpu.wait();
    readbacks
        .iter()
        .map(|r| {
            let row = r.width as usize * 4;
            let mut rgba8 = Vec::with_capacity(row * r.height as usize);
            {
                let data = r.buffer.get_mapped_range(..).expect("mapped readback");
                for y in 0..r.height as usize {
                    let start = y * r.padded_row as usize;
                    rgba8.extend_from_slice(&data[start..start + row]);
                }
            }
            r.buffer.unmap();
            Image {
                width: r.width,
                height: r.height,
                rgba8,
            }
        })
        .collect()
}
