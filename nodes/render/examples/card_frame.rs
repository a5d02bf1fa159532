//! Renders the bench's test card into every channel of a room and writes what comes out, to
//! look at: per projector `<name>.png` (warped and blended, 1280 × 800) and
//! `views.png` (the channel views side by side, unwarped: the desk preview).
//!
//! `cargo run -p rigsim-render --example card_frame -- [screen file] [out dir]`
//! (defaults: rig/screen-f312-room.toml and a new temporary directory). Needs a Vulkan adapter.

mod args;

use nalgebra::Matrix4;
use rigsim_render::{bench, frames, gpu::Renderer};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (cal, out) = args::calibration_and_out_dir("card")?;
    let r0 = &cal.regions[0];
    let renderer = Renderer::new_headless(&cal, r0.width, r0.height)?;
    println!("adapter: {}", renderer.adapter_name());
    let card = renderer.upload(&bench::test_card(32, 20));
    let outputs = renderer.frame(&[&card], &vec![Matrix4::identity(); cal.regions.len()]);
    frames::write_frame(&out, "", &cal, &outputs, &renderer.read_views())?;
    println!("wrote {}", out.display());
    Ok(())
}
