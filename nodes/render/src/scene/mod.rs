//! What the driver sees, as meshes: the world built from the track file, and the car's nose and
//! front wheels seen from the eye.

mod build;
pub mod car;
pub mod cockpit_file;
pub mod mesh;
pub mod world;

pub use car::car;
pub use cockpit_file::CarGeometry;
pub use mesh::{Mesh, Vertex};
pub use world::{world, SKY_LINEAR};
