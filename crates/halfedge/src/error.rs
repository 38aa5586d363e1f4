//! Errors of the mesh library.

use std::path::PathBuf;

/// What can go wrong reading, building or editing a mesh. Messages name the file, the
/// line or element, and the problem.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The operating system refused a read or write.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file's contents are malformed.
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The 1-based line (text formats) where the problem is, if known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The file's extension names no format we read or write.
    #[error("{}: unknown mesh format (expected .obj, .off, .ply or .stl)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The polygons do not make a usable mesh (after the documented repairs).
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A connectivity invariant does not hold (found by `Mesh::validate`).
    #[error("mesh invariant broken at {element}: {message}")]
    Invariant {
        /// The element, e.g. `halfedge 12`.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// An operation's precondition does not hold, e.g. a hole id out of range.
    #[error("{0}")]
    Precondition(String),
}

/// Result with the library's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
