//! One patch's split: into its connected components when it has several, else by fuzzy
//! clustering, the best of several representative pairs by normalised cut, and min cuts.
//! In automatic mode a patch is left whole only as a last resort: the few cheapest cuts, the
//! limb cuts ([`crate::limbs`]) and, at the root, the k-way split with k from the G-curve
//! (Katz and Tal's own root) are all scored for salience and the most salient is the
//! patch's split, whatever the threshold (so a re-cut at another detail stays exact).

use super::RunReport;
use crate::boundary::{assign_fuzzy, cut_cost, merge_islands, pieces};
use crate::decision::{SplitKind, requested};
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
        let areas: Vec<f32> = graph
            .faces
            .iter()
            .map(|&f| self.dual.areas[f as usize])
            .collect();
        // The G-curve belongs to the patch's k-way clustering, whichever cut is taken.
        let mut g_curve = std::mem::take(&mut split.g_curve);
        // `requested` reads the depth only to tell the root.
        let automatic = !requested(p, usize::from(!is_root));
        let root_k_way = if automatic && is_root {
            let t = Instant::now();
            let (curve, option) = root_k_way(graph, &mut dist, cap, p);
            g_curve = curve;
            report.timings.clustering += t.elapsed().as_secs_f64();
            option
        } else {
            None
        };
        let automatic = automatic.then(|| root_k_way.into_iter().collect());
        let (labels, cut_cost, cut_arcs, fuzzy_faces, salience) =
            self.best_cut(graph, &mut split, &mut dist, &areas, automatic, report);
        let Some((children, representatives)) = children_of(graph, &split, &labels) else {
            return Ok(None);
        };
        Ok(Some(Outcome {
            kind: SplitKind::Fuzzy,
            children,
            representatives,
            g_curve,
            cut_cost,
            cut_arcs,
            fuzzy_faces,
            path: Some(dist.path()),
            salience,
        }))
    }

    /// The split's cut and its salience. By-model splits (a target count, the root's
    /// fixed k) take the clustering's own cut, or (binary splits) the best of the candidate
    /// pairs' when its normalised cost is lower, cut again through the full ε band. In
    /// automatic mode the [`ALTERNATIVES`] cheapest of those cuts by normalised cost, each
    /// cut through the full band, the [`LIMB_CANDIDATES`] limb cuts and the cuts `automatic`
    /// holds (at the root, the k-way split of Katz and Tal's G-curve, [`root_k_way`]) are
    /// measured, and the most salient is taken (the cheapest on ties): a patch is left whole
    /// only when none of them is salient, and its salience says how many were tried. A cut
    /// other than the cheapest is taken only where every side keeps `min_faces` faces, a
    /// limb cut only where its concavity and protrusion reach [`LIMB_MIN_TERM`]. `split`
    /// becomes the split the cut came from. Returns the labels, the cut's capacity and arcs,
    /// the faces that were fuzzy before it, and its salience.
    fn best_cut(
        &self,
        graph: &DualGraph,
        split: &mut FuzzySplit,
        dist: &mut PatchDistances,
        areas: &[f32],
        automatic: Option<Vec<CutOption>>,
        report: &mut RunReport,
    ) -> (Vec<u32>, f64, usize, usize, Salience) {
        let p = self.params;
        let t = Instant::now();
        let spread = (split.k() == 2 && p.pair_candidates >= 2)
            .then(|| dist.spread_faces(&graph.graph, p.pair_candidates));
        let wanted = if automatic.is_some() { ALTERNATIVES } else { 1 };
        let mut options = cheapest_cuts(graph, split, spread.as_ref(), areas, p, wanted);
        if let Some(extra) = automatic {
            if let Some((faces, rows)) = spread.as_ref() {
                options.extend(limb_options(graph, faces, rows, areas, p));
            }
            options.extend(extra);
        }
        // A pair cut again through the full band, or a limb, may end on a cut already there.
        let mut i = 1;
        while i < options.len() {
            if options[..i].iter().any(|o| o.cut.0 == options[i].cut.0) {
                options.remove(i);
            } else {
                i += 1;
            }
        }
        report.timings.boundaries += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let measured: Vec<Salience> = options
            .par_iter()
            .map(|o| {
                let labels = &o.cut.0;
                salience::measure(graph, labels, &o.split.labels, areas, dist, self.model_area)
            })
            .collect();
        report.timings.salience += t.elapsed().as_secs_f64();
        // The most salient, the cheapest on ties (the options are in that order). Another
        // than the cheapest must leave every side at least `min_faces` faces (a sliver
        // along a crease scores as salient as a part), and a limb must be one.
        let mut best = 0;
        for (i, m) in measured.iter().enumerate() {
            let limb_ok =
                !options[i].limb || (m.concavity >= LIMB_MIN_TERM && m.protrusion >= LIMB_MIN_TERM);
            let eligible = i == 0 || (limb_ok && smaller_side(&options[i].cut.0) >= p.min_faces);
            if eligible && m.score > measured[best].score {
                best = i;
            }
        }
        let mut salience = measured[best];
        salience.tried = options.len() as u32;
        let chosen = options.swap_remove(best);
        *split = chosen.split;
        let (labels, cost, arcs) = chosen.cut;
        (labels, cost, arcs, chosen.fuzzy, salience)
    }
}

/// Faces on the smallest side of a cut's `labels`.
fn smaller_side(labels: &[u32]) -> usize {
    let k = labels.iter().map(|&l| l as usize + 1).max().unwrap_or(0);
    let mut sizes = vec![0usize; k];
    for &l in labels {
        sizes[l as usize] += 1;
    }
    sizes.into_iter().min().unwrap_or(0)
}

/// The most representatives the root's G-curve is drawn for in automatic mode.
pub const ROOT_MAX_K: usize = 10;

/// Katz and Tal's k-way root: representatives added up to [`ROOT_MAX_K`] (at most `cap`),
/// the G-curve of their distances to the nearest earlier one, and k where the curve drops
/// most (`G(k) − G(k+1)` largest); the k-way split with k ≥ 3 refined and cut, or `None`
/// where the drop is largest at k = 2 (the binary cuts stand for it). Returns the curve too.
fn root_k_way(
    graph: &DualGraph,
    dist: &mut PatchDistances,
    cap: usize,
    p: &Params,
) -> (Vec<f32>, Option<CutOption>) {
    let most = ROOT_MAX_K.min(cap);
    let drawn = FuzzySplit::k_way(&graph.graph, dist, most, p.epsilon);
    let curve = drawn.g_curve;
    // curve[i] is G(i + 2).
    let k = (0..curve.len().saturating_sub(1))
        .max_by(|&a, &b| {
            (curve[a] - curve[a + 1])
                .total_cmp(&(curve[b] - curve[b + 1]))
                .then(b.cmp(&a))
        })
        .map_or(2, |i| i + 2);
    if k < 3 {
        return (curve, None);
    }
    // The k-way split's representatives are the first k drawn for the curve (each is the
    // face farthest from those before it), so their rows are reused rather than computed
    // again.
    let (mut reps, mut rows) = (drawn.representatives, drawn.rep_rows);
    reps.truncate(k);
    rows.truncate(k);
    let mut split = FuzzySplit::from_representatives(reps, rows, p.epsilon);
    split.refine(&graph.graph, dist, p.max_iterations);
    let option = CutOption {
        fuzzy: split.fuzzy_count(),
        cut: cut_through(graph, &split, p),
        split,
        limb: false,
    };
    (curve, Some(option))
}

/// In automatic mode, how many of a patch's cheapest cuts (by normalised cost) are measured
/// for salience before the patch is left whole.
pub const ALTERNATIVES: usize = 3;

/// In automatic mode, how many limb cuts ([`crate::limbs`]) are measured besides: those of
/// the far-apart faces whose limb is longest against its girth.
pub const LIMB_CANDIDATES: usize = 3;

/// A limb cut is taken only where its concavity and protrusion terms reach this: it cuts a
/// part that protrudes (longer than a hemisphere of its base) at a base at least as concave
/// as the surface around it. A limb row's level set can otherwise lie across a smooth
/// cylinder, which the other terms alone may score as salient.
pub const LIMB_MIN_TERM: f32 = 0.5;

/// One cut a split may take: the split it came from, the cut, the faces that were fuzzy
/// before it, and whether it is a limb cut.
struct CutOption {
    split: FuzzySplit,
    cut: Cut,
    fuzzy: usize,
    limb: bool,
}

/// The clustering's own cut of `split` and (with the far-apart faces `spread`) the
/// candidate pairs' cuts, the `wanted` cheapest distinct ones by normalised cost, each
/// pair's cut again through the full ε band; the clustering's cut first on equal costs.
fn cheapest_cuts(
    graph: &DualGraph,
    split: &FuzzySplit,
    spread: Option<&(Vec<u32>, Vec<Vec<f32>>)>,
    areas: &[f32],
    p: &Params,
    wanted: usize,
) -> Vec<CutOption> {
    let (own, pairs) = rayon::join(
        || cut_through(graph, split, p),
        || match spread {
            Some((faces, rows)) => ranked_candidates(graph, faces, rows, areas, p, wanted),
            None => Vec::new(),
        },
    );
    let own_score = if spread.is_some() {
        normalised_cut(areas, &own.0, own.1)
    } else {
        0.0
    };
    let mut ranked: Vec<(f64, Option<FuzzySplit>, Cut)> = vec![(own_score, None, own)];
    ranked.extend(
        pairs
            .into_iter()
            .map(|(score, _, s, l, c, a)| (score, Some(s), (l, c, a))),
    );
    // Stable: equal costs keep the clustering's cut, then the pairs' order. Pairs that end
    // on the same cut are one option.
    ranked.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut distinct: Vec<(f64, Option<FuzzySplit>, Cut)> = Vec::with_capacity(wanted);
    for option in ranked {
        if distinct.len() == wanted {
            break;
        }
        if distinct.iter().all(|d| d.2.0 != option.2.0) {
            distinct.push(option);
        }
    }
    distinct
        .into_par_iter()
        .map(|(_, s, cut)| match s {
            None => CutOption {
                split: split.clone(),
                cut,
                fuzzy: split.fuzzy_count(),
                limb: false,
            },
            Some(mut s) => {
                let mut cut = cut;
                if p.candidate_epsilon != p.epsilon {
                    s.epsilon = p.epsilon;
                    s.classify();
                    cut = cut_through(graph, &s, p);
                }
                CutOption {
                    fuzzy: s.fuzzy_count(),
                    split: s,
                    cut,
                    limb: false,
                }
            }
        })
        .collect()
}

/// The limb cuts of the far-apart `faces` (with their distance `rows`): the
/// [`LIMB_CANDIDATES`] most limb-like, each cut through its band.
fn limb_options(
    graph: &DualGraph,
    faces: &[u32],
    rows: &[Vec<f32>],
    areas: &[f32],
    p: &Params,
) -> Vec<CutOption> {
    let mut limbs: Vec<(f64, usize, FuzzySplit)> = faces
        .par_iter()
        .zip(rows)
        .enumerate()
        .filter_map(|(i, (&f, row))| {
            crate::limbs::limb_split(f, row, areas, p.epsilon).map(|(r, s)| (r, i, s))
        })
        .collect();
    // Most limb-like first, the earlier face on ties.
    limbs.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
    limbs.truncate(LIMB_CANDIDATES);
    limbs
        .into_par_iter()
        .map(|(_, _, s)| CutOption {
            fuzzy: s.fuzzy_count(),
            cut: cut_through(graph, &s, p),
            split: s,
            limb: true,
        })
        .collect()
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
/// pair cut on its own through the candidate band; the `count` cheapest distinct cuts by
/// normalised cut, in that order (the lower pair index first on ties, so the result does not depend on the
/// thread count).
fn ranked_candidates(
    graph: &DualGraph,
    faces: &[u32],
    rows: &[Vec<f32>],
    areas: &[f32],
    p: &Params,
    count: usize,
) -> Vec<Candidate> {
    let pairs: Vec<(usize, usize)> = (0..faces.len())
        .flat_map(|i| (i + 1..faces.len()).map(move |j| (i, j)))
        .collect();
    // Each pair's cost first, then only the kept pairs hold their split and cut.
    let mut costs: Vec<(f64, usize, Cut)> = pairs
        .par_iter()
        .enumerate()
        .map(|(index, &(i, j))| {
            let s = FuzzySplit::from_representatives(
                vec![faces[i], faces[j]],
                vec![rows[i].clone(), rows[j].clone()],
                p.candidate_epsilon,
            );
            let (l, c, a) = cut_through(graph, &s, p);
            (normalised_cut(areas, &l, c), index, (l, c, a))
        })
        .collect();
    costs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    // Pairs that end on the same cut count once.
    let mut kept: Vec<(f64, usize, Cut)> = Vec::with_capacity(count);
    for c in costs {
        if kept.len() == count {
            break;
        }
        if kept.iter().all(|k| k.2.0 != c.2.0) {
            kept.push(c);
        }
    }
    kept.into_iter()
        .map(|(score, index, (l, c, a))| {
            let (i, j) = pairs[index];
            let s = FuzzySplit::from_representatives(
                vec![faces[i], faces[j]],
                vec![rows[i].clone(), rows[j].clone()],
                p.candidate_epsilon,
            );
            (score, index, s, l, c, a)
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use halfedge::Mesh;

    /// Four capsules of radius 0.2 from the origin along ±x and ±y, 1.5 long, in one
    /// surface: its concave creases where the arms meet make a G-curve with steps.
    fn cross() -> Mesh {
        let capsule = |p: Vec3, dir: Vec3| {
            let t = p.dot(dir).clamp(0.0, 1.5);
            (p - dir * t).length() - 0.2
        };
        let field = |p: Vec3| {
            [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y]
                .into_iter()
                .map(|d| capsule(p, d))
                .fold(f32::INFINITY, f32::min)
        };
        let (positions, triangles) =
            halfedge::implicit::polygonise(&field, Vec3::splat(-1.8), Vec3::splat(1.8), 0.06);
        Mesh::from_triangles(positions, &triangles).expect("mesh").0
    }

    #[test]
    fn the_k_way_root_takes_k_where_the_g_curve_drops_most() {
        let mesh = cross();
        let params = Params::default();
        let dual = DualMesh::new(&mesh, &params);
        let graph = DualGraph::whole(&dual, &params);
        let mut dist = PatchDistances::new(&graph.graph, &params).expect("distances");
        let (curve, option) = root_k_way(&graph, &mut dist, usize::MAX, &params);
        assert_eq!(curve.len(), ROOT_MAX_K - 1, "G(2)..G(10): {curve:?}");
        assert!(curve.windows(2).all(|w| w[0] >= w[1]), "G falls: {curve:?}");
        // curve[i] is G(i + 2); the largest drop G(k) − G(k + 1), found by hand.
        let mut k = 2;
        for i in 1..curve.len() - 1 {
            if curve[i] - curve[i + 1] > curve[k - 2] - curve[k - 1] {
                k = i + 2;
            }
        }
        assert!(
            k >= 3,
            "this cross's curve drops most past k = 2: {curve:?}"
        );
        let option = option.expect("k ≥ 3");
        assert_eq!(option.split.k(), k, "{curve:?}");
        // The cut labels every face with one of the k patches, each patch kept.
        let labels = &option.cut.0;
        assert_eq!(labels.len(), graph.len());
        let mut used: Vec<u32> = labels.clone();
        used.sort_unstable();
        used.dedup();
        assert_eq!(used, (0..k as u32).collect::<Vec<_>>());
        // With room for only two patches, there is no k-way option.
        let (_, none) = root_k_way(&graph, &mut dist, 2, &params);
        assert!(none.is_none());
    }
}
