//! What the driver sees, as meshes: the world built from the track file, and the car's nose and
//! front wheels seen from the eye.

pub mod mesh;

pub use mesh::{Mesh, Vertex};
