// Draws one texture over the render pass's viewport: the projector's output into its window
// (viewport = the output's size, nearest sampling at texel centres: every code copied as it
// is) and each channel's view into its slot of the desk preview (bilinear, scaled).

@group(0) @binding(0) var src: texture_2d<f32>;
@group(0) @binding(1) var src_sampler: sampler;

struct Varyings {
    @builtin(position) pos: vec4<f32>,
    // 0..1 across the viewport, from the top left
    @location(0) uv: vec2<f32>,
}

// One triangle covering the whole viewport: (-1,-1), (3,-1), (-1,3).
@vertex
fn vs(@builtin(vertex_index) i: u32) -> Varyings {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    var out: Varyings;
    out.pos = vec4<f32>(x, y, 0.0, 1.0);
    out.uv = vec2<f32>((x + 1.0) * 0.5, (1.0 - y) * 0.5);
    return out;
}

@fragment
fn fs(v: Varyings) -> @location(0) vec4<f32> {
    return vec4<f32>(textureSampleLevel(src, src_sampler, v.uv, 0.0).rgb, 1.0);
}
