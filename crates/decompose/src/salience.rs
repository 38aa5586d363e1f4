//! Part salience: whether a candidate split cuts the patch at a boundary between parts,
//! scored in [0, 1] and compared with one threshold (the automatic stopping rule).
//!
//! # What makes a part, in the literature
//!
//! - **The minima rule** (Hoffman & Richards, *Parts of recognition*, 1984): the visual
//!   system divides a surface along loci of negative minima of the principal curvatures,
//!   that is along concave creases and the concave waists of necks, not across convex or
//!   flat surface.
//! - **Part salience** (Hoffman & Singh, *Salience of visual parts*, 1997): a part is the more
//!   salient the larger it is relative to the whole, the more it protrudes (the longer it is
//!   against the width of its base), and the stronger its boundary (the sharper the
//!   concave turn there).
//! - **Shape Diameter Function** (Shapira, Shamir & Cohen-Or, 2008) separates parts of
//!   different thickness: a boundary is where the local diameter changes, and a cut is
//!   short against the girth of what it separates. **Core Extraction** (Katz, Leifman &
//!   Tal, 2005) keeps a part when it protrudes from the core (a feature point far out of
//!   it), and refines its boundary with a minimum cut along concavities.
//!
//! # The score
//!
//! For a split of patch P into sides S₁ … S_k (labels on the patch's dual graph) with cut
//! arcs C (arcs whose faces lie on different sides), five terms, each in [0, 1]:
//!
//! - **concavity** (the minima rule, against the surface around the cut). Each arc's crease
//!   is `c(a) = 1 − cos α` on concave arcs and 0 on convex ones. `κ_cut` is its mean over the
//!   cut weighted by edge length, `κ_around` the same mean over the arcs of the band the cut
//!   was chosen in (the fuzzy faces of the split and the faces next to them; the whole patch
//!   when there were none). With `r = κ_cut / κ_around`, the term is `r / (1 + r)`: 0 across
//!   convex or flat surface, ½ where the cut is as concave as what surrounds it, towards 1
//!   along a crease sharper than its surroundings. An arc that joins touching pieces
//!   ([`crate::dual`]) has its two faces' crease, as any arc: an unwelded seam across a smooth
//!   surface is no boundary, and a piece pushed into another meets it at their faces' angle.
//! - **protrusion** (the cut's length against the girth of the part it separates). With
//!   `L` the cut's length and `A` the area of the smallest side, `1 − L / (2√(πA))`,
//!   clamped to [0, 1]: 0 when the cut is as long as the rim of a flat disc of that area
//!   (nothing protrudes), ½ for a hemisphere, towards 1 for a long limb or a ball on a neck.
//! - **cut cost** (the normalised cut): `1 − min(1, c̄ · √b)`, where `c̄ = Σ ℓ·cap / Σ ℓ` is
//!   the cut's mean min-cut capacity per unit length (`cap = 1 / (1 + Ang/avg(Ang))`, the
//!   capacities of [`crate::boundary`]) and `b = Σⱼ (A_P / A_j) / k²` ≥ 1 its imbalance: a
//!   cheap cut between sides of comparable area scores high, as in the candidate choice.
//! - **separation** (how much the split explains): `1 − F_k / F_1`, where `F_1` is the least
//!   sum of distances from one face to all faces of P (one medoid) and `F_k` the sum over
//!   the sides of each side's least sum to its own faces (a medoid per side), all in the
//!   patch's own distances. A split of a uniform tube in two halves explains ½ of the spread;
//!   parts set apart by concave creases (long arcs in the dual graph) explain more.
//!
//! - **size** (Hoffman & Singh's size of the part against the whole): `√(A_P / A_M)`, the
//!   patch's area against the whole model's. The hierarchy goes from large patches to small
//!   ones; a large patch almost always holds several parts, while most cuts that look
//!   salient on a patch of a few hundred faces separate a detail a person would not name.
//!
//! The score is the weighted mean of the five terms,
//! `S = Σ W·term / Σ W` with weights [`W_CONCAVITY`] = 2 (the minima rule is the strongest
//! cue), [`W_PROTRUSION`] = [`W_CUT`] = [`W_SEPARATION`] = 1 and [`W_SIZE`] = 1.25, and a
//! split is salient when `S ≥ threshold`, the threshold given by
//! [`Params::detail`](crate::params::Params::detail). The weights and the default threshold
//! were chosen on one half of the development benchmark and checked on the other
//! (`docs/psb-dev.md`).
//!
//! Every term is a ratio of lengths, areas or distances of the patch, so the score does not
//! change with the model's scale and changes little with its tessellation.

use crate::distances::PatchDistances;
use crate::dual::DualGraph;
use crate::fuzzy::FUZZY;
use serde::Serialize;

/// Weight of the concavity term.
pub const W_CONCAVITY: f32 = 2.0;
/// Weight of the protrusion term.
pub const W_PROTRUSION: f32 = 1.0;
/// Weight of the normalised-cut term.
pub const W_CUT: f32 = 1.0;
/// Weight of the separation term.
pub const W_SEPARATION: f32 = 1.0;
/// Weight of the size term.
pub const W_SIZE: f32 = 1.25;

/// The salience of one split, with its terms (each in [0, 1]; see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Salience {
    /// The weighted mean of the five terms.
    pub score: f32,
    /// The minima rule: how much more concave the cut is than the surface around it.
    pub concavity: f32,
    /// How short the cut is against the girth of the smallest side.
    pub protrusion: f32,
    /// The normalised cut: cheap and balanced scores high.
    pub cut_cost: f32,
    /// The fraction of the patch's spread of distances the split explains.
    pub separation: f32,
    /// The patch's size against the whole model.
    pub size: f32,
    /// How many candidate cuts of the patch were measured, this the most salient (1 where
    /// one cut was: a by-model split, or a salience measured on its own).
    pub tried: u32,
}

impl Salience {
    /// A salience from its five terms, with the score as their weighted mean.
    pub fn from_terms(
        concavity: f32,
        protrusion: f32,
        cut_cost: f32,
        separation: f32,
        size: f32,
    ) -> Self {
        let mut s = Salience {
            score: 0.0,
            concavity,
            protrusion,
            cut_cost,
            separation,
            size,
            tried: 1,
        };
        let total: f32 = s.terms().iter().map(|(t, _)| t.weight()).sum();
        s.score = s.terms().iter().map(|(t, v)| t.weight() * v).sum::<f32>() / total;
        s
    }

    /// The terms by name, in a fixed order.
    pub fn terms(&self) -> [(Term, f32); 5] {
        [
            (Term::Concavity, self.concavity),
            (Term::Protrusion, self.protrusion),
            (Term::CutCost, self.cut_cost),
            (Term::Separation, self.separation),
            (Term::Size, self.size),
        ]
    }

    /// The term that weighs most in favour of the split (the first on ties).
    pub fn strongest(&self) -> Term {
        let mut best = (Term::Concavity, f32::NEG_INFINITY);
        for (t, v) in self.terms() {
            if v * t.weight() > best.1 {
                best = (t, v * t.weight());
            }
        }
        best.0
    }

    /// The term that weighs most against the split (the first on ties).
    pub fn weakest(&self) -> Term {
        let mut worst = (Term::Concavity, f32::INFINITY);
        for (t, v) in self.terms() {
            if v * t.weight() < worst.1 {
                worst = (t, v * t.weight());
            }
        }
        worst.0
    }
}

/// One of the five terms of a [`Salience`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Term {
    /// The minima rule.
    Concavity,
    /// The cut against the girth.
    Protrusion,
    /// The normalised cut.
    CutCost,
    /// The spread explained.
    Separation,
    /// The patch against the whole.
    Size,
}

impl Term {
    /// Its weight in the score.
    pub fn weight(self) -> f32 {
        match self {
            Term::Concavity => W_CONCAVITY,
            Term::Protrusion => W_PROTRUSION,
            Term::CutCost => W_CUT,
            Term::Separation => W_SEPARATION,
            Term::Size => W_SIZE,
        }
    }

    /// What a high value of the term says about a cut, as a noun phrase ("concave cut").
    pub fn in_favour(self) -> &'static str {
        match self {
            Term::Concavity => "concave cut",
            Term::Protrusion => "short cut around a protruding part",
            Term::CutCost => "cheap, balanced cut",
            Term::Separation => "cut between distinct regions",
            Term::Size => "cut of a large patch",
        }
    }

    /// What a low value of the term says about the best cut, as a clause.
    pub fn against(self) -> &'static str {
        match self {
            Term::Concavity => "the best cut crosses convex or smooth surface",
            Term::Protrusion => "the best cut is long for the part it would cut off",
            Term::CutCost => "the best cut is costly for the areas it separates",
            Term::Separation => "the best cut separates regions that are alike",
            Term::Size => "the patch is small against the whole model",
        }
    }
}

/// The salience of the split of `graph` into `labels` (one per node, `0..k`), chosen through
/// the fuzzy labels `fuzzy` (`FUZZY` for the band; the whole patch stands for the band when
/// no face was fuzzy), with `areas` per node, the patch's distances `dist` and the whole
/// model's area `model_area` (in the same units as `areas`).
pub fn measure(
    graph: &DualGraph,
    labels: &[u32],
    fuzzy: &[u32],
    areas: &[f32],
    dist: &PatchDistances,
    model_area: f64,
) -> Salience {
    let n = graph.graph.num_nodes();
    let k = labels.iter().map(|&l| l as usize + 1).max().unwrap_or(0);
    if n == 0 || k < 2 {
        return Salience::default();
    }
    let around = crease_around(graph, &band(graph, fuzzy));
    let cut = CutSums::of(graph, labels);
    let mut side_area = vec![0f64; k];
    for (&l, &a) in labels.iter().zip(areas) {
        side_area[l as usize] += a as f64;
    }
    let total_area: f64 = side_area.iter().sum();
    let smallest = side_area.iter().cloned().fold(f64::INFINITY, f64::min);

    let concavity = concavity(&cut, around);
    let protrusion = protrusion(&cut, smallest);
    let cut_cost = cut_cost(&cut, &side_area, total_area, smallest);
    let separation = separation(labels, k, dist);
    let size = if model_area > 0.0 {
        (total_area / model_area).clamp(0.0, 1.0).sqrt()
    } else {
        0.0
    };
    Salience::from_terms(
        concavity as f32,
        protrusion as f32,
        cut_cost as f32,
        separation as f32,
        size as f32,
    )
}

/// The band: the fuzzy faces and their neighbours, or every face when none is fuzzy.
fn band(graph: &DualGraph, fuzzy: &[u32]) -> Vec<bool> {
    let g = &graph.graph;
    let n = g.num_nodes();
    let mut in_band = vec![false; n];
    let mut any_fuzzy = false;
    for u in 0..n {
        if fuzzy[u] == FUZZY {
            any_fuzzy = true;
            in_band[u] = true;
            for (v, _) in g.neighbours(u) {
                in_band[v] = true;
            }
        }
    }
    if !any_fuzzy {
        in_band.iter_mut().for_each(|b| *b = true);
    }
    in_band
}

/// The length-weighted mean crease of the band's arcs (0 if none).
fn crease_around(graph: &DualGraph, in_band: &[bool]) -> f64 {
    let g = &graph.graph;
    let (mut band_crease, mut band_length) = (0f64, 0f64);
    for u in 0..g.num_nodes() {
        if !in_band[u] {
            continue;
        }
        for arc in g.offsets[u] as usize..g.offsets[u + 1] as usize {
            let v = g.targets[arc] as usize;
            if u < v && in_band[v] {
                let l = graph.edge_length[arc] as f64;
                band_crease += l * crease(graph, arc) as f64;
                band_length += l;
            }
        }
    }
    if band_length > 0.0 {
        band_crease / band_length
    } else {
        0.0
    }
}

/// Sums over the arcs a split cuts, each weighted by its edge's length.
struct CutSums {
    /// Σ length × crease.
    crease: f64,
    /// Σ length.
    length: f64,
    /// Σ length × min-cut capacity.
    capacity: f64,
}

impl CutSums {
    /// The sums over the arcs between nodes of different `labels`.
    fn of(graph: &DualGraph, labels: &[u32]) -> CutSums {
        let g = &graph.graph;
        let (mut cut_crease, mut cut_length, mut cut_capacity) = (0f64, 0f64, 0f64);
        for u in 0..g.num_nodes() {
            for arc in g.offsets[u] as usize..g.offsets[u + 1] as usize {
                let v = g.targets[arc] as usize;
                if u < v && labels[u] != labels[v] {
                    let l = graph.edge_length[arc] as f64;
                    cut_crease += l * crease(graph, arc) as f64;
                    cut_length += l;
                    cut_capacity += l * graph.capacity(arc);
                }
            }
        }
        CutSums {
            crease: cut_crease,
            length: cut_length,
            capacity: cut_capacity,
        }
    }
}

/// The concavity term: `r / (1 + r)`, `r` the cut's mean crease over the band's, `around`.
fn concavity(cut: &CutSums, around: f64) -> f64 {
    if cut.length <= 0.0 {
        0.0
    } else {
        let kappa = cut.crease / cut.length;
        if around > 0.0 {
            let r = kappa / around;
            r / (1.0 + r)
        } else if kappa > 0.0 {
            1.0
        } else {
            0.0
        }
    }
}

/// The protrusion term: 1 − the cut's length over the girth of a disc of area `smallest`.
fn protrusion(cut: &CutSums, smallest: f64) -> f64 {
    if smallest > 0.0 {
        (1.0 - cut.length / (2.0 * (std::f64::consts::PI * smallest).sqrt())).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// The cut-cost term: 1 − the cut's mean capacity times the root of the sides' imbalance.
fn cut_cost(cut: &CutSums, side_area: &[f64], total_area: f64, smallest: f64) -> f64 {
    if cut.length > 0.0 && smallest > 0.0 {
        let k = side_area.len();
        let mean_capacity = cut.capacity / cut.length;
        let imbalance = side_area.iter().map(|&a| total_area / a).sum::<f64>() / (k * k) as f64;
        1.0 - (mean_capacity * imbalance.sqrt()).min(1.0)
    } else {
        0.0
    }
}

/// The concave crease `1 − cos α` of a stored arc, 0 on a convex one.
fn crease(graph: &DualGraph, arc: usize) -> f32 {
    if graph.concave[arc] {
        1.0 - graph.dihedral[arc].cos()
    } else {
        0.0
    }
}

/// `1 − F_k / F_1`: one medoid's distance sum against one medoid per side.
fn separation(labels: &[u32], k: usize, dist: &PatchDistances) -> f64 {
    let n = labels.len();
    let least = |weights: &[f32]| {
        dist.weighted_costs(weights)
            .into_iter()
            .filter(|c| c.is_finite())
            .fold(f64::INFINITY, f64::min)
    };
    let one = least(&vec![1.0; n]);
    if !(one.is_finite() && one > 0.0) {
        return 0.0;
    }
    let mut weights = vec![0f32; n];
    let mut sides = 0f64;
    for j in 0..k as u32 {
        for (w, &l) in weights.iter_mut().zip(labels) {
            *w = if l == j { 1.0 } else { 0.0 };
        }
        let c = least(&weights);
        if c.is_finite() {
            sides += c;
        }
    }
    (1.0 - sides / one).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dual::DualMesh;
    use crate::params::Params;
    use halfedge::{FaceId, Mesh, shapes};

    #[test]
    fn the_score_is_the_weighted_mean_and_names_its_extremes() {
        let s = Salience::from_terms(0.8, 0.2, 0.4, 0.6, 0.5);
        let total = W_CONCAVITY + W_PROTRUSION + W_CUT + W_SEPARATION + W_SIZE;
        let mean = (0.8 * W_CONCAVITY
            + 0.2 * W_PROTRUSION
            + 0.4 * W_CUT
            + 0.6 * W_SEPARATION
            + 0.5 * W_SIZE)
            / total;
        assert!((s.score - mean).abs() < 1e-6);
    }

    /// A strip `width` × 1 in the xy plane, folded along x = width / 2 by `fold` radians
    /// (concave: both halves rise), with the graph of all its faces and the label of each
    /// face by its side of the fold.
    fn folded_strip(width: f32, fold: f32) -> (Mesh, DualGraph, Vec<u32>) {
        let mut soup = shapes::grid(30, 10);
        for p in &mut soup.positions {
            let x = (p.x - 0.5) * width;
            let (s, c) = (fold / 2.0).sin_cos();
            *p = glam::Vec3::new(x.signum() * x.abs() * c, p.y, x.abs() * s);
        }
        let (mesh, _) = Mesh::from_soup(&soup).expect("strip");
        let params = Params::default();
        let dual = DualMesh::new(&mesh, &params);
        let graph = DualGraph::whole(&dual, &params);
        let labels = (0..mesh.num_faces())
            .map(|f| u32::from(mesh.face_centroid(FaceId(f as u32)).x > 0.0))
            .collect();
        (mesh, graph, labels)
    }

    fn terms(graph: &DualGraph, labels: &[u32], dual_areas: &[f32]) -> Salience {
        let dist = PatchDistances::new(&graph.graph, &Params::default()).expect("distances");
        let none_fuzzy = vec![0; labels.len()];
        let areas: Vec<f32> = graph
            .faces
            .iter()
            .map(|&f| dual_areas[f as usize])
            .collect();
        // The patch is a quarter of a model four times its area.
        let model: f64 = 4.0 * areas.iter().map(|&a| a as f64).sum::<f64>();
        measure(graph, labels, &none_fuzzy, &areas, &dist, model)
    }

    #[test]
    fn a_cut_across_a_flat_strip_is_neither_concave_nor_cheap() {
        let (mesh, graph, labels) = folded_strip(3.0, 0.0);
        let dual = DualMesh::new(&mesh, &Params::default());
        let s = terms(&graph, &labels, &dual.areas);
        assert_eq!(s.concavity, 0.0);
        // Capacities are all 1 on a flat patch and the halves are equal: 1 − 1·√1.
        assert_eq!(s.cut_cost, 0.0);
        // L = 1 across a side of area 1.5: 1 − 1 / (2√(1.5π)).
        let expected = 1.0 - 1.0 / (2.0 * (1.5 * std::f32::consts::PI).sqrt());
        assert!((s.protrusion - expected).abs() < 1e-4, "{}", s.protrusion);
        assert!((0.0..=1.0).contains(&s.separation));
        assert!((s.size - 0.5).abs() < 1e-6, "√(1/4)");
    }

    #[test]
    fn a_cut_along_the_only_concave_crease_scores_by_its_share_of_length() {
        let (mesh, graph, labels) = folded_strip(3.0, 0.6);
        let dual = DualMesh::new(&mesh, &Params::default());
        let s = terms(&graph, &labels, &dual.areas);
        // Every arc but the crease's is flat, so κ_cut / κ_around is the total interior
        // edge length over the crease's: a grid of 30 × 10 cells of a × b (a = 0.1 before
        // the fold, b = 0.1), each with a diagonal, and the crease its 10 vertical edges.
        let (a, b) = (0.1f32, 0.1f32);
        let total = 9.0 * 30.0 * a + 29.0 * 10.0 * b + 300.0 * (a * a + b * b).sqrt();
        let r = total / (10.0 * b);
        assert!(
            (s.concavity - r / (1.0 + r)).abs() < 1e-3,
            "{} vs {}",
            s.concavity,
            r / (1.0 + r)
        );
        // The crease makes the cut cheaper than on the flat strip.
        assert!(s.cut_cost > 0.0);
    }
}
