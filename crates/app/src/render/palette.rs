//! Patch colours and the two themes (dark and inverted). Mirrored by `patch_colour` in the
//! shaders, which receive these tables in the globals uniform.

/// Sixteen clearly distinct base colours (sRGB, after Sasha Trubetskoy's list), none of them
/// grey so that fuzzy faces stand apart.
pub const PATCH_PALETTE: [[f32; 3]; 16] = [
    [0.902, 0.098, 0.294], // red
    [0.235, 0.706, 0.294], // green
    [1.000, 0.882, 0.098], // yellow
    [0.000, 0.510, 0.784], // blue
    [0.961, 0.510, 0.188], // orange
    [0.569, 0.118, 0.706], // purple
    [0.275, 0.941, 0.941], // cyan
    [0.941, 0.196, 0.902], // magenta
    [0.824, 0.961, 0.235], // lime
    [0.980, 0.745, 0.831], // pink
    [0.000, 0.502, 0.502], // teal
    [0.863, 0.745, 1.000], // lavender
    [0.667, 0.431, 0.157], // brown
    [0.502, 0.502, 0.000], // olive
    [0.502, 0.000, 0.000], // maroon
    [0.000, 0.000, 0.502], // navy
];

/// Colour of fuzzy (unassigned) faces.
pub const FUZZY_GREY: [f32; 3] = [0.55, 0.55, 0.55];

/// Display colour (sRGB) of patch `label`; `None` (fuzzy) and the reserved `u32::MAX` are
/// grey. Past 16 patches the base colours repeat with a lighter, darker or paler variation.
pub fn patch_colour(label: Option<u32>) -> [f32; 3] {
    let Some(label) = label.filter(|&l| l != u32::MAX) else {
        return FUZZY_GREY;
    };
    let base = PATCH_PALETTE[(label % 16) as usize];
    let mix = |t: f32| base.map(|c| c + (1.0 - c) * t);
    match (label / 16) % 4 {
        1 => mix(0.4),
        2 => base.map(|c| c * 0.6),
        3 => mix(0.7),
        _ => base,
    }
}

/// [`patch_colour`] as 8-bit sRGB, each channel rounded: the colour files and swatches give
/// a patch (the coloured PLY of both front-ends, the window's inspector), matching what the
/// renderer draws for it.
pub fn patch_colour_bytes(label: Option<u32>) -> [u8; 3] {
    patch_colour(label).map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// Colours of one theme. Lines and points are looked up by [`Kind`] in the shaders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Theme {
    /// Clear colour.
    pub background: [f32; 3],
    /// Colour and point half-size (pixels, 0 for lines) of each [`Kind`].
    pub kinds: [[f32; 4]; 8],
}

/// What a line or point stands for; indexes [`Theme::kinds`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Kind {
    /// An edge with two faces.
    InteriorEdge = 0,
    /// An edge with one face (opposite `None`).
    BoundaryEdge = 1,
    /// The highlighted hole loop.
    HighlightedLoop = 2,
    /// A face normal segment.
    Normal = 3,
    /// A mesh vertex.
    Vertex = 4,
    /// A patch representative.
    Representative = 5,
    /// Tint and rim of the selected model.
    Selection = 6,
    /// What dual-graph arcs are mixed towards so they stand out from faces of their patch.
    DualArc = 7,
}

impl Theme {
    /// Dark background, light lines (the default), or light background, dark lines.
    pub fn new(inverted: bool) -> Self {
        if inverted {
            Self {
                background: [0.96, 0.96, 0.94],
                kinds: [
                    [0.0, 0.45, 0.0, 0.0],
                    [0.0, 0.15, 0.85, 0.0],
                    [0.9, 0.0, 0.0, 0.0],
                    [0.15, 0.15, 0.15, 0.0],
                    [0.05, 0.05, 0.05, 1.5],
                    [0.02, 0.02, 0.02, 3.5],
                    [0.95, 0.55, 0.0, 0.0],
                    [0.0, 0.0, 0.0, 0.0],
                ],
            }
        } else {
            Self {
                background: [0.11, 0.11, 0.13],
                kinds: [
                    [0.2, 0.85, 0.2, 0.0],
                    [0.2, 0.45, 1.0, 0.0],
                    [1.0, 0.1, 0.1, 0.0],
                    [0.9, 0.9, 0.9, 0.0],
                    [0.95, 0.95, 0.95, 1.5],
                    [1.0, 1.0, 1.0, 3.5],
                    [1.0, 0.8, 0.2, 0.0],
                    [1.0, 1.0, 1.0, 0.0],
                ],
            }
        }
    }

    /// Colour of `kind`.
    pub fn colour(&self, kind: Kind) -> [f32; 3] {
        let c = self.kinds[kind as usize];
        [c[0], c[1], c[2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_colours_are_distinct_and_not_grey() {
        for (i, a) in PATCH_PALETTE.iter().enumerate() {
            let chroma =
                a.iter().cloned().fold(0.0, f32::max) - a.iter().cloned().fold(1.0, f32::min);
            assert!(chroma > 0.2, "colour {i} is too grey: {a:?}");
            for b in &PATCH_PALETTE[i + 1..] {
                let d: f32 = a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum();
                assert!(d > 0.25, "{a:?} and {b:?} are too close");
            }
        }
    }

    #[test]
    fn labels_cycle_with_lightness_variation() {
        assert_eq!(patch_colour(Some(3)), PATCH_PALETTE[3]);
        assert_eq!(patch_colour(None), FUZZY_GREY);
        assert_eq!(patch_colour(Some(u32::MAX)), FUZZY_GREY);
        let (a, b) = (patch_colour(Some(5)), patch_colour(Some(21)));
        assert_ne!(a, b);
        // Lighter: every channel moved towards white.
        assert!(a.iter().zip(&b).all(|(x, y)| y >= x));
        assert_eq!(patch_colour(Some(5 + 64)), a);
    }

    #[test]
    fn bytes_round_each_channel() {
        // Red is (0.902, 0.098, 0.294): 230.01, 24.99 and 74.97 of 255.
        assert_eq!(patch_colour_bytes(Some(0)), [230, 25, 75]);
        assert_eq!(
            patch_colour_bytes(Some(16)),
            patch_colour_bytes(Some(16 + 64))
        );
        // Fuzzy grey 0.55 is 140.25 of 255.
        assert_eq!(patch_colour_bytes(None), [140, 140, 140]);
    }
}
