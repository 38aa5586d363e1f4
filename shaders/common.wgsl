// Shared by every pipeline in this folder: the renderer puts this text in front of each
// shader (after its `enable` directives), so the structs exist once here and in
// `crates/app/src/render/renderer/mod.rs`, whose layouts must match them.

struct Globals {
    view_proj: mat4x4<f32>,
    // xyz: camera position (world).
    eye: vec4<f32>,
    // xyz: unit direction towards the light (world).
    light_dir: vec4<f32>,
    // x, y: target size in pixels; z: relative offset of lines and points towards the eye.
    viewport: vec4<f32>,
    // Theme colours by primitive kind (see `Kind` in palette.rs); w: size in pixels (a
    // point's half-size, a wide line's or an outline's width).
    kinds: array<vec4<f32>, 10>,
    palette: array<vec4<f32>, 16>,
    fuzzy: vec4<f32>,
    // x: 1 when the target is sRGB (write linear values); y: 1 for smooth shading.
    flags: vec4<u32>,
};

struct ModelUniform {
    model: mat4x4<f32>,
    // Inverse transpose of `model`, so that normals stay perpendicular under non-uniform scale.
    normal: mat4x4<f32>,
    // x: opacity of the interior edges (fades as they crowd); y: 1 when textured.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(1) @binding(0) var<uniform> model: ModelUniform;

const FUZZY: u32 = 0xffffffffu;
// Set in the slot of a highlighted patch's faces (HIGHLIGHT_BIT in scene.rs).
const HIGHLIGHT: u32 = 0x40000000u;
// Set in the slot of a face drawn in a colour of its own (OWN_COLOUR_BIT in scene.rs), whose
// low 24 bits are that colour, 8-bit sRGB as 0xRRGGBB.
const OWN_COLOUR: u32 = 0x80000000u;

// The colour of a face from its entry in the labels buffer: the palette slot of its patch
// (see colouring.rs), FUZZY, or a colour of the face's own (the thickness ramp). A
// highlighted patch (picked for a merge, inspected) is drawn halfway to white: its hue stays,
// so it still reads as its patch.
fn patch_colour(slot: u32) -> vec3<f32> {
    if slot == FUZZY {
        return globals.fuzzy.rgb;
    }
    if (slot & OWN_COLOUR) != 0u {
        let rgb = vec3<u32>(slot >> 16u, slot >> 8u, slot) & vec3<u32>(0xffu);
        return vec3<f32>(rgb) / 255.0;
    }
    let colour = globals.palette[slot % 16u].rgb;
    if (slot & HIGHLIGHT) != 0u {
        return mix(colour, vec3<f32>(1.0), 0.5);
    }
    return colour;
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}
