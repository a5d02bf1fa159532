//! The warp-and-blend pass on the CPU: the reference the GPU pass (`gpu::warp`) is checked
//! against (issue 20 §3), and a fallback where no GPU is at hand.
//!
//! # The pass (the GPU shader `gpu/warp.wgsl` does the same)
//!
//! For each projector pixel `i` (row-major from the top) of a [`Region`]:
//!
//! 1. `(u, v) = region.warp[i]`. If either is NaN (the pixel lights no screen) the output is
//!    black: `(0, 0, 0, 255)`.
//! 2. The view (`W × H` texels, 8-bit codes `c`) is sampled **bilinearly at texel coordinates
//!    `(u·W − 0.5, v·H − 0.5)`** (texel centres at half-integers, as a GPU's linear sampler
//!    with normalised coordinates does): the four texels around it weighted by the fractional
//!    parts, indices clamped to the image (**clamp to edge**). The result `s` is in code units
//!    (0–255), per R, G, B.
//! 3. `a = region.alpha[i] / (2^bit_depth − 1)`, the blend weight as stored (gamma-encoded).
//! 4. Output code = `round(a · s)` (to nearest, halves up), alpha channel 255.
//! 5. With black-level lift (`region.beta`, linear), where `β = region.beta[i] / (2^bit_depth
//!    − 1)` is above 0, step 4 is instead: the content in light `(a · s / 255)^γ` (= weight ·
//!    view in light), the drive `d = β + (1 − β) · (a · s / 255)^γ` and the code
//!    `round(255 · d^(1/γ))`, in f32. Black is lifted by β in light, white stays full (no code
//!    above 255). Pixels with β = 0 (where the most projectors overlap) take step 4 exactly.
//!
//! # Why codes times encoded alpha is right
//!
//! The views are rendered into an 8-bit **Unorm** target whose codes are already in the
//! projector's power-law encoding: the view shader writes `linear^(1/γ)` with γ =
//! [`Calibration::gamma`](crate::Calibration::gamma) (2.2), and the projector decodes
//! `code^γ`. The alpha maps carry `w^(1/γ)` with the same γ (MPCDI `gammaEmbedded`). So
//! `code · alpha = linear^(1/γ) · w^(1/γ) = (linear · w)^(1/γ) = encode(linear · w)`: the
//! projector emits `linear · w`, and overlapping projectors' weights sum to one in light. This
//! holds only for a pure power law: an sRGB target (linear segment near black, decoded by the
//! sampler before filtering) would make the product differ from `encode(linear · w)` near black
//! and would need a decode–multiply–encode per pixel; with a Unorm target in the projector's
//! own encoding the pass is one multiply. (Bilinear filtering then interpolates encoded values,
//! as commercial warpers do; the view is rendered at about the projector's resolution, so the
//! difference from filtering in light is small.)
//!
//! # Black-level lift
//!
//! A projector's black is not black (`black_level_fraction` of white, 0.2 % assumed for the
//! room's), so overlaps, lit by two, are greyer in a dark scene than the rest. The beta map
//! (`blend::black_lift`) raises every other pixel's black to the overlaps' in light. It must
//! be added in light, so the lifted pixels decode, add and re-encode (one power each way);
//! the room has it off (`black_level_lift = false`), where the pass is step 4 alone.

use rayon::prelude::*;

use crate::blend::max_code;
use crate::calibration::Region;
use crate::image::Image;

/// Warps and blends a channel's rendered `view` for `region`'s projector: a
/// `region.width × region.height` image (see the module doc for the exact pass). `bit_depth` is
/// the alpha and beta maps' ([`Calibration::bit_depth`](crate::Calibration::bit_depth)),
/// `gamma` the one embedded in the alpha map ([`Calibration::gamma`](crate::Calibration::gamma)).
/// Rows run in parallel (rayon).
pub fn warp_blend_cpu(view: &Image, region: &Region, bit_depth: u8, gamma: f64) -> Image {
    let mut out = Image::black(region.width, region.height);
    warp_blend_cpu_into(view, region, bit_depth, gamma, &mut out);
    out
}

/// [`warp_blend_cpu`] into an image of the region's size that a frame loop keeps (every pixel
/// is written, so its old content does not matter).
pub fn warp_blend_cpu_into(
    view: &Image,
    region: &Region,
    bit_depth: u8,
    gamma: f64,
    out: &mut Image,
) {
    CpuWarp::new(region, bit_depth, gamma, view.width, view.height).apply(view, out);
}

/// A region's pass prepared for views of one size, for a frame loop: per projector pixel the
/// view texel of the top-left tap, whether the right and lower taps step away from it (not at
/// a clamped edge), the fractional weights and the alpha factor. The maps are static, so all
/// the address arithmetic is done once and a frame only fetches and blends; the results are
/// those of [`warp_blend_cpu`] bit for bit (the same operations, in the same order).
#[derive(Debug, Clone)]
pub struct CpuWarp {
    width: u32,
    height: u32,
    view_width: u32,
    view_height: u32,
    taps: Vec<Tap>,
    /// Black-level lift, when the region has a beta map.
    lift: Option<Lift>,
}

/// Step 5 of the pass: β per pixel (linear, 0–1), and the map's γ.
#[derive(Debug, Clone)]
struct Lift {
    beta: Vec<f32>,
    gamma: f32,
    inv_gamma: f32,
}

/// One projector pixel's taps. Off the screen: alpha 0 (the output is then round(0) = 0,
/// black).
#[derive(Debug, Clone, Copy)]
struct Tap {
    /// Texel index of (xa, ya), with [`STEP_X`] and [`STEP_Y`] set where xb = xa + 1 and
    /// yb = ya + 1.
    index: u32,
    fx: f32,
    fy: f32,
    alpha: f32,
}

const STEP_X: u32 = 1 << 31;
const STEP_Y: u32 = 1 << 30;

impl CpuWarp {
    /// Prepares `region` (alpha and beta codes of `bit_depth` bits, alpha encoded with `gamma`)
    /// for views of `view_width × view_height` (fewer than 2^30 texels).
    pub fn new(
        region: &Region,
        bit_depth: u8,
        gamma: f64,
        view_width: u32,
        view_height: u32,
    ) -> CpuWarp {
        let n = region.width as usize * region.height as usize;
        assert_eq!(region.warp.len(), n, "warp map size");
        assert_eq!(region.alpha.len(), n, "alpha map size");
        assert!(
            u64::from(view_width) * u64::from(view_height) < 1 << 30,
            "view size"
        );
        let scale = 1.0 / max_code(bit_depth) as f32;
        let taps = region
            .warp
            .par_iter()
            .zip(&region.alpha)
            .map(|(&[u, v], &a)| {
                if u.is_nan() || v.is_nan() {
                    return Tap {
                        index: 0,
                        fx: 0.0,
                        fy: 0.0,
                        alpha: 0.0,
                    };
                }
                let (xa, xb, fx) = taps_1d(u, view_width);
                let (ya, yb, fy) = taps_1d(v, view_height);
                let mut index = ya * view_width + xa;
                if xb > xa {
                    index |= STEP_X;
                }
                if yb > ya {
                    index |= STEP_Y;
                }
                Tap {
                    index,
                    fx,
                    fy,
                    alpha: f32::from(a) * scale,
                }
            })
            .collect();
        let lift = region.beta.as_ref().map(|beta| {
            assert_eq!(beta.len(), n, "beta map size");
            Lift {
                beta: beta.iter().map(|&b| f32::from(b) * scale).collect(),
                gamma: gamma as f32,
                inv_gamma: (1.0 / gamma) as f32,
            }
        });
        CpuWarp {
            width: region.width,
            height: region.height,
            view_width,
            view_height,
            taps,
            lift,
        }
    }

    /// The pass over `view` (of the size prepared for) into `out` (the region's size).
    pub fn apply(&self, view: &Image, out: &mut Image) {
        assert_eq!(
            (view.width, view.height),
            (self.view_width, self.view_height),
            "view size"
        );
        assert_eq!(
            view.rgba8.len(),
            view.width as usize * view.height as usize * 4
        );
        assert_eq!(
            (out.width, out.height),
            (self.width, self.height),
            "output size"
        );
        let texels = view.rgba8.as_chunks::<4>().0;
        let stride = self.view_width as usize;
        let w = self.width as usize;
        let lift = self.lift.as_ref();
        out.rgba8
            .par_chunks_exact_mut(w * 4)
            .zip(self.taps.par_chunks_exact(w))
            .enumerate()
            .for_each(|(y, (row, taps))| {
                for (x, (px, t)) in row.as_chunks_mut::<4>().0.iter_mut().zip(taps).enumerate() {
                    let i00 = (t.index & !(STEP_X | STEP_Y)) as usize;
                    let i10 = i00 + usize::from(t.index & STEP_X != 0);
                    let i01 = i00 + if t.index & STEP_Y != 0 { stride } else { 0 };
                    let i11 = i01 + (i10 - i00);
                    let s = blend_taps(
                        [texels[i00], texels[i10], texels[i01], texels[i11]],
                        t.fx,
                        t.fy,
                    );
                    if let Some(l) = lift {
                        let beta = l.beta[y * w + x];
                        if beta > 0.0 {
                            *px = lifted(s, t.alpha, beta, l);
                            continue;
                        }
                    }
                    // alpha · s ≥ 0, so the cast truncates to the floor (and saturates at 255).
                    *px = [
                        (t.alpha * s[0] + 0.5) as u8,
                        (t.alpha * s[1] + 0.5) as u8,
                        (t.alpha * s[2] + 0.5) as u8,
                        255,
                    ];
                }
            });
    }
}

/// Step 5: the lifted codes of sample `s` (0–255) at alpha `a` and lift `beta` (0–1).
#[inline]
fn lifted(s: [f32; 3], a: f32, beta: f32, l: &Lift) -> [u8; 4] {
    let code = |s: f32| {
        let drive = beta + (1.0 - beta) * (a * s / 255.0).powf(l.gamma);
        // drive ∈ [β, 1], so the cast truncates a positive number (and saturates at 255).
        (255.0 * drive.powf(l.inv_gamma) + 0.5) as u8
    };
    [code(s[0]), code(s[1]), code(s[2]), 255]
}

/// Bilinear sample of `view`'s R, G, B codes at normalised `(u, v)` (texel coordinates
/// `(u·W − 0.5, v·H − 0.5)`, clamp to edge), in code units 0–255.
pub fn sample_bilinear(view: &Image, u: f32, v: f32) -> [f32; 3] {
    let (xa, xb, fx) = taps_1d(u, view.width);
    let (ya, yb, fy) = taps_1d(v, view.height);
    let t = |x: u32, y: u32| {
        let i = (y as usize * view.width as usize + x as usize) * 4;
        [
            view.rgba8[i],
            view.rgba8[i + 1],
            view.rgba8[i + 2],
            view.rgba8[i + 3],
        ]
    };
    blend_taps([t(xa, ya), t(xb, ya), t(xa, yb), t(xb, yb)], fx, fy)
}

/// Along one axis of `n` texels, at normalised coordinate `t`: the two texels (clamped to the
/// image) and the weight of the second. The texel coordinate `t·n − 0.5` is first clamped to
/// [−1, n] (beyond that both texels clamp to the same edge texel, so nothing changes), which
/// makes it non-negative after adding 1, so a cast truncates it to the floor.
fn taps_1d(t: f32, n: u32) -> (u32, u32, f32) {
    let s = (t * n as f32 - 0.5).clamp(-1.0, n as f32);
    let i0 = (s + 1.0) as i64 - 1;
    let f = s - i0 as f32;
    let max = i64::from(n) - 1;
    (i0.clamp(0, max) as u32, (i0 + 1).clamp(0, max) as u32, f)
}

/// The four taps (x0y0, x1y0, x0y1, x1y1) blended with weights `fx`, `fy`: R, G, B, 0–255.
#[inline]
fn blend_taps(t: [[u8; 4]; 4], fx: f32, fy: f32) -> [f32; 3] {
    let mut s = [0.0f32; 3];
    for (c, sc) in s.iter_mut().enumerate() {
        let (a, b) = (f32::from(t[0][c]), f32::from(t[1][c]));
        let top = a + (b - a) * fx;
        let (a, b) = (f32::from(t[2][c]), f32::from(t[3][c]));
        let bottom = a + (b - a) * fx;
        *sc = top + (bottom - top) * fy;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::encode;
    use crate::frustum::Frustum;

    /// A `w × h` region whose every pixel has warp `uv` and alpha code `alpha`.
    fn region(w: u32, h: u32, uv: [f32; 2], alpha: u16) -> Region {
        let n = (w * h) as usize;
        Region {
            id: "test".into(),
            width: w,
            height: h,
            frustum: Frustum {
                yaw_deg: 0.0,
                pitch_deg: 0.0,
                roll_deg: 0.0,
                left_deg: -30.0,
                right_deg: 30.0,
                up_deg: 20.0,
                down_deg: -20.0,
            },
            warp: vec![uv; n],
            points: vec![[0.0; 3]; n],
            alpha: vec![alpha; n],
            beta: None,
        }
    }

    fn uniform(w: u32, h: u32, code: u8) -> Image {
        let mut im = Image::black(w, h);
        for px in im.rgba8.chunks_exact_mut(4) {
            px[..3].copy_from_slice(&[code; 3]);
        }
        im
    }

    #[test]
    fn uniform_view_times_half_weight_in_light() {
        // Weight 0.5 in light, 16-bit, γ 2.2: 0.5^(1/2.2) = 0.729740, · 65535 = 47823.5 → 47824.
        let a = encode(0.5, 2.2, 16);
        assert_eq!(a, 47824);
        let out = warp_blend_cpu(&uniform(8, 4, 200), &region(3, 2, [0.3, 0.6], a), 16, 2.2);
        // 200 · 47824 / 65535 = 145.95 → 146, on every pixel; the projector then emits
        // (146/255)^2.2 ≈ 0.293 ≈ 0.5 · (200/255)^2.2 = 0.293 of full light.
        for y in 0..2 {
            for x in 0..3 {
                assert_eq!(out.pixel(x, y), [146, 146, 146, 255]);
            }
        }
    }

    #[test]
    fn off_screen_pixels_are_black() {
        let mut r = region(2, 1, [0.5, 0.5], 65535);
        r.warp[1] = [f32::NAN, f32::NAN];
        let out = warp_blend_cpu(&uniform(4, 4, 90), &r, 16, 2.2);
        assert_eq!(out.pixel(0, 0), [90, 90, 90, 255]);
        assert_eq!(out.pixel(1, 0), [0, 0, 0, 255]);
        // Into a kept image: every pixel is written, the off-screen one black again.
        let mut kept = uniform(2, 1, 77);
        warp_blend_cpu_into(&uniform(4, 4, 90), &r, 16, 2.2, &mut kept);
        assert_eq!(kept, out);
    }

    /// A 4 × 2 view: red ramps along x (0, 100, 200, 250), green along y (0, 80), blue 0.
    fn ramp() -> Image {
        let mut im = Image::black(4, 2);
        for y in 0..2 {
            for x in 0..4 {
                let i = (y * 4 + x) * 4;
                im.rgba8[i] = [0, 100, 200, 250][x];
                im.rgba8[i + 1] = [0, 80][y];
            }
        }
        im
    }

    #[test]
    fn ramp_is_interpolated_between_texel_centres() {
        // u = 0.4375: x = 0.4375 · 4 − 0.5 = 1.25, a quarter from texel 1 (100) to 2 (200):
        // 125. v = 0.5: y = 0.5 · 2 − 0.5 = 0.5, halfway from row 0 (0) to row 1 (80): 40.
        let out = warp_blend_cpu(&ramp(), &region(1, 1, [0.4375, 0.5], 65535), 16, 2.2);
        assert_eq!(out.pixel(0, 0), [125, 40, 0, 255]);
        // Halved alpha code at 8 bits: 128/255 · (125, 40) = (62.75, 20.08) → (63, 20).
        let out = warp_blend_cpu(&ramp(), &region(1, 1, [0.4375, 0.5], 128), 8, 2.2);
        assert_eq!(out.pixel(0, 0), [63, 20, 0, 255]);
    }

    #[test]
    fn samples_beyond_the_edge_clamp_to_the_edge_texels() {
        // u = 0.99: x = 3.46, between texel 3 and a clamped texel 3: 250. v = 0.1: y = −0.3,
        // between a clamped row 0 and row 0: 0. u = 0.05: x = −0.3 → texel 0: 0; v = 0.95:
        // y = 1.4 → row 1: 80.
        let out = warp_blend_cpu(&ramp(), &region(1, 1, [0.99, 0.1], 65535), 16, 2.2);
        assert_eq!(out.pixel(0, 0), [250, 0, 0, 255]);
        let out = warp_blend_cpu(&ramp(), &region(1, 1, [0.05, 0.95], 65535), 16, 2.2);
        assert_eq!(out.pixel(0, 0), [0, 80, 0, 255]);
    }

    #[test]
    fn black_level_lift_adds_beta_in_light_and_keeps_white() {
        // β = 0.2 % of white (the room file's black_level_fraction), 16 bits: code
        // round(0.002 · 65535) = 131, β = 131/65535. Full alpha, γ 2.2. By hand (calculator):
        // view 0 → 255 · β^(1/2.2) = 15.12 → 15; view 20 → 255 · (β + (1 − β)(20/255)^2.2)^(1/2.2)
        // = 24.33 → 24; view 200 → 200.13 → 200; view 255 → 255 (white kept).
        for (view, want) in [(0u8, 15u8), (20, 24), (200, 200), (255, 255)] {
            let mut r = region(2, 1, [0.5, 0.5], 65535);
            r.beta = Some(vec![131, 0]);
            let out = warp_blend_cpu(&uniform(4, 4, view), &r, 16, 2.2);
            assert_eq!(out.pixel(0, 0), [want, want, want, 255], "view {view}");
            // β = 0: the plain pass, the view's code itself.
            assert_eq!(out.pixel(1, 0), [view, view, view, 255], "view {view}, β 0");
        }
        // Off the screen stays black: alpha 0 there and β 0 (black_lift is 0 where n = 0).
        let mut r = region(1, 1, [f32::NAN, f32::NAN], 0);
        r.beta = Some(vec![0]);
        assert_eq!(
            warp_blend_cpu(&uniform(4, 4, 90), &r, 16, 2.2).pixel(0, 0),
            [0, 0, 0, 255]
        );
    }
}
