//! meshseg for Python: the extension module `meshseg._meshseg`, which the package
//! `meshseg` (python/meshseg) wraps. See the README's "Python" section.
//!
//! The module is three layers:
//! - [`engine`]: every call into `halfedge` and `decompose`, in plain Rust types;
//! - [`convert`]: numpy arrays and Python objects in, numpy arrays and dicts out;
//! - [`run`]: the engine's work with the GIL released, on a worker thread, while the
//!   calling thread relays progress to Python and watches for Ctrl-C;
//!
//! and the classes and functions below, which Python sees.

mod convert;
mod engine;
mod run;

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use engine::{EditOp, Input, Outcome};

pyo3::create_exception!(
    _meshseg,
    MeshError,
    PyValueError,
    "A mesh file that cannot be read or built into a mesh (a ValueError)."
);
pyo3::create_exception!(
    _meshseg,
    InternalError,
    PyRuntimeError,
    "A bug in meshseg (a panic in its Rust code), raised instead of crashing the interpreter."
);

/// A triangle mesh as `segment` builds it from a file or from arrays: the input polygons
/// triangulated and repaired. `vertices` and `faces` are the built mesh; `face_source` maps
/// each of its triangles to the input polygon it came from; labels are per input polygon.
#[pyclass(module = "meshseg", frozen, name = "Mesh")]
pub struct PyMesh {
    input: Arc<Input>,
}

#[pymethods]
impl PyMesh {
    /// Mesh(vertices, faces): the mesh of an (n, 3) float32/float64 array of vertex
    /// positions and an (m, 3) int32/int64 array of triangles (C- or F-ordered).
    #[new]
    fn new(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        convert::mesh_from_arrays(py, vertices, faces)
    }

    /// Vertex positions of the built mesh, (n, 3) float64.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::positions(py, self.input.positions())
    }

    /// Triangles of the built mesh, (m, 3) int64 vertex indices.
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        convert::triangles(py, self.input.triangles())
    }

    /// For each triangle of `faces`, the input polygon it came from, (m,) int64.
    #[getter]
    fn face_source<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        convert::indices(py, self.input.face_source())
    }

    /// Polygons of the input (file or arrays): the length of every labelling.
    #[getter]
    fn n_input_faces(&self) -> usize {
        self.input.num_input_faces()
    }

    /// What the builder repaired: counts by kind, `clean` and a one-line `summary`.
    #[getter]
    fn repairs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (counts, clean, summary) = self.input.repairs();
        let d = PyDict::new(py);
        for (k, v) in counts {
            d.set_item(k, v)?;
        }
        d.set_item("clean", clean)?;
        d.set_item("summary", summary)?;
        Ok(d)
    }

    /// The file it was read from, or None for arrays.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.input.path.clone()
    }

    /// Seconds to read the file (or convert the arrays) and to build the mesh.
    #[getter]
    fn timings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("read", self.input.read_seconds)?;
        d.set_item("build", self.input.build_seconds)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "meshseg.Mesh({}: {} vertices, {} triangles from {} input faces, {})",
            self.input.name,
            self.input.positions().len(),
            self.input.triangles().len(),
            self.input.num_input_faces(),
            self.input.repairs().2
        )
    }
}

/// The result of `segment`: labels per input face, the hierarchy, the patches, and what ran.
#[pyclass(module = "meshseg", frozen, name = "Segmentation")]
pub struct PySegmentation {
    input: Arc<Input>,
    params: decompose::Params,
    outcome: Outcome,
}

#[pymethods]
impl PySegmentation {
    /// One label per input face, (n_input_faces,) int32, `0..segments`: the labels the
    /// `segment` CLI writes to NAME.seg for the same input and options.
    #[getter]
    fn labels<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i32>> {
        convert::labels(py, &self.outcome.polygon_labels)
    }

    /// One label per triangle of `mesh.faces`, (m,) int32: its input face's.
    #[getter]
    fn triangle_labels<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i32>> {
        convert::labels(py, &self.outcome.triangle_labels)
    }

    /// Number of segments.
    #[getter]
    fn segments(&self) -> usize {
        self.outcome
            .polygon_labels
            .iter()
            .max()
            .map_or(0, |&m| m as usize + 1)
    }

    /// The mesh it segments.
    #[getter]
    fn mesh(&self) -> PyMesh {
        PyMesh {
            input: self.input.clone(),
        }
    }

    /// The hierarchy, node 0 the root: per node `id`, `parent`, `children`, `depth`,
    /// `faces` (its triangles of `mesh.faces`, int64), `split` (None for a leaf), `decision` (the
    /// figures that decided), `reason` (the same in words) and `salience` (of its best cut,
    /// None where none was measured).
    #[getter]
    fn tree<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        convert::tree(py, &engine::tree(&self.outcome))
    }

    /// Per patch (by label): `label`, `faces` (input faces), `triangles`, `area`,
    /// `boundary_length` (cuts and open edges) and `thickness` (the area-weighted mean shape
    /// diameter), in the input's units.
    #[getter]
    fn patches<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for p in engine::patches(&self.input, &self.outcome) {
            let d = PyDict::new(py);
            d.set_item("label", p.label)?;
            d.set_item("faces", p.faces)?;
            d.set_item("triangles", p.triangles)?;
            d.set_item("area", p.area)?;
            d.set_item("boundary_length", p.boundary_length)?;
            d.set_item("thickness", p.thickness)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The distance computation of the root's split: "FloydWarshall", "Dijkstra" or
    /// "Scalable"; None when the mesh was not split.
    #[getter]
    fn path(&self) -> Option<String> {
        engine::root_path(&self.outcome)
    }

    /// Faces of the simplified proxy when the multi-resolution path ran, else None.
    #[getter]
    fn proxy_faces(&self) -> Option<usize> {
        engine::proxy_faces(&self.outcome)
    }

    /// Seconds per stage: read (or array conversion), build, decompose, and the
    /// decomposition's own stages (decompose_dual_graph, decompose_distances, …).
    #[getter]
    fn timings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in engine::timings(&self.input, &self.outcome) {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The parameters it ran with, by name.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.params).unwrap_or_default();
        convert::json(py, &text)
    }

    /// The whole result as a JSON document (input, repairs, parameters, run report,
    /// labels, tree, patches, timings).
    fn to_json(&self) -> String {
        engine::to_json(&self.input, &self.params, &self.outcome)
    }

    /// Writes the labels as a `.seg` file (one label per line, per input face), atomically.
    fn save_seg(&self, path: PathBuf) -> PyResult<()> {
        engine::save_seg(&self.input, &self.outcome.polygon_labels, &path).map_err(convert::error)
    }

    fn __repr__(&self) -> String {
        format!(
            "meshseg.Segmentation({} segments of {} input faces of {})",
            self.segments(),
            self.input.num_input_faces(),
            self.input.name
        )
    }
}

/// load(path) -> Mesh: reads and builds a mesh file (.obj, .off, .ply, .stl) as `segment`
/// does. Raises FileNotFoundError, or meshseg.MeshError when the file is not a usable mesh.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyMesh> {
    let input = run::detached(py, move || Input::read(&path))?;
    Ok(PyMesh {
        input: Arc::new(input),
    })
}

/// _segment(mesh, faces=None, *, progress=None, **params) -> Segmentation. The package's
/// `meshseg.segment` wraps it (adding `progress=True`).
#[pyfunction]
#[pyo3(signature = (mesh, faces=None, *, progress=None, **params))]
fn _segment(
    py: Python<'_>,
    mesh: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    progress: Option<Bound<'_, PyAny>>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<PySegmentation> {
    let params = convert::params(params)?;
    let input = convert::as_mesh(py, mesh, faces)?.input;
    let work_input = input.clone();
    let work_params = params.clone();
    let outcome = run::cancellable(py, progress, move |cancel, report| {
        engine::segment(&work_input, &work_params, cancel, report)
    })?;
    Ok(PySegmentation {
        input,
        params,
        outcome,
    })
}

/// parameters() -> dict: every keyword `segment` takes, with its default (names as in the
/// library's `Params`; `segments` is an alias of `target_segments`).
#[pyfunction]
fn parameters(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    convert::json(py, &engine::defaults_json())
}

/// read_seg(path) -> ndarray: the labels of a `.seg` file, (n,) int32.
#[pyfunction]
fn read_seg(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyArray1<i32>>> {
    let labels = engine::read_seg(&path).map_err(convert::error)?;
    Ok(convert::labels(py, &labels))
}

/// evaluate(labels, reference, mesh) -> dict: the Princeton Segmentation Benchmark's scores
/// of `labels` against `reference` (or the mean over a list of references), as
/// `segment eval MESH CANDIDATE.seg REFERENCE.seg...` computes them: rand_index_error,
/// hamming_distance, hamming_rm, hamming_rf, gce, lce, cut_discrepancy. Labels are arrays
/// (one per input face) or paths to `.seg` files; `mesh` is a Mesh or a path.
#[pyfunction]
fn evaluate<'py>(
    py: Python<'py>,
    labels: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    mesh: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let input = convert::as_mesh(py, mesh, None)?.input;
    let candidate = convert::labelling(labels, "labels")?;
    let references = convert::references(reference)?;
    let scores = run::detached(py, move || {
        engine::evaluate(&input.soup, &candidate, &references)
    })?;
    let d = PyDict::new(py);
    for (k, v) in scores {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// Runs one hand correction with the GIL released and returns the new labels.
fn edited<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    labels: &Bound<'py, PyAny>,
    op: impl FnOnce(&Input, &[u32]) -> engine::Result<Vec<u32>> + Send,
) -> PyResult<Bound<'py, PyArray1<i32>>> {
    let input = convert::as_mesh(py, mesh, None)?.input;
    let labels = convert::labelling(labels, "labels")?;
    let after = run::detached(py, move || op(&input, &labels))?;
    Ok(convert::labels(py, &after))
}

/// split(mesh, labels, a, b) -> ndarray: splits the patch holding input faces `a` and `b`
/// along the minimum cut between them, as `segment edit --split A B` (labels renumbered
/// 0..m in order of first appearance, one per input face).
#[pyfunction]
fn split<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    labels: &Bound<'py, PyAny>,
    a: u32,
    b: u32,
) -> PyResult<Bound<'py, PyArray1<i32>>> {
    edited(py, mesh, labels, move |i, l| {
        engine::edit(i, l, &EditOp::Split(a, b))
    })
}

/// merge(mesh, labels, patches) -> ndarray: every listed patch takes the first's label, as
/// `segment edit --merge P...`.
#[pyfunction]
fn merge<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    labels: &Bound<'py, PyAny>,
    patches: Vec<u32>,
) -> PyResult<Bound<'py, PyArray1<i32>>> {
    edited(py, mesh, labels, move |i, l| {
        engine::edit(i, l, &EditOp::Merge(&patches))
    })
}

/// paint(mesh, labels, faces, patch, *, snap=None) -> ndarray: the input faces `faces` take
/// label `patch`, then, with `snap=R`, the boundaries near them move onto the crease within
/// R rings, as `segment edit --paint F... --label P [--snap R]`.
#[pyfunction]
#[pyo3(signature = (mesh, labels, faces, patch, *, snap=None))]
fn paint<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    labels: &Bound<'py, PyAny>,
    faces: Vec<u32>,
    patch: u32,
    snap: Option<usize>,
) -> PyResult<Bound<'py, PyArray1<i32>>> {
    edited(py, mesh, labels, move |i, l| {
        engine::edit(i, l, &EditOp::Paint(&faces, patch, snap))
    })
}

/// snap(mesh, labels, rings) -> ndarray: every boundary moves onto the minimum cut within
/// `rings` rings of it, as `segment edit --snap R`.
#[pyfunction]
fn snap<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    labels: &Bound<'py, PyAny>,
    rings: usize,
) -> PyResult<Bound<'py, PyArray1<i32>>> {
    edited(py, mesh, labels, move |i, l| {
        engine::edit(i, l, &EditOp::Snap(rings))
    })
}

/// _panic(message): panics in Rust on the worker thread, for the tests that check a panic
/// becomes meshseg.InternalError.
#[pyfunction]
fn _panic(py: Python<'_>, message: String) -> PyResult<()> {
    run::detached(py, move || -> engine::Result<()> { panic!("{message}") })
}

/// The module: classes, functions and exceptions.
#[pymodule]
fn _meshseg(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyMesh>()?;
    m.add_class::<PySegmentation>()?;
    m.add("MeshError", py.get_type::<MeshError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(_segment, m)?)?;
    m.add_function(wrap_pyfunction!(parameters, m)?)?;
    m.add_function(wrap_pyfunction!(read_seg, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(split, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(paint, m)?)?;
    m.add_function(wrap_pyfunction!(snap, m)?)?;
    m.add_function(wrap_pyfunction!(_panic, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
