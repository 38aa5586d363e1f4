//! The operations that run as a job: each reads what it needs of the app's state, hands the
//! worker a closure over owned data (the target's mesh, the labels, the parameters), and
//! returns at once; the result comes back as an [`Outcome`] that [`super::outcomes`]
//! applies.
//!
//! Contracts: one job at a time, and starting one cancels the one before
//! ([`MeshsegApp::start`]); each job names the model it works on by [`Target`] (id and
//! mesh), never by its place in the scene; a precondition that fails (nothing selected,
//! fuzzy faces, no hole found) is a status message and starts nothing. Export writes what
//! `segment` writes ([`crate::export`]), each file atomically.

use std::path::PathBuf;

use decompose::Interactive;
use halfedge::Mesh;

use super::worker::{self, Job, JobKind, LoadedFile, Outcome, Target};
use super::{FillMethod, MeshsegApp, ModelRecord};
use crate::export::{Polygons, Segmentation};
use crate::render::PATCH_PALETTE;
use crate::words::count;

/// What File ▸ Export writes of the selected model's patches (see [`crate::export`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Export {
    /// The benchmark's `.seg`: one label per polygon.
    Seg,
    /// The polygons, each coloured by its patch (PLY, OBJ or OFF by extension).
    Coloured,
    /// One OBJ per patch into a folder, `NAME.partK.obj`.
    Parts,
}

/// The interactive steps after the binary split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Step {
    Partition,
    IncrementK,
    Recluster,
}

impl MeshsegApp {
    /// Starts `work` as the one job, cancelling the one before ("a new run cancels the old").
    pub(super) fn start(
        &mut self,
        ctx: &egui::Context,
        kind: JobKind,
        name: String,
        work: impl FnOnce(&worker::Progress) -> Result<Outcome, String> + Send + 'static,
    ) {
        self.cancel_job();
        match Job::spawn(kind, name, ctx, work) {
            Ok(job) => {
                self.status = format!("{}…", job.name);
                self.job = Some(job);
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// Cancels the running job: its result will be dropped. `decompose_with` stops at its
    /// next split; the other operations finish in the background unseen.
    pub fn cancel_job(&mut self) {
        if let Some(job) = self.job.take() {
            job.cancel();
            self.cancelled_running = Some(job.running_flag());
            self.status = format!("{} cancelled", job.name);
        }
    }

    /// The selected model as a job's target, with its name for the job's.
    fn target(&self) -> Option<(Target, String)> {
        let record = self.selected_record()?;
        let target = Target {
            id: record.id,
            mesh: record.model.mesh().clone(),
        };
        Some((target, record.model.name.clone()))
    }

    /// Opens `path` (OBJ, OFF, PLY, STL) on a worker thread; the scene changes only when it
    /// loaded.
    pub fn open(&mut self, ctx: &egui::Context, path: PathBuf) {
        let texture_override = self.pending_texture.take();
        // The file name keeps the status bar short; errors name the whole path.
        let file = path.file_name().map_or_else(
            || path.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        );
        let name = format!("Opening {file}");
        self.start(ctx, JobKind::Open, name, move |progress| {
            load(path, texture_override, progress)
        });
    }

    /// Starts the step-by-step decomposition of the selected model: its binary split (k = 2).
    pub(super) fn decompose(&mut self, ctx: &egui::Context) {
        let Some((target, model)) = self.target() else {
            return self.status = "Nothing to decompose: open a mesh first".into();
        };
        let params = self.params.clone();
        let name = format!("Decomposing {model} (k = 2)");
        self.start(ctx, JobKind::Decompose, name, move |_| {
            let session = Interactive::binary(&target.mesh, &params).map_err(|e| e.to_string())?;
            Ok(Outcome::Session {
                target,
                session: Box::new(session),
            })
        });
    }

    /// Runs the next `step` of the selected model's decomposition in progress (k wraps back to
    /// 2 once the palette runs out, as in the seed).
    pub(super) fn step(&mut self, ctx: &egui::Context, step: Step) {
        let Some((target, model)) = self.target() else {
            return;
        };
        let session = (self.scene.selected_mut()).and_then(|r| r.state.session.take());
        let Some(session) = session else {
            return self.status = "Decompose first (d)".into();
        };
        // The seed wraps k back to 2 when it runs out of colours.
        if step == Step::IncrementK && session.k() >= PATCH_PALETTE.len() {
            self.status = format!(
                "k reset to 2 (the palette has {} colours)",
                PATCH_PALETTE.len()
            );
            return self.decompose(ctx);
        }
        let what = match step {
            Step::Partition => "Partitioning",
            Step::IncrementK => "Adding a patch to",
            Step::Recluster => "Reclustering",
        };
        let name = format!("{what} {model}");
        self.start(ctx, JobKind::Step, name, move |_| {
            let mut session = session;
            match step {
                Step::Partition => session.partition(),
                Step::IncrementK => {
                    if !session.increment_k() {
                        return Err("no face is left to become a representative".into());
                    }
                }
                Step::Recluster => {
                    session.recluster();
                }
            }
            Ok(Outcome::Session { target, session })
        });
    }

    /// The full hierarchical decomposition of the selected model, with progress, cancellable.
    pub(super) fn auto(&mut self, ctx: &egui::Context) {
        let detail = self.params.detail;
        self.auto_at(ctx, detail);
    }

    /// [`Self::auto`] with the tree made at `detail` (the slider's, or the finest when the
    /// slider has moved finer than the tree it shows).
    pub(super) fn auto_at(&mut self, ctx: &egui::Context, detail: decompose::Detail) {
        let Some((target, model)) = self.target() else {
            return self.status = "Nothing to decompose: open a mesh first".into();
        };
        let params = decompose::Params {
            detail,
            ..self.params.clone()
        };
        let name = format!("Decomposing {model}");
        self.start(ctx, JobKind::Auto, name, move |progress| {
            let decomposition = decompose::segment_staged(
                &target.mesh,
                &params,
                progress.cancel_flag(),
                &mut |stage, f| progress.set_in(stage.words(), f),
            )
            .map_err(|e| e.to_string())?;
            Ok(Outcome::Auto {
                target,
                decomposition: Box::new(decomposition),
                params,
            })
        });
    }

    /// Why the selected model cannot be cut now, if it cannot.
    pub fn cut_blocker(&self) -> Option<String> {
        let Some(model) = self.selected_model() else {
            return Some("no model selected".into());
        };
        let fuzzy = model.labels().iter().filter(|l| l.is_none()).count();
        if fuzzy == model.labels().len() {
            return Some("not decomposed yet".into());
        }
        if fuzzy > 0 {
            return Some(format!(
                "{fuzzy} faces are still fuzzy: partition them first (p)"
            ));
        }
        None
    }

    /// Cuts the selected model into one part per patch, once every face has a label.
    pub(super) fn cut(&mut self, ctx: &egui::Context) {
        if let Some(reason) = self.cut_blocker() {
            return self.status = format!("Cannot cut: {reason}");
        }
        let (Some((target, model)), Some(selected)) = (self.target(), self.selected_model()) else {
            return;
        };
        let labels: Vec<u32> = selected.labels().iter().map(|l| l.unwrap_or(0)).collect();
        let name = format!("Cutting {model}");
        self.start(ctx, JobKind::Cut, name, move |_| {
            let parts =
                halfedge::cut::cut_by_labels(&target.mesh, &labels).map_err(|e| e.to_string())?;
            Ok(Outcome::Parts { target, parts })
        });
    }

    /// One step of Loop subdivision of the selected model.
    pub(super) fn subdivide(&mut self, ctx: &egui::Context) {
        let Some((target, model)) = self.target() else {
            return;
        };
        let name = format!("Subdividing {model}");
        self.start(ctx, JobKind::Subdivide, name, move |_| {
            let mesh =
                halfedge::subdivide::loop_subdivide(&target.mesh).map_err(|e| e.to_string())?;
            Ok(Outcome::Remeshed {
                target,
                mesh: Box::new(mesh),
                children_per_face: 4,
            })
        });
    }

    /// Fills the highlighted hole on the worker: the minimal triangulation is cubic in the
    /// loop's length, too slow for a frame on a large hole.
    pub(super) fn fill_hole(&mut self, ctx: &egui::Context) {
        let (Some((target, model)), Some(selected)) = (self.target(), self.selected_model()) else {
            return;
        };
        let Some(&h) = selected.highlighted_loop.as_ref().and_then(|l| l.first()) else {
            return self.status = "Find a hole first (h)".into();
        };
        let method = self.fill;
        let name = format!("Filling a hole of {model}");
        self.start(ctx, JobKind::FillHole, name, move |_| {
            let mesh = match method {
                FillMethod::Fan => halfedge::holes::fill_hole_fan(&target.mesh, h),
                FillMethod::Minimal => halfedge::holes::fill_hole_minimal(&target.mesh, h),
            }
            .map_err(|e| format!("Fill hole: {e}"))?;
            Ok(Outcome::Filled {
                target,
                mesh: Box::new(mesh),
            })
        });
    }

    /// The selected model's record and labels when every face has one.
    fn complete_labels(&self) -> Result<(&ModelRecord, Vec<u32>), String> {
        if let Some(reason) = self.cut_blocker() {
            return Err(format!("cannot export the patches: {reason}"));
        }
        let record = self.selected_record().ok_or("no model selected")?;
        let labels = record
            .model
            .labels()
            .iter()
            .map(|l| l.unwrap_or(0))
            .collect();
        Ok((record, labels))
    }

    /// Writes the selected model's patches to `path` (a folder for [`Export::Parts`]) on
    /// the worker, as `segment` writes them ([`crate::export`]): a million-face mesh takes
    /// longer than a frame. Each file is written to a temporary beside it and renamed, so a
    /// failure leaves what was there. Fails at once, with the reason shown, while faces are
    /// fuzzy.
    pub(super) fn export(&mut self, ctx: &egui::Context, kind: Export, path: PathBuf) {
        let (record, labels) = match self.complete_labels() {
            Ok(found) => found,
            Err(e) => return self.fail(e),
        };
        let mesh = record.model.mesh().clone();
        let soup = record.input_soup();
        let export_name = record.export_name.clone();
        // The coloured file shows the window's colours, kept through the steps.
        let colours = record.model.patch_colours().clone();
        let name = format!("Exporting {}", record.model.name);
        self.start(ctx, JobKind::Export, name, move |_| {
            let polygons = match &soup {
                Some(soup) => Polygons::Input(soup),
                None => Polygons::Triangles,
            };
            let segmentation = Segmentation::new(&mesh, polygons, &labels)
                .map_err(|e| e.to_string())?
                .with_colours(&labels, &colours);
            let wrote = match kind {
                Export::Seg => {
                    segmentation.write_seg(&path).map_err(|e| e.to_string())?;
                    format!("Wrote {}", path.display())
                }
                Export::Coloured => {
                    segmentation
                        .write_coloured(&path)
                        .map_err(|e| e.to_string())?;
                    format!("Wrote {}", path.display())
                }
                Export::Parts => {
                    let parts = segmentation
                        .write_parts(&path, &export_name)
                        .map_err(|e| e.to_string())?;
                    format!(
                        "Wrote {} into {}",
                        count(parts.len(), "part"),
                        path.display()
                    )
                }
            };
            Ok(Outcome::Wrote(wrote))
        });
    }
}

/// Reads a mesh file and its texture (worker side).
/// Reading shows as the first 80 % of the progress bar, building the mesh as the rest.
fn load(
    path: PathBuf,
    texture_override: Option<PathBuf>,
    progress: &worker::Progress,
) -> Result<Outcome, String> {
    let soup = halfedge::io::read_with_progress(&path, &mut |f| progress.set(0.8 * f))
        .map_err(|e| e.to_string())?;
    progress.set(0.8);
    let (mesh, report) = Mesh::from_soup(&soup).map_err(|e| e.to_string())?;
    progress.set(1.0);
    if mesh.num_faces() == 0 {
        return Err(format!("{}: no faces", path.display()));
    }
    let repairs = if report.is_clean() {
        String::new()
    } else {
        report.summary()
    };
    let (texture, texture_error) = match texture_override.or_else(|| soup.texture.clone()) {
        Some(t) => match image::open(&t) {
            Ok(img) => (Some(img.to_rgba8()), None),
            Err(e) => (None, Some(format!("texture {}: {e}", t.display()))),
        },
        None => (None, None),
    };
    Ok(Outcome::Loaded(Box::new(LoadedFile {
        path,
        soup,
        mesh,
        repairs,
        texture,
        texture_error,
    })))
}

/// The finest detail the window's slider reaches.
pub(super) const FINEST: decompose::Detail = decompose::Detail::Value(1.0);
