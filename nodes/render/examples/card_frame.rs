//! Renders the bench's test card into every channel of a room and writes what comes out, to
//! look at: per projector `<name>_output.png` (warped and blended, 1280 × 800) and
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
    for (r, im) in cal.regions.iter().zip(&outputs) {
        frames::write_png(im, &out.join(format!("{}_output.png", r.id)))?;
    }
    frames::write_png(
        &frames::panorama(&renderer.read_views()),
        &out.join("views.png"),
    )?;
    println!("wrote {}", out.display());
    Ok(())
}
