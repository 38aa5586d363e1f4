//! Re-cutting an automatic tree at a coarser detail without decomposing again: what the
//! window's detail slider does as it moves.
//!
//! Without a target segment count, whether a patch is split depends only on the patch and
//! the threshold ([`crate::decision::decide`]): its best split, and so the salience of
//! that split, is computed from the patch alone. A run at a lower threshold (finer detail)
//! therefore makes every split a run at a higher threshold makes, and more. The tree at a
//! threshold `t` is the finer tree with each fuzzy split whose salience is below `t` left
//! whole instead (its subtree dropped). The loop makes nodes in the order of its queue
//! (largest geodesic diameter first, then smaller id); replaying that order over the kept
//! splits gives every node the id a run at `t` gives it, and the labels (numbered by their
//! smallest face) are the same too. `tests/automatic.rs` checks this against direct runs.
//!
//! Contract: [`Segmentation::recut`] returns what [`crate::segment`] returns for the same
//! mesh with `detail` in place of the detail the tree was made with — node for node and
//! label for label, timings aside — whenever it returns `Some`. It returns `None` where
//! that cannot hold: a tree read off to a target count, a finer detail than the tree was
//! made with (those splits were never computed), or the multi-resolution path (whose
//! labels are refined along the proxy's boundaries, which a re-cut moves).

use std::collections::BinaryHeap;

use super::build::Priority;
use super::{Fate, Node, Segmentation};
use crate::decision::{LeafDecision, SplitDecision};
use crate::labels::NodeId;
use crate::params::{Detail, Params};
use crate::salience::Salience;

impl Segmentation {
    /// The tree a run of `params` at `detail` makes, cut from this one, which a run of
    /// `params` made at the same or a finer detail; `None` when it cannot be (see the
    /// module documentation). `params` are those of this run; only the detail differs.
    pub fn recut(&self, params: &Params, detail: Detail) -> Option<Segmentation> {
        let threshold = detail.threshold();
        if params.target_segments.is_some()
            || self.report.proxy.is_some()
            || self.nodes.is_empty()
            || threshold < self.report.salience_threshold
        {
            return None;
        }
        let nodes = Replay::new(self, threshold).run();
        let mut report = self.report.clone();
        report.salience_threshold = threshold;
        let mut cut = Segmentation {
            nodes,
            labels: Default::default(),
            segments: 0,
            report,
            proxy: None,
        };
        let leaves = cut.leaves();
        cut.labels = cut.labels_of(&leaves);
        cut.segments = leaves.len();
        Some(cut)
    }
}

/// What becomes at a threshold of a split a finer run kept.
enum AtThreshold {
    /// Kept, with this decision.
    Kept(SplitDecision),
    /// Left whole: its cut, of this salience, is not salient enough.
    Dropped(Salience),
}

/// Whether a node whose finer run kept `decision` keeps it at `threshold`: pieces and
/// requested splits always, a salient one when its salience still clears the threshold.
fn at_threshold(decision: SplitDecision, threshold: f32) -> AtThreshold {
    match decision {
        SplitDecision::Salient { salience, .. } if salience.score >= threshold => {
            AtThreshold::Kept(SplitDecision::Salient {
                salience,
                threshold,
            })
        }
        SplitDecision::Salient { salience, .. } => AtThreshold::Dropped(salience),
        other => AtThreshold::Kept(other),
    }
}

/// The loop's order of making nodes, replayed over the splits kept at a threshold.
struct Replay<'a> {
    finer: &'a Segmentation,
    threshold: f32,
    /// The new tree.
    nodes: Vec<Node>,
    /// The node of `finer` each new node is.
    origin: Vec<NodeId>,
    /// New nodes to be split, by the loop's priority.
    queue: BinaryHeap<Priority>,
}

impl<'a> Replay<'a> {
    fn new(finer: &'a Segmentation, threshold: f32) -> Self {
        Replay {
            finer,
            threshold,
            nodes: Vec::with_capacity(finer.nodes.len()),
            origin: Vec::with_capacity(finer.nodes.len()),
            queue: BinaryHeap::new(),
        }
    }

    /// Makes the root, then splits the queued node of highest priority until none is left.
    fn run(mut self) -> Vec<Node> {
        self.make(NodeId::ROOT, None);
        while let Some(Priority(_, key)) = self.queue.pop() {
            let id = NodeId::new(usize::MAX - key);
            self.split(id);
        }
        self.nodes
    }

    /// Adds node `old` of the finer tree as a new node under `parent`: a leaf for now,
    /// queued when it is split at this threshold, else given its leaf decision.
    fn make(&mut self, old: NodeId, parent: Option<NodeId>) -> NodeId {
        let id = NodeId::new(self.nodes.len());
        let source = &self.finer[old];
        let fate = match &source.fate {
            Fate::Leaf(LeafDecision::NotSalient { salience, .. }) => {
                Fate::Leaf(LeafDecision::NotSalient {
                    salience: *salience,
                    threshold: self.threshold,
                })
            }
            Fate::Leaf(leaf) => Fate::Leaf(*leaf),
            Fate::Split(split) => match at_threshold(split.decision, self.threshold) {
                AtThreshold::Kept(_) => {
                    self.queue
                        .push(Priority(source.diameter_ratio, usize::MAX - id.idx()));
                    Fate::Leaf(LeafDecision::Unsplittable)
                }
                AtThreshold::Dropped(salience) => Fate::Leaf(LeafDecision::NotSalient {
                    salience,
                    threshold: self.threshold,
                }),
            },
        };
        self.nodes.push(Node {
            faces: source.faces.clone(),
            parent,
            depth: source.depth,
            diameter_ratio: source.diameter_ratio,
            angle_spread: source.angle_spread,
            fate,
        });
        self.origin.push(old);
        id
    }

    /// Splits new node `id` as its finer node was split: its children are made, in order.
    fn split(&mut self, id: NodeId) {
        let finer = self.finer;
        let Fate::Split(split) = &finer[self.origin[id.idx()]].fate else {
            return;
        };
        let AtThreshold::Kept(decision) = at_threshold(split.decision, self.threshold) else {
            return;
        };
        let mut new_split = split.clone();
        new_split.decision = decision;
        new_split.children = split
            .children
            .iter()
            .map(|&c| self.make(c, Some(id)))
            .collect();
        self.nodes[id.idx()].fate = Fate::Split(new_split);
    }
}
