//! The examples' arguments: `[screen file] [out dir]`.

use std::path::PathBuf;

use rigsim_render::{Calibration, Room};

/// The room's calibration from the screen file (default rig/screen-f312-room.toml) and the
/// output directory (default a new temporary one named after `name`), created.
pub fn calibration_and_out_dir(
    name: &str,
) -> Result<(Calibration, PathBuf), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let file = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "rig/screen-f312-room.toml".into()),
    );
    let out = match args.next() {
        Some(d) => PathBuf::from(d),
        None => std::env::temp_dir().join(format!("rigsim-render-{name}-{}", std::process::id())),
    };
    std::fs::create_dir_all(&out)?;
    let room = Room::load(&file)?;
    let cal = Calibration::compute(&room).ok_or("a projector lights no screen")?;
    Ok((cal, out))
}
