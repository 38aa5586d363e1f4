//! Hierarchical mesh decomposition by fuzzy clustering and minimum cuts.

pub mod apsp;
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
pub mod params;
pub mod seg;

pub use error::{Error, Result};
pub use hierarchy::{Decomposition, decompose, decompose_with};
pub use params::{BoundaryMode, DistancePath, GeodesicMode, Params};
