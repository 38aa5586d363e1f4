//! Limb candidates: splits of a patch that cut off one protruding part at its base, for the
//! automatic mode to weigh before it leaves a patch whole (issue 24).
//!
//! The cheapest cuts by normalised cost run between two far-apart representatives, through
//! the band where both are about equally near; on a body with a limb and no crease at its
//! base that band may lie across the body instead. A limb is recognised by its girth: going
//! from a limb's tip `e` into the body, the geodesic distance `r(f)` from `e` grows along
//! the limb while the length of the level set `r = d` (the limb's girth) stays about the
//! same, and jumps where the limb meets the body.
//!
//! # The candidate
//!
//! For the distance row `r` of an extremity `e` (one of the far-apart faces the pair
//! candidates use) over the patch:
//!
//! 1. **Girth profile.** The faces' areas are binned by `r` into [`BINS`] bins over
//!    `[0, max r]`. `A(d)` is the area nearer than `d`, and the girth `L(d)` is the area of
//!    the two bins below `d` over their width (a level set's length times a width is an
//!    area).
//! 2. **Base.** The base is the `d` that maximises `A(d) / L(d)²` while the limb side holds
//!    at least [`MIN_SHARE`] and less than half of the patch's area. The ratio is the limb's length over its girth
//!    (a cylinder of radius ρ and length ℓ gives ℓ / 2πρ): it grows along a limb and falls
//!    once the level set widens into the body.
//! 3. **Split.** A binary [`FuzzySplit`] whose first patch is `e`'s side: its first row is
//!    `r` and its second `2d − r` (floored at a tiny positive length), so that a face is as
//!    near both at `r = d`, the fuzzy band is `|r − d| < 2εd` and every face beyond `2d` is
//!    certainly on the body's side. The caller cuts it through that band by the minimum cut
//!    (the boundary then follows the concave fillet at the limb's base where there is one)
//!    and scores it for salience like any other cut.
//!
//! Cost: linear in the patch's faces per extremity, on rows the pair candidates computed.

use crate::fuzzy::FuzzySplit;

/// Bins of the girth profile.
pub const BINS: usize = 32;

/// The least share of the patch's area a limb holds: nearer the tip, a few faces make the
/// girth profile noise.
pub const MIN_SHARE: f64 = 0.02;

/// The limb split of the patch cut off at its base as seen from the extremity `tip`, whose
/// distance row over the patch is `row`, with the faces' `areas`, classified with
/// `epsilon`; with the limb's length over its girth (higher: more limb-like). `far` is the
/// face that stands for the body's side (the face farthest from `tip`). `None` when the
/// row has no finite positive distance or no level below half the area.
pub fn limb_split(tip: u32, row: &[f32], areas: &[f32], epsilon: f32) -> Option<(f64, FuzzySplit)> {
    let (far, max) = row.iter().enumerate().filter(|(_, d)| d.is_finite()).fold(
        (tip as usize, 0f32),
        |best, (f, &d)| {
            if d > best.1 { (f, d) } else { best }
        },
    );
    if max <= 0.0 {
        return None;
    }
    let width = max as f64 / BINS as f64;
    let mut bins = [0f64; BINS];
    let mut total = 0f64;
    for (&d, &a) in row.iter().zip(areas) {
        if d.is_finite() {
            let b = ((d as f64 / width) as usize).min(BINS - 1);
            bins[b] += a as f64;
        }
        total += a as f64;
    }
    let base = best_base(&bins, total, width)?;
    let level = base.0;
    let floor = max * 1e-6;
    let body: Vec<f32> = row
        .iter()
        .map(|&d| {
            if d.is_finite() {
                (2.0 * level - d).max(floor)
            } else {
                floor
            }
        })
        .collect();
    let split =
        FuzzySplit::from_representatives(vec![tip, far as u32], vec![row.to_vec(), body], epsilon);
    Some((base.1, split))
}

/// The level `d` (a bin's upper edge) that maximises `A(d) / L(d)²` with `A(d)` below half
/// of `total`, and that ratio; bins of `width`.
fn best_base(bins: &[f64; BINS], total: f64, width: f64) -> Option<(f32, f64)> {
    let mut inside = 0f64;
    let mut best: Option<(f32, f64)> = None;
    for b in 0..BINS - 1 {
        inside += bins[b];
        if inside >= 0.5 * total {
            break;
        }
        // The girth just below the bin's upper edge: the bin and the one before it (bins
        // past the edge would see the body's girth before the limb ends).
        let lo = b.saturating_sub(1);
        let around: f64 = bins[lo..=b].iter().sum();
        let girth = around / (width * (b - lo + 1) as f64);
        if girth <= 0.0 || inside < MIN_SHARE * total {
            continue;
        }
        let ratio = inside / (girth * girth);
        if best.is_none_or(|(_, r)| ratio > r) {
            best = Some((((b + 1) as f64 * width) as f32, ratio));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::FUZZY;

    /// A tube of girth 1 for distances 0..3 from its tip, then a body of girth 10 out to
    /// distance 8: one face per 0.01 of distance, of area equal to the girth there.
    fn tube_on_body() -> (Vec<f32>, Vec<f32>) {
        let mut row = Vec::new();
        let mut areas = Vec::new();
        for i in 0..800 {
            let d = i as f32 * 0.01;
            row.push(d);
            areas.push(if d < 3.0 { 1.0 } else { 10.0 });
        }
        (row, areas)
    }

    #[test]
    fn the_base_is_where_the_girth_jumps() {
        let (row, areas) = tube_on_body();
        let (ratio, split) = limb_split(0, &row, &areas, 0.1).expect("a limb");
        assert!(ratio > 0.0, "{ratio}");
        // Faces well inside the tube are the limb's, faces well inside the body are not, and
        // the fuzzy band lies about distance 3.
        assert_eq!(split.labels[100], 0);
        assert_eq!(split.labels[600], 1);
        let fuzzy: Vec<usize> = (0..row.len())
            .filter(|&f| split.labels[f] == FUZZY)
            .collect();
        let (lo, hi) = (fuzzy[0] as f32 * 0.01, *fuzzy.last().unwrap() as f32 * 0.01);
        assert!(lo > 2.0 && hi < 4.0 && lo < 3.1 && hi > 2.9, "{lo}..{hi}");
        assert_eq!(split.representatives, vec![0, 799]);
    }

    #[test]
    fn a_row_with_no_distance_has_no_limb() {
        assert!(limb_split(0, &[0.0, 0.0], &[1.0, 1.0], 0.1).is_none());
        assert!(limb_split(0, &[0.0, f32::INFINITY], &[1.0, 1.0], 0.1).is_none());
    }
}
