// The warp-and-blend pass for one projector, exactly as warp_pass.rs defines it (the CPU
// reference): per output pixel (u, v, alpha) from the map, the channel's view sampled
// bilinearly at (u*W - 0.5, v*H - 0.5) with clamp to edge (the linear sampler with normalised
// coordinates), times alpha, rounded to the nearest code; where the beta map (black-level
// lift) is above 0, the lift is added in light (warp_pass.rs step 5). Pixels off the screen
// carry (0, 0, 0, 0) in the map (NaN replaced on upload), so they come out black.

// Per projector pixel: u, v (view coordinates, 0..1 from the top left), alpha (0..1, the
// gamma-encoded code / max code), beta (0..1 of white in light, 0 without lift).
// The gamma embedded in the alpha map (the calibration's, 2.2 for the room).
override GAMMA: f32;
// Whether the calibration has beta maps: a constant of the pipeline, so without lift the lift's
// code is compiled out (lavapipe if-converts a branch and evaluated both sides: the pass took
// ~20 % longer with the lift off).
override LIFT: bool;
@group(0) @binding(0) var map: texture_2d<f32>;
@group(0) @binding(1) var view: texture_2d<f32>;
@group(0) @binding(2) var view_sampler: sampler;

// One triangle covering the whole target: (-1,-1), (3,-1), (-1,3).
@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

@fragment
fn fs(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    // pos.xy is the pixel centre (x + 0.5, y + 0.5), rows from the top.
    let m = textureLoad(map, vec2<i32>(floor(pos.xy)), 0);
    let s = textureSampleLevel(view, view_sampler, m.xy, 0.0).rgb * 255.0;
    if LIFT && m.w > 0.0 {
        let drive = m.w + (1.0 - m.w) * pow(m.z * s / 255.0, vec3<f32>(GAMMA));
        let lifted = floor(255.0 * pow(drive, vec3<f32>(1.0 / GAMMA)) + vec3<f32>(0.5));
        return vec4<f32>(lifted / 255.0, 1.0);
    }
    let code = floor(m.z * s + vec3<f32>(0.5));
    return vec4<f32>(code / 255.0, 1.0);
}
