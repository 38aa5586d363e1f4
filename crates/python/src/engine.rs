//! Every call the Python module makes into the engine (`halfedge`, `decompose`), in plain
//! Rust types: the rest of the crate converts between these and Python objects and never
//! names a library function itself, so a change of the engine's API is a change here.
//!
//! # Contracts
//!
//! - An [`Input`] is what `segment` builds from a file: the polygons as read (or as given
//!   in arrays), the half-edge mesh `Mesh::from_soup` makes of them and the repairs it made.
//!   Labels handed to or returned from Python are one per *input* polygon, in input order,
//!   exactly as the `.seg` that `segment` writes for the same input and parameters.
//! - Errors are [`Failure`]s whose text is the message the `segment` CLI prints for the same
//!   problem (without its `error: ` prefix); their kind chooses the Python exception.
//! - Nothing here touches Python: it runs with the GIL released.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use decompose::seg::Fans;
use decompose::{Params, PatchStats, Segmentation as Decomposition};
use glam::Vec3;
use halfedge::{BuildReport, Mesh, PolygonSoup};
use serde_json::{Map, Value};

/// What went wrong, by the Python exception it becomes.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// A file that does not exist (`FileNotFoundError`).
    NotFound(String),
    /// Any other refusal of the operating system (`OSError`).
    Os(String),
    /// A file that is not a usable mesh (`meshseg.MeshError`, a `ValueError`).
    Mesh(String),
    /// A value out of range, labels that do not fit, a bad array (`ValueError`).
    Value(String),
    /// A keyword of the wrong type or name (`TypeError`).
    Type(String),
    /// The caller cancelled (`KeyboardInterrupt` when it came from Ctrl-C).
    Cancelled,
}

impl Failure {
    /// The failure of reading or writing `halfedge` reported: a missing file, another I/O
    /// error, or a malformed mesh.
    fn of_mesh_io(e: halfedge::Error) -> Self {
        match &e {
            halfedge::Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
                Failure::NotFound(e.to_string())
            }
            halfedge::Error::Io { .. } => Failure::Os(e.to_string()),
            _ => Failure::Mesh(e.to_string()),
        }
    }

    /// An error of the decomposition library, prefixed with `context` (as the CLI's
    /// `anyhow` context reads: `context: error`).
    fn of_decompose(context: &str, e: decompose::Error) -> Self {
        match e {
            decompose::Error::Cancelled => Failure::Cancelled,
            decompose::Error::Labels(decompose::LabelError::SegFile { .. }) => {
                Failure::Mesh(e.to_string())
            }
            e if context.is_empty() => Failure::Value(e.to_string()),
            e => Failure::Value(format!("{context}: {e}")),
        }
    }
}

/// Result of this module.
pub type Result<T> = std::result::Result<T, Failure>;

/// A mesh as `segment` builds it: the input's polygons, the triangle mesh made of them and
/// the builder's repairs.
pub struct Input {
    /// How messages name the input: the file's path, or `<arrays>`.
    pub name: String,
    /// The file it was read from, if any.
    pub path: Option<PathBuf>,
    /// The polygons as read or given.
    pub soup: PolygonSoup,
    /// The triangle mesh built from them.
    pub mesh: Mesh,
    /// What the builder repaired.
    pub repairs: BuildReport,
    /// Seconds to read (or convert) and to build.
    pub read_seconds: f64,
    /// Seconds `Mesh::from_soup` took.
    pub build_seconds: f64,
}

impl Input {
    /// Reads and builds the mesh file `path` (every format `halfedge` reads).
    pub fn read(path: &Path) -> Result<Input> {
        let start = Instant::now();
        let soup = halfedge::io::read(path).map_err(Failure::of_mesh_io)?;
        let read_seconds = start.elapsed().as_secs_f64();
        let name = path.display().to_string();
        let mut input = Input::build(soup, &name, Failure::Mesh)?;
        input.path = Some(path.to_path_buf());
        input.read_seconds = read_seconds;
        Ok(input)
    }

    /// Builds the triangles `triangles` over `positions` (checked by the builder: finite
    /// coordinates, indices in range), converted from arrays in `convert_seconds`. A problem
    /// is a `ValueError`.
    pub fn from_triangles(
        positions: Vec<Vec3>,
        triangles: &[[u32; 3]],
        convert_seconds: f64,
    ) -> Result<Input> {
        if triangles.is_empty() {
            return Err(Failure::Value(
                "faces: the mesh has no faces (an (m, 3) array with m ≥ 1 is needed)".into(),
            ));
        }
        let soup = PolygonSoup::from_triangles(positions, triangles);
        let mut input = Input::build(soup, "<arrays>", Failure::Value)?;
        input.read_seconds = convert_seconds;
        Ok(input)
    }

    fn build(soup: PolygonSoup, name: &str, kind: fn(String) -> Failure) -> Result<Input> {
        let start = Instant::now();
        let (mesh, repairs) = Mesh::from_soup(&soup)
            .map_err(|e| kind(format!("{name}: cannot build a mesh: {e}")))?;
        Ok(Input {
            name: name.to_string(),
            path: None,
            soup,
            mesh,
            repairs,
            read_seconds: 0.0,
            build_seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// Polygons of the input.
    pub fn num_input_faces(&self) -> usize {
        self.soup.num_polygons()
    }

    /// Vertex positions of the built mesh.
    pub fn positions(&self) -> &[Vec3] {
        self.mesh.positions()
    }

    /// Triangles of the built mesh.
    pub fn triangles(&self) -> &[[u32; 3]] {
        self.mesh.triangles()
    }

    /// For each triangle of the built mesh, the input polygon it came from.
    pub fn face_source(&self) -> &[u32] {
        self.mesh.face_source()
    }

    /// The builder's repairs, by name, and whether the input was clean.
    pub fn repairs(&self) -> (Vec<(&'static str, usize)>, bool, String) {
        let r = &self.repairs;
        let counts = vec![
            ("polygons", r.polygons),
            ("triangulated_polygons", r.triangulated_polygons),
            ("degenerate_faces", r.degenerate_faces),
            ("duplicate_faces", r.duplicate_faces),
            ("zero_area_faces", r.zero_area_faces),
            ("unused_vertices", r.unused_vertices),
            ("flipped_faces", r.flipped_faces),
            ("non_orientable_edges", r.non_orientable_edges),
            ("non_manifold_edges", r.non_manifold_edges),
            ("non_manifold_vertices", r.non_manifold_vertices),
        ];
        (counts, r.is_clean(), r.summary())
    }
}

/// A keyword's value as Python gave it.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// `None`: an optional parameter switched off (`k`, `target_segments`, `proxy_faces`).
    None,
    /// A `bool`.
    Bool(bool),
    /// An `int`.
    Int(i64),
    /// A `float`.
    Float(f64),
    /// A `str` (an enum's variant, or a detail level).
    Str(String),
}

/// `segments`, as the CLI's `--segments` and the examples call it, for
/// `target_segments`.
const ALIASES: [(&str, &str); 1] = [("segments", "target_segments")];

/// The parameters' defaults as the library serialises them: one entry per field of
/// [`Params`], by its name.
fn defaults() -> Map<String, Value> {
    match serde_json::to_value(Params::default()) {
        Ok(Value::Object(map)) => map,
        // `Params` is a struct of plain fields: it always serialises to an object.
        _ => Map::new(),
    }
}

/// Every keyword `segment` takes for a parameter: the fields of [`Params`], then the
/// aliases.
pub fn param_names() -> Vec<String> {
    let mut names: Vec<String> = defaults().keys().cloned().collect();
    names.extend(ALIASES.iter().map(|(alias, _)| alias.to_string()));
    names
}

/// The defaults as JSON text, for `meshseg.default_params()`.
pub fn defaults_json() -> String {
    serde_json::to_string(&Params::default()).unwrap_or_default()
}

/// `snake_case` → `CamelCase`, the spelling of the enums' variants (`edge_midpoint` →
/// `EdgeMidpoint`; `EdgeMidpoint` stays).
fn camel(s: &str) -> String {
    s.split(['_', '-'])
        .map(|w| {
            let mut c = w.chars();
            c.next().map_or(String::new(), |f| {
                f.to_uppercase().collect::<String>() + c.as_str()
            })
        })
        .collect()
}

/// `value` as the JSON of a field whose default is `default`.
fn to_json_value(field: &str, default: &Value, value: &ParamValue) -> Result<Value> {
    Ok(match value {
        ParamValue::None => Value::Null,
        ParamValue::Bool(b) => Value::Bool(*b),
        ParamValue::Int(i) => Value::from(*i),
        ParamValue::Float(f) => match serde_json::Number::from_f64(*f) {
            Some(n) => Value::Number(n),
            None => {
                return Err(Failure::Value(format!(
                    "parameter `{field}` = {f} is invalid: must be a finite number"
                )));
            }
        },
        // An enum's variant (whose default is a capitalised name), in the library's
        // spelling or in snake case; other strings (a detail level) as they are.
        ParamValue::Str(s)
            if default
                .as_str()
                .is_some_and(|d| d.starts_with(char::is_uppercase)) =>
        {
            Value::String(camel(s))
        }
        ParamValue::Str(s) => Value::String(s.clone()),
    })
}

/// The [`Params`] of `Params::default()` with `given` set, checked by the library's own
/// [`Params::validate`]: an unknown name is a `TypeError` listing the valid ones, a value of
/// the wrong type a `TypeError`, a value out of range a `ValueError` naming the range.
pub fn params(given: &[(String, ParamValue)]) -> Result<Params> {
    let defaults = defaults();
    let mut map = defaults.clone();
    for (name, value) in given {
        let field = ALIASES
            .iter()
            .find(|(alias, _)| alias == name)
            .map_or(name.as_str(), |(_, field)| field);
        let Some(default) = defaults.get(field) else {
            return Err(Failure::Type(format!(
                "unknown parameter `{name}`; the parameters are: {}",
                param_names().join(", ")
            )));
        };
        let json = to_json_value(field, default, value)?;
        // Read alone over the defaults, so that a bad value is reported by its name.
        let mut alone = defaults.clone();
        alone.insert(field.to_string(), json.clone());
        if let Err(e) = serde_json::from_value::<Params>(Value::Object(alone)) {
            let text = format!("parameter `{name}`: {e}");
            return Err(if e.to_string().contains("invalid type") {
                Failure::Type(text)
            } else {
                Failure::Value(text)
            });
        }
        map.insert(field.to_string(), json);
    }
    let params: Params = serde_json::from_value(Value::Object(map))
        .map_err(|e| Failure::Value(format!("parameters: {e}")))?;
    params
        .validate()
        .map_err(|e| Failure::of_decompose("", e))?;
    Ok(params)
}

/// A decomposition of an [`Input`] and its labels per input polygon.
pub struct Outcome {
    /// The tree and the labels of the built triangles.
    pub decomposition: Decomposition,
    /// One label per input polygon, `0..m`: what the `.seg` holds.
    pub polygon_labels: Vec<u32>,
    /// One label per triangle of the built mesh: its polygon's.
    pub triangle_labels: Vec<u32>,
    /// Polygons without a triangle of their own, labelled by the library's rule.
    pub dropped: usize,
    /// Seconds the decomposition took.
    pub decompose_seconds: f64,
}

/// Decomposes `input` as `segment` does (same checks, same messages), cancellable through
/// `cancel`, reporting the fraction done to `progress`.
pub fn segment(
    input: &Input,
    params: &Params,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(f32),
) -> Result<Outcome> {
    let name = &input.name;
    let (mesh, repairs) = (&input.mesh, &input.repairs);
    if mesh.num_faces() == 0 && repairs.polygons > 0 {
        return Err(Failure::Value(format!(
            "{name}: no face left to decompose: all {} faces were dropped as degenerate \
             (repeated corners) or duplicate ({} degenerate, {} duplicate)",
            repairs.polygons, repairs.degenerate_faces, repairs.duplicate_faces
        )));
    }
    let start = Instant::now();
    let decomposition = decompose::segment_with(mesh, params, cancel, progress)
        .map_err(|e| Failure::of_decompose(&format!("{name}: decomposition failed"), e))?;
    if cancel.load(Ordering::Relaxed) {
        return Err(Failure::Cancelled);
    }
    let decompose_seconds = start.elapsed().as_secs_f64();
    let (polygon_labels, dropped) = polygon_labels(input, decomposition.labels.as_slice())?;
    let triangle_labels = to_triangles(input, &polygon_labels)?;
    Ok(Outcome {
        decomposition,
        polygon_labels,
        triangle_labels,
        dropped,
        decompose_seconds,
    })
}

/// One label per input polygon from one per triangle, normalised `0..m`, and how many
/// polygons had no triangle: the library's rule, the one `segment` writes `.seg` files by.
fn polygon_labels(input: &Input, triangle_labels: &[u32]) -> Result<(Vec<u32>, usize)> {
    let by_polygon = decompose::seg::polygon_labels(&input.soup, &input.mesh, triangle_labels)
        .map_err(|e| Failure::of_decompose("", e))?;
    Ok((by_polygon.labels, by_polygon.dropped))
}

/// Labels per input polygon (from Python) onto the triangles, by the library's rule; fails
/// when they are not one per input polygon.
fn to_triangles(input: &Input, labels: &[u32]) -> Result<Vec<u32>> {
    decompose::seg::triangle_labels(&input.soup, &input.mesh, labels)
        .map_err(|e| Failure::of_decompose("labels", e))
}

/// One node of the tree, in plain data.
pub struct TreeNode<'a> {
    /// Its parent.
    pub parent: Option<usize>,
    /// Its children.
    pub children: Vec<usize>,
    /// 0 for the root.
    pub depth: usize,
    /// Its triangles of the built mesh, ascending.
    pub faces: &'a [u32],
    /// The decision that split it or left it whole, as the library serialises it.
    pub decision: Value,
    /// The same in words.
    pub reason: String,
    /// The salience of its best cut, where one was measured.
    pub salience: Option<f32>,
    /// How it was split (`Components`, `Fuzzy`), `None` for a leaf.
    pub split: Option<String>,
}

/// The tree of `outcome`, node 0 the root.
pub fn tree(outcome: &Outcome) -> Vec<TreeNode<'_>> {
    outcome
        .decomposition
        .nodes
        .iter()
        .map(|n| {
            let decision = n.decision();
            let json = serde_json::to_value(decision).unwrap_or(Value::Null);
            let salience = json
                .get("salience")
                .and_then(|s| s.get("score"))
                .and_then(Value::as_f64)
                .map(|s| s as f32);
            TreeNode {
                parent: n.parent.map(|p| p.idx()),
                children: n.children().iter().map(|c| c.idx()).collect(),
                depth: n.depth,
                faces: &n.faces,
                reason: decision.describe(),
                decision: json,
                salience,
                split: n
                    .split_kind()
                    .and_then(|k| serde_json::to_value(k).ok())
                    .and_then(|v| v.as_str().map(str::to_string)),
            }
        })
        .collect()
}

/// Per label `0..m`, the patch's polygons, triangles, area and boundary length (and the
/// part of it that is cut): the library's [`decompose::patch_stats`], as `segment` writes
/// them.
pub fn patches(input: &Input, outcome: &Outcome) -> Vec<PatchStats> {
    decompose::patch_stats(
        &input.mesh,
        &outcome.triangle_labels,
        &outcome.polygon_labels,
        &outcome.decomposition.face_thickness(&input.mesh),
    )
}

/// The root's distance path (`FloydWarshall`, `Dijkstra`, `Scalable`), if there was a
/// split.
pub fn root_path(outcome: &Outcome) -> Option<String> {
    let path = outcome.decomposition.report.root_path?;
    serde_json::to_value(path)
        .ok()?
        .as_str()
        .map(str::to_string)
}

/// Faces of the proxy when the multi-resolution path ran.
pub fn proxy_faces(outcome: &Outcome) -> Option<usize> {
    outcome
        .decomposition
        .report
        .proxy
        .as_ref()
        .map(|p| p.proxy_faces)
}

/// Seconds per stage: reading (or converting), building, decomposing, and the
/// decomposition's own stages.
pub fn timings(input: &Input, outcome: &Outcome) -> Vec<(String, f64)> {
    let mut out = vec![
        ("read".to_string(), input.read_seconds),
        ("build".to_string(), input.build_seconds),
        ("decompose".to_string(), outcome.decompose_seconds),
    ];
    if let Ok(Value::Object(stages)) = serde_json::to_value(outcome.decomposition.report.timings) {
        for (k, v) in stages {
            out.push((format!("decompose_{k}"), v.as_f64().unwrap_or(0.0)));
        }
    }
    out
}

/// The segmentation as a JSON document: the input, its repairs, the parameters, what ran,
/// the labels, the tree and the patches.
pub fn to_json(input: &Input, params: &Params, outcome: &Outcome) -> String {
    let (counts, clean, summary) = input.repairs();
    let mut repairs: Map<String, Value> = counts
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.into()))
        .collect();
    repairs.insert("clean".into(), clean.into());
    repairs.insert("summary".into(), summary.into());
    let d = &outcome.decomposition;
    let tree: Vec<Value> = tree(outcome)
        .into_iter()
        .enumerate()
        .map(|(id, n)| {
            serde_json::json!({
                "id": id, "parent": n.parent, "depth": n.depth, "faces": n.faces.len(),
                "children": n.children, "split": n.split,
                "decision": n.decision, "reason": n.reason, "salience": n.salience,
            })
        })
        .collect();
    let timings: Map<String, Value> = timings(input, outcome)
        .into_iter()
        .map(|(k, v)| (k, v.into()))
        .collect();
    let doc = serde_json::json!({
        "input": input.path.as_ref().map_or(input.name.clone(), |p| p.display().to_string()),
        "input_faces": input.num_input_faces(),
        "input_vertices": input.soup.positions.len(),
        "mesh": {"triangles": input.mesh.num_faces(), "vertices": input.mesh.num_vertices()},
        "repairs": repairs,
        "dropped_polygons": outcome.dropped,
        "params": params,
        "distance_path": root_path(outcome),
        "run": d.report,
        "segments": d.segments,
        "labels": outcome.polygon_labels,
        "tree": tree,
        "patches": patches(input, outcome).iter().map(patch_json).collect::<Vec<_>>(),
        "timings": timings,
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}

/// A patch as [`to_json`] writes it: label, faces, triangles, area, boundary length and
/// mean thickness.
fn patch_json(p: &PatchStats) -> Value {
    serde_json::json!({
        "label": p.label, "faces": p.faces, "triangles": p.triangles,
        "area": p.area, "boundary_length": p.boundary_length, "thickness": p.thickness,
    })
}

/// Writes `labels` (one per input polygon) as a `.seg`, atomically; refuses to write over
/// the mesh's own file.
pub fn save_seg(input: &Input, labels: &[u32], path: &Path) -> Result<()> {
    if let Some(source) = &input.path
        && let (Ok(a), Ok(b)) = (source.canonicalize(), path.canonicalize())
        && a == b
    {
        return Err(Failure::Value(format!(
            "{}: refusing to write over an input file (choose another path)",
            path.display()
        )));
    }
    decompose::seg::write_seg(path, labels).map_err(Failure::of_mesh_io)
}

/// Reads a `.seg` file: one label per line.
pub fn read_seg(path: &Path) -> Result<Vec<u32>> {
    decompose::seg::read_seg(path).map_err(|e| match &e {
        decompose::Error::Labels(decompose::LabelError::SegFile { message, .. })
            if message.contains("No such file") || message.contains("not found") =>
        {
            Failure::NotFound(e.to_string())
        }
        _ => Failure::of_decompose("", e),
    })
}

/// The benchmark's scores of `candidate` against `references` (one label per input polygon
/// each), as `segment eval` computes them: polygons split into fans, each triangle carrying
/// its polygon's label; with several references, the mean. Returns the scores by name.
pub fn evaluate(
    soup: &PolygonSoup,
    candidate: &[u32],
    references: &[Vec<u32>],
) -> Result<Vec<(String, f64)>> {
    let fans = Fans::of(soup);
    let spread = |labels: &[u32], what: &str| {
        fans.spread(labels, what)
            .map_err(|e| Failure::of_decompose("", e))
    };
    let c = spread(candidate, "candidate")?;
    let r = references
        .iter()
        .enumerate()
        .map(|(i, l)| spread(l, &format!("reference {i}")))
        .collect::<Result<Vec<_>>>()?;
    let scores = decompose::metrics::evaluate_many(&fans.triangles, &soup.positions, &c, &r)
        .map_err(|e| Failure::of_decompose("cannot score", e))?;
    match serde_json::to_value(scores) {
        Ok(Value::Object(m)) => Ok(m
            .into_iter()
            .map(|(k, v)| (k, v.as_f64().unwrap_or(f64::NAN)))
            .collect()),
        _ => Ok(Vec::new()),
    }
}

/// A hand correction, as `segment edit` makes it.
pub enum EditOp<'a> {
    /// Split the patch holding input faces `a` and `b` between them.
    Split(u32, u32),
    /// Merge the patches: every one takes the first's label.
    Merge(&'a [u32]),
    /// Paint the input faces into `patch`, then snap within `rings` rings if given.
    Paint(&'a [u32], u32, Option<usize>),
    /// Snap every boundary onto the best cut within `rings` rings.
    Snap(usize),
}

/// The triangles of each input polygon in `faces` (checked), ascending: the library's
/// [`decompose::refine::polygon_triangles`], as `segment edit` takes them.
fn triangles_of(input: &Input, faces: &[u32]) -> Result<Vec<u32>> {
    let np = input.num_input_faces();
    decompose::refine::polygon_triangles(&input.mesh, np, faces, &input.name)
        .map_err(|e| Failure::of_decompose("", e))
}

/// The triangles of input polygon `face`; fails when the builder dropped it
/// ([`decompose::refine::polygon_seed`]).
fn seed(input: &Input, face: u32) -> Result<Vec<u32>> {
    let np = input.num_input_faces();
    decompose::refine::polygon_seed(&input.mesh, np, face, &input.name)
        .map_err(|e| Failure::of_decompose("", e))
}

/// Applies `op` to `labels` (one per input polygon); returns the new labels, one per input
/// polygon, renumbered `0..m` as `segment edit` writes them.
pub fn edit(input: &Input, labels: &[u32], op: &EditOp<'_>) -> Result<Vec<u32>> {
    use decompose::refine;
    let before = to_triangles(input, labels)?;
    let params = Params::default();
    let mesh = &input.mesh;
    let lib = |context: String| move |e| Failure::of_decompose(&context, e);
    let after = match *op {
        EditOp::Split(a, b) => {
            let (seeds_a, seeds_b) = (seed(input, a)?, seed(input, b)?);
            // The library's one rule for a split, on the input's faces, so that the message
            // names the faces as they were given.
            let pa =
                refine::split_patch(labels, &[a], &[b]).map_err(lib(format!("split {a} {b}")))?;
            refine::split(mesh, &before, pa, &seeds_a, &seeds_b, &params)
                .and_then(|e| e.applied_to(&before))
                .map_err(lib(format!("cannot split patch {pa}")))?
        }
        EditOp::Merge(patches) => refine::merge(&before, patches)
            .and_then(|e| e.applied_to(&before))
            .map_err(lib("cannot merge".into()))?,
        EditOp::Paint(faces, patch, rings) => {
            let stroke = triangles_of(input, faces)?;
            let painted = refine::paint(&before, &stroke, patch)
                .and_then(|e| e.applied_to(&before))
                .map_err(lib(format!("cannot paint into patch {patch}")))?;
            match rings {
                None => painted,
                Some(rings) => refine::snap_near(mesh, &painted, &stroke, rings, &params)
                    .and_then(|e| e.applied_to(&painted))
                    .map_err(lib("cannot snap the paint".into()))?,
            }
        }
        EditOp::Snap(rings) => refine::snap(mesh, &before, rings, &params)
            .and_then(|e| e.applied_to(&before))
            .map_err(lib("cannot snap its boundaries".into()))?,
    };
    Ok(polygon_labels(input, &after)?.0)
}

/// Runs `work` and turns a panic into an error naming it as a bug, so that a panic never
/// unwinds into Python.
pub fn guarded<T>(work: impl FnOnce() -> Result<T>) -> std::result::Result<Result<T>, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)).map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".to_string());
        format!("internal error in meshseg (please report it): {what}")
    })
}
