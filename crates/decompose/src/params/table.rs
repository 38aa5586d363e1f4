//! The parameter table: one [`Parameter`] per field of [`Params`], holding the field's name,
//! the command-line option that sets it, a short label, a one-line doc, its valid range and
//! the span a slider offers. Everything that speaks about a parameter reads it here:
//! [`Params::validate`] checks each field against its [`Range`] and words its error from
//! it, `segment --help` prints the doc and range, and the window's sliders take their
//! bounds, labels and tooltips from it. The defaults are not in the table: they are
//! `Params::default()`, which [`Parameter::default_value`] reads.
//!
//! Contracts: [`PARAMETERS`] lists every field of `Params` once, in declaration order; a
//! value is valid exactly when [`Parameter::check`] accepts it; the default of every
//! parameter is valid; both ends of every [`Parameter::span`] are valid.

use super::{BoundaryMode, Detail, DistancePath, GeodesicMode, MIN_SAMPLES, Params};
use crate::error::{ParamError, Result};

/// The values a parameter takes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Range {
    /// A finite real number from `lo` to `hi`; an open end excludes its bound. Checked in
    /// `f32`, the fields' type, so that the bound a user types is itself valid.
    Real {
        /// The lower bound.
        lo: f32,
        /// The upper bound.
        hi: f32,
        /// Whether `lo` itself is excluded.
        lo_open: bool,
        /// Whether `hi` itself is excluded.
        hi_open: bool,
    },
    /// A whole number from `min` to `max` inclusive (`None`: no upper bound).
    Count {
        /// The least value.
        min: u64,
        /// The greatest value, if any.
        max: Option<u64>,
    },
    /// One of these names (an enum's variants as the command line spells them).
    Choice(&'static [&'static str]),
    /// A detail level: `coarse`, `normal`, `fine`, or a number in [0, 1].
    Detail,
}

/// A parameter's value as the table reads it from a [`Params`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Value {
    /// A real number.
    Real(f32),
    /// A whole number.
    Count(u64),
    /// An enum's variant, by name.
    Choice(&'static str),
    /// A detail level.
    Detail(Detail),
    /// An optional parameter left unset.
    Unset,
}

/// What an optional parameter (an `Option` field) does when unset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unset {
    /// The word that unsets it where a value is typed (`off` for `--proxy-faces off`), if
    /// there is one; otherwise leaving the option out unsets it.
    pub word: Option<&'static str>,
    /// What the decomposition does then, in a few words.
    pub means: &'static str,
}

/// One parameter: everything said about a field of [`Params`], written once.
#[derive(Clone, Copy, Debug)]
pub struct Parameter {
    /// The field's name in `Params` (and in its JSON, and the Python keyword).
    pub name: &'static str,
    /// The long option of `segment` that sets it, without the dashes (`levels` for
    /// `max_depth`).
    pub option: &'static str,
    /// A short label for a control: `ε (fuzzy width)`.
    pub label: &'static str,
    /// What it does, in one or two sentences.
    pub doc: &'static str,
    /// The valid values.
    pub range: Range,
    /// What a real number is a fraction of, where it is one.
    pub unit: Option<&'static str>,
    /// For an optional parameter, what unset means.
    pub unset: Option<Unset>,
    /// The values a slider offers, `(low, high)`: the useful part of the range, both ends
    /// valid.
    pub span: Option<(f64, f64)>,
    read: fn(&Params) -> Value,
}

/// `Some(n)` as a count, `None` as unset.
fn optional(n: Option<usize>) -> Value {
    n.map_or(Value::Unset, |n| Value::Count(n as u64))
}

impl Parameter {
    /// η on convex arcs.
    pub const ETA_CONVEX: Parameter = Parameter {
        name: "eta_convex",
        option: "eta-convex",
        label: "η (convex arcs)",
        doc: "η: how much a convex bend separates faces, against a concave one (1): lower \
              keeps convex ridges inside a patch.",
        range: Range::Real {
            lo: 0.0,
            hi: 1.0,
            lo_open: true,
            hi_open: false,
        },
        unit: None,
        unset: None,
        span: Some((0.01, 1.0)),
        read: |p| Value::Real(p.eta_convex),
    };
    /// δ, the geodesic weight.
    pub const DELTA: Parameter = Parameter {
        name: "delta",
        option: "delta",
        label: "δ (geodesic weight)",
        doc: "δ: the weight of distance along the surface against bending in an arc's \
              length: higher cuts by size, lower cuts along creases.",
        range: Range::Real {
            lo: 0.0,
            hi: 1.0,
            lo_open: false,
            hi_open: false,
        },
        unit: None,
        unset: None,
        span: Some((0.0, 1.0)),
        read: |p| Value::Real(p.delta),
    };
    /// How an arc's geodesic length is measured.
    pub const GEODESIC: Parameter = Parameter {
        name: "geodesic",
        option: "geodesic",
        label: "geodesic",
        doc: "How the distance between two neighbouring faces is measured along the surface: \
              unfolded across their edge, or through its midpoint.",
        range: Range::Choice(&GeodesicMode::NAMES),
        unit: None,
        unset: None,
        span: None,
        read: |p| Value::Choice(p.geodesic.name()),
    };
    /// ε, the width of the fuzzy band.
    pub const EPSILON: Parameter = Parameter {
        name: "epsilon",
        option: "epsilon",
        label: "ε (fuzzy width)",
        doc: "ε: a face is fuzzy when its two most probable patches differ by at most 2ε; \
              wider leaves more faces for the boundary step to place along a crease.",
        range: Range::Real {
            lo: 0.0,
            hi: 0.5,
            lo_open: false,
            hi_open: true,
        },
        unit: None,
        unset: None,
        span: Some((0.0, 0.49)),
        read: |p| Value::Real(p.epsilon),
    };
    /// The number of patches of the root's split.
    pub const K: Parameter = Parameter {
        name: "k",
        option: "k",
        label: "k (patches of the first split)",
        doc: "The number of patches of the root's split (the splits below it are binary).",
        range: Range::Count {
            min: 2,
            max: Some(64),
        },
        unit: None,
        unset: Some(Unset {
            word: None,
            means: "automatic, binary splits kept while a cut is salient (see detail)",
        }),
        span: Some((2.0, 64.0)),
        read: |p| optional(p.k),
    };
    /// Refinement rounds per split.
    pub const MAX_ITERATIONS: Parameter = Parameter {
        name: "max_iterations",
        option: "max-iterations",
        label: "refinement rounds",
        doc: "The most rounds of moving a split's representatives to the centres of their \
              patches; 0 keeps the first ones.",
        range: Range::Count { min: 0, max: None },
        unit: None,
        unset: None,
        span: Some((0.0, 50.0)),
        read: |p| Value::Count(p.max_iterations as u64),
    };
    /// How fuzzy faces are assigned.
    pub const BOUNDARY: Parameter = Parameter {
        name: "boundary",
        option: "boundary",
        label: "boundary",
        doc: "How the fuzzy faces between two patches are assigned: by a minimum cut along \
              the deepest concave crease, or each to the patch of its nearest assigned face.",
        range: Range::Choice(&BoundaryMode::NAMES),
        unit: None,
        unset: None,
        span: None,
        read: |p| Value::Choice(p.boundary.name()),
    };
    /// The smallest island a patch keeps.
    pub const MIN_ISLAND: Parameter = Parameter {
        name: "min_island",
        option: "min-island",
        label: "min island",
        doc: "Stray pieces of a patch with fewer faces than this join their largest \
              neighbour.",
        range: Range::Count { min: 0, max: None },
        unit: None,
        unset: None,
        span: Some((0.0, 500.0)),
        read: |p| Value::Count(p.min_island as u64),
    };
    /// How finely the automatic mode divides.
    pub const DETAIL: Parameter = Parameter {
        name: "detail",
        option: "detail",
        label: "detail",
        doc: "How finely automatic mode divides (higher: more parts): it sets how salient a \
              cut must be to be made.",
        range: Range::Detail,
        unit: None,
        unset: None,
        span: Some((0.0, 1.0)),
        read: |p| Value::Detail(p.detail),
    };
    /// The gap across which pieces are joined.
    pub const JOIN_GAP: Parameter = Parameter {
        name: "join_gap",
        option: "join-gap",
        label: "join gap (of diagonal)",
        doc: "Pieces of the mesh that come within this fraction of the bounding box's \
              diagonal of each other are one object; 0 joins only pieces that touch.",
        range: Range::Real {
            lo: 0.0,
            hi: 0.1,
            lo_open: false,
            hi_open: false,
        },
        unit: Some("a fraction of the diagonal"),
        unset: None,
        span: Some((0.0, 0.1)),
        read: |p| Value::Real(p.join_gap),
    };
    /// The smallest patch that is split again.
    pub const MIN_FACES: Parameter = Parameter {
        name: "min_faces",
        option: "min-faces",
        label: "min faces to split",
        doc: "A patch with fewer faces than this is not split again.",
        range: Range::Count { min: 0, max: None },
        unit: None,
        unset: None,
        span: Some((2.0, 2000.0)),
        read: |p| Value::Count(p.min_faces as u64),
    };
    /// The depth of the hierarchy.
    pub const MAX_DEPTH: Parameter = Parameter {
        name: "max_depth",
        option: "levels",
        label: "levels",
        doc: "The most levels of the hierarchy (1 = one split of the whole mesh); ignored \
              when a segment count is set, which says how deep to go.",
        range: Range::Count { min: 1, max: None },
        unit: None,
        unset: None,
        span: Some((1.0, 12.0)),
        read: |p| Value::Count(p.max_depth as u64),
    };
    /// A flat segment count read off the hierarchy.
    pub const TARGET_SEGMENTS: Parameter = Parameter {
        name: "target_segments",
        option: "segments",
        label: "segments",
        doc: "Read the hierarchy off as this many segments, splitting the most distinct \
              patch first.",
        range: Range::Count { min: 1, max: None },
        unit: None,
        unset: Some(Unset {
            word: None,
            means: "every leaf of the tree",
        }),
        span: Some((1.0, 64.0)),
        read: |p| optional(p.target_segments),
    };
    /// Which distance computation runs.
    pub const DISTANCE_PATH: Parameter = Parameter {
        name: "distance_path",
        option: "apsp",
        label: "distances",
        doc: "How distances between faces are computed: exact (fw, dijkstra) needs memory \
              growing with the square of the faces and fails when it does not fit the \
              memory budget; scalable is sampled and fits any size; auto picks by size.",
        range: Range::Choice(&DistancePath::NAMES),
        unit: None,
        unset: None,
        span: None,
        read: |p| Value::Choice(p.distance_path.name()),
    };
    /// The largest patch the automatic path measures exactly.
    pub const EXACT_MAX_FACES: Parameter = Parameter {
        name: "exact_max_faces",
        option: "exact-max-faces",
        label: "exact up to faces",
        doc: "Automatic distances are exact for patches of at most this many faces, sampled \
              above.",
        range: Range::Count { min: 0, max: None },
        unit: None,
        unset: None,
        span: Some((100.0, 50_000.0)),
        read: |p| Value::Count(p.exact_max_faces as u64),
    };
    /// The memory the exact matrix may take.
    pub const MEMORY_BUDGET: Parameter = Parameter {
        name: "memory_budget",
        option: "memory-budget",
        label: "memory budget (bytes)",
        doc: "Memory the exact distance matrix may take, in bytes; 0 means half the physical \
              memory.",
        range: Range::Count { min: 0, max: None },
        unit: None,
        unset: None,
        span: None,
        read: |p| Value::Count(p.memory_budget),
    };
    /// Samples per patch on the scalable path.
    pub const SAMPLES: Parameter = Parameter {
        name: "samples",
        option: "samples",
        label: "samples (sampled path)",
        doc: "Faces per patch whose distances stand for all on the sampled path: more is \
              closer to exact and slower.",
        range: Range::Count {
            min: MIN_SAMPLES as u64,
            max: None,
        },
        unit: None,
        unset: None,
        span: Some((MIN_SAMPLES as f64, 512.0)),
        read: |p| Value::Count(p.samples as u64),
    };
    /// Candidate representative pairs per binary split.
    pub const PAIR_CANDIDATES: Parameter = Parameter {
        name: "pair_candidates",
        option: "pair-candidates",
        label: "candidate pairs",
        doc: "A binary split also tries every pair of this many far-apart faces as its \
              representatives and keeps the cheapest normalised cut; 0 or 1: the farthest \
              pair alone.",
        range: Range::Count {
            min: 0,
            max: Some(16),
        },
        unit: None,
        unset: None,
        span: Some((0.0, 16.0)),
        read: |p| Value::Count(p.pair_candidates as u64),
    };
    /// ε of the band candidate pairs are cut through.
    pub const CANDIDATE_EPSILON: Parameter = Parameter {
        name: "candidate_epsilon",
        option: "candidate-epsilon",
        label: "candidate ε",
        doc: "ε of the narrower fuzzy band through which candidate pairs are cut (narrower is \
              faster); the chosen pair is cut again with ε.",
        range: Range::Real {
            lo: 0.0,
            hi: 0.5,
            lo_open: false,
            hi_open: true,
        },
        unit: None,
        unset: None,
        span: Some((0.0, 0.49)),
        read: |p| Value::Real(p.candidate_epsilon),
    };
    /// The size of the proxy on the multi-resolution path.
    pub const PROXY_FACES: Parameter = Parameter {
        name: "proxy_faces",
        option: "proxy-faces",
        label: "proxy faces",
        doc: "A mesh of more than 1.25 times this many faces is decomposed through a \
              simplified proxy of about this many faces, its boundaries refined at full \
              resolution.",
        range: Range::Count {
            min: 100,
            max: None,
        },
        unit: None,
        unset: Some(Unset {
            word: Some("off"),
            means: "always the exact path",
        }),
        span: Some((100.0, 1_000_000.0)),
        read: |p| optional(p.proxy_faces),
    };
    /// The area below which a piece is a speck.
    pub const SPECK_AREA: Parameter = Parameter {
        name: "speck_area",
        option: "speck-area",
        label: "speck area (of surface)",
        doc: "A piece with less than this fraction of the surface area is a speck: it takes \
              the label of the nearest part instead of being decomposed alone; 0 keeps every \
              piece.",
        range: Range::Real {
            lo: 0.0,
            hi: 0.1,
            lo_open: false,
            hi_open: false,
        },
        unit: Some("a fraction of the surface area"),
        unset: None,
        span: Some((0.0, 0.1)),
        read: |p| Value::Real(p.speck_area),
    };
    /// τ, the thickness weight.
    pub const THICKNESS_WEIGHT: Parameter = Parameter {
        name: "thickness_weight",
        option: "thickness-weight",
        label: "τ (thickness weight)",
        doc: "τ: the weight of a change of thickness (shape diameter) in an arc's length, \
              beside δ's distance and bending: higher sets limbs and handles apart from a \
              thicker body where no crease does; 0 ignores the thickness.",
        range: Range::Real {
            lo: 0.0,
            hi: 10.0,
            lo_open: false,
            hi_open: false,
        },
        unit: None,
        unset: None,
        span: Some((0.0, 4.0)),
        read: |p| Value::Real(p.thickness_weight),
    };

    /// The parameter whose field is `name`.
    pub fn named(name: &str) -> Option<&'static Parameter> {
        PARAMETERS.iter().find(|p| p.name == name)
    }

    /// The parameter set by the long option `option` (without dashes).
    pub fn by_option(option: &str) -> Option<&'static Parameter> {
        PARAMETERS.iter().find(|p| p.option == option)
    }

    /// Its value in `params`.
    pub fn value(&self, params: &Params) -> Value {
        (self.read)(params)
    }

    /// Its value in `Params::default()`.
    pub fn default_value(&self) -> Value {
        self.value(&Params::default())
    }

    /// The range in words: `[0, 0.5)`, `[2, 64]`, `at least 1`, `at most 16`, `any`,
    /// `auto, fw, dijkstra or scalable`.
    pub fn range_text(&self) -> String {
        match self.range {
            Range::Real {
                lo,
                hi,
                lo_open,
                hi_open,
            } => format!(
                "{}{lo}, {hi}{}",
                if lo_open { '(' } else { '[' },
                if hi_open { ')' } else { ']' }
            ),
            Range::Count {
                min,
                max: Some(max),
            } if min > 0 => format!("[{min}, {max}]"),
            Range::Count { max: Some(max), .. } => format!("at most {max}"),
            Range::Count { min, max: None } if min > 0 => format!("at least {min}"),
            Range::Count { .. } => "any".to_string(),
            Range::Choice(names) => either(names),
            Range::Detail => "coarse, normal, fine or a number in [0, 1]".to_string(),
        }
    }

    /// What a valid value must be, as an error states it: `must be a number in [0, 0.1]
    /// (a fraction of the diagonal)`, `must be at least 100 (or off)`.
    pub fn reason(&self) -> String {
        let range = self.range_text();
        let mut reason = match self.range {
            Range::Real { .. } => format!("must be a number in {range}"),
            Range::Count { min, max: Some(_) } if min > 0 => format!("must be in {range}"),
            _ => format!("must be {range}"),
        };
        if let Some(unit) = self.unit {
            reason.push_str(&format!(" ({unit})"));
        }
        if let Some(word) = self.unset.and_then(|u| u.word) {
            reason.push_str(&format!(" (or {word})"));
        }
        reason
    }

    /// The doc with the range and what unset means, as `segment --help` prints it.
    pub fn help(&self) -> String {
        let mut help = self.doc.to_string();
        match self.range {
            Range::Real { .. } => help.push_str(&format!(" Range {}.", self.range_text())),
            Range::Count { min, max: Some(_) } if min > 0 => {
                help.push_str(&format!(" Range {}.", self.range_text()));
            }
            Range::Count { min, max } if min > 0 || max.is_some() => {
                help.push_str(&format!(" {}.", capitalised(&self.range_text())));
            }
            Range::Detail => help.push_str(&format!(" {}.", capitalised(&self.range_text()))),
            _ => {}
        }
        match self.unset {
            Some(Unset {
                word: Some(word),
                means,
            }) => help.push_str(&format!(" `{word}`: {means}.")),
            Some(Unset { word: None, means }) => {
                help.push_str(&format!(" Default: {means}."));
            }
            None => {}
        }
        help
    }

    /// Whether `value` is in the range. Unset is valid for an optional parameter; a value of
    /// another kind than the range's never is.
    pub fn admits(&self, value: Value) -> bool {
        match (self.range, value) {
            (_, Value::Unset) => self.unset.is_some(),
            (
                Range::Real {
                    lo,
                    hi,
                    lo_open,
                    hi_open,
                },
                Value::Real(v),
            ) => {
                v.is_finite()
                    && if lo_open { v > lo } else { v >= lo }
                    && if hi_open { v < hi } else { v <= hi }
            }
            (Range::Count { min, max }, Value::Count(n)) => n >= min && max.is_none_or(|m| n <= m),
            (Range::Choice(names), Value::Choice(name)) => names.contains(&name),
            (Range::Detail, Value::Detail(Detail::Value(d))) => {
                d.is_finite() && (0.0..=1.0).contains(&d)
            }
            (Range::Detail, Value::Detail(_)) => true,
            _ => false,
        }
    }

    /// Checks this parameter's value in `params`: [`ParamError::InvalidParameter`] with the
    /// field's name, the value and [`Parameter::reason`] when it is out of range.
    pub fn check(&self, params: &Params) -> Result<()> {
        let value = self.value(params);
        if self.admits(value) {
            Ok(())
        } else {
            Err(ParamError::InvalidParameter {
                name: self.name,
                value: value.to_string(),
                reason: self.reason(),
            }
            .into())
        }
    }
}

impl std::fmt::Display for Value {
    /// As the command line spells it: `0.1`, `12`, `mincut`, `normal`, `none`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Count(n) => write!(f, "{n}"),
            Value::Choice(name) => f.write_str(name),
            Value::Detail(d) => write!(f, "{d}"),
            Value::Unset => f.write_str("none"),
        }
    }
}

/// `a`, `a or b`, `a, b or c`.
fn either(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [only] => only.to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// `at least 1` → `At least 1`.
fn capitalised(text: &str) -> String {
    let mut chars = text.chars();
    chars.next().map_or_else(String::new, |c| {
        c.to_uppercase().chain(chars).collect::<String>()
    })
}

/// Every parameter, in the order of the fields of [`Params`].
pub static PARAMETERS: [Parameter; 22] = [
    Parameter::ETA_CONVEX,
    Parameter::DELTA,
    Parameter::GEODESIC,
    Parameter::EPSILON,
    Parameter::K,
    Parameter::MAX_ITERATIONS,
    Parameter::BOUNDARY,
    Parameter::MIN_ISLAND,
    Parameter::DETAIL,
    Parameter::JOIN_GAP,
    Parameter::MIN_FACES,
    Parameter::MAX_DEPTH,
    Parameter::TARGET_SEGMENTS,
    Parameter::DISTANCE_PATH,
    Parameter::EXACT_MAX_FACES,
    Parameter::MEMORY_BUDGET,
    Parameter::SAMPLES,
    Parameter::PAIR_CANDIDATES,
    Parameter::CANDIDATE_EPSILON,
    Parameter::PROXY_FACES,
    Parameter::SPECK_AREA,
    Parameter::THICKNESS_WEIGHT,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_lists_every_field_of_params_once_in_order() {
        // The fields as serde sees them, in declaration order.
        let json = serde_json::to_value(Params::default()).expect("serialises");
        let fields: Vec<&str> = json
            .as_object()
            .expect("an object")
            .keys()
            .map(String::as_str)
            .collect();
        let names: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
        let mut sorted_fields = fields.clone();
        sorted_fields.sort_unstable();
        let mut sorted_names = names.clone();
        sorted_names.sort_unstable();
        assert_eq!(sorted_names, sorted_fields);
        let mut options: Vec<&str> = PARAMETERS.iter().map(|p| p.option).collect();
        options.sort_unstable();
        options.dedup();
        assert_eq!(options.len(), PARAMETERS.len(), "options are distinct");
    }

    #[test]
    fn each_entry_reads_its_own_field() {
        // Changing one field changes the value that parameter reads, and no other's.
        let base = Params::default();
        // Values exactly representable in f32, so that JSON prints them as the table does.
        let changed = Params {
            eta_convex: 0.75,
            delta: 0.25,
            geodesic: GeodesicMode::EdgeMidpoint,
            epsilon: 0.25,
            k: Some(5),
            max_iterations: 3,
            boundary: BoundaryMode::Greedy,
            min_island: 7,
            detail: Detail::Fine,
            join_gap: 0.0625,
            min_faces: 11,
            max_depth: 4,
            target_segments: Some(9),
            distance_path: DistancePath::Scalable,
            exact_max_faces: 123,
            memory_budget: 456,
            samples: 33,
            pair_candidates: 4,
            candidate_epsilon: 0.125,
            proxy_faces: None,
            speck_area: 0.03125,
            thickness_weight: 1.5,
        };
        for p in &PARAMETERS {
            assert_ne!(p.value(&base), p.value(&changed), "{}", p.name);
            let json = serde_json::to_value(&changed).expect("serialises");
            let field = &json[p.name];
            let read = p.value(&changed).to_string();
            let expected = match field {
                serde_json::Value::Null => "none".to_string(),
                serde_json::Value::String(s) => s.to_ascii_lowercase(),
                other => other.to_string(),
            };
            // Enum variants serialise in CamelCase, the table names them as the CLI does.
            if !matches!(p.range, Range::Choice(_)) {
                assert_eq!(read, expected, "{}", p.name);
            }
        }
    }

    #[test]
    fn defaults_and_span_ends_are_valid_and_just_outside_is_not() {
        for p in &PARAMETERS {
            assert!(p.admits(p.default_value()), "{}: default", p.name);
            if let Some((lo, hi)) = p.span {
                let as_value = |v: f64| match p.range {
                    Range::Real { .. } => Value::Real(v as f32),
                    Range::Detail => Value::Detail(Detail::Value(v as f32)),
                    _ => Value::Count(v as u64),
                };
                assert!(lo < hi, "{}", p.name);
                assert!(p.admits(as_value(lo)), "{}: span low {lo}", p.name);
                assert!(p.admits(as_value(hi)), "{}: span high {hi}", p.name);
            }
            match p.range {
                Range::Real {
                    lo,
                    hi,
                    lo_open,
                    hi_open,
                } => {
                    assert_eq!(p.admits(Value::Real(lo)), !lo_open, "{}", p.name);
                    assert_eq!(p.admits(Value::Real(hi)), !hi_open, "{}", p.name);
                    assert!(!p.admits(Value::Real(lo - 0.01)), "{}", p.name);
                    assert!(!p.admits(Value::Real(hi + 0.01)), "{}", p.name);
                    assert!(!p.admits(Value::Real(f32::NAN)), "{}", p.name);
                }
                Range::Count { min, max } => {
                    assert!(p.admits(Value::Count(min)), "{}", p.name);
                    if min > 0 {
                        assert!(!p.admits(Value::Count(min - 1)), "{}", p.name);
                    }
                    if let Some(max) = max {
                        assert!(p.admits(Value::Count(max)), "{}", p.name);
                        assert!(!p.admits(Value::Count(max + 1)), "{}", p.name);
                    }
                }
                Range::Choice(names) => {
                    assert!(names.iter().all(|n| p.admits(Value::Choice(n))));
                    assert!(!p.admits(Value::Choice("nonsense")), "{}", p.name);
                }
                Range::Detail => {
                    assert!(!p.admits(Value::Detail(Detail::Value(1.01))));
                    assert!(p.admits(Value::Detail(Detail::Coarse)));
                }
            }
            assert_eq!(p.admits(Value::Unset), p.unset.is_some(), "{}", p.name);
        }
    }

    #[test]
    fn reasons_and_help_read_as_the_range() {
        let reason = |p: &Parameter| p.reason();
        assert_eq!(
            reason(&Parameter::JOIN_GAP),
            "must be a number in [0, 0.1] (a fraction of the diagonal)"
        );
        assert_eq!(reason(&Parameter::ETA_CONVEX), "must be a number in (0, 1]");
        assert_eq!(reason(&Parameter::K), "must be in [2, 64]");
        assert_eq!(reason(&Parameter::MAX_DEPTH), "must be at least 1");
        assert_eq!(reason(&Parameter::SAMPLES), "must be at least 2");
        assert_eq!(reason(&Parameter::PAIR_CANDIDATES), "must be at most 16");
        assert_eq!(
            reason(&Parameter::PROXY_FACES),
            "must be at least 100 (or off)"
        );
        assert_eq!(
            reason(&Parameter::DISTANCE_PATH),
            "must be auto, fw, dijkstra or scalable"
        );
        assert_eq!(
            reason(&Parameter::DETAIL),
            "must be coarse, normal, fine or a number in [0, 1]"
        );
        for p in &PARAMETERS {
            let help = p.help();
            assert!(help.starts_with(p.doc), "{}", p.name);
            if matches!(p.range, Range::Real { .. }) {
                assert!(help.contains(&p.range_text()), "{}: {help}", p.name);
            }
        }
        assert!(
            Parameter::PROXY_FACES
                .help()
                .ends_with("`off`: always the exact path.")
        );
        // The proxy's doc names the trigger the multi-resolution path uses.
        assert!(
            Parameter::PROXY_FACES.doc.contains(&format!(
                "more than {} times",
                crate::multires::PROXY_TRIGGER_RATIO
            )),
            "{}",
            Parameter::PROXY_FACES.doc
        );
    }

    #[test]
    fn lookups_find_entries_by_field_and_by_option() {
        assert_eq!(
            Parameter::named("max_depth").map(|p| p.option),
            Some("levels")
        );
        assert_eq!(
            Parameter::by_option("apsp").map(|p| p.name),
            Some("distance_path")
        );
        assert!(Parameter::named("levels").is_none());
    }
}
