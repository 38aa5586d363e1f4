//! The default command: decompose each input and write its outputs.
//!
//! Inputs are sorted (and deduplicated) first, so that `--shard` shares are the same on
//! every node of a cluster and the order of the summary does not depend on the shell's glob
//! order. Files run on `--jobs` workers; each worker's decomposition runs in a rayon pool of
//! its share of the cores, so parallel kernels never oversubscribe the machine. A failing
//! input is reported and the others go on.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use decompose::distances::PathUsed;
use decompose::hierarchy::{RunReport, SplitKind, StopReason, Timings};
use decompose::salience::Decision;
use decompose::{Decomposition, Params};
use halfedge::{BuildReport, Mesh, PolygonSoup};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;

use super::args::SegmentArgs;
use super::info::Repairs;
use super::outputs::{self, OutputGuard, PatchStats};
use super::staging::Staging;
use crate::export::{self, Polygons, Segmentation};

/// What one input gave: the line for the table, the record for `--json`, and what the
/// user should know although it succeeded (for stderr).
struct Finished {
    line: String,
    /// The tree's decisions, printed under the line unless `--brief`.
    tree: Vec<String>,
    record: InputRecord,
    warnings: Vec<String>,
}

/// One input's entry in the `--json` list on stdout.
#[derive(Serialize)]
#[serde(untagged)]
enum InputRecord {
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
    fn failed(input: &Path, error: String) -> Self {
        InputRecord::Failed {
            input: input.to_path_buf(),
            ok: false,
            error,
        }
    }
}

/// JSON text of `value` with every object's keys in alphabetical order (through
/// [`serde_json::Value`], whose maps are sorted), as the documents have always been written.
fn sorted_json(value: &impl Serialize) -> Result<String> {
    Ok(serde_json::to_string_pretty(&serde_json::to_value(value)?)?)
}

/// Runs the default command with `params` (checked: see
/// [`super::args::DecomposeArgs::checked_params`]). Returns the process's exit code: 0 when
/// every input succeeded, 1 when any failed, 130 when cancelled.
pub fn segment(args: &SegmentArgs, params: &Params, cancel: &AtomicBool) -> Result<u8> {
    let inputs = select_inputs(args)?;
    let guard = OutputGuard::new(inputs.iter().map(PathBuf::as_path));
    let plans = plan_outputs(&inputs, args.out.as_deref())?;
    if inputs.is_empty() {
        // A shard may legitimately be empty when there are fewer files than shares.
        if !args.quiet {
            eprintln!("segment: no inputs in this shard");
        }
        if args.json {
            println!("[]");
        }
        return Ok(0);
    }

    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = args.jobs.unwrap_or(cores).clamp(1, inputs.len());
    let threads_each = (cores / jobs).max(1);

    let bar = progress_bar(args.quiet, inputs.len());
    let fractions: Vec<AtomicU32> = inputs.iter().map(|_| AtomicU32::new(0)).collect();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Finished>>>> =
        Mutex::new((0..inputs.len()).map(|_| None).collect());
    let finished = AtomicUsize::new(0);

    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads_each)
                    .build();
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= inputs.len() || cancel.load(Ordering::Relaxed) {
                        break;
                    }
                    let report = |stage: &str, fraction: f32| {
                        fractions[i].store(
                            (fraction.clamp(0.0, 1.0) * 1000.0) as u32,
                            Ordering::Relaxed,
                        );
                        let total: u64 = fractions
                            .iter()
                            .map(|f| u64::from(f.load(Ordering::Relaxed)))
                            .sum();
                        bar.set_position(total);
                        if inputs.len() == 1 {
                            bar.set_message(format!("{}: {stage}", inputs[i].display()));
                        }
                    };
                    let run =
                        || process(&inputs[i], &plans[i], params, args, &guard, cancel, &report);
                    let outcome = match &pool {
                        Ok(pool) => pool.install(run),
                        Err(e) => Err(anyhow!("cannot start {threads_each} worker threads: {e}")),
                    };
                    fractions[i].store(1000, Ordering::Relaxed);
                    let done = finished.fetch_add(1, Ordering::Relaxed) + 1;
                    if inputs.len() > 1 {
                        bar.set_message(format!("{done}/{} files", inputs.len()));
                    }
                    bar.suspend(|| match &outcome {
                        Ok(f) => {
                            for w in &f.warnings {
                                eprintln!("warning: {w}");
                            }
                            if !args.json {
                                println!("{}", f.line);
                                if !args.brief {
                                    for line in &f.tree {
                                        println!("{line}");
                                    }
                                }
                            }
                        }
                        Err(e) if !is_cancelled(e) => {
                            eprintln!("error: {}", one_line(&inputs[i], e))
                        }
                        Err(_) => {}
                    });
                    // A poisoned lock means another worker panicked: a bug, and the panic
                    // itself is the report, so this result is dropped.
                    if let Ok(mut r) = results.lock() {
                        r[i] = Some(outcome);
                    }
                }
            });
        }
    });
    bar.finish_and_clear();

    let results = results
        .into_inner()
        .map_err(|_| anyhow!("a worker thread panicked"))?;
    let mut records = Vec::new();
    let mut failed = Vec::new();
    let mut cancelled = cancel.load(Ordering::Relaxed);
    for (input, outcome) in inputs.iter().zip(results) {
        match outcome {
            Some(Ok(f)) => records.push(f.record),
            Some(Err(e)) => {
                cancelled |= is_cancelled(&e);
                records.push(InputRecord::failed(input, one_line(input, &e)));
                failed.push(input.display().to_string());
            }
            None => {
                records.push(InputRecord::failed(input, "not run (cancelled)".into()));
                failed.push(input.display().to_string());
            }
        }
    }
    if args.json {
        println!("{}", sorted_json(&records)?);
    }
    if cancelled {
        eprintln!(
            "segment: cancelled; outputs already renamed into place are complete, the rest were not written"
        );
        return Ok(130);
    }
    if !failed.is_empty() {
        eprintln!(
            "segment: {} of {} inputs failed: {}",
            failed.len(),
            inputs.len(),
            failed.join(", ")
        );
        return Ok(1);
    }
    Ok(0)
}

/// The inputs, sorted, deduplicated and cut to this shard.
fn select_inputs(args: &SegmentArgs) -> Result<Vec<PathBuf>> {
    let mut inputs = args.meshes.clone();
    inputs.sort();
    inputs.dedup();
    if let Some(shard) = args.shard {
        inputs = inputs
            .into_iter()
            .enumerate()
            .filter(|(i, _)| shard.takes(*i))
            .map(|(_, p)| p)
            .collect();
    }
    Ok(inputs)
}

/// Where each input's files go: `(folder, NAME)`.
struct OutputPlan {
    dir: PathBuf,
    name: String,
}

fn plan_outputs(inputs: &[PathBuf], out: Option<&Path>) -> Result<Vec<OutputPlan>> {
    if let Some(out) = out
        && out.exists()
        && !out.is_dir()
    {
        bail!(
            "--out {}: is a file, not a folder (refusing to write over it)",
            out.display()
        );
    }
    let mut plans = Vec::with_capacity(inputs.len());
    let mut names = std::collections::HashMap::new();
    for input in inputs {
        let name = input
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
            .with_context(|| format!("{}: not a file name", input.display()))?;
        let dir = match out {
            Some(out) => {
                // One shared folder: two inputs with one stem would overwrite each other.
                if let Some(previous) = names.insert(name.clone(), input.clone()) {
                    bail!(
                        "{} and {} would both write {name}.* into {}; give them separate --out folders",
                        previous.display(),
                        input.display(),
                        out.display()
                    );
                }
                out.to_path_buf()
            }
            None => input
                .parent()
                .unwrap_or(Path::new(""))
                .join(format!("{name}.meshseg")),
        };
        plans.push(OutputPlan { dir, name });
    }
    Ok(plans)
}

fn progress_bar(quiet: bool, files: usize) -> ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar =
        ProgressBar::with_draw_target(Some(files as u64 * 1000), ProgressDrawTarget::stderr());
    // The template is a constant that indicatif parses; it cannot fail at run time, and
    // the plain default bar is a fine fallback if it ever did.
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent:>3}% {msg} (eta {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

fn is_cancelled(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        matches!(
            c.downcast_ref::<decompose::Error>(),
            Some(decompose::Error::Cancelled)
        )
    })
}

/// The error and its causes on one line, `outer: inner`, leaving out a cause whose text the
/// message before it already quotes (the mesh library's I/O errors include their source).
pub(crate) fn chain_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string().replace('\n', " ");
        if text.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}

/// `input: what went wrong`, on one line, naming the input once even when the library's
/// message names it too.
pub(crate) fn one_line(input: &Path, e: &anyhow::Error) -> String {
    let text = chain_text(e);
    let name = input.display().to_string();
    if text.contains(&name) {
        text
    } else {
        format!("{name}: {text}")
    }
}

/// One input read and built into a mesh.
struct Loaded<'a> {
    input: &'a Path,
    soup: PolygonSoup,
    mesh: Mesh,
    repairs: BuildReport,
}

/// The share of an input's progress bar that reading the file takes (a scan of millions of
/// faces takes seconds); building the mesh takes the next twentieth.
const LOAD: f32 = 0.15;

/// Reads and builds `input`; fails when no face is left to decompose.
fn load<'a>(input: &'a Path, report: &dyn Fn(&str, f32)) -> Result<(Loaded<'a>, f64, f64)> {
    let start = Instant::now();
    report("reading", 0.0);
    let soup = halfedge::io::read_with_progress(input, &mut |f| report("reading", LOAD * f))?;
    let t_read = start.elapsed().as_secs_f64();
    report("building", LOAD);
    let t = Instant::now();
    let (mesh, repairs) = Mesh::from_soup(&soup)
        .with_context(|| format!("{}: cannot build a mesh", input.display()))?;
    if mesh.num_faces() == 0 && repairs.polygons > 0 {
        bail!(
            "{}: no face left to decompose: all {} faces were dropped as degenerate \
             (repeated corners) or duplicate ({} degenerate, {} duplicate)",
            input.display(),
            repairs.polygons,
            repairs.degenerate_faces,
            repairs.duplicate_faces
        );
    }
    let t_build = t.elapsed().as_secs_f64();
    let loaded = Loaded {
        input,
        soup,
        mesh,
        repairs,
    };
    Ok((loaded, t_read, t_build))
}

/// Decomposes a loaded input, reporting progress from `LOAD + 5%` to 90%; fails when cancelled.
fn decompose_mesh(
    loaded: &Loaded<'_>,
    params: &Params,
    cancel: &AtomicBool,
    report: &dyn Fn(&str, f32),
) -> Result<Decomposition> {
    let from = LOAD + 0.05;
    report("decomposing", from);
    let decomposition = decompose::decompose_with(&loaded.mesh, params, cancel, &mut |f| {
        report("decomposing", from + (0.9 - from) * f);
    })
    .with_context(|| format!("{}: decomposition failed", loaded.input.display()))?;
    if cancel.load(Ordering::Relaxed) {
        return Err(anyhow::Error::new(decompose::Error::Cancelled));
    }
    Ok(decomposition)
}

/// Reads, builds, decomposes and writes one input.
fn process(
    input: &Path,
    plan: &OutputPlan,
    params: &Params,
    args: &SegmentArgs,
    guard: &OutputGuard,
    cancel: &AtomicBool,
    report: &dyn Fn(&str, f32),
) -> Result<Finished> {
    let start = Instant::now();
    let (loaded, t_read, t_build) = load(input, report)?;
    let t = Instant::now();
    let decomposition = decompose_mesh(&loaded, params, cancel, report)?;
    let t_decompose = t.elapsed().as_secs_f64();

    report("writing", 0.9);
    let segmentation = Segmentation::new(
        &loaded.mesh,
        Polygons::Input(&loaded.soup),
        &decomposition.labels,
    )
    .with_context(|| format!("{}: cannot label the input's faces", input.display()))?;
    let stats = outputs::patch_stats(
        &loaded.mesh,
        segmentation.triangle_labels(),
        segmentation.polygon_labels(),
    );
    let writer = OutputWriter {
        plan,
        guard,
        cancel,
    };
    let mut staged = writer.stage(&loaded.mesh, &segmentation, args)?;
    let json_path = plan.dir.join(format!("{}.json", plan.name));
    staged.written.push(json_path.clone());
    let timings = RunTimings {
        read: t_read,
        build: t_build,
        decompose: t_decompose,
        decompose_stages: decomposition.report.timings,
        outputs: staged.outputs_seconds,
        png: staged.png_seconds,
        total: start.elapsed().as_secs_f64(),
    };
    let document = Document::new(
        &loaded,
        params,
        &decomposition,
        &segmentation,
        &stats,
        &staged.written,
        timings,
    );
    let moved = writer.commit(staged.staging, &json_path, &document)?;
    let mut warnings = Vec::new();
    if let Err(e) = outputs::remove_stale_parts(&plan.dir.join("parts"), &plan.name, &moved) {
        warnings.push(format!("{}: {}", input.display(), chain_text(&e)));
    }
    report("done", 1.0);
    warnings.extend(shortfall(params, &decomposition).map(|why| {
        format!(
            "{}: asked for {} segments, {why}",
            input.display(),
            params.target_segments.unwrap_or_default()
        )
    }));
    let k = document.k;
    // How the count came about: the detail in automatic mode, where every split is binary,
    // the root's k otherwise.
    let how = match k.mode {
        "automatic" => format!("automatic, detail {}", params.detail),
        mode => format!("root k = {}, {mode}", k.k),
    };
    let line = format!(
        "{}: {} faces, {} segments ({how}), {} path{}, {:.2} s -> {}",
        input.display(),
        loaded.soup.num_polygons(),
        stats.len(),
        path_name(&decomposition),
        proxy_clause(&decomposition),
        start.elapsed().as_secs_f64(),
        plan.dir.display()
    );
    let record = InputRecord::Done {
        input: input.to_path_buf(),
        ok: true,
        out_dir: plan.dir.clone(),
        faces: loaded.soup.num_polygons(),
        segments: stats.len(),
        k,
        distance_path: path_name(&decomposition),
        outputs: staged.written,
        seconds: start.elapsed().as_secs_f64(),
    };
    Ok(Finished {
        line,
        tree: decision_lines(&decomposition),
        record,
        warnings,
    })
}

/// Where one input's outputs go, and what stops a file from being written: the guard
/// against writing over an input, and Ctrl-C.
struct OutputWriter<'a> {
    plan: &'a OutputPlan,
    guard: &'a OutputGuard,
    cancel: &'a AtomicBool,
}

/// The files of one input staged so far, and how long they took.
struct StagedOutputs {
    staging: Staging,
    /// Final paths, in the order written (the `.json` last, once it is staged).
    written: Vec<PathBuf>,
    outputs_seconds: f64,
    png_seconds: Option<f64>,
}

impl OutputWriter<'_> {
    /// Fails when the run was cancelled or `path` is an input.
    fn check(&self, path: &Path) -> Result<()> {
        if self.cancel.load(Ordering::Relaxed) {
            return Err(anyhow::Error::new(decompose::Error::Cancelled));
        }
        self.guard.check(path)
    }

    /// Stages the JSON document at `json_path`, then moves everything staged into place.
    /// Returns the final paths of the parts (see [`Staging::commit`]).
    fn commit(
        &self,
        mut staging: Staging,
        json_path: &Path,
        document: &Document<'_>,
    ) -> Result<Vec<PathBuf>> {
        self.check(json_path)?;
        staging.file(json_path, |p| {
            let text = sorted_json(document)?;
            Ok(halfedge::io::write_atomically(p, |w| {
                w.write_all(text.as_bytes())
            })?)
        })?;
        staging.commit()
    }

    /// Makes the output folders and stages the `.seg`, the coloured PLY, the parts and, with
    /// `--png`, the picture. Everything is staged first and renamed into place once all of it
    /// is written, so a failure part of the way leaves an earlier run's outputs as they were.
    fn stage(
        &self,
        mesh: &Mesh,
        segmentation: &Segmentation<'_>,
        args: &SegmentArgs,
    ) -> Result<StagedOutputs> {
        let t = Instant::now();
        let (dir, name) = (&self.plan.dir, &self.plan.name);
        let parts_dir = dir.join("parts");
        // One folder at a time, so that the error names the one that failed.
        for folder in [dir, &parts_dir] {
            if folder.exists() && !folder.is_dir() {
                bail!(
                    "{}: is a file, not a folder (refusing to write over it)",
                    folder.display()
                );
            }
            std::fs::create_dir_all(folder)
                .with_context(|| format!("{}: cannot create the folder", folder.display()))?;
        }
        let mut staging = Staging::new(name);
        let mut written = Vec::new();
        let seg_path = dir.join(export::seg_file_name(name));
        self.check(&seg_path)?;
        staging.file(&seg_path, |p| Ok(segmentation.write_seg(p)?))?;
        written.push(seg_path);
        let ply_path = dir.join(export::coloured_file_name(name));
        self.check(&ply_path)?;
        staging.file(&ply_path, |p| Ok(segmentation.write_coloured(p)?))?;
        written.push(ply_path);
        self.check(&parts_dir)?;
        let staged_parts = staging.folder(&parts_dir)?;
        let parts = segmentation
            .write_parts(&staged_parts, name)
            .with_context(|| format!("{}: cannot write the parts", parts_dir.display()))?;
        // Checked before the commit moves any of them into place.
        for staged in parts {
            let path = parts_dir.join(staged.file_name().unwrap_or_default());
            self.check(&path)?;
            written.push(path);
        }
        let outputs_seconds = t.elapsed().as_secs_f64();
        let mut png_seconds = None;
        if args.png {
            let t = Instant::now();
            let png_path = dir.join(format!("{name}.png"));
            self.check(&png_path)?;
            staging.file(&png_path, |p| {
                outputs::write_png(
                    p,
                    name,
                    mesh,
                    segmentation.triangle_labels(),
                    args.size,
                    args.view,
                )
            })?;
            written.push(png_path);
            png_seconds = Some(t.elapsed().as_secs_f64());
        }
        Ok(StagedOutputs {
            staging,
            written,
            outputs_seconds,
            png_seconds,
        })
    }
}

fn path_name(d: &Decomposition) -> String {
    match d.report.root_path {
        Some(p) => format!("{p:?}"),
        None => "no distance".to_string(),
    }
}

/// ", on a proxy of N faces" when the multi-resolution path ran, for the summary line.
fn proxy_clause(d: &Decomposition) -> String {
    d.report.proxy.as_ref().map_or(String::new(), |p| {
        format!(
            " on a proxy of {} faces, boundaries refined at full resolution",
            p.proxy_faces
        )
    })
}

/// The tree of `d` as indented lines, one a node: its faces and why it was split or left
/// whole.
fn decision_lines(d: &Decomposition) -> Vec<String> {
    let mut lines = Vec::new();
    let mut stack = vec![0usize];
    while let Some(id) = stack.pop() {
        let Some(node) = d.nodes.get(id) else {
            continue;
        };
        lines.push(format!(
            "  {}{} faces: {}",
            "  ".repeat(node.depth),
            node.faces.len(),
            node.decision.describe()
        ));
        stack.extend(node.children.iter().rev());
    }
    lines
}

/// How the root's k was chosen, with the G(k) curve it was read from.
#[derive(Clone, Debug, Serialize)]
struct KChoice {
    /// Patches of the root split.
    k: usize,
    /// `none`, `components`, `fixed`, `target` or `automatic`.
    mode: &'static str,
    /// Why, in words naming the options.
    reason: String,
    g_curve: Vec<GPoint>,
}

/// One point of the G(k) curve.
#[derive(Clone, Debug, Serialize)]
struct GPoint {
    k: usize,
    g: f32,
}

impl KChoice {
    fn new(params: &Params, d: &Decomposition) -> Self {
        let root = &d.nodes[0];
        let g_curve = root
            .g_curve
            .iter()
            .enumerate()
            .map(|(i, &g)| GPoint { k: i + 2, g })
            .collect();
        let (mode, reason) = match root.split {
            None => (
                "none",
                match root.stop {
                    Some(stop) => {
                        format!("the mesh was not split: it {}", stop_clause(stop, params))
                    }
                    None => "the mesh was not split".to_string(),
                },
            ),
            Some(SplitKind::Components) => (
                "components",
                format!(
                    "the mesh has {} connected components; each is decomposed on its own",
                    root.k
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
                (None, None) => ("automatic", root.decision.describe()),
            },
        };
        KChoice {
            k: root.k,
            mode,
            reason,
            g_curve,
        }
    }
}

/// What stopped a patch from being split, as a clause whose subject is the patch ("it …",
/// "each …"), naming the option that set the rule.
fn stop_clause(stop: StopReason, params: &Params) -> String {
    match stop {
        // The library never splits a single face, whatever --min-faces says.
        StopReason::MinFaces if params.min_faces < 2 => "is a single face".to_string(),
        StopReason::MinFaces => format!("has fewer than --min-faces {} faces", params.min_faces),
        StopReason::MaxDepth => format!("is at the last level, --levels {}", params.max_depth),
        StopReason::Unsplittable => "came out as a single patch when split".to_string(),
        StopReason::NotSalient => format!(
            "has no salient cut (salience below {:.2}, --detail {})",
            params.detail.threshold(),
            params.detail
        ),
        StopReason::Target => "was left whole once the segment count was reached".to_string(),
    }
}

/// With `--segments N`, when the tree ran out of patches to split before N: how many
/// segments there are and why each leaf stopped, e.g. `stopped at 85: no patch can be split
/// further, each has fewer than --min-faces 60 faces`.
fn shortfall(params: &Params, d: &Decomposition) -> Option<String> {
    let target = params.target_segments?;
    if d.segments >= target {
        return None;
    }
    // Listed in the order of StopReason's variants, not of the leaves, so that two trees
    // stopped for the same reasons read the same.
    let mut counts: Vec<(StopReason, usize)> = Vec::new();
    for leaf in d.leaves() {
        let Some(stop) = d.nodes[leaf].stop else {
            continue;
        };
        match counts.iter_mut().find(|(s, _)| *s == stop) {
            Some((_, n)) => *n += 1,
            None => counts.push((stop, 1)),
        }
    }
    counts.sort_by_key(|(s, _)| *s as u8);
    let why = match counts.as_slice() {
        [] => String::new(),
        [(stop, _)] => format!(", each {}", stop_clause(*stop, params)),
        several => {
            let each: Vec<String> = several
                .iter()
                .map(|(stop, n)| format!("{} ({n})", stop_clause(*stop, params)))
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
struct Document<'a> {
    input: &'a Path,
    input_faces: usize,
    input_vertices: usize,
    mesh: MeshSummary,
    repairs: Repairs,
    dropped_polygons: DroppedPolygons,
    params: &'a Params,
    distance_path: Option<PathUsed>,
    run: &'a RunReport,
    k: KChoice,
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
struct MeshSummary {
    triangles: usize,
    vertices: usize,
    edges: usize,
    bounding_box: BoundingBox,
}

#[derive(Serialize)]
struct BoundingBox {
    min: [f32; 3],
    max: [f32; 3],
}

/// How many polygons had no triangle of their own, and the rule that labelled them.
#[derive(Serialize)]
struct DroppedPolygons {
    count: usize,
    rule: &'static str,
}

/// The tree's nodes at one depth.
#[derive(Serialize)]
struct Level {
    depth: usize,
    nodes: usize,
    leaves: usize,
    faces: usize,
}

/// One node of the tree.
#[derive(Serialize)]
struct TreeNode<'a> {
    id: usize,
    parent: Option<usize>,
    depth: usize,
    faces: usize,
    split: Option<SplitKind>,
    k: usize,
    children: &'a [usize],
    representatives: &'a [u32],
    g_curve: &'a [f32],
    cut_cost: f64,
    fuzzy_faces: usize,
    diameter_ratio: f32,
    angle_spread: f32,
    distance_path: Option<PathUsed>,
    stop: Option<StopReason>,
    /// Why it was split or left whole, with the figures that decided.
    decision: &'a Decision,
    /// The same in words ("kept: concave cut, salience 0.71 ≥ 0.625").
    reason: String,
}

/// Seconds each stage of one input took.
#[derive(Serialize)]
struct RunTimings {
    read: f64,
    build: f64,
    decompose: f64,
    decompose_stages: Timings,
    outputs: f64,
    png: Option<f64>,
    total: f64,
}

impl<'a> Document<'a> {
    fn new(
        loaded: &'a Loaded<'a>,
        params: &'a Params,
        d: &'a Decomposition,
        segmentation: &Segmentation<'_>,
        stats: &'a [PatchStats],
        written: &'a [PathBuf],
        timings: RunTimings,
    ) -> Self {
        let tree = d
            .nodes
            .iter()
            .enumerate()
            .map(|(id, n)| TreeNode {
                id,
                parent: n.parent,
                depth: n.depth,
                faces: n.faces.len(),
                split: n.split,
                k: n.k,
                children: &n.children,
                representatives: &n.representatives,
                g_curve: &n.g_curve,
                cut_cost: n.cut_cost,
                fuzzy_faces: n.fuzzy_faces,
                diameter_ratio: n.diameter_ratio,
                angle_spread: n.angle_spread,
                distance_path: n.path,
                stop: n.stop,
                decision: &n.decision,
                reason: n.decision.describe(),
            })
            .collect();
        let levels = (0..=d.depth())
            .map(|depth| {
                let at: Vec<_> = d.nodes.iter().filter(|n| n.depth == depth).collect();
                Level {
                    depth,
                    nodes: at.len(),
                    leaves: at.iter().filter(|n| n.children.is_empty()).count(),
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
                    min: lo.to_array(),
                    max: hi.to_array(),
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
