// Dual graph: an arc between the centroids of every two adjacent faces, coloured by the
// patch of its faces (read from the per-face label buffer), grey when fuzzy or when the two
// faces lie in different patches. Centroids are lifted off the surface on the CPU.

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
@group(1) @binding(1) var<storage, read> labels: array<u32>;

const FUZZY: u32 = 0xffffffffu;

fn patch_colour(label: u32) -> vec3<f32> {
    if label == FUZZY {
        return globals.fuzzy.rgb;
    }
    let base = globals.palette[label % 16u].rgb;
    switch (label / 16u) % 4u {
        case 1u: { return mix(base, vec3<f32>(1.0), 0.4); }
        case 2u: { return base * 0.6; }
        case 3u: { return mix(base, vec3<f32>(1.0), 0.7); }
        default: { return base; }
    }
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

struct VertexIn {
    @location(0) position: vec3<f32>,
    // The face whose centroid this end is, and the face at the other end.
    @location(1) face: u32,
    @location(2) other: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) colour: vec3<f32>,
};

@vertex
fn vs_main(in: VertexIn) -> VertexOut {
    let world = (model.model * vec4<f32>(in.position, 1.0)).xyz;
    let lifted = world + (globals.eye.xyz - world) * globals.viewport.z;
    let a = labels[in.face];
    let b = labels[in.other];
    var colour = globals.fuzzy.rgb;
    if a == b {
        colour = patch_colour(a);
    }
    var out: VertexOut;
    out.clip = globals.view_proj * vec4<f32>(lifted, 1.0);
    // Contrast against faces of the same patch: mix towards the theme's dual-arc colour.
    out.colour = mix(colour, globals.kinds[7].rgb, 0.45);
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
