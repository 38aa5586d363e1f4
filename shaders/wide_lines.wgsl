// Wide lines: the highlighted hole loop and the patch boundaries, as screen-space quads of a
// width in pixels (wgpu draws lines one pixel wide). One instance a segment, six vertices a
// quad (two triangles), each end pulled towards the eye as thin lines are and extended by half
// the width so that the segments of a loop join without gaps. Colour and width come from the
// theme by kind; the highlighted loop has a border of the `HighlightBorder` kind, so that it
// shows on any patch colour.
//
// Globals, ModelUniform, their bindings and srgb_to_linear come from common.wgsl, which the
// renderer puts in front of this text.

struct SegmentIn {
    @location(0) a: vec3<f32>,
    @location(1) kind: u32,
    @location(2) b: vec3<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    // −1 on one side of the line, 1 on the other.
    @location(0) across: f32,
    @location(1) @interpolate(flat) kind: u32,
};

const HIGHLIGHTED_LOOP: u32 = 2u;
const HIGHLIGHT_BORDER: u32 = 9u;

fn wide_clip(position: vec3<f32>) -> vec4<f32> {
    let world = (model.model * vec4<f32>(position, 1.0)).xyz;
    // Twice the thin lines' offset: a wide line sits over the edges it follows.
    let lifted = world + (globals.eye.xyz - world) * (2.0 * globals.viewport.z);
    return globals.view_proj * vec4<f32>(lifted, 1.0);
}

@vertex
fn vs_main(in: SegmentIn, @builtin(vertex_index) vertex: u32) -> VertexOut {
    // (end, side) of the six corners: two triangles over the quad.
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(0.0, 1.0),
        vec2<f32>(0.0, 1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
    );
    let corner = corners[vertex % 6u];
    let ca = wide_clip(in.a);
    let cb = wide_clip(in.b);
    var out: VertexOut;
    out.kind = in.kind & 15u;
    out.across = corner.y;
    if ca.w <= 0.0 || cb.w <= 0.0 {
        // An end behind the eye: the segment is left out (a degenerate quad).
        out.clip = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        return out;
    }
    let half_size = 0.5 * globals.viewport.xy;
    let pa = ca.xy / ca.w * half_size;
    let pb = cb.xy / cb.w * half_size;
    var along = pb - pa;
    let length_px = length(along);
    if length_px > 1e-6 {
        along = along / length_px;
    } else {
        along = vec2<f32>(1.0, 0.0);
    }
    let normal = vec2<f32>(-along.y, along.x);
    let half_width = 0.5 * globals.kinds[out.kind].w;
    let offset_px = normal * corner.y * half_width + along * (2.0 * corner.x - 1.0) * half_width;
    var clip = select(ca, cb, corner.x > 0.5);
    clip = vec4<f32>(clip.xy + offset_px / half_size * clip.w, clip.zw);
    out.clip = clip;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var colour = globals.kinds[in.kind].rgb;
    if in.kind == HIGHLIGHTED_LOOP && abs(in.across) > 0.5 {
        colour = globals.kinds[HIGHLIGHT_BORDER].rgb;
    }
    if globals.flags.x == 1u {
        colour = srgb_to_linear(colour);
    }
    return vec4<f32>(colour, 1.0);
}
