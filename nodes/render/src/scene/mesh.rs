//! The renderer's geometry: coloured triangle lists, uploaded to the GPU as they are.

/// One vertex: a position (m) in the frame the mesh's maker names, and a colour in linear light
/// (0–1 per channel; the render target encodes it).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vertex {
    /// (m)
    pub position: [f32; 3],
    /// Linear RGB, 0–1.
    pub colour: [f32; 3],
}

/// A triangle list: every three `indices` make one triangle, counter-clockwise seen from the
/// side meant to be visible (the renderer may cull the other side).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Appends `other` (its indices shifted past this mesh's vertices).
    pub fn append(&mut self, other: &Mesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// Number of triangles.
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(z: f32) -> Mesh {
        let v = |x: f32, y: f32| Vertex {
            position: [x, y, z],
            colour: [1.0, 1.0, 1.0],
        };
        Mesh {
            vertices: vec![v(0.0, 0.0), v(1.0, 0.0), v(0.0, 1.0)],
            indices: vec![0, 1, 2],
        }
    }

    #[test]
    fn append_shifts_the_second_meshs_indices() {
        let mut m = tri(0.0);
        m.append(&tri(1.0));
        assert_eq!(m.triangles(), 2);
        assert_eq!(m.indices, vec![0, 1, 2, 3, 4, 5]);
        assert_eq!(m.vertices[3].position, [0.0, 0.0, 1.0]);
    }
}
