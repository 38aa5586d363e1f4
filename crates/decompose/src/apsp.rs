//! All-pairs shortest paths: one entry point that picks Floyd–Warshall or Dijkstra.

use crate::Result;
use crate::dijkstra::all_pairs_dijkstra;
use crate::floyd_warshall::{DistanceMatrix, floyd_warshall};
use crate::graph::CsrGraph;
use crate::params::DistancePath;

/// The exact method [`DistancePath::Auto`] runs for `g`: [`DistancePath::FloydWarshall`]
/// (blocked, `O(n³)` regardless of density) or [`DistancePath::Dijkstra`] (one run per
/// node, `O(n · m log n)`: the choice for sparse graphs). Both give the same distances up
/// to f32 rounding; they differ in speed only.
///
/// Cost model: blocked Floyd–Warshall costs `n³ / R` with `R` its relaxation rate; Dijkstra
/// from every node costs about `n · n · (d + 2) · c`, with `d` the mean degree (arcs per node)
/// and `c` the time per settled node and arc. Dijkstra wins when `n > K · (d + 2)`, `K = c · R`.
///
/// `K = 205` was calibrated with `benches/distances.rs` on dual graphs of 1,000–4,000 nodes
/// (`docs/performance.md` has the table): on dual graphs (degree ≤ 3) it puts the crossover at
/// `205 × (3 + 2) ≈ 1025` nodes, and at n = 2048 the break-even degree at about 8. Random
/// expanders of the same degree favour FW a little more than the model says (their Dijkstra
/// frontier is ~n, a mesh's ~√n), but meshes are what this library decomposes. Above the
/// crossover the gap widens about linearly in n, so a wrong call near it costs little.
pub fn choose(g: &CsrGraph) -> DistancePath {
    let n = g.num_nodes() as f64;
    let mean_degree = g.num_arcs() as f64 / n.max(1.0);
    if n > CROSSOVER_PER_DEGREE * (mean_degree + 2.0) {
        DistancePath::Dijkstra
    } else {
        DistancePath::FloydWarshall
    }
}

/// `K` of the cost model in [`choose`]: nodes per unit of `mean degree + 2` at which the two
/// methods take the same time.
const CROSSOVER_PER_DEGREE: f64 = 205.0;

/// All-pairs distances of `g` by `method` (resolving [`DistancePath::Auto`] with [`choose`];
/// every method but Dijkstra's runs Floyd–Warshall), after checking that the matrix fits
/// `budget_bytes`. Returns the matrix and the method that ran. Needs non-negative, finite
/// weights.
pub fn all_pairs(
    g: &CsrGraph,
    method: DistancePath,
    budget_bytes: u64,
) -> Result<(DistanceMatrix, DistancePath)> {
    let method = match method {
        DistancePath::Auto => choose(g),
        DistancePath::Dijkstra => DistancePath::Dijkstra,
        DistancePath::FloydWarshall | DistancePath::Scalable => DistancePath::FloydWarshall,
    };
    let m = match method {
        DistancePath::Dijkstra => all_pairs_dijkstra(g, budget_bytes)?,
        _ => floyd_warshall(g, budget_bytes)?,
    };
    Ok((m, method))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::floyd_warshall::tests::{assert_close, shapes};

    #[test]
    fn every_method_gives_the_same_distances() {
        for (name, g) in shapes(100, 4, true) {
            let (fw, ran) = all_pairs(&g, DistancePath::FloydWarshall, u64::MAX).unwrap();
            assert_eq!(ran, DistancePath::FloydWarshall);
            let (dj, ran) = all_pairs(&g, DistancePath::Dijkstra, u64::MAX).unwrap();
            assert_eq!(ran, DistancePath::Dijkstra);
            let (auto, ran) = all_pairs(&g, DistancePath::Auto, u64::MAX).unwrap();
            assert_eq!(ran, choose(&g));
            assert_ne!(ran, DistancePath::Auto);
            assert_close(&fw, &dj, true, name);
            assert_close(&fw, &auto, true, name);
        }
    }

    #[test]
    fn auto_picks_dijkstra_for_dual_graphs_and_fw_for_dense_ones() {
        let path: Vec<_> = (1..3000u32).map(|i| (i - 1, i, 1.0)).collect();
        let sparse = CsrGraph::from_undirected_edges(3000, &path);
        assert_eq!(choose(&sparse), DistancePath::Dijkstra);
        let mut complete = Vec::new();
        for i in 0..300u32 {
            for j in 0..i {
                complete.push((i, j, 1.0));
            }
        }
        let dense = CsrGraph::from_undirected_edges(300, &complete);
        assert_eq!(choose(&dense), DistancePath::FloydWarshall);
    }

    #[test]
    fn budget_errors_pass_through() {
        let g = CsrGraph::from_undirected_edges(60_000, &[]);
        for method in [
            DistancePath::Auto,
            DistancePath::FloydWarshall,
            DistancePath::Dijkstra,
        ] {
            assert!(matches!(
                all_pairs(&g, method, 1 << 30),
                Err(crate::Error::Budget(
                    crate::BudgetError::MatrixTooLarge { .. }
                ))
            ));
        }
    }
}
