//! The hierarchy (`docs/algorithm.md` §6): every patch is split again until a stopping rule holds,
//! and the result is a tree from which a flat labelling is read.
//!
//! Patches wait in a queue, largest geodesic diameter first. Below the root (and at the root
//! unless `k` is given) every split is binary: the best of several representative pairs by
//! normalised cut ([`Params::pair_candidates`]). What stops the splitting
//! ([`crate::decision`], the one home of these rules):
//!
//! - with `target_segments`, the count: patches are split largest first until it is reached;
//! - without it (automatic mode), the salience of each patch's best cut
//!   ([`crate::salience`]): a patch is split when its best cut's salience clears the
//!   threshold that [`Params::detail`] sets, and left whole otherwise;
//! - in both, a patch of fewer than `min_faces` faces is not split, and in automatic mode
//!   nor is one at `max_depth`.
//!
//! Every node records its [`Decision`], which says in words why it was split or left whole.
//!
//! The rooms: [`build`] runs the loop over the queue, [`planner`] runs the automatic mode's
//! splits ahead of it as parallel tasks, [`split`] splits one patch, [`recut`] cuts an
//! automatic tree again at a coarser detail without decomposing.

mod build;
mod planner;
mod recut;
mod split;

use crate::decision::{Decision, LeafDecision, SplitDecision, SplitKind};
use crate::dijkstra::Dijkstra;
use crate::distances::argmax_finite;
use crate::dual::{DualGraph, JoinReport};
use crate::error::{MeshError, Result};
use crate::graph::CsrGraph;
use crate::labels::{Labels, NodeId};
use crate::params::{DistancePath, Params};
use halfedge::Mesh;
use serde::Serialize;
use std::sync::atomic::AtomicBool;

/// A node of the decomposition tree: a patch of the mesh, split or left whole.
#[derive(Clone, Debug, Serialize)]
#[non_exhaustive]
pub struct Node {
    /// Its mesh faces, ascending.
    pub faces: Vec<u32>,
    /// Its parent, `None` for the root.
    pub parent: Option<NodeId>,
    /// 0 for the root.
    pub depth: usize,
    /// Its geodesic diameter over the whole mesh's.
    pub diameter_ratio: f32,
    /// The 95th percentile of its dihedral angles, in radians.
    pub angle_spread: f32,
    /// Split (with its children and why) or left whole (and why).
    pub fate: Fate,
}

/// What became of a node: split into children, or left whole; each with its decision.
#[derive(Clone, Debug, Serialize)]
#[non_exhaustive]
pub enum Fate {
    /// Split; see [`Split`].
    Split(Split),
    /// Left whole, for this reason.
    Leaf(LeafDecision),
}

/// How a node was split, into which children, and why.
#[derive(Clone, Debug, Serialize)]
#[non_exhaustive]
pub struct Split {
    /// Why it was split, with the salience and threshold where they decided.
    pub decision: SplitDecision,
    /// Its children, in patch order.
    pub children: Vec<NodeId>,
    /// Representative mesh face of each child (fuzzy splits).
    pub representatives: Vec<u32>,
    /// The G(i) curve of its k-way candidates, G(2) first.
    pub g_curve: Vec<f32>,
    /// Σ of min-cut capacities across its children's boundaries.
    pub cut_cost: f64,
    /// Dual arcs its cut crosses.
    pub cut_arcs: usize,
    /// Faces that were fuzzy before the boundaries were cut.
    pub fuzzy_faces: usize,
    /// The distance path that ran for it (never [`DistancePath::Auto`]); `None` for a split
    /// into components.
    pub path: Option<DistancePath>,
}

impl Node {
    /// A node not decided yet: a leaf until its split is kept.
    fn pending(faces: Vec<u32>, parent: Option<NodeId>, depth: usize, shape: Shape) -> Node {
        Node {
            faces,
            parent,
            depth,
            diameter_ratio: shape.diameter_ratio,
            angle_spread: shape.angle_spread,
            fate: Fate::Leaf(LeafDecision::Unsplittable),
        }
    }

    /// Its split, `None` for a leaf.
    pub fn split(&self) -> Option<&Split> {
        match &self.fate {
            Fate::Split(s) => Some(s),
            Fate::Leaf(_) => None,
        }
    }

    /// Why it was left whole, `None` when it was split.
    pub fn leaf(&self) -> Option<LeafDecision> {
        match self.fate {
            Fate::Leaf(d) => Some(d),
            Fate::Split(_) => None,
        }
    }

    /// Its children (none for a leaf).
    pub fn children(&self) -> &[NodeId] {
        self.split().map_or(&[], |s| &s.children)
    }

    /// Whether it was left whole.
    pub fn is_leaf(&self) -> bool {
        matches!(self.fate, Fate::Leaf(_))
    }

    /// Number of children (0 for a leaf).
    pub fn k(&self) -> usize {
        self.children().len()
    }

    /// How it was split, `None` for a leaf.
    pub fn split_kind(&self) -> Option<SplitKind> {
        self.split().map(|s| s.decision.kind())
    }

    /// Why it was split or left whole ([`Decision::describe`] puts it in words).
    pub fn decision(&self) -> Decision {
        match &self.fate {
            Fate::Split(s) => Decision::Split(s.decision),
            Fate::Leaf(d) => Decision::Leaf(*d),
        }
    }
}

/// Wall time per stage of a run, in seconds, summed over the splits. In automatic mode the
/// splits of different patches run at once, so the stages can add up to more than `total`.
#[derive(Clone, Copy, Debug, Default, Serialize)]
#[non_exhaustive]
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
    /// Simplifying the mesh to its proxy (the multi-resolution path; 0 otherwise).
    pub simplify: f64,
    /// Carrying the proxy's labels back and refining its boundaries at full resolution
    /// (the multi-resolution path; 0 otherwise).
    pub refine: f64,
    /// The whole run.
    pub total: f64,
}

/// What ran, how long it took and how much memory it planned.
#[derive(Clone, Debug, Default, Serialize)]
#[non_exhaustive]
pub struct RunReport {
    /// Splits that used each distance path.
    pub floyd_warshall_splits: usize,
    /// Splits on the all-pairs Dijkstra matrix.
    pub dijkstra_all_pairs_splits: usize,
    /// Splits on the scalable path.
    pub scalable_splits: usize,
    /// The distance path of the root split, if there was one.
    pub root_path: Option<DistancePath>,
    /// Stage times.
    pub timings: Timings,
    /// The most memory one split's distances planned, in bytes.
    pub peak_distance_bytes: u64,
    /// The mesh's geodesic diameter (over the dual graph).
    pub diameter: f32,
    /// What the multi-resolution path did (`multires`); `None` on the exact path.
    pub proxy: Option<crate::multires::ProxyReport>,
    /// The edge-connected pieces of the mesh and the joins that made touching ones one
    /// object.
    pub joins: JoinReport,
    /// The salience threshold of automatic mode (from `detail`).
    pub salience_threshold: f32,
    /// Pieces too small to be parts, attached to the nearest part ([`crate::specks`]).
    pub specks: usize,
    /// Their faces.
    pub speck_faces: usize,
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

    /// Counts a split on distance path `path`.
    fn count_path(&mut self, path: DistancePath) {
        match path {
            DistancePath::FloydWarshall => self.floyd_warshall_splits += 1,
            DistancePath::Dijkstra => self.dijkstra_all_pairs_splits += 1,
            DistancePath::Scalable | DistancePath::Auto => self.scalable_splits += 1,
        }
    }
}

/// The result of [`segment`]: a tree of patches and the flat labelling of its leaves.
#[derive(Clone, Debug, Serialize)]
#[non_exhaustive]
pub struct Segmentation {
    /// The tree, indexed by [`NodeId`]; [`NodeId::ROOT`] is the whole mesh. Children come
    /// after their parent.
    pub nodes: Vec<Node>,
    /// The segment of each mesh face, 0..m−1, numbered by their smallest face.
    #[serde(skip)]
    pub labels: Labels,
    /// Number of segments in `labels`.
    pub segments: usize,
    /// What ran.
    pub report: RunReport,
    /// On the multi-resolution path, the proxy the mesh was decomposed on and the proxy
    /// face of each mesh face: [`Segmentation::face_thickness`] measures the thickness there
    /// rather than simplifying the mesh again.
    #[serde(skip)]
    pub(crate) proxy: Option<std::sync::Arc<crate::multires::ProxyMesh>>,
}

impl std::ops::Index<NodeId> for Segmentation {
    type Output = Node;
    fn index(&self, id: NodeId) -> &Node {
        &self.nodes[id.idx()]
    }
}

impl Segmentation {
    /// The root: the whole mesh.
    pub fn root(&self) -> &Node {
        &self[NodeId::ROOT]
    }

    /// Node `id`, `None` past the last.
    pub fn node(&self, id: NodeId) -> Option<&Node> {
        self.nodes.get(id.idx())
    }

    /// Every node with its id, in id order.
    pub fn iter_nodes(&self) -> impl ExactSizeIterator<Item = (NodeId, &Node)> {
        self.nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (NodeId::new(i), n))
    }

    /// The leaves of the tree, in tree order.
    pub fn leaves(&self) -> Vec<NodeId> {
        let mut out = Vec::new();
        let mut stack = vec![NodeId::ROOT];
        while let Some(n) = stack.pop() {
            match self[n].children() {
                [] => out.push(n),
                children => stack.extend(children.iter().rev()),
            }
        }
        out
    }

    /// A flat labelling cut at `depth`: each face takes the deepest node on its path at no
    /// more than that depth (0 = one segment).
    pub fn labels_at_depth(&self, depth: usize) -> Labels {
        let mut chosen = Vec::new();
        let mut stack = vec![NodeId::ROOT];
        while let Some(n) = stack.pop() {
            let node = &self[n];
            if node.depth == depth || node.is_leaf() {
                chosen.push(n);
            } else {
                stack.extend(node.children().iter().rev());
            }
        }
        self.labels_of(&chosen)
    }

    /// A flat labelling of the given nodes (each face in at most one of them).
    pub fn labels_of(&self, nodes: &[NodeId]) -> Labels {
        let nf = self.nodes.first().map_or(0, |r| r.faces.len());
        let mut labels = vec![0u32; nf];
        for (i, &n) in nodes.iter().enumerate() {
            for &f in &self[n].faces {
                labels[f as usize] = i as u32;
            }
        }
        crate::seg::normalise_labels(&labels).into()
    }

    /// The shape diameter of every face of `mesh`, the mesh this decomposes, in its units:
    /// [`crate::face_thickness`], except that a mesh above
    /// [`THICKNESS_EXACT_MAX`](crate::thickness::THICKNESS_EXACT_MAX) faces that was
    /// decomposed through a proxy of at least nine tenths of
    /// [`THICKNESS_PROXY_FACES`](crate::thickness::THICKNESS_PROXY_FACES) faces is measured
    /// on that proxy (each face the value of its proxy face), which `face_thickness` would
    /// otherwise make again.
    pub fn face_thickness(&self, mesh: &Mesh) -> Vec<f32> {
        use crate::thickness::{THICKNESS_EXACT_MAX, THICKNESS_PROXY_FACES};
        match self.proxy.as_deref() {
            Some(proxy)
                if mesh.num_faces() > THICKNESS_EXACT_MAX
                    && proxy.face_map.len() == mesh.num_faces()
                    && 10 * proxy.mesh.num_faces() >= 9 * THICKNESS_PROXY_FACES =>
            {
                let values = crate::ShapeDiameter::new(&proxy.mesh);
                proxy.face_map.iter().map(|&p| values.of(p)).collect()
            }
            _ => crate::face_thickness(mesh),
        }
    }

    /// The depth of the tree (0 for a single node).
    pub fn depth(&self) -> usize {
        self.nodes.iter().map(|n| n.depth).max().unwrap_or(0)
    }
}

/// Decomposes `mesh` hierarchically with `params`; see the crate documentation.
pub fn segment(mesh: &Mesh, params: &Params) -> Result<Segmentation> {
    segment_with(mesh, params, &AtomicBool::new(false), &mut |_| {})
}

/// [`segment`], cancellable through `cancel` (checked between splits, returning
/// [`crate::Error::Cancelled`]), calling `progress` with the fraction of faces in finished leaves.
/// A mesh above `params.proxy_faces` × [`crate::PROXY_TRIGGER_RATIO`] faces takes
/// the multi-resolution path (`multires`), with the same result type.
pub fn segment_with(
    mesh: &Mesh,
    params: &Params,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(f32),
) -> Result<Segmentation> {
    segment_staged(mesh, params, cancel, &mut |_, f| progress(f))
}

/// What a decomposition is doing when it reports its progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Stage {
    /// Simplifying a big mesh to its proxy (the multi-resolution path).
    Simplifying,
    /// Splitting patches: distances, fuzzy clustering and cuts, patch by patch (of the
    /// proxy, on the multi-resolution path).
    Splitting,
    /// Refining the proxy's boundaries at full resolution.
    Refining,
}

impl Stage {
    /// The stage in words, as a progress bar shows it.
    pub fn words(self) -> &'static str {
        match self {
            Stage::Simplifying => "simplifying to a proxy",
            Stage::Splitting => "splitting patches",
            Stage::Refining => "refining boundaries at full resolution",
        }
    }
}

/// [`segment_with`], its progress reported with the stage it is in; the fraction is of the
/// whole run.
pub fn segment_staged(
    mesh: &Mesh,
    params: &Params,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(Stage, f32),
) -> Result<Segmentation> {
    params.validate()?;
    // The decomposition breaks ties by face index: it runs on the mesh in an order of its
    // geometry alone, so that the file's order does not choose the parts.
    match crate::canonical::Canonical::of(mesh) {
        Some(canonical) => {
            let seg = decompose_in_order(&canonical.mesh, params, cancel, progress)?;
            Ok(canonical.restore(seg))
        }
        None => decompose_in_order(mesh, params, cancel, progress),
    }
}

/// [`segment_staged`] on `mesh` as it is numbered.
fn decompose_in_order(
    mesh: &Mesh,
    params: &Params,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(Stage, f32),
) -> Result<Segmentation> {
    if let Some(specks) = crate::specks::find(mesh, params) {
        return crate::specks::decompose_around(mesh, &specks, params, cancel, progress);
    }
    if let Some(target) = crate::multires::proxy_target(mesh.num_faces(), params) {
        return crate::multires::decompose_via_proxy(mesh, params, target, cancel, progress);
    }
    if mesh.num_faces() == 0 {
        return Err(MeshError::EmptyFaceSet.into());
    }
    no_area_check(mesh)?;
    build::run(mesh, params, cancel, &mut |f| progress(Stage::Splitting, f))
}

/// [`MeshError::NoArea`] when every face of `mesh` is degenerate: with no normals and no
/// extent there is nothing the distances could tell apart, and any split would be arbitrary.
pub(crate) fn no_area_check(mesh: &Mesh) -> Result<()> {
    let faces = mesh.num_faces();
    if (0..faces).all(|f| mesh.face_is_collinear(halfedge::FaceId::new(f))) {
        return Err(MeshError::NoArea { faces }.into());
    }
    Ok(())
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
