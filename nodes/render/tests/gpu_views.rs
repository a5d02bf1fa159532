//! The channel views on the GPU: meshes land on the pixels a hand calculation gives.
//! Needs a Vulkan adapter (lavapipe in CI: `apt-get install mesa-vulkan-drivers`).
#![cfg(feature = "gpu")]

use nalgebra::Matrix4;
use rigsim_render::gpu::{Gpu, GpuMesh, ViewPass};
use rigsim_render::scene::{Mesh, Vertex};
use rigsim_render::Image;

const W: u32 = 64;
const H: u32 = 40;

fn gpu() -> Gpu {
    let gpu = Gpu::new_headless().unwrap_or_else(|e| panic!("{e}"));
    println!("adapter: {}", gpu.adapter_name());
    gpu
}

/// A quad with these four corners (in order round it), one colour (linear light).
fn quad(corners: [[f32; 3]; 4], colour: [f32; 3]) -> Mesh {
    Mesh {
        vertices: corners
            .iter()
            .map(|&position| Vertex { position, colour })
            .collect(),
        indices: vec![0, 1, 2, 0, 2, 3],
    }
}

fn count(im: &Image, rgb: [u8; 3]) -> usize {
    im.rgba8
        .chunks_exact(4)
        .filter(|p| p[..3] == rgb[..])
        .count()
}

#[test]
fn quads_in_clip_space_land_on_the_expected_pixels_and_depth_hides_the_far_one() {
    let gpu = gpu();
    let mut views = ViewPass::new(&gpu, 1, W, H, 2.2);
    // Sky (0.5, 0.5, 1) in light: 255 · 0.5^(1/2.2) = 186.08 → 186; 1 → 255.
    views.set_sky([0.5, 0.5, 1.0], 2.2);
    // Depth is reversed (1 at the near plane, the greater depth kept: `camera::view_projection`).
    // Red quad, NDC x −0.5..0.5, y 0..0.5, depth 0.8: columns (x+1)/2 · 64 = 16..48, rows
    // (1−y)/2 · 40 = 10..20, edges on pixel boundaries: 32 × 10 = 320 pixels.
    let red = quad(
        [
            [-0.5, 0.0, 0.8],
            [0.5, 0.0, 0.8],
            [0.5, 0.5, 0.8],
            [-0.5, 0.5, 0.8],
        ],
        [1.0, 0.0, 0.0],
    );
    // Green quad, the right half (columns 32..64, all 40 rows), farther (depth 0.5), drawn
    // after the red one: it covers 32 · 40 − 16 · 10 (behind red) = 1120 pixels.
    let green = quad(
        [
            [0.0, -1.0, 0.5],
            [1.0, -1.0, 0.5],
            [1.0, 1.0, 0.5],
            [0.0, 1.0, 0.5],
        ],
        [0.0, 1.0, 0.0],
    );
    let meshes = [GpuMesh::new(&gpu, &red), GpuMesh::new(&gpu, &green)];
    views.render(&gpu, &[&meshes[0], &meshes[1]], &[Matrix4::identity()]);
    let im = &views.read(&gpu)[0];
    assert_eq!((im.width, im.height), (W, H));
    assert_eq!(count(im, [255, 0, 0]), 320);
    assert_eq!(count(im, [0, 255, 0]), 1120);
    assert_eq!(count(im, [186, 186, 255]), 64 * 40 - 320 - 1120);
    // Corners of the red quad: columns 16 and 47, rows 10 and 19; just outside: column 15
    // (sky), row 9 (sky) and, right of it, column 48 (green).
    for (x, y) in [(16, 10), (47, 10), (16, 19), (47, 19)] {
        assert_eq!(im.pixel(x, y), [255, 0, 0, 255], "({x}, {y})");
    }
    assert_eq!(im.pixel(15, 12), [186, 186, 255, 255]);
    assert_eq!(im.pixel(20, 9), [186, 186, 255, 255]);
    assert_eq!(im.pixel(48, 12), [0, 255, 0, 255]);
}

#[test]
fn a_perspective_matrix_is_applied_column_major_with_the_divide() {
    // Eye frame x forward, y left, z up; a 90° × 90° frustum: clip = (−y, z, n(f − x)/(f − n), x),
    // n = 0.1, f = 100 (reversed depth: 1 at the near plane, 0 at the far one).
    let (n, f) = (0.1f32, 100.0f32);
    #[rustfmt::skip]
    let vp = Matrix4::new(
        0.0, -1.0, 0.0, 0.0,
        0.0, 0.0, 1.0, 0.0,
        -n / (f - n), 0.0, 0.0, n * f / (f - n),
        1.0, 0.0, 0.0, 0.0,
    );
    // A grey quad 2 m ahead, 0.5..1 m right, 0..1 m up: NDC x = −y/x = 0.25..0.5, y = z/x =
    // 0..0.5: columns 40..48, rows 10..20, 8 × 10 = 80 pixels. Grey 0.5 → code 186.
    let q = quad(
        [
            [2.0, -0.5, 0.0],
            [2.0, -1.0, 0.0],
            [2.0, -1.0, 1.0],
            [2.0, -0.5, 1.0],
        ],
        [0.5, 0.5, 0.5],
    );
    let gpu = gpu();
    let views = ViewPass::new(&gpu, 1, W, H, 2.2);
    let m = GpuMesh::new(&gpu, &q);
    views.render(&gpu, &[&m], &[vp]);
    let im = &views.read(&gpu)[0];
    assert_eq!(count(im, [186, 186, 186]), 80);
    assert_eq!(im.pixel(40, 10), [186, 186, 186, 255]);
    assert_eq!(im.pixel(47, 19), [186, 186, 186, 255]);
    // The default sky is black.
    assert_eq!(im.pixel(39, 10), [0, 0, 0, 255]);
    assert_eq!(im.pixel(48, 19), [0, 0, 0, 255]);
}

#[test]
fn a_per_frame_mesh_is_rewritten_in_place_and_regrown() {
    let gpu = gpu();
    let views = ViewPass::new(&gpu, 1, W, H, 2.2);
    let left = quad(
        [
            [-1.0, -1.0, 0.5],
            [0.0, -1.0, 0.5],
            [0.0, 1.0, 0.5],
            [-1.0, 1.0, 0.5],
        ],
        [1.0, 1.0, 1.0],
    );
    let mut m = GpuMesh::new(&gpu, &left);
    views.render(&gpu, &[&m], &[Matrix4::identity()]);
    assert_eq!(count(&views.read(&gpu)[0], [255, 255, 255]), 32 * 40);
    // Same size: the top-right quarter (32 × 20 = 640 pixels) replaces the left half.
    let quarter = quad(
        [
            [0.0, 0.0, 0.5],
            [1.0, 0.0, 0.5],
            [1.0, 1.0, 0.5],
            [0.0, 1.0, 0.5],
        ],
        [1.0, 1.0, 1.0],
    );
    m.update(&gpu, &quarter);
    views.render(&gpu, &[&m], &[Matrix4::identity()]);
    let im = &views.read(&gpu)[0];
    assert_eq!(count(im, [255, 255, 255]), 640);
    assert_eq!(im.pixel(32, 0), [255, 255, 255, 255]);
    // Larger: both, 1280 + 640 pixels.
    let mut both = left.clone();
    both.append(&quarter);
    m.update(&gpu, &both);
    views.render(&gpu, &[&m], &[Matrix4::identity()]);
    assert_eq!(count(&views.read(&gpu)[0], [255, 255, 255]), 1280 + 640);
}
