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
    /// A labelling names no face with this patch (label).
    #[error("patch {patch} does not exist: no face has that label")]
    PatchNotFound {
        /// The label asked for.
        patch: u32,
    },
    /// A split's seed face lies in another patch than the one being split.
    #[error(
        "seed face {face} has label {label}, so it is not in patch {patch}, which is being split"
    )]
    SeedOutsidePatch {
        /// The seed face.
        face: usize,
        /// Its label.
        label: u32,
        /// The patch being split.
        patch: u32,
    },
    /// The same face is a seed of both sides of a split.
    #[error("face {face} is a seed of both sides of the split")]
    SeedOnBothSides {
        /// The face.
        face: usize,
    },
    /// A split was given no seed face for one of its sides.
    #[error("the {side} seed set is empty: a split needs at least one face on each side")]
    EmptySeeds {
        /// Which side (`"first"` or `"second"`).
        side: &'static str,
    },
    /// A merge was given no patch.
    #[error("a merge needs at least one patch, none was given")]
    NoPatches,
    /// Every label value is in use, so a split has no fresh label for its new patch.
    #[error("label {max} is in use, so there is no fresh label for the new patch")]
    NoFreshLabel {
        /// The largest label in use.
        max: u32,
    },
    /// A face appears twice in a set that must hold each face once.
    #[error("face {face} appears twice in {what}")]
    DuplicateFace {
        /// The face.
        face: usize,
        /// Which set.
        what: &'static str,
    },
    /// The two lists describing one set of faces differ in length.
    #[error("{what}: {expected} entries expected (one per face), found {found}")]
    LengthMismatch {
        /// Which list.
        what: &'static str,
        /// Number of faces.
        expected: usize,
        /// Number of entries.
        found: usize,
    },
    /// An edit is applied to (or reverted on) labels it was not made from.
    #[error(
        "the edit does not fit these labels: face {face} has label {found}, the edit expects {expected}"
    )]
    StaleEdit {
        /// The first face that does not match.
        face: usize,
        /// The label the edit expects there.
        expected: u32,
        /// The label found.
        found: u32,
    },
    /// A proxy's face map does not cover the mesh.
    #[error("the proxy's face map has {found} entries, the mesh has {expected} faces")]
    ProxyFaceMap {
        /// The mesh's face count.
        expected: usize,
        /// The map's length.
        found: usize,
    },
    /// A proxy's face map points past the proxy's faces.
    #[error("face {face} maps to proxy face {proxy_face}, but the proxy has {proxy_faces} faces")]
    ProxyFaceOutOfRange {
        /// The mesh face.
        face: usize,
        /// The proxy face it maps to.
        proxy_face: usize,
        /// The proxy's face count.
        proxy_faces: usize,
    },
    /// A patch's faces did not build into a mesh of their own (for its dual graph).
    #[error("building the dual graph of patch {patch}: {source}")]
    PatchMesh {
        /// The patch.
        patch: u32,
        /// What went wrong.
        #[source]
        source: halfedge::Error,
    },
    /// Simplifying the mesh to its proxy failed.
    #[error("simplifying {faces} faces to a proxy of about {target} faces: {source}")]
    Simplify {
        /// The mesh's face count.
        faces: usize,
        /// The proxy's target face count.
        target: usize,
        /// What went wrong.
        #[source]
        source: halfedge::Error,
    },
}

/// Result with the library's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
