//! The shape diameter function (Shapira, Shamir and Cohen-Or, "Consistent mesh partitioning
//! and skeletonisation using the shape diameter function", 2008): how thick the volume is
//! beneath each face. A leg is thinner than the body it leaves, a handle thinner than its
//! cup, where no crease may tell them apart.
//!
//! # The computation (CGAL's `sdf_values` choices)
//!
//! 1. **Rays.** From each face's centroid, [`RAYS`] rays in a cone of opening [`CONE_ANGLE`]
//!    (120°) about the inward normal, their directions from Vogel's spiral on the unit disk
//!    with radius `i/n` (biased to the cone's axis, so every ray weighs the same). Each ray
//!    runs at most the bounding box's diagonal, through a [`Bvh`].
//! 2. **Accepted hits.** A ray counts when the first face it meets (its own face aside) is
//!    met from behind, i.e. from inside the volume; a ray that leaves through a hole or meets
//!    a face's front (an inner wall the wrong way round, a self-intersection) is dropped.
//! 3. **Outliers.** Of a face's accepted lengths, those within 1.5 median absolute
//!    deviations of their median are averaged; if none is, the median is the value.
//! 4. **Missing values.** A face with no accepted ray takes the mean of its neighbours'
//!    values, spread in rings from the faces that have one; a piece where no face has one
//!    (an open sheet that bounds no volume) takes the largest value of the mesh, or the
//!    bounding box's diagonal when there is none at all.
//! 5. **Smoothing.** One bilateral filter over face rings across edges: a window of
//!    `⌊√(n / 2000)⌋ + 1` rings (capped at [`MAX_WINDOW`], for the proxy path serves large
//!    meshes), spatial weight a Gaussian in rings with σ = window/2, range weight a
//!    Gaussian in value with σ = 1.5 × the window's deviation from the face's value.
//!
//! Values are in the mesh's units. [`ThicknessScale`] maps them to `[0, 1]` as CGAL's
//! segmentation does: linearly between the smallest and largest value, then
//! `log(1 + α·x) / log(1 + α)` with α = 4, which spreads the thin end.
//!
//! Cost: `RAYS` ray casts a face, in parallel over faces taken in the hierarchy's leaf order
//! (consecutive faces are near in space, so their rays read the same nodes while they are
//! in cache) and walked a few rays at a time ([`Bvh::first_hits_with`]); then the filter,
//! whose rings are gathered with one mark per face. Both are linear in faces for a fixed
//! window; nothing is allocated per ray or per face.

use crate::bvh::{Bvh, Hit, TraversalStack};
use glam::Vec3;
use halfedge::{FaceId, Mesh};
use rayon::prelude::*;

/// Rays cast per face.
pub const RAYS: usize = 25;
/// Opening angle of each face's cone of rays, in radians (120°).
pub const CONE_ANGLE: f32 = 2.0 * std::f32::consts::FRAC_PI_3;
/// Accepted lengths within this many median absolute deviations of the median are kept.
const MAD_FACTOR: f32 = 1.5;
/// The widest smoothing window, in face rings.
pub const MAX_WINDOW: usize = 6;
/// The log normalisation's α.
const LOG_ALPHA: f32 = 4.0;

/// The shape diameter of every face of a mesh.
#[derive(Clone, Debug)]
pub struct ShapeDiameter {
    values: Vec<f32>,
    raw_missing: usize,
}

impl ShapeDiameter {
    /// Computes the shape diameter of every face of `mesh` (see the module docs).
    pub fn new(mesh: &Mesh) -> Self {
        let bvh = Bvh::new(mesh.positions(), mesh.triangles());
        let raw = cast_all(mesh, &bvh);
        let raw_missing = raw.iter().filter(|v| v.is_none()).count();
        let filled = fill_missing(mesh, raw, bvh.local_unit() as f32);
        let values = bilateral(mesh, &filled, window(mesh.num_faces()));
        ShapeDiameter {
            values,
            raw_missing,
        }
    }

    /// The value of each face, in the mesh's units, indexed by face.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The value of face `f`.
    pub fn of(&self, f: FaceId) -> f32 {
        self.values[f.idx()]
    }

    /// Faces none of whose rays were accepted (their values come from their neighbours).
    pub fn missing(&self) -> usize {
        self.raw_missing
    }

    /// Every value mapped to `[0, 1]` by the [`ThicknessScale`] spanning them; all zeros
    /// where every value is the same.
    pub fn normalised(&self) -> Vec<f32> {
        match ThicknessScale::spanning(self.values.iter().copied()) {
            Some(scale) => self.values.iter().map(|&v| scale.normalise(v)).collect(),
            None => vec![0.0; self.values.len()],
        }
    }
}

/// The map of thickness values onto `[0, 1]` that CGAL's segmentation uses: linear between
/// the smallest value `lo` and the largest `hi`, then `log(1 + α·x) / log(1 + α)` with
/// α = 4, which spreads the thin end. Shared by [`ShapeDiameter::normalised`] and whatever
/// shows values on a ramp (the window's Display ▸ Thickness and its legend).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThicknessScale {
    /// The value mapped to 0.
    pub lo: f32,
    /// The value mapped to 1.
    pub hi: f32,
}

impl ThicknessScale {
    /// The scale from the smallest to the largest finite value of `values`; `None` when
    /// there is none.
    pub fn spanning(values: impl IntoIterator<Item = f32>) -> Option<Self> {
        values
            .into_iter()
            .filter(|v| v.is_finite())
            .fold(None, |span, v| {
                Some(span.map_or(Self { lo: v, hi: v }, |s: Self| Self {
                    lo: s.lo.min(v),
                    hi: s.hi.max(v),
                }))
            })
    }

    /// `v` on the scale, in `[0, 1]` (values outside the span are clamped to its ends); 0
    /// for every value when the span is empty (`lo == hi`).
    pub fn normalise(&self, v: f32) -> f32 {
        let span = self.hi - self.lo;
        if span.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return 0.0;
        }
        let x = (v.clamp(self.lo, self.hi) - self.lo) / span;
        (1.0 + LOG_ALPHA * x).ln() / (1.0 + LOG_ALPHA).ln()
    }

    /// The value that [`ThicknessScale::normalise`] maps to `t` (clamped to `[0, 1]`): its
    /// inverse, `lo + (hi − lo)·((1 + α)^t − 1)/α`, for a legend's marks.
    pub fn value_at(&self, t: f32) -> f32 {
        let x = ((1.0 + LOG_ALPHA).powf(t.clamp(0.0, 1.0)) - 1.0) / LOG_ALPHA;
        self.lo + (self.hi - self.lo) * x
    }
}

/// Meshes of up to this many faces get their own shape diameter in [`face_thickness`];
/// larger ones that of a proxy of [`THICKNESS_PROXY_FACES`] faces.
pub const THICKNESS_EXACT_MAX: usize = 50_000;
/// The size of the proxy [`face_thickness`] measures a large mesh on.
pub const THICKNESS_PROXY_FACES: usize = 25_000;

/// The shape diameter of every face of `mesh`, in the mesh's units, at a cost linear in its
/// faces: a mesh of up to [`THICKNESS_EXACT_MAX`] faces is measured itself; a larger one
/// (a scan, whose thickness does not change with its resolution) is simplified to a proxy
/// of about [`THICKNESS_PROXY_FACES`] faces (`halfedge::simplify`, the proxy path's
/// simplification), measured there, and each face takes the value of the proxy face it was
/// merged into. Where the simplification refuses the mesh, the mesh is measured itself.
pub fn face_thickness(mesh: &Mesh) -> Vec<f32> {
    if mesh.num_faces() > THICKNESS_EXACT_MAX
        && let Ok(proxy) = halfedge::simplify::simplify(mesh, THICKNESS_PROXY_FACES)
    {
        let values = ShapeDiameter::new(&proxy.mesh);
        return proxy.face_map.iter().map(|&p| values.of(p)).collect();
    }
    ShapeDiameter::new(mesh).values
}

/// The smoothing window for a mesh of `faces` faces, in rings.
fn window(faces: usize) -> usize {
    (((faces as f64 / 2000.0).sqrt()) as usize + 1).min(MAX_WINDOW)
}

/// The ray directions of the cone about the z axis: Vogel's spiral, radius `i/n`.
fn cone_directions() -> [Vec3; RAYS] {
    let golden = (3.0 - 5f32.sqrt()) * std::f32::consts::PI;
    let (axis, spread) = ((CONE_ANGLE / 2.0).cos(), (CONE_ANGLE / 2.0).sin());
    std::array::from_fn(|i| {
        let (r, q) = (i as f32 / RAYS as f32, i as f32 * golden);
        Vec3::new(spread * r * q.cos(), spread * r * q.sin(), axis).normalize()
    })
}

/// The raw value of every face (in the mesh's units), `None` where no ray was accepted.
/// Faces are cast in the hierarchy's leaf order, so that consecutive faces, near in space,
/// walk mostly the same nodes while they are in cache.
fn cast_all(mesh: &Mesh, bvh: &Bvh) -> Vec<Option<f32>> {
    let cone = cone_directions();
    let unit = bvh.local_unit() as f32;
    let n = mesh.num_faces();
    let mut order: Vec<u32> = Vec::with_capacity(n);
    let mut listed = vec![false; n];
    for f in bvh.faces_in_leaf_order() {
        order.push(f);
        listed[f as usize] = true;
    }
    order.extend((0..n as u32).filter(|&f| !listed[f as usize]));
    let values: Vec<Option<f32>> = order
        .par_iter()
        .with_min_len(256)
        .map_init(Scratch::default, |scratch, &f| {
            let face = FaceId(f);
            let normal = mesh.face_normal(face);
            if normal == Vec3::ZERO {
                return None;
            }
            let origin = bvh.to_local(mesh.face_centroid(face));
            cast_face(bvh, scratch, origin, -normal, f, &cone);
            robust_mean(&mut scratch.lengths).map(|v| v * unit)
        })
        .collect();
    let mut raw = vec![None; n];
    for (&f, v) in order.iter().zip(values) {
        raw[f as usize] = v;
    }
    raw
}

/// Casts the cone about `inward` from `origin` and pushes the accepted lengths, in the
/// cone's order.
fn cast_face(
    bvh: &Bvh,
    scratch: &mut Scratch,
    origin: Vec3,
    inward: Vec3,
    face: u32,
    cone: &[Vec3; RAYS],
) {
    let (u, v) = inward.any_orthonormal_pair();
    let dirs = cone.map(|d| (u * d.x + v * d.y + inward * d.z).normalize());
    bvh.first_hits_with(
        &mut scratch.stack,
        origin,
        &dirs,
        1.0,
        face,
        &mut scratch.hits,
    );
    scratch.lengths.clear();
    scratch.lengths.extend(
        scratch
            .hits
            .iter()
            .flatten()
            .filter(|hit| hit.from_behind)
            .map(|hit| hit.t),
    );
}

/// One thread's buffers for [`cast_face`].
#[derive(Default)]
struct Scratch {
    stack: TraversalStack,
    hits: Vec<Option<Hit>>,
    lengths: Vec<f32>,
}

/// The mean of the lengths within [`MAD_FACTOR`] median absolute deviations of their median
/// (the median itself when none is); `None` for no lengths.
fn robust_mean(lengths: &mut [f32]) -> Option<f32> {
    let median = median_of(lengths)?;
    let mut deviations: Vec<f32> = lengths.iter().map(|l| (l - median).abs()).collect();
    let mad = median_of(&mut deviations).unwrap_or(0.0);
    let (mut sum, mut count) = (0.0f32, 0usize);
    for &l in lengths.iter() {
        if (l - median).abs() <= mad * MAD_FACTOR {
            sum += l;
            count += 1;
        }
    }
    Some(if count > 0 {
        sum / count as f32
    } else {
        median
    })
}

/// The median (the mean of the middle two for an even count); reorders `values`.
fn median_of(values: &mut [f32]) -> Option<f32> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let half = n / 2;
    let (below, mid, _) = values.select_nth_unstable_by(half, f32::total_cmp);
    let mut m = *mid;
    if n.is_multiple_of(2) {
        let lower = below.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        m = (m + lower) / 2.0;
    }
    Some(m)
}

/// Fills the faces without a value from their neighbours, ring by ring (module docs, step 4).
fn fill_missing(mesh: &Mesh, raw: Vec<Option<f32>>, diagonal: f32) -> Vec<f32> {
    let fallback = raw
        .iter()
        .flatten()
        .copied()
        .fold(None, |m: Option<f32>, v| Some(m.map_or(v, |m| m.max(v))));
    let mut values = raw;
    loop {
        let mut next = values.clone();
        let mut changed = false;
        for f in 0..mesh.num_faces() {
            if values[f].is_some() {
                continue;
            }
            let known: Vec<f32> = mesh
                .face_neighbours(FaceId::new(f))
                .iter()
                .flatten()
                .filter_map(|g| values[g.idx()])
                .collect();
            if !known.is_empty() {
                next[f] = Some(known.iter().sum::<f32>() / known.len() as f32);
                changed = true;
            }
        }
        values = next;
        if !changed {
            break;
        }
    }
    let rest = fallback.unwrap_or(diagonal);
    values.into_iter().map(|v| v.unwrap_or(rest)).collect()
}

/// One bilateral filter over `window` rings of edge neighbours (module docs, step 5).
/// Faces are filtered in a few chunks per thread, each with its own marks of the faces
/// gathered (one word per face of the mesh, so that membership costs one read).
fn bilateral(mesh: &Mesh, values: &[f32], window: usize) -> Vec<f32> {
    let n = mesh.num_faces();
    let spatial: Vec<f32> = (0..=window)
        .map(|level| gaussian(level as f32, window as f32 / 2.0))
        .collect();
    let chunk = n.div_ceil(4 * rayon::current_num_threads().max(1)).max(256);
    let mut out = vec![0.0f32; n];
    out.par_chunks_mut(chunk).enumerate().for_each(|(c, out)| {
        let mut rings = Rings {
            ring: Vec::new(),
            marks: vec![0; n],
        };
        for (i, slot) in out.iter_mut().enumerate() {
            let f = c * chunk + i;
            rings.gather(mesh, f as u32, window);
            *slot = filter_one(&rings.ring, values, values[f], &spatial);
        }
    });
    out
}

/// The filtered value of one face from its window (`(face, ring)` pairs, the face first),
/// with the spatial weight of each ring in `spatial`.
fn filter_one(ring: &[(u32, u32)], values: &[f32], centre: f32, spatial: &[f32]) -> f32 {
    let deviation = (ring
        .iter()
        .map(|&(g, _)| (values[g as usize] - centre).powi(2))
        .sum::<f32>()
        / ring.len() as f32)
        .sqrt();
    if deviation == 0.0 {
        return centre;
    }
    let range_sigma = 1.5 * deviation;
    let (mut sum, mut weights) = (0.0f32, 0.0f32);
    for &(g, level) in ring {
        let v = values[g as usize];
        let w = spatial[level as usize] * gaussian(v - centre, range_sigma);
        sum += v * w;
        weights += w;
    }
    sum / weights
}

fn gaussian(x: f32, sigma: f32) -> f32 {
    (-0.5 * (x / sigma).powi(2)).exp()
}

/// A face's window of rings, and the marks that say which faces it holds.
struct Rings {
    /// The faces within the window with their ring (0 for the centre), ring by ring.
    ring: Vec<(u32, u32)>,
    /// `marks[g] == f + 1` when face `g` is in face `f`'s window.
    marks: Vec<u32>,
}

impl Rings {
    /// Gathers the faces within `window` rings of `f` across edges, breadth first.
    fn gather(&mut self, mesh: &Mesh, f: u32, window: usize) {
        let mark = f + 1;
        self.ring.clear();
        self.ring.push((f, 0));
        self.marks[f as usize] = mark;
        let mut start = 0;
        for level in 1..=window as u32 {
            let end = self.ring.len();
            for i in start..end {
                for g in mesh
                    .face_neighbours(FaceId(self.ring[i].0))
                    .into_iter()
                    .flatten()
                {
                    if self.marks[g.idx()] != mark {
                        self.marks[g.idx()] = mark;
                        self.ring.push((g.0, level));
                    }
                }
            }
            start = end;
        }
    }
}

/// A box of side 2 (the cube of `halfedge::shapes`, scaled) and a rod 0.2 × 0.2 × 3 whose
/// corner is at `rod_at`, as one soup: the box's polygons first, then the rod's.
#[cfg(test)]
pub(crate) fn box_and_rod(rod_at: Vec3) -> halfedge::PolygonSoup {
    let mut soup = halfedge::shapes::cube();
    soup.positions.iter_mut().for_each(|p| *p *= 2.0);
    let rod = halfedge::shapes::cube();
    let base = soup.positions.len() as u32;
    for p in &rod.positions {
        soup.positions.push(*p * Vec3::new(0.2, 0.2, 3.0) + rod_at);
    }
    for p in 0..rod.num_polygons() {
        let corners: Vec<u32> = rod.polygon(p).iter().map(|c| c + base).collect();
        soup.push_polygon(&corners);
    }
    soup
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::shapes;

    fn mesh_of(soup: halfedge::PolygonSoup) -> Mesh {
        Mesh::from_soup(&soup).expect("mesh").0
    }

    #[test]
    fn a_sphere_is_as_thick_as_the_chords_of_its_cone() {
        // From a point of a sphere of radius r, a ray at angle θ to the inward normal meets
        // the sphere again after 2r·cos θ. Vogel's radii i/n of sin 60° give θ with
        // sin θ = (i/n)·sin 60°, so the mean chord is known in closed form.
        let mut soup = shapes::icosphere(4);
        soup.positions.iter_mut().for_each(|p| *p *= 3.0);
        let sdf = ShapeDiameter::new(&mesh_of(soup));
        let chords: Vec<f32> = cone_directions().iter().map(|d| 2.0 * 3.0 * d.z).collect();
        let mut sorted = chords.clone();
        let expected = robust_mean(&mut sorted).unwrap();
        assert_eq!(sdf.missing(), 0);
        for &v in sdf.values() {
            assert!(
                (v - expected).abs() < 0.03 * expected,
                "{v} against {expected}"
            );
        }
    }

    #[test]
    fn a_scan_sized_mesh_is_measured_on_its_proxy_with_the_same_values() {
        // An icosphere of 81,920 faces is above THICKNESS_EXACT_MAX: its values come from a
        // 25,000-face proxy and must still be the sphere's chords (within the proxy's
        // departure from the sphere).
        let mut soup = shapes::icosphere(6);
        soup.positions.iter_mut().for_each(|p| *p *= 3.0);
        let mesh = mesh_of(soup);
        assert!(mesh.num_faces() > THICKNESS_EXACT_MAX);
        let values = face_thickness(&mesh);
        assert_eq!(values.len(), mesh.num_faces());
        let chords: Vec<f32> = cone_directions().iter().map(|d| 2.0 * 3.0 * d.z).collect();
        let mut sorted = chords.clone();
        let expected = robust_mean(&mut sorted).unwrap();
        for &v in &values {
            assert!(
                (v - expected).abs() < 0.05 * expected,
                "{v} against {expected}"
            );
        }
    }

    #[test]
    fn a_thin_rod_on_a_thick_box_is_thinner() {
        // A box of side 2 with a 0.2 × 0.2 rod standing on it, one closed surface made of two
        // touching closed pieces: the rod's faces are about ten times thinner.
        let mesh = mesh_of(box_and_rod(Vec3::new(0.0, 0.0, 2.5)));
        let sdf = ShapeDiameter::new(&mesh);
        let (mut body, mut rod) = (Vec::new(), Vec::new());
        for f in 0..mesh.num_faces() {
            let c = mesh.face_centroid(FaceId::new(f));
            if c.z > 2.5 {
                rod.push(sdf.values()[f]);
            } else if c.z < 0.5 {
                body.push(sdf.values()[f]);
            }
        }
        let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
        assert!(mean(&rod) < 0.4, "rod {}", mean(&rod));
        assert!(mean(&body) > 1.0, "body {}", mean(&body));
        let n = sdf.normalised();
        assert!(n.iter().all(|v| (0.0..=1.0).contains(v)));
    }

    #[test]
    fn an_open_sheet_has_no_accepted_ray_and_a_fallback_value() {
        let mesh = mesh_of(shapes::grid(4, 4));
        let sdf = ShapeDiameter::new(&mesh);
        assert_eq!(sdf.missing(), mesh.num_faces());
        let (lo, hi) = mesh.bounding_box();
        let diagonal = (hi - lo).length();
        assert!(
            sdf.values()
                .iter()
                .all(|&v| (v - diagonal).abs() < 1e-4 * diagonal)
        );
        assert!(sdf.normalised().iter().all(|&v| v == 0.0));
    }

    #[test]
    fn the_scale_spreads_the_thin_end_and_inverts() {
        let scale = ThicknessScale::spanning([2.0, f32::NAN, 0.5, 1.0]).expect("finite values");
        assert_eq!(scale, ThicknessScale { lo: 0.5, hi: 2.0 });
        assert_eq!(scale.normalise(0.5), 0.0);
        assert_eq!(scale.normalise(2.0), 1.0);
        // A quarter of the span is log(2)/log(5) = 0.4307 of the scale: the thin end spread.
        assert!((scale.normalise(0.875) - 2f32.ln() / 5f32.ln()).abs() < 1e-6);
        assert_eq!(scale.normalise(-3.0), 0.0, "clamped below");
        assert_eq!(scale.normalise(9.0), 1.0, "clamped above");
        for t in [0.0, 0.1, 0.5, 0.9, 1.0] {
            assert!((scale.normalise(scale.value_at(t)) - t).abs() < 1e-5, "{t}");
        }
        // Halfway on the scale is (√5 − 1)/4 = 0.309 of the span.
        assert!((scale.value_at(0.5) - (0.5 + 1.5 * (5f32.sqrt() - 1.0) / 4.0)).abs() < 1e-6);
        let flat = ThicknessScale { lo: 1.0, hi: 1.0 };
        assert_eq!(flat.normalise(1.0), 0.0);
        assert_eq!(ThicknessScale::spanning([f32::INFINITY]), None);
    }

    #[test]
    fn the_robust_mean_drops_the_far_lengths() {
        let mut lengths = [1.0, 1.1, 0.9, 1.0, 9.0];
        assert!((robust_mean(&mut lengths).unwrap() - 1.0).abs() < 1e-6);
        assert_eq!(robust_mean(&mut []), None);
        assert_eq!(median_of(&mut [4.0, 1.0, 3.0, 2.0]), Some(2.5));
    }
}
