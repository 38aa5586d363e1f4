//! Index-based half-edge triangle mesh.
//!
//! The mesh is stored as arrays indexed by typed handles ([`VertexId`], [`HalfedgeId`],
//! [`FaceId`]) in the style of pmp-library and geometry-central. Files are read into a
//! [`PolygonSoup`], which [`Mesh::from_soup`] welds ([`weld`]), triangulates, repairs (see
//! [`build`]), connects and turns outwards ([`outward`]). Each algorithm lives in a file of its own; [`simplify()`] makes the
//! small proxy of a large mesh (quadric edge collapse) with the map from every input face
//! to the proxy face it was merged into.

pub mod build;
pub mod cut;
pub mod error;
pub mod holes;
pub mod ids;
pub mod implicit;
pub mod io;
pub mod mesh;
pub mod outward;
pub mod shapes;
pub mod simplify;
pub mod soup;
pub mod subdivide;
pub mod topology;
pub mod transform;
pub mod weld;

pub use build::{BuildOptions, BuildReport};
pub use error::{Error, Result};
pub use ids::{FaceId, HalfedgeId, VertexId};
pub use mesh::Mesh;
pub use simplify::{Simplified, simplify};
pub use soup::PolygonSoup;
pub use weld::Weld;
