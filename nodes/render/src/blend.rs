//! Blend maps over the overlaps: per projector pixel, the share of the light it must give so
//! that, where several projectors light the same screen point, their shares add up to one.
//!
//! Computed in linear light (what adds up on the screen), then gamma-encoded for the 8-bit
//! alpha maps: the renderer multiplies the encoded signal by the encoded alpha, and the
//! projector's power-law response turns the product back into linear light × linear weight.
//!
//! Weights: each projector's raw weight at a screen point is a smoothstep of its distance from
//! its nearer side edge (in its own pixels) over the ramp width; a projector's share is its raw
//! weight over the sum of the raw weights of all projectors lighting that point. So the shares
//! sum to one by construction, fall to zero at each image's side edge (no visible seam where
//! one image ends), and ramp smoothly across the overlap. The rig's overlaps are side by side,
//! so top and bottom edges do not ramp.

use crate::room::Room;
use crate::warp::ScreenPoints;

/// 0 at t ≤ 0, 1 at t ≥ 1, smooth (C1) between.
pub fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Raw (unnormalised) weight of projector `k` at continuous framebuffer column `x`.
fn raw_weight(room: &Room, k: usize, x: f64) -> f64 {
    let p = &room.projectors[k];
    let ramp = room.blend.ramp_width_image_fraction * f64::from(p.width);
    smoothstep(p.side_edge_distance(x) / ramp)
}

/// Linear-light blend weight of projector `k` at each of its pixels (0 off the screen).
pub fn linear_weights(room: &Room, k: usize, points: &ScreenPoints) -> Vec<f64> {
    let mut out = Vec::with_capacity(points.points.len());
    for j in 0..points.height {
        for i in 0..points.width {
            out.push(match points.at(i, j) {
                None => 0.0,
                Some(p) => {
                    let own = raw_weight(room, k, f64::from(i) + 0.5);
                    let mut sum = 0.0;
                    for (m, x, _) in room.covering(&p) {
                        sum += if m == k { own } else { raw_weight(room, m, x) };
                    }
                    // The pixel's own weight is > 0 (its centre is ≥ 0.5 px from an edge), so
                    // the sum is too.
                    own / sum
                }
            });
        }
    }
    out
}

/// Number of projectors lighting each pixel's screen point (0 off the screen).
pub fn coverage_counts(room: &Room, points: &ScreenPoints) -> Vec<u8> {
    points
        .points
        .iter()
        .map(|p| p.map_or(0, |p| room.covering(&p).len().min(255) as u8))
        .collect()
}

/// Black-level lift in linear light (fraction of white) per pixel of projector `k`: where
/// fewer projectors overlap than the most anywhere on the screen (`n_max`), the screen's black
/// is darker; each projector lighting such a point adds its blend share of the missing black,
/// `alpha · black · (n_max − n)`, so the black is even across the screen.
pub fn black_lift(room: &Room, alpha_linear: &[f64], counts: &[u8], n_max: u8) -> Vec<f64> {
    alpha_linear
        .iter()
        .zip(counts)
        .map(|(&a, &n)| {
            if n == 0 {
                0.0
            } else {
                a * room.blend.black_level_fraction * f64::from(n_max.saturating_sub(n))
            }
        })
        .collect()
}

/// Largest code of a map with `bits` bits per value (8 or 16).
pub fn max_code(bits: u8) -> f64 {
    f64::from((1u32 << bits) - 1)
}

/// Linear value in [0, 1] → code with a power-law gamma: round(max · v^(1/γ)), max = 2^bits − 1.
pub fn encode(v: f64, gamma: f64, bits: u8) -> u16 {
    (max_code(bits) * v.clamp(0.0, 1.0).powf(1.0 / gamma)).round() as u16
}

/// Code → linear value: (c/max)^γ.
pub fn decode(c: u16, gamma: f64, bits: u8) -> f64 {
    (f64::from(c) / max_code(bits)).powf(gamma)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothstep_ends_and_symmetry() {
        assert_eq!(smoothstep(-1.0), 0.0);
        assert_eq!(smoothstep(0.0), 0.0);
        assert_eq!(smoothstep(1.0), 1.0);
        assert_eq!(smoothstep(2.0), 1.0);
        assert!((smoothstep(0.5) - 0.5).abs() < 1e-15);
        for t in [0.1, 0.3, 0.77] {
            assert!((smoothstep(t) + smoothstep(1.0 - t) - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn gamma_codes() {
        // By hand: 0.5^(1/2.2) = 0.729740 → 255·0.729740 = 186.08 → 186;
        // 65535·0.729740 = 47823.5 (to 0.1) → 47823 or 47824.
        assert_eq!(encode(0.5, 2.2, 8), 186);
        assert!((47823..=47824).contains(&encode(0.5, 2.2, 16)));
        assert_eq!(encode(0.0, 2.2, 8), 0);
        assert_eq!(encode(1.0, 2.2, 8), 255);
        assert_eq!(encode(1.0, 2.2, 16), 65535);
        assert!((decode(255, 2.2, 8) - 1.0).abs() < 1e-15);
        assert_eq!(decode(0, 2.2, 16), 0.0);
    }
}
