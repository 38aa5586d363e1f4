//! Hierarchical mesh decomposition by fuzzy clustering and minimum cuts.

pub mod apsp;
pub mod dijkstra;
pub mod error;
pub mod floyd_warshall;
pub mod graph;

pub use error::{Error, Result};
