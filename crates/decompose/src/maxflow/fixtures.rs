//! Networks and reference solvers shared by the tests of both max-flow algorithms: the
//! textbook network, grids whose augmenting paths wind, random networks, and two
//! independent references (enumeration of every cut, and Edmonds–Karp on adjacency lists).

pub(super) use super::edmonds_karp::edmonds_karp;
use super::{FlowNetwork, INFINITE_CAPACITY};
use proptest::prelude::*;

pub(super) const INF: f64 = INFINITE_CAPACITY;

pub(super) fn network(n: usize, edges: &[(usize, usize, f64, f64)]) -> FlowNetwork {
    let mut g = FlowNetwork::new(n);
    for &(u, v, a, b) in edges {
        g.add_edge(u, v, a, b);
    }
    g
}

/// Checks the cut after a finite max flow: separates s from t, capacity = flow.
pub(super) fn assert_min_cut(g: &FlowNetwork, s: usize, t: usize, flow: f64) {
    let side = g.min_cut_source_side(s);
    assert!(side[s] && !side[t], "cut must separate s from t");
    let cap = g.cut_capacity(&side);
    assert!(
        (cap - flow).abs() <= 1e-9 * (1.0 + flow.abs()),
        "cut {cap} != flow {flow}"
    );
}

/// CLRS Figure 26.1, six nodes: maximum flow 23 from 0 to 5.
pub(super) const TEXTBOOK: [(usize, usize, f64, f64); 9] = [
    (0, 1, 16.0, 0.0),
    (0, 2, 13.0, 0.0),
    (2, 1, 4.0, 0.0),
    (1, 3, 12.0, 0.0),
    (3, 2, 9.0, 0.0),
    (2, 4, 14.0, 0.0),
    (4, 3, 7.0, 0.0),
    (3, 5, 20.0, 0.0),
    (4, 5, 4.0, 0.0),
];

/// The edges of a `w × h` 4-connected grid, undirected, with capacities `cap()` in
/// turn, and the source (node `w·h`) joined to its left column and the sink (`w·h + 1`)
/// to its right one by infinite arcs.
pub(super) fn left_right_grid(
    w: usize,
    h: usize,
    mut cap: impl FnMut() -> f64,
) -> Vec<(usize, usize, f64, f64)> {
    let (s, t) = (w * h, w * h + 1);
    let mut edges = Vec::new();
    for r in 0..h {
        for c in 0..w {
            let u = r * w + c;
            if c + 1 < w {
                let x = cap();
                edges.push((u, u + 1, x, x));
            }
            if r + 1 < h {
                let x = cap();
                edges.push((u, u + w, x, x));
            }
        }
        edges.push((s, r * w, INF, 0.0));
        edges.push((r * w + w - 1, t, INF, 0.0));
    }
    edges
}

/// Minimum over all `s`–`t` cuts, by enumeration; `s = 0`, `t = n - 1`.
pub(super) fn brute_force_min_cut(n: usize, edges: &[(usize, usize, f64, f64)]) -> f64 {
    let (s, t) = (0, n - 1);
    let mut best = f64::INFINITY;
    for mask in 0u32..1 << (n - 2) {
        let in_s = |v: usize| v == s || (v != t && mask >> (v - 1) & 1 == 1);
        let cap: f64 = edges
            .iter()
            .map(|&(u, v, a, b)| match (in_s(u), in_s(v)) {
                (true, false) => a,
                (false, true) => b,
                _ => 0.0,
            })
            .sum();
        best = best.min(cap);
    }
    best
}

/// Capacities: small integers (exact sums), occasionally zero or infinite.
pub(super) fn capacity() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => (0u32..10).prop_map(f64::from),
        1 => Just(INF),
        2 => 0.0f64..10.0,
    ]
}

pub(super) fn random_network(
    nodes: std::ops::RangeInclusive<usize>,
    edges_per_node: usize,
) -> impl Strategy<Value = (usize, Vec<(usize, usize, f64, f64)>)> {
    nodes.prop_flat_map(move |n| {
        let edge = (0..n, 0..n, capacity(), capacity());
        (
            Just(n),
            proptest::collection::vec(edge, 0..=edges_per_node * n),
        )
    })
}

/// A `w × h` 4-connected grid with the source joined to its left column and the sink to
/// its right one by infinite arcs, and undirected capacities that are often zero: the
/// augmenting paths wind, so the level searches run many phases and prune.
pub(super) fn winding_grid() -> impl Strategy<Value = (usize, Vec<(usize, usize, f64, f64)>)> {
    (2usize..=24, 2usize..=12).prop_flat_map(|(w, h)| {
        let cap = prop_oneof![3 => Just(0.0), 5 => 0.01f64..1.0, 1 => Just(1.0)];
        proptest::collection::vec(cap, 2 * w * h).prop_map(move |caps| {
            let mut caps = caps.into_iter();
            let edges = left_right_grid(w, h, || caps.next().unwrap_or(0.0));
            (w * h + 2, edges)
        })
    })
}

pub(super) fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}
