//! Whether a patch is split or left whole: the one home of the hierarchy's stopping rules
//! (`docs/algorithm.md` §6) and of their words.
//!
//! - [`before_split`]: a patch too small, or (automatic mode) at `max_depth`, is left whole
//!   before any cut is tried.
//! - [`decide`]: once its best split is known, a split into pieces is always kept; a fuzzy
//!   split is kept when the caller asked for it (a target segment count, or the root's fixed
//!   `k`) or when its salience clears the threshold `detail` sets, and the patch is left
//!   whole otherwise. The hierarchy's loop and its planner of parallel splits both call it,
//!   so they cannot disagree.
//! - [`Decision::describe`] and [`LeafDecision::clause`] put a decision into words, for the
//!   window, the CLI's summary and its JSON.

use crate::params::Params;
use crate::salience::Salience;
use serde::Serialize;

/// How a node was split. Exhaustive, as the parameter enums are: a front-end that shows
/// the kind matches every variant, and a new one must not pass it by unseen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum SplitKind {
    /// Into its connected components (no cut).
    Components,
    /// By fuzzy clustering and cuts.
    Fuzzy,
}

/// Why a node was split, with the figures that decided.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "decision", rename_all = "snake_case")]
#[non_exhaustive]
pub enum SplitDecision {
    /// Split into pieces that no dual arc joins (too far apart to be one object).
    Pieces {
        /// How many.
        pieces: usize,
    },
    /// Split, because its best cut is salient (automatic mode).
    Salient {
        /// The cut's salience.
        salience: Salience,
        /// The threshold it cleared.
        threshold: f32,
    },
    /// Split, because a target segment count or a fixed k asked for it.
    Requested {
        /// The cut's salience, for the record.
        salience: Salience,
        /// The threshold automatic mode would have used.
        threshold: f32,
    },
}

/// Why a node was left whole, with the figures that decided. The variants are listed in
/// the order the CLI lists the reasons leaves stopped for ([`LeafDecision::rank`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "decision", rename_all = "snake_case")]
#[non_exhaustive]
pub enum LeafDecision {
    /// Too few faces to split.
    TooSmall {
        /// Its faces.
        faces: usize,
        /// The least a patch needs (`min_faces`, at least 2).
        min_faces: usize,
    },
    /// At the last level allowed.
    MaxDepth {
        /// `max_depth`.
        max_depth: usize,
    },
    /// The split gave a single patch.
    Unsplittable,
    /// Its best cut is not salient.
    NotSalient {
        /// The best cut's salience.
        salience: Salience,
        /// The threshold it missed.
        threshold: f32,
    },
    /// The target segment count was reached first.
    TargetReached {
        /// The target.
        segments: usize,
    },
}

/// Why a node of the decomposition was split or left whole: a [`SplitDecision`] or a
/// [`LeafDecision`]. Serialised as the one it holds (`{"decision": "salient", …}`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Decision {
    /// It was split.
    Split(SplitDecision),
    /// It was left whole.
    Leaf(LeafDecision),
}

/// How [`LeafDecision::clause`] names the rule that stopped a patch.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub enum Naming<'a> {
    /// By the option of the `segment` CLI that sets it, with its value in `params`
    /// (`has fewer than --min-faces 60 faces`): the same for every leaf stopped by one rule.
    Options(&'a Params),
}

/// A patch of `faces` faces at `depth` that is left whole before any cut is tried, and why.
/// With a target segment count only the size rule applies: the target says how deep to go.
pub fn before_split(p: &Params, faces: usize, depth: usize) -> Option<LeafDecision> {
    let min_faces = p.min_faces.max(2);
    if faces < min_faces {
        Some(LeafDecision::TooSmall { faces, min_faces })
    } else if p.target_segments.is_none() && depth >= p.max_depth {
        Some(LeafDecision::MaxDepth {
            max_depth: p.max_depth,
        })
    } else {
        None
    }
}

/// Whether the caller asked for the split of a patch at `depth` whatever its salience: a
/// target segment count asks for every split it makes, a fixed `k` for the root's.
pub fn requested(p: &Params, depth: usize) -> bool {
    p.target_segments.is_some() || (depth == 0 && p.k.is_some())
}

/// The decision on a patch's best split, of `kind` with `salience`, at `depth`: pieces are
/// always kept, a fuzzy split when [`requested`] or when its salience clears `threshold`.
pub fn decide(
    p: &Params,
    kind: SplitKind,
    pieces: usize,
    salience: Salience,
    depth: usize,
    threshold: f32,
) -> Decision {
    match kind {
        SplitKind::Components => Decision::Split(SplitDecision::Pieces { pieces }),
        SplitKind::Fuzzy if requested(p, depth) => Decision::Split(SplitDecision::Requested {
            salience,
            threshold,
        }),
        SplitKind::Fuzzy if salience.score >= threshold => {
            Decision::Split(SplitDecision::Salient {
                salience,
                threshold,
            })
        }
        SplitKind::Fuzzy => Decision::Leaf(LeafDecision::NotSalient {
            salience,
            threshold,
        }),
    }
}

impl SplitDecision {
    /// How the split was made.
    pub fn kind(&self) -> SplitKind {
        match self {
            SplitDecision::Pieces { .. } => SplitKind::Components,
            SplitDecision::Salient { .. } | SplitDecision::Requested { .. } => SplitKind::Fuzzy,
        }
    }
}

impl LeafDecision {
    /// The variant's place in the declaration order, for listing leaves by why they stopped.
    pub fn rank(&self) -> u8 {
        match self {
            LeafDecision::TooSmall { .. } => 0,
            LeafDecision::MaxDepth { .. } => 1,
            LeafDecision::Unsplittable => 2,
            LeafDecision::NotSalient { .. } => 3,
            LeafDecision::TargetReached { .. } => 4,
        }
    }

    /// What stopped the patch, as a clause whose subject is the patch ("it …", "each …"),
    /// naming the rule as `naming` says; e.g. `has fewer than --min-faces 60 faces`.
    pub fn clause(&self, naming: Naming<'_>) -> String {
        let Naming::Options(params) = naming;
        match *self {
            // The library never splits a single face, whatever min_faces says.
            LeafDecision::TooSmall { .. } if params.min_faces < 2 => "is a single face".to_string(),
            LeafDecision::TooSmall { .. } => {
                format!("has fewer than --min-faces {} faces", params.min_faces)
            }
            LeafDecision::MaxDepth { max_depth } => {
                format!("is at the last level, --levels {max_depth}")
            }
            LeafDecision::Unsplittable => "came out as a single patch when split".to_string(),
            LeafDecision::NotSalient { threshold, .. } => format!(
                "has no salient cut (salience below {threshold:.2}, --detail {})",
                params.detail
            ),
            LeafDecision::TargetReached { .. } => {
                "was left whole once the segment count was reached".to_string()
            }
        }
    }
}

impl Decision {
    /// Whether the node was split.
    pub fn is_split(&self) -> bool {
        matches!(self, Decision::Split(_))
    }

    /// The salience of the node's best cut, where one was measured.
    pub fn salience(&self) -> Option<Salience> {
        match *self {
            Decision::Split(
                SplitDecision::Salient { salience, .. } | SplitDecision::Requested { salience, .. },
            )
            | Decision::Leaf(LeafDecision::NotSalient { salience, .. }) => Some(salience),
            _ => None,
        }
    }

    /// The decision in words, with its figures, e.g. `kept: concave cut, salience 0.712 ≥
    /// 0.625` or `left whole: the best cut crosses convex or smooth surface (salience 0.351 <
    /// 0.625)`. The CLI's summary and JSON and the window's tree all show this text.
    pub fn describe(&self) -> String {
        match *self {
            Decision::Split(SplitDecision::Pieces { pieces }) => {
                format!("split: {pieces} separate pieces, too far apart to be one object")
            }
            Decision::Split(SplitDecision::Salient {
                salience,
                threshold,
            }) => format!(
                "kept: {}, salience {:.3} ≥ {:.3}",
                salience.strongest().in_favour(),
                salience.score,
                threshold
            ),
            Decision::Split(SplitDecision::Requested {
                salience,
                threshold,
            }) => format!(
                "split as asked by the segment count or k (salience {:.3}, automatic threshold {:.3})",
                salience.score, threshold
            ),
            Decision::Leaf(LeafDecision::NotSalient {
                salience,
                threshold,
            }) if salience.tried > 1 => format!(
                "left whole: {} (salience {:.3} < {:.3}, the most salient of {} cuts tried)",
                salience.weakest().against(),
                salience.score,
                threshold,
                salience.tried
            ),
            Decision::Leaf(LeafDecision::NotSalient {
                salience,
                threshold,
            }) => format!(
                "left whole: {} (salience {:.3} < {:.3})",
                salience.weakest().against(),
                salience.score,
                threshold
            ),
            Decision::Leaf(LeafDecision::TooSmall { faces, min_faces }) => {
                format!("left whole: {faces} faces, fewer than the {min_faces} a split needs")
            }
            Decision::Leaf(LeafDecision::MaxDepth { max_depth }) => {
                format!("left whole: at the last level ({max_depth})")
            }
            Decision::Leaf(LeafDecision::Unsplittable) => {
                "left whole: the split gave a single patch".to_string()
            }
            Decision::Leaf(LeafDecision::TargetReached { segments }) => {
                format!("left whole: the {segments} segments asked for were reached")
            }
        }
    }
}

impl std::fmt::Display for Decision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decisions_read_as_words_with_their_figures() {
        let d = Decision::Leaf(LeafDecision::NotSalient {
            salience: Salience::from_terms(0.1, 0.9, 0.9, 0.9, 0.9),
            threshold: 0.95,
        });
        assert!(
            d.describe()
                .starts_with("left whole: the best cut crosses convex"),
            "{d}"
        );
        let salience = Salience::from_terms(0.9, 0.1, 0.1, 0.1, 0.1);
        let d = Decision::Split(SplitDecision::Salient {
            salience,
            threshold: 0.2,
        });
        assert_eq!(
            d.describe(),
            format!("kept: concave cut, salience {:.3} ≥ 0.200", salience.score)
        );
        assert!(d.is_split() && !Decision::Leaf(LeafDecision::Unsplittable).is_split());
    }

    #[test]
    fn the_decision_serialises_flat_with_its_name() {
        let d = Decision::Leaf(LeafDecision::TooSmall {
            faces: 5,
            min_faces: 60,
        });
        assert_eq!(
            serde_json::to_string(&d).unwrap(),
            r#"{"decision":"too_small","faces":5,"min_faces":60}"#
        );
        let d = Decision::Split(SplitDecision::Pieces { pieces: 3 });
        assert_eq!(
            serde_json::to_string(&d).unwrap(),
            r#"{"decision":"pieces","pieces":3}"#
        );
    }

    #[test]
    fn one_rule_decides_for_the_loop_and_the_planner() {
        let p = Params::default();
        let t = p.detail.threshold();
        let low = Salience::from_terms(0.0, 0.0, 0.0, 0.0, 0.0);
        let high = Salience::from_terms(1.0, 1.0, 1.0, 1.0, 1.0);
        assert!(!decide(&p, SplitKind::Fuzzy, 2, low, 1, t).is_split());
        assert!(decide(&p, SplitKind::Fuzzy, 2, high, 1, t).is_split());
        assert!(decide(&p, SplitKind::Components, 3, low, 1, t).is_split());
        // A fixed k asks for the root's split only; a target for every split.
        let k = Params {
            k: Some(3),
            ..p.clone()
        };
        assert!(decide(&k, SplitKind::Fuzzy, 3, low, 0, t).is_split());
        assert!(!decide(&k, SplitKind::Fuzzy, 2, low, 1, t).is_split());
        let target = Params {
            target_segments: Some(4),
            ..p.clone()
        };
        assert!(decide(&target, SplitKind::Fuzzy, 2, low, 5, t).is_split());
    }

    #[test]
    fn the_rules_before_a_cut_name_the_options_that_set_them() {
        let p = Params::default();
        let small = before_split(&p, p.min_faces - 1, 0).unwrap();
        assert_eq!(
            small.clause(Naming::Options(&p)),
            format!("has fewer than --min-faces {} faces", p.min_faces)
        );
        let deep = before_split(&p, p.min_faces, p.max_depth).unwrap();
        assert_eq!(
            deep.clause(Naming::Options(&p)),
            format!("is at the last level, --levels {}", p.max_depth)
        );
        assert_eq!(before_split(&p, p.min_faces, p.max_depth - 1), None);
        // With a target the depth rule does not apply.
        let target = Params {
            target_segments: Some(3),
            ..p.clone()
        };
        assert_eq!(before_split(&target, p.min_faces, p.max_depth), None);
        let single = Params { min_faces: 0, ..p };
        assert_eq!(
            before_split(&single, 1, 0)
                .unwrap()
                .clause(Naming::Options(&single)),
            "is a single face"
        );
    }
}
