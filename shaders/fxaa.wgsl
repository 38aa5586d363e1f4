// Post-process anti-aliasing (after Lottes' FXAA, its small "console" variant): where the
// luma of the four diagonal neighbours changes, the pixel is blended along the edge's direction with
// up to four bilinear taps. One full-screen triangle; reads the rendered picture as display
// (sRGB-encoded) values and writes the same, so it needs a target without sRGB conversion.
//
// The prelude's Globals and ModelUniform (common.wgsl) are declared but not used here.

@group(0) @binding(1) var scene_image: texture_2d<f32>;
@group(0) @binding(2) var scene_sampler: sampler;

struct FullscreenOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vertex: u32) -> FullscreenOut {
    // (0, 0), (2, 0), (0, 2): one triangle over the whole target.
    let uv = vec2<f32>(f32((vertex << 1u) & 2u), f32(vertex & 2u));
    var out: FullscreenOut;
    out.clip = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}

const REDUCE_MIN: f32 = 1.0 / 128.0;
const REDUCE_MUL: f32 = 1.0 / 8.0;
const SPAN_MAX: f32 = 8.0;

fn luma(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.299, 0.587, 0.114));
}

fn tap(uv: vec2<f32>) -> vec3<f32> {
    return textureSampleLevel(scene_image, scene_sampler, uv, 0.0).rgb;
}

@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4<f32> {
    let texel = 1.0 / vec2<f32>(textureDimensions(scene_image));
    let m = tap(in.uv);
    let nw = luma(tap(in.uv + vec2<f32>(-1.0, -1.0) * texel));
    let ne = luma(tap(in.uv + vec2<f32>(1.0, -1.0) * texel));
    let sw = luma(tap(in.uv + vec2<f32>(-1.0, 1.0) * texel));
    let se = luma(tap(in.uv + vec2<f32>(1.0, 1.0) * texel));
    let lm = luma(m);
    let lo = min(lm, min(min(nw, ne), min(sw, se)));
    let hi = max(lm, max(max(nw, ne), max(sw, se)));
    var dir = vec2<f32>(-((nw + ne) - (sw + se)), (nw + sw) - (ne + se));
    let reduce = max((nw + ne + sw + se) * 0.25 * REDUCE_MUL, REDUCE_MIN);
    let scale = 1.0 / (min(abs(dir.x), abs(dir.y)) + reduce);
    dir = clamp(dir * scale, vec2<f32>(-SPAN_MAX), vec2<f32>(SPAN_MAX)) * texel;
    let a = 0.5 * (tap(in.uv + dir * (1.0 / 3.0 - 0.5)) + tap(in.uv + dir * (2.0 / 3.0 - 0.5)));
    let b = 0.5 * a + 0.25 * (tap(in.uv - dir * 0.5) + tap(in.uv + dir * 0.5));
    let lb = luma(b);
    if lb < lo || lb > hi {
        return vec4<f32>(a, 1.0);
    }
    return vec4<f32>(b, 1.0);
}
