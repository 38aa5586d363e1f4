//! The hierarchy (`docs/algorithm.md` §6): every patch is split again until a stopping rule holds,
//! and the result is a tree from which a flat labelling is read.
//!
//! Patches wait in a queue, largest geodesic diameter first. Below the root (and at the root
//! unless `k` is given) every split is binary: the best of several representative pairs by
//! normalised cut ([`Params::pair_candidates`]). What stops the splitting:
//!
//! - with `target_segments`, the count: patches are split largest first until it is reached;
//! - without it (automatic mode), the salience of each patch's best cut
//!   ([`crate::salience`]): a patch is split when its best cut's salience clears the
//!   threshold that [`Params::detail`] sets, and left whole otherwise;
//! - in both, a patch of fewer than `min_faces` faces is not split, and in automatic mode
//!   nor is one at `max_depth`.
//!
//! Every node records its [`Decision`], which says in words why it was split or left whole.

use crate::boundary::{assign_fuzzy, cut_cost, merge_islands, pieces};
use crate::dijkstra::Dijkstra;
use crate::distances::{PatchDistances, PathUsed, argmax_finite};
use crate::dual::{DualGraph, DualMesh, JoinReport};
use crate::error::{Error, Result};
use crate::fuzzy::FuzzySplit;
use crate::graph::CsrGraph;
use crate::params::Params;
use crate::salience::{self, Decision, Salience};
use halfedge::Mesh;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::{BinaryHeap, HashMap};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Why a node of the tree was not split further.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum StopReason {
    /// Fewer than `min_faces` faces.
    MinFaces,
    /// At `max_depth`.
    MaxDepth,
    /// The split gave a single patch.
    Unsplittable,
    /// Its best cut is not salient enough (automatic mode only; see [`crate::salience`]).
    NotSalient,
    /// The target number of segments was reached first.
    Target,
}

/// How a node was split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum SplitKind {
    /// Into its connected components (no cut).
    Components,
    /// By fuzzy clustering and cuts.
    Fuzzy,
}

/// A node of the decomposition tree.
#[derive(Clone, Debug, Serialize)]
pub struct Node {
    /// Its mesh faces, ascending.
    pub faces: Vec<u32>,
    /// Its parent, `None` for the root.
    pub parent: Option<usize>,
    /// Its children (nodes), in patch order.
    pub children: Vec<usize>,
    /// 0 for the root.
    pub depth: usize,
    /// How it was split, if it was.
    pub split: Option<SplitKind>,
    /// Representative mesh face of each child (fuzzy splits).
    pub representatives: Vec<u32>,
    /// Number of children.
    pub k: usize,
    /// The G(i) curve of its k-way candidates, G(2) first.
    pub g_curve: Vec<f32>,
    /// Σ of min-cut capacities across its children's boundaries.
    pub cut_cost: f64,
    /// Dual arcs its cut crosses.
    pub cut_arcs: usize,
    /// Faces that were fuzzy before the boundaries were cut.
    pub fuzzy_faces: usize,
    /// Its geodesic diameter over the whole mesh's.
    pub diameter_ratio: f32,
    /// The 95th percentile of its dihedral angles, in radians.
    pub angle_spread: f32,
    /// The distance path that ran for its split.
    pub path: Option<PathUsed>,
    /// Why it is a leaf, if it is.
    pub stop: Option<StopReason>,
    /// Why it was split or left whole, with the salience and threshold where they decided
    /// ([`Decision::describe`] puts it in words).
    pub decision: Decision,
}

/// Wall time per stage of a run, in seconds, summed over the splits. In automatic mode the
/// splits of different patches run at once, so the stages can add up to more than `total`.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Timings {
    /// Dual geometry and per-patch graphs.
    pub dual_graph: f64,
    /// Distance matrices, samples and representative rows.
    pub distances: f64,
    /// Representatives, probabilities and refinement.
    pub clustering: f64,
    /// Min cuts (or greedy assignment) and island merging.
    pub boundaries: f64,
    /// Salience of the chosen cuts.
    pub salience: f64,
    /// The whole run.
    pub total: f64,
}

/// What ran, how long it took and how much memory it planned.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunReport {
    /// Splits that used each distance path.
    pub floyd_warshall_splits: usize,
    /// Splits on the all-pairs Dijkstra matrix.
    pub dijkstra_all_pairs_splits: usize,
    /// Splits on the scalable path.
    pub scalable_splits: usize,
    /// The distance path of the root split, if there was one.
    pub root_path: Option<PathUsed>,
    /// Stage times.
    pub timings: Timings,
    /// The most memory one split's distances planned, in bytes.
    pub peak_distance_bytes: u64,
    /// The mesh's geodesic diameter (over the dual graph).
    pub diameter: f32,
    /// What the multi-resolution path did ([`crate::multires`]); `None` on the exact path.
    pub proxy: Option<crate::multires::ProxyReport>,
    /// The edge-connected pieces of the mesh and the joins that made touching ones one
    /// object.
    pub joins: JoinReport,
    /// The salience threshold of automatic mode (from `detail`).
    pub salience_threshold: f32,
}

impl RunReport {
    /// Adds what one split ran and how long its stages took.
    fn add_split(&mut self, split: &RunReport) {
        self.floyd_warshall_splits += split.floyd_warshall_splits;
        self.dijkstra_all_pairs_splits += split.dijkstra_all_pairs_splits;
        self.scalable_splits += split.scalable_splits;
        self.peak_distance_bytes = self.peak_distance_bytes.max(split.peak_distance_bytes);
        let (t, s) = (&mut self.timings, &split.timings);
        t.dual_graph += s.dual_graph;
        t.distances += s.distances;
        t.clustering += s.clustering;
        t.boundaries += s.boundaries;
        t.salience += s.salience;
    }
}

/// The result of [`decompose`]: a tree of patches and the flat labelling of its leaves.
#[derive(Clone, Debug, Serialize)]
pub struct Decomposition {
    /// The tree; node 0 is the root (the whole mesh).
    pub nodes: Vec<Node>,
    /// The segment of each mesh face, 0..m−1, numbered by their smallest face.
    #[serde(skip)]
    pub labels: Vec<u32>,
    /// Number of segments in `labels`.
    pub segments: usize,
    /// What ran.
    pub report: RunReport,
}

impl Decomposition {
    /// The leaves of the tree, in tree order.
    pub fn leaves(&self) -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            if self.nodes[n].children.is_empty() {
                out.push(n);
            } else {
                stack.extend(self.nodes[n].children.iter().rev());
            }
        }
        out
    }

    /// A flat labelling cut at `depth`: each face takes the deepest node on its path at no
    /// more than that depth (0 = one segment).
    pub fn labels_at_depth(&self, depth: usize) -> Vec<u32> {
        let mut chosen = Vec::new();
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            if node.depth == depth || node.children.is_empty() {
                chosen.push(n);
            } else {
                stack.extend(node.children.iter().rev());
            }
        }
        self.labels_of(&chosen)
    }

    /// A flat labelling of the given nodes (each face in at most one of them).
    pub fn labels_of(&self, nodes: &[usize]) -> Vec<u32> {
        let nf = self.nodes.first().map_or(0, |r| r.faces.len());
        let mut labels = vec![0u32; nf];
        for (i, &n) in nodes.iter().enumerate() {
            for &f in &self.nodes[n].faces {
                labels[f as usize] = i as u32;
            }
        }
        crate::seg::normalise_labels(&labels)
    }

    /// The depth of the tree (0 for a single node).
    pub fn depth(&self) -> usize {
        self.nodes.iter().map(|n| n.depth).max().unwrap_or(0)
    }
}

/// Decomposes `mesh` hierarchically with `params`; see the crate documentation.
pub fn decompose(mesh: &Mesh, params: &Params) -> Result<Decomposition> {
    decompose_with(mesh, params, &AtomicBool::new(false), &mut |_| {})
}

/// [`Error::NoArea`] when every face of `mesh` is degenerate: with no normals and no
/// extent there is nothing the distances could tell apart, and any split would be arbitrary.
pub(crate) fn no_area_check(mesh: &Mesh) -> Result<()> {
    let faces = mesh.num_faces();
    if (0..faces).all(|f| mesh.face_is_collinear(halfedge::FaceId::new(f))) {
        return Err(Error::NoArea { faces });
    }
    Ok(())
}

/// [`decompose`], cancellable through `cancel` (checked between splits, returning
/// [`Error::Cancelled`]), calling `progress` with the fraction of faces in finished leaves.
/// A mesh above `params.proxy_faces` × [`crate::multires::PROXY_TRIGGER_RATIO`] faces takes
/// the multi-resolution path ([`crate::multires`]), with the same result type.
pub fn decompose_with(
    mesh: &Mesh,
    params: &Params,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(f32),
) -> Result<Decomposition> {
    params.validate()?;
    if let Some(target) = crate::multires::proxy_target(mesh.num_faces(), params) {
        return crate::multires::decompose_via_proxy(mesh, params, target, cancel, progress);
    }
    if mesh.num_faces() == 0 {
        return Err(Error::EmptyFaceSet);
    }
    no_area_check(mesh)?;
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

    let mut nodes = vec![builder.node((0..nf as u32).collect(), None, 0, &root_graph)];
    let target = params.target_segments;
    let threshold = params.detail.threshold();
    builder.report.salience_threshold = threshold;
    builder.report.joins = dual.joins;
    // Without a target count every patch that the size and depth rules let through is
    // split when it comes up, whatever the order, and a split depends only on its patch:
    // so every split runs as a task of its own as soon as its patch exists ([`Planner`]),
    // and the loop below only orders the results. With a target, a patch may never come
    // up, and it is split only when it does.
    let planner = target.is_none().then(|| Planner {
        splitter: builder.splitter(),
        diameter: builder.diameter,
        threshold,
        cancel,
        abandoned: AtomicBool::new(false),
        next_key: AtomicU64::new(1),
    });
    rayon::in_place_scope(|scope| {
        let (sender, results) = mpsc::channel();
        let mut tasks = TaskResults {
            results,
            ready: HashMap::new(),
        };
        // Node id → key of the task that splits it (automatic mode).
        let mut task_of: HashMap<usize, u64> = HashMap::new();
        if let Some(planner) = &planner {
            if builder.stop_reason(&nodes[0]).is_none() {
                // The root runs on this thread: no other split can start before it ends,
                // and its candidate cuts take the whole pool.
                task_of.insert(0, 0);
                planner.run(scope, 0, root_graph, 0, sender);
            }
        } else {
            drop(root_graph);
            drop(sender);
        }
        // Tasks stop starting new splits once the loop is left, whichever way.
        let _abandon = planner.as_ref().map(|p| AbandonOnDrop(&p.abandoned));
        let mut segments = 1usize;
        // Leaves wait in a queue, largest geodesic diameter first; each is split when it
        // comes up, so with a target count the largest patches are split first.
        let mut queue = BinaryHeap::new();
        let mut done_faces = 0usize;
        let mut fresh = vec![0usize];
        let mut finish =
            |node: &mut Node, decision: Decision, stop: StopReason, done: &mut usize| {
                node.decision = decision;
                node.stop = Some(stop);
                *done += node.faces.len();
                progress(*done as f32 / nf as f32);
            };
        loop {
            if cancel.load(Ordering::Relaxed) {
                return Err(Error::Cancelled);
            }
            for id in fresh.drain(..) {
                if let Some((decision, reason)) = builder.stop_reason(&nodes[id]) {
                    finish(&mut nodes[id], decision, reason, &mut done_faces);
                    continue;
                }
                queue.push(Priority(nodes[id].diameter_ratio, usize::MAX - id));
            }
            let Some(Priority(_, key)) = queue.pop() else {
                break;
            };
            let id = usize::MAX - key;
            if let Some(t) = target
                && segments >= t
            {
                nodes[id].decision = Decision::TargetReached { segments: t };
                nodes[id].stop = Some(StopReason::Target);
                continue;
            }
            let room = target.map(|t| t.saturating_sub(segments) + 1);
            let requested = target.is_some() || (id == 0 && params.k.is_some());
            // The outcome, and in automatic mode the shapes of the children and the keys
            // of the tasks that split them.
            let (outcome, planned) = match task_of.remove(&id) {
                Some(key) => {
                    let planned = tasks.wait(key)?;
                    builder.report.add_split(&planned.report);
                    (planned.outcome, Some(planned.children))
                }
                None => {
                    let graph = builder.graph(&nodes[id].faces);
                    let is_root = nodes[id].depth == 0;
                    let outcome =
                        builder
                            .splitter()
                            .split(&graph, is_root, room, &mut builder.report);
                    (outcome, None)
                }
            };
            let Some(outcome) = outcome? else {
                finish(
                    &mut nodes[id],
                    Decision::Unsplittable,
                    StopReason::Unsplittable,
                    &mut done_faces,
                );
                continue;
            };
            let decision = match outcome.kind {
                SplitKind::Components => Decision::Pieces {
                    pieces: outcome.children.len(),
                },
                SplitKind::Fuzzy if requested => Decision::Requested {
                    salience: outcome.salience,
                    threshold,
                },
                SplitKind::Fuzzy if outcome.salience.score >= threshold => Decision::Salient {
                    salience: outcome.salience,
                    threshold,
                },
                SplitKind::Fuzzy => {
                    let decision = Decision::NotSalient {
                        salience: outcome.salience,
                        threshold,
                    };
                    finish(
                        &mut nodes[id],
                        decision,
                        StopReason::NotSalient,
                        &mut done_faces,
                    );
                    continue;
                }
            };
            let depth = nodes[id].depth + 1;
            segments += outcome.children.len() - 1;
            let node = &mut nodes[id];
            node.decision = decision;
            node.split = Some(outcome.kind);
            node.k = outcome.children.len();
            node.representatives = outcome.representatives;
            node.g_curve = outcome.g_curve;
            node.cut_cost = outcome.cut_cost;
            node.cut_arcs = outcome.cut_arcs;
            node.fuzzy_faces = outcome.fuzzy_faces;
            node.path = outcome.path;
            for (i, child_faces) in outcome.children.into_iter().enumerate() {
                let cid = nodes.len();
                // The planner made every child's shape where the loop keeps a split (it
                // decides as the loop does); should one be missing, the child is made here.
                let child = match planned.as_ref().and_then(|shapes| shapes.get(i)) {
                    Some(&(shape, task)) => {
                        if let Some(task) = task {
                            task_of.insert(cid, task);
                        }
                        Node::leaf(child_faces, Some(id), depth, shape)
                    }
                    None => {
                        let child_graph = builder.graph(&child_faces);
                        builder.node(child_faces, Some(id), depth, &child_graph)
                    }
                };
                nodes[id].children.push(cid);
                nodes.push(child);
                fresh.push(cid);
            }
        }
        Ok(())
    })?;
    let mut report = builder.report;
    report.root_path = nodes[0].path;
    report.timings.total = start.elapsed().as_secs_f64();
    let mut decomposition = Decomposition {
        nodes,
        labels: Vec::new(),
        segments: 0,
        report,
    };
    let leaves = decomposition.leaves();
    decomposition.labels = decomposition.labels_of(&leaves);
    decomposition.segments = leaves.len();
    progress(1.0);
    Ok(decomposition)
}

/// Max-heap key: larger priority first, then smaller node id (stored as `MAX − id`).
#[derive(PartialEq)]
struct Priority(f32, usize);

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

struct Outcome {
    kind: SplitKind,
    children: Vec<Vec<u32>>,
    representatives: Vec<u32>,
    g_curve: Vec<f32>,
    cut_cost: f64,
    /// Arcs the cut crosses.
    cut_arcs: usize,
    fuzzy_faces: usize,
    path: Option<PathUsed>,
    salience: Salience,
}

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
        parent: Option<usize>,
        depth: usize,
        graph: &DualGraph,
    ) -> Node {
        let shape = Shape::of(graph, &mut self.dijkstra, self.diameter);
        Node::leaf(faces, parent, depth, shape)
    }

    /// Whether `node` is left whole before any cut is tried ([`stop_rule`]).
    fn stop_reason(&self, node: &Node) -> Option<(Decision, StopReason)> {
        stop_rule(self.params, node.faces.len(), node.depth)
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

/// Geodesic diameter of a patch by a double sweep over geodesic arc lengths.
fn geodesic_diameter(graph: &DualGraph, dijkstra: &mut Dijkstra) -> f32 {
    if graph.len() < 2 {
        return 0.0;
    }
    let geo = CsrGraph {
        offsets: graph.graph.offsets.clone(),
        targets: graph.graph.targets.clone(),
        weights: graph.geod.clone(),
    };
    let a = argmax_finite(dijkstra.run(&geo, 0)).unwrap_or(0) as u32;
    let row = dijkstra.run(&geo, a);
    argmax_finite(row).map_or(0.0, |b| row[b])
}

/// Whether a patch of `faces` faces at `depth` is left whole before any cut is tried. With
/// a target segment count only the size rule applies: the target says how deep to go.
fn stop_rule(p: &Params, faces: usize, depth: usize) -> Option<(Decision, StopReason)> {
    let min_faces = p.min_faces.max(2);
    if faces < min_faces {
        Some((
            Decision::TooSmall { faces, min_faces },
            StopReason::MinFaces,
        ))
    } else if p.target_segments.is_none() && depth >= p.max_depth {
        let max_depth = p.max_depth;
        Some((Decision::MaxDepth { max_depth }, StopReason::MaxDepth))
    } else {
        None
    }
}

/// What a node records of its patch's shape when it is made.
#[derive(Clone, Copy, Debug)]
struct Shape {
    /// Its geodesic diameter over the whole mesh's.
    diameter_ratio: f32,
    /// The 95th percentile of its dihedral angles.
    angle_spread: f32,
}

impl Shape {
    fn of(graph: &DualGraph, dijkstra: &mut Dijkstra, mesh_diameter: f32) -> Shape {
        Shape {
            diameter_ratio: geodesic_diameter(graph, dijkstra) / mesh_diameter,
            angle_spread: percentile(&graph.dihedral, 0.95),
        }
    }
}

impl Node {
    /// A node not split (yet).
    fn leaf(faces: Vec<u32>, parent: Option<usize>, depth: usize, shape: Shape) -> Node {
        Node {
            faces,
            parent,
            children: Vec::new(),
            depth,
            split: None,
            representatives: Vec::new(),
            k: 0,
            g_curve: Vec::new(),
            cut_cost: 0.0,
            cut_arcs: 0,
            fuzzy_faces: 0,
            diameter_ratio: shape.diameter_ratio,
            angle_spread: shape.angle_spread,
            path: None,
            stop: None,
            decision: Decision::Unsplittable,
        }
    }
}

/// A split run ahead of the loop (automatic mode), as [`Planner::run`] hands it over.
struct Planned {
    outcome: Result<Option<Outcome>>,
    /// Its stage times and distance path.
    report: RunReport,
    /// When the loop will keep the split (see [`Planner::keeps`]), per child in patch
    /// order: its shape, and the key of the task splitting it, if the size and depth
    /// rules let it be split. Empty otherwise.
    children: Vec<(Shape, Option<u64>)>,
}

/// The automatic mode's splits as tasks: each split, once done, makes its children's
/// graphs and starts their splits at once, so that as many splits run side by side as
/// there are patches waiting, whatever order the loop takes them in. A split depends
/// only on its patch, so the tree is the same as when the loop splits each patch as it
/// comes up.
struct Planner<'a> {
    splitter: Splitter<'a>,
    /// The whole mesh's geodesic diameter.
    diameter: f32,
    /// The salience threshold.
    threshold: f32,
    cancel: &'a AtomicBool,
    /// Set when the loop is left early (an error, a cancel): no new split starts.
    abandoned: AtomicBool,
    next_key: AtomicU64,
}

impl<'a> Planner<'a> {
    /// Splits the patch of `graph` at `depth` and sends the result under `key`, after
    /// starting the splits of its children in `scope` where the loop will keep the split.
    fn run<'s>(
        &'s self,
        scope: &rayon::Scope<'s>,
        key: u64,
        graph: DualGraph,
        depth: usize,
        sender: mpsc::Sender<(u64, Planned)>,
    ) {
        let mut report = RunReport::default();
        // Not started once the loop is gone or going, and not taken when cancelled while
        // it ran: the loop must not take a split whose children were not made.
        let outcome = if self.stopped() {
            Err(Error::Cancelled)
        } else {
            let outcome = self.splitter.split(&graph, depth == 0, None, &mut report);
            if self.stopped() {
                Err(Error::Cancelled)
            } else {
                outcome
            }
        };
        drop(graph);
        let mut children = Vec::new();
        if let Ok(Some(outcome)) = &outcome
            && self.keeps(outcome, depth)
        {
            let dual = self.splitter.dual;
            let params = self.splitter.params;
            let mut scratch = vec![u32::MAX; dual.num_faces()];
            let mut dijkstra = Dijkstra::new();
            for faces in &outcome.children {
                let t = Instant::now();
                let graph = DualGraph::of_faces(dual, faces, &mut scratch, params);
                report.timings.dual_graph += t.elapsed().as_secs_f64();
                let shape = Shape::of(&graph, &mut dijkstra, self.diameter);
                let task = stop_rule(params, faces.len(), depth + 1)
                    .is_none()
                    .then(|| {
                        let key = self.next_key.fetch_add(1, Ordering::Relaxed);
                        let sender = sender.clone();
                        scope.spawn(move |scope| self.run(scope, key, graph, depth + 1, sender));
                        key
                    });
                children.push((shape, task));
            }
        }
        // After an error or a cancel nobody may be listening.
        let _ = sender.send((
            key,
            Planned {
                outcome,
                report,
                children,
            },
        ));
    }

    /// Whether the caller cancelled or the loop has ended.
    fn stopped(&self) -> bool {
        self.cancel.load(Ordering::Relaxed) || self.abandoned.load(Ordering::Relaxed)
    }

    /// Whether the loop keeps `outcome` as the split of a patch at `depth`: it does for
    /// pieces, for the root's split into the k the caller asked for, and for a salient cut.
    fn keeps(&self, outcome: &Outcome, depth: usize) -> bool {
        match outcome.kind {
            SplitKind::Components => true,
            SplitKind::Fuzzy => {
                (depth == 0 && self.splitter.params.k.is_some())
                    || outcome.salience.score >= self.threshold
            }
        }
    }
}

/// The planner's results as they arrive.
struct TaskResults {
    results: mpsc::Receiver<(u64, Planned)>,
    ready: HashMap<u64, Planned>,
}

impl TaskResults {
    /// The result of task `key`, waiting for it if it is still running. On a thread of a
    /// rayon pool (a caller that decomposes several meshes at once runs each in a pool of
    /// its own, which may have a single thread) the wait runs the pool's pending splits
    /// rather than blocking, so that the splits it waits for can run.
    fn wait(&mut self, key: u64) -> Result<Planned> {
        loop {
            if let Some(planned) = self.ready.remove(&key) {
                return Ok(planned);
            }
            let received = match rayon::yield_now() {
                // Not on a pool's thread: the splits run on the global pool.
                None => self.results.recv().map_err(|_| ()),
                Some(rayon::Yield::Executed) => match self.results.try_recv() {
                    Err(mpsc::TryRecvError::Empty) => continue,
                    other => other.map_err(|_| ()),
                },
                // Nothing to run here: the splits waited for run on other threads.
                Some(rayon::Yield::Idle) => {
                    match self.results.recv_timeout(Duration::from_micros(200)) {
                        Err(mpsc::RecvTimeoutError::Timeout) => continue,
                        other => other.map_err(|_| ()),
                    }
                }
            };
            match received {
                Ok((k, planned)) => {
                    self.ready.insert(k, planned);
                }
                // Every task has ended without sending `key`: one panicked, and the
                // scope around the loop resumes that panic when the loop returns.
                Err(()) => return Err(Error::Cancelled),
            }
        }
    }
}

/// Sets its flag when dropped.
struct AbandonOnDrop<'a>(&'a AtomicBool);

impl Drop for AbandonOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// What a split reads: the dual mesh and the parameters. A split depends on nothing else
/// (its patch's graph, whether it is the root, and the room left), so splits of
/// different patches can run at once.
#[derive(Clone, Copy)]
struct Splitter<'a> {
    dual: &'a DualMesh,
    params: &'a Params,
    /// The whole mesh's area in the dual's unit frame.
    model_area: f64,
}

impl Splitter<'_> {
    /// Splits one patch: into its components when it has several, else by fuzzy clustering.
    /// `room` caps the number of children. `None` when the split gives one patch. Adds its
    /// stage times and distance path to `report`.
    fn split(
        &self,
        graph: &DualGraph,
        is_root: bool,
        room: Option<usize>,
        report: &mut RunReport,
    ) -> Result<Option<Outcome>> {
        let n = graph.len();
        let (component, count) = {
            let (piece, sizes) = pieces(&graph.graph, &vec![0; n]);
            (piece, sizes.len())
        };
        if count > 1 {
            let mut children = vec![Vec::new(); count];
            for (i, &c) in component.iter().enumerate() {
                children[c as usize].push(graph.faces[i]);
            }
            return Ok(Some(Outcome {
                kind: SplitKind::Components,
                children,
                representatives: Vec::new(),
                g_curve: Vec::new(),
                cut_cost: 0.0,
                cut_arcs: 0,
                fuzzy_faces: 0,
                path: None,
                salience: Salience::default(),
            }));
        }
        let p = self.params;
        let t = Instant::now();
        let mut dist = PatchDistances::new(&graph.graph, p)?;
        report.timings.distances += t.elapsed().as_secs_f64();
        report.peak_distance_bytes = report.peak_distance_bytes.max(dist.planned_bytes());
        match dist.path() {
            PathUsed::FloydWarshall => report.floyd_warshall_splits += 1,
            PathUsed::DijkstraAllPairs => report.dijkstra_all_pairs_splits += 1,
            PathUsed::Scalable => report.scalable_splits += 1,
        }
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
        let mut fuzzy_faces = split.fuzzy_count();
        let areas: Vec<f32> = graph
            .faces
            .iter()
            .map(|&f| self.dual.areas[f as usize])
            .collect();
        let spread = (split.k() == 2 && p.pair_candidates >= 2)
            .then(|| dist.spread_faces(&graph.graph, p.pair_candidates));
        // The clustering's own cut, and beside it (binary splits) each pair of far-apart
        // faces as representatives, every pair cut on its own; the reduction keeps the best
        // pair, the first on ties, so the result does not depend on the thread count, and
        // holds only the best candidate per thread rather than all of them.
        let ((mut labels, mut cut_cost, mut cut_arcs), best_pair) = rayon::join(
            || cut_through(graph, &split, p),
            || {
                let (faces, rows) = spread.as_ref()?;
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
                        Some((normalised_cut(&areas, &l, c), index, s, l, c, a))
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
            },
        );
        if spread.is_some() {
            let best = normalised_cut(&areas, &labels, cut_cost);
            let mut improved = false;
            if let Some((score, _, s, l, c, a)) = best_pair
                && score < best
            {
                fuzzy_faces = s.fuzzy_count();
                split = s;
                labels = l;
                (cut_cost, cut_arcs) = (c, a);
                improved = true;
            }
            // The winner is cut again through the full ε band.
            if improved && p.candidate_epsilon != p.epsilon {
                split.epsilon = p.epsilon;
                split.classify();
                fuzzy_faces = split.fuzzy_count();
                (labels, cut_cost, cut_arcs) = cut_through(graph, &split, p);
            }
        }
        report.timings.boundaries += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let model_area = self.model_area;
        let salience = salience::measure(graph, &labels, &split.labels, &areas, &dist, model_area);
        report.timings.salience += t.elapsed().as_secs_f64();
        let k = split.k();
        let mut children = vec![Vec::new(); k];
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
        if kept.len() < 2 {
            return Ok(None);
        }
        Ok(Some(Outcome {
            kind: SplitKind::Fuzzy,
            children: kept,
            representatives,
            g_curve: split.g_curve,
            cut_cost,
            cut_arcs,
            fuzzy_faces,
            path: Some(dist.path()),
            salience,
        }))
    }
}

/// Assigns the fuzzy faces of `split` by `params.boundary`, merges stray islands, and
/// returns the labels with the cut's capacity and arc count.
fn cut_through(graph: &DualGraph, split: &FuzzySplit, params: &Params) -> (Vec<u32>, f64, usize) {
    let mut labels = assign_fuzzy(graph, split, params.boundary);
    merge_islands(graph, &mut labels, params.min_island);
    let (cost, arcs) = cut_cost(graph, &labels);
    (labels, cost, arcs)
}

/// The `q`-quantile of `values` (0 for none).
fn percentile(values: &[f32], q: f32) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    let i = ((v.len() - 1) as f32 * q).round() as usize;
    let (_, x, _) = v.select_nth_unstable_by(i, f32::total_cmp);
    *x
}
