//! One split of a patch (`docs/algorithm.md` §2–§4): representatives, fuzzy membership
//! probabilities, the ε-fuzzy region and the k-means-like refinement.
//!
//! Every index here is a node of the patch's [`DualGraph`](crate::dual::DualGraph), not a
//! mesh face id. The steps are exposed one by one, as the GUI shows them.

use crate::distances::{PatchDistances, argmax_finite};
use crate::graph::CsrGraph;
use serde::Serialize;

/// The label of a face that is not yet assigned to a patch (the crate's one sentinel).
pub use crate::labels::FUZZY;

/// The state of one split: representatives, their distance rows, probabilities and labels.
#[derive(Clone, Debug, Serialize)]
pub struct FuzzySplit {
    /// The representative face of each patch.
    pub representatives: Vec<u32>,
    /// `rep_rows[j][f]` = Dist(REP_j, f).
    #[serde(skip)]
    pub rep_rows: Vec<Vec<f32>>,
    /// `probabilities[f * k + j]` = P(f ∈ S_j).
    #[serde(skip)]
    pub probabilities: Vec<f32>,
    /// The patch of each face, or [`FUZZY`].
    #[serde(skip)]
    pub labels: Vec<u32>,
    /// G(i) = min_{j<i} Dist(REP_i, REP_j) for i = 2, 3, … over the candidate sequence
    /// (index 0 holds G(2)); empty for a plain binary split.
    pub g_curve: Vec<f32>,
    /// ε used for the fuzzy region.
    pub epsilon: f32,
    /// Refinement rounds run.
    pub iterations: usize,
}

impl FuzzySplit {
    /// Number of patches.
    pub fn k(&self) -> usize {
        self.representatives.len()
    }

    /// Faces still fuzzy.
    pub fn fuzzy_count(&self) -> usize {
        self.labels.iter().filter(|&&l| l == FUZZY).count()
    }

    /// P(f ∈ S_j) for every patch j.
    pub fn face_probabilities(&self, f: usize) -> &[f32] {
        let k = self.k();
        &self.probabilities[f * k..(f + 1) * k]
    }

    /// A split with the given representatives and their distance rows (`rows[j][f]` =
    /// Dist(reps\[j\], f)), classified with `epsilon`.
    pub fn from_representatives(reps: Vec<u32>, rows: Vec<Vec<f32>>, epsilon: f32) -> Self {
        let mut split = FuzzySplit {
            representatives: reps,
            rep_rows: rows,
            probabilities: Vec::new(),
            labels: Vec::new(),
            g_curve: Vec::new(),
            epsilon,
            iterations: 0,
        };
        split.classify();
        split
    }

    /// The binary split of Katz & Tal: the two faces farthest apart as representatives.
    /// Needs a graph of at least two nodes.
    pub fn binary(g: &CsrGraph, dist: &mut PatchDistances, epsilon: f32) -> Self {
        let (a, b) = dist.farthest_pair(g);
        let reps = if a == b { vec![a] } else { vec![a, b] };
        let rep_rows = dist.rows(g, &reps);
        Self::from_representatives(reps, rep_rows, epsilon)
    }

    /// The k-way split: REP_1 the face of least distance sum, then each next the face
    /// farthest from all before, until there are `k` (fewer when the patch runs out of
    /// distinct faces), recording G(i), each new representative's distance to the nearest
    /// earlier one, in `g_curve`. When k is 2 the farthest pair is used, as for
    /// [`binary`](Self::binary).
    pub fn k_way(g: &CsrGraph, dist: &mut PatchDistances, k: usize, epsilon: f32) -> Self {
        let n = g.num_nodes();
        let want = k.min(n).max(1);
        let mut reps = vec![dist.central()];
        let mut rows = vec![dist.row(g, reps[0])];
        let mut nearest = rows[0].clone();
        let mut g_curve = Vec::new();
        while reps.len() < want {
            let Some(f) = argmax_finite(&nearest) else {
                break;
            };
            if nearest[f] <= 0.0 {
                break; // every face is a representative already
            }
            g_curve.push(nearest[f]);
            reps.push(f as u32);
            let row = dist.row(g, f as u32);
            for (m, &d) in nearest.iter_mut().zip(&row) {
                *m = m.min(d);
            }
            rows.push(row);
        }
        let k = k.min(reps.len());
        if k <= 2 {
            let mut split = Self::binary(g, dist, epsilon);
            split.g_curve = g_curve;
            return split;
        }
        reps.truncate(k);
        rows.truncate(k);
        let mut split = Self::from_representatives(reps, rows, epsilon);
        split.g_curve = g_curve;
        split
    }

    /// Adds one more patch: its representative is the face farthest from all current ones
    /// (the seed's "increment k"). The existing representatives stay. Returns false when
    /// every face is a representative already.
    pub fn increment_k(&mut self, g: &CsrGraph, dist: &mut PatchDistances) -> bool {
        let n = self.labels.len();
        let mut nearest = vec![f32::INFINITY; n];
        for row in &self.rep_rows {
            for (m, &d) in nearest.iter_mut().zip(row) {
                *m = m.min(d);
            }
        }
        match argmax_finite(&nearest) {
            Some(f) if nearest[f] > 0.0 => {
                self.representatives.push(f as u32);
                self.rep_rows.push(dist.row(g, f as u32));
                self.classify();
                true
            }
            _ => false,
        }
    }

    /// Σ_j Σ_f P(f ∈ S_j) · Dist(f, REP_j): what refinement lowers.
    pub fn objective(&self) -> f64 {
        let k = self.k();
        let mut total = 0f64;
        for (j, row) in self.rep_rows.iter().enumerate() {
            for (f, &d) in row.iter().enumerate() {
                if d.is_finite() {
                    total += (self.probabilities[f * k + j] * d) as f64;
                }
            }
        }
        total
    }

    /// The k-means-like refinement: REP_j ← argmin_f Σ_g P(g ∈ S_j) Dist(f, g), then the
    /// probabilities again, until the representatives stop changing, `max_iterations`
    /// rounds, or a round would make the split worse (then it is undone): when it would
    /// raise the [objective](Self::objective), or widen the fuzzy band (more faces within
    /// 2ε of two patches). Lowering Σ P·Dist alone does not keep the patches apart: moving
    /// each representative to the middle of its patch shortens every distance, and the
    /// faces far from all representatives grow alike in probability. So each kept round
    /// keeps or lowers the objective and keeps or narrows the band. Returns the rounds kept.
    pub fn refine(
        &mut self,
        g: &CsrGraph,
        dist: &mut PatchDistances,
        max_iterations: usize,
    ) -> usize {
        let k = self.k();
        let n = self.labels.len();
        let mut kept = 0;
        let mut weights = vec![0f32; n];
        for _ in 0..max_iterations {
            let before = self.objective();
            let fuzzy_before = self.fuzzy_count();
            let mut reps = self.representatives.clone();
            for j in 0..k {
                for (f, w) in weights.iter_mut().enumerate() {
                    *w = self.probabilities[f * k + j];
                }
                let candidate = dist.weighted_argmin(&weights);
                // Representatives stay distinct faces.
                if !reps
                    .iter()
                    .enumerate()
                    .any(|(i, &r)| i != j && r == candidate)
                {
                    reps[j] = candidate;
                }
            }
            if reps == self.representatives {
                break;
            }
            let changed: Vec<usize> = (0..k)
                .filter(|&j| reps[j] != self.representatives[j])
                .collect();
            let new_rows = dist.rows(g, &changed.iter().map(|&j| reps[j]).collect::<Vec<_>>());
            let saved = (
                self.representatives.clone(),
                self.rep_rows.clone(),
                self.probabilities.clone(),
                self.labels.clone(),
            );
            for (&j, row) in changed.iter().zip(new_rows) {
                self.representatives[j] = reps[j];
                self.rep_rows[j] = row;
            }
            self.classify();
            if self.objective() > before || self.fuzzy_count() > fuzzy_before {
                (
                    self.representatives,
                    self.rep_rows,
                    self.probabilities,
                    self.labels,
                ) = saved;
                break;
            }
            kept += 1;
        }
        self.iterations += kept;
        kept
    }

    /// Probabilities from the representatives' distances, and the ε-fuzzy labels.
    pub fn classify(&mut self) {
        let k = self.k();
        let n = self.rep_rows.first().map_or(0, Vec::len);
        self.probabilities.clear();
        self.probabilities.resize(n * k, 0.0);
        self.labels.clear();
        self.labels.resize(n, FUZZY);
        let threshold = 2.0 * self.epsilon;
        if k == 2 {
            self.classify_two(n, threshold);
            return;
        }
        for f in 0..n {
            let p = &mut self.probabilities[f * k..(f + 1) * k];
            let zero = (0..k).filter(|&j| self.rep_rows[j][f] <= 0.0).count();
            if zero > 0 {
                // A representative belongs to its own patch (ties share it).
                for (j, pj) in p.iter_mut().enumerate() {
                    *pj = if self.rep_rows[j][f] <= 0.0 {
                        1.0 / zero as f32
                    } else {
                        0.0
                    };
                }
            } else {
                let mut sum = 0f32;
                for (j, pj) in p.iter_mut().enumerate() {
                    let d = self.rep_rows[j][f];
                    *pj = if d.is_finite() { 1.0 / d } else { 0.0 };
                    sum += *pj;
                }
                if sum > 0.0 {
                    for pj in p.iter_mut() {
                        *pj /= sum;
                    }
                }
            }
            if k == 1 {
                self.labels[f] = 0;
                continue;
            }
            let (best, second) = top_two(p);
            if p[best] - p[second] > threshold || p[best] >= 1.0 {
                self.labels[f] = best as u32;
            }
        }
    }

    /// [`classify`](Self::classify) for two patches: the same arithmetic, in the same
    /// order, without the loops over patches (the candidate pairs of every binary split
    /// run it).
    fn classify_two(&mut self, n: usize, threshold: f32) {
        let (ra, rb) = (&self.rep_rows[0][..n], &self.rep_rows[1][..n]);
        let probabilities = &mut self.probabilities[..2 * n];
        let labels = &mut self.labels[..n];
        for (f, ((&da, &db), p)) in ra
            .iter()
            .zip(rb)
            .zip(probabilities.chunks_exact_mut(2))
            .enumerate()
        {
            let (pa, pb) = if da <= 0.0 || db <= 0.0 {
                // A representative belongs to its own patch (ties share it).
                let share = 1.0 / ((da <= 0.0) as u32 + (db <= 0.0) as u32) as f32;
                (
                    if da <= 0.0 { share } else { 0.0 },
                    if db <= 0.0 { share } else { 0.0 },
                )
            } else {
                let pa = if da.is_finite() { 1.0 / da } else { 0.0 };
                let pb = if db.is_finite() { 1.0 / db } else { 0.0 };
                let sum = pa + pb;
                if sum > 0.0 {
                    (pa / sum, pb / sum)
                } else {
                    (pa, pb)
                }
            };
            p[0] = pa;
            p[1] = pb;
            // top_two: the second patch wins only when strictly more probable.
            let (best, high, low) = if pb > pa { (1, pb, pa) } else { (0, pa, pb) };
            if high - low > threshold || high >= 1.0 {
                labels[f] = best;
            }
        }
    }

    /// The two most probable patches of face `f`.
    pub fn top_two(&self, f: usize) -> (usize, usize) {
        top_two(self.face_probabilities(f))
    }
}

/// Indices of the largest and second largest entries (first on ties).
pub(crate) fn top_two(p: &[f32]) -> (usize, usize) {
    let (mut a, mut b) = (0usize, usize::MAX);
    for j in 1..p.len() {
        if p[j] > p[a] {
            b = a;
            a = j;
        } else if b == usize::MAX || p[j] > p[b] {
            b = j;
        }
    }
    (a, if b == usize::MAX { a } else { b })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn path_graph(n: usize) -> CsrGraph {
        let edges: Vec<_> = (0..n as u32 - 1).map(|i| (i, i + 1, 1.0)).collect();
        CsrGraph::from_undirected_edges(n, &edges)
    }

    #[test]
    fn binary_split_of_a_path_has_a_fuzzy_middle() {
        let g = path_graph(21);
        let mut d = PatchDistances::new(&g, &Params::default()).expect("distances");
        let s = FuzzySplit::binary(&g, &mut d, 0.1);
        let mut reps = s.representatives.clone();
        reps.sort();
        assert_eq!(reps, vec![0, 20]);
        // P_B(f) = f / 20 from rep 0: fuzzy where 0.4 ≤ f/20 ≤ 0.6, i.e. faces 8..=12.
        let a = s
            .representatives
            .iter()
            .position(|&r| r == 0)
            .expect("rep 0");
        let fuzzy: Vec<usize> = (0..21).filter(|&f| s.labels[f] == FUZZY).collect();
        assert_eq!(fuzzy, (8..=12).collect::<Vec<_>>());
        assert_eq!(s.labels[0], a as u32);
        let p = s.face_probabilities(5);
        assert!((p[a] - 0.75).abs() < 1e-6, "{p:?}");
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn two_patches_classify_by_the_definition_at_representatives_and_unreached_faces() {
        // Faces: rep A, rep B, a tie at distance 0 from both, one A cannot reach, one
        // neither reaches, one nearer A (1 vs 3: P = 0.75 / 0.25), one in the middle.
        let inf = f32::INFINITY;
        let rows = vec![
            vec![0.0, 4.0, 0.0, inf, inf, 1.0, 2.0],
            vec![4.0, 0.0, 0.0, 2.0, inf, 3.0, 2.0],
        ];
        let s = FuzzySplit::from_representatives(vec![0, 1], rows, 0.1);
        let p: Vec<&[f32]> = (0..7).map(|f| s.face_probabilities(f)).collect();
        assert_eq!(p[0], [1.0, 0.0]);
        assert_eq!(p[1], [0.0, 1.0]);
        assert_eq!(p[2], [0.5, 0.5]);
        assert_eq!(p[3], [0.0, 1.0]);
        assert_eq!(p[4], [0.0, 0.0]);
        assert_eq!(p[5], [0.75, 0.25]);
        assert_eq!(p[6], [0.5, 0.5]);
        assert_eq!(s.labels, vec![0, 1, FUZZY, 1, FUZZY, 0, FUZZY]);
    }

    #[test]
    fn increment_and_refine_keep_distinct_representatives() {
        let g = path_graph(40);
        let mut d = PatchDistances::new(&g, &Params::default()).expect("distances");
        let mut s = FuzzySplit::binary(&g, &mut d, 0.1);
        assert!(s.increment_k(&g, &mut d));
        assert_eq!(s.k(), 3);
        let before = s.objective();
        s.refine(&g, &mut d, 10);
        assert!(s.objective() <= before + 1e-9);
        let mut r = s.representatives.clone();
        r.sort();
        r.dedup();
        assert_eq!(r.len(), 3);
    }
}
