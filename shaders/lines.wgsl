// Lines: mesh edges (interior, boundary), the highlighted hole loop and face normals.
// Colours come from the theme by kind; each vertex is pulled a little towards the eye along
// its view ray, which keeps its screen position and puts it in front of its own faces.

struct Globals {
    view_proj: mat4x4<f32>,
    // xyz: camera position (world).
    eye: vec4<f32>,
    // xyz: unit direction towards the light (world).
    light_dir: vec4<f32>,
    // x, y: target size in pixels; z: relative offset of lines and points towards the eye.
    viewport: vec4<f32>,
    // Theme colours by primitive kind (see `Kind` in renderer.rs); w: point half-size in px.
    kinds: array<vec4<f32>, 8>,
    palette: array<vec4<f32>, 16>,
    fuzzy: vec4<f32>,
    // x: 1 when the target is sRGB (write linear values); y: 1 for smooth shading.
    flags: vec4<u32>,
};

struct ModelUniform {
    model: mat4x4<f32>,
    // Inverse transpose of `model`, so that normals stay perpendicular under non-uniform scale.
    normal: mat4x4<f32>,
    // x: 1 when selected; y: 1 when textured.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(1) @binding(0) var<uniform> model: ModelUniform;

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) kind: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) colour: vec3<f32>,
};

fn lifted_clip(position: vec3<f32>) -> vec4<f32> {
    let world = (model.model * vec4<f32>(position, 1.0)).xyz;
    let lifted = world + (globals.eye.xyz - world) * globals.viewport.z;
    return globals.view_proj * vec4<f32>(lifted, 1.0);
}

@vertex
fn vs_main(in: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = lifted_clip(in.position);
    out.colour = globals.kinds[in.kind & 7u].rgb;
    return out;
}

// Mesh edges, indexed into the shared vertex positions: one draw per kind, the kind passed
// as the (single) instance's index.
@vertex
fn vs_indexed(@location(0) position: vec3<f32>, @builtin(instance_index) kind: u32) -> VertexOut {
    var out: VertexOut;
    out.clip = lifted_clip(position);
    out.colour = globals.kinds[kind & 7u].rgb;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var colour = in.colour;
    if globals.flags.x == 1u {
        colour = srgb_to_linear(colour);
    }
    return vec4<f32>(colour, 1.0);
}
