//! What `segment` reports for one input: its line of the summary table and the tree of
//! decisions under it (stdout), its entry of the `--json` list, and the schema of the
//! `NAME.json` document written beside its outputs. Run and write steps live in
//! [`super::run`] and [`super::outputs`]; this module only words and shapes what they found.
//!
//! The documents' keys are written sorted ([`sorted_json`]), so that two runs diff cleanly.

use std::path::{Path, PathBuf};

use anyhow::Result;
use decompose::{
    Decision, DistancePath, Naming, NodeId, Params, PatchStats, RunReport,
    Segmentation as Decomposition, SplitKind, Timings,
};
use serde::Serialize;

use super::info::Repairs;
use super::run::Loaded;
use crate::export::Segmentation;
use crate::words::count;

/// What one input gave: the line for the table, the record for `--json`, and what the
/// user should know although it succeeded (for stderr).
pub(super) struct Finished {
    /// The input's line of the summary table.
    pub(super) line: String,
    /// The tree's decisions, printed under the line unless `--brief`.
    pub(super) tree: Vec<String>,
    /// Its entry of the `--json` list.
    pub(super) record: InputRecord,
    /// What went wrong without failing the input.
    pub(super) warnings: Vec<String>,
}

/// What writing an input's outputs gave, for its report.
pub(super) struct Written {
    /// How the root's k came about.
    pub(super) k: KChoice,
    /// Segments written.
    pub(super) segments: usize,
    /// The final paths of every file written.
    pub(super) outputs: Vec<PathBuf>,
    /// What went wrong without failing the input.
    pub(super) warnings: Vec<String>,
}

impl Finished {
    /// The report of `loaded`, decomposed into `d` under `params` and written into `dir`
    /// as `written` says, `seconds` after it started: the line, the tree, the record, and
    /// the warnings (with a segment count that could not be reached).
    pub(super) fn new(
        loaded: &Loaded<'_>,
        dir: &Path,
        params: &Params,
        d: &Decomposition,
        written: Written,
        seconds: f64,
    ) -> Finished {
        let input = loaded.input;
        let mut warnings = written.warnings;
        warnings.extend(shortfall(params, d).map(|why| {
            format!(
                "{}: asked for {}, {why}",
                input.display(),
                count(params.target_segments.unwrap_or_default(), "segment")
            )
        }));
        let k = written.k;
        // How the count came about: the detail in automatic mode, where every split is
        // binary, the root's k otherwise.
        let how = match k.mode {
            "automatic" => format!("automatic, detail {}", params.detail),
            mode => format!("root k = {}, {mode}", k.k),
        };
        let line = format!(
            "{}: {}, {} ({how}){}, {} path{}, {seconds:.2} s -> {}",
            input.display(),
            count(loaded.soup.num_polygons(), "face"),
            count(written.segments, "segment"),
            speck_clause(d),
            path_name(d),
            proxy_clause(d),
            dir.display()
        );
        let record = InputRecord::Done {
            input: input.to_path_buf(),
            ok: true,
            out_dir: dir.to_path_buf(),
            faces: loaded.soup.num_polygons(),
            segments: written.segments,
            k,
            distance_path: path_name(d),
            outputs: written.outputs,
            seconds,
        };
        Finished {
            line,
            tree: decision_lines(d),
            record,
            warnings,
        }
    }
}

/// One input's entry in the `--json` list on stdout.
#[derive(Serialize)]
#[serde(untagged)]
pub(super) enum InputRecord {
    /// Decomposed and written.
    Done {
        input: PathBuf,
        ok: bool,
        out_dir: PathBuf,
        faces: usize,
        segments: usize,
        k: KChoice,
        distance_path: String,
        outputs: Vec<PathBuf>,
        seconds: f64,
    },
    /// Failed, or not run because the run was cancelled first.
    Failed {
        input: PathBuf,
        ok: bool,
        error: String,
    },
}

impl InputRecord {
    /// The record of an input that failed, or was not run.
    pub(super) fn failed(input: &Path, error: String) -> Self {
        InputRecord::Failed {
            input: input.to_path_buf(),
            ok: false,
            error,
        }
    }
}

/// JSON text of `value` with every object's keys in alphabetical order (through
/// [`serde_json::Value`], whose maps are sorted), as the documents have always been written.
pub(super) fn sorted_json(value: &impl Serialize) -> Result<String> {
    Ok(serde_json::to_string_pretty(&serde_json::to_value(value)?)?)
}

pub(super) fn path_name(d: &Decomposition) -> String {
    match d.report.root_path {
        Some(p) => p.words().to_string(),
        None => "no distance".to_string(),
    }
}

/// ", N specks attached to the nearest part" when the mesh had specks, for the summary line.
pub(super) fn speck_clause(d: &Decomposition) -> String {
    match d.report.specks {
        0 => String::new(),
        n => format!(", {} attached to the nearest part", count(n, "speck")),
    }
}

/// ", on a proxy of N faces" when the multi-resolution path ran, for the summary line.
pub(super) fn proxy_clause(d: &Decomposition) -> String {
    d.report.proxy.as_ref().map_or(String::new(), |p| {
        format!(
            " on a proxy of {} faces, boundaries refined at full resolution",
            p.proxy_faces
        )
    })
}

/// The tree of `d` as indented lines, one a node: its faces and why it was split or left
/// whole.
pub(super) fn decision_lines(d: &Decomposition) -> Vec<String> {
    let mut lines = Vec::new();
    let mut stack = vec![NodeId::ROOT];
    while let Some(id) = stack.pop() {
        let Some(node) = d.node(id) else {
            continue;
        };
        lines.push(format!(
            "  {}{} faces: {}",
            "  ".repeat(node.depth),
            node.faces.len(),
            node.decision().describe()
        ));
        stack.extend(node.children().iter().rev());
    }
    lines
}

/// How the root's k was chosen, with the G(k) curve it was read from.
#[derive(Clone, Debug, Serialize)]
pub(super) struct KChoice {
    /// Patches of the root split.
    pub(super) k: usize,
    /// `none`, `components`, `fixed`, `target` or `automatic`.
    pub(super) mode: &'static str,
    /// Why, in words naming the options.
    reason: String,
    g_curve: Vec<GPoint>,
}

/// One point of the G(k) curve.
#[derive(Clone, Debug, Serialize)]
pub(super) struct GPoint {
    k: usize,
    g: f32,
}

impl KChoice {
    /// How the root's k of `d` came about under `params`.
    fn new(params: &Params, d: &Decomposition) -> Self {
        let root = d.root();
        let g_curve = root
            .split()
            .map_or(&[][..], |s| &s.g_curve)
            .iter()
            .enumerate()
            .map(|(i, &g)| GPoint { k: i + 2, g })
            .collect();
        let (mode, reason) = match root.split_kind() {
            None => (
                "none",
                match root.leaf() {
                    Some(stop) => format!(
                        "the mesh was not split: it {}",
                        stop.clause(Naming::Options(params))
                    ),
                    None => "the mesh was not split".to_string(),
                },
            ),
            Some(SplitKind::Components) => (
                "components",
                format!(
                    "the mesh has {} connected components; each is decomposed on its own",
                    root.k()
                ),
            ),
            Some(SplitKind::Fuzzy) => match (params.k, params.target_segments) {
                (Some(k), _) => ("fixed", format!("--k {k}")),
                (None, Some(t)) => (
                    "target",
                    format!(
                        "--segments {t}: binary splits, each the best of --pair-candidates {} \
                     representative pairs by normalised cut, largest patch first, until {t} segments{}",
                        params.pair_candidates,
                        shortfall(params, d).map_or(String::new(), |why| format!("; {why}"))
                    ),
                ),
                (None, None) => ("automatic", root.decision().describe()),
            },
        };
        KChoice {
            k: root.k(),
            mode,
            reason,
            g_curve,
        }
    }
}

/// With `--segments N`, when the tree ran out of patches to split before N: how many
/// segments there are and why each leaf stopped, e.g. `stopped at 85: no patch can be split
/// further, each has fewer than --min-faces 60 faces`.
pub(super) fn shortfall(params: &Params, d: &Decomposition) -> Option<String> {
    let target = params.target_segments?;
    if d.segments >= target {
        return None;
    }
    // Listed in the order of LeafDecision's variants, not of the leaves, so that two trees
    // stopped for the same reasons read the same.
    let mut counts: Vec<(u8, String, usize)> = Vec::new();
    for leaf in d.leaves() {
        let Some(stop) = d[leaf].leaf() else {
            continue;
        };
        let clause = stop.clause(Naming::Options(params));
        match counts.iter_mut().find(|(_, c, _)| *c == clause) {
            Some((_, _, n)) => *n += 1,
            None => counts.push((stop.rank(), clause, 1)),
        }
    }
    counts.sort_by_key(|(rank, _, _)| *rank);
    let why = match counts.as_slice() {
        [] => String::new(),
        [(_, clause, _)] => format!(", each {clause}"),
        several => {
            let each: Vec<String> = several
                .iter()
                .map(|(_, clause, n)| format!("{clause} ({n})"))
                .collect();
            format!(", each {}", each.join(" or "))
        }
    };
    Some(format!(
        "stopped at {}: no patch can be split further{why}",
        d.segments
    ))
}

/// The `NAME.json` document of one input (its keys are written sorted, see
/// [`sorted_json`]).
#[derive(Serialize)]
pub(super) struct Document<'a> {
    input: &'a Path,
    input_faces: usize,
    input_vertices: usize,
    mesh: MeshSummary,
    repairs: Repairs,
    dropped_polygons: DroppedPolygons,
    params: &'a Params,
    distance_path: Option<DistancePath>,
    run: &'a RunReport,
    pub(super) k: KChoice,
    segments: usize,
    labels: usize,
    levels: Vec<Level>,
    tree: Vec<TreeNode<'a>>,
    patches: &'a [PatchStats],
    timings: RunTimings,
    peak_distance_bytes: u64,
    outputs: &'a [PathBuf],
}

/// The built mesh's counts and bounds.
#[derive(Serialize)]
pub(super) struct MeshSummary {
    triangles: usize,
    vertices: usize,
    edges: usize,
    bounding_box: BoundingBox,
}

#[derive(Serialize)]
pub(super) struct BoundingBox {
    min: [serde_json::Value; 3],
    max: [serde_json::Value; 3],
}

/// How many polygons had no triangle of their own, and the rule that labelled them.
#[derive(Serialize)]
pub(super) struct DroppedPolygons {
    count: usize,
    rule: &'static str,
}

/// The tree's nodes at one depth.
#[derive(Serialize)]
pub(super) struct Level {
    depth: usize,
    nodes: usize,
    leaves: usize,
    faces: usize,
}

/// One node of the tree.
#[derive(Serialize)]
pub(super) struct TreeNode<'a> {
    id: NodeId,
    parent: Option<NodeId>,
    depth: usize,
    faces: usize,
    split: Option<SplitKind>,
    k: usize,
    children: &'a [NodeId],
    representatives: &'a [u32],
    g_curve: &'a [f32],
    cut_cost: f64,
    fuzzy_faces: usize,
    diameter_ratio: f32,
    angle_spread: f32,
    distance_path: Option<DistancePath>,
    /// Why it was split or left whole, with the figures that decided.
    decision: Decision,
    /// The same in words ("kept: concave cut, salience 0.71 ≥ 0.625").
    reason: String,
}

/// Seconds each stage of one input took.
#[derive(Serialize)]
pub(super) struct RunTimings {
    pub(super) read: f64,
    pub(super) build: f64,
    pub(super) decompose: f64,
    pub(super) decompose_stages: Timings,
    pub(super) outputs: f64,
    pub(super) png: Option<f64>,
    pub(super) total: f64,
}

impl<'a> Document<'a> {
    /// The document of `loaded`, decomposed into `d` and written to `written`.
    pub(super) fn new(
        loaded: &'a Loaded<'a>,
        params: &'a Params,
        d: &'a Decomposition,
        segmentation: &Segmentation<'_>,
        stats: &'a [PatchStats],
        written: &'a [PathBuf],
        timings: RunTimings,
    ) -> Self {
        let tree = d
            .iter_nodes()
            .map(|(id, n)| {
                let split = n.split();
                TreeNode {
                    id,
                    parent: n.parent,
                    depth: n.depth,
                    faces: n.faces.len(),
                    split: n.split_kind(),
                    k: n.k(),
                    children: n.children(),
                    representatives: split.map_or(&[][..], |s| &s.representatives),
                    g_curve: split.map_or(&[][..], |s| &s.g_curve),
                    cut_cost: split.map_or(0.0, |s| s.cut_cost),
                    fuzzy_faces: split.map_or(0, |s| s.fuzzy_faces),
                    diameter_ratio: n.diameter_ratio,
                    angle_spread: n.angle_spread,
                    distance_path: split.and_then(|s| s.path),
                    decision: n.decision(),
                    reason: n.decision().describe(),
                }
            })
            .collect();
        let levels = (0..=d.depth())
            .map(|depth| {
                let at: Vec<_> = d.nodes.iter().filter(|n| n.depth == depth).collect();
                Level {
                    depth,
                    nodes: at.len(),
                    leaves: at.iter().filter(|n| n.is_leaf()).count(),
                    faces: at.iter().map(|n| n.faces.len()).sum(),
                }
            })
            .collect();
        let mesh = &loaded.mesh;
        let (lo, hi) = mesh.bounding_box();
        Document {
            input: loaded.input,
            input_faces: loaded.soup.num_polygons(),
            input_vertices: loaded.soup.positions.len(),
            mesh: MeshSummary {
                triangles: mesh.num_faces(),
                vertices: mesh.num_vertices(),
                edges: mesh.num_edges(),
                bounding_box: BoundingBox {
                    min: super::info::corner_json(mesh, lo),
                    max: super::info::corner_json(mesh, hi),
                },
            },
            repairs: Repairs::of(&loaded.repairs),
            dropped_polygons: DroppedPolygons {
                count: segmentation.dropped(),
                rule: "a polygon without triangles takes the label of the first labelled polygon sharing a vertex, else 0",
            },
            params,
            distance_path: d.report.root_path,
            run: &d.report,
            k: KChoice::new(params, d),
            segments: stats.len(),
            labels: segmentation.polygon_labels().len(),
            levels,
            tree,
            patches: stats,
            timings,
            peak_distance_bytes: d.report.peak_distance_bytes,
            outputs: written,
        }
    }
}
