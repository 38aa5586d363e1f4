//! The hierarchy's loop: the queue of patches, largest geodesic diameter first, each split
//! when it comes up (or its planned split taken), decided on, and its children queued.

use super::planner::{AbandonOnDrop, Planner, TaskResults};
use super::split::{Outcome, Splitter};
use super::{Fate, Node, RunReport, Segmentation, Shape, Split, geodesic_diameter};
use crate::decision::{Decision, LeafDecision, before_split, decide};
use crate::dijkstra::Dijkstra;
use crate::dual::{DualGraph, DualMesh};
use crate::error::{Error, Result};
use crate::labels::NodeId;
use crate::params::Params;
use halfedge::Mesh;
use std::collections::{BinaryHeap, HashMap};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::Instant;

/// Decomposes `mesh` (checked: not empty, some area; `params` valid) on the exact path.
pub(super) fn run(
    mesh: &Mesh,
    params: &Params,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(f32),
) -> Result<Segmentation> {
    let start = Instant::now();
    let mut report = RunReport::default();
    let t = Instant::now();
    let dual = DualMesh::new(mesh, params);
    report.timings.dual_graph += t.elapsed().as_secs_f64();
    let nf = dual.num_faces();
    let mut scratch = vec![u32::MAX; nf];
    let mut builder = Builder {
        dual: &dual,
        params,
        report,
        scratch: &mut scratch,
        dijkstra: Dijkstra::new(),
        diameter: 0.0,
        model_area: dual.areas.iter().map(|&a| a as f64).sum(),
    };
    let root_graph = builder.graph(&(0..nf as u32).collect::<Vec<_>>());
    builder.diameter = builder
        .geodesic_diameter(&root_graph)
        .max(f32::MIN_POSITIVE);
    builder.report.diameter = builder.diameter;
    let root = builder.node((0..nf as u32).collect(), None, 0, &root_graph);
    let threshold = params.detail.threshold();
    builder.report.salience_threshold = threshold;
    builder.report.joins = dual.joins;
    // Without a target count every patch that the size and depth rules let through is
    // split when it comes up, whatever the order, and a split depends only on its patch:
    // so every split runs as a task of its own as soon as its patch exists ([`Planner`]),
    // and the loop only orders the results. With a target, a patch may never come up,
    // and it is split only when it does.
    let planner = params.target_segments.is_none().then(|| Planner {
        splitter: builder.splitter(),
        diameter: builder.diameter,
        threshold,
        cancel,
        abandoned: AtomicBool::new(false),
        next_key: AtomicU64::new(1),
    });
    let nodes = rayon::in_place_scope(|scope| -> Result<_> {
        let (sender, results) = mpsc::channel();
        let mut state = Loop {
            nodes: vec![root],
            tasks: TaskResults {
                results,
                ready: HashMap::new(),
            },
            task_of: HashMap::new(),
            queue: BinaryHeap::new(),
            fresh: vec![NodeId::ROOT],
            segments: 1,
            done_faces: 0,
            faces: nf,
            threshold,
        };
        if let Some(planner) = &planner {
            if before_split(params, nf, 0).is_none() {
                // The root runs on this thread: no other split can start before it ends,
                // and its candidate cuts take the whole pool.
                state.task_of.insert(NodeId::ROOT, 0);
                planner.run(scope, 0, root_graph, 0, sender);
            }
        } else {
            drop(root_graph);
            drop(sender);
        }
        // Tasks stop starting new splits once the loop is left, whichever way.
        let _abandon = planner.as_ref().map(|p| AbandonOnDrop(&p.abandoned));
        state.run(&mut builder, cancel, progress)?;
        Ok(state.nodes)
    })?;
    let mut report = builder.report;
    report.root_path = nodes[0].split().and_then(|s| s.path);
    report.timings.total = start.elapsed().as_secs_f64();
    let mut segmentation = Segmentation {
        nodes,
        labels: Default::default(),
        segments: 0,
        report,
        proxy: None,
    };
    let leaves = segmentation.leaves();
    segmentation.labels = segmentation.labels_of(&leaves);
    segmentation.segments = leaves.len();
    progress(1.0);
    Ok(segmentation)
}

/// Max-heap key: larger priority first, then smaller node id (stored as `MAX − id`).
#[derive(PartialEq)]
pub(super) struct Priority(pub(super) f32, pub(super) usize);

impl Eq for Priority {}

impl PartialOrd for Priority {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Priority {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

/// The loop's state: the tree so far and the patches waiting.
struct Loop {
    nodes: Vec<Node>,
    tasks: TaskResults,
    /// Node → key of the task that splits it (automatic mode).
    task_of: HashMap<NodeId, u64>,
    /// Leaves waiting to be split, largest geodesic diameter first.
    queue: BinaryHeap<Priority>,
    /// Nodes made since the last round, not yet queued or decided.
    fresh: Vec<NodeId>,
    segments: usize,
    done_faces: usize,
    /// Faces of the mesh.
    faces: usize,
    threshold: f32,
}

impl Loop {
    /// Splits patches as they come up until none is left (or the target count is reached).
    fn run(
        &mut self,
        builder: &mut Builder<'_>,
        cancel: &AtomicBool,
        progress: &mut dyn FnMut(f32),
    ) -> Result<()> {
        let params = builder.params;
        loop {
            if cancel.load(Ordering::Relaxed) {
                return Err(Error::Cancelled);
            }
            self.queue_fresh(params, progress);
            let Some(Priority(_, key)) = self.queue.pop() else {
                return Ok(());
            };
            let id = NodeId::new(usize::MAX - key);
            if let Some(t) = params.target_segments
                && self.segments >= t
            {
                self.nodes[id.idx()].fate = Fate::Leaf(LeafDecision::TargetReached { segments: t });
                continue;
            }
            let (outcome, planned) = self.outcome(builder, id)?;
            let Some((outcome, decision)) = outcome else {
                self.finish(id, LeafDecision::Unsplittable, progress);
                continue;
            };
            match decision {
                Decision::Leaf(leaf) => self.finish(id, leaf, progress),
                Decision::Split(d) => self.keep(builder, id, outcome, d, planned),
            }
        }
    }

    /// Decides on the nodes made since the last round: each the size and depth rules stop
    /// is a leaf, the others wait in the queue.
    fn queue_fresh(&mut self, params: &Params, progress: &mut dyn FnMut(f32)) {
        for id in std::mem::take(&mut self.fresh) {
            let node = &self.nodes[id.idx()];
            if let Some(leaf) = before_split(params, node.faces.len(), node.depth) {
                self.finish(id, leaf, progress);
                continue;
            }
            self.queue
                .push(Priority(node.diameter_ratio, usize::MAX - id.idx()));
        }
    }

    /// The best split of node `id` and the decision on it (`None`: the split gave a single
    /// patch), from its planned task when it has one, else split here; with the planned
    /// children's shapes and tasks.
    #[allow(clippy::type_complexity)]
    fn outcome(
        &mut self,
        builder: &mut Builder<'_>,
        id: NodeId,
    ) -> Result<(
        Option<(Outcome, Decision)>,
        Option<Vec<(Shape, Option<u64>)>>,
    )> {
        if let Some(key) = self.task_of.remove(&id) {
            let planned = self.tasks.wait(key)?;
            builder.report.add_split(&planned.report);
            return Ok((planned.outcome?, Some(planned.children)));
        }
        let params = builder.params;
        let graph = builder.graph(&self.nodes[id.idx()].faces);
        let depth = self.nodes[id.idx()].depth;
        let room = params
            .target_segments
            .map(|t| t.saturating_sub(self.segments) + 1);
        let outcome = builder
            .splitter()
            .split(&graph, depth == 0, room, &mut builder.report)?;
        Ok((
            outcome.map(|o| {
                let n = o.children.len();
                let d = decide(params, o.kind, n, o.salience, depth, self.threshold);
                (o, d)
            }),
            None,
        ))
    }

    /// Leaves node `id` whole for `leaf`, and reports the faces now in finished leaves.
    fn finish(&mut self, id: NodeId, leaf: LeafDecision, progress: &mut dyn FnMut(f32)) {
        let node = &mut self.nodes[id.idx()];
        node.fate = Fate::Leaf(leaf);
        self.done_faces += node.faces.len();
        progress(self.done_faces as f32 / self.faces as f32);
    }

    /// Keeps `outcome` as the split of node `id`: makes its children (with the shapes and
    /// tasks the planner made for them, when it ran the split) and queues them.
    fn keep(
        &mut self,
        builder: &mut Builder<'_>,
        id: NodeId,
        outcome: Outcome,
        decision: crate::decision::SplitDecision,
        planned: Option<Vec<(Shape, Option<u64>)>>,
    ) {
        let depth = self.nodes[id.idx()].depth + 1;
        self.segments += outcome.children.len() - 1;
        let mut children = Vec::with_capacity(outcome.children.len());
        for (i, child_faces) in outcome.children.into_iter().enumerate() {
            let cid = NodeId::new(self.nodes.len());
            let child = match planned.as_ref() {
                // The planner decided as the loop does (one rule), so it made every child.
                Some(shapes) => {
                    let (shape, task) = shapes[i];
                    if let Some(task) = task {
                        self.task_of.insert(cid, task);
                    }
                    Node::pending(child_faces, Some(id), depth, shape)
                }
                None => {
                    let child_graph = builder.graph(&child_faces);
                    builder.node(child_faces, Some(id), depth, &child_graph)
                }
            };
            children.push(cid);
            self.nodes.push(child);
            self.fresh.push(cid);
        }
        self.nodes[id.idx()].fate = Fate::Split(Split {
            decision,
            children,
            representatives: outcome.representatives,
            g_curve: outcome.g_curve,
            cut_cost: outcome.cut_cost,
            cut_arcs: outcome.cut_arcs,
            fuzzy_faces: outcome.fuzzy_faces,
            path: outcome.path,
        });
    }
}

/// What the loop builds graphs and nodes with.
struct Builder<'a> {
    dual: &'a DualMesh,
    params: &'a Params,
    report: RunReport,
    scratch: &'a mut Vec<u32>,
    dijkstra: Dijkstra,
    diameter: f32,
    /// The whole mesh's area in the dual's unit frame.
    model_area: f64,
}

impl<'a> Builder<'a> {
    fn graph(&mut self, faces: &[u32]) -> DualGraph {
        let t = Instant::now();
        let g = DualGraph::of_faces(self.dual, faces, self.scratch, self.params);
        self.report.timings.dual_graph += t.elapsed().as_secs_f64();
        g
    }

    /// Geodesic diameter of a patch ([`geodesic_diameter`]).
    fn geodesic_diameter(&mut self, graph: &DualGraph) -> f32 {
        geodesic_diameter(graph, &mut self.dijkstra)
    }

    fn node(
        &mut self,
        faces: Vec<u32>,
        parent: Option<NodeId>,
        depth: usize,
        graph: &DualGraph,
    ) -> Node {
        let shape = Shape::of(graph, &mut self.dijkstra, self.diameter);
        Node::pending(faces, parent, depth, shape)
    }

    /// The read-only part of the builder that [`Splitter::split`] needs.
    fn splitter(&self) -> Splitter<'a> {
        Splitter {
            dual: self.dual,
            params: self.params,
            model_area: self.model_area,
        }
    }
}
