//! Screen and projector geometry of the rig's projection room (pure: no GPU, no window, no bus),
//! the warp-and-blend pass on the CPU ([`warp_pass`]), and the wgpu renderer ([`gpu`], feature
//! `gpu`, on by default).
//!
//! The thesis's room (§2.2.4–2.2.5) projects the driver's view with three short-throw projectors
//! onto one curved screen; a commercial warper did the warping and blending there. This crate
//! computes it: for every projector pixel where its ray meets the screen and the direction
//! from the eye to that point ([`Room`]), each channel's asymmetric view frustum from the eye
//! ([`Frustum`]), the warp map from projector pixel to rendered-view coordinate ([`warp`]), the
//! blend (alpha) maps over the overlaps in linear light and optional black-level lift
//! ([`blend`]), and their export and import as VESA MPCDI ([`mpcdi`]).
//!
//! Frame everywhere: the rig frame, metres, x forward, y left, z up (ISO 8855-like), origin as
//! the screen file says (`rig/screen-f312-room.toml`: on the floor below the eye).

pub mod bench;
pub mod blend;
pub mod calibration;
pub mod camera;
pub mod cylinder;
pub mod error;
pub mod frame_plan;
pub mod frames;
pub mod frustum;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod image;
pub mod mpcdi;
#[cfg(feature = "node")]
pub mod node;
pub mod projector;
pub mod reconstruct;
pub mod room;
pub mod scene;
pub mod screen_file;
pub mod warp;
pub mod warp_pass;
#[cfg(feature = "window")]
pub mod window;

pub use calibration::{Calibration, Region};
pub use camera::Pose;
pub use cylinder::Cylinder;
pub use error::ScreenFileError;
pub use frustum::Frustum;
pub use image::Image;
pub use projector::{Mount, Projector};
pub use room::{BlendSettings, Room};
