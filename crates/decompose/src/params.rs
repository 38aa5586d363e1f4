//! The parameters of a decomposition, in one struct that the library, the CLI and the GUI
//! all read, with documented units, ranges and defaults.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// How the geodesic length of a dual arc is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum GeodesicMode {
    /// The straight distance between the two centroids after unfolding one face about the
    /// shared edge into the plane of the other (Katz & Tal).
    #[default]
    Unfolded,
    /// Centroid → edge midpoint → centroid: cheaper, slightly longer.
    EdgeMidpoint,
}

/// How the fuzzy faces between two patches are assigned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum BoundaryMode {
    /// A minimum cut (Dinic's max-flow) through the fuzzy region, along concave creases.
    #[default]
    MinCut,
    /// The seed's rule: each fuzzy face goes to the patch of the nearest assigned face.
    Greedy,
}

/// Which distance computation the decomposition uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum DistancePath {
    /// The exact all-pairs matrix where the patch has at most `exact_max_faces` faces and the
    /// matrix fits the memory budget, the scalable path otherwise.
    #[default]
    Auto,
    /// The exact matrix by blocked Floyd–Warshall; an error when it does not fit.
    FloydWarshall,
    /// The exact matrix by Dijkstra from every face; an error when it does not fit.
    Dijkstra,
    /// Single-source shortest paths from representatives and samples only: `O(n)` memory.
    Scalable,
}

/// Every parameter of the decomposition. `Default` gives the values tuned on the
/// development benchmark (see `docs/psb-dev.md`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Params {
    /// η on convex arcs: how much a convex bend counts against a concave one (η = 1).
    /// Range (0, 1].
    pub eta_convex: f32,
    /// δ: the weight of the geodesic term against the angular term in an arc's length.
    /// Range [0, 1].
    pub delta: f32,
    /// How an arc's geodesic length is measured.
    pub geodesic: GeodesicMode,
    /// ε: a face is fuzzy when its two most probable patches differ by at most 2ε in
    /// probability. Range [0, 0.5).
    pub epsilon: f32,
    /// The number of patches of the first split; `None` picks it from the steepest drop of
    /// G(k). At least 2.
    pub k: Option<usize>,
    /// The most representatives considered when k is automatic. Range [2, 64].
    pub max_k: usize,
    /// The most k-means-like refinement rounds per split. 0 disables refinement.
    pub max_iterations: usize,
    /// How fuzzy faces are assigned.
    pub boundary: BoundaryMode,
    /// Islands of a patch with fewer faces than this merge into their largest neighbour.
    pub min_island: usize,
    /// A patch is not split again when its representatives are closer than this fraction
    /// of the whole mesh's diameter (both as geodesic length). Range [0, 1].
    pub stop_rep_ratio: f32,
    /// A patch is not split again when the spread of its dihedral angles (radians; the
    /// area-weighted standard deviation over its edges) is below this.
    pub stop_angle: f32,
    /// Automatic mode (no `k`, no `target_segments`): take k from the steepest drop of G over
    /// the whole mesh and split binarily until there are k segments. `false` splits every
    /// patch until the stopping rules hold instead.
    pub auto_target: bool,
    /// Automatic mode: a split whose cut has a mean min-cut capacity above this (1 = cuts
    /// across flat surface, near 0 = along sharp concave creases) is not made. Range (0, 1].
    pub max_cut_capacity: f32,
    /// A patch with fewer faces than this is not split again.
    pub min_faces: usize,
    /// The most levels of the hierarchy (1 = one split of the whole mesh).
    pub max_depth: usize,
    /// When set, the hierarchy is read off as a flat labelling with this many segments
    /// (splitting the most distinct patch first); `None` keeps every leaf.
    pub target_segments: Option<usize>,
    /// Which distance computation runs.
    pub distance_path: DistancePath,
    /// `Auto` uses the exact matrix for patches of at most this many faces.
    pub exact_max_faces: usize,
    /// Memory the exact matrix may take, in bytes; 0 means half the physical memory.
    pub memory_budget: u64,
    /// Sample faces per patch on the scalable path, used to estimate distance sums.
    pub samples: usize,
    /// A binary split also tries every pair of this many far-apart faces as its two
    /// representatives and keeps the pair whose minimum cut has the lowest normalised cost
    /// (cut · (A/A₁ + A/A₂)); 0 or 1 keeps the farthest pair alone. Range [0, 16].
    pub pair_candidates: usize,
    /// ε of the fuzzy band through which candidate pairs are cut (narrower is faster); the
    /// chosen pair is cut again with `epsilon`. Range [0, 0.5).
    pub candidate_epsilon: f32,
    /// The multi-resolution path ([`crate::multires`]): a mesh of more than
    /// [`crate::multires::PROXY_TRIGGER_RATIO`] times this many faces is simplified to a
    /// proxy of about this many faces, the proxy is decomposed, and its boundaries are
    /// carried back and refined at full resolution. `None` always runs the exact path.
    /// At least 100.
    pub proxy_faces: Option<usize>,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            eta_convex: 0.1,
            delta: 0.5,
            geodesic: GeodesicMode::Unfolded,
            epsilon: 0.1,
            k: None,
            max_k: 20,
            max_iterations: 10,
            boundary: BoundaryMode::MinCut,
            min_island: 30,
            stop_rep_ratio: 0.2,
            stop_angle: 0.3,
            auto_target: false,
            max_cut_capacity: 0.7,
            min_faces: 60,
            max_depth: 4,
            target_segments: None,
            distance_path: DistancePath::Auto,
            exact_max_faces: 1000,
            memory_budget: 0,
            samples: 16,
            pair_candidates: 10,
            candidate_epsilon: 0.06,
            proxy_faces: Some(25_000),
        }
    }
}

impl Params {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        fn bad(name: &'static str, value: impl ToString, reason: &'static str) -> Error {
            Error::InvalidParameter {
                name,
                value: value.to_string(),
                reason,
            }
        }
        let unit = |name, v: f32, reason| {
            if v.is_finite() && (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(bad(name, v, reason))
            }
        };
        unit("delta", self.delta, "must be a number in [0, 1]")?;
        unit(
            "stop_rep_ratio",
            self.stop_rep_ratio,
            "must be a number in [0, 1]",
        )?;
        if !(self.eta_convex.is_finite() && self.eta_convex > 0.0 && self.eta_convex <= 1.0) {
            return Err(bad(
                "eta_convex",
                self.eta_convex,
                "must be a number in (0, 1]",
            ));
        }
        if !(self.epsilon.is_finite() && (0.0..0.5).contains(&self.epsilon)) {
            return Err(bad("epsilon", self.epsilon, "must be a number in [0, 0.5)"));
        }
        if !(self.stop_angle.is_finite() && self.stop_angle >= 0.0) {
            return Err(bad(
                "stop_angle",
                self.stop_angle,
                "must be a number ≥ 0 (radians)",
            ));
        }
        if let Some(k) = self.k
            && k < 2
        {
            return Err(bad("k", k, "must be at least 2"));
        }
        if !(2..=64).contains(&self.max_k) {
            return Err(bad("max_k", self.max_k, "must be in [2, 64]"));
        }
        if let Some(k) = self.k
            && k > self.max_k.max(64)
        {
            return Err(bad("k", k, "must be at most 64"));
        }
        if self.max_depth == 0 {
            return Err(bad("max_depth", 0, "must be at least 1"));
        }
        if let Some(t) = self.target_segments
            && t == 0
        {
            return Err(bad("target_segments", t, "must be at least 1"));
        }
        if !(self.candidate_epsilon.is_finite() && (0.0..0.5).contains(&self.candidate_epsilon)) {
            return Err(bad(
                "candidate_epsilon",
                self.candidate_epsilon,
                "must be a number in [0, 0.5)",
            ));
        }
        if self.pair_candidates > 16 {
            return Err(bad(
                "pair_candidates",
                self.pair_candidates,
                "must be at most 16",
            ));
        }
        if !(self.max_cut_capacity.is_finite()
            && self.max_cut_capacity > 0.0
            && self.max_cut_capacity <= 1.0)
        {
            return Err(bad(
                "max_cut_capacity",
                self.max_cut_capacity,
                "must be a number in (0, 1]",
            ));
        }
        if let Some(n) = self.proxy_faces
            && n < 100
        {
            return Err(bad("proxy_faces", n, "must be at least 100 (or off)"));
        }
        if self.samples < 2 {
            return Err(bad("samples", self.samples, "must be at least 2"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        Params::default().validate().expect("defaults valid");
        let p = Params {
            delta: f32::NAN,
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("delta"));
        let p = Params {
            epsilon: -0.1,
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("epsilon"));
        let p = Params {
            k: Some(1),
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("`k`"));
    }
}
