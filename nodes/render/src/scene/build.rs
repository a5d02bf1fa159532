//! Small mesh-building steps shared by the world and the car: faces oriented by an outward
//! normal, with a fixed light baked into the vertex colours (the renderer draws unlit colours).

use nalgebra::{Point3, Vector3};

use super::mesh::{Mesh, Vertex};

/// The baked light: colour × (AMBIENT + (1 − AMBIENT)·max(0, n·up)), so tops are full colour
/// and vertical faces `AMBIENT` of it — enough to tell a kerb's face from its top, a wheel's
/// tread from its side, without a lighting pass.
const AMBIENT: f64 = 0.55;

/// `colour` (linear RGB) as lit on a face with unit normal `n` (z up).
pub(crate) fn lit(colour: [f32; 3], n: &Vector3<f64>) -> [f32; 3] {
    let k = (AMBIENT + (1.0 - AMBIENT) * n.z.max(0.0)) as f32;
    colour.map(|c| c * k)
}

fn vertex(p: &Point3<f64>, colour: [f32; 3]) -> Vertex {
    Vertex {
        position: [p.x as f32, p.y as f32, p.z as f32],
        colour,
    }
}

/// Appends the planar polygon `pts` (a convex fan from `pts[0]`, in order around it, either
/// way) facing `outward`: counter-clockwise seen from that side, lit with its normal.
pub(crate) fn face(mesh: &mut Mesh, pts: &[Point3<f64>], outward: &Vector3<f64>, colour: [f32; 3]) {
    let mut n = Vector3::zeros();
    for w in pts.windows(2).skip(1) {
        n += (w[0] - pts[0]).cross(&(w[1] - pts[0]));
    }
    let flip = n.dot(outward) < 0.0;
    let n = if flip { -n } else { n };
    let n = n.try_normalize(1e-12).unwrap_or(*outward);
    let c = lit(colour, &n);
    let base = mesh.vertices.len() as u32;
    mesh.vertices.extend(pts.iter().map(|p| vertex(p, c)));
    for k in 1..pts.len() as u32 - 1 {
        let (b, c) = if flip { (k + 1, k) } else { (k, k + 1) };
        mesh.indices.extend([base, base + b, base + c]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_are_counter_clockwise_from_the_outward_side() {
        // A unit square in z = 0 given clockwise from above, asked to face up: its triangles'
        // (b − a) × (c − a) must point +z; lit at full colour (n·up = 1).
        let sq = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
        ];
        for outward in [Vector3::z(), -Vector3::z()] {
            let mut m = Mesh::default();
            face(&mut m, &sq, &outward, [1.0, 0.5, 0.0]);
            assert_eq!(m.triangles(), 2);
            for t in m.indices.chunks(3) {
                let p = |i: u32| Vector3::from(m.vertices[i as usize].position).cast::<f64>();
                let n = (p(t[1]) - p(t[0])).cross(&(p(t[2]) - p(t[0])));
                assert!(n.dot(&outward) > 0.0);
            }
            // Up: full colour; down: the ambient share only.
            let k = if outward.z > 0.0 { 1.0 } else { AMBIENT as f32 };
            assert_eq!(m.vertices[0].colour, [k, 0.5 * k, 0.0]);
        }
    }
}
