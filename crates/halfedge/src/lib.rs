//! Index-based half-edge triangle mesh.

pub mod soup;

pub use soup::PolygonSoup;
