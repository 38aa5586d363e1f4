//! Python objects in, Python objects out: numpy arrays of any accepted dtype and order read
//! in place (through their strides: an array is copied only into the engine's own `f32`
//! and `u32` storage, never into an intermediate array), results returned as new numpy
//! arrays, dicts and lists, and [`Failure`]s raised as the matching exceptions.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::Vec3;
use numpy::ndarray::{Array2, ArrayView2};
use numpy::{
    Element, IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyReadonlyArray1,
    PyReadonlyArray2, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::engine::{self, Failure, Input, ParamValue, TreeNode};
use crate::{MeshError, PyMesh, run};

/// The Python exception of `failure`, with its message.
pub fn error(failure: Failure) -> PyErr {
    match failure {
        Failure::NotFound(m) => PyFileNotFoundError::new_err(m),
        Failure::Os(m) => PyOSError::new_err(m),
        Failure::Mesh(m) => MeshError::new_err(m),
        Failure::Value(m) => PyValueError::new_err(m),
        Failure::Type(m) => PyTypeError::new_err(m),
        Failure::Cancelled => PyKeyboardInterrupt::new_err("cancelled"),
    }
}

/// The parameters of `segment`'s keywords (see [`engine::params`]).
pub fn params(given: Option<&Bound<'_, PyDict>>) -> PyResult<decompose::Params> {
    let mut pairs = Vec::new();
    for (key, value) in given.into_iter().flat_map(|d| d.iter()) {
        let name: String = key.extract()?;
        let value = if value.is_none() {
            ParamValue::None
        } else if value.is_instance_of::<PyBool>() {
            ParamValue::Bool(value.extract()?)
        } else if value.is_instance_of::<PyInt>() {
            ParamValue::Int(value.extract()?)
        } else if value.is_instance_of::<PyFloat>() {
            ParamValue::Float(value.extract()?)
        } else if value.is_instance_of::<PyString>() {
            ParamValue::Str(value.extract()?)
        } else if let Ok(i) = value.call_method0("__index__") {
            // numpy integers
            ParamValue::Int(i.extract()?)
        } else if let Ok(f) = value.call_method0("__float__") {
            ParamValue::Float(f.extract()?)
        } else {
            return Err(PyTypeError::new_err(format!(
                "parameter `{name}`: expected a number, a string or None, got {}",
                value.get_type().name()?
            )));
        };
        pairs.push((name, value));
    }
    engine::params(&pairs).map_err(error)
}

/// `obj` as a numpy array: itself when it is one (or a subclass, such as trimesh's
/// TrackedArray), else `numpy.asarray(obj)`.
fn as_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Ok(a.clone());
    }
    let numpy = obj.py().import("numpy")?;
    let a = numpy.call_method1("asarray", (obj,))?;
    Ok(a.cast_into::<PyUntypedArray>()?)
}

/// Checks that `a` is an `(n, 3)` array with `n ≥ 1`; returns `n`.
fn rows_of_three(a: &Bound<'_, PyUntypedArray>, what: &str, shape_name: &str) -> PyResult<usize> {
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{what} must have shape ({shape_name}, 3), got {shape:?}"
        )));
    }
    if shape[0] == 0 {
        return Err(PyValueError::new_err(format!(
            "{what} is empty: the mesh has no {what} ({shape_name} ≥ 1 needed)"
        )));
    }
    Ok(shape[0])
}

fn is<T: Element>(a: &Bound<'_, PyUntypedArray>) -> bool {
    a.dtype().is_equiv_to(&numpy::dtype::<T>(a.py()))
}

/// Each row of a (n, 3) view, in order, whatever its strides.
fn each_row<T: Copy>(view: ArrayView2<'_, T>, mut f: impl FnMut(usize, [T; 3])) {
    if let Some(flat) = view.as_slice() {
        for (i, r) in flat.chunks_exact(3).enumerate() {
            f(i, [r[0], r[1], r[2]]);
        }
    } else {
        for (i, r) in view.rows().into_iter().enumerate() {
            f(i, [r[0], r[1], r[2]]);
        }
    }
}

/// Vertex positions from an (n, 3) float32 or float64 array.
fn read_positions(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Vec3>> {
    let a = as_array(obj)?;
    let n = rows_of_three(&a, "vertices", "n")?;
    let mut out = Vec::with_capacity(n);
    if is::<f64>(&a) {
        let r: PyReadonlyArray2<'_, f64> = a.extract()?;
        each_row(r.as_array(), |_, [x, y, z]| {
            out.push(Vec3::new(x as f32, y as f32, z as f32))
        });
    } else if is::<f32>(&a) {
        let r: PyReadonlyArray2<'_, f32> = a.extract()?;
        each_row(r.as_array(), |_, [x, y, z]| out.push(Vec3::new(x, y, z)));
    } else {
        return Err(PyValueError::new_err(format!(
            "vertices must be float32 or float64, got {}",
            a.dtype().str()?
        )));
    }
    Ok(out)
}

/// Triangles of an (m, 3) integer array of type `T`, each index checked against `n`.
fn triangles_from<T: Element + Copy>(
    a: &Bound<'_, PyUntypedArray>,
    n: usize,
    to_i64: fn(T) -> i64,
) -> PyResult<Vec<[u32; 3]>> {
    let r: PyReadonlyArray2<'_, T> = a.extract()?;
    let view = r.as_array();
    let mut out = Vec::with_capacity(view.nrows());
    let mut bad: Option<(usize, i64)> = None;
    each_row(view, |i, t| {
        let t = t.map(to_i64);
        if bad.is_none()
            && let Some(&v) = t.iter().find(|&&v| v < 0 || v as u64 >= n as u64)
        {
            bad = Some((i, v));
        }
        out.push(t.map(|v| v as u32));
    });
    if let Some((i, v)) = bad {
        return Err(PyValueError::new_err(format!(
            "faces[{i}] refers to vertex {v}, but there are {n} vertices (indices 0 to {})",
            n.saturating_sub(1)
        )));
    }
    Ok(out)
}

/// Triangles from an (m, 3) int32/int64 (or unsigned) array over `n` vertices.
fn read_triangles(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<[u32; 3]>> {
    let a = as_array(obj)?;
    rows_of_three(&a, "faces", "m")?;
    if is::<i64>(&a) {
        triangles_from::<i64>(&a, n, |v| v)
    } else if is::<i32>(&a) {
        triangles_from::<i32>(&a, n, i64::from)
    } else if is::<u32>(&a) {
        triangles_from::<u32>(&a, n, i64::from)
    } else if is::<u64>(&a) {
        triangles_from::<u64>(&a, n, |v| i64::try_from(v).unwrap_or(-1))
    } else {
        Err(PyValueError::new_err(format!(
            "faces must be an integer array (int32 or int64), got {}",
            a.dtype().str()?
        )))
    }
}

/// The mesh of vertex and face arrays, built with the GIL released.
pub fn mesh_from_arrays(
    py: Python<'_>,
    vertices: &Bound<'_, PyAny>,
    faces: &Bound<'_, PyAny>,
) -> PyResult<PyMesh> {
    let start = Instant::now();
    let positions = read_positions(vertices)?;
    let triangles = read_triangles(faces, positions.len())?;
    let seconds = start.elapsed().as_secs_f64();
    let input = run::detached(py, move || {
        Input::from_triangles(positions, &triangles, seconds)
    })?;
    Ok(PyMesh {
        input: Arc::new(input),
    })
}

/// The mesh `obj` stands for: a `meshseg.Mesh`; a path (read as `load` does); vertex
/// positions with `faces`; or anything with `.vertices` and `.faces` (a trimesh.Trimesh).
pub fn as_mesh(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyMesh> {
    if let Some(faces) = faces {
        return mesh_from_arrays(py, obj, faces);
    }
    if let Ok(mesh) = obj.cast::<PyMesh>() {
        return Ok(PyMesh {
            input: mesh.get().input.clone(),
        });
    }
    if let Ok(path) = obj.extract::<PathBuf>() {
        let input = run::detached(py, move || Input::read(&path))?;
        return Ok(PyMesh {
            input: Arc::new(input),
        });
    }
    if obj.hasattr("vertices")? && obj.hasattr("faces")? {
        return mesh_from_arrays(py, &obj.getattr("vertices")?, &obj.getattr("faces")?);
    }
    Err(PyTypeError::new_err(format!(
        "expected a meshseg.Mesh, a path, vertex and face arrays, or an object with \
         .vertices and .faces (such as trimesh.Trimesh); got {}",
        obj.get_type().name()?
    )))
}

/// A labelling: a path to a `.seg` file, or a 1-D array of non-negative integers.
pub fn labelling(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<u32>> {
    if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__")? {
        let path: PathBuf = obj.extract()?;
        return engine::read_seg(&path).map_err(error);
    }
    let a = as_array(obj)?;
    let kind = a.dtype().kind();
    if a.ndim() != 1 || !(kind == b'i' || kind == b'u') {
        return Err(PyValueError::new_err(format!(
            "{what} must be a 1-D integer array (one label per face), got shape {:?} of {}",
            a.shape(),
            a.dtype().str()?
        )));
    }
    let a = if is::<i64>(&a) {
        a
    } else {
        a.call_method1("astype", ("int64",))?
            .cast_into::<PyUntypedArray>()?
    };
    let r: PyReadonlyArray1<'_, i64> = a.extract()?;
    r.as_array()
        .iter()
        .enumerate()
        .map(|(i, &l)| {
            u32::try_from(l).map_err(|_| {
                PyValueError::new_err(format!("{what}[{i}] = {l} is not a label (0 to 2³²−1)"))
            })
        })
        .collect()
}

/// One reference labelling, or a list or tuple of them.
pub fn references(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<u32>>> {
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        obj.try_iter()?
            .enumerate()
            .map(|(i, r)| labelling(&r?, &format!("reference[{i}]")))
            .collect()
    } else {
        Ok(vec![labelling(obj, "reference")?])
    }
}

/// Positions as an (n, 3) float64 array.
pub fn positions<'py>(py: Python<'py>, p: &[Vec3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = p.iter().flat_map(|v| v.to_array().map(f64::from)).collect();
    rows(py, flat)
}

/// Triangles as an (m, 3) int64 array.
pub fn triangles<'py>(py: Python<'py>, t: &[[u32; 3]]) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = t.iter().flat_map(|t| t.map(i64::from)).collect();
    rows(py, flat)
}

/// A flat vector of `3·n` values as an (n, 3) array.
fn rows<T: Element>(py: Python<'_>, flat: Vec<T>) -> Bound<'_, PyArray2<T>> {
    let n = flat.len() / 3;
    match Array2::from_shape_vec((n, 3), flat) {
        Ok(a) => a.into_pyarray(py),
        // The length is 3·n by construction.
        Err(_) => Array2::from_shape_vec((0, 3), Vec::new())
            .map(|a| a.into_pyarray(py))
            .unwrap_or_else(|_| PyArray2::zeros(py, [0, 3], false)),
    }
}

/// Indices as an int64 array.
pub fn indices<'py>(py: Python<'py>, v: &[u32]) -> Bound<'py, PyArray1<i64>> {
    v.iter()
        .map(|&x| i64::from(x))
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// Labels as an int32 array.
pub fn labels<'py>(py: Python<'py>, v: &[u32]) -> Bound<'py, PyArray1<i32>> {
    v.iter()
        .map(|&x| x as i32)
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// JSON text as Python objects (`json.loads`).
pub fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// The tree as a list of dicts.
pub fn tree<'py>(py: Python<'py>, nodes: &[TreeNode<'_>]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for (id, n) in nodes.iter().enumerate() {
        let d = PyDict::new(py);
        d.set_item("id", id)?;
        d.set_item("parent", n.parent)?;
        d.set_item("children", n.children.to_vec())?;
        d.set_item("depth", n.depth)?;
        d.set_item("faces", indices(py, n.faces))?;
        d.set_item("split", n.split.clone())?;
        d.set_item("decision", json(py, &n.decision.to_string())?)?;
        d.set_item("reason", n.reason.clone())?;
        d.set_item("salience", n.salience)?;
        list.append(d)?;
    }
    Ok(list)
}
