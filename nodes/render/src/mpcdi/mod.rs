//! VESA MPCDI (Multiple Projection Common Data Interchange) export and import, so a commercial
//! warper or a GPU vendor's warp-and-blend API can use the calibration.
//!
//! An MPCDI file is a zip archive holding `mpcdi.xml` and, per region (projector), a geometry
//! warp as PFM, an alpha (blend) map as PNG and, with black-level lift, a beta map as PNG.
//! Two profiles are written, MPCDI 1.0, level 3 (per-pixel warp) or 4 (with beta maps):
//! - `3d` (3D simulation): each region's `<frustum>` is the channel's view from the eye; the
//!   warp holds, per projector pixel, the normalised (u, v) of that view's rendered image to
//!   show there, u from the left, v from the *bottom* (third channel 0; NaN for pixels off the
//!   screen).
//! - `a3` (advanced 3D): the same frustums; the warp holds, per projector pixel, the 3-D point
//!   of the screen it lights, in metres, relative to the ideal eye point, x right, y up, z
//!   back towards the viewer (NaN off the screen).
//!
//! PFM rows run bottom to top; alpha maps are gamma-encoded (`gammaEmbedded`), beta maps
//! linear (`gammaEmbedded` 1). What each convention was checked against is in the README.

mod gray_png;
pub mod pfm;
mod read;
mod write;

pub use read::read;
pub use write::write;

/// Which MPCDI profile an archive uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    /// `3d`: 2-D warp into each region's frustum.
    Simulation3d,
    /// `a3`: 3-D screen points per projector pixel.
    Advanced3d,
}

impl Profile {
    /// The `profile` attribute's value.
    pub fn tag(self) -> &'static str {
        match self {
            Profile::Simulation3d => "3d",
            Profile::Advanced3d => "a3",
        }
    }
}

/// An archive could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum MpcdiError {
    /// The zip container.
    #[error("MPCDI zip: {0}")]
    Zip(String),
    /// mpcdi.xml or a map is malformed or misses something.
    #[error("MPCDI: {0}")]
    Format(String),
    /// Reading or writing the file.
    #[error("MPCDI file: {0}")]
    Io(#[from] std::io::Error),
}

/// What an archive holds besides the calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Archive {
    /// The profile.
    pub profile: Profile,
    /// The `date` attribute, as written.
    pub date: String,
    /// Per region, frustum, maps. For `3d` the regions' `points` are empty, for `a3` their
    /// `warp` is empty.
    pub calibration: crate::Calibration,
}
