//! Compressed sparse row (CSR) weighted graph: the storage of the dual graph and the
//! input of every shortest-path routine.

/// An undirected weighted graph in CSR form. Every undirected arc `{u, v}` is stored
/// twice, once in the row of `u` and once in the row of `v`, with the same weight.
///
/// Row `u` is `targets[offsets[u]..offsets[u + 1]]` with weights at the same positions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CsrGraph {
    /// `num_nodes + 1` row starts into `targets` / `weights`.
    pub offsets: Vec<u32>,
    /// Neighbour of each stored arc.
    pub targets: Vec<u32>,
    /// Non-negative, finite length of each stored arc.
    pub weights: Vec<f32>,
}

impl CsrGraph {
    /// Number of nodes.
    pub fn num_nodes(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Number of stored (directed) arcs: twice the number of undirected arcs.
    pub fn num_arcs(&self) -> usize {
        self.targets.len()
    }

    /// The neighbours of `u` and the lengths of the arcs to them.
    #[inline]
    pub fn neighbours(&self, u: usize) -> impl Iterator<Item = (usize, f32)> + '_ {
        let (s, e) = (self.offsets[u] as usize, self.offsets[u + 1] as usize);
        self.targets[s..e]
            .iter()
            .zip(&self.weights[s..e])
            .map(|(&t, &w)| (t as usize, w))
    }

    /// Builds a graph from undirected edges `(u, v, w)`; each becomes two stored arcs.
    /// Self-loops are dropped. Needs every endpoint `< num_nodes`.
    pub fn from_undirected_edges(num_nodes: usize, edges: &[(u32, u32, f32)]) -> Self {
        let mut degree = vec![0u32; num_nodes + 1];
        for &(u, v, _) in edges {
            if u != v {
                degree[u as usize] += 1;
                degree[v as usize] += 1;
            }
        }
        let mut offsets = vec![0u32; num_nodes + 1];
        for i in 0..num_nodes {
            offsets[i + 1] = offsets[i] + degree[i];
        }
        let m = offsets[num_nodes] as usize;
        let mut targets = vec![0u32; m];
        let mut weights = vec![0f32; m];
        let mut fill: Vec<u32> = offsets[..num_nodes].to_vec();
        for &(u, v, w) in edges {
            if u == v {
                continue;
            }
            for (a, b) in [(u, v), (v, u)] {
                let slot = fill[a as usize] as usize;
                targets[slot] = b;
                weights[slot] = w;
                fill[a as usize] += 1;
            }
        }
        CsrGraph {
            offsets,
            targets,
            weights,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undirected_edges_are_stored_both_ways() {
        let g = CsrGraph::from_undirected_edges(3, &[(0, 1, 2.0), (1, 2, 3.0), (2, 2, 9.0)]);
        assert_eq!(g.num_nodes(), 3);
        assert_eq!(g.num_arcs(), 4);
        let n1: Vec<_> = g.neighbours(1).collect();
        assert_eq!(n1, vec![(0, 2.0), (2, 3.0)]);
        assert_eq!(g.neighbours(0).collect::<Vec<_>>(), vec![(1, 2.0)]);
    }
}
