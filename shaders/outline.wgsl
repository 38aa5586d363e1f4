// The selected model's outline: its surface drawn eight times more, a little behind itself and
// shifted on the screen by the outline's width in the eight compass directions (one instance
// each), in the theme's selection colour. The model's own faces cover the copies everywhere but
// in a band just outside its silhouette, which is the outline. Unlike a hull grown along the
// normals, this works for flat faces seen head-on. Reads a position a vertex: the shared
// vertices of indexed meshes or the de-indexed corners (whose normals and UVs it ignores).
//
// Globals, ModelUniform, their bindings and srgb_to_linear come from common.wgsl, which the
// renderer puts in front of this text.

const SELECTION: u32 = 6u;
// How far behind the surface the copies are drawn, as a fraction of its distance to the eye.
const PUSH_BACK: f32 = 0.01;

@vertex
fn vs_main(@location(0) position: vec3<f32>, @builtin(instance_index) copy: u32) -> @builtin(position) vec4<f32> {
    let world = (model.model * vec4<f32>(position, 1.0)).xyz;
    let behind = world + (world - globals.eye.xyz) * PUSH_BACK;
    let clip = globals.view_proj * vec4<f32>(behind, 1.0);
    let angle = f32(copy % 8u) * 0.785398163;
    let width = globals.kinds[SELECTION].w;
    let shift_px = vec2<f32>(cos(angle), sin(angle)) * width;
    return vec4<f32>(clip.xy + shift_px * 2.0 / globals.viewport.xy * clip.w, clip.zw);
}

@fragment
fn fs_main() -> @location(0) vec4<f32> {
    var colour = globals.kinds[SELECTION].rgb;
    if globals.flags.x == 1u {
        colour = srgb_to_linear(colour);
    }
    return vec4<f32>(colour, 1.0);
}
