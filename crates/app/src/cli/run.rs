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
use decompose::{Params, Segmentation as Decomposition};
use halfedge::{BuildReport, Mesh, PolygonSoup};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::args::SegmentArgs;
use super::outputs::{self, OutputGuard, OutputPlan, OutputWriter, plan_outputs};
use super::report::{Document, Finished, InputRecord, RunTimings, Written, sorted_json};
use crate::export::{Polygons, Segmentation};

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
    let workers = Workers {
        inputs: &inputs,
        plans: &plans,
        params,
        args,
        guard: &guard,
        cancel,
        bar: progress_bar(args.quiet, inputs.len()),
        fractions: inputs.iter().map(|_| AtomicU32::new(0)).collect(),
        next: AtomicUsize::new(0),
        finished: AtomicUsize::new(0),
        results: Mutex::new((0..inputs.len()).map(|_| None).collect()),
    };
    let results = workers.run()?;
    exit_code(args, &inputs, results, cancel)
}

/// One run's inputs and what its workers share: the next input to take, the progress of
/// each, and the outcomes in input order.
struct Workers<'a> {
    inputs: &'a [PathBuf],
    plans: &'a [OutputPlan],
    params: &'a Params,
    args: &'a SegmentArgs,
    guard: &'a OutputGuard,
    cancel: &'a AtomicBool,
    bar: ProgressBar,
    /// Each input's progress in thousandths.
    fractions: Vec<AtomicU32>,
    next: AtomicUsize,
    finished: AtomicUsize,
    results: Mutex<Vec<Option<Result<Finished>>>>,
}

impl Workers<'_> {
    /// Runs `--jobs` workers (at most one per input), each with a rayon pool of its share
    /// of the cores, until every input is taken or the run is cancelled. Returns the
    /// outcome of each input, `None` for those never started.
    fn run(self) -> Result<Vec<Option<Result<Finished>>>> {
        let cores = crate::threads::cores();
        let jobs = self.args.jobs.unwrap_or(cores).clamp(1, self.inputs.len());
        let threads_each = (cores / jobs).max(1);
        std::thread::scope(|scope| {
            for _ in 0..jobs {
                scope.spawn(|| self.work(threads_each));
            }
        });
        self.bar.finish_and_clear();
        self.results
            .into_inner()
            .map_err(|_| anyhow!("a worker thread panicked"))
    }

    /// One worker: takes the next input until none is left, processes it in its own pool,
    /// prints its outcome and stores it.
    fn work(&self, threads_each: usize) {
        let pool = crate::threads::pool(threads_each, "worker");
        loop {
            let i = self.next.fetch_add(1, Ordering::Relaxed);
            if i >= self.inputs.len() || self.cancel.load(Ordering::Relaxed) {
                break;
            }
            let report = |stage: &str, fraction: f32| self.progress(i, stage, fraction);
            let run = || {
                process(
                    &self.inputs[i],
                    &self.plans[i],
                    self.params,
                    self.args,
                    self.guard,
                    self.cancel,
                    &report,
                )
            };
            let outcome = match &pool {
                Ok(pool) => pool.install(run),
                Err(e) => Err(anyhow!("{e}")),
            };
            self.fractions[i].store(1000, Ordering::Relaxed);
            let done = self.finished.fetch_add(1, Ordering::Relaxed) + 1;
            if self.inputs.len() > 1 {
                self.bar
                    .set_message(format!("{done}/{} files", self.inputs.len()));
            }
            self.bar.suspend(|| self.print(i, &outcome));
            // A poisoned lock means another worker panicked: a bug, and the panic itself is
            // the report, so this result is dropped.
            if let Ok(mut r) = self.results.lock() {
                r[i] = Some(outcome);
            }
        }
    }

    /// Input `i` is at `fraction` of its work, in `stage`: moves the bar to the sum over
    /// all inputs.
    fn progress(&self, i: usize, stage: &str, fraction: f32) {
        self.fractions[i].store(
            (fraction.clamp(0.0, 1.0) * 1000.0) as u32,
            Ordering::Relaxed,
        );
        let total: u64 = self
            .fractions
            .iter()
            .map(|f| u64::from(f.load(Ordering::Relaxed)))
            .sum();
        self.bar.set_position(total);
        if self.inputs.len() == 1 {
            self.bar
                .set_message(format!("{}: {stage}", self.inputs[i].display()));
        }
    }

    /// Prints input `i`'s outcome: its warnings and error on stderr, its line and tree on
    /// stdout (unless `--json`, which prints all records at the end).
    fn print(&self, i: usize, outcome: &Result<Finished>) {
        match outcome {
            Ok(f) => {
                for w in &f.warnings {
                    eprintln!("warning: {w}");
                }
                if !self.args.json {
                    println!("{}", f.line);
                    if !self.args.brief {
                        for line in &f.tree {
                            println!("{line}");
                        }
                    }
                }
            }
            Err(e) if !is_cancelled(e) => {
                eprintln!("error: {}", one_line(&self.inputs[i], e))
            }
            Err(_) => {}
        }
    }
}

/// Prints the `--json` list and the run's closing line, and gives the exit code: 130 when
/// cancelled, 1 when any input failed, 0 otherwise.
fn exit_code(
    args: &SegmentArgs,
    inputs: &[PathBuf],
    results: Vec<Option<Result<Finished>>>,
    cancel: &AtomicBool,
) -> Result<u8> {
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
pub(super) struct Loaded<'a> {
    /// The file.
    pub(super) input: &'a Path,
    /// Its polygons as read.
    pub(super) soup: PolygonSoup,
    /// The mesh built from them.
    pub(super) mesh: Mesh,
    /// What the builder repaired.
    pub(super) repairs: BuildReport,
}

/// The share of an input's progress bar that reading the file takes (a scan of millions of
/// faces takes seconds); building the mesh takes the next twentieth.
const LOAD: f32 = 0.15;

/// Reads and builds `input`; fails when no face is left to decompose.
fn load<'a>(
    input: &'a Path,
    weld: halfedge::Weld,
    report: &dyn Fn(&str, f32),
) -> Result<(Loaded<'a>, f64, f64)> {
    let start = Instant::now();
    report("reading", 0.0);
    let soup = halfedge::io::read_with_progress(input, &mut |f| report("reading", LOAD * f))?;
    let t_read = start.elapsed().as_secs_f64();
    report("building", LOAD);
    let t = Instant::now();
    let options = halfedge::BuildOptions {
        weld,
        ..Default::default()
    };
    let (mesh, repairs) = Mesh::from_soup_with(&soup, options)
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
    let decomposition = decompose::segment_staged(&loaded.mesh, params, cancel, &mut |stage, f| {
        report(stage.words(), from + (0.9 - from) * f);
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
    let (loaded, t_read, t_build) = load(input, args.weld, report)?;
    let t = Instant::now();
    let decomposition = decompose_mesh(&loaded, params, cancel, report)?;
    let clock = Clock {
        start,
        read: t_read,
        build: t_build,
        decompose: t.elapsed().as_secs_f64(),
    };
    report("writing", 0.9);
    let writer = OutputWriter {
        plan,
        guard,
        cancel,
    };
    let written = write_outputs(&writer, &loaded, params, args, &decomposition, clock)?;
    report("done", 1.0);
    Ok(Finished::new(
        &loaded,
        &plan.dir,
        params,
        &decomposition,
        written,
        start.elapsed().as_secs_f64(),
    ))
}

/// When an input's run started, and the seconds its first stages took.
#[derive(Clone, Copy)]
struct Clock {
    start: Instant,
    read: f64,
    build: f64,
    decompose: f64,
}

/// Labels the input's faces, stages its files and its `NAME.json`, and moves them into
/// place together; removes the parts an earlier run left that this one did not write.
fn write_outputs(
    writer: &OutputWriter<'_>,
    loaded: &Loaded<'_>,
    params: &Params,
    args: &SegmentArgs,
    decomposition: &Decomposition,
    clock: Clock,
) -> Result<Written> {
    let (input, plan) = (loaded.input, writer.plan);
    let segmentation = Segmentation::new(
        &loaded.mesh,
        Polygons::Input(&loaded.soup),
        &decomposition.labels,
    )
    .with_context(|| format!("{}: cannot label the input's faces", input.display()))?;
    let stats = decompose::patch_stats(
        &loaded.mesh,
        segmentation.triangle_labels(),
        segmentation.polygon_labels(),
        &decomposition.face_thickness(&loaded.mesh),
    );
    let mut staged = writer.stage(&loaded.mesh, &segmentation, args)?;
    let json_path = plan.dir.join(format!("{}.json", plan.name));
    staged.written.push(json_path.clone());
    let timings = RunTimings {
        read: clock.read,
        build: clock.build,
        decompose: clock.decompose,
        decompose_stages: decomposition.report.timings,
        outputs: staged.outputs_seconds,
        png: staged.png_seconds,
        total: clock.start.elapsed().as_secs_f64(),
    };
    let document = Document::new(
        loaded,
        params,
        decomposition,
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
    Ok(Written {
        k: document.k,
        segments: stats.len(),
        outputs: staged.written,
        warnings,
    })
}
