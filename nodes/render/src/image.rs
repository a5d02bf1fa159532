//! An 8-bit RGBA image: a rendered channel view, a projector's output frame, a reconstruction.

/// Row-major from the top row, 4 bytes per pixel (R, G, B, A), as stored in the texture or file
/// it came from (the encoding — sRGB or the projector's gamma — is the producer's to say).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// (px)
    pub width: u32,
    /// (px)
    pub height: u32,
    /// `width * height * 4` bytes.
    pub rgba8: Vec<u8>,
}

impl Image {
    /// A black, opaque image.
    pub fn black(width: u32, height: u32) -> Image {
        let mut rgba8 = vec![0u8; width as usize * height as usize * 4];
        for px in rgba8.chunks_exact_mut(4) {
            px[3] = 255;
        }
        Image {
            width,
            height,
            rgba8,
        }
    }

    /// The pixel at column `x`, row `y` (from the top).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.rgba8[i],
            self.rgba8[i + 1],
            self.rgba8[i + 2],
            self.rgba8[i + 3],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn black_is_opaque_and_pixels_are_row_major_from_the_top() {
        let mut im = Image::black(3, 2);
        assert_eq!(im.rgba8.len(), 3 * 2 * 4);
        assert_eq!(im.pixel(2, 1), [0, 0, 0, 255]);
        // Column 1 of row 1 is byte (1 * 3 + 1) * 4.
        im.rgba8[16] = 7;
        assert_eq!(im.pixel(1, 1), [7, 0, 0, 255]);
    }
}
