//! Errors of the decomposition library, one enum per concern, all wrapped by [`Error`].
//!
//! Every fallible function of `decompose` returns [`Result`], whose [`Error`] says which
//! concern failed and carries that concern's own enum; its message is the inner error's,
//! unchanged (`#[error(transparent)]`), and `?` converts each concern's error into it
//! (`From`). Messages name the element and the problem.
//!
//! - [`ParamError`] ([`Error::Params`]): a parameter out of its range. Raised by
//!   [`crate::Params::validate`], by parsing a parameter enum from its command-line name,
//!   by [`crate::refine::snap`] for its ring count and by [`crate::metrics`] for a bad
//!   face area or an empty set of references.
//! - [`BudgetError`] ([`Error::Budget`]): the all-pairs distance matrix would exceed the
//!   memory budget. Raised before allocating it, by every all-pairs path (`floyd_warshall`,
//!   `dijkstra`, `apsp`).
//! - [`LabelError`] ([`Error::Labels`]): labels that do not fit their mesh (one per face,
//!   per polygon or per fan) or their input, a `.seg` file that cannot be read, a patch no
//!   face has. Raised by [`crate::seg`], [`crate::metrics`], `band` and the operations of
//!   [`crate::refine`].
//! - [`MeshError`] ([`Error::Mesh`]): a mesh that cannot be decomposed (no faces, no
//!   area, too few faces), a face, vertex or input polygon out of range or dropped by the
//!   builder, a face given twice, lists of faces that differ in length, a proxy whose face
//!   map does not cover the mesh, a patch or proxy that did not build. Raised by
//!   `hierarchy` (decomposing), `interactive`, `band`, [`crate::metrics`], `multires`,
//!   `specks` and [`crate::refine`] (seed faces by polygon, a patch's own mesh).
//! - [`EditError`] ([`Error::Edit`]): a hand edit that cannot be made as asked: a split's
//!   seeds (empty, on both sides, in two patches, outside the patch split), a merge of no
//!   patch, no fresh label for a split's new patch, an edit applied to labels it was not
//!   made from. Raised by [`crate::refine`].
//! - [`Error::Cancelled`]: the caller's cancel flag was set during a long run
//!   (`hierarchy`, `multires`, `band`).

/// What can go wrong in `decompose`: one variant per concern, each showing its inner
/// error's message unchanged.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is out of its range.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A structure would not fit its memory budget.
    #[error(transparent)]
    Budget(#[from] BudgetError),
    /// Labels or a `.seg` file do not fit.
    #[error(transparent)]
    Labels(#[from] LabelError),
    /// The mesh, or faces named for it, cannot be used.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A hand edit cannot be made.
    #[error(transparent)]
    Edit(#[from] EditError),
    /// The run was cancelled by the caller.
    #[error("cancelled")]
    Cancelled,
}

/// A parameter is out of its documented range or names no value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ParamError {
    /// A parameter is out of its documented range.
    #[error("parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter's name as in `Params`.
        name: &'static str,
        /// The value given.
        value: String,
        /// What the range is.
        reason: String,
    },
}

/// A structure would not fit its memory budget.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BudgetError {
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
}

/// Labels, or a `.seg` file of them, do not fit the mesh or name no patch.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LabelError {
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
    /// A labelling read back does not hold one label per polygon of the input.
    #[error("{labels} labels for {polygons} input polygons (one label per face needed)")]
    PolygonLabelCount {
        /// Labels given.
        labels: usize,
        /// Polygons of the input.
        polygons: usize,
    },
    /// Labels for a fan-triangulated polygon mesh ([`crate::seg::Fans`]) are not one per
    /// polygon.
    #[error(
        "{what}: {labels} labels, but the mesh has {polygons} faces (one label per face needed)"
    )]
    FanLabelCount {
        /// Which labelling (a file's path, `candidate`, ...).
        what: String,
        /// Labels given.
        labels: usize,
        /// Polygons of the mesh.
        polygons: usize,
    },
    /// The mesh was not built from the polygons given as its input.
    #[error(
        "triangle {face} comes from polygon {polygon}, but the input has {polygons} polygons: \
         the mesh was not built from it"
    )]
    NotFromInput {
        /// The triangle.
        face: usize,
        /// Its `face_source`.
        polygon: u32,
        /// Polygons of the input.
        polygons: usize,
    },
    /// A `.seg` file could not be read.
    #[error("{path}: {message}")]
    SegFile {
        /// The file.
        path: String,
        /// What is wrong, with the line number where there is one.
        message: String,
    },
    /// A labelling names no face with this patch (label).
    #[error("patch {patch} does not exist: no face has that label")]
    PatchNotFound {
        /// The label asked for.
        patch: u32,
    },
}

/// The mesh, or faces and vertices named for it, cannot be used as given.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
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
    /// A face number given by the user is not a polygon of the input.
    #[error("face {face} is out of range: {mesh} has {polygons} faces (numbered from 0)")]
    PolygonOutOfRange {
        /// The number given.
        face: u32,
        /// How messages name the input (its path).
        mesh: String,
        /// Polygons of the input.
        polygons: usize,
    },
    /// A seed face given by the user is a polygon the builder dropped.
    #[error(
        "face {face} of {mesh} has no triangle in the mesh built from it (it repeats a \
         vertex or duplicates an earlier face): choose another face"
    )]
    DroppedPolygon {
        /// The number given.
        face: u32,
        /// How messages name the input (its path).
        mesh: String,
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

/// A hand edit (split, merge, undo) cannot be made as asked.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EditError {
    /// A split was given no seed face for one of its sides.
    #[error("the {side} seed set is empty: a split needs at least one face on each side")]
    EmptySeeds {
        /// Which side (`"first"` or `"second"`).
        side: &'static str,
    },
    /// The same face is a seed of both sides of a split.
    #[error(
        "face {face} is a seed of both sides of the split: a split needs two different faces, \
         one on each side"
    )]
    SeedOnBothSides {
        /// The face.
        face: usize,
    },
    /// A split's seeds lie in two patches: a split cuts one.
    #[error(
        "face {first} is in patch {first_patch} and face {second} in patch {second_patch}; a \
         split cuts one patch (merge or paint to move faces between patches)"
    )]
    SeedsInTwoPatches {
        /// A seed of the first side.
        first: usize,
        /// Its patch.
        first_patch: u32,
        /// A seed of the second side in another patch.
        second: usize,
        /// Its patch.
        second_patch: u32,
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
    /// A merge was given no patch.
    #[error("a merge needs at least one patch, none was given")]
    NoPatches,
    /// Every label value is in use, so a split has no fresh label for its new patch.
    #[error("label {max} is in use, so there is no fresh label for the new patch")]
    NoFreshLabel {
        /// The largest label in use.
        max: u32,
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
}

/// Result with the library's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    /// `inner`'s message is `expected`, and so is that of the [`Error`] it converts into.
    fn same_message<E: Into<Error> + std::fmt::Display>(inner: E, expected: &str) -> Error {
        assert_eq!(inner.to_string(), expected);
        let outer: Error = inner.into();
        assert_eq!(outer.to_string(), expected);
        outer
    }

    #[test]
    fn each_concern_converts_into_error_with_its_message() {
        let e = same_message(
            ParamError::InvalidParameter {
                name: "levels",
                value: "0".into(),
                reason: "must be at least 1".into(),
            },
            "parameter `levels` = 0 is invalid: must be at least 1",
        );
        assert!(matches!(
            e,
            Error::Params(ParamError::InvalidParameter { name: "levels", .. })
        ));
        // 65 536 faces: 65 536² × 4 bytes = 16 GiB, over a budget of 8 GiB.
        let e = same_message(
            BudgetError::MatrixTooLarge {
                nodes: 65_536,
                needed_bytes: 17_179_869_184,
                needed_gib: 16.0,
                budget_bytes: 8_589_934_592,
                budget_gib: 8.0,
            },
            "the all-pairs distance matrix for 65536 faces needs 17179869184 bytes (16.00 GiB), \
             over the memory budget of 8589934592 bytes (8.00 GiB); use the scalable path or \
             raise the budget",
        );
        assert!(matches!(
            e,
            Error::Budget(BudgetError::MatrixTooLarge { nodes: 65_536, .. })
        ));
        let e = same_message(
            LabelError::SegFile {
                path: "a.seg".into(),
                message: "line 3: label -1 is negative".into(),
            },
            "a.seg: line 3: label -1 is negative",
        );
        assert!(matches!(e, Error::Labels(LabelError::SegFile { .. })));
        let e = same_message(
            MeshError::FaceOutOfRange {
                face: 9,
                num_faces: 4,
            },
            "face 9 is out of range: the mesh has 4 faces",
        );
        assert!(matches!(
            e,
            Error::Mesh(MeshError::FaceOutOfRange { face: 9, .. })
        ));
        let e = same_message(
            EditError::SeedOnBothSides { face: 1 },
            "face 1 is a seed of both sides of the split: a split needs two different faces, \
             one on each side",
        );
        assert!(matches!(
            e,
            Error::Edit(EditError::SeedOnBothSides { face: 1 })
        ));
        assert_eq!(Error::Cancelled.to_string(), "cancelled");
    }

    #[test]
    fn question_mark_converts_a_concerns_error() {
        fn fails() -> Result<()> {
            Err(EditError::NoPatches)?
        }
        let e = fails().expect_err("fails");
        assert!(matches!(e, Error::Edit(EditError::NoPatches)));
        assert_eq!(
            e.to_string(),
            "a merge needs at least one patch, none was given"
        );
    }
}
