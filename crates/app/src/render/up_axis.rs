//! Which world axis points up: given (`segment --up`, the window's View menu) or guessed from
//! the shape.
//!
//! # The guess
//!
//! Most meshes are modelled with +Y up; scans are often stored with +Z up, and a Z-up scan
//! viewed Y-up lies on its side. A standing figure or animal is narrowest across its body
//! (left to right), so in a Z-up file the Y extent is the smallest. The rule: +Z is up when the
//! Y extent of the bounding box is less than [`NARROW`] times each of the other two; +Y
//! otherwise. It errs on a flat plate lying in the XZ plane of a Y-up file, which is then shown
//! standing, face on, rather than edge on; `--up` and the menu override it.

use glam::Vec3;
use halfedge::Mesh;

/// A world axis that points up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum UpAxis {
    /// +X up.
    X,
    /// +Y up (most modelling tools).
    #[default]
    Y,
    /// +Z up (most scanners and CAD).
    Z,
}

/// How much narrower the Y extent must be than both others for the guess to be +Z.
pub const NARROW: f32 = 0.6;

impl UpAxis {
    /// The unit vector of the axis.
    pub fn vector(self) -> Vec3 {
        match self {
            UpAxis::X => Vec3::X,
            UpAxis::Y => Vec3::Y,
            UpAxis::Z => Vec3::Z,
        }
    }

    /// The guess for `mesh`: see the module documentation. +Y for an empty mesh.
    pub fn guess(mesh: &Mesh) -> Self {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for &p in mesh.positions() {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        Self::guess_from_extent(hi - lo)
    }

    /// The guess for a bounding box of size `extent`.
    pub fn guess_from_extent(extent: Vec3) -> Self {
        if extent.is_finite() && extent.y < NARROW * extent.x && extent.y < NARROW * extent.z {
            UpAxis::Z
        } else {
            UpAxis::Y
        }
    }

    /// The lower-case name, as `--up` takes it.
    pub fn name(self) -> &'static str {
        match self {
            UpAxis::X => "x",
            UpAxis::Y => "y",
            UpAxis::Z => "z",
        }
    }
}

impl std::str::FromStr for UpAxis {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "x" | "+x" => Ok(UpAxis::X),
            "y" | "+y" => Ok(UpAxis::Y),
            "z" | "+z" => Ok(UpAxis::Z),
            _ => Err(format!("`{s}` is not an axis: x, y or z")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_z_up_animal_is_guessed_z_and_the_rest_y() {
        // A horse stored Z-up: long in x, narrow in y, tall in z.
        assert_eq!(
            UpAxis::guess_from_extent(Vec3::new(1.0, 0.3, 0.8)),
            UpAxis::Z
        );
        // The same horse Y-up: tall in y, narrow in z.
        assert_eq!(
            UpAxis::guess_from_extent(Vec3::new(1.0, 0.8, 0.3)),
            UpAxis::Y
        );
        // A table, Y-up: its height is the smallest extent, but not by much.
        assert_eq!(
            UpAxis::guess_from_extent(Vec3::new(1.5, 0.8, 1.0)),
            UpAxis::Y
        );
        assert_eq!(UpAxis::guess_from_extent(Vec3::ONE), UpAxis::Y);
        assert_eq!(UpAxis::guess_from_extent(Vec3::splat(f32::NAN)), UpAxis::Y);
    }

    #[test]
    fn names_parse_back() {
        for axis in [UpAxis::X, UpAxis::Y, UpAxis::Z] {
            assert_eq!(axis.name().parse::<UpAxis>(), Ok(axis));
        }
        assert_eq!("+Z".parse::<UpAxis>(), Ok(UpAxis::Z));
        assert!("w".parse::<UpAxis>().is_err());
    }
}
