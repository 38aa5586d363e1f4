//! Hierarchical mesh decomposition by fuzzy clustering and minimum cuts (Katz & Tal,
//! SIGGRAPH 2003). `docs/algorithm.md` describes, in the project's own words, what runs
//! and where it differs from the paper; its sections are cited as §N.
//!
//! # The front door
//!
//! - [`segment`] (and [`segment_with`], cancellable with progress) decomposes a
//!   [`halfedge::Mesh`] with [`Params`] into a [`Segmentation`]: a tree of [`Node`]s indexed
//!   by [`NodeId`], each [`Split`] or left whole ([`Fate`]) with the [`Decision`] that says
//!   why, and the flat [`Labels`] of its leaves.
//! - [`Interactive`] runs the same steps one at a time (binary split, increment k,
//!   recluster, partition), its labels [`PartialLabels`] (`None` while fuzzy).
//! - [`refine`] corrects a labelling by hand: split a patch between seed faces (checked by
//!   [`refine::split_patch`], the one rule both front-ends use), merge, paint, snap onto a
//!   crease, as undoable [`refine::Edit`]s; [`refine::polygon_triangles`] and
//!   [`refine::polygon_seed`] turn the input's face numbers into the triangles they take.
//! - [`metrics`] scores a labelling as the Princeton Segmentation Benchmark does;
//!   [`seg::Fans`] gives it the triangles of a polygon mesh.
//! - [`patch_stats`] ([`patches`]) counts each patch's faces, area and boundary length.
//! - [`seg`] reads and writes `.seg` files and maps labels between the mesh's triangles and
//!   the input's polygons ([`seg::polygon_labels`], [`seg::triangle_labels`]).
//! - [`Params`] holds every parameter with its range, default and doc; [`Error`] says what
//!   went wrong.
//!
//! Per-face data is a [`FaceData<T>`] indexed by [`FaceId`] (it reads as a slice too).
//!
//! # The pipeline
//!
//! 1. **Dual graph.** Computed once per mesh: each face's centroid, normal and area and each
//!    interior edge's dihedral angle α, its angular distance `Ang = η·(1 − cos α)` (η = 1 on
//!    concave arcs, `eta_convex` on convex ones; the crease rules) and its geodesic distance
//!    `Geod` (the unfolded centroid path, or the edge-midpoint variant). The graph of any set
//!    of faces has arc length `W = δ·Geod/avg(Geod) + (1 − δ)·Ang/avg(Ang)`, averaged over
//!    that set.
//! 2. **Distances.** `Dist(f, g)` is the shortest path in that graph. Small patches
//!    (≤ `exact_max_faces`, within `memory_budget`) hold the exact matrix (blocked
//!    Floyd–Warshall with run-time SIMD, or Dijkstra from every face, whichever the cost
//!    model says is faster). Larger ones take the *scalable path*: the rows of `samples`
//!    farthest-point samples and of the representatives only (Dijkstra, `O(k·n)` memory);
//!    sums over all faces (for REP₁ and the refinement) weight each sample by the faces
//!    nearest to it. [`Split::path`] says which ran ([`DistancePath`]).
//! 3. **Representatives.** Binary: the farthest pair (REP_A, REP_B). k-way (a `k` given for
//!    the root): REP₁ = argmin Σ Dist, then farthest-from-all, recording the `G(i)` curve
//!    (whose steepest drop the paper uses to choose k; the automatic mode here splits
//!    binarily and stops by salience instead, §6).
//! 4. **Fuzzy membership**: `P(f ∈ S_j) ∝ 1/Dist(f, REP_j)`; faces whose two best
//!    probabilities are within 2ε stay fuzzy ([`FUZZY`] in packed form).
//! 5. **Refinement**: `REP_j ← argmin_f Σ_g P(g∈S_j)·Dist(f,g)` while neither the objective
//!    nor the fuzzy band grows.
//! 6. **Boundaries**: for each pair of patches, a flow network over their fuzzy faces and the
//!    assigned faces next to them, capacities `1/(1 + Ang/avg(Ang))`, solved by our own
//!    max-flow (Boykov–Kolmogorov's trees for such bands, Dinic's algorithm for the
//!    largest); the seed's greedy rule is the other mode. Stray islands under `min_island`
//!    faces are merged.
//! 7. **Hierarchy**: patches are split again, largest geodesic diameter first, until
//!    `target_segments` is reached or, in automatic mode, until no patch's best cut is
//!    *salient* ([`Salience`]: concave against the surface around it, short against the
//!    girth of what it cuts off, cheap as a normalised cut, and explaining the patch's
//!    spread of distances), with one threshold set by `detail`; in automatic mode a
//!    patch's best cut is the most salient of its three cheapest cuts and three limb cuts
//!    (`docs/algorithm.md` §6). `min_faces` and `max_depth` bound both. The result is the tree, each node with the [`Decision`] that split it or
//!    left it whole, and a flat labelling at any depth.
//!
//! # Beyond the paper
//!
//! - **Best of several pairs.** A binary split also tries every pair of `pair_candidates`
//!   far-apart faces as representatives, cuts each through a narrow band
//!   (`candidate_epsilon`), and keeps the pair with the least *normalised* cut,
//!   `cut · (A/A₁ + A/A₂)`; the winner is cut again through the full ε band. The farthest pair
//!   alone tends to cut smooth surface in two (a cup across its body rather than at its
//!   handle); this choice moved the development benchmark's Rand Index error from 0.24 to 0.15.
//! - **Target segment count.** With `target_segments` every split is binary, so the tree
//!   reaches the count exactly (the benchmark's "k by model" protocol).
//! - **Touching pieces are one object.** Edge-connected pieces that come within `join_gap`
//!   of each other are joined by arcs of the dual graph whose crease is their faces', as
//!   any arc's (an unwelded seam of a smooth surface is smooth); pieces farther apart are split into their components first, each decomposed on its own.
//!   [`RunReport::joins`] counts the pieces and joins ([`join_report`] without decomposing).
//! - **Specks.** Pieces below `speck_area` of the total area (scan debris) are not
//!   decomposed on their own: each takes the label of the nearest part
//!   ([`RunReport::specks`] counts them).
//! - **Thickness.** [`ShapeDiameter`] measures the shape diameter function of every face
//!   (Shapira et al. 2008, with CGAL's choices) over a bounding-volume hierarchy, and
//!   [`ThicknessScale`] maps its values to `[0, 1]` as CGAL does; see `docs/thickness.md`.
//! - **Degenerate input.** Zero-area faces carry no angular term; arc lengths are at least
//!   `1e-6` of the mean, so probabilities stay finite and representatives are distinct faces.
//! - **Big meshes.** Above [`PROXY_TRIGGER_RATIO`] × `proxy_faces` faces (31,250 by
//!   default) the mesh is simplified to a proxy of about `proxy_faces` faces, the proxy is
//!   decomposed as above, its labels are carried back through the simplification's face map,
//!   and each boundary is moved onto the minimum cut of a narrow band of full-resolution faces
//!   around it, so it ends on the fine mesh's crease. The result is in full-resolution
//!   faces; [`RunReport::proxy`] says the path ran.
//!
//! `docs/architecture.md` names the module that is the one home of each rule.

mod apsp;
mod band;
mod boundary;
mod bvh;
mod canonical;
mod crease;
mod decision;
mod dijkstra;
mod distances;
mod dual;
mod error;
mod floyd_warshall;
mod fuzzy;
mod graph;
mod hierarchy;
mod interactive;
mod labels;
mod limbs;
mod maxflow;
pub mod metrics;
mod multires;
pub mod params;
pub mod patches;
pub mod refine;
mod salience;
pub mod seg;
mod specks;
mod thickness;

pub use decision::{Decision, LeafDecision, Naming, SplitDecision, SplitKind};
pub use dual::{JoinReport, join_report};
pub use error::{BudgetError, EditError, Error, LabelError, MeshError, ParamError, Result};
pub use hierarchy::{
    Fate, Node, RunReport, Segmentation, Split, Stage, Timings, segment, segment_staged,
    segment_with,
};
pub use interactive::Interactive;
pub use labels::{FUZZY, FaceData, FaceId, Labels, NodeId, PartialLabels, pack, unpack};
pub use multires::{PROXY_TRIGGER_RATIO, ProxyReport, proxy_target};
pub use params::{
    BoundaryMode, DETAIL_SPAN, Detail, DistancePath, GeodesicMode, MIN_SAMPLES, NORMAL_THRESHOLD,
    PARAMETERS, Parameter, Params,
};
pub use patches::{PatchStats, patch_stats};
pub use salience::{Salience, Term};
pub use thickness::{ShapeDiameter, ThicknessScale, face_thickness};

/// The kernels behind the front door, for the crate's benchmarks and examples only: not
/// part of the API, and free to change with any release.
#[doc(hidden)]
pub mod internals {
    pub use crate::bvh::Bvh;
    pub use crate::dijkstra::{Dijkstra, all_pairs_dijkstra};
    pub use crate::floyd_warshall::{floyd_warshall, floyd_warshall_naive};
    pub use crate::graph::CsrGraph;
    pub use crate::maxflow::{FlowNetwork, INFINITE_CAPACITY, MaxFlowMethod};
    pub use crate::multires::decompose_on_proxy;
    pub use crate::thickness::RAYS;
}
