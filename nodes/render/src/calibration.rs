//! Everything the warper needs, per channel: the calibration that `mpcdi` exports and imports.

use nalgebra::Point3;

use crate::blend;
use crate::frustum::Frustum;
use crate::room::Room;
use crate::warp::{channel_frustum, ScreenPoints, WarpMap};

/// One channel: one projector and its view from the eye (an MPCDI region).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Region id (the projector's name).
    pub id: String,
    /// Projector resolution (px).
    pub width: u32,
    /// (px)
    pub height: u32,
    /// The channel's view frustum from the eye.
    pub frustum: Frustum,
    /// Warp, row-major from the top row: (u, v) into the rendered view, NaN off the screen.
    pub warp: Vec<[f32; 2]>,
    /// Screen point of each pixel relative to the eye, in the rig frame axes (m), NaN off the
    /// screen (the advanced-3D profile's warp).
    pub points: Vec<[f32; 3]>,
    /// Alpha map, gamma-encoded (see `Calibration::gamma`) with `Calibration::bit_depth` bits,
    /// row-major from the top row.
    pub alpha: Vec<u16>,
    /// Black-level lift when enabled: linear codes (gamma 1, not `Calibration::gamma`) with
    /// `Calibration::bit_depth` bits, row-major from the top row.
    pub beta: Option<Vec<u16>>,
}

/// The whole room's calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The eye in the rig frame (m): the origin of `Region::points` (MPCDI `idealEyePoint`).
    pub eye: Point3<f64>,
    /// Gamma embedded in the alpha maps (beta maps are linear).
    pub gamma: f64,
    /// Bits per value of the alpha and beta maps (8 or 16).
    pub bit_depth: u8,
    /// One per projector, in the screen file's order.
    pub regions: Vec<Region>,
}

impl Calibration {
    /// Computes every channel's frustum, warp, points, alpha and (if enabled) beta.
    /// `None` if a projector lights no screen at all.
    pub fn compute(room: &Room) -> Option<Calibration> {
        let gamma = room.blend.gamma;
        let bits = room.blend.bit_depth;
        let traced: Vec<ScreenPoints> = (0..room.projectors.len())
            .map(|k| ScreenPoints::trace(room, k))
            .collect();
        let counts: Vec<Vec<u8>> = traced
            .iter()
            .map(|t| blend::coverage_counts(room, t))
            .collect();
        let n_max = counts.iter().flatten().copied().max().unwrap_or(0);
        let mut regions = Vec::new();
        for (k, points) in traced.iter().enumerate() {
            let frustum = channel_frustum(room, points)?;
            let warp = WarpMap::compute(room, points, &frustum).uv;
            let alpha_lin = blend::linear_weights(room, k, points);
            let alpha = alpha_lin
                .iter()
                .map(|&a| blend::encode(a, gamma, bits))
                .collect();
            let beta = room.blend.black_level_lift.then(|| {
                // Linear codes (gamma 1): MPCDI consumers read beta maps as linear
                // (Unreal nDisplay loads them at gamma 1; the reference writer gives them no
                // gammaEmbedded).
                blend::black_lift(room, &alpha_lin, &counts[k], n_max)
                    .into_iter()
                    .map(|b| blend::encode(b, 1.0, bits))
                    .collect()
            });
            let rel = points
                .points
                .iter()
                .map(|p| match p {
                    Some(p) => {
                        let d = p - room.eye;
                        [d.x as f32, d.y as f32, d.z as f32]
                    }
                    None => [f32::NAN; 3],
                })
                .collect();
            let pr = &room.projectors[k];
            regions.push(Region {
                id: pr.name.clone(),
                width: pr.width,
                height: pr.height,
                frustum,
                warp,
                points: rel,
                alpha,
                beta,
            });
        }
        Some(Calibration {
            eye: room.eye,
            gamma,
            bit_depth: bits,
            regions,
        })
    }
}
