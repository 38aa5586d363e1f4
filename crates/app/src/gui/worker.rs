//! Background jobs: long operations (loading, decomposing, subdividing, cutting) run on a
//! thread of their own so that the window keeps drawing (at [`JOB_FRAME`] while nothing
//! else moves, so that drawing takes little of the cores the job runs on).
//!
//! One [`Job`] is a thread, a cancel flag, a progress value and a channel that carries the
//! one result. The GUI holds at most one job: starting another cancels the old one, whose
//! result is then never looked at.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use decompose::{Interactive, Segmentation as Decomposition};
use halfedge::cut::Part;
use halfedge::{Mesh, PolygonSoup};

use super::model::ModelId;

/// How often the window draws while a job runs and nothing else moves: two frames a second
/// keep the progress bar and its seconds moving, and leave the cores to the job (a frame of
/// the whole window costs tens of milliseconds of CPU where the adapter is a software one;
/// docs/performance.md). Input still draws at once, so Cancel answers as fast as ever, and
/// the job's end draws at once too.
pub const JOB_FRAME: Duration = Duration::from_millis(500);

/// Which model a job works on: its id and the mesh it read. The result is applied only while
/// that model is still there and still holds that very mesh, so a result never lands on a
/// model that was cut, replaced or removed meanwhile.
#[derive(Clone, Debug)]
pub struct Target {
    /// The model.
    pub id: ModelId,
    /// The mesh the job read.
    pub mesh: Arc<Mesh>,
}

/// A mesh file read and built.
pub struct LoadedFile {
    /// The file read.
    pub path: PathBuf,
    /// Its polygons, which the exports label.
    pub soup: PolygonSoup,
    /// The mesh built from them.
    pub mesh: Mesh,
    /// What the builder repaired, if anything (empty when the file was clean).
    pub repairs: String,
    /// The texture, when one was named and could be read.
    pub texture: Option<image::RgbaImage>,
    /// Why a named texture could not be read.
    pub texture_error: Option<String>,
}

/// What a finished job hands back.
pub enum Outcome {
    /// A mesh file was read (boxed: the variants travel through a channel by value).
    Loaded(Box<LoadedFile>),
    /// A step of the interactive decomposition ran (binary split, increment k, ...).
    Session {
        /// The model decomposed.
        target: Target,
        /// The session after the step.
        session: Box<Interactive>,
    },
    /// The automatic hierarchical decomposition finished.
    Auto {
        /// The model decomposed.
        target: Target,
        /// The tree.
        decomposition: Box<Decomposition>,
        /// The parameters it was made with (at the finest detail when it can be re-cut).
        params: decompose::Params,
    },
    /// A new mesh for a model (subdivision). Labels map through `parent`: face `f` of the new
    /// mesh takes the label of face `parent(f)` of the old one.
    Remeshed {
        /// The model changed.
        target: Target,
        /// The new mesh.
        mesh: Box<Mesh>,
        /// How many new faces each old face became (4 for Loop subdivision).
        children_per_face: usize,
    },
    /// A hole of a model was filled: the new mesh keeps the old faces, in order, and
    /// appends the fill's.
    Filled {
        /// The model changed.
        target: Target,
        /// The mesh with the hole closed.
        mesh: Box<Mesh>,
    },
    /// A model was cut into its patches.
    Parts {
        /// The model cut.
        target: Target,
        /// One part per patch.
        parts: Vec<Part>,
    },
    /// Files were written; the text says what and where, for the status bar.
    Wrote(String),
    /// A Correct tool's result (a split, a snap, a `.seg` read, scores).
    Corrected(Box<super::edit::Corrected>),
}

/// Which operation a job runs. The code tells jobs apart by it, never by their names, which
/// are words for the user.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JobKind {
    /// Reading a mesh file.
    Open,
    /// The binary split that starts the step-by-step decomposition.
    Decompose,
    /// A step of the step-by-step decomposition (partition, increment k, recluster).
    Step,
    /// The automatic hierarchical decomposition.
    Auto,
    /// Cutting a model into its patches.
    Cut,
    /// Loop subdivision.
    Subdivide,
    /// Filling a hole.
    FillHole,
    /// Writing File ▸ Export's files.
    Export,
    /// The Split tool's cut of a patch.
    Split,
    /// Snapping a brush stroke's boundaries.
    Snap,
    /// Reading a `.seg` (labels or a reference).
    ReadSeg,
    /// Scoring a model's labels against its reference, which only reads them: Undo and Redo
    /// cancel it instead of waiting.
    Score,
}

/// A background operation in flight.
pub struct Job {
    /// Which operation runs.
    pub kind: JobKind,
    /// What runs, for the progress bar ("Decomposing genus4.obj").
    pub name: String,
    /// When it started.
    pub started: Instant,
    cancel: Arc<AtomicBool>,
    /// Progress in [0, 1] as `f32` bits; NaN while unknown.
    progress: Arc<AtomicU32>,
    /// The stage the work is in, in words; empty while it does not say.
    stage: Arc<Mutex<&'static str>>,
    running: Arc<AtomicBool>,
    result: Receiver<Result<Outcome, String>>,
}

/// What [`Job::poll`] found.
pub enum Poll {
    /// Still running.
    Running,
    /// Finished with this result.
    Done(Result<Outcome, String>),
}

/// Hands the work its cancel flag and a progress setter (fraction in [0, 1]).
pub struct Progress {
    cancel: Arc<AtomicBool>,
    progress: Arc<AtomicU32>,
    stage: Arc<Mutex<&'static str>>,
    ctx: egui::Context,
}

impl Progress {
    /// The flag the work polls (and that `decompose_with` takes) to stop early.
    pub fn cancel_flag(&self) -> &AtomicBool {
        &self.cancel
    }

    /// Reports progress; the window's next frame (within [`JOB_FRAME`]) shows it.
    pub fn set(&self, fraction: f32) {
        self.progress
            .store(fraction.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
    }

    /// Reports progress in a named stage ("simplifying to a proxy").
    pub fn set_in(&self, stage: &'static str, fraction: f32) {
        // A poisoned lock only means a reader panicked; the stage is a plain value.
        *self.stage.lock().unwrap_or_else(|e| e.into_inner()) = stage;
        self.set(fraction);
    }
}

impl Job {
    /// Runs `work`, an operation of `kind`, on a new thread. `ctx` is woken when the result
    /// is ready, so the window need not poll while idle.
    pub fn spawn(
        kind: JobKind,
        name: impl Into<String>,
        ctx: &egui::Context,
        work: impl FnOnce(&Progress) -> Result<Outcome, String> + Send + 'static,
    ) -> Result<Job, String> {
        let cancel = Arc::new(AtomicBool::new(false));
        let progress = Arc::new(AtomicU32::new(f32::NAN.to_bits()));
        let stage = Arc::new(Mutex::new(""));
        let running = Arc::new(AtomicBool::new(true));
        let (tx, rx) = mpsc::channel();
        let handle = Progress {
            cancel: cancel.clone(),
            progress: progress.clone(),
            stage: stage.clone(),
            ctx: ctx.clone(),
        };
        let still_running = running.clone();
        let name = name.into();
        std::thread::Builder::new()
            .name(format!("meshseg job: {name}"))
            .spawn(move || {
                // In a pool of its own, as the CLI's decompositions run (crate::threads).
                let result = match crate::threads::pool(crate::threads::cores(), "job") {
                    Ok(pool) => pool.install(|| work(&handle)),
                    Err(e) => Err(e),
                };
                // The receiver is gone when the job was cancelled or replaced: nobody wants
                // the result then, so a failed send is fine.
                let _ = tx.send(result);
                still_running.store(false, Ordering::Release);
                handle.ctx.request_repaint();
            })
            .map_err(|e| format!("could not start a worker thread: {e}"))?;
        Ok(Job {
            kind,
            name,
            started: Instant::now(),
            cancel,
            progress,
            stage,
            running,
            result: rx,
        })
    }

    /// The stage the work is in, in words, `None` while it does not say.
    pub fn stage(&self) -> Option<&'static str> {
        let stage = *self.stage.lock().unwrap_or_else(|e| e.into_inner());
        (!stage.is_empty()).then_some(stage)
    }

    /// Progress in [0, 1], `None` while the work does not say.
    pub fn progress(&self) -> Option<f32> {
        let p = f32::from_bits(self.progress.load(Ordering::Relaxed));
        (!p.is_nan()).then_some(p)
    }

    /// Time since the start.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }

    /// Asks the work to stop; the caller drops the job and so its result.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// A handle that says whether the thread is still running, for tests and shutdown.
    pub fn running_flag(&self) -> Arc<AtomicBool> {
        self.running.clone()
    }

    /// The result, once there is one.
    pub fn poll(&self) -> Poll {
        match self.result.try_recv() {
            Ok(result) => Poll::Done(result),
            Err(TryRecvError::Empty) => Poll::Running,
            Err(TryRecvError::Disconnected) => {
                Poll::Done(Err(format!("{} stopped without a result", self.name)))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wait(job: &Job) -> Result<Outcome, String> {
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            if let Poll::Done(r) = job.poll() {
                return r;
            }
            assert!(Instant::now() < deadline, "job did not finish");
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    #[test]
    fn result_and_progress_come_back() {
        let ctx = egui::Context::default();
        let job = Job::spawn(JobKind::Score, "test", &ctx, |p| {
            p.set(0.5);
            Err("no outcome".into())
        })
        .unwrap();
        assert!(matches!(wait(&job), Err(e) if e == "no outcome"));
        assert_eq!(job.progress(), Some(0.5));
    }

    #[test]
    fn cancel_reaches_the_work() {
        let ctx = egui::Context::default();
        let job = Job::spawn(JobKind::Auto, "spin", &ctx, |p| {
            while !p.cancel_flag().load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(1));
            }
            Err("cancelled".into())
        })
        .unwrap();
        let running = job.running_flag();
        assert!(matches!(job.poll(), Poll::Running));
        job.cancel();
        assert!(wait(&job).is_err());
        std::thread::sleep(Duration::from_millis(20));
        assert!(!running.load(Ordering::Acquire));
    }
}
