//! The screen as the driver sees it, rebuilt from the projectors' output frames: what the room
//! would show, for looking at a frame before a projector is switched on (issue 20 §3).
//!
//! For each direction of a panorama from the eye (azimuth across the field of view, left at the
//! image's left; elevation from the screen's lower to its upper edge, straight ahead), the screen
//! point there, and the sum over the projectors lighting it of their output frames at that
//! point, in linear light: each frame is decoded with the projectors' power-law gamma,
//! interpolated bilinearly between pixel centres, summed, and encoded again with the same gamma.
//! Where the screen is not (or no projector lights it) the panorama is black.

use nalgebra::Vector3;

use crate::calibration::Calibration;
use crate::image::Image;
use crate::room::Room;

/// The panorama (`width` × `height` px) of the screen seen from the eye, from one output frame
/// per projector (in the calibration's order, each at its projector's resolution, encoded with
/// `gamma`: light = (code/255)^gamma). Alpha is 255.
pub fn eye_view(
    cal: &Calibration,
    room: &Room,
    outputs: &[Image],
    gamma: f64,
    width: u32,
    height: u32,
) -> Image {
    assert_eq!(
        outputs.len(),
        cal.regions.len(),
        "one output frame per projector"
    );
    for (o, r) in outputs.iter().zip(&cal.regions) {
        assert_eq!(
            (o.width, o.height),
            (r.width, r.height),
            "{}: frame size",
            r.id
        );
    }
    let decode: Vec<f64> = (0..=255)
        .map(|c| (f64::from(c) / 255.0).powf(gamma))
        .collect();
    let elevation = |z: f64| {
        let p = room.field_point(0.0, z)?;
        let d = p - room.eye;
        Some(d.z.atan2(d.xy().norm()))
    };
    let (Some(el_bottom), Some(el_top)) = (
        elevation(room.screen.z_bottom),
        elevation(room.screen.z_top),
    ) else {
        return Image::black(width, height);
    };
    let mut im = Image::black(width, height);
    for j in 0..height {
        let el = el_top - (el_top - el_bottom) * (f64::from(j) + 0.5) / f64::from(height);
        for i in 0..width {
            let az = 0.5 * room.field_of_view
                - room.field_of_view * (f64::from(i) + 0.5) / f64::from(width);
            let a = room.screen.azimuth_centre + az;
            let dir = Vector3::new(el.cos() * a.cos(), el.cos() * a.sin(), el.sin());
            let Some(p) = room.screen.hit_screen(&room.eye, &dir) else {
                continue;
            };
            let mut light = [0.0; 3];
            for (k, x, y) in room.covering(&p) {
                let s = sample_linear(&outputs[k], x, y, &decode);
                for (l, v) in light.iter_mut().zip(s) {
                    *l += v;
                }
            }
            let at = ((j * width + i) * 4) as usize;
            for (out, l) in im.rgba8[at..at + 3].iter_mut().zip(light) {
                *out = (255.0 * l.clamp(0.0, 1.0).powf(1.0 / gamma)).round() as u8;
            }
        }
    }
    im
}

/// Bilinear interpolation in linear light at continuous framebuffer coordinates (pixel
/// centres at +0.5; clamped to the edge pixels).
fn sample_linear(im: &Image, x: f64, y: f64, decode: &[f64]) -> [f64; 3] {
    let fx = (x - 0.5).clamp(0.0, f64::from(im.width - 1));
    let fy = (y - 0.5).clamp(0.0, f64::from(im.height - 1));
    let (i0, j0) = (fx.floor() as u32, fy.floor() as u32);
    let (i1, j1) = ((i0 + 1).min(im.width - 1), (j0 + 1).min(im.height - 1));
    let (tx, ty) = (fx - f64::from(i0), fy - f64::from(j0));
    let mut out = [0.0; 3];
    for (i, j, w) in [
        (i0, j0, (1.0 - tx) * (1.0 - ty)),
        (i1, j0, tx * (1.0 - ty)),
        (i0, j1, (1.0 - tx) * ty),
        (i1, j1, tx * ty),
    ] {
        let px = im.pixel(i, j);
        for c in 0..3 {
            out[c] += w * decode[px[c] as usize];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_in_linear_light() {
        // Hand: two pixels, codes 0 and 255, gamma 2.2: halfway between their centres the
        // light is (0 + 1)/2 = 0.5 (not the code 127.5 decoded, which is 0.218).
        let mut im = Image::black(2, 1);
        im.rgba8[4..7].copy_from_slice(&[255, 255, 255]);
        let decode: Vec<f64> = (0..=255)
            .map(|c| (f64::from(c) / 255.0).powf(2.2))
            .collect();
        let s = sample_linear(&im, 1.0, 0.5, &decode);
        assert!((s[0] - 0.5).abs() < 1e-12);
        // At a pixel centre, that pixel exactly.
        assert!(sample_linear(&im, 1.5, 0.5, &decode)[1] == 1.0);
    }
}
