//! Render timings: the CPU reference warp, the GPU warp pass and a whole frame of the track's
//! scene, for the thesis room.
//!
//! `cargo run --release -p rigsim-render --example bench_render -- [rounds]` (default 30;
//! the room rig/screen-f312-room.toml, tracks/default.toml 25 m before the line, the car
//! vehicles/f312; views at the projectors' resolution).

use std::path::Path;

use rigsim_render::bench::{self, BenchScene};
use rigsim_render::frame_plan::FramePlan;
use rigsim_render::scene::CarGeometry;
use rigsim_render::{Calibration, Room};
use rigsim_track::Track;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rounds: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(30);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let room = Room::load(&root.join("rig/screen-f312-room.toml"))?;
    let cal = Calibration::compute(&room).ok_or("a projector lights no screen")?;
    let track = Track::load(root.join("tracks/default.toml"))?;
    let plan = FramePlan::new(&cal, CarGeometry::load(&root.join("vehicles/f312"))?, 0.0);
    let scene = BenchScene::track(
        &track,
        &plan,
        25.0,
        "tracks/default.toml, 25 m before the line",
    );
    let r0 = &cal.regions[0];
    println!("{}", bench::run(&cal, &scene, r0.width, r0.height, rounds));
    Ok(())
}
