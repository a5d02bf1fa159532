// A channel's view: coloured triangles, written in the projector's power-law encoding.
//
// The target is Rgba8Unorm, not sRGB: each fragment writes linear^(1/gamma) with the room's
// gamma (2.2), the encoding the projector decodes and the alpha maps embed, so that the warp
// pass can multiply codes by alpha (warp_pass.rs says why).

struct Channel {
    // Clip space <- the mesh's frame (wgpu clip space: depth 0 near .. 1 far).
    view_projection: mat4x4<f32>,
    // 1 / gamma.
    inv_gamma: f32,
}

@group(0) @binding(0) var<uniform> channel: Channel;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    // Linear light, 0..1.
    @location(0) colour: vec3<f32>,
}

@vertex
fn vs(@location(0) position: vec3<f32>, @location(1) colour: vec3<f32>) -> VsOut {
    var out: VsOut;
    out.clip = channel.view_projection * vec4<f32>(position, 1.0);
    out.colour = colour;
    return out;
}

@fragment
fn fs(in: VsOut) -> @location(0) vec4<f32> {
    let c = clamp(in.colour, vec3<f32>(0.0), vec3<f32>(1.0));
    return vec4<f32>(pow(c, vec3<f32>(channel.inv_gamma)), 1.0);
}
