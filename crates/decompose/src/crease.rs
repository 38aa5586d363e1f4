//! The crease rules, in one precision (f32, the dual graph's): what the hierarchy's arc
//! lengths and cuts, the proxy path's boundary bands and the hand corrections all read of
//! the surface between two faces (`docs/algorithm.md` §2 and §5).
//!
//! - [`is_concave`]: the edge from face `i` to face `j` bends concavely when `j`'s centroid
//!   lies on the side `i`'s normal points to.
//! - [`angular_distance`]: `Ang = η·(1 − cos α)`, α the angle between the normals, η = 1 on
//!   a concave edge and `eta_convex` on a convex one; 0 when either face has no normal (a
//!   zero-area face carries no crease information).
//! - [`capacity`]: the min-cut capacity `1 / (1 + Ang / avg(Ang))` of an arc in a set of
//!   mean angular distance `avg(Ang)`: low along concave creases, 1 everywhere on a flat set.
//!
//! The terms are computed in f32 and the capacity's quotient is widened to f64 for the
//! flow networks. Sums of many terms (a mean over a patch or a mesh) are accumulated in f64
//! by their callers.

use glam::Vec3;

/// Whether the edge from the face of normal `ni` and centroid `ci` to the face of centroid
/// `cj` bends concavely.
#[inline]
pub fn is_concave(ni: Vec3, ci: Vec3, cj: Vec3) -> bool {
    (cj - ci).dot(ni) > 0.0
}

/// `η·(1 − cos α)` between unit normals `ni` and `nj` (zero for a face without area),
/// η = 1 when `concave`, `eta_convex` otherwise.
#[inline]
pub fn angular_distance(ni: Vec3, nj: Vec3, concave: bool, eta_convex: f32) -> f32 {
    if ni == Vec3::ZERO || nj == Vec3::ZERO {
        return 0.0;
    }
    let cos = ni.dot(nj).clamp(-1.0, 1.0);
    let eta = if concave { 1.0 } else { eta_convex };
    eta * (1.0 - cos)
}

/// The min-cut capacity `1 / (1 + ang / avg_ang)` of an arc of angular distance `ang`; 1
/// when `avg_ang` is 0 (a flat set).
#[inline]
pub fn capacity(ang: f32, avg_ang: f32) -> f64 {
    if avg_ang > 0.0 {
        1.0 / (1.0 + (ang / avg_ang) as f64)
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_right_angle_costs_one_concave_and_eta_convex() {
        let (up, side) = (Vec3::Z, Vec3::X);
        // Face i at the origin facing up; face j beside it, raised (concave) or lowered.
        let concave = is_concave(up, Vec3::ZERO, Vec3::new(1.0, 0.0, 0.5));
        let convex = is_concave(up, Vec3::ZERO, Vec3::new(1.0, 0.0, -0.5));
        assert!(concave && !convex);
        assert_eq!(angular_distance(up, side, true, 0.1), 1.0);
        assert!((angular_distance(up, side, false, 0.1) - 0.1).abs() < 1e-7);
        assert_eq!(angular_distance(up, up, true, 0.1), 0.0);
        assert_eq!(angular_distance(Vec3::ZERO, up, true, 0.1), 0.0);
    }

    #[test]
    fn the_capacity_halves_at_the_mean_and_is_one_on_a_flat_set() {
        assert_eq!(capacity(0.5, 0.5), 0.5);
        assert_eq!(capacity(0.0, 0.5), 1.0);
        assert_eq!(capacity(3.0, 0.0), 1.0);
        assert!((capacity(1.0, 0.25) - 0.2).abs() < 1e-12);
    }
}
