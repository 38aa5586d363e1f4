//! Hierarchical mesh decomposition by fuzzy clustering and minimum cuts.

pub mod error;
pub mod graph;

pub use error::{Error, Result};
