//! Single-source (and multi-source) shortest paths by Dijkstra's algorithm on a [`CsrGraph`],
//! and all-pairs distances as one Dijkstra per node in parallel.
//!
//! The priority queue is a 4-ary min-heap of packed `u64` keys with lazy deletion: a key is
//! `(distance bits << 32) | node`. Non-negative f32 values order like their bit patterns, so one
//! integer comparison orders by distance and breaks ties by node id, deterministically. Lazy
//! deletion (a stale key is skipped when popped) beats decrease-key on dual graphs, whose
//! degree of at most 3 keeps the number of stale keys small.

use crate::Result;
use crate::floyd_warshall::{DistanceMatrix, check_budget};
use crate::graph::CsrGraph;
use rayon::prelude::*;

/// 4-ary min-heap of packed keys: shallower than a binary heap, and its four children share a
/// cache line.
#[derive(Clone, Debug, Default)]
struct QuadHeap {
    keys: Vec<u64>,
}

impl QuadHeap {
    #[inline]
    fn clear(&mut self) {
        self.keys.clear();
    }

    #[inline]
    fn push(&mut self, key: u64) {
        let mut i = self.keys.len();
        self.keys.push(key);
        while i > 0 {
            let parent = (i - 1) / 4;
            let p = self.keys[parent];
            if p <= key {
                break;
            }
            self.keys[i] = p;
            i = parent;
        }
        self.keys[i] = key;
    }

    #[inline]
    fn pop(&mut self) -> Option<u64> {
        let top = *self.keys.first()?;
        // Not empty: `first` just returned a key.
        let last = self.keys.pop().unwrap_or(top);
        let len = self.keys.len();
        if len == 0 {
            return Some(top);
        }
        let mut i = 0;
        loop {
            let first = 4 * i + 1;
            if first >= len {
                break;
            }
            let end = (first + 4).min(len);
            let mut best = first;
            let mut best_key = self.keys[first];
            for c in first + 1..end {
                let k = self.keys[c];
                if k < best_key {
                    best = c;
                    best_key = k;
                }
            }
            if best_key >= last {
                break;
            }
            self.keys[i] = best_key;
            i = best;
        }
        self.keys[i] = last;
        Some(top)
    }
}

#[inline]
fn pack(dist: f32, node: u32) -> u64 {
    (u64::from(dist.to_bits()) << 32) | u64::from(node)
}

#[inline]
fn unpack(key: u64) -> (f32, usize) {
    (
        f32::from_bits((key >> 32) as u32),
        (key & 0xffff_ffff) as usize,
    )
}

/// Reusable Dijkstra workspace: repeated runs on graphs of the same size allocate nothing.
#[derive(Clone, Debug, Default)]
pub struct Dijkstra {
    dist: Vec<f32>,
    origin: Vec<u32>,
    heap: QuadHeap,
}

impl Dijkstra {
    /// An empty workspace; it grows to the graph on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Distances from `source` to every node of `g` (`INFINITY` where unreachable). Needs
    /// `source < g.num_nodes()` and non-negative, finite weights.
    pub fn run(&mut self, g: &CsrGraph, source: u32) -> &[f32] {
        self.run_bounded(g, source, f32::INFINITY)
    }

    /// Like [`Dijkstra::run`] but stops once every node within `max_dist` is settled: entries
    /// `<= max_dist` are exact; every other entry is `> max_dist` (an upper bound, or
    /// `INFINITY`).
    pub fn run_bounded(&mut self, g: &CsrGraph, source: u32, max_dist: f32) -> &[f32] {
        self.dist.clear();
        self.dist.resize(g.num_nodes(), f32::INFINITY);
        sssp_into(g, source, max_dist, &mut self.dist, &mut self.heap);
        &self.dist
    }

    /// Distances to the nearest of `sources`, and for each node the index into `sources` of
    /// that source (`u32::MAX` where no source reaches). Ties go to the source whose path is
    /// settled first, deterministically. Needs every source `< g.num_nodes()`.
    pub fn run_multi(&mut self, g: &CsrGraph, sources: &[u32]) -> (&[f32], &[u32]) {
        let n = g.num_nodes();
        self.dist.clear();
        self.dist.resize(n, f32::INFINITY);
        self.origin.clear();
        self.origin.resize(n, u32::MAX);
        self.heap.clear();
        for (idx, &s) in sources.iter().enumerate() {
            let s_us = s as usize;
            // A repeated source keeps its first index.
            if self.origin[s_us] == u32::MAX {
                self.dist[s_us] = 0.0;
                self.origin[s_us] = idx as u32;
                self.heap.push(pack(0.0, s));
            }
        }
        while let Some(key) = self.heap.pop() {
            let (d, u) = unpack(key);
            if d > self.dist[u] {
                continue;
            }
            let o = self.origin[u];
            let (s, e) = (g.offsets[u] as usize, g.offsets[u + 1] as usize);
            for (&v, &w) in g.targets[s..e].iter().zip(&g.weights[s..e]) {
                let nd = d + w;
                let v = v as usize;
                if nd < self.dist[v] {
                    self.dist[v] = nd;
                    self.origin[v] = o;
                    self.heap.push(pack(nd, v as u32));
                }
            }
        }
        (&self.dist, &self.origin)
    }
}

/// Dijkstra from `source` into `dist`, which must hold `INFINITY` everywhere on entry.
fn sssp_into(g: &CsrGraph, source: u32, max_dist: f32, dist: &mut [f32], heap: &mut QuadHeap) {
    heap.clear();
    dist[source as usize] = 0.0;
    heap.push(pack(0.0, source));
    while let Some(key) = heap.pop() {
        let (d, u) = unpack(key);
        if d > max_dist {
            break;
        }
        if d > dist[u] {
            continue;
        }
        let (s, e) = (g.offsets[u] as usize, g.offsets[u + 1] as usize);
        for (&v, &w) in g.targets[s..e].iter().zip(&g.weights[s..e]) {
            let nd = d + w;
            let slot = &mut dist[v as usize];
            if nd < *slot {
                *slot = nd;
                heap.push(pack(nd, v));
            }
        }
    }
}

/// Distances from `source` to every node of `g`; see [`Dijkstra::run`].
#[cfg(test)]
pub fn single_source(g: &CsrGraph, source: u32) -> Vec<f32> {
    let mut d = Dijkstra::new();
    d.run(g, source);
    d.dist
}

/// Distances to the nearest of `sources` and the index of that source; see
/// [`Dijkstra::run_multi`].
pub fn multi_source(g: &CsrGraph, sources: &[u32]) -> (Vec<f32>, Vec<u32>) {
    let mut d = Dijkstra::new();
    d.run_multi(g, sources);
    (d.dist, d.origin)
}

/// One distance vector per source, in the order of `sources`, computed in parallel. Needs
/// every source `< g.num_nodes()`.
pub fn batch(g: &CsrGraph, sources: &[u32]) -> Vec<Vec<f32>> {
    sources
        .par_iter()
        .map_init(QuadHeap::default, |heap, &s| {
            let mut dist = vec![f32::INFINITY; g.num_nodes()];
            sssp_into(g, s, f32::INFINITY, &mut dist, heap);
            dist
        })
        .collect()
}

/// All-pairs distances by one Dijkstra per node, in parallel, each writing its row of the
/// matrix; checks the memory budget first. Needs non-negative, finite weights.
pub fn all_pairs_dijkstra(g: &CsrGraph, budget_bytes: u64) -> Result<DistanceMatrix> {
    let n = g.num_nodes();
    check_budget(n, budget_bytes)?;
    let mut m = DistanceMatrix::unconnected(n);
    // Rows come out of `unconnected` infinite except the diagonal, which Dijkstra sets anyway.
    m.rows_mut()
        .enumerate()
        .for_each_init(QuadHeap::default, |heap, (s, row)| {
            row[s] = f32::INFINITY;
            sssp_into(g, s as u32, f32::INFINITY, row, heap);
        });
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::floyd_warshall::floyd_warshall_naive;
    use crate::floyd_warshall::tests::{Rng, assert_close, shapes};
    use proptest::prelude::*;

    /// 0 -1- 1 -2- 2, 0 -5- 2, 3 isolated: worked out by hand.
    fn small() -> CsrGraph {
        CsrGraph::from_undirected_edges(4, &[(0, 1, 1.0), (1, 2, 2.0), (0, 2, 5.0)])
    }

    #[test]
    fn single_source_by_hand() {
        assert_eq!(
            single_source(&small(), 0),
            vec![0.0, 1.0, 3.0, f32::INFINITY]
        );
        assert_eq!(
            single_source(&small(), 3),
            vec![f32::INFINITY, f32::INFINITY, f32::INFINITY, 0.0]
        );
        let one = CsrGraph::from_undirected_edges(1, &[]);
        assert_eq!(single_source(&one, 0), vec![0.0]);
    }

    #[test]
    fn workspace_is_reused_across_graphs_and_sources() {
        let mut d = Dijkstra::new();
        assert_eq!(d.run(&small(), 2), &[3.0, 2.0, 0.0, f32::INFINITY]);
        let path = CsrGraph::from_undirected_edges(2, &[(0, 1, 4.0)]);
        assert_eq!(d.run(&path, 1), &[4.0, 0.0]);
        assert_eq!(d.run(&small(), 1), &[1.0, 0.0, 2.0, f32::INFINITY]);
    }

    #[test]
    fn bounded_run_is_exact_within_the_bound() {
        let g = CsrGraph::from_undirected_edges(
            5,
            &(1..5).map(|i| (i - 1, i, 1.0)).collect::<Vec<_>>(),
        );
        let mut d = Dijkstra::new();
        let r = d.run_bounded(&g, 0, 2.0);
        assert_eq!(&r[..3], &[0.0, 1.0, 2.0]);
        assert!(r[3] > 2.0 && r[4] > 2.0);
    }

    #[test]
    fn multi_source_nearest_and_origin() {
        let (d, o) = multi_source(&small(), &[2, 0]);
        assert_eq!(d, vec![0.0, 1.0, 0.0, f32::INFINITY]);
        assert_eq!(o, vec![1, 1, 0, u32::MAX]);
        let (d, o) = multi_source(&small(), &[]);
        assert!(d.iter().all(|x| x.is_infinite()) && o.iter().all(|&x| x == u32::MAX));
    }

    #[test]
    fn all_pairs_and_batch_match_floyd_warshall() {
        for n in [0, 1, 7, 63, 65, 130] {
            for integer in [true, false] {
                for (name, g) in shapes(n, 17 + n as u64, integer) {
                    let reference = floyd_warshall_naive(&g);
                    let m = all_pairs_dijkstra(&g, u64::MAX).unwrap();
                    assert_close(&m, &reference, integer, &format!("{name} n={n}"));
                    let sources: Vec<u32> = (0..n as u32).rev().step_by(3).collect();
                    for (s, row) in sources.iter().zip(batch(&g, &sources)) {
                        assert_eq!(row, single_source(&g, *s));
                        assert_eq!(&row[..], m.row(*s as usize), "{name} n={n} s={s}");
                    }
                }
            }
        }
    }

    #[test]
    fn all_pairs_checks_the_budget() {
        let g = CsrGraph::from_undirected_edges(50_000, &[]);
        assert!(matches!(
            all_pairs_dijkstra(&g, 1 << 30),
            Err(crate::Error::Budget(crate::BudgetError::MatrixTooLarge {
                nodes: 50_000,
                ..
            }))
        ));
    }

    #[test]
    fn heap_pops_in_order() {
        let mut rng = Rng(5);
        let mut h = QuadHeap::default();
        let mut keys: Vec<u64> = (0..1000).map(|_| rng.below(500) as u64).collect();
        for &k in &keys {
            h.push(k);
        }
        keys.sort_unstable();
        let popped: Vec<u64> = std::iter::from_fn(|| h.pop()).collect();
        assert_eq!(popped, keys);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The nearest source's distance is the minimum over single-source runs, and the
        /// reported origin attains it.
        #[test]
        fn multi_source_is_the_minimum_of_single_sources(
            n in 1usize..60,
            edges in proptest::collection::vec((0u32..60, 0u32..60, 0.0f32..5.0), 0..150),
            sources in proptest::collection::vec(0u32..60, 0..5),
        ) {
            let edges: Vec<_> = edges.into_iter().filter(|&(u, v, _)| (u as usize) < n && (v as usize) < n).collect();
            let sources: Vec<u32> = sources.into_iter().filter(|&s| (s as usize) < n).collect();
            let g = CsrGraph::from_undirected_edges(n, &edges);
            let (d, o) = multi_source(&g, &sources);
            let singles = batch(&g, &sources);
            for v in 0..n {
                let best = singles.iter().map(|r| r[v]).fold(f32::INFINITY, f32::min);
                prop_assert!(d[v] == best || (d[v] - best).abs() <= 1e-5 * best);
                if best.is_infinite() {
                    prop_assert_eq!(o[v], u32::MAX);
                } else {
                    let via = singles[o[v] as usize][v];
                    prop_assert!((via - d[v]).abs() <= 1e-5 * via.max(1e-30));
                }
            }
        }
    }
}
