//! Shared by the render tests: the thesis room's screen file.
#![allow(dead_code)]

use std::path::PathBuf;

use rigsim_render::Room;

/// rig/screen-f312-room.toml at the workspace root.
pub fn room_file() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../rig/screen-f312-room.toml")
}

pub fn room() -> Room {
    Room::load(&room_file()).unwrap_or_else(|e| panic!("{e}"))
}

/// Index of a projector by name.
pub fn index(room: &Room, name: &str) -> usize {
    room.projectors.iter().position(|p| p.name == name).unwrap()
}
