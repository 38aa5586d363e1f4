//! The metrics of the Princeton Segmentation Benchmark (Chen, Golovinskiy and
//! Funkhouser 2009), as `docs/algorithm.md` §8 describes them.
//!
//! A segmentation is one label per face; labels are arbitrary `u32` and only the
//! partition they induce matters. Throughout, `candidate` is the segmentation under
//! test (the benchmark's S1) and `reference` a human one (S2). Every score is an
//! error: 0 for identical partitions, lower is better.
//!
//! | score | counts by | symmetric |
//! |---|---|---|
//! | Rand Index error `1 − RI` | face pairs | yes |
//! | Hamming `Rm`, `Rf`, distance | area | `distance` only (`Rm` and `Rf` swap) |
//! | GCE, LCE | area inside, faces outside | yes |
//! | Cut Discrepancy | cut vertices, edge-path length | yes |
//!
//! # Hamming direction
//!
//! Chen et al. define the directional Hamming distance
//! `D_H(S1 ⇒ S2) = Σ_j |R2_j \ R1_{best(j)}|`, the part of each segment `j` of S2 outside
//! the segment of S1 that overlaps it most, and `Rm = D_H(S1 ⇒ S2) / A`,
//! `Rf = D_H(S2 ⇒ S1) / A`. With S1 the candidate and S2 the reference:
//! `Rm = (A − Σ_{j ∈ reference} max_{i ∈ candidate} I(i, j)) / A`, which is §8's formula
//! with `j` over the reference's segments. So `Rm` grows when the candidate splits a
//! reference segment (over-segmentation; a one-segment candidate has `Rm = 0`) and `Rf`
//! grows when the candidate merges reference segments (under-segmentation).
//!
//! # Degenerate cases
//!
//! - A segmentation with one segment, or with one segment per face, has GCE = LCE = 0
//!   against anything: §8's convention, and what the formulas give without special
//!   cases (one side's `|R1 \ R2|` is empty on every face).
//! - Areas that sum to zero (a mesh of degenerate faces) weigh every face equally.
//! - Rand Index error of fewer than two faces is 0 (there are no pairs).
//!
//! # segEval's normalisation
//!
//! Every score is normalised the way the benchmark's own evaluator, segEval, normalises
//! it, so that figures compare with the published ones digit for digit. The one place
//! where that differs from the textbook formula is the Rand Index: segEval divides the
//! disagreeing pairs by `nFaces · ⌊(nFaces − 1)/2⌋`, an integer expression, instead of
//! `C(n, 2) = n(n − 1)/2`. The two agree for odd `n`; for even `n` segEval's count is
//! smaller by `n/2`, so its error is larger by a factor `(n − 1)/(n − 2)` (on a
//! 10,794-face model 0.3052107 instead of 0.3051824). On very small even meshes this
//! lets the error pass 1 (4 faces: up to 6/4); two faces, where the count would be 0,
//! divide by 1. The other scores are exact ratios of areas, face counts and lengths, in
//! which segEval has no such quirk.
//! - Cut Discrepancy: a cut vertex from which no cut vertex of the other segmentation
//!   can be reached (a one-segment labelling has no cut vertices; or the mesh has
//!   several components) is charged one average radius, so it adds 1 to the pooled,
//!   normalised mean. Hence both cut sets empty → 0, exactly one empty → 1: a bounded
//!   score that still ranks "no boundaries at all" as worse than boundaries within
//!   a radius of the right place, where `+∞` would poison every average it enters.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

use glam::Vec3;
use rayon::prelude::*;

use crate::seg::normalise_labels;
use crate::{LabelError, MeshError, ParamError, Result};

/// The directional Hamming distances between a candidate and a reference segmentation,
/// as fractions of the total area (see the module docs for which direction is which).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Hamming {
    /// Missing rate `D_H(candidate ⇒ reference) / A`: high when the candidate splits
    /// reference segments.
    pub rm: f64,
    /// False-alarm rate `D_H(reference ⇒ candidate) / A`: high when the candidate merges
    /// reference segments.
    pub rf: f64,
    /// `(rm + rf) / 2`.
    pub distance: f64,
}

/// All benchmark scores of a candidate against one reference (or their means over
/// several references, from [`evaluate_many`]). Every field is an error in `[0, 1]`
/// except `cut_discrepancy`, which is in units of the mesh's average radius.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, Default)]
pub struct Scores {
    /// `1 − RI`, counted by faces.
    pub rand_index_error: f64,
    /// Hamming distance `(Rm + Rf) / 2`.
    pub hamming_distance: f64,
    /// Hamming missing rate `Rm`.
    pub hamming_rm: f64,
    /// Hamming false-alarm rate `Rf`.
    pub hamming_rf: f64,
    /// Global Consistency Error.
    pub gce: f64,
    /// Local Consistency Error.
    pub lce: f64,
    /// Cut Discrepancy over the average radius.
    pub cut_discrepancy: f64,
}

/// The area of each triangle. Needs every vertex index `< positions.len()`.
pub fn face_areas(triangles: &[[u32; 3]], positions: &[Vec3]) -> Result<Vec<f64>> {
    check_triangles(triangles, positions)?;
    Ok(triangles
        .iter()
        .map(|t| {
            let [p, q, r] = t.map(|v| positions[v as usize].as_dvec3());
            0.5 * (q - p).cross(r - p).length()
        })
        .collect())
}

/// Rand Index error `1 − RI` of two labellings of the same faces: the face pairs on which
/// they disagree about "same segment or not", divided by segEval's pair count
/// `n · ⌊(n − 1)/2⌋` (module docs). Symmetric. Runs in `O(n log n)` on the contingency
/// table's non-empty cells, never on pairs.
pub fn rand_index_error(a: &[u32], b: &[u32]) -> Result<f64> {
    check_labels("second labelling", a.len(), b.len())?;
    let table = Contingency::new(a, b, None);
    Ok(table.rand_index_error())
}

/// Area-weighted Hamming distances of `candidate` against `reference`; `areas` has
/// one non-negative entry per face (e.g. from [`face_areas`]).
pub fn hamming(areas: &[f64], candidate: &[u32], reference: &[u32]) -> Result<Hamming> {
    check_areas(areas)?;
    check_labels("candidate", areas.len(), candidate.len())?;
    check_labels("reference", areas.len(), reference.len())?;
    Ok(Contingency::new(candidate, reference, Some(areas)).hamming())
}

/// Global and Local Consistency Errors `(gce, lce)` of `candidate` against `reference`:
/// segment sizes measured in area, the sums taken over faces. Symmetric.
pub fn consistency_error(
    areas: &[f64],
    candidate: &[u32],
    reference: &[u32],
) -> Result<(f64, f64)> {
    check_areas(areas)?;
    check_labels("candidate", areas.len(), candidate.len())?;
    check_labels("reference", areas.len(), reference.len())?;
    Ok(Contingency::new(candidate, reference, Some(areas)).consistency_error())
}

/// Cut Discrepancy: the mean edge-path distance from each cut vertex of either
/// labelling to the nearest cut vertex of the other, pooled over both directions and
/// divided by the mesh's average radius. Symmetric. See the module docs for meshes
/// without cut vertices.
pub fn cut_discrepancy(
    triangles: &[[u32; 3]],
    positions: &[Vec3],
    a: &[u32],
    b: &[u32],
) -> Result<f64> {
    check_triangles(triangles, positions)?;
    check_labels("first labelling", triangles.len(), a.len())?;
    check_labels("second labelling", triangles.len(), b.len())?;
    Ok(Surface::new(triangles, positions).cut_discrepancy(a, b))
}

/// All scores of `candidate` against `reference`.
pub fn evaluate(
    triangles: &[[u32; 3]],
    positions: &[Vec3],
    candidate: &[u32],
    reference: &[u32],
) -> Result<Scores> {
    evaluate_many(
        triangles,
        positions,
        candidate,
        std::slice::from_ref(&reference),
    )
}

/// The mean of the scores of `candidate` against each of `references` (the benchmark
/// averages over the humans who segmented a model). Needs at least one reference.
pub fn evaluate_many<R: AsRef<[u32]> + Sync>(
    triangles: &[[u32; 3]],
    positions: &[Vec3],
    candidate: &[u32],
    references: &[R],
) -> Result<Scores> {
    if references.is_empty() {
        return Err(ParamError::InvalidParameter {
            name: "references",
            value: "0 segmentations".to_string(),
            reason: "at least one reference segmentation is needed".to_string(),
        }
        .into());
    }
    check_triangles(triangles, positions)?;
    check_labels("candidate", triangles.len(), candidate.len())?;
    for (k, r) in references.iter().enumerate() {
        check_labels(&format!("reference {k}"), triangles.len(), r.as_ref().len())?;
    }
    let surface = Surface::new(triangles, positions);
    // One reference per task; the mean is then taken in reference order, so the result
    // does not depend on the thread count.
    let each: Vec<Scores> = references
        .par_iter()
        .map(|r| surface.scores(candidate, r.as_ref()))
        .collect();
    let n = each.len() as f64;
    let mean = |field: fn(&Scores) -> f64| each.iter().map(field).sum::<f64>() / n;
    Ok(Scores {
        rand_index_error: mean(|s| s.rand_index_error),
        hamming_distance: mean(|s| s.hamming_distance),
        hamming_rm: mean(|s| s.hamming_rm),
        hamming_rf: mean(|s| s.hamming_rf),
        gce: mean(|s| s.gce),
        lce: mean(|s| s.lce),
        cut_discrepancy: mean(|s| s.cut_discrepancy),
    })
}

/// The number of face pairs segEval divides by: `n · ⌊(n − 1)/2⌋`, its integer
/// expression, rather than `C(n, 2) = n(n − 1)/2` (see the module docs, "segEval's
/// normalisation"). For two faces that product is 0, and `C(2, 2) = 1` is used instead.
fn segeval_pair_count(n: u64) -> u64 {
    (n * ((n - 1) / 2)).max(1)
}

fn check_labels(what: &str, expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(LabelError::LabelCount {
            what: what.to_string(),
            expected,
            found,
        }
        .into())
    }
}

fn check_areas(areas: &[f64]) -> Result<()> {
    match areas.iter().position(|a| !(a.is_finite() && *a >= 0.0)) {
        None => Ok(()),
        Some(face) => Err(ParamError::InvalidParameter {
            name: "areas",
            value: format!("{} at face {face}", areas[face]),
            reason: "face areas must be finite and non-negative".to_string(),
        }
        .into()),
    }
}

fn check_triangles(triangles: &[[u32; 3]], positions: &[Vec3]) -> Result<()> {
    for (face, t) in triangles.iter().enumerate() {
        if let Some(&vertex) = t.iter().find(|&&v| v as usize >= positions.len()) {
            return Err(MeshError::VertexOutOfRange {
                face,
                vertex,
                num_vertices: positions.len(),
            }
            .into());
        }
    }
    Ok(())
}

/// Face weights: the areas, or all ones when they sum to zero.
fn weights(areas: &[f64]) -> std::borrow::Cow<'_, [f64]> {
    if areas.iter().sum::<f64>() > 0.0 {
        std::borrow::Cow::Borrowed(areas)
    } else {
        std::borrow::Cow::Owned(vec![1.0; areas.len()])
    }
}

/// One non-empty cell of the contingency table: the faces in segment `a` of the first
/// labelling and segment `b` of the second.
#[derive(Clone, Copy, Debug)]
struct Cell {
    a: u32,
    b: u32,
    faces: u64,
    area: f64,
}

/// The sparse contingency table of two labellings. Sparse because one of them may
/// have a segment per face, where a dense `m_a × m_b` table would be quadratic.
struct Contingency {
    /// Non-empty cells, sorted by `(a, b)`; sums inside follow face order, so every
    /// float result is reproducible.
    cells: Vec<Cell>,
    faces_a: Vec<u64>,
    faces_b: Vec<u64>,
    area_a: Vec<f64>,
    area_b: Vec<f64>,
    num_faces: usize,
}

impl Contingency {
    /// Needs `a.len() == b.len()` (and `areas.len()` the same); without areas every
    /// cell's area is its face count.
    fn new(a: &[u32], b: &[u32], areas: Option<&[f64]>) -> Contingency {
        let (a, b) = (normalise_labels(a), normalise_labels(b));
        let weights = match areas {
            Some(areas) => weights(areas),
            None => std::borrow::Cow::Owned(vec![1.0; a.len()]),
        };
        let segments = |l: &[u32]| l.iter().max().map_or(0, |&m| m as usize + 1);
        let (m_a, m_b) = (segments(&a), segments(&b));
        let key = |f: usize| a[f] as u64 * m_b as u64 + b[f] as u64;
        let mut order: Vec<u32> = (0..a.len() as u32).collect();
        order.sort_by_key(|&f| key(f as usize));

        let mut cells: Vec<Cell> = Vec::new();
        for &f in &order {
            let f = f as usize;
            match cells.last_mut() {
                Some(c) if c.a == a[f] && c.b == b[f] => {
                    c.faces += 1;
                    c.area += weights[f];
                }
                _ => cells.push(Cell {
                    a: a[f],
                    b: b[f],
                    faces: 1,
                    area: weights[f],
                }),
            }
        }
        let (mut faces_a, mut faces_b) = (vec![0u64; m_a], vec![0u64; m_b]);
        let (mut area_a, mut area_b) = (vec![0f64; m_a], vec![0f64; m_b]);
        for c in &cells {
            faces_a[c.a as usize] += c.faces;
            faces_b[c.b as usize] += c.faces;
            area_a[c.a as usize] += c.area;
            area_b[c.b as usize] += c.area;
        }
        Contingency {
            cells,
            faces_a,
            faces_b,
            area_a,
            area_b,
            num_faces: a.len(),
        }
    }

    fn rand_index_error(&self) -> f64 {
        let n = self.num_faces as u64;
        if n < 2 {
            return 0.0;
        }
        let pairs = |k: u64| k * k.saturating_sub(1) / 2;
        let same_a: u64 = self.faces_a.iter().map(|&k| pairs(k)).sum();
        let same_b: u64 = self.faces_b.iter().map(|&k| pairs(k)).sum();
        let same_both: u64 = self.cells.iter().map(|c| pairs(c.faces)).sum();
        // Pairs together in exactly one labelling; same_both <= min(same_a, same_b).
        let disagree = same_a + same_b - 2 * same_both;
        disagree as f64 / segeval_pair_count(n) as f64
    }

    /// With `a` the candidate and `b` the reference.
    fn hamming(&self) -> Hamming {
        let total: f64 = self.area_a.iter().sum();
        if total <= 0.0 {
            return Hamming::default();
        }
        let mut best_in_a = vec![0f64; self.area_a.len()];
        let mut best_in_b = vec![0f64; self.area_b.len()];
        for c in &self.cells {
            let (i, j) = (c.a as usize, c.b as usize);
            best_in_a[i] = best_in_a[i].max(c.area);
            best_in_b[j] = best_in_b[j].max(c.area);
        }
        let rm = ((total - best_in_b.iter().sum::<f64>()) / total).max(0.0);
        let rf = ((total - best_in_a.iter().sum::<f64>()) / total).max(0.0);
        Hamming {
            rm,
            rf,
            distance: 0.5 * (rm + rf),
        }
    }

    /// `(gce, lce)`. Every face of a cell has the same pair of refinement errors, so
    /// the per-face sums are taken per cell, weighted by its face count.
    fn consistency_error(&self) -> (f64, f64) {
        if self.num_faces == 0 {
            return (0.0, 0.0);
        }
        // |R1 \ R2| / |R1|, where a segment of zero area loses nothing.
        let refinement = |whole: f64, shared: f64| {
            if whole > 0.0 {
                ((whole - shared) / whole).max(0.0)
            } else {
                0.0
            }
        };
        let (mut sum_ab, mut sum_ba, mut sum_min) = (0.0, 0.0, 0.0);
        for c in &self.cells {
            let e_ab = refinement(self.area_a[c.a as usize], c.area);
            let e_ba = refinement(self.area_b[c.b as usize], c.area);
            let k = c.faces as f64;
            sum_ab += k * e_ab;
            sum_ba += k * e_ba;
            sum_min += k * e_ab.min(e_ba);
        }
        let n = self.num_faces as f64;
        (f64::min(sum_ab, sum_ba) / n, sum_min / n)
    }
}

/// What every score of one mesh shares: face areas, the edges with their faces, the
/// vertex graph and the average radius. Built once per [`evaluate_many`].
struct Surface {
    areas: Vec<f64>,
    /// `(v0, v1, face)` for every side of every face, `v0 < v1`, sorted: the faces of
    /// one edge are adjacent.
    edge_faces: Vec<(u32, u32, u32)>,
    /// The vertex graph in CSR form, arc lengths Euclidean.
    offsets: Vec<u32>,
    targets: Vec<u32>,
    lengths: Vec<f64>,
    average_radius: f64,
}

impl Surface {
    /// Needs the triangles checked against the positions.
    fn new(triangles: &[[u32; 3]], positions: &[Vec3]) -> Surface {
        let areas: Vec<f64> = triangles
            .iter()
            .map(|t| {
                let [p, q, r] = t.map(|v| positions[v as usize].as_dvec3());
                0.5 * (q - p).cross(r - p).length()
            })
            .collect();

        let mut edge_faces = Vec::with_capacity(3 * triangles.len());
        for (f, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (u, v) = (t[k], t[(k + 1) % 3]);
                if u != v {
                    edge_faces.push((u.min(v), u.max(v), f as u32));
                }
            }
        }
        edge_faces.sort_unstable();

        let n = positions.len();
        let mut offsets = vec![0u32; n + 1];
        let unique = || {
            edge_faces
                .chunk_by(|x, y| (x.0, x.1) == (y.0, y.1))
                .map(|run| (run[0].0, run[0].1))
        };
        for (u, v) in unique() {
            offsets[u as usize + 1] += 1;
            offsets[v as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets[..n].to_vec();
        let arcs = offsets[n] as usize;
        let (mut targets, mut lengths) = (vec![0u32; arcs], vec![0f64; arcs]);
        for (u, v) in unique() {
            let length = positions[u as usize]
                .as_dvec3()
                .distance(positions[v as usize].as_dvec3());
            for (from, to) in [(u, v), (v, u)] {
                let slot = fill[from as usize] as usize;
                fill[from as usize] += 1;
                targets[slot] = to;
                lengths[slot] = length;
            }
        }

        let w = weights(&areas);
        let total: f64 = w.iter().sum();
        let centroids: Vec<glam::DVec3> = triangles
            .iter()
            .map(|t| {
                t.map(|v| positions[v as usize].as_dvec3())
                    .iter()
                    .sum::<glam::DVec3>()
                    / 3.0
            })
            .collect();
        let average_radius = if total > 0.0 {
            let centre = centroids
                .iter()
                .zip(w.iter())
                .map(|(c, &w)| *c * w)
                .sum::<glam::DVec3>()
                / total;
            centroids
                .iter()
                .zip(w.iter())
                .map(|(c, &w)| c.distance(centre) * w)
                .sum::<f64>()
                / total
        } else {
            0.0
        };
        Surface {
            areas,
            edge_faces,
            offsets,
            targets,
            lengths,
            average_radius,
        }
    }

    fn scores(&self, candidate: &[u32], reference: &[u32]) -> Scores {
        let table = Contingency::new(candidate, reference, Some(&self.areas));
        let h = table.hamming();
        let (gce, lce) = table.consistency_error();
        Scores {
            rand_index_error: Contingency::new(candidate, reference, None).rand_index_error(),
            hamming_distance: h.distance,
            hamming_rm: h.rm,
            hamming_rf: h.rf,
            gce,
            lce,
            cut_discrepancy: self.cut_discrepancy(candidate, reference),
        }
    }

    /// The endpoints of every edge whose faces do not all carry the same label.
    fn cut_vertices(&self, labels: &[u32]) -> Vec<u32> {
        let mut cut = vec![false; self.offsets.len() - 1];
        for run in self.edge_faces.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
            let first = labels[run[0].2 as usize];
            if run.iter().any(|e| labels[e.2 as usize] != first) {
                cut[run[0].0 as usize] = true;
                cut[run[0].1 as usize] = true;
            }
        }
        (0..cut.len() as u32).filter(|&v| cut[v as usize]).collect()
    }

    /// Edge-path distance from every vertex to the nearest of `sources` (`∞` where
    /// none is reachable).
    fn distances_to(&self, sources: &[u32]) -> Vec<f64> {
        let mut distance = vec![f64::INFINITY; self.offsets.len() - 1];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            distance[s as usize] = 0.0;
            heap.push(Reverse(Tentative(0.0, s)));
        }
        while let Some(Reverse(Tentative(d, u))) = heap.pop() {
            if d > distance[u as usize] {
                continue;
            }
            let row = self.offsets[u as usize] as usize..self.offsets[u as usize + 1] as usize;
            for (&v, &length) in self.targets[row.clone()].iter().zip(&self.lengths[row]) {
                let dv = d + length;
                if dv < distance[v as usize] {
                    distance[v as usize] = dv;
                    heap.push(Reverse(Tentative(dv, v)));
                }
            }
        }
        distance
    }

    fn cut_discrepancy(&self, a: &[u32], b: &[u32]) -> f64 {
        let (cut_a, cut_b) = (self.cut_vertices(a), self.cut_vertices(b));
        let count = cut_a.len() + cut_b.len();
        if count == 0 {
            return 0.0;
        }
        let radius = self.average_radius;
        // Charged one radius where nothing is reachable: see the module docs.
        let charged = |d: f64| if d.is_finite() { d } else { radius };
        let one_way = |from: &[u32], to: &[u32]| -> f64 {
            if from.is_empty() {
                return 0.0;
            }
            let distance = self.distances_to(to);
            from.iter().map(|&v| charged(distance[v as usize])).sum()
        };
        let total = one_way(&cut_a, &cut_b) + one_way(&cut_b, &cut_a);
        let mean = total / count as f64;
        // A zero radius means every face centroid coincides: nothing to normalise by,
        // and every finite distance is then zero as well.
        if radius > 0.0 { mean / radius } else { 0.0 }
    }
}

/// A Dijkstra heap entry ordered by distance (`total_cmp`: distances are never NaN).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Tentative(f64, u32);

impl Eq for Tentative {}

impl PartialOrd for Tentative {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Tentative {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Error;

    /// Four right triangles of area 1/2 covering the 2×1 rectangle:
    ///
    /// ```text
    /// 3 --- 4 --- 5
    /// | t1 /| t3 /|
    /// |  / t0 /  t2
    /// 0 --- 1 --- 2
    /// ```
    /// t0 = (0, 1, 4), t1 = (0, 4, 3), t2 = (1, 2, 5), t3 = (1, 5, 4).
    fn strip() -> (Vec<[u32; 3]>, Vec<Vec3>) {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
        ];
        (vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]], positions)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn identical_labellings_score_zero() {
        let (t, p) = strip();
        for labels in [vec![0, 0, 1, 1], vec![3, 1, 4, 1], vec![0, 0, 0, 0]] {
            assert_eq!(
                evaluate(&t, &p, &labels, &labels).unwrap(),
                Scores::default()
            );
        }
        // The same partition under other names is identical too.
        let s = evaluate(&t, &p, &[0, 0, 1, 2], &[9, 9, 4, 7]).unwrap();
        assert_eq!(s, Scores::default());
    }

    #[test]
    fn two_by_two_split_by_hand() {
        // candidate {t0, t1} {t2, t3} (left and right squares); reference {t0} {t1, t2, t3}.
        let (t, p) = strip();
        let (cand, refe) = ([0, 0, 1, 1], [0, 1, 1, 1]);
        let s = evaluate(&t, &p, &cand, &refe).unwrap();

        // Rand: pairs together in the candidate {01, 23}, in the reference {12, 13, 23},
        // in both {23}: 2 + 3 − 2·1 = 3 of the 6 pairs disagree, and segEval divides by
        // 4 · ⌊3/2⌋ = 4.
        assert!(close(s.rand_index_error, 0.75), "{s:?}");

        // Areas 1/2 each. I(c0, r0) = 1/2 (t0), I(c0, r1) = 1/2 (t1), I(c1, r1) = 1 (t2, t3).
        // Rm = (2 − [max over c of I(c, r0) = 1/2] − [I(·, r1): 1]) / 2 = 1/4.
        // Rf = (2 − [I(c0, ·): 1/2] − [I(c1, ·): 1]) / 2 = 1/4.
        assert!(
            close(s.hamming_rm, 0.25) && close(s.hamming_rf, 0.25),
            "{s:?}"
        );
        assert!(close(s.hamming_distance, 0.25));

        // |c0| = |c1| = 1, |r0| = 1/2, |r1| = 3/2.
        // t0: E(c→r) = (1 − 1/2)/1 = 1/2, E(r→c) = 0.
        // t1: E(c→r) = 1/2,               E(r→c) = (3/2 − 1/2)/(3/2) = 2/3.
        // t2, t3: E(c→r) = 0,             E(r→c) = (3/2 − 1)/(3/2) = 1/3.
        // GCE = min(1, 4/3)/4 = 1/4;  LCE = (0 + 1/2 + 0 + 0)/4 = 1/8.
        assert!(close(s.gce, 0.25) && close(s.lce, 0.125), "{s:?}");

        // Cut vertices: candidate {1, 4} (edge 1–4 between t0 and t3); reference
        // {0, 1, 4} (edges 0–4 and 1–4). Distances: 1 and 4 to the other set 0, vertex 0
        // to the nearest of {1, 4} is the edge 0–1, length 1. Pooled mean 1/5.
        // Centroids (2/3, 1/3), (1/3, 2/3), (5/3, 1/3), (4/3, 2/3), centre (1, 1/2):
        // distances √5/6, √17/6, √17/6, √5/6, average radius (√5 + √17)/12.
        let radius = (5f64.sqrt() + 17f64.sqrt()) / 12.0;
        assert!(close(s.cut_discrepancy, 0.2 / radius), "{s:?}");
    }

    #[test]
    fn hamming_directions_by_hand() {
        // candidate {t0, t1} {t2} {t3} splits the reference's {t1, t2, t3}.
        // Rm = (2 − [r0: 1/2] − [r1: max(1/2, 1/2, 1/2)]) / 2 = 1/2: candidate over-splits.
        // Rf = (2 − [c0: 1/2] − [c1: 1/2] − [c2: 1/2]) / 2 = 1/4.
        let areas = [0.5; 4];
        let h = hamming(&areas, &[0, 0, 1, 2], &[0, 1, 1, 1]).unwrap();
        assert!(
            close(h.rm, 0.5) && close(h.rf, 0.25) && close(h.distance, 0.375),
            "{h:?}"
        );
        let swapped = hamming(&areas, &[0, 1, 1, 1], &[0, 0, 1, 2]).unwrap();
        assert!(close(swapped.rm, h.rf) && close(swapped.rf, h.rm));
    }

    #[test]
    fn areas_weigh_hamming_and_consistency() {
        // Face 0 is three times as large as each of the others.
        // candidate {0, 1} {2, 3}, reference {0} {1, 2, 3}; areas 3, 1, 1, 1 (A = 6).
        // Rm = (6 − [r0: 3] − [r1: max(1, 2)]) / 6 = 1/6; Rf = (6 − 3 − 2)/6 = 1/6.
        let areas = [3.0, 1.0, 1.0, 1.0];
        let (cand, refe) = ([0, 0, 1, 1], [0, 1, 1, 1]);
        let h = hamming(&areas, &cand, &refe).unwrap();
        assert!(close(h.rm, 1.0 / 6.0) && close(h.rf, 1.0 / 6.0), "{h:?}");
        // |c0| = 4, |c1| = 2, |r0| = 3, |r1| = 3.
        // face 0: E(c→r) = 1/4, E(r→c) = 0;  face 1: 3/4, 2/3;  faces 2, 3: 0, 1/3.
        // GCE = min(1, 4/3)/4 = 1/4;  LCE = (0 + 2/3 + 0 + 0)/4 = 1/6.
        let (gce, lce) = consistency_error(&areas, &cand, &refe).unwrap();
        assert!(close(gce, 0.25) && close(lce, 1.0 / 6.0), "{gce} {lce}");
    }

    #[test]
    fn one_segment_against_one_per_face() {
        let (t, p) = strip();
        let (one, each) = ([7, 7, 7, 7], [0, 1, 2, 3]);
        let s = evaluate(&t, &p, &one, &each).unwrap();
        // All 6 pairs are together in one and apart in the other; segEval divides by 4.
        assert!(close(s.rand_index_error, 1.5));
        // Each reference face lies inside the single segment: Rm = 0; the single
        // segment's best reference face covers 1/2 of A = 2: Rf = 3/4.
        assert!(
            close(s.hamming_rm, 0.0) && close(s.hamming_rf, 0.75),
            "{s:?}"
        );
        // §8's convention, which the formulas give unaided.
        assert_eq!((s.gce, s.lce), (0.0, 0.0));
        // No cut vertices against the cut vertices of every interior edge: each of them
        // is charged one radius.
        assert!(close(s.cut_discrepancy, 1.0), "{s:?}");
        // Against a two-segment reference, the degenerate ones still score 0 on GCE.
        let two = [0, 0, 1, 1];
        for degenerate in [one, each] {
            let s = evaluate(&t, &p, &degenerate, &two).unwrap();
            assert_eq!((s.gce, s.lce), (0.0, 0.0));
        }
    }

    #[test]
    fn label_permutation_invariance_and_symmetry() {
        let (t, p) = strip();
        let (a, b) = ([0, 0, 1, 2], [0, 1, 1, 1]);
        let s = evaluate(&t, &p, &a, &b).unwrap();
        let renamed = evaluate(&t, &p, &[5, 5, 0, 9], &[u32::MAX, 3, 3, 3]).unwrap();
        assert_eq!(s, renamed);
        let swapped = evaluate(&t, &p, &b, &a).unwrap();
        assert!(close(s.rand_index_error, swapped.rand_index_error));
        assert!(close(s.hamming_distance, swapped.hamming_distance));
        assert!(close(s.hamming_rm, swapped.hamming_rf));
        assert!(close(s.gce, swapped.gce) && close(s.lce, swapped.lce));
        assert!(close(s.cut_discrepancy, swapped.cut_discrepancy));
    }

    #[test]
    fn rand_index_matches_pair_counting() {
        // A brute-force O(n²) count on a labelling with many segments.
        let a: Vec<u32> = (0..60).map(|i| (i * 7 % 11) as u32).collect();
        let b: Vec<u32> = (0..60).map(|i| (i / 9) as u32).collect();
        let mut disagree = 0;
        for i in 0..60 {
            for j in i + 1..60 {
                if (a[i] == a[j]) != (b[i] == b[j]) {
                    disagree += 1;
                }
            }
        }
        // segEval's count for 60 faces: 60 · ⌊59/2⌋ = 1740 (C(60, 2) would be 1770).
        let expected = disagree as f64 / 1740.0;
        assert!(close(rand_index_error(&a, &b).unwrap(), expected));
        // For an odd count the two normalisations agree: 59 · 29 = C(59, 2).
        let expected = (0..59)
            .flat_map(|i| (i + 1..59).map(move |j| (i, j)))
            .filter(|&(i, j)| (a[i] == a[j]) != (b[i] == b[j]))
            .count() as f64
            / 1711.0;
        assert!(close(
            rand_index_error(&a[..59], &b[..59]).unwrap(),
            expected
        ));
    }

    #[test]
    fn segeval_pair_count_by_hand() {
        // n · ⌊(n − 1)/2⌋: the issue's 10,794-face model, where C(n, 2) = 58,249,821.
        assert_eq!(segeval_pair_count(10_794), 10_794 * 5_396);
        assert_eq!(segeval_pair_count(5), 10);
        assert_eq!(segeval_pair_count(4), 4);
        assert_eq!(segeval_pair_count(2), 1);
        // The rescaling the issue reports between C(n, 2) and segEval on that model.
        let ratio = 58_249_821.0 / (10_794.0 * 5_396.0);
        assert!((0.305_182_4 * ratio - 0.305_210_7f64).abs() < 5e-8);
    }

    #[test]
    fn mismatched_lengths_are_errors() {
        let (t, p) = strip();
        assert!(matches!(
            evaluate(&t, &p, &[0, 0, 1], &[0, 0, 0, 0]),
            Err(Error::Labels(LabelError::LabelCount {
                expected: 4,
                found: 3,
                ..
            }))
        ));
        assert!(matches!(
            rand_index_error(&[0], &[0, 1]),
            Err(Error::Labels(LabelError::LabelCount { .. }))
        ));
        assert!(matches!(
            evaluate_many(&t, &p, &[0; 4], &[] as &[Vec<u32>]),
            Err(Error::Params(ParamError::InvalidParameter { .. }))
        ));
        assert!(matches!(
            cut_discrepancy(&[[0, 1, 9]], &p, &[0], &[0]),
            Err(Error::Mesh(MeshError::VertexOutOfRange { vertex: 9, .. }))
        ));
        assert!(matches!(
            hamming(&[1.0, f64::NAN], &[0, 0], &[0, 0]),
            Err(Error::Params(ParamError::InvalidParameter { .. }))
        ));
    }

    #[test]
    fn evaluate_many_averages() {
        let (t, p) = strip();
        let cand = [0, 0, 1, 1];
        let refs = vec![vec![0, 0, 1, 1], vec![0, 1, 1, 1]];
        let mean = evaluate_many(&t, &p, &cand, &refs).unwrap();
        let second = evaluate(&t, &p, &cand, &refs[1]).unwrap();
        assert!(close(mean.rand_index_error, second.rand_index_error / 2.0));
        assert!(close(mean.gce, second.gce / 2.0));
        assert!(close(mean.cut_discrepancy, second.cut_discrepancy / 2.0));
    }

    /// Reads an OFF file of triangles (the benchmark's, header `OFF` then `V F E`).
    fn read_off(path: &std::path::Path) -> (Vec<[u32; 3]>, Vec<Vec3>) {
        let text = std::fs::read_to_string(path).unwrap();
        let mut tokens = text.split_whitespace();
        assert_eq!(tokens.next(), Some("OFF"));
        let mut number = || tokens.next().unwrap();
        let (v, f) = (
            number().parse::<usize>().unwrap(),
            number().parse::<usize>().unwrap(),
        );
        number();
        let positions = (0..v)
            .map(|_| {
                let mut c = || number().parse::<f32>().unwrap();
                Vec3::new(c(), c(), c())
            })
            .collect();
        let triangles = (0..f)
            .map(|_| {
                assert_eq!(number(), "3");
                let mut i = || number().parse::<u32>().unwrap();
                [i(), i(), i()]
            })
            .collect();
        (triangles, positions)
    }

    /// The benchmark's development slice, read in place beside the workspace. `None`, with
    /// the reason printed, when it is absent outside CI; under CI its absence is a failure.
    fn psb_dev() -> Option<std::path::PathBuf> {
        let data =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/psb-dev");
        if data.join("off/341.off").is_file() {
            Some(data)
        } else if std::env::var_os("CI").is_some() {
            panic!(
                "{}: the benchmark slice is missing under CI",
                data.display()
            );
        } else {
            println!("skipped: {} is absent (CI unset)", data.display());
            None
        }
    }

    /// The Rand Index error and GCE/LCE straight from their definitions (every pair of
    /// faces; every face's two segments), with segEval's pair count written out.
    fn scores_by_definition(areas: &[f64], a: &[u32], b: &[u32]) -> (f64, f64, f64) {
        let n = a.len();
        let mut disagree = 0u64;
        for i in 0..n {
            for j in i + 1..n {
                disagree += u64::from((a[i] == a[j]) != (b[i] == b[j]));
            }
        }
        let rand = disagree as f64 / (n as u64 * ((n as u64 - 1) / 2)) as f64;
        let mut segment_area = std::collections::HashMap::<(u8, u32), f64>::new();
        let mut both = std::collections::HashMap::<(u32, u32), f64>::new();
        for f in 0..n {
            *segment_area.entry((0, a[f])).or_default() += areas[f];
            *segment_area.entry((1, b[f])).or_default() += areas[f];
            *both.entry((a[f], b[f])).or_default() += areas[f];
        }
        let (mut e12, mut e21, mut local) = (0.0, 0.0, 0.0);
        for f in 0..n {
            let (ra, rb, shared) = (
                segment_area[&(0, a[f])],
                segment_area[&(1, b[f])],
                both[&(a[f], b[f])],
            );
            let (x, y) = ((ra - shared) / ra, (rb - shared) / rb);
            e12 += x;
            e21 += y;
            local += x.min(y);
        }
        (rand, e12.min(e21) / n as f64, local / n as f64)
    }

    #[test]
    fn benchmark_model_341() {
        let Some(data) = psb_dev() else {
            return;
        };
        let (t, p) = read_off(&data.join("off/341.off"));
        let h0 = crate::seg::read_seg(&data.join("seg/341/341_0.seg")).unwrap();
        let h1 = crate::seg::read_seg(&data.join("seg/341/341_1.seg")).unwrap();
        assert_eq!((t.len(), h0.len(), h1.len()), (3322, 3322, 3322));
        for h in [&h0, &h1] {
            assert_eq!(evaluate(&t, &p, h, h).unwrap(), Scores::default());
        }
        // The first human's six segments each lie inside one of the second's four, so
        // the first never merges what the second separates: Rf, GCE and LCE are 0 and
        // the other scores are strictly between 0 and 1.
        let nested = (0..h0.len()).all(|f| (0..h0.len()).all(|g| h0[f] != h0[g] || h1[f] == h1[g]));
        assert!(nested);
        let s = evaluate(&t, &p, &h0, &h1).unwrap();
        assert_eq!((s.hamming_rf, s.gce, s.lce), (0.0, 0.0, 0.0), "{s:?}");
        let in_open_unit = |name: &str, value: f64| {
            assert!(value > 0.0 && value < 1.0, "{name} = {value}");
        };
        for (name, value) in [
            ("rand", s.rand_index_error),
            ("hamming", s.hamming_distance),
            ("rm", s.hamming_rm),
            ("cd", s.cut_discrepancy),
        ] {
            in_open_unit(name, value);
        }
        // Neither of the first and the fourteenth humans refines the other: every score
        // is positive.
        let h13 = crate::seg::read_seg(&data.join("seg/341/341_13.seg")).unwrap();
        let s = evaluate(&t, &p, &h0, &h13).unwrap();
        println!("341_0 vs 341_13: {s:?}");
        for (name, value) in [
            ("rand", s.rand_index_error),
            ("hamming", s.hamming_distance),
            ("rm", s.hamming_rm),
            ("rf", s.hamming_rf),
            ("gce", s.gce),
            ("lce", s.lce),
            ("cd", s.cut_discrepancy),
        ] {
            in_open_unit(name, value);
        }
        assert!(s.lce <= s.gce, "LCE is at most GCE by definition");
        // The same scores from the definitions, computed independently of the contingency
        // table (3322 faces: 5.5 million pairs).
        let areas = face_areas(&t, &p).unwrap();
        let (rand, gce, lce) = scores_by_definition(&areas, &h0, &h13);
        assert!((s.rand_index_error - rand).abs() < 1e-12, "{rand} {s:?}");
        assert!(
            (s.gce - gce).abs() < 1e-12 && (s.lce - lce).abs() < 1e-12,
            "{s:?}"
        );
    }
}
