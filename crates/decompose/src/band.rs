//! The minimum cut through a band of faces: the decomposition's boundary cut
//! (`docs/algorithm.md` §5) on a set of faces the caller chooses instead of a fuzzy region. Hand
//! correction ([`crate::refine`]) and the full-resolution refinement of the
//! multi-resolution path ([`crate::multires`]) are both built on it.
//!
//! # The network
//!
//! One node per face given, each [`Tie::Free`] or tied to the source or to the sink by an
//! arc of infinite capacity; one arc per mesh edge between two given faces, with the
//! decomposition's min-cut capacity
//!
//! `Cap = 1 / (1 + Ang / avg(Ang))`, `Ang = η·(1 − cos α)`,
//!
//! α the dihedral angle, η = 1 on concave edges and `eta_convex` on convex ones, exactly as
//! [`crate::dual`] and [`crate::boundary`] define them, so a cut prefers concave creases.
//! The average is the caller's choice ([`Capacities`]): over a patch when a patch is split
//! (as the hierarchy would split it), over the whole mesh when boundaries are moved.
//! Faces not given are walls that no flow crosses. Normals and centroids are computed for
//! the given faces only (in f64, from the mesh's positions), so a cut costs time and
//! memory in proportion to its band, not to the mesh: a narrow band around the boundaries
//! of a 5,000,000-face mesh needs no dual graph of the whole mesh.
//!
//! # Pieces
//!
//! A minimum cut splits into independent cuts of the network's connected pieces. A piece
//! tied to both terminals is cut ([`Side::Source`] / [`Side::Sink`]); a piece tied to one
//! terminal only, or to none, is reported as such ([`Side::SourceOnly`],
//! [`Side::SinkOnly`], [`Side::Untied`]), so that each caller decides what such a piece
//! means (a split gives a piece holding only second seeds to the new patch; moving a
//! boundary leaves a piece that touches one patch alone as it was).
//!
//! # Moving boundaries inside a band
//!
//! [`relabel_band`] puts every boundary inside a [`Band`] onto the band's minimum cut, one
//! pair of adjacent labels `(a, b)` at a time in ascending order: the band's faces of label
//! `a` or `b` are free, the faces just outside the band are tied to the source (label `a`)
//! or the sink (label `b`), and the free faces take the label of their side of the cut.

use crate::crease;
use crate::error::{Error, LabelError, MeshError, Result};
use crate::maxflow::{FlowNetwork, INFINITE_CAPACITY, MaxFlowMethod};
use glam::Vec3;
use halfedge::{FaceId, Mesh};
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};

/// How a face of a band network is attached to the terminals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tie {
    /// Goes to whichever side of the cut is cheaper.
    Free,
    /// Tied to the source by an arc of infinite capacity.
    Source,
    /// Tied to the sink by an arc of infinite capacity.
    Sink,
}

/// Where a face of a band network ended up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// On the source side of the minimum cut of a piece tied to both terminals.
    Source,
    /// On the sink side of the minimum cut of a piece tied to both terminals.
    Sink,
    /// In a piece tied to the source only (nothing to cut).
    SourceOnly,
    /// In a piece tied to the sink only (nothing to cut).
    SinkOnly,
    /// In a piece tied to neither terminal.
    Untied,
}

/// The scale of the min-cut capacities `Cap = 1 / (1 + Ang / avg_ang)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capacities {
    /// η on convex edges (`Params::eta_convex`); concave edges have η = 1.
    pub eta_convex: f32,
    /// The mean angular distance the capacities are measured against; 0 makes every
    /// capacity 1 (a flat patch).
    pub avg_ang: f32,
}

impl Capacities {
    /// The mean `Ang` over the arcs from each face of `faces` to a neighbour `g` with
    /// `inside(g)` (each interior edge counted from both sides, as [`crate::dual::DualGraph`]
    /// counts its stored arcs), with `eta_convex`. Fails on a face out of range.
    pub fn over_faces(
        mesh: &Mesh,
        faces: &[u32],
        inside: impl Fn(usize) -> bool,
        eta_convex: f32,
    ) -> Result<Self> {
        let nf = mesh.num_faces();
        if let Some(&f) = faces.iter().find(|&&f| f as usize >= nf) {
            return Err(MeshError::FaceOutOfRange {
                face: f as usize,
                num_faces: nf,
            }
            .into());
        }
        let (mut sum, mut arcs) = (0f64, 0usize);
        for &f in faces {
            let (nf, cf) = face_frame(mesh, f as usize);
            for h in mesh.face_halfedges(FaceId(f)) {
                let Some(o) = mesh.opposite(h) else { continue };
                let g = mesh.face(o).idx();
                if inside(g) {
                    let (ng, cg) = face_frame(mesh, g);
                    sum += angular_distance((nf, cf), (ng, cg), eta_convex) as f64;
                    arcs += 1;
                }
            }
        }
        Ok(Capacities::with_mean(eta_convex, sum, arcs))
    }

    /// The mean `Ang` over every interior edge of `mesh` (from both sides), summed in
    /// parallel over fixed chunks of faces and reduced in order, so the same on any number
    /// of threads. Stores nothing per face.
    pub fn over_mesh(mesh: &Mesh, eta_convex: f32) -> Self {
        const CHUNK: usize = 1 << 14;
        let nf = mesh.num_faces();
        let starts: Vec<usize> = (0..nf).step_by(CHUNK).collect();
        let partial: Vec<(f64, usize)> = starts
            .par_iter()
            .map(|&start| {
                let (mut sum, mut arcs) = (0f64, 0usize);
                for f in start..(start + CHUNK).min(nf) {
                    let frame = face_frame(mesh, f);
                    for h in mesh.face_halfedges(FaceId::new(f)) {
                        let Some(o) = mesh.opposite(h) else { continue };
                        let other = face_frame(mesh, mesh.face(o).idx());
                        sum += angular_distance(frame, other, eta_convex) as f64;
                        arcs += 1;
                    }
                }
                (sum, arcs)
            })
            .collect();
        let (sum, arcs) = partial
            .iter()
            .fold((0f64, 0usize), |(s, a), &(ps, pa)| (s + ps, a + pa));
        Capacities::with_mean(eta_convex, sum, arcs)
    }

    /// The capacities of a set whose `arcs` arcs sum to `sum` angular distance.
    fn with_mean(eta_convex: f32, sum: f64, arcs: usize) -> Self {
        Capacities {
            eta_convex,
            avg_ang: if arcs > 0 {
                (sum / arcs as f64) as f32
            } else {
                0.0
            },
        }
    }

    /// The capacity of an arc of angular distance `ang` ([`crease::capacity`]).
    #[inline]
    pub fn capacity(&self, ang: f32) -> f64 {
        crease::capacity(ang, self.avg_ang)
    }
}

/// Unit normal (zero for a zero-area face) and centroid of face `f`.
#[inline]
fn face_frame(mesh: &Mesh, f: usize) -> (Vec3, Vec3) {
    let [a, b, c] = mesh.face_positions(FaceId::new(f));
    ((b - a).cross(c - a).normalize_or_zero(), (a + b + c) / 3.0)
}

/// The angular distance from face `i` to face `j` ([`crease::angular_distance`], concave
/// by [`crease::is_concave`]).
#[inline]
fn angular_distance((ni, ci): (Vec3, Vec3), (nj, cj): (Vec3, Vec3), eta_convex: f32) -> f32 {
    crease::angular_distance(ni, nj, crease::is_concave(ni, ci, cj), eta_convex)
}

/// The result of [`BandCutter::cut`].
#[derive(Clone, Debug, PartialEq)]
pub struct BandCut {
    /// The side of each face, in the order the faces were given.
    pub sides: Vec<Side>,
    /// The capacity of the cut (the maximum flow), summed over the pieces.
    pub capacity: f64,
}

/// Minimum cuts through sets of faces of one mesh, reusing a face-indexed scratch map
/// between cuts (4 bytes per mesh face).
#[derive(Clone, Debug)]
pub struct BandCutter {
    /// Network node of each mesh face; `u32::MAX` outside the current band.
    local: Vec<u32>,
}

impl BandCutter {
    /// A cutter for a mesh of `num_faces` faces.
    pub fn new(num_faces: usize) -> Self {
        BandCutter {
            local: vec![u32::MAX; num_faces],
        }
    }

    /// The minimum cut through `faces` (each once) with the given `ties` (one per face),
    /// arcs weighted by `caps`. Fails on a face out of range, a face given twice, or
    /// `ties` of another length; also when the cutter was made for another face count.
    pub fn cut(
        &mut self,
        mesh: &Mesh,
        faces: &[u32],
        ties: &[Tie],
        caps: &Capacities,
    ) -> Result<BandCut> {
        let nf = mesh.num_faces();
        if self.local.len() != nf {
            return Err(MeshError::LengthMismatch {
                what: "the band cutter's face map",
                expected: nf,
                found: self.local.len(),
            }
            .into());
        }
        if ties.len() != faces.len() {
            return Err(MeshError::LengthMismatch {
                what: "the ties of a band's faces",
                expected: faces.len(),
                found: ties.len(),
            }
            .into());
        }
        if let Err(e) = self.enter(faces) {
            self.leave(faces);
            return Err(e);
        }
        let cut = self.solve(mesh, faces, ties, caps);
        self.leave(faces);
        Ok(cut)
    }

    /// Numbers `faces` in `local`, checking range and uniqueness.
    fn enter(&mut self, faces: &[u32]) -> Result<()> {
        let nf = self.local.len();
        for (i, &f) in faces.iter().enumerate() {
            let slot = self
                .local
                .get_mut(f as usize)
                .ok_or(MeshError::FaceOutOfRange {
                    face: f as usize,
                    num_faces: nf,
                })?;
            if *slot != u32::MAX {
                return Err(MeshError::DuplicateFace {
                    face: f as usize,
                    what: "a band",
                }
                .into());
            }
            *slot = i as u32;
        }
        Ok(())
    }

    /// Restores `local` to `u32::MAX` on `faces` (also after a partial [`Self::enter`]).
    fn leave(&mut self, faces: &[u32]) {
        for &f in faces {
            if let Some(slot) = self.local.get_mut(f as usize) {
                *slot = u32::MAX;
            }
        }
    }

    fn solve(&self, mesh: &Mesh, faces: &[u32], ties: &[Tie], caps: &Capacities) -> BandCut {
        let n = faces.len();
        let frames: Vec<(Vec3, Vec3)> = faces
            .iter()
            .map(|&f| face_frame(mesh, f as usize))
            .collect();
        let (s, t) = (n, n + 1);
        let mut net = FlowNetwork::new(n + 2);
        // Pieces by union–find over the arcs.
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for (i, &f) in faces.iter().enumerate() {
            for h in mesh.face_halfedges(FaceId(f)) {
                let Some(o) = mesh.opposite(h) else { continue };
                let g = mesh.face(o).0;
                let j = self.local[g as usize];
                // Each edge once, measured from its lower mesh face as the hierarchy's
                // networks measure it from their lower node, whatever order faces came in.
                if j == u32::MAX || g <= f {
                    continue;
                }
                let j = j as usize;
                let c = caps.capacity(angular_distance(frames[i], frames[j], caps.eta_convex));
                net.add_edge(i, j, c, c);
                let (ri, rj) = (find(&mut parent, i as u32), find(&mut parent, j as u32));
                if ri != rj {
                    parent[ri.max(rj) as usize] = ri.min(rj);
                }
            }
            match ties[i] {
                Tie::Source => {
                    net.add_edge(s, i, INFINITE_CAPACITY, 0.0);
                }
                Tie::Sink => {
                    net.add_edge(i, t, INFINITE_CAPACITY, 0.0);
                }
                Tie::Free => {}
            }
        }
        // Which terminals each piece is tied to: bit 0 source, bit 1 sink.
        let mut tied = vec![0u8; n];
        for i in 0..n {
            let r = find(&mut parent, i as u32) as usize;
            tied[r] |= match ties[i] {
                Tie::Source => 1,
                Tie::Sink => 2,
                Tie::Free => 0,
            };
        }
        // Source and sink arcs line the band's two long sides: its augmenting paths are
        // short and many.
        let capacity = net.max_flow_by(s, t, MaxFlowMethod::for_band(net.num_nodes()));
        let source_side = net.min_cut_source_side(s);
        let sides = (0..n)
            .map(|i| match tied[find(&mut parent, i as u32) as usize] {
                3 if source_side[i] => Side::Source,
                3 => Side::Sink,
                1 => Side::SourceOnly,
                2 => Side::SinkOnly,
                _ => Side::Untied,
            })
            .collect();
        BandCut { sides, capacity }
    }
}

/// The root of `x` in the union–find forest `parent`, halving paths on the way.
fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[x as usize];
        parent[x as usize] = parent[p as usize];
        x = p;
    }
    x
}

/// A set of mesh faces: the list (ascending) and a membership flag per mesh face.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Band {
    faces: Vec<u32>,
    member: Vec<bool>,
}

impl Band {
    /// The band of the faces flagged in `member` (one flag per mesh face).
    pub fn from_member(member: Vec<bool>) -> Self {
        let faces = (0..member.len() as u32)
            .filter(|&f| member[f as usize])
            .collect();
        Band { faces, member }
    }

    /// The faces within `rings` rings of the boundaries of `labels` (ring 1: the faces with
    /// a neighbour of another label, on both sides; ring `r + 1`: the faces across an edge
    /// from ring `r`). With `near`, only the boundary faces within `rings` rings of a face
    /// of `near` count (ring 1: `near` itself), so the band follows a stroke.
    ///
    /// Fails on `labels` of another length than the face count or a face of `near` out of
    /// range.
    pub fn around_boundaries(
        mesh: &Mesh,
        labels: &[u32],
        near: Option<&[u32]>,
        rings: usize,
    ) -> Result<Self> {
        let nf = mesh.num_faces();
        if labels.len() != nf {
            return Err(LabelError::LabelCount {
                what: "the labels a band is drawn around".into(),
                expected: nf,
                found: labels.len(),
            }
            .into());
        }
        let on_boundary = |f: usize| {
            mesh.face_neighbours(FaceId::new(f))
                .iter()
                .flatten()
                .any(|g| labels[g.idx()] != labels[f])
        };
        let starts: Vec<u32> = match near {
            None => (0..nf as u32)
                .filter(|&f| on_boundary(f as usize))
                .collect(),
            Some(near) => {
                let reach = Self::rings_from(mesh, near, rings)?;
                reach
                    .faces
                    .into_iter()
                    .filter(|&f| on_boundary(f as usize))
                    .collect()
            }
        };
        Self::rings_from(mesh, &starts, rings)
    }

    /// The faces within `rings` rings of `starts` (ring 1: `starts`); empty for 0 rings.
    /// Fails on a start out of range.
    pub fn rings_from(mesh: &Mesh, starts: &[u32], rings: usize) -> Result<Self> {
        let nf = mesh.num_faces();
        if let Some(&f) = starts.iter().find(|&&f| f as usize >= nf) {
            return Err(MeshError::FaceOutOfRange {
                face: f as usize,
                num_faces: nf,
            }
            .into());
        }
        let mut member = vec![false; nf];
        if rings == 0 {
            return Ok(Band {
                faces: Vec::new(),
                member,
            });
        }
        let mut frontier: Vec<u32> = Vec::new();
        for &f in starts {
            if !member[f as usize] {
                member[f as usize] = true;
                frontier.push(f);
            }
        }
        let mut next = Vec::new();
        for _ in 1..rings {
            for &f in &frontier {
                for g in mesh.face_neighbours(FaceId(f)).into_iter().flatten() {
                    if !member[g.idx()] {
                        member[g.idx()] = true;
                        next.push(g.0);
                    }
                }
            }
            std::mem::swap(&mut frontier, &mut next);
            next.clear();
            if frontier.is_empty() {
                break;
            }
        }
        Ok(Self::from_member(member))
    }

    /// Its faces, ascending.
    #[cfg(test)]
    pub fn faces(&self) -> &[u32] {
        &self.faces
    }

    /// Whether face `f` is in it.
    #[inline]
    pub fn contains(&self, f: usize) -> bool {
        self.member.get(f).copied().unwrap_or(false)
    }

    /// Number of faces.
    pub fn len(&self) -> usize {
        self.faces.len()
    }

    /// Whether it has no face.
    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }
}

/// Moves every boundary inside `band` onto the band's minimum cut (see the module docs),
/// changing `labels` in place; returns the number of faces whose label changed. `cancel` is
/// checked before each pair of labels, `progress` called after each with the fraction of
/// pairs done. Faces of a piece that touches the band's outside on one label only (or on
/// none) keep their labels, so no patch is swallowed whole.
///
/// Fails when `labels` or the band was made for another face count, or when cancelled.
pub fn relabel_band(
    mesh: &Mesh,
    labels: &mut [u32],
    band: &Band,
    caps: &Capacities,
    cutter: &mut BandCutter,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(f32),
) -> Result<usize> {
    let nf = mesh.num_faces();
    if labels.len() != nf {
        return Err(LabelError::LabelCount {
            what: "the labels of a band's mesh".into(),
            expected: nf,
            found: labels.len(),
        }
        .into());
    }
    if band.member.len() != nf {
        return Err(MeshError::LengthMismatch {
            what: "a band's face flags",
            expected: nf,
            found: band.member.len(),
        }
        .into());
    }
    let mut pairs = BTreeSet::new();
    for &f in &band.faces {
        for g in mesh.face_neighbours(FaceId(f)).into_iter().flatten() {
            let (a, b) = (labels[f as usize], labels[g.idx()]);
            if a != b && band.contains(g.idx()) {
                pairs.insert((a.min(b), a.max(b)));
            }
        }
    }
    let total = pairs.len();
    let mut changed = 0;
    let (mut faces, mut ties, mut outside) = (Vec::new(), Vec::new(), Vec::new());
    for (done, (a, b)) in pairs.into_iter().enumerate() {
        if cancel.load(Ordering::Relaxed) {
            return Err(Error::Cancelled);
        }
        faces.clear();
        ties.clear();
        outside.clear();
        for &f in &band.faces {
            let l = labels[f as usize];
            if l != a && l != b {
                continue;
            }
            faces.push(f);
            ties.push(Tie::Free);
            for g in mesh.face_neighbours(FaceId(f)).into_iter().flatten() {
                let lg = labels[g.idx()];
                if !band.contains(g.idx()) && (lg == a || lg == b) {
                    outside.push(g.0);
                }
            }
        }
        outside.sort_unstable();
        outside.dedup();
        for &g in &outside {
            faces.push(g);
            ties.push(if labels[g as usize] == a {
                Tie::Source
            } else {
                Tie::Sink
            });
        }
        let cut = cutter.cut(mesh, &faces, &ties, caps)?;
        for (&f, side) in faces.iter().zip(&cut.sides) {
            let new = match side {
                Side::Source => a,
                Side::Sink => b,
                _ => continue,
            };
            if labels[f as usize] != new {
                labels[f as usize] = new;
                changed += 1;
            }
        }
        progress((done + 1) as f32 / total as f32);
    }
    Ok(changed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use halfedge::shapes;

    fn grid(nx: usize, ny: usize) -> Mesh {
        Mesh::from_soup(&shapes::grid(nx, ny)).expect("grid").0
    }

    #[test]
    fn a_flat_strip_is_cut_across_its_narrowest_place() {
        // A 6 × 1 strip of squares, two triangles each: 12 faces in a row, each joined to the
        // next by one edge, all capacities 1. Tie the first face to the source, the last
        // to the sink: any single arc is a minimum cut of capacity 1.
        let mesh = grid(6, 1);
        let faces: Vec<u32> = (0..mesh.num_faces() as u32).collect();
        let mut ties = vec![Tie::Free; faces.len()];
        ties[0] = Tie::Source;
        *ties.last_mut().expect("faces") = Tie::Sink;
        let caps = Capacities::over_faces(&mesh, &faces, |_| true, 0.1).expect("in range");
        assert_eq!(caps.avg_ang, 0.0);
        let cut = BandCutter::new(mesh.num_faces())
            .cut(&mesh, &faces, &ties, &caps)
            .expect("cuts");
        assert!((cut.capacity - 1.0).abs() < 1e-12, "{}", cut.capacity);
        assert_eq!(cut.sides[0], Side::Source);
        assert_eq!(*cut.sides.last().expect("faces"), Side::Sink);
    }

    /// A strip along x, folded up into a valley at x = 3: the cut follows the fold.
    #[test]
    fn a_fold_attracts_the_cut() {
        let mut mesh = grid(6, 2);
        let (lo, hi) = mesh.bounding_box();
        let fold = lo.x + (hi.x - lo.x) * 0.5;
        for p in mesh.positions_mut() {
            // A V-shaped valley: concave seen from +z.
            p.z = (p.x - fold).abs();
        }
        let faces: Vec<u32> = (0..mesh.num_faces() as u32).collect();
        let mut ties = vec![Tie::Free; faces.len()];
        for (i, &f) in faces.iter().enumerate() {
            let x = mesh.face_centroid(FaceId(f)).x;
            if x < lo.x + 0.1 * (hi.x - lo.x) {
                ties[i] = Tie::Source;
            } else if x > hi.x - 0.1 * (hi.x - lo.x) {
                ties[i] = Tie::Sink;
            }
        }
        let caps = Capacities::over_faces(&mesh, &faces, |_| true, 0.1).expect("in range");
        assert!(caps.avg_ang > 0.0);
        let cut = BandCutter::new(mesh.num_faces())
            .cut(&mesh, &faces, &ties, &caps)
            .expect("cuts");
        // Every face left of the fold is on the source side, every one right of it on the
        // sink side.
        for (i, &f) in faces.iter().enumerate() {
            let x = mesh.face_centroid(FaceId(f)).x;
            let expected = if x < fold { Side::Source } else { Side::Sink };
            assert_eq!(cut.sides[i], expected, "face {f} at x = {x}");
        }
        // Two edges cross the fold (the strip is two squares tall), each concave: the cut
        // costs 2 / (1 + Ang / avg). The valley's faces are tilted by 45° each way, so
        // the fold's Ang is 1 − cos 90° = 1 and every other edge's is 0.
        let arcs = mesh.num_halfedges() - mesh.boundary_loops()[0].len();
        let avg = 2.0 * 2.0 / arcs as f64;
        let expected = 2.0 / (1.0 + 1.0 / avg);
        // The crease terms are f32 ([`crease`]): a few ulps from the exact figures.
        assert!(
            (caps.avg_ang as f64 - avg).abs() < 1e-6,
            "{} vs {avg}",
            caps.avg_ang
        );
        assert!(
            (cut.capacity - expected).abs() < 1e-6,
            "{} vs {expected}",
            cut.capacity
        );
    }

    #[test]
    fn pieces_tied_to_one_side_or_none_are_reported() {
        // Two separate triangles and a strip of two.
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
            Vec3::new(5.0, 1.0, 0.0),
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(11.0, 0.0, 0.0),
            Vec3::new(10.0, 1.0, 0.0),
            Vec3::new(11.0, 1.0, 0.0),
        ];
        let (mesh, _) =
            Mesh::from_triangles(positions, &[[0, 1, 2], [3, 4, 5], [6, 7, 8], [7, 9, 8]])
                .expect("builds");
        let n = mesh.num_faces();
        assert_eq!(n, 4);
        let faces = [0, 1, 2, 3];
        let ties = [Tie::Source, Tie::Free, Tie::Free, Tie::Sink];
        let caps = Capacities {
            eta_convex: 0.1,
            avg_ang: 0.0,
        };
        let cut = BandCutter::new(n)
            .cut(&mesh, &faces, &ties, &caps)
            .expect("cuts");
        assert_eq!(cut.sides[0], Side::SourceOnly);
        assert_eq!(cut.sides[1], Side::Untied);
        assert_eq!(&cut.sides[2..], &[Side::SinkOnly, Side::SinkOnly]);
        assert_eq!(cut.capacity, 0.0);
    }

    #[test]
    fn bad_input_is_an_error() {
        let mesh = grid(2, 2);
        let caps = Capacities {
            eta_convex: 0.1,
            avg_ang: 0.0,
        };
        let mut cutter = BandCutter::new(mesh.num_faces());
        assert!(matches!(
            cutter.cut(&mesh, &[0, 99], &[Tie::Free; 2], &caps),
            Err(Error::Mesh(MeshError::FaceOutOfRange { face: 99, .. }))
        ));
        assert!(matches!(
            cutter.cut(&mesh, &[1, 2, 1], &[Tie::Free; 3], &caps),
            Err(Error::Mesh(MeshError::DuplicateFace { face: 1, .. }))
        ));
        assert!(matches!(
            cutter.cut(&mesh, &[1, 2], &[Tie::Free; 3], &caps),
            Err(Error::Mesh(MeshError::LengthMismatch { .. }))
        ));
        // The scratch map is clean after the failures: a good cut still works.
        let cut = cutter
            .cut(&mesh, &[0, 1], &[Tie::Source, Tie::Sink], &caps)
            .expect("cuts");
        assert_eq!(cut.sides, vec![Side::Source, Side::Sink]);
        assert!(matches!(
            BandCutter::new(3).cut(&mesh, &[0], &[Tie::Free], &caps),
            Err(Error::Mesh(MeshError::LengthMismatch { .. }))
        ));
    }

    #[test]
    fn rings_grow_one_edge_step_at_a_time() {
        // A 4 × 1 strip: faces 2i, 2i + 1 in square i. Find the faces' order along the
        // strip by their centroids, then check ring sizes from one end.
        let mesh = grid(4, 1);
        let mut order: Vec<u32> = (0..8).collect();
        order.sort_by(|&a, &b| {
            let (ca, cb) = (mesh.face_centroid(FaceId(a)), mesh.face_centroid(FaceId(b)));
            ca.x.total_cmp(&cb.x)
        });
        // The leftmost face of the strip touches one other face.
        let end = *order
            .iter()
            .find(|&&f| mesh.face_neighbours(FaceId(f)).iter().flatten().count() == 1)
            .expect("an end face");
        assert_eq!(
            Band::rings_from(&mesh, &[end], 0).expect("in range").len(),
            0
        );
        for r in 1..=8 {
            assert_eq!(
                Band::rings_from(&mesh, &[end], r).expect("in range").len(),
                r,
                "{r} rings"
            );
        }
        assert_eq!(
            Band::rings_from(&mesh, &[end], 20).expect("in range").len(),
            8
        );
        assert!(matches!(
            Band::rings_from(&mesh, &[8], 1),
            Err(Error::Mesh(MeshError::FaceOutOfRange {
                face: 8,
                num_faces: 8
            }))
        ));
        assert!(matches!(
            Band::around_boundaries(&mesh, &[0; 7], None, 1),
            Err(Error::Labels(LabelError::LabelCount { .. }))
        ));
        // Two labels, split in the middle: ring 1 is the two faces at the boundary.
        let labels: Vec<u32> = (0..8u32)
            .map(|f| {
                let rank = order.iter().position(|&g| g == f).expect("ordered") as u32;
                (rank >= 4) as u32
            })
            .collect();
        let band = Band::around_boundaries(&mesh, &labels, None, 1).expect("fits");
        assert_eq!(band.faces(), {
            let mut v = vec![order[3], order[4]];
            v.sort();
            v
        });
        assert_eq!(
            Band::around_boundaries(&mesh, &labels, None, 2)
                .expect("fits")
                .len(),
            4
        );
        // Near the far end only: the boundary is 4 rings away from it.
        let far = [order[7]];
        assert!(
            Band::around_boundaries(&mesh, &labels, Some(&far), 3)
                .expect("fits")
                .is_empty()
        );
        assert_eq!(
            Band::around_boundaries(&mesh, &labels, Some(&far), 4)
                .expect("fits")
                .len(),
            7
        );
    }
}
