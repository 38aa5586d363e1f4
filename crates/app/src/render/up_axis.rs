//! Which world axis points up: given (`segment --up`, the window's View menu) or guessed from
//! the shape.
//!
//! # The guess
//!
//! Most meshes are modelled with +Y up; scans and CAD files are often stored with +Z up, and
//! a Z-up model viewed Y-up lies on its side or is seen from below. The guess chooses
//! between +Y and +Z (never X, and never a negative axis: a file stored upside down is rare,
//! and a cup or a lamp stands as well on its rim as on its base, so nothing in the shape
//! tells) by what each would stand the model on:
//!
//! 1. **Support.** For a candidate axis, the *contact* is every vertex within
//!    [`CONTACT_BAND`] of the model's height along it from its lowest point: the feet of an
//!    animal or a figure, the base of a bust or a vase, the legs of a table. Its *support* is
//!    the area of the contact's convex hull across the axis, over the area of the bounding
//!    box's footprint across it (each side counted as at least [`FOOTPRINT_FLOOR`] of the
//!    largest extent, so that the thin rim of a plate is no footprint of its own). A model
//!    standing the right way up covers much of its footprint (four hooves, a base); turned a
//!    quarter over it touches the ground at a flank, a nose or an edge. When one axis's
//!    support is at least [`MIN_SUPPORT`] and [`SUPPORT_RATIO`] times the other's, it is up.
//! 2. **Extents**, where the support does not decide (a ball, a plate, a model that touches
//!    down at points either way): a standing figure or animal is narrowest across its body,
//!    so in a Z-up file the Y extent is the smallest. +Z is up when the Y extent of the
//!    bounding box is less than [`NARROW`] times each of the other two; +Y otherwise.
//!
//! `--up` and the View menu override the guess; `docs/up-axis.md` has what it gives on the
//! benchmark's models and the assets.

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

/// How much narrower the Y extent must be than both others for the extents to say +Z.
pub const NARROW: f32 = 0.6;

/// The contact band: vertices this fraction of the model's height along a candidate axis
/// above its lowest point touch the ground.
pub const CONTACT_BAND: f32 = 0.02;

/// Each side of a footprint counts as at least this fraction of the largest extent.
pub const FOOTPRINT_FLOOR: f32 = 0.1;

/// The least support (hull area over footprint) that can decide the up axis.
pub const MIN_SUPPORT: f32 = 0.05;

/// How many times the other axis's support the deciding one must be.
pub const SUPPORT_RATIO: f32 = 3.0;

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
        Self::guess_from_points(mesh.positions())
    }

    /// The guess for a model with these vertices: by support, else by extents.
    pub fn guess_from_points(points: &[Vec3]) -> Self {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for &p in points {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let extent = hi - lo;
        if !extent.is_finite() {
            return UpAxis::Y;
        }
        let y = support(points, lo, extent, 1);
        let z = support(points, lo, extent, 2);
        if y >= MIN_SUPPORT && y >= SUPPORT_RATIO * z {
            UpAxis::Y
        } else if z >= MIN_SUPPORT && z >= SUPPORT_RATIO * y {
            UpAxis::Z
        } else {
            Self::guess_from_extent(extent)
        }
    }

    /// The guess by extents alone, for a bounding box of size `extent`.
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

/// How much of its footprint a model would stand on with `axis` (0, 1, 2) up: the area of
/// the convex hull of its contact (the points within [`CONTACT_BAND`] of its height above
/// `lo`) across the axis, over the footprint (see the module documentation). Zero when
/// the contact is a point or a line.
pub fn support(points: &[Vec3], lo: Vec3, extent: Vec3, axis: usize) -> f32 {
    let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
    let band = lo[axis] + CONTACT_BAND * extent[axis];
    let mut contact: Vec<[f64; 2]> = points
        .iter()
        .filter(|p| p[axis] <= band)
        .map(|p| [f64::from(p[a]), f64::from(p[b])])
        .collect();
    let floor = FOOTPRINT_FLOOR * extent.max_element();
    let footprint = f64::from(extent[a].max(floor)) * f64::from(extent[b].max(floor));
    if footprint <= 0.0 {
        return 0.0;
    }
    (hull_area(&mut contact) / footprint) as f32
}

/// The area of the convex hull of `points` (reordered), by Andrew's monotone chain.
fn hull_area(points: &mut [[f64; 2]]) -> f64 {
    if points.len() < 3 {
        return 0.0;
    }
    points.sort_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])));
    let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    };
    // Pushes `p`, first dropping the points before it that would not turn left, down to
    // `keep` points.
    let push = |hull: &mut Vec<[f64; 2]>, keep: usize, p: [f64; 2]| {
        while hull.len() >= keep + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
        {
            hull.pop();
        }
        hull.push(p);
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(points.len() + 1);
    // The lower chain left to right, then the upper one back from the rightmost point.
    for &p in points.iter() {
        push(&mut hull, 0, p);
    }
    let lower = hull.len() - 1;
    for &p in points.iter().rev().skip(1) {
        push(&mut hull, lower, p);
    }
    // The last point pushed is the first one again.
    hull.pop();
    if hull.len() < 3 {
        return 0.0;
    }
    let twice: f64 = (0..hull.len())
        .map(|i| {
            let (p, q) = (hull[i], hull[(i + 1) % hull.len()]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    0.5 * twice.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points over an ellipsoid's surface: `centre`, semi-axes `radii`.
    fn ellipsoid(centre: Vec3, radii: Vec3) -> Vec<Vec3> {
        let mut out = Vec::new();
        for i in 0..=16 {
            let theta = std::f32::consts::PI * i as f32 / 16.0;
            for j in 0..32 {
                let phi = std::f32::consts::TAU * j as f32 / 32.0;
                let d = Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    theta.sin() * phi.sin(),
                );
                out.push(centre + d * radii);
            }
        }
        out
    }

    /// Points over the faces of the box `lo`..`hi`, a 6×6 grid on each.
    fn cuboid(lo: Vec3, hi: Vec3) -> Vec<Vec3> {
        let mut out = Vec::new();
        for i in 0..=5 {
            for j in 0..=5 {
                let (u, v) = (i as f32 / 5.0, j as f32 / 5.0);
                for axis in 0..3 {
                    for side in [0.0, 1.0] {
                        let mut t = Vec3::ZERO;
                        t[axis] = side;
                        t[(axis + 1) % 3] = u;
                        t[(axis + 2) % 3] = v;
                        out.push(lo + t * (hi - lo));
                    }
                }
            }
        }
        out
    }

    /// Rings about a vertical (Y) cylinder of `radius` from `y0` to `y1` at `(x, z)`.
    fn leg(x: f32, z: f32, radius: f32, y0: f32, y1: f32) -> Vec<Vec3> {
        let mut out = Vec::new();
        for i in 0..=8 {
            let y = y0 + (y1 - y0) * i as f32 / 8.0;
            for j in 0..12 {
                let a = std::f32::consts::TAU * j as f32 / 12.0;
                out.push(Vec3::new(x + radius * a.cos(), y, z + radius * a.sin()));
            }
        }
        out
    }

    /// A four-legged animal standing Y-up: a long body on four legs, a head up front.
    fn animal() -> Vec<Vec3> {
        let mut out = ellipsoid(Vec3::new(0.0, 0.6, 0.0), Vec3::new(0.5, 0.2, 0.18));
        for (x, z) in [(-0.35, -0.1), (-0.35, 0.1), (0.35, -0.1), (0.35, 0.1)] {
            out.extend(leg(x, z, 0.05, 0.0, 0.55));
        }
        out.extend(ellipsoid(
            Vec3::new(0.6, 0.85, 0.0),
            Vec3::new(0.15, 0.1, 0.08),
        ));
        out
    }

    /// A bust standing Y-up on a square base: shoulders and a head.
    fn bust() -> Vec<Vec3> {
        let mut out = cuboid(Vec3::new(-0.4, 0.0, -0.4), Vec3::new(0.4, 0.15, 0.4));
        out.extend(ellipsoid(
            Vec3::new(0.0, 0.45, 0.0),
            Vec3::new(0.45, 0.3, 0.25),
        ));
        out.extend(ellipsoid(Vec3::new(0.0, 0.95, 0.02), Vec3::splat(0.22)));
        out
    }

    /// `points` turned a quarter about X, so that what was +Y up is +Z up.
    fn to_z_up(points: &[Vec3]) -> Vec<Vec3> {
        points.iter().map(|p| Vec3::new(p.x, -p.z, p.y)).collect()
    }

    #[test]
    fn an_animal_and_a_bust_stand_the_right_way_in_both_conventions() {
        for (name, shape) in [("animal", animal()), ("bust", bust())] {
            assert_eq!(UpAxis::guess_from_points(&shape), UpAxis::Y, "{name} Y-up");
            assert_eq!(
                UpAxis::guess_from_points(&to_z_up(&shape)),
                UpAxis::Z,
                "{name} Z-up"
            );
            // An animal stored Z-up but long in Y, which the extents alone took for Y-up.
            let turned: Vec<Vec3> = to_z_up(&shape)
                .iter()
                .map(|p| Vec3::new(-p.y, p.x, p.z))
                .collect();
            assert_eq!(
                UpAxis::guess_from_points(&turned),
                UpAxis::Z,
                "{name} Z-up along Y"
            );
            // Far from the origin and tiny, the same.
            let moved: Vec<Vec3> = to_z_up(&shape)
                .iter()
                .map(|&p| p * 1e-3 + Vec3::new(50.0, -20.0, 7.0))
                .collect();
            assert_eq!(UpAxis::guess_from_points(&moved), UpAxis::Z, "{name} moved");
        }
    }

    #[test]
    fn supports_measure_the_hull_of_the_contact() {
        // A unit cube stands on a whole face either way.
        let cube = cuboid(Vec3::ZERO, Vec3::ONE);
        for axis in 0..3 {
            let s = support(&cube, Vec3::ZERO, Vec3::ONE, axis);
            assert!((s - 1.0).abs() < 1e-5, "axis {axis}: {s}");
        }
        // A ball touches down at a point (here a small ring: the sampling is coarse), never
        // enough to decide; a plate lying flat (thin in Y) stands on its face,
        // and on its rim only when turned.
        let ball = ellipsoid(Vec3::ZERO, Vec3::ONE);
        let (lo, extent) = (Vec3::splat(-1.0), Vec3::splat(2.0));
        assert!(support(&ball, lo, extent, 1) < MIN_SUPPORT);
        let plate = cuboid(Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, 0.05, 1.5));
        let extent = Vec3::new(2.0, 0.05, 1.5);
        assert!(support(&plate, Vec3::ZERO, extent, 1) > 0.99);
        assert!(support(&plate, Vec3::ZERO, extent, 2) < 0.3);
        assert_eq!(
            UpAxis::guess_from_points(&plate),
            UpAxis::Y,
            "a plate lies as stored"
        );
        assert_eq!(UpAxis::guess_from_points(&ball), UpAxis::Y);
        assert_eq!(UpAxis::guess_from_points(&[]), UpAxis::Y);
        let mut few = [[0.0, 0.0], [1.0, 0.0]];
        assert_eq!(hull_area(&mut few), 0.0);
        let mut square = [
            [0.0, 0.0],
            [1.0, 1.0],
            [0.5, 0.5],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0],
        ];
        assert!((hull_area(&mut square) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_assets_are_guessed_y_up() {
        let assets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
        for name in ["dumbbell.obj", "genus4.obj", "shuttle.obj", "table.obj"] {
            let soup = halfedge::io::read(&assets.join(name)).expect("the asset reads");
            assert_eq!(
                UpAxis::guess_from_points(&soup.positions),
                UpAxis::Y,
                "{name}"
            );
        }
    }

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
