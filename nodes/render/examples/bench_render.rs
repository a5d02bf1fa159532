//! Render timings: the CPU reference warp, the GPU warp pass and a whole frame, for a room.
//!
//! `cargo run --release -p rigsim-render --example bench_render -- [screen file] [rounds]`
//! (defaults: rig/screen-f312-room.toml, 30 rounds; views at the projectors' resolution).

use std::path::PathBuf;

use rigsim_render::{bench, Calibration, Room};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let file = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "rig/screen-f312-room.toml".into()),
    );
    let rounds: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(30);
    let room = Room::load(&file)?;
    let cal = Calibration::compute(&room).ok_or("a projector lights no screen")?;
    let r0 = &cal.regions[0];
    println!("{}", bench::run(&cal, r0.width, r0.height, rounds));
    Ok(())
}
