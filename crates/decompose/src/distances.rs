//! Distances within one patch, exact or scalable (`docs/algorithm.md` §7).
//!
//! The exact path holds the all-pairs matrix (`n²` floats). The scalable path holds the
//! distance rows of a few farthest-point samples only (`samples × n` floats): sums of
//! distances over all faces, which the representatives' choice and refinement need, are
//! estimated by weighting each sample with the faces nearest to it (its Voronoi cell), and
//! rows from representatives are single-source Dijkstra runs.

use crate::apsp::all_pairs;
use crate::dijkstra::{Dijkstra, batch};
use crate::error::Result;
use crate::floyd_warshall::{DistanceMatrix, default_memory_budget, matrix_bytes};
use crate::graph::CsrGraph;
use crate::params::{DistancePath, Params};
use rayon::prelude::*;

/// Distances among the faces of one patch's dual graph.
pub struct PatchDistances {
    path: DistancePath,
    matrix: Option<DistanceMatrix>,
    /// Scalable path: the sample faces, their rows, and how many faces each stands for.
    samples: Vec<u32>,
    sample_rows: Vec<Vec<f32>>,
    cell_weight: Vec<f32>,
    /// Nearest sample of each face (scalable path).
    cell: Vec<u32>,
    dijkstra: Dijkstra,
    planned_bytes: u64,
}

impl PatchDistances {
    /// Prepares distances for graph `g` by the path `params.distance_path` asks for.
    pub fn new(g: &CsrGraph, params: &Params) -> Result<Self> {
        let n = g.num_nodes();
        let budget = if params.memory_budget == 0 {
            default_memory_budget()
        } else {
            params.memory_budget
        };
        let method = match params.distance_path {
            DistancePath::FloydWarshall | DistancePath::Dijkstra => Some(params.distance_path),
            DistancePath::Scalable => None,
            DistancePath::Auto => (n <= params.exact_max_faces && matrix_bytes(n) <= budget)
                .then_some(DistancePath::Auto),
        };
        if let Some(method) = method {
            let (matrix, ran) = all_pairs(g, method, budget)?;
            return Ok(PatchDistances {
                path: ran,
                planned_bytes: matrix.memory_bytes(),
                matrix: Some(matrix),
                samples: Vec::new(),
                sample_rows: Vec::new(),
                cell_weight: Vec::new(),
                cell: Vec::new(),
                dijkstra: Dijkstra::new(),
            });
        }
        let mut this = PatchDistances {
            path: DistancePath::Scalable,
            matrix: None,
            samples: Vec::new(),
            sample_rows: Vec::new(),
            cell_weight: Vec::new(),
            cell: Vec::new(),
            dijkstra: Dijkstra::new(),
            planned_bytes: 0,
        };
        this.sample(g, params.samples.min(n));
        // Rows held at once: the samples', the representatives' (k at the root, else 2), the
        // candidate pairs' faces, and a few working rows (nearest distances, sums).
        let rows = this.sample_rows.len() as u64
            + params.k.unwrap_or(2) as u64
            + params.pair_candidates as u64
            + 4;
        this.planned_bytes = rows * n as u64 * 4;
        Ok(this)
    }

    /// The path that runs.
    pub fn path(&self) -> DistancePath {
        self.path
    }

    /// Bytes this patch's distances hold at most (matrix, or sample and representative rows).
    pub fn planned_bytes(&self) -> u64 {
        self.planned_bytes
    }

    /// Farthest-point samples: each the face farthest from all before it.
    fn sample(&mut self, g: &CsrGraph, count: usize) {
        let n = g.num_nodes();
        if n == 0 || count == 0 {
            return;
        }
        let mut nearest = vec![f32::INFINITY; n];
        self.cell = vec![0; n];
        // Start from the face farthest from face 0, which lies on the patch's rim.
        let first = argmax_finite(self.dijkstra.run(g, 0)).unwrap_or(0);
        let mut next = first as u32;
        for s in 0..count {
            let row = self.dijkstra.run(g, next).to_vec();
            for (i, (&d, best)) in row.iter().zip(nearest.iter_mut()).enumerate() {
                if d < *best {
                    *best = d;
                    self.cell[i] = s as u32;
                }
            }
            self.samples.push(next);
            self.sample_rows.push(row);
            match argmax_finite(&nearest) {
                Some(f) if nearest[f] > 0.0 => next = f as u32,
                _ => break,
            }
        }
        self.cell_weight = vec![0.0; self.samples.len()];
        for &c in &self.cell {
            self.cell_weight[c as usize] += 1.0;
        }
    }

    /// `count` faces spread over the patch by farthest-point sampling, with their rows.
    pub fn spread_faces(&mut self, g: &CsrGraph, count: usize) -> (Vec<u32>, Vec<Vec<f32>>) {
        if self.matrix.is_none() {
            let m = count.min(self.samples.len());
            return (self.samples[..m].to_vec(), self.sample_rows[..m].to_vec());
        }
        let n = g.num_nodes();
        let mut faces = Vec::new();
        let mut rows: Vec<Vec<f32>> = Vec::new();
        let mut nearest = vec![f32::INFINITY; n];
        let mut next = argmax_finite(&self.row(g, 0)).unwrap_or(0) as u32;
        while faces.len() < count.min(n) {
            let row = self.row(g, next);
            for (m, &d) in nearest.iter_mut().zip(&row) {
                *m = m.min(d);
            }
            faces.push(next);
            rows.push(row);
            match argmax_finite(&nearest) {
                Some(f) if nearest[f] > 0.0 => next = f as u32,
                _ => break,
            }
        }
        (faces, rows)
    }

    /// Distances from face `f` to every face.
    pub fn row(&mut self, g: &CsrGraph, f: u32) -> Vec<f32> {
        match &self.matrix {
            Some(m) => m.row(f as usize).to_vec(),
            None => self.dijkstra.run(g, f).to_vec(),
        }
    }

    /// Rows from several faces, in parallel on the scalable path.
    pub fn rows(&mut self, g: &CsrGraph, faces: &[u32]) -> Vec<Vec<f32>> {
        match &self.matrix {
            Some(m) => faces.iter().map(|&f| m.row(f as usize).to_vec()).collect(),
            None => batch(g, faces),
        }
    }

    /// argmin over faces `f` of Σ_g weight(g) · Dist(f, g); `weights` has one entry per face.
    /// Exact on the matrix; on the scalable path each sample stands for its cell.
    pub fn weighted_argmin(&self, weights: &[f32]) -> u32 {
        let cost = self.weighted_costs(weights);
        argmin_finite(&cost).unwrap_or(0) as u32
    }

    /// Σ_g weight(g) · Dist(f, g) for every face `f` (estimated on the scalable path).
    pub fn weighted_costs(&self, weights: &[f32]) -> Vec<f64> {
        match &self.matrix {
            Some(m) => (0..m.n())
                .into_par_iter()
                .map(|f| {
                    m.row(f)
                        .iter()
                        .zip(weights)
                        .map(|(&d, &w)| (d * w) as f64)
                        .sum::<f64>()
                })
                .collect(),
            None => {
                let mut cell_w = vec![0f64; self.samples.len()];
                for (&c, &w) in self.cell.iter().zip(weights) {
                    cell_w[c as usize] += w as f64;
                }
                let n = self.cell.len();
                (0..n)
                    .into_par_iter()
                    .map(|f| {
                        self.sample_rows
                            .iter()
                            .zip(&cell_w)
                            .map(|(row, &w)| row[f] as f64 * w)
                            .sum::<f64>()
                    })
                    .collect()
            }
        }
    }

    /// The face with the least sum of distances to all faces.
    pub fn central(&self) -> u32 {
        let n = match &self.matrix {
            Some(m) => m.n(),
            None => self.cell.len(),
        };
        self.weighted_argmin(&vec![1.0; n])
    }

    /// Two faces (nearly) farthest apart: exact on the matrix, a double sweep otherwise.
    pub fn farthest_pair(&mut self, g: &CsrGraph) -> (u32, u32) {
        if let Some(m) = &self.matrix {
            let best = (0..m.n())
                .into_par_iter()
                .map(|i| {
                    let j = argmax_finite(m.row(i)).unwrap_or(i);
                    (m.get(i, j), i, j)
                })
                .reduce(
                    || (f32::NEG_INFINITY, 0, 0),
                    |a, b| {
                        if b.0 > a.0 || (b.0 == a.0 && (b.1, b.2) < (a.1, a.2)) {
                            b
                        } else {
                            a
                        }
                    },
                );
            return (best.1 as u32, best.2 as u32);
        }
        let start = self.samples.first().copied().unwrap_or(0);
        let a = argmax_finite(self.dijkstra.run(g, start)).unwrap_or(0) as u32;
        let b = argmax_finite(self.dijkstra.run(g, a)).unwrap_or(0) as u32;
        (a, b)
    }
}

/// Index of the largest finite entry (first on ties).
pub(crate) fn argmax_finite(values: &[f32]) -> Option<usize> {
    let mut best: Option<(usize, f32)> = None;
    for (i, &v) in values.iter().enumerate() {
        if v.is_finite() && best.is_none_or(|(_, b)| v > b) {
            best = Some((i, v));
        }
    }
    best.map(|(i, _)| i)
}

/// Index of the smallest finite entry (first on ties).
pub(crate) fn argmin_finite(values: &[f64]) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, &v) in values.iter().enumerate() {
        if v.is_finite() && best.is_none_or(|(_, b)| v < b) {
            best = Some((i, v));
        }
    }
    best.map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path_graph(n: usize) -> CsrGraph {
        let edges: Vec<_> = (0..n as u32 - 1).map(|i| (i, i + 1, 1.0)).collect();
        CsrGraph::from_undirected_edges(n, &edges)
    }

    #[test]
    fn exact_and_scalable_agree_on_a_path() {
        let g = path_graph(101);
        let exact = PatchDistances::new(&g, &Params::default()).expect("exact");
        assert_ne!(exact.path(), DistancePath::Scalable);
        let mut scalable = PatchDistances::new(
            &g,
            &Params {
                distance_path: DistancePath::Scalable,
                samples: 11,
                ..Default::default()
            },
        )
        .expect("scalable");
        assert_eq!(scalable.path(), DistancePath::Scalable);
        // The centre of a path minimises the distance sum; samples every 10 faces find it.
        assert_eq!(exact.central(), 50);
        assert!((scalable.central() as i64 - 50).abs() <= 5);
        let mut exact = exact;
        let (a, b) = exact.farthest_pair(&g);
        assert_eq!((a.min(b), a.max(b)), (0, 100));
        let (a, b) = scalable.farthest_pair(&g);
        assert_eq!((a.min(b), a.max(b)), (0, 100));
        assert_eq!(scalable.row(&g, 3)[10], 7.0);
    }
}
