//! Frames to files: an [`Image`] as an RGBA PNG, and the desk preview's panorama (the channel
//! views side by side, unwarped).

use std::path::Path;

use crate::calibration::Calibration;
use crate::image::Image;

/// Writes `image` as an 8-bit RGBA PNG. The codes are written as they are (for a projector
/// output or a view: the projector's γ-2.2 encoding, close to what a PNG viewer assumes).
pub fn write_png(image: &Image, path: &Path) -> std::io::Result<()> {
    let file = std::fs::File::create(path)?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), image.width, image.height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let io = |e: png::EncodingError| std::io::Error::other(format!("{}: {e}", path.display()));
    enc.write_header()
        .map_err(io)?
        .write_image_data(&image.rgba8)
        .map_err(io)
}

/// Writes one frame into `dir`: each projector's output as `<prefix><region id>.png` and the
/// views' panorama as `<prefix>views.png` (e.g. prefix `frame-0003-`, or empty).
pub fn write_frame(
    dir: &Path,
    prefix: &str,
    calibration: &Calibration,
    outputs: &[Image],
    views: &[Image],
) -> std::io::Result<()> {
    for (r, im) in calibration.regions.iter().zip(outputs) {
        write_png(im, &dir.join(format!("{prefix}{}.png", r.id)))?;
    }
    write_png(&panorama(views), &dir.join(format!("{prefix}views.png")))
}

/// The views side by side, left to right in the order given (the screen file's order: left,
/// centre, right), all of one height. The overlaps between channels appear twice: this is the
/// desk preview, not the screen.
pub fn panorama(views: &[Image]) -> Image {
    let height = views.first().map_or(0, |v| v.height);
    assert!(
        views.iter().all(|v| v.height == height),
        "views of one height"
    );
    let width = views.iter().map(|v| v.width).sum();
    let mut out = Image::black(width, height);
    let row_out = width as usize * 4;
    let mut x0 = 0;
    for v in views {
        let row_in = v.width as usize * 4;
        for y in 0..height as usize {
            let dst = y * row_out + x0;
            out.rgba8[dst..dst + row_in].copy_from_slice(&v.rgba8[y * row_in..(y + 1) * row_in]);
        }
        x0 += row_in;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filled(w: u32, h: u32, rgb: [u8; 3]) -> Image {
        let mut im = Image::black(w, h);
        for px in im.rgba8.chunks_exact_mut(4) {
            px[..3].copy_from_slice(&rgb);
        }
        im
    }

    #[test]
    fn panorama_puts_the_views_side_by_side() {
        let p = panorama(&[filled(2, 2, [1, 2, 3]), filled(3, 2, [4, 5, 6])]);
        assert_eq!((p.width, p.height), (5, 2));
        assert_eq!(p.pixel(1, 1), [1, 2, 3, 255]);
        assert_eq!(p.pixel(2, 0), [4, 5, 6, 255]);
        assert_eq!(p.pixel(4, 1), [4, 5, 6, 255]);
    }

    #[test]
    fn a_png_reads_back_byte_for_byte() {
        let mut im = filled(3, 2, [10, 20, 30]);
        im.rgba8[5] = 200; // pixel (1, 0), green
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        write_png(&im, &path).unwrap();
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (3, 2));
        assert_eq!(info.color_type, png::ColorType::Rgba);
        assert_eq!(&buf[..info.buffer_size()], &im.rgba8[..]);
    }
}
