//! Track description, road surface queries and lap distance.
//!
//! A track is a TOML file (`tracks/*.toml`, format in [`file_format`]): a centreline from
//! segments (straights, arcs, clothoids; radii signed, positive = left) or points, width,
//! elevation and banking profiles, kerbs and an optional seeded roughness. [`Track::load`]
//! checks it and pre-samples the centreline; the run-time queries [`Track::road_at`],
//! [`Track::road_at_hinted`] and [`Track::project`] are allocation-free and O(1) with a hint
//! (O(1) grid cell otherwise). [`LapTimer`] counts laps from lap distance and sim time.
//!
//! World frame: x east, y north, z up (ISO 8855 earth-fixed axes); headings rad CCW from +x.

mod centreline;
pub mod error;
pub mod file_format;
pub mod geometry;
mod grid;
pub mod lap_timer;
mod loader;
pub mod profile;
mod surface;
mod track;

pub use error::TrackError;
pub use lap_timer::LapTimer;
pub use loader::{CLOSE_TOL_M, CLOSE_TOL_RAD, MIN_CLOSING_RADIUS_M};
pub use surface::Kerb;
pub use track::{Closure, RoadSample, SegmentInfo, Track, TrackPosition};
