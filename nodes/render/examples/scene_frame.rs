//! One frame of the real scene through the room, to look at: the track's world mesh and the
//! car's nose and front wheels from the driver's eye, `metres_before_line` before the start
//! line on the centreline, at rest, wheels turned by `steer_deg`. Writes per projector
//! `<name>.png`, `views.png` (the channel views side by side, unwarped: the desk
//! preview) and `eye.png` (the screen rebuilt from the three outputs as seen from the eye).
//!
//! `cargo run --release -p rigsim-render --example scene_frame -- [out dir] [metres_before_line]
//! [steer_deg]` (defaults: a new temporary directory, 25 m, 0°); the room
//! rig/screen-f312-room.toml, the track tracks/default.toml, the car vehicles/f312.

use std::path::{Path, PathBuf};

use rigsim_render::bench::state_before_line;
use rigsim_render::frame_plan::FramePlan;
use rigsim_render::gpu::Renderer;
use rigsim_render::reconstruct::eye_view;
use rigsim_render::scene::{world, CarGeometry, SKY_LINEAR};
use rigsim_render::{frames, Calibration, Room};
use rigsim_track::Track;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = match args.next() {
        Some(d) => PathBuf::from(d),
        None => std::env::temp_dir().join(format!("rigsim-render-scene-{}", std::process::id())),
    };
    let before_m: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(25.0);
    let steer_deg: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(0.0);
    std::fs::create_dir_all(&out)?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let room = Room::load(&root.join("rig/screen-f312-room.toml"))?;
    let cal = Calibration::compute(&room).ok_or("a projector lights no screen")?;
    let track = Track::load(root.join("tracks/default.toml"))?;
    let car = CarGeometry::load(&root.join("vehicles/f312"))?;
    let plan = FramePlan::new(&cal, car, 0.0);

    let mut state = state_before_line(&track, before_m);
    state.corners[0].steer_rad = steer_deg.to_radians();
    state.corners[1].steer_rad = steer_deg.to_radians();
    let frame = plan.plan(&state, 0.0);

    let r0 = &cal.regions[0];
    let mut renderer = Renderer::new_headless(&cal, r0.width, r0.height)?;
    println!("adapter: {}", renderer.adapter_name());
    renderer.set_sky(SKY_LINEAR.map(f64::from));
    let world_mesh = world(&track);
    println!("world: {} triangles", world_mesh.triangles());
    let world_gpu = renderer.upload(&world_mesh);
    let car_gpu = renderer.upload(&frame.car_world);
    let outputs = renderer.frame(&[&world_gpu, &car_gpu], &frame.view_projections);
    frames::write_frame(&out, "", &cal, &outputs, &renderer.read_views())?;
    let eye = eye_view(&cal, &room, &outputs, cal.gamma, 1400, 400);
    frames::write_png(&eye, &out.join("eye.png"))?;
    println!("wrote {}", out.display());
    Ok(())
}
