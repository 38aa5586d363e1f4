//! Errors of the decomposition library.

/// What can go wrong in `decompose`. Messages name the element and the problem.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter is out of its documented range.
    #[error("parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter's name as in `Params`.
        name: &'static str,
        /// The value given.
        value: String,
        /// What the range is.
        reason: &'static str,
    },
    /// The all-pairs distance matrix would not fit the memory budget.
    #[error(
        "the all-pairs distance matrix for {nodes} faces needs {needed_bytes} bytes \
         ({needed_gib:.2} GiB), over the memory budget of {budget_bytes} bytes ({budget_gib:.2} GiB); \
         use the scalable path or raise the budget"
    )]
    MatrixTooLarge {
        /// Number of faces (graph nodes).
        nodes: usize,
        /// `nodes² × 4` bytes.
        needed_bytes: u64,
        /// The same in GiB.
        needed_gib: f64,
        /// The budget in bytes.
        budget_bytes: u64,
        /// The same in GiB.
        budget_gib: f64,
    },
    /// Labels do not match the mesh they are meant for.
    #[error("{what}: expected {expected} labels (one per face), found {found}")]
    LabelCount {
        /// Which labelling.
        what: String,
        /// Number of faces.
        expected: usize,
        /// Number of labels.
        found: usize,
    },
    /// A `.seg` file could not be read.
    #[error("{path}: {message}")]
    SegFile {
        /// The file.
        path: String,
        /// What is wrong, with the line number where there is one.
        message: String,
    },
    /// There is nothing to decompose.
    #[error("cannot decompose an empty set of faces")]
    EmptyFaceSet,
    /// Every face is degenerate: the corners of each lie on a line or coincide.
    #[error(
        "all {faces} faces have zero area (their corners are collinear or coincide): \
         there is no surface to decompose"
    )]
    NoArea {
        /// Number of faces.
        faces: usize,
    },
    /// A binary decomposition needs two faces at least.
    #[error("a binary decomposition needs at least 2 faces, the mesh has {faces}")]
    TooFewFaces {
        /// Number of faces.
        faces: usize,
    },
    /// A face id is out of range for the mesh.
    #[error("face {face} is out of range: the mesh has {num_faces} faces")]
    FaceOutOfRange {
        /// The id given.
        face: usize,
        /// The mesh's face count.
        num_faces: usize,
    },
    /// The run was cancelled by the caller.
    #[error("cancelled")]
    Cancelled,
    /// A triangle refers to a vertex the position array does not have.
    #[error("face {face} refers to vertex {vertex}, but the mesh has {num_vertices} vertices")]
    VertexOutOfRange {
        /// The face.
        face: usize,
        /// The vertex index it holds.
        vertex: u32,
        /// Number of positions.
        num_vertices: usize,
    },
}

/// Result with the library's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
