// Faces, indexed: shared vertices (position; normal in a second buffer), the face found
// from `@builtin(primitive_index)`. Same shading as mesh.wgsl, which the renderer falls back
// to where the device lacks `Features::PRIMITIVE_INDEX` or the mesh has corner UVs.
//
// The structs below are shared by every pipeline in this folder; keep them identical in
// each file (WGSL has no include) and in `crates/app/src/render/renderer.rs`.

enable primitive_index;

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
    // After the 16 base colours, cycle through lightness variations (mirrored in palette.rs).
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

fn shade(base: vec3<f32>, normal: vec3<f32>, world: vec3<f32>) -> vec4<f32> {
    let n = normalize(normal);
    // Two-sided: meshes may be open or inconsistently oriented after cuts.
    let diffuse = abs(dot(n, globals.light_dir.xyz));
    var colour = base * (0.3 + 0.7 * diffuse);
    if model.params.x > 0.5 {
        // Selected: a tint plus a rim at the silhouette, which reads as an outline.
        let highlight = globals.kinds[6].rgb;
        let to_eye = normalize(globals.eye.xyz - world);
        let rim = pow(1.0 - abs(dot(n, to_eye)), 3.0);
        colour = mix(colour, highlight, 0.2) + highlight * (0.6 * rim);
    }
    colour = clamp(colour, vec3<f32>(0.0), vec3<f32>(1.0));
    if globals.flags.x == 1u {
        colour = srgb_to_linear(colour);
    }
    return vec4<f32>(colour, 1.0);
}

// Smooth shading: position and vertex normal.
struct SmoothOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> SmoothOut {
    let world = model.model * vec4<f32>(position, 1.0);
    var out: SmoothOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    out.normal = (model.normal * vec4<f32>(normal, 0.0)).xyz;
    return out;
}

@fragment
fn fs_main(in: SmoothOut, @builtin(primitive_index) face: u32) -> @location(0) vec4<f32> {
    // Derivatives need uniform control flow: compute them first.
    var n = cross(dpdx(in.world), dpdy(in.world));
    if dot(in.normal, in.normal) > 1e-20 {
        n = in.normal;
    }
    return shade(patch_colour(labels[face]), n, in.world);
}

// Flat shading (the default): position only, the normal from screen-space derivatives.
struct FlatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_flat(@location(0) position: vec3<f32>) -> FlatOut {
    let world = model.model * vec4<f32>(position, 1.0);
    var out: FlatOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    return out;
}

@fragment
fn fs_flat(in: FlatOut, @builtin(primitive_index) face: u32) -> @location(0) vec4<f32> {
    let n = cross(dpdx(in.world), dpdy(in.world));
    return shade(patch_colour(labels[face]), n, in.world);
}
