//! The patch palette, the two themes (dark and inverted) and the CIELAB distance that the
//! palette and the patch colouring ([`super::colouring`]) are measured by. The shaders receive
//! these tables in the globals uniform.
//!
//! # The palette
//!
//! Sixteen colours (8-bit sRGB, after Sasha Trubetskoy's list of distinct colours, with its
//! dark entries — navy, maroon, olive, purple — replaced by lighter ones). What holds, and what
//! the tests check:
//! - every two colours are at least [`MIN_PALETTE_DELTA_E`] apart (CIE 1976 ΔE\*ab), so
//!   that a colouring in which touching patches take different slots also keeps them that far
//!   apart;
//! - every colour has a CIELAB lightness L\* of at least 45 and is far from the dark theme's
//!   background, so that a patch facing away from the light still stands out from it;
//! - every colour is far from [`FUZZY_GREY`], the colour of unassigned faces.
//!
//! A patch's colour is a *slot* of the palette, chosen per patch by [`super::colouring`], not
//! its label modulo 16: labels carry no colour of their own.
//!
//! # The thickness ramp
//!
//! [`ramp_colour`] maps a value in `[0, 1]` (a thickness on its scale,
//! `decompose::ThicknessScale`) to a colour of [`THICKNESS_RAMP`]: blue (thin) through teal
//! and green to yellow (thick), the hues of viridis, but starting at L\* 44 instead of 15 so
//! that the thinnest faces, shaded away from the light as the patch colours are, still stand
//! out from the dark background. What the tests check: L\* rises all along the ramp, every
//! sixteenth of it is a visible step, and its darkest end is far from the background.

/// The patch colours, 8-bit sRGB: what swatches, coloured files and a face facing the light
/// show.
pub const PATCH_PALETTE: [[u8; 3]; 16] = [
    [230, 25, 75],   // red
    [60, 180, 75],   // green
    [0, 130, 200],   // blue
    [255, 225, 25],  // yellow
    [245, 130, 48],  // orange
    [150, 80, 220],  // violet
    [70, 240, 240],  // cyan
    [240, 50, 230],  // magenta
    [190, 240, 60],  // lime
    [250, 170, 200], // pink
    [0, 150, 140],   // teal
    [200, 180, 255], // lavender
    [175, 110, 40],  // brown
    [150, 150, 20],  // olive
    [150, 255, 190], // mint
    [125, 200, 255], // sky
];

/// The thickness ramp's stops, 8-bit sRGB, evenly spaced from thin (0) to thick (1); see
/// [`ramp_colour`].
pub const THICKNESS_RAMP: [[u8; 3]; 5] = [
    [72, 90, 220],  // blue
    [25, 138, 218], // azure
    [32, 182, 165], // teal
    [145, 210, 72], // green
    [253, 231, 37], // yellow
];

/// How many equal steps [`ramp_colour`] cuts the ramp into (one colour more than steps, the
/// stops among them), so that faces of about the same value share one colour, which a level
/// of detail's colour transfer keeps ([`super::Lod::transfer_slots`]).
pub const RAMP_STEPS: u32 = 256;

/// The colour of `t` on the thickness ramp, 8-bit sRGB: `t` (clamped to `[0, 1]`, NaN taken
/// as 0) rounded to a multiple of 1 / [`RAMP_STEPS`], then linear in sRGB between the two
/// [`THICKNESS_RAMP`] stops about it.
pub fn ramp_colour(t: f32) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let step = (t * RAMP_STEPS as f32).round() / RAMP_STEPS as f32;
    let x = step * (THICKNESS_RAMP.len() - 1) as f32;
    let i = (x as usize).min(THICKNESS_RAMP.len() - 2);
    let f = x - i as f32;
    let (a, b) = (THICKNESS_RAMP[i], THICKNESS_RAMP[i + 1]);
    std::array::from_fn(|k| (a[k] as f32 + (b[k] as f32 - a[k] as f32) * f).round() as u8)
}

/// The least CIE 1976 ΔE\*ab between two colours of [`PATCH_PALETTE`].
pub const MIN_PALETTE_DELTA_E: f32 = 25.0;

/// Colour of fuzzy (unassigned) faces: a neutral grey.
pub const FUZZY_GREY: [u8; 3] = [140, 140, 140];

/// The colour of palette slot `slot` (taken modulo the palette's size), or [`FUZZY_GREY`]
/// for `None`, in [0, 1] sRGB.
pub fn slot_colour(slot: Option<u32>) -> [f32; 3] {
    slot_colour_bytes(slot).map(|c| c as f32 / 255.0)
}

/// [`slot_colour`] as 8-bit sRGB.
pub fn slot_colour_bytes(slot: Option<u32>) -> [u8; 3] {
    match slot {
        Some(s) => PATCH_PALETTE[s as usize % PATCH_PALETTE.len()],
        None => FUZZY_GREY,
    }
}

/// CIELAB (D65 white) of an 8-bit sRGB colour: `[L*, a*, b*]`.
pub fn cielab([r, g, b]: [u8; 3]) -> [f32; 3] {
    let linear = |c: u8| {
        let c = c as f64 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let (r, g, b) = (linear(r), linear(g), linear(b));
    let x = (0.412_456_4 * r + 0.357_576_1 * g + 0.180_437_5 * b) / 0.950_47;
    let y = 0.212_672_9 * r + 0.715_152_2 * g + 0.072_175_0 * b;
    let z = (0.019_333_9 * r + 0.119_192_0 * g + 0.950_304_1 * b) / 1.088_83;
    let f = |t: f64| {
        if t > 216.0 / 24389.0 {
            t.cbrt()
        } else {
            (24389.0 / 27.0 * t + 16.0) / 116.0
        }
    };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [
        (116.0 * fy - 16.0) as f32,
        (500.0 * (fx - fy)) as f32,
        (200.0 * (fy - fz)) as f32,
    ]
}

/// CIE 1976 colour difference ΔE\*ab of two 8-bit sRGB colours: the distance in CIELAB.
pub fn delta_e(a: [u8; 3], b: [u8; 3]) -> f32 {
    let (a, b) = (cielab(a), cielab(b));
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Colours of one theme. Lines and points are looked up by [`Kind`] in the shaders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Theme {
    /// Clear colour, sRGB.
    pub background: [f32; 3],
    /// Colour and size (pixels: a point's half-size, a wide line's width, an outline's
    /// width; 0 for thin lines) of each [`Kind`].
    pub kinds: [[f32; 4]; KINDS],
}

/// How many [`Kind`]s there are.
pub const KINDS: usize = 10;

/// What a line or point stands for; indexes [`Theme::kinds`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Kind {
    /// An edge with two faces.
    InteriorEdge = 0,
    /// An edge with one face (opposite `None`).
    BoundaryEdge = 1,
    /// The highlighted hole loop: a wide line of this colour with a border of
    /// [`Kind::HighlightBorder`].
    HighlightedLoop = 2,
    /// A face normal segment.
    Normal = 3,
    /// A mesh vertex.
    Vertex = 4,
    /// A patch representative.
    Representative = 5,
    /// The outline of the selected model.
    Selection = 6,
    /// What dual-graph arcs are mixed towards so they stand out from faces of their patch.
    DualArc = 7,
    /// A patch boundary (an edge between faces of different patches), a wide line.
    PatchBoundary = 8,
    /// The border of the highlighted loop, which keeps it visible on any patch colour.
    HighlightBorder = 9,
}

impl Theme {
    /// Dark background, light lines (the default), or light background, dark lines. In
    /// both, interior edges are near-black and see-through (blended with the model's edge
    /// opacity), patch boundaries opaque white and wider, and the selection outline amber:
    /// three kinds of line that never look alike.
    pub fn new(inverted: bool) -> Self {
        if inverted {
            Self {
                background: [0.96, 0.96, 0.94],
                kinds: [
                    [0.1, 0.1, 0.12, 0.0],
                    [0.0, 0.15, 0.85, 0.0],
                    [0.05, 0.05, 0.05, 6.0],
                    [0.15, 0.15, 0.15, 0.0],
                    [0.05, 0.05, 0.05, 1.5],
                    [0.02, 0.02, 0.02, 3.5],
                    [0.85, 0.4, 0.0, 3.0],
                    [0.0, 0.0, 0.0, 0.0],
                    [0.97, 0.97, 0.97, 2.0],
                    [1.0, 1.0, 1.0, 0.0],
                ],
            }
        } else {
            Self {
                background: [0.11, 0.11, 0.13],
                kinds: [
                    [0.04, 0.04, 0.05, 0.0],
                    [0.2, 0.45, 1.0, 0.0],
                    [1.0, 1.0, 1.0, 6.0],
                    [0.9, 0.9, 0.9, 0.0],
                    [0.95, 0.95, 0.95, 1.5],
                    [1.0, 1.0, 1.0, 3.5],
                    [1.0, 0.8, 0.2, 3.0],
                    [1.0, 1.0, 1.0, 0.0],
                    [0.97, 0.97, 0.97, 2.0],
                    [0.0, 0.0, 0.0, 0.0],
                ],
            }
        }
    }

    /// Colour of `kind`.
    pub fn colour(&self, kind: Kind) -> [f32; 3] {
        let c = self.kinds[kind as usize];
        [c[0], c[1], c[2]]
    }

    /// The background as 8-bit sRGB, rounded.
    pub fn background_bytes(&self) -> [u8; 3] {
        self.background
            .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cielab_of_known_colours() {
        // White is L* = 100 with no chroma, black 0; sRGB red is (53.24, 80.09, 67.20)
        // (published values for D65).
        let white = cielab([255, 255, 255]);
        assert!((white[0] - 100.0).abs() < 0.01 && white[1].abs() < 0.01 && white[2].abs() < 0.01);
        assert!(cielab([0, 0, 0])[0].abs() < 1e-4);
        let red = cielab([255, 0, 0]);
        for (got, want) in red.iter().zip([53.24, 80.09, 67.20]) {
            assert!((got - want).abs() < 0.05, "{red:?}");
        }
        // ΔE is the distance in L*a*b*: grey 50% against white differs only in L*.
        let grey = cielab([119, 119, 119]);
        assert!((delta_e([119, 119, 119], [255, 255, 255]) - (100.0 - grey[0])).abs() < 0.01);
    }

    #[test]
    fn the_palette_is_distinct_light_and_not_grey() {
        assert!(PATCH_PALETTE.len() >= 12);
        let background = Theme::new(false).background_bytes();
        for (i, &a) in PATCH_PALETTE.iter().enumerate() {
            let lab = cielab(a);
            assert!(
                lab[0] >= 45.0,
                "colour {i} {a:?} is too dark: L* {}",
                lab[0]
            );
            assert!(
                delta_e(a, background) >= 50.0,
                "colour {i} {a:?} is close to the background"
            );
            assert!(
                delta_e(a, FUZZY_GREY) >= 30.0,
                "colour {i} {a:?} is close to the fuzzy grey"
            );
            for (j, &b) in PATCH_PALETTE.iter().enumerate().skip(i + 1) {
                let d = delta_e(a, b);
                assert!(
                    d >= MIN_PALETTE_DELTA_E,
                    "colours {i} {a:?} and {j} {b:?} are {d:.1} apart"
                );
            }
        }
    }

    #[test]
    fn the_thickness_ramp_rises_in_lightness_in_visible_steps() {
        assert_eq!(ramp_colour(0.0), THICKNESS_RAMP[0]);
        assert_eq!(ramp_colour(1.0), THICKNESS_RAMP[4]);
        assert_eq!(ramp_colour(0.5), THICKNESS_RAMP[2], "the middle stop");
        // Between stops, linear in sRGB: an eighth is halfway from the first to the second.
        assert_eq!(ramp_colour(0.125), [49, 114, 219]);
        assert_eq!(ramp_colour(-1.0), THICKNESS_RAMP[0]);
        assert_eq!(ramp_colour(f32::NAN), THICKNESS_RAMP[0]);
        assert_eq!(ramp_colour(7.0), THICKNESS_RAMP[4]);
        // Values closer than half a step share a colour.
        assert_eq!(ramp_colour(0.3), ramp_colour(0.3 + 0.4 / RAMP_STEPS as f32));
        let lightness = |t: f32| cielab(ramp_colour(t))[0];
        for i in 0..64 {
            let (a, b) = (i as f32 / 64.0, (i + 1) as f32 / 64.0);
            assert!(lightness(b) > lightness(a), "L* falls from {a} to {b}");
        }
        for i in 0..16 {
            let (a, b) = (i as f32 / 16.0, (i + 1) as f32 / 16.0);
            let d = delta_e(ramp_colour(a), ramp_colour(b));
            assert!(d >= 8.0, "{a}..{b} is a step of only ΔE {d:.1}");
        }
        let background = Theme::new(false).background_bytes();
        assert!(lightness(0.0) >= 40.0);
        assert!(delta_e(ramp_colour(0.0), background) >= 50.0);
        assert!(delta_e(ramp_colour(0.0), ramp_colour(1.0)) >= 60.0);
    }

    #[test]
    fn slots_wrap_and_fuzzy_is_grey() {
        assert_eq!(slot_colour_bytes(Some(2)), [0, 130, 200]);
        assert_eq!(slot_colour_bytes(Some(18)), [0, 130, 200]);
        assert_eq!(slot_colour_bytes(None), FUZZY_GREY);
        assert_eq!(
            slot_colour(Some(0)),
            [230.0 / 255.0, 25.0 / 255.0, 75.0 / 255.0]
        );
        // The dark background 0.11 is 28.05 of 255.
        assert_eq!(Theme::new(false).background_bytes(), [28, 28, 33]);
    }
}
