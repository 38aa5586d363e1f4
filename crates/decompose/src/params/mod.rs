//! The parameters of a decomposition, in one struct that the library, the CLI and the GUI
//! all read. Defaults are `Params::default()`; every field's name, option, label, doc and
//! range are written once, in the parameter table ([`table`], [`PARAMETERS`]), which
//! [`Params::validate`], `segment --help` and the window's sliders read.

mod table;

use crate::error::{Error, ParamError, Result};
use serde::{Deserialize, Serialize};
pub use table::{PARAMETERS, Parameter, Range, Unset, Value};

/// An enum whose variants have command-line names, `NAMES[variant as usize]`.
macro_rules! named_variants {
    ($ty:ty) => {
        impl $ty {
            /// Its name on the command line (and in the parameter table's range).
            pub fn name(self) -> &'static str {
                Self::NAMES[self as usize]
            }
        }

        impl std::str::FromStr for $ty {
            type Err = Error;

            /// Its name, as [`Self::name`] gives it.
            fn from_str(s: &str) -> Result<Self> {
                Self::ALL
                    .into_iter()
                    .find(|v| v.name() == s.trim())
                    .ok_or_else(|| {
                        ParamError::InvalidParameter {
                            name: Self::PARAMETER.name,
                            value: s.to_string(),
                            reason: Self::PARAMETER.reason(),
                        }
                        .into()
                    })
            }
        }
    };
}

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

impl GeodesicMode {
    /// Every mode, in declaration order.
    pub const ALL: [GeodesicMode; 2] = [GeodesicMode::Unfolded, GeodesicMode::EdgeMidpoint];
    /// Their names, as `segment --geodesic` takes them, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 2] = ["unfolded", "midpoint"];
    /// The parameter that holds it.
    const PARAMETER: Parameter = Parameter::GEODESIC;

    /// The mode in words, as the window's menu shows it.
    pub fn words(self) -> &'static str {
        match self {
            GeodesicMode::Unfolded => "unfolded across the edge",
            GeodesicMode::EdgeMidpoint => "through the edge midpoint",
        }
    }
}

named_variants!(GeodesicMode);

/// How the fuzzy faces between two patches are assigned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum BoundaryMode {
    /// A minimum cut through the fuzzy region, along concave creases (`maxflow`).
    #[default]
    MinCut,
    /// The seed's rule: each fuzzy face goes to the patch of the nearest assigned face.
    Greedy,
}

impl BoundaryMode {
    /// Every mode, in declaration order.
    pub const ALL: [BoundaryMode; 2] = [BoundaryMode::MinCut, BoundaryMode::Greedy];
    /// Their names, as `segment --boundary` takes them, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 2] = ["mincut", "greedy"];
    /// The parameter that holds it.
    const PARAMETER: Parameter = Parameter::BOUNDARY;

    /// The mode in words, as the window's menu shows it.
    pub fn words(self) -> &'static str {
        match self {
            BoundaryMode::MinCut => "minimum cut",
            BoundaryMode::Greedy => "nearest patch",
        }
    }
}

named_variants!(BoundaryMode);

/// Which distance computation the decomposition uses ([`Params::distance_path`]), and
/// which one ran for a patch ([`crate::Split::path`], never `Auto`).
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

impl DistancePath {
    /// Every path, `Auto` first, in declaration order.
    pub const ALL: [DistancePath; 4] = [
        DistancePath::Auto,
        DistancePath::FloydWarshall,
        DistancePath::Dijkstra,
        DistancePath::Scalable,
    ];
    /// Their short names, as `segment --apsp` takes them, in the order of [`Self::ALL`].
    pub const NAMES: [&'static str; 4] = ["auto", "fw", "dijkstra", "scalable"];
    /// The parameter that holds it.
    const PARAMETER: Parameter = Parameter::DISTANCE_PATH;

    /// The path in words, as the CLI's summary, the window's panel and its status bar show
    /// it.
    pub fn words(self) -> &'static str {
        match self {
            DistancePath::Auto => "automatic",
            DistancePath::FloydWarshall => "exact, all pairs (Floyd–Warshall)",
            DistancePath::Dijkstra => "exact, from every face (Dijkstra)",
            DistancePath::Scalable => "sampled (scalable)",
        }
    }
}

named_variants!(DistancePath);

impl std::fmt::Display for DistancePath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.words())
    }
}

/// How finely the automatic decomposition divides a model: a level, or a number in [0, 1]
/// (0 coarsest, 1 finest; `normal` is 0.5). It maps onto the salience threshold a split must
/// clear, `threshold = NORMAL_THRESHOLD + (0.5 − detail) · DETAIL_SPAN`. Serialised as
/// `"coarse"`, `"normal"`, `"fine"` or the number.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Detail {
    /// Only the most salient parts (detail 0.25).
    Coarse,
    /// The parts a person would name (detail 0.5).
    #[default]
    Normal,
    /// Smaller parts too (detail 0.75).
    Fine,
    /// A detail in [0, 1].
    Value(f32),
}

/// The salience threshold of detail 0.5, chosen on the development benchmark's two folds
/// (`docs/psb-dev.md`).
pub const NORMAL_THRESHOLD: f32 = 0.625;
/// How far the threshold moves from detail 0 to detail 1.
pub const DETAIL_SPAN: f32 = 0.3;

/// The fewest samples ([`Params::samples`]) the scalable path takes: two, so that a patch's
/// farthest pair can be found from them. `Params::validate` refuses fewer, and the window's
/// slider starts here.
pub const MIN_SAMPLES: usize = 2;

impl Detail {
    /// The detail as a number in [0, 1].
    pub fn value(self) -> f32 {
        match self {
            Detail::Coarse => 0.25,
            Detail::Normal => 0.5,
            Detail::Fine => 0.75,
            Detail::Value(d) => d,
        }
    }

    /// The salience threshold a split must clear at this detail.
    pub fn threshold(self) -> f32 {
        NORMAL_THRESHOLD + (0.5 - self.value()) * DETAIL_SPAN
    }
}

impl std::fmt::Display for Detail {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Detail::Coarse => f.write_str("coarse"),
            Detail::Normal => f.write_str("normal"),
            Detail::Fine => f.write_str("fine"),
            Detail::Value(d) => write!(f, "{d}"),
        }
    }
}

impl std::str::FromStr for Detail {
    type Err = Error;

    /// `coarse`, `normal`, `fine` (any case), or a number in [0, 1].
    fn from_str(s: &str) -> Result<Self> {
        let bad = || -> Error {
            ParamError::InvalidParameter {
                name: Parameter::DETAIL.name,
                value: s.to_string(),
                reason: Parameter::DETAIL.reason(),
            }
            .into()
        };
        match s.trim().to_ascii_lowercase().as_str() {
            "coarse" => Ok(Detail::Coarse),
            "normal" => Ok(Detail::Normal),
            "fine" => Ok(Detail::Fine),
            other => match other.parse::<f32>() {
                Ok(d) if d.is_finite() && (0.0..=1.0).contains(&d) => Ok(Detail::Value(d)),
                _ => Err(bad()),
            },
        }
    }
}

impl Serialize for Detail {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Detail::Value(d) => s.serialize_f32(*d),
            level => s.serialize_str(&level.to_string()),
        }
    }
}

impl<'de> Deserialize<'de> for Detail {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Number(f32),
            Name(String),
        }
        match Repr::deserialize(d)? {
            Repr::Number(v) => Ok(Detail::Value(v)),
            Repr::Name(name) => name.parse().map_err(serde::de::Error::custom),
        }
    }
}

/// Every parameter of the decomposition. `Default` gives the values tuned on the
/// development benchmark (see `docs/psb-dev.md`); each field's valid range, option and
/// one-line doc are its entry in [`PARAMETERS`] (`Parameter::EPSILON` for `epsilon`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Params {
    /// η on convex arcs: how much a convex bend counts against a concave one (η = 1).
    pub eta_convex: f32,
    /// δ: the weight of the geodesic term against the angular term in an arc's length.
    pub delta: f32,
    /// How an arc's geodesic length is measured.
    pub geodesic: GeodesicMode,
    /// ε: a face is fuzzy when its two most probable patches differ by at most 2ε in
    /// probability.
    pub epsilon: f32,
    /// The number of patches of the root's split (its other splits, and every split when
    /// `None`, are binary).
    pub k: Option<usize>,
    /// The most k-means-like refinement rounds per split. 0 disables refinement.
    pub max_iterations: usize,
    /// How fuzzy faces are assigned.
    pub boundary: BoundaryMode,
    /// Islands of a patch with fewer faces than this merge into their largest neighbour.
    pub min_island: usize,
    /// How finely the automatic mode (no `k`, no `target_segments`) divides: it sets the
    /// salience threshold a split must clear ([`Detail::threshold`], `salience`).
    pub detail: Detail,
    /// Pieces of the mesh that come within this fraction of the bounding box's diagonal of
    /// each other are joined into one object by arcs of the dual graph (`dual`);
    /// 0 joins only pieces that touch exactly.
    pub join_gap: f32,
    /// A patch with fewer faces than this is not split again.
    pub min_faces: usize,
    /// The most levels of the hierarchy (1 = one split of the whole mesh). Automatic mode
    /// only: ignored when `target_segments` is set (the count says how deep to go).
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
    /// (cut · (A/A₁ + A/A₂)); 0 or 1 keeps the farthest pair alone.
    pub pair_candidates: usize,
    /// ε of the fuzzy band through which candidate pairs are cut (narrower is faster); the
    /// chosen pair is cut again with `epsilon`.
    pub candidate_epsilon: f32,
    /// The multi-resolution path (`multires`): a mesh of more than
    /// [`crate::multires::PROXY_TRIGGER_RATIO`] times this many faces is simplified to a
    /// proxy of about this many faces, the proxy is decomposed, and its boundaries are
    /// carried back and refined at full resolution. `None` always runs the exact path.
    pub proxy_faces: Option<usize>,
    /// A piece of the mesh (edge-connected) with less than this fraction of the total area
    /// is a speck: it is not decomposed on its own but takes the label of the nearest part
    /// ([`crate::specks`]); 0 keeps every piece. Default 0.001: debris and stray faces,
    /// while any piece a person would call a part (a table's leg is about 6 % of its area)
    /// stays.
    pub speck_area: f32,
    /// τ: the weight of the change of thickness (shape diameter) across an arc in its
    /// length, beside δ's geodesic and angular terms ([`crate::dual`]): above 0, a limb
    /// that leaves a thicker body is farther from it than the body's own faces are. 0 does
    /// not measure the thickness.
    pub thickness_weight: f32,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            eta_convex: 0.1,
            delta: 0.5,
            geodesic: GeodesicMode::Unfolded,
            epsilon: 0.1,
            k: None,
            max_iterations: 10,
            boundary: BoundaryMode::MinCut,
            min_island: 30,
            detail: Detail::Normal,
            join_gap: 0.01,
            min_faces: 60,
            max_depth: 12,
            target_segments: None,
            distance_path: DistancePath::Auto,
            exact_max_faces: 1000,
            memory_budget: 0,
            samples: 16,
            pair_candidates: 10,
            candidate_epsilon: 0.06,
            proxy_faces: Some(25_000),
            speck_area: 0.001,
            thickness_weight: 0.0,
        }
    }
}

impl Params {
    /// Checks every parameter against its range in the parameter table ([`PARAMETERS`]);
    /// the first out of range, in the order of the fields, is the error.
    pub fn validate(&self) -> Result<()> {
        PARAMETERS.iter().try_for_each(|p| p.check(self))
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
        let p = Params {
            detail: Detail::Value(1.5),
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("detail"));
        let p = Params {
            join_gap: 0.2,
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("join_gap"));
    }

    #[test]
    fn the_fewest_samples_the_window_offers_are_valid() {
        let at = |samples| Params {
            samples,
            ..Default::default()
        };
        at(MIN_SAMPLES)
            .validate()
            .expect("the slider's low end is valid");
        let err = at(MIN_SAMPLES - 1).validate().unwrap_err().to_string();
        assert!(
            err.contains("samples") && err.contains("at least 2"),
            "{err}"
        );
    }

    #[test]
    fn detail_levels_map_onto_thresholds_in_order() {
        let t = |d: Detail| d.threshold();
        assert_eq!(t(Detail::Normal), NORMAL_THRESHOLD);
        assert_eq!(t(Detail::Value(0.5)), NORMAL_THRESHOLD);
        // Finer detail, lower threshold: more splits clear it.
        assert!(t(Detail::Coarse) > t(Detail::Normal) && t(Detail::Normal) > t(Detail::Fine));
        assert!((t(Detail::Value(0.0)) - t(Detail::Value(1.0)) - DETAIL_SPAN).abs() < 1e-6);
    }

    #[test]
    fn detail_reads_names_and_numbers_and_round_trips_through_json() {
        assert_eq!("Coarse".parse::<Detail>().expect("name"), Detail::Coarse);
        assert_eq!(" fine ".parse::<Detail>().expect("name"), Detail::Fine);
        assert_eq!("0.3".parse::<Detail>().expect("number"), Detail::Value(0.3));
        for bad in ["", "medium", "1.5", "-0.1", "NaN"] {
            let err = bad.parse::<Detail>().expect_err(bad).to_string();
            assert!(err.contains("detail"), "{bad}: {err}");
        }
        for d in [
            Detail::Coarse,
            Detail::Normal,
            Detail::Fine,
            Detail::Value(0.3),
        ] {
            let json = serde_json::to_string(&d).expect("serialises");
            assert_eq!(
                serde_json::from_str::<Detail>(&json).expect("reads"),
                d,
                "{json}"
            );
        }
        assert_eq!(
            serde_json::to_string(&Detail::Fine).expect("json"),
            "\"fine\""
        );
        assert_eq!(
            serde_json::to_string(&Detail::Value(0.25)).expect("json"),
            "0.25"
        );
        // A Params without the field (an older file) takes the default.
        let p: Params = serde_json::from_str("{}").expect("defaults");
        assert_eq!(p.detail, Detail::Normal);
    }
}
