//! Hierarchical mesh decomposition by fuzzy clustering and minimum cuts.

pub mod graph;
