//! One patch's split: into its connected components when it has several, else by fuzzy
//! clustering, the best of several representative pairs by normalised cut, and min cuts.

use super::RunReport;
use crate::boundary::{assign_fuzzy, cut_cost, merge_islands, pieces};
use crate::decision::SplitKind;
use crate::distances::PatchDistances;
use crate::dual::{DualGraph, DualMesh};
use crate::error::Result;
use crate::fuzzy::FuzzySplit;
use crate::params::{DistancePath, Params};
use crate::salience::{self, Salience};
use rayon::prelude::*;
use std::time::Instant;

/// A patch's best split, before the decision on it.
pub(super) struct Outcome {
    pub kind: SplitKind,
    pub children: Vec<Vec<u32>>,
    pub representatives: Vec<u32>,
    pub g_curve: Vec<f32>,
    pub cut_cost: f64,
    /// Arcs the cut crosses.
    pub cut_arcs: usize,
    pub fuzzy_faces: usize,
    pub path: Option<DistancePath>,
    pub salience: Salience,
}

/// What a split reads: the dual mesh and the parameters. A split depends on nothing else
/// (its patch's graph, whether it is the root, and the room left), so splits of
/// different patches can run at once.
#[derive(Clone, Copy)]
pub(super) struct Splitter<'a> {
    pub dual: &'a DualMesh,
    pub params: &'a Params,
    /// The whole mesh's area in the dual's unit frame.
    pub model_area: f64,
}

/// A cut of a patch: the label of each of its faces, the cut's capacity and arc count.
type Cut = (Vec<u32>, f64, usize);

/// The best candidate pair's cut: its normalised cost, its index among the pairs, the
/// split it came from, and the cut.
type Candidate = (f64, usize, FuzzySplit, Vec<u32>, f64, usize);

impl Splitter<'_> {
    /// Splits one patch: into its components when it has several, else by fuzzy clustering.
    /// `room` caps the number of children. `None` when the split gives one patch. Adds its
    /// stage times and distance path to `report`.
    pub fn split(
        &self,
        graph: &DualGraph,
        is_root: bool,
        room: Option<usize>,
        report: &mut RunReport,
    ) -> Result<Option<Outcome>> {
        if let Some(outcome) = components(graph) {
            return Ok(Some(outcome));
        }
        let p = self.params;
        let t = Instant::now();
        let mut dist = PatchDistances::new(&graph.graph, p)?;
        report.timings.distances += t.elapsed().as_secs_f64();
        report.peak_distance_bytes = report.peak_distance_bytes.max(dist.planned_bytes());
        report.count_path(dist.path());
        let t = Instant::now();
        let cap = room.unwrap_or(usize::MAX).max(2);
        // Every split but a root with a fixed k is binary, so that a target count is
        // reached exactly and each split can be the best of several representative pairs.
        let k = match p.k {
            Some(k) if is_root => k.min(cap),
            _ => 2,
        };
        let mut split = FuzzySplit::k_way(&graph.graph, &mut dist, k, p.epsilon);
        split.refine(&graph.graph, &mut dist, p.max_iterations);
        report.timings.clustering += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let areas: Vec<f32> = graph
            .faces
            .iter()
            .map(|&f| self.dual.areas[f as usize])
            .collect();
        let ((labels, cut_cost, cut_arcs), fuzzy_faces) =
            self.best_cut(graph, &mut split, &mut dist, &areas);
        report.timings.boundaries += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let salience = salience::measure(
            graph,
            &labels,
            &split.labels,
            &areas,
            &dist,
            self.model_area,
        );
        report.timings.salience += t.elapsed().as_secs_f64();
        let Some((children, representatives)) = children_of(graph, &split, &labels) else {
            return Ok(None);
        };
        Ok(Some(Outcome {
            kind: SplitKind::Fuzzy,
            children,
            representatives,
            g_curve: std::mem::take(&mut split.g_curve),
            cut_cost,
            cut_arcs,
            fuzzy_faces,
            path: Some(dist.path()),
            salience,
        }))
    }

    /// The clustering's own cut, or (binary splits) the best of the candidate pairs' when
    /// its normalised cost is lower, cut again through the full ε band; `split` becomes the
    /// split the cut came from. Returns the cut and the faces that were fuzzy before it.
    fn best_cut(
        &self,
        graph: &DualGraph,
        split: &mut FuzzySplit,
        dist: &mut PatchDistances,
        areas: &[f32],
    ) -> (Cut, usize) {
        let p = self.params;
        let mut fuzzy_faces = split.fuzzy_count();
        let spread = (split.k() == 2 && p.pair_candidates >= 2)
            .then(|| dist.spread_faces(&graph.graph, p.pair_candidates));
        let current: &FuzzySplit = split;
        let (mut cut, best_pair) = rayon::join(
            || cut_through(graph, current, p),
            || {
                let (faces, rows) = spread.as_ref()?;
                best_candidate(graph, faces, rows, areas, p)
            },
        );
        if spread.is_none() {
            return (cut, fuzzy_faces);
        }
        let best = normalised_cut(areas, &cut.0, cut.1);
        if let Some((score, _, s, l, c, a)) = best_pair
            && score < best
        {
            fuzzy_faces = s.fuzzy_count();
            *split = s;
            cut = (l, c, a);
            // The winner is cut again through the full ε band.
            if p.candidate_epsilon != p.epsilon {
                split.epsilon = p.epsilon;
                split.classify();
                fuzzy_faces = split.fuzzy_count();
                cut = cut_through(graph, split, p);
            }
        }
        (cut, fuzzy_faces)
    }
}

/// The split of a patch into its connected components, `None` when it has one.
fn components(graph: &DualGraph) -> Option<Outcome> {
    let n = graph.len();
    let (component, sizes) = pieces(&graph.graph, &vec![0; n]);
    if sizes.len() < 2 {
        return None;
    }
    let mut children = vec![Vec::new(); sizes.len()];
    for (i, &c) in component.iter().enumerate() {
        children[c as usize].push(graph.faces[i]);
    }
    Some(Outcome {
        kind: SplitKind::Components,
        children,
        representatives: Vec::new(),
        g_curve: Vec::new(),
        cut_cost: 0.0,
        cut_arcs: 0,
        fuzzy_faces: 0,
        path: None,
        salience: Salience::default(),
    })
}

/// Each pair of the far-apart `faces` (with their distance `rows`) as representatives, every
/// pair cut on its own through the candidate band; the reduction keeps the best pair by
/// normalised cut, the first on ties, so the result does not depend on the thread count,
/// and holds only the best candidate per thread rather than all of them.
fn best_candidate(
    graph: &DualGraph,
    faces: &[u32],
    rows: &[Vec<f32>],
    areas: &[f32],
    p: &Params,
) -> Option<Candidate> {
    let pairs: Vec<(usize, usize)> = (0..faces.len())
        .flat_map(|i| (i + 1..faces.len()).map(move |j| (i, j)))
        .collect();
    pairs
        .par_iter()
        .enumerate()
        .map(|(index, &(i, j))| {
            let s = FuzzySplit::from_representatives(
                vec![faces[i], faces[j]],
                vec![rows[i].clone(), rows[j].clone()],
                p.candidate_epsilon,
            );
            let (l, c, a) = cut_through(graph, &s, p);
            Some((normalised_cut(areas, &l, c), index, s, l, c, a))
        })
        .reduce(
            || None,
            |x, y| match (x, y) {
                (Some(x), Some(y)) => {
                    if (y.0 < x.0) || (y.0 == x.0 && y.1 < x.1) {
                        Some(y)
                    } else {
                        Some(x)
                    }
                }
                (x, None) => x,
                (None, y) => y,
            },
        )
}

/// The mesh faces of each non-empty patch of `labels` and its representative mesh face,
/// `None` when fewer than two patches are left.
fn children_of(
    graph: &DualGraph,
    split: &FuzzySplit,
    labels: &[u32],
) -> Option<(Vec<Vec<u32>>, Vec<u32>)> {
    let mut children = vec![Vec::new(); split.k()];
    for (i, &l) in labels.iter().enumerate() {
        children[l as usize].push(graph.faces[i]);
    }
    let mut representatives = Vec::new();
    let mut kept = Vec::new();
    for (j, c) in children.into_iter().enumerate() {
        if !c.is_empty() {
            representatives.push(graph.faces[split.representatives[j] as usize]);
            kept.push(c);
        }
    }
    (kept.len() >= 2).then_some((kept, representatives))
}

/// cut · (A / A_0 + A / A_1) over the two labels of a binary split: low for a cheap cut
/// between parts of comparable area (a normalised cut).
fn normalised_cut(areas: &[f32], labels: &[u32], cut: f64) -> f64 {
    let mut a = [0f64; 2];
    for (&l, &ar) in labels.iter().zip(areas) {
        a[(l as usize).min(1)] += ar as f64;
    }
    let total = a[0] + a[1];
    if a[0] <= 0.0 || a[1] <= 0.0 {
        return f64::INFINITY;
    }
    cut * (total / a[0] + total / a[1])
}

/// Assigns the fuzzy faces of `split` by `params.boundary`, merges stray islands, and
/// returns the labels with the cut's capacity and arc count.
fn cut_through(graph: &DualGraph, split: &FuzzySplit, params: &Params) -> Cut {
    let mut labels = assign_fuzzy(graph, split, params.boundary);
    merge_islands(graph, &mut labels, params.min_island);
    let (cost, arcs) = cut_cost(graph, &labels);
    (labels, cost, arcs)
}
