//! Windows for the renderer (feature `window`, winit on X11): one borderless fullscreen window
//! per projector, each on its monitor ([`outputs`] decides which), and the desk preview, an
//! ordinary window showing the unwarped channel views side by side. The pure library stays
//! free of windows; the render node drives these (`node::windowed`).

pub mod blit;
pub mod monitors;
pub mod outputs;
pub mod surface;

pub use blit::{panorama_layout, Blit, Rect};
pub use outputs::{assign, parse_outputs, Explicit, Monitor, OutputsError, Projector};
pub use surface::{choose_format, Acquired, WindowSurface};
