//! Hierarchical mesh decomposition by fuzzy clustering and minimum cuts (Katz & Tal,
//! SIGGRAPH 2003). `docs/algorithm.md` describes, in the project's own words, what runs
//! and where it differs from the paper; its sections are cited as §N.
//!
//! # The pipeline
//!
//! 1. **Dual graph** ([`dual`]). [`dual::DualMesh`] computes, once per mesh, each face's
//!    centroid, normal and area and each interior edge's dihedral angle α, its angular distance
//!    `Ang = η·(1 − cos α)` (η = 1 on concave arcs, `eta_convex` on convex ones) and its
//!    geodesic distance `Geod` (the unfolded centroid path, or the edge-midpoint variant).
//!    [`dual::DualGraph`] is the CSR graph ([`graph::CsrGraph`]) of any set of faces with arc
//!    length `W = δ·Geod/avg(Geod) + (1 − δ)·Ang/avg(Ang)`, averaged over that set.
//! 2. **Distances** ([`distances`]). `Dist(f, g)` is the shortest path in that graph. Small
//!    patches (≤ `exact_max_faces`, within `memory_budget`) hold the exact matrix
//!    ([`floyd_warshall`], blocked with run-time SIMD, or [`dijkstra::all_pairs_dijkstra`],
//!    chosen by [`apsp::choose`]). Larger ones take the *scalable path*: the rows of
//!    `samples` farthest-point samples and of the representatives only (Dijkstra, `O(k·n)`
//!    memory); sums over all faces (for REP₁ and the refinement) weight each sample by the
//!    faces nearest to it. [`distances::PathUsed`] says which ran.
//! 3. **Representatives** ([`fuzzy`]). Binary: the farthest pair (REP_A, REP_B). k-way (a
//!    `k` given for the root): REP₁ = argmin Σ Dist, then farthest-from-all, recording the
//!    `G(i)` curve (whose steepest drop the paper uses to choose k; the automatic mode here
//!    splits binarily and stops by salience instead, §6).
//! 4. **Fuzzy membership** ([`fuzzy::FuzzySplit::classify`]): `P(f ∈ S_j) ∝ 1/Dist(f, REP_j)`;
//!    faces whose two best probabilities are within 2ε stay fuzzy ([`fuzzy::FUZZY`]).
//! 5. **Refinement** ([`fuzzy::FuzzySplit::refine`]): `REP_j ← argmin_f Σ_g P(g∈S_j)·Dist(f,g)`
//!    while neither the objective nor the fuzzy band grows.
//! 6. **Boundaries** ([`boundary`]): for each pair of patches, a flow network over their fuzzy
//!    faces and the assigned faces next to them, capacities `1/(1 + Ang/avg(Ang))`, solved by
//!    our own max-flow ([`dinic`]: Boykov–Kolmogorov's trees for such bands, Dinic's algorithm
//!    for the largest); the seed's greedy rule is the other mode. Stray
//!    islands under `min_island` faces are merged.
//! 7. **Hierarchy** ([`hierarchy`]): patches are split again, largest geodesic diameter first,
//!    until `target_segments` is reached or, in automatic mode, until no patch's best cut is
//!    *salient* ([`salience`]: concave against the surface around it, short against the
//!    girth of what it cuts off, cheap as a normalised cut, and explaining the patch's
//!    spread of distances), with one threshold set by `detail`; `min_faces` and `max_depth`
//!    bound both. The result is a tree of [`hierarchy::Node`]s, each with the
//!    [`salience::Decision`] that split it or left it whole, and a flat labelling at any
//!    depth.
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
//!   of each other are joined by arcs of the dual graph with a neutral angular term
//!   ([`dual`]); pieces farther apart are split into their components first, each
//!   decomposed on its own. [`hierarchy::RunReport::joins`] counts the pieces and joins.
//! - **Degenerate input.** Zero-area faces carry no angular term; arc lengths are at least
//!   `1e-6` of the mean, so probabilities stay finite and representatives are distinct faces.
//! - **Big meshes** ([`multires`]). Above `multires::PROXY_TRIGGER_RATIO × proxy_faces`
//!   faces (200,000 by default) the mesh is simplified to a proxy of about `proxy_faces`
//!   faces, the proxy is decomposed as above, its labels are carried back through the
//!   simplification's face map, and each boundary is moved onto the minimum cut of a narrow
//!   band of full-resolution faces around it ([`band`]), so it ends on the fine mesh's
//!   crease. The result is in full-resolution faces; `RunReport::proxy` says the path ran.
//!
//! [`refine`] corrects a labelling by hand (split between seed faces, merge, paint, snap
//! onto a crease) with the same band cuts and capacities, as undoable edits.
//! [`interactive::Interactive`] runs the same steps one at a time for the GUI, and
//! [`metrics`] scores a labelling the way the Princeton Segmentation Benchmark does.

pub mod apsp;
pub mod band;
pub mod boundary;
pub mod dijkstra;
pub mod dinic;
pub mod distances;
pub mod dual;
pub mod error;
pub mod floyd_warshall;
pub mod fuzzy;
pub mod graph;
pub mod hierarchy;
pub mod interactive;
pub mod metrics;
pub mod multires;
pub mod params;
pub mod refine;
pub mod salience;
pub mod seg;

pub use error::{Error, Result};
pub use hierarchy::{Decomposition, decompose, decompose_with};
pub use params::{BoundaryMode, Detail, DistancePath, GeodesicMode, Params};
