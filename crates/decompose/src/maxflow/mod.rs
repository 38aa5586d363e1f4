//! Maximum flow and minimum cut: the boundary between two patches (`docs/algorithm.md` §5)
//! is the minimum cut of a flow network on the faces between them, tied to one patch by the
//! source and to the other by the sink, its capacities low across concave creases. The
//! fuzzy region of a split ([`crate::boundary`]) and the bands of faces that hand
//! corrections and the full-resolution refinement cut ([`crate::band`]) are both solved
//! here.
//!
//! # The two algorithms
//!
//! - **Dinic's** (`dinic.rs`): breadth-first level graphs of the shortest augmenting paths,
//!   each saturated by a blocking flow, with the level search pruned by lower bounds on the
//!   distance from the source (measured on a helper thread on large networks). The faster
//!   where augmenting paths are long and wind, as on a grid whose source and sink are
//!   opposite sides.
//! - **Boykov–Kolmogorov's** (`bk.rs`): two search trees, grown from the source and from the
//!   sink and kept from one augmenting path to the next. The faster on networks of many
//!   short paths, such as the bands between two patches, whose source and sink arcs line
//!   both long sides.
//!
//! Both run on the one residual graph of a [`FlowNetwork`] (`network.rs`: its layout, its
//! tolerance, its push), built lazily from the edges the caller adds.
//!
//! # Contracts
//!
//! - [`FlowNetwork::max_flow_by`] leaves a maximum flow by either [`MaxFlowMethod`]: the two
//!   find the same flow value (up to the rounding of its f64 sums) and the same
//!   [`FlowNetwork::min_cut_source_side`], the nodes the source reaches in the residual graph
//!   (the same for every maximum flow: the smallest source side of a minimum cut), and
//!   differ in speed only.
//! - Capacities are non-negative, finite or [`INFINITE_CAPACITY`]; an arc of infinite
//!   capacity is never cut, and a path of such arcs from source to sink makes the flow
//!   `f64::INFINITY` (no finite cut exists).
//! - Residuals at or below a tiny fraction of the largest finite capacity count as zero, so
//!   the residue of f64 sums is not chased as a path.
//! - Edges added after a `max_flow` keep the flow already found: the next call sends only
//!   what they allow on top.
//!
//! # Which one runs
//!
//! [`FlowNetwork::max_flow`] runs Dinic's. The boundary cuts ask
//! [`MaxFlowMethod::for_band`]: Boykov–Kolmogorov up to [`BAND_TREES_MAX_NODES`] nodes,
//! which holds every boundary band the benchmark's decompositions make, and Dinic's above,
//! where, with a helper thread on a second core, it is the faster (`docs/dinic.md` has the
//! figures).

mod bk;
mod dinic;
#[cfg(test)]
mod edmonds_karp;
#[cfg(test)]
mod fixtures;
mod network;

pub use network::{FlowNetwork, INFINITE_CAPACITY};

/// Which algorithm [`FlowNetwork::max_flow_by`] runs. They find the same flow and cut and
/// differ in speed only (`docs/dinic.md` has the figures).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaxFlowMethod {
    /// Dinic's algorithm (`dinic.rs`): the faster where augmenting paths are long and
    /// wind, as on a grid whose source and sink are opposite sides.
    Dinic,
    /// Boykov–Kolmogorov's search trees (`bk.rs`): the faster on networks of many
    /// short paths, such as the bands between two patches, whose source and sink arcs line
    /// both long sides, or a grid with terminal arcs at every node.
    BoykovKolmogorov,
}

impl MaxFlowMethod {
    /// The method for a band between two patches (source and sink arcs along its two long
    /// sides) of `num_nodes` nodes: Boykov–Kolmogorov up to [`BAND_TREES_MAX_NODES`],
    /// Dinic above.
    pub fn for_band(num_nodes: usize) -> MaxFlowMethod {
        if num_nodes <= BAND_TREES_MAX_NODES {
            MaxFlowMethod::BoykovKolmogorov
        } else {
            MaxFlowMethod::Dinic
        }
    }
}

/// The largest band [`MaxFlowMethod::for_band`] gives to Boykov–Kolmogorov: above every
/// boundary band the benchmark's decompositions make, where the trees are the faster, and
/// below the wide bands where Dinic, with a helper thread on a second core, is
/// (`docs/dinic.md` has the figures).
pub const BAND_TREES_MAX_NODES: usize = 50_000;
