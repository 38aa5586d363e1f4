//! The meshseg window: look at a mesh, decompose it step by step (the seed program's keys) or
//! automatically, cut it into parts, repair and animate them.
//!
//! [`MeshsegApp`] holds the scene and the session; [`MeshsegApp::ui`] draws one frame and
//! is what both eframe (`main.rs`) and the egui_kittest tests call. The GUI holds no
//! algorithm: every operation calls `halfedge` or `decompose`, the long ones on a
//! [`worker::Job`] thread while the view keeps drawing.
//!
//! - [`model`]: one record per model, under a stable [`ModelId`].
//! - [`view3d`]: the 3D viewport (renderer output as an egui texture, camera, picking).
//! - [`panels`]: menus, side panel, inspector, status bar, Help.
//! - [`shortcuts`]: the seed's hotkeys as one table.
//! - [`animation`]: keyframes and transform interpolation.
//! - [`file_browser`]: the window's own file browser, where no native dialog answers.
//! - [`worker`]: background jobs.
//! - [`edit`]: the Correct tools (split, merge, brush and snap; `.seg` files; comparison
//!   with a reference).
//! - [`history`]: undo and redo of label edits and of the operations that change a mesh or
//!   a transform.
//!
//! File ▸ Export writes what `segment` writes, through [`crate::export`]: the same names and
//! the same bytes for the same mesh and labels, one label per polygon of the file while a
//! model's mesh is the one built from it (see [`ModelRecord::export_polygons`]).

pub mod animation;
pub mod edit;
pub mod file_browser;
pub mod history;
pub mod model;
pub mod panels;
pub mod shortcuts;
pub mod view3d;
pub mod worker;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::{Receiver, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use decompose::interactive::Interactive;
use decompose::{Decomposition, Params};
use glam::{Quat, Vec3};
use halfedge::cut::Part;
use halfedge::{FaceId, Mesh};
use serde::{Deserialize, Serialize};

use crate::export::{self, Polygons, Segmentation};
use crate::render::{DisplayOptions, Model, PATCH_PALETTE, PatchColours, Scene};
use animation::{Animation, Keyframe, Trs};
use file_browser::{BrowseFor, Browsed, FileBrowser};
use model::ModelIds;
pub use model::{ModelId, ModelRecord, ModelState};
use shortcuts::{Action, TapDetector};
use view3d::Viewport;
use worker::{Job, LoadedFile, Outcome, Poll, Target};

/// What the window opens with.
#[derive(Clone, Debug, Default)]
pub struct Launch {
    /// Mesh to open at start.
    pub mesh: Option<PathBuf>,
    /// Texture for it, instead of the one its OBJ names.
    pub texture: Option<PathBuf>,
    /// Decompose the mesh, write a PNG of the window here, and close.
    pub screenshot: Option<PathBuf>,
}

/// Which transform the arrow keys apply (the seed's Alt cycles them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum TransformMode {
    /// Move along the axis.
    #[default]
    Translate,
    /// Grow or shrink along the axis.
    Scale,
    /// Turn about the axis.
    Rotate,
}

/// How the highlighted hole is filled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum FillMethod {
    /// A new centre vertex joined to every loop edge (the seed's method).
    #[default]
    Fan,
    /// The triangulation of the loop minimising dihedral angles, then area (Liepa).
    Minimal,
}

/// What survives a restart (with eframe's persistence; egui keeps the panel sizes and the
/// window geometry itself). The default shows patch colours, not the texture (`t`).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Persisted {
    /// Display toggles.
    pub display: DisplayOptions,
    /// Recently opened files, newest first.
    pub recent: Vec<PathBuf>,
    /// Decomposition parameters.
    pub params: Params,
    /// Hole filling method.
    pub fill: FillMethod,
}

/// Something the panels ask for; run after the frame's UI, when nothing is borrowed.
#[derive(Clone, Debug)]
pub enum Command {
    /// A shortcut's action.
    Act(Action),
    /// Open this file.
    Open(PathBuf),
    /// The full hierarchical decomposition of the selected model.
    Auto,
    /// Show the tree cut at this depth.
    ShowDepth(usize),
    /// Show one node of the tree.
    ShowNode(usize),
    /// Stop the running job.
    Cancel,
    /// Previous hole.
    PreviousHole,
    /// Reset the selected model's transform.
    ResetTransform,
    /// Delete a keyframe.
    DeleteKeyframe(usize),
    /// Ask (with a file dialog) where to export the selected model's patches.
    AskExport(Export),
    /// Export the selected model's patches to this file (a folder for [`Export::Parts`]).
    Export(Export, PathBuf),
    /// Save a PNG of the window.
    SaveScreenshot,
    /// A Correct tool's request.
    Edit(edit::EditCommand),
}

/// Where a file dialog's answer goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogPurpose {
    /// A mesh to open.
    Open,
    /// A segmentation of the selected model to open.
    OpenSeg,
    /// A reference segmentation to compare with.
    Reference,
    /// Where to export the selected model's patches.
    Export(Export),
    /// Where to save a screenshot.
    Screenshot,
}

/// A native dialog that answers "nothing chosen" sooner than this after it opened was never
/// shown: no person cancels that fast.
const DIALOG_NEVER_SHOWN: Duration = Duration::from_millis(400);

/// Whether a native file dialog may answer: rfd asks the XDG desktop portal over the session
/// bus, then falls back to zenity. `MESHSEG_FILE_DIALOG=builtin` always uses the window's own.
fn native_dialog_may_answer() -> bool {
    if std::env::var("MESHSEG_FILE_DIALOG").is_ok_and(|v| v == "builtin") {
        return false;
    }
    let bus = std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|a| !a.is_empty());
    let zenity = std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join("zenity").is_file()));
    bus || zenity
}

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

/// The `--screenshot` run: load, decompose, wait for the picture to settle, shoot, close.
#[derive(Debug)]
enum ScreenshotStage {
    Loading,
    Decomposing,
    Settling(u32),
    Waiting,
}

/// Outcome of a `--screenshot` run, read by `main` after the window closed.
pub type ScreenshotResult = Arc<Mutex<Option<Result<(), String>>>>;

/// The application: scene, per-model state, job, dialogs, and the display of it all.
pub struct MeshsegApp {
    /// What is drawn: one record per model, each with its state beside it.
    pub scene: Scene<ModelRecord>,
    /// The 3D view.
    pub viewport: Viewport,
    /// Decomposition parameters (the sliders).
    pub params: Params,
    /// Recently opened files.
    pub recent: Vec<PathBuf>,
    /// Hole filling method.
    pub fill: FillMethod,
    /// What the arrow keys do.
    pub mode: TransformMode,
    /// Keyframes and player.
    pub animation: Animation,
    /// The running job.
    pub job: Option<Job>,
    /// Running flag of the last cancelled job's thread (tests check it winds down).
    pub cancelled_running: Option<Arc<AtomicBool>>,
    /// An error for the user, shown until dismissed.
    pub error: Option<String>,
    /// The 3D view's last drawing error: one that repeats every frame (a mesh too large for
    /// the GPU) is shown once, so that Dismiss sticks until it changes.
    pub view_error: Option<String>,
    /// What the last operation did.
    pub status: String,
    /// Last operation's name and time.
    pub last_op: Option<(String, Duration)>,
    /// Distance path of the last decomposition.
    pub last_path: Option<String>,
    /// Face shown in the inspector: (index into `scene.models`, face).
    pub inspected: Option<(usize, FaceId)>,
    /// The Help window is open.
    pub show_help: bool,
    /// Frames drawn (for tests: the UI keeps stepping while a job runs).
    pub frames: u64,
    /// Whether Open and the saves try the native file dialog first: false where none can
    /// answer (no desktop portal and no zenity) or one failed; then the window's own
    /// [`FileBrowser`] opens instead.
    pub native_dialogs: bool,
    /// Which models get a level of detail to draw while the view moves.
    pub lod_policy: crate::render::LodPolicy,
    /// The window's own file browser while it is open, and what its answer is for.
    pub browser: Option<(DialogPurpose, FileBrowser)>,
    /// The Correct tools, undo and redo, the references.
    pub correct: edit::Correct,
    taps: TapDetector,
    model_ids: ModelIds,
    commands: Vec<Command>,
    /// The native dialog's answer to come, what it is for, and when it opened.
    dialog: Option<(DialogPurpose, Receiver<Option<PathBuf>>, Instant)>,
    screenshot_to: Arc<Mutex<Option<PathBuf>>>,
    screenshot_plan: Option<(PathBuf, ScreenshotStage)>,
    screenshot_result: ScreenshotResult,
    pending_texture: Option<PathBuf>,
}

impl MeshsegApp {
    /// The app drawing with `render_state` (None: no 3D view), restoring `persisted`, and
    /// opening what `launch` names. `ctx` runs the jobs' wake-ups.
    pub fn new(
        ctx: &egui::Context,
        render_state: Option<egui_wgpu::RenderState>,
        persisted: Persisted,
        launch: Launch,
    ) -> Self {
        let mut app = Self {
            scene: Scene {
                options: persisted.display,
                ..Scene::default()
            },
            viewport: Viewport::new(render_state),
            params: persisted.params,
            recent: (persisted.recent.iter())
                .map(|p| file_browser::normalised(p))
                .collect(),
            fill: persisted.fill,
            mode: TransformMode::default(),
            animation: Animation::default(),
            job: None,
            cancelled_running: None,
            error: None,
            view_error: None,
            status: "Ready — press F1 for the keys".into(),
            last_op: None,
            last_path: None,
            inspected: None,
            show_help: false,
            frames: 0,
            native_dialogs: native_dialog_may_answer(),
            lod_policy: crate::render::LodPolicy::default(),
            browser: None,
            correct: edit::Correct::default(),
            taps: TapDetector::default(),
            model_ids: ModelIds::default(),
            commands: Vec::new(),
            dialog: None,
            screenshot_to: Arc::new(Mutex::new(None)),
            screenshot_plan: None,
            screenshot_result: Arc::new(Mutex::new(None)),
            pending_texture: launch.texture,
        };
        if let Some(path) = launch.screenshot {
            app.screenshot_plan = Some((path, ScreenshotStage::Loading));
        }
        if let Some(mesh) = launch.mesh {
            app.open(ctx, mesh);
        }
        app
    }

    /// Where main reads the `--screenshot` outcome.
    pub fn screenshot_result(&self) -> ScreenshotResult {
        self.screenshot_result.clone()
    }

    /// What to persist.
    pub fn persisted(&self) -> Persisted {
        Persisted {
            display: self.scene.options,
            recent: self.recent.clone(),
            params: self.params.clone(),
            fill: self.fill,
        }
    }

    /// Whether a job runs.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// The selected model's fuzzy (unassigned) faces.
    pub fn fuzzy_count(&self) -> usize {
        self.selected_model()
            .map_or(0, |m| m.labels().iter().filter(|l| l.is_none()).count())
    }

    /// The selected model's record.
    pub fn selected_record(&self) -> Option<&ModelRecord> {
        self.scene.selected.and_then(|i| self.scene.models.get(i))
    }

    /// The selected model.
    pub fn selected_model(&self) -> Option<&Model> {
        self.selected_record().map(|r| &r.model)
    }

    /// The index in the scene of the model `id`.
    pub fn index_of(&self, id: ModelId) -> Option<usize> {
        self.scene.models.iter().position(|r| r.id == id)
    }

    /// Queues a command, as a button does.
    pub fn command(&mut self, command: Command) {
        self.commands.push(command);
    }

    /// Draws one frame and runs what it asked for.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.frames += 1;
        self.poll_job(&ctx);
        self.poll_dialog(&ctx);
        for record in &mut self.scene.models {
            record.update_lod(&self.lod_policy, &ctx);
        }
        self.take_dropped_files(&ctx);
        self.run_screenshot_plan(&ctx);

        // Shortcuts whenever no text field has the keyboard. A button or other widget that
        // egui's Tab (or arrow) navigation focused lets it go, so that Tab selects the next
        // model and letters stay shortcuts. While a file dialog is open, its keys are its
        // own: the window's browser, and a native dialog too, whose window may take a moment
        // to show (or fail and hand over to the browser) while the keys meant for it come.
        let typing = ctx.text_edit_focused();
        if !typing && let Some(id) = ctx.memory(|m| m.focused()) {
            ctx.memory_mut(|m| m.surrender_focus(id));
        }
        if !typing && self.browser.is_none() && self.dialog.is_none() {
            let actions = shortcuts::collect(&ctx, &mut self.taps);
            self.commands.extend(actions.into_iter().map(Command::Act));
        }

        let dt = ctx.input(|i| i.stable_dt).min(0.1);
        if self.animation.playing {
            self.animation.advance(dt);
            for record in &mut self.scene.models {
                if let Some(m) = self.animation.transform(record.id) {
                    record.model.transform = m;
                }
            }
            if !self.animation.playing {
                self.sync_trs_from_models();
            }
        }

        panels::show(self, ui);

        for command in std::mem::take(&mut self.commands) {
            self.run(&ctx, command);
        }
        self.rescore(&ctx);
        // Keep drawing while something moves on its own: the job's progress bar and the
        // player. Otherwise egui sleeps until input, which is what an idle viewer should do.
        if self.job.is_some() || self.animation.playing || self.dialog.is_some() {
            ctx.request_repaint();
        }
    }

    fn run(&mut self, ctx: &egui::Context, command: Command) {
        if !matches!(command, Command::Edit(_)) {
            self.hide_disagreement();
        }
        match command {
            Command::Edit(c) => self.run_edit(ctx, c),
            Command::Act(action) => self.act(ctx, action),
            Command::Open(path) => self.open(ctx, path),
            Command::Auto => self.auto(ctx),
            Command::ShowDepth(d) => self.show_depth(d),
            Command::ShowNode(n) => self.show_node(n),
            Command::Cancel => self.cancel_job(),
            Command::PreviousHole => self.next_hole(-1),
            Command::ResetTransform => {
                if let Some(record) = self
                    .scene
                    .selected
                    .and_then(|i| self.scene.models.get_mut(i))
                {
                    let before = record.state.trs;
                    record.state.trs = Trs::default();
                    record.model.transform = Trs::default().matrix();
                    let id = record.id;
                    (self.correct.history).record_transform(
                        "reset transform",
                        id,
                        before,
                        Trs::default(),
                    );
                }
            }
            Command::DeleteKeyframe(k) => {
                if k < self.animation.keyframes.len() {
                    self.animation.keyframes.remove(k);
                    if !self.animation.can_play() {
                        self.animation.playing = false;
                    }
                }
            }
            Command::AskExport(kind) => self.ask_path(ctx, DialogPurpose::Export(kind)),
            Command::Export(kind, path) => self.export(ctx, kind, path),
            Command::SaveScreenshot => self.ask_path(ctx, DialogPurpose::Screenshot),
        }
    }

    fn act(&mut self, ctx: &egui::Context, action: Action) {
        let o = &mut self.scene.options;
        match action {
            Action::ToggleFaces => o.faces = !o.faces,
            Action::ToggleEdges => o.edges = !o.edges,
            Action::ToggleVertices => o.vertices = !o.vertices,
            Action::ToggleDualGraph => o.dual_graph = !o.dual_graph,
            Action::ToggleNormals => o.normals = !o.normals,
            Action::ToggleTexture => o.texture = !o.texture,
            Action::ToggleInverted => o.inverted = !o.inverted,
            Action::ToggleBoundaries => o.boundaries = !o.boundaries,
            Action::FrameAll => self.viewport.fit(&self.scene),
            Action::Decompose => self.decompose(ctx),
            Action::Partition => self.step(ctx, Step::Partition),
            Action::IncrementK => self.step(ctx, Step::IncrementK),
            Action::Recluster => self.step(ctx, Step::Recluster),
            Action::Cut => self.cut(ctx),
            Action::SelectNext => {
                let n = self.scene.models.len();
                if n > 0 {
                    self.scene.selected = Some(self.scene.selected.map_or(0, |s| (s + 1) % n));
                }
            }
            Action::Subdivide => self.subdivide(ctx),
            Action::NextTransformMode => {
                self.mode = match self.mode {
                    TransformMode::Translate => TransformMode::Scale,
                    TransformMode::Scale => TransformMode::Rotate,
                    TransformMode::Rotate => TransformMode::Translate,
                };
                self.status = format!(
                    "Transform mode: {}",
                    match self.mode {
                        TransformMode::Translate => "move",
                        TransformMode::Scale => "scale",
                        TransformMode::Rotate => "rotate",
                    }
                );
            }
            Action::Nudge(axis, sign) => self.nudge(axis, sign as f32),
            Action::NextHole => self.next_hole(1),
            Action::FillHole => self.fill_hole(ctx),
            Action::AddKeyframe => {
                self.animation.keyframes.push(Keyframe {
                    transforms: (self.scene.models.iter())
                        .map(|r| (r.id, r.model.transform))
                        .collect(),
                });
                self.status = format!("Keyframe {} added", self.animation.keyframes.len());
            }
            Action::ToggleAnimation => {
                if self.animation.playing {
                    self.animation.playing = false;
                    self.sync_trs_from_models();
                } else if self.animation.can_play() {
                    self.animation.playing = true;
                    if self.animation.time >= self.animation.duration() {
                        self.animation.time = 0.0;
                    }
                } else {
                    self.status = "Add two keyframes first (/)".into();
                }
            }
            Action::Open => self.ask_path(ctx, DialogPurpose::Open),
            Action::Help => self.show_help = !self.show_help,
            Action::Undo => self.run_edit(ctx, edit::EditCommand::Undo),
            Action::Redo => self.run_edit(ctx, edit::EditCommand::Redo),
        }
    }

    // ---- jobs ----

    /// Starts `work` as the one job, cancelling the one before ("a new run cancels the old").
    fn start(
        &mut self,
        ctx: &egui::Context,
        name: String,
        work: impl FnOnce(&worker::Progress) -> Result<Outcome, String> + Send + 'static,
    ) {
        self.cancel_job();
        match Job::spawn(name, ctx, work) {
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

    fn poll_job(&mut self, ctx: &egui::Context) {
        let Some(job) = &self.job else {
            return;
        };
        let Poll::Done(result) = job.poll() else {
            return;
        };
        let name = job.name.clone();
        let elapsed = job.elapsed();
        self.job = None;
        self.hide_disagreement();
        self.last_op = Some((name.clone(), elapsed));
        match result {
            Ok(outcome) => {
                self.status = format!("{name}: done in {:.2} s", elapsed.as_secs_f64());
                if let Err(e) = self.apply(ctx, outcome) {
                    self.fail(e);
                }
            }
            Err(e) => self.fail(format!("{name}: {e}")),
        }
    }

    /// Shows an error; the scene stays as it was.
    fn fail(&mut self, message: String) {
        self.status = message.clone();
        self.error = Some(message);
        if let Some((_, ScreenshotStage::Loading | ScreenshotStage::Decomposing)) =
            &self.screenshot_plan
        {
            self.finish_screenshot(Err(self.status.clone()));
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

    /// Gives model `i` a new mesh (subdivided or filled) with `labels` and `representatives`
    /// carried over. The session's distances and the tree index the old faces, so they go;
    /// so do the file's polygons, which no longer describe the mesh.
    ///
    /// The new mesh goes into a new record of the same id, and the old record into the
    /// history, whole, so that Undo brings back the old mesh with its session and tree.
    fn replace_mesh(
        &mut self,
        i: usize,
        name: &str,
        mesh: Box<Mesh>,
        labels: Vec<Option<u32>>,
        representatives: Vec<FaceId>,
    ) -> Result<(), String> {
        let old = &self.scene.models[i];
        let mut model = old.model.clone();
        model.highlighted_loop = None;
        model.set_mesh(Arc::from(mesh));
        model.set_labels(labels).map_err(|e| e.to_string())?;
        model.representatives = representatives;
        let state = ModelState {
            trs: old.state.trs,
            ..ModelState::default()
        };
        let record = ModelRecord::derived(old.id, model, state, old.export_name.clone());
        let id = record.id;
        let old = std::mem::replace(&mut self.scene.models[i], record);
        let change = history::Change::Records {
            records: vec![old],
            now: vec![id],
        };
        self.correct.history.push(name, change);
        self.inspected = None;
        Ok(())
    }

    /// Where in the scene the model a result is for is, if it is still there and still
    /// holds the mesh the job read.
    fn still_there(&self, target: &Target) -> Result<usize, String> {
        match self.index_of(target.id) {
            Some(i) if Arc::ptr_eq(self.scene.models[i].model.mesh(), &target.mesh) => Ok(i),
            _ => Err("the model changed while the operation ran; its result was dropped".into()),
        }
    }

    /// Applies a finished job's result: one function per kind of outcome.
    fn apply(&mut self, ctx: &egui::Context, outcome: Outcome) -> Result<(), String> {
        match outcome {
            Outcome::Loaded(file) => {
                self.apply_loaded(ctx, *file);
                Ok(())
            }
            Outcome::Session { target, session } => self.apply_session(&target, session),
            Outcome::Auto {
                target,
                decomposition,
            } => self.apply_auto(&target, decomposition),
            Outcome::Remeshed {
                target,
                mesh,
                children_per_face,
            } => self.apply_remeshed(&target, mesh, children_per_face),
            Outcome::Filled { target, mesh } => self.apply_filled(&target, mesh),
            Outcome::Wrote(what) => {
                self.status = what;
                Ok(())
            }
            Outcome::Parts { target, parts } => self.apply_parts(&target, parts),
            Outcome::Corrected(corrected) => self.apply_corrected(*corrected),
        }
    }

    /// A file was read: it replaces the scene, and the keyframes go with the old models.
    fn apply_loaded(&mut self, ctx: &egui::Context, file: LoadedFile) {
        let LoadedFile {
            path,
            soup,
            mesh,
            repairs,
            texture,
            texture_error,
        } = file;
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into(),
        );
        let export_name = path
            .file_stem()
            .map_or_else(|| "model".to_string(), |s| s.to_string_lossy().into());
        let mut model = Model::new(name, Arc::new(mesh));
        model.set_texture(texture.map(Arc::new));
        let id = self.model_ids.issue();
        let record = ModelRecord::from_file(id, model, Arc::new(soup), export_name);
        self.scene.models = vec![record];
        self.scene.selected = Some(0);
        self.animation = Animation::default();
        self.correct.new_scene();
        self.inspected = None;
        self.viewport.fit(&self.scene);
        // Recent paths are absolute and without `..`, so one file is listed once.
        let path = std::fs::canonicalize(&path).unwrap_or_else(|_| file_browser::normalised(&path));
        self.recent.retain(|p| p != &path);
        self.recent.insert(0, path);
        self.recent.truncate(10);
        if !repairs.is_empty() {
            self.status = format!("{} (repaired: {repairs})", self.status);
        }
        if let Some(e) = texture_error {
            self.error = Some(e);
        }
        if let Some((_, stage @ ScreenshotStage::Loading)) = &mut self.screenshot_plan {
            *stage = ScreenshotStage::Decomposing;
            self.auto(ctx);
        }
    }

    /// A step of the interactive decomposition ran: its labels and representatives show.
    fn apply_session(&mut self, target: &Target, session: Box<Interactive>) -> Result<(), String> {
        let i = self.still_there(target)?;
        let record = &mut self.scene.models[i];
        let (before, reps_before) = (
            record.model.labels().to_vec(),
            record.model.representatives.clone(),
        );
        record
            .model
            .set_labels(session.labels())
            .map_err(|e| e.to_string())?;
        record.model.representatives = session
            .representatives()
            .iter()
            .map(|&f| FaceId::new(f as usize))
            .collect();
        self.last_path = Some(path_words(session.path()).into());
        self.status = format!(
            "{} — k = {}, {} fuzzy faces",
            self.status,
            session.k(),
            session.fuzzy_count()
        );
        let step = format!("decomposition step (k = {})", session.k());
        record.state.session = Some(session);
        record.state.decomposition = None;
        let record = &self.scene.models[i];
        (self.correct.history).record_labels(step, record, &before, reps_before)
    }

    /// The automatic decomposition finished: its leaves show as patches.
    fn apply_auto(
        &mut self,
        target: &Target,
        decomposition: Box<Decomposition>,
    ) -> Result<(), String> {
        let i = self.still_there(target)?;
        let labels = decomposition.labels.iter().map(|&l| Some(l)).collect();
        let record = &mut self.scene.models[i];
        let (before, reps_before) = (
            record.model.labels().to_vec(),
            record.model.representatives.clone(),
        );
        record.model.set_labels(labels).map_err(|e| e.to_string())?;
        // Each leaf's representative is the one its parent's split chose for it.
        record.model.representatives = decomposition
            .leaves()
            .iter()
            .filter_map(|&leaf| {
                let parent = &decomposition.nodes[decomposition.nodes[leaf].parent?];
                let slot = parent.children.iter().position(|&c| c == leaf)?;
                parent
                    .representatives
                    .get(slot)
                    .map(|&f| FaceId::new(f as usize))
            })
            .collect();
        self.last_path = decomposition.report.root_path.map(|p| path_words(p).into());
        self.status = format!(
            "{} — {} segments, depth {}",
            self.status,
            decomposition.segments,
            decomposition.depth()
        );
        if let Some(proxy) = &decomposition.report.proxy {
            self.status = format!(
                "{} — through a proxy of {} faces (of {})",
                self.status,
                thousands(proxy.proxy_faces),
                thousands(proxy.mesh_faces)
            );
        }
        let state = &mut record.state;
        state.depth = decomposition.depth();
        state.node = None;
        state.session = None;
        state.decomposition = Some(decomposition);
        let record = &self.scene.models[i];
        (self.correct.history).record_labels(
            "automatic decomposition",
            record,
            &before,
            reps_before,
        )?;
        if let Some((_, stage @ ScreenshotStage::Decomposing)) = &mut self.screenshot_plan {
            *stage = ScreenshotStage::Settling(5);
            // The picture shows the patches themselves: smooth surfaces, no edges.
            self.scene.options.smooth_shading = true;
            self.scene.options.edges = false;
        }
        Ok(())
    }

    /// A subdivision finished: each new face takes its parent's label.
    fn apply_remeshed(
        &mut self,
        target: &Target,
        mesh: Box<Mesh>,
        children_per_face: usize,
    ) -> Result<(), String> {
        let i = self.still_there(target)?;
        let model = &self.scene.models[i].model;
        let old = model.labels().to_vec();
        let reps: Vec<FaceId> = model
            .representatives
            .iter()
            // The middle child (last of the four) sits where the parent's centroid was.
            .map(|f| FaceId::new(f.idx() * children_per_face + children_per_face - 1))
            .collect();
        let labels = (0..mesh.num_faces())
            .map(|f| old.get(f / children_per_face).copied().flatten())
            .collect();
        self.replace_mesh(i, "subdivide", mesh, labels, reps)
    }

    /// A hole was filled: the old faces keep their patch and ids, the new ones take the
    /// patch of their neighbours ([`take_neighbours_patch`]), so they do not count as fuzzy.
    fn apply_filled(&mut self, target: &Target, mesh: Box<Mesh>) -> Result<(), String> {
        let i = self.still_there(target)?;
        let model = &self.scene.models[i].model;
        let old = model.labels().len();
        let mut labels = model.labels().to_vec();
        labels.resize(mesh.num_faces(), None);
        take_neighbours_patch(&mesh, &mut labels, old);
        let reps = model.representatives.clone();
        self.replace_mesh(i, "fill a hole", mesh, labels, reps)
    }

    /// A cut finished: the model's record is replaced by one record per part, in its place,
    /// each part keeping the whole's transform, texture and keyframes.
    fn apply_parts(&mut self, target: &Target, parts: Vec<Part>) -> Result<(), String> {
        let i = self.still_there(target)?;
        let whole = self.scene.models.remove(i);
        let n = parts.len();
        let records: Vec<ModelRecord> = parts
            .into_iter()
            .map(|part| {
                let faces = part.mesh.num_faces();
                let mut model = Model::new(
                    format!("{} part {}", whole.model.name, part.label),
                    Arc::new(part.mesh),
                );
                model.transform = whole.model.transform;
                model.set_texture(whole.model.texture().cloned());
                // One label per face of the part: set_labels cannot fail here.
                let _ = model.set_labels(vec![Some(part.label); faces]);
                // The part keeps the colour its patch had.
                let slot = whole.model.patch_colours().slot(part.label);
                model.set_patch_colours(PatchColours::from_pairs(slot.map(|s| (part.label, s))));
                model.representatives = whole
                    .model
                    .representatives
                    .get(part.label as usize)
                    .and_then(|rep| part.face_map.iter().position(|f| f == rep))
                    .map(FaceId::new)
                    .into_iter()
                    .collect();
                let state = ModelState {
                    trs: whole.state.trs,
                    ..ModelState::default()
                };
                let export_name = format!("{}.part{}", whole.export_name, part.label);
                ModelRecord::derived(self.model_ids.issue(), model, state, export_name)
            })
            .collect();
        for key in &mut self.animation.keyframes {
            if let Some(t) = key.transforms.remove(&whole.id) {
                key.transforms.extend(records.iter().map(|r| (r.id, t)));
            }
        }
        let ids = records.iter().map(|r| r.id).collect();
        self.scene.models.splice(i..i, records);
        let change = history::Change::Records {
            records: vec![whole],
            now: ids,
        };
        self.correct.history.push("cut", change);
        self.scene.selected = Some(i);
        self.inspected = None;
        self.viewport.fit(&self.scene);
        self.status = format!("{} — {n} parts", self.status);
        Ok(())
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
        self.start(ctx, name, move |progress| {
            load(path, texture_override, progress)
        });
    }

    fn decompose(&mut self, ctx: &egui::Context) {
        let Some((target, model)) = self.target() else {
            return self.status = "Nothing to decompose: open a mesh first".into();
        };
        let params = self.params.clone();
        let name = format!("Decomposing {model} (k = 2)");
        self.start(ctx, name, move |_| {
            let session = Interactive::binary(&target.mesh, &params).map_err(|e| e.to_string())?;
            Ok(Outcome::Session {
                target,
                session: Box::new(session),
            })
        });
    }

    fn step(&mut self, ctx: &egui::Context, step: Step) {
        let Some((target, model)) = self.target() else {
            return;
        };
        let session = (self.scene.selected)
            .and_then(|i| self.scene.models.get_mut(i))
            .and_then(|r| r.state.session.take());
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
        self.start(ctx, name, move |_| {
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

    fn auto(&mut self, ctx: &egui::Context) {
        let Some((target, model)) = self.target() else {
            return self.status = "Nothing to decompose: open a mesh first".into();
        };
        let params = self.params.clone();
        let name = format!("Decomposing {model}");
        self.start(ctx, name, move |progress| {
            let decomposition = decompose::decompose_with(
                &target.mesh,
                &params,
                progress.cancel_flag(),
                &mut |f| progress.set(f),
            )
            .map_err(|e| e.to_string())?;
            Ok(Outcome::Auto {
                target,
                decomposition: Box::new(decomposition),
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

    fn cut(&mut self, ctx: &egui::Context) {
        if let Some(reason) = self.cut_blocker() {
            return self.status = format!("Cannot cut: {reason}");
        }
        let (Some((target, model)), Some(selected)) = (self.target(), self.selected_model()) else {
            return;
        };
        let labels: Vec<u32> = selected.labels().iter().map(|l| l.unwrap_or(0)).collect();
        let name = format!("Cutting {model}");
        self.start(ctx, name, move |_| {
            let parts =
                halfedge::cut::cut_by_labels(&target.mesh, &labels).map_err(|e| e.to_string())?;
            Ok(Outcome::Parts { target, parts })
        });
    }

    fn subdivide(&mut self, ctx: &egui::Context) {
        let Some((target, model)) = self.target() else {
            return;
        };
        let name = format!("Subdividing {model}");
        self.start(ctx, name, move |_| {
            let mesh =
                halfedge::subdivide::loop_subdivide(&target.mesh).map_err(|e| e.to_string())?;
            Ok(Outcome::Remeshed {
                target,
                mesh: Box::new(mesh),
                children_per_face: 4,
            })
        });
    }

    fn show_depth(&mut self, depth: usize) {
        let Some(record) = self
            .scene
            .selected
            .and_then(|i| self.scene.models.get_mut(i))
        else {
            return;
        };
        let Some(d) = &record.state.decomposition else {
            return;
        };
        let labels = d.labels_at_depth(depth).into_iter().map(Some).collect();
        let before = record.model.labels().to_vec();
        let _ = record.model.set_labels(labels);
        record.state.depth = depth;
        record.state.node = None;
        let reps = record.model.representatives.clone();
        let name = format!("show depth {depth}");
        let _ = self
            .correct
            .history
            .record_labels(name, record, &before, reps);
    }

    /// Shows node `n` alone: its children as patches (itself as one when a leaf), every
    /// other face grey.
    fn show_node(&mut self, n: usize) {
        let Some(record) = self
            .scene
            .selected
            .and_then(|i| self.scene.models.get_mut(i))
        else {
            return;
        };
        let Some(d) = &record.state.decomposition else {
            return;
        };
        let Some(node) = d.nodes.get(n) else {
            return;
        };
        let mut labels = vec![None; record.model.mesh().num_faces()];
        if node.children.is_empty() {
            for &f in &node.faces {
                labels[f as usize] = Some(0);
            }
        } else {
            for (c, &child) in node.children.iter().enumerate() {
                for &f in &d.nodes[child].faces {
                    labels[f as usize] = Some(c as u32);
                }
            }
        }
        let before = record.model.labels().to_vec();
        let _ = record.model.set_labels(labels);
        record.state.node = Some(n);
        let reps = record.model.representatives.clone();
        let name = format!("show node {n}");
        let _ = self
            .correct
            .history
            .record_labels(name, record, &before, reps);
    }

    fn nudge(&mut self, axis: usize, sign: f32) {
        if self.animation.playing {
            return self.status = "Stop the animation to transform (.)".into();
        }
        let Some(i) = self.scene.selected.filter(|&i| i < self.scene.models.len()) else {
            return;
        };
        let radius = self
            .scene
            .bounding_box()
            .map_or(1.0, |(lo, hi)| 0.5 * (hi - lo).length())
            .max(1e-6);
        let mut unit = Vec3::ZERO;
        unit[axis] = 1.0;
        let record = &mut self.scene.models[i];
        let before = record.state.trs;
        // Rotation and scale keep the model's own centre where it is.
        let local_centre = mesh_centre(record.model.mesh());
        let trs = &mut record.state.trs;
        let centre = trs.matrix().transform_point3(local_centre);
        match self.mode {
            TransformMode::Translate => trs.translation += unit * sign * 0.02 * radius,
            TransformMode::Scale => {
                trs.scale[axis] *= 1.05f32.powf(sign);
                trs.translation = centre - trs.rotation * (trs.scale * local_centre);
            }
            TransformMode::Rotate => {
                let turn = Quat::from_axis_angle(unit, sign * 5f32.to_radians());
                trs.rotation = (turn * trs.rotation).normalize();
                trs.translation = centre + turn * (trs.translation - centre);
            }
        }
        record.model.transform = trs.matrix();
        let (id, after) = (record.id, record.state.trs);
        let name = format!("{:?}", self.mode).to_lowercase();
        self.correct
            .history
            .record_transform(&name, id, before, after);
    }

    /// After the player moved the models, the editable parts follow their matrices.
    fn sync_trs_from_models(&mut self) {
        for record in &mut self.scene.models {
            record.state.trs = Trs::from_matrix(record.model.transform);
        }
    }

    fn next_hole(&mut self, step: isize) {
        let Some(record) = self
            .scene
            .selected
            .and_then(|i| self.scene.models.get_mut(i))
        else {
            return;
        };
        let loops = record.model.mesh().boundary_loops();
        if loops.is_empty() {
            record.model.highlighted_loop = None;
            record.state.hole = None;
            return self.status = "No holes".into();
        }
        let n = loops.len() as isize;
        let next = match record.state.hole {
            Some(h) => (h as isize + step).rem_euclid(n),
            None if step < 0 => n - 1,
            None => 0,
        } as usize;
        self.status = format!("Hole {} of {} ({} edges)", next + 1, n, loops[next].len());
        record.state.hole = Some(next);
        record.model.highlighted_loop = loops.into_iter().nth(next);
    }

    /// Fills the highlighted hole on the worker: the minimal triangulation is cubic in the
    /// loop's length, too slow for a frame on a large hole.
    fn fill_hole(&mut self, ctx: &egui::Context) {
        let (Some((target, model)), Some(selected)) = (self.target(), self.selected_model()) else {
            return;
        };
        let Some(&h) = selected.highlighted_loop.as_ref().and_then(|l| l.first()) else {
            return self.status = "Find a hole first (h)".into();
        };
        let method = self.fill;
        let name = format!("Filling a hole of {model}");
        self.start(ctx, name, move |_| {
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

    // ---- files ----

    /// What a dialog for `purpose` shows: its title, the file name it proposes, the
    /// extensions it lists, and whether it picks a file to open, one to write or a folder.
    fn dialog_plan(
        &self,
        purpose: DialogPurpose,
    ) -> (&'static str, String, &'static [&'static str], BrowseFor) {
        let stem = self
            .selected_record()
            .map_or("model", |r| r.export_name.as_str());
        match purpose {
            DialogPurpose::Open => (
                "Open a mesh",
                String::new(),
                &["obj", "off", "ply", "stl"],
                BrowseFor::Open,
            ),
            DialogPurpose::OpenSeg => (
                "Open a segmentation of the model",
                String::new(),
                &["seg"],
                BrowseFor::Open,
            ),
            DialogPurpose::Reference => (
                "Open a reference segmentation",
                String::new(),
                &["seg"],
                BrowseFor::Open,
            ),
            DialogPurpose::Export(Export::Seg) => (
                "Export the segmentation",
                export::seg_file_name(stem),
                &["seg"],
                BrowseFor::Save,
            ),
            DialogPurpose::Export(Export::Coloured) => (
                "Export coloured by patch",
                export::coloured_file_name(stem),
                &["ply", "obj", "off"],
                BrowseFor::Save,
            ),
            DialogPurpose::Export(Export::Parts) => (
                "Folder for the parts",
                String::new(),
                &[],
                BrowseFor::Folder,
            ),
            DialogPurpose::Screenshot => (
                "Save a screenshot",
                "meshseg.png".into(),
                &["png"],
                BrowseFor::Save,
            ),
        }
    }

    /// Asks where `purpose` goes: with the native dialog where one may answer, else (or when
    /// it did not) with the window's own browser.
    fn ask_path(&mut self, ctx: &egui::Context, purpose: DialogPurpose) {
        if self.dialog.is_some() || self.browser.is_some() {
            return;
        }
        if !self.native_dialogs {
            // Drawn from the next frame on.
            ctx.request_repaint();
            return self.open_browser(purpose);
        }
        let (title, file_name, extensions, mode) = self.dialog_plan(purpose);
        let (tx, rx) = std::sync::mpsc::channel();
        let wake = ctx.clone();
        let mut dialog = rfd::FileDialog::new().set_title(title);
        if !file_name.is_empty() {
            dialog = dialog.set_file_name(file_name);
        }
        if !extensions.is_empty() {
            dialog = dialog.add_filter(title, extensions);
        }
        // A native dialog blocks its thread: it runs on one of its own so the view keeps
        // drawing behind it.
        let spawned = std::thread::Builder::new()
            .name("meshseg file dialog".into())
            .spawn(move || {
                let path = match mode {
                    BrowseFor::Open => dialog.pick_file(),
                    BrowseFor::Folder => dialog.pick_folder(),
                    BrowseFor::Save => dialog.save_file(),
                };
                let _ = tx.send(path);
                wake.request_repaint();
            });
        match spawned {
            Ok(_) => self.dialog = Some((purpose, rx, Instant::now())),
            Err(e) => {
                self.status = format!("No file dialog ({e}): using the built-in browser");
                self.native_dialogs = false;
                ctx.request_repaint();
                self.open_browser(purpose);
            }
        }
    }

    /// Opens the window's own browser for `purpose`, in the folder of the last file opened.
    fn open_browser(&mut self, purpose: DialogPurpose) {
        let (title, file_name, extensions, mode) = self.dialog_plan(purpose);
        let folder = (self.recent.first())
            .and_then(|p| p.parent())
            .filter(|p| p.is_dir())
            .map_or_else(
                || std::env::current_dir().unwrap_or_else(|_| PathBuf::from("/")),
                Path::to_path_buf,
            );
        let browser = FileBrowser::new(title, mode, folder, &file_name, extensions);
        self.browser = Some((purpose, browser));
    }

    fn poll_dialog(&mut self, ctx: &egui::Context) {
        if let Some((purpose, browser)) = &mut self.browser {
            let purpose = *purpose;
            match browser.show(ctx) {
                Browsed::Pending => {}
                Browsed::Cancelled => self.browser = None,
                Browsed::Chosen(path) => {
                    self.browser = None;
                    self.answer(ctx, purpose, path);
                }
            }
        }
        let Some((_, rx, _)) = &self.dialog else {
            return;
        };
        let path = match rx.try_recv() {
            Ok(path) => path,
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => None,
        };
        let Some((purpose, _, opened)) = self.dialog.take() else {
            return;
        };
        match path {
            Some(path) => self.answer(ctx, purpose, path),
            None if opened.elapsed() < DIALOG_NEVER_SHOWN => {
                // No portal or zenity answered: from now on the window's own browser.
                self.native_dialogs = false;
                self.status =
                    "No file dialog answered (no desktop portal or zenity): using the built-in browser"
                        .into();
                ctx.request_repaint();
                self.open_browser(purpose);
            }
            None => {}
        }
    }

    /// Does what the chosen `path` was asked for.
    fn answer(&mut self, ctx: &egui::Context, purpose: DialogPurpose, path: PathBuf) {
        match purpose {
            DialogPurpose::Open => self.open(ctx, path),
            DialogPurpose::OpenSeg => self.run_edit(ctx, edit::EditCommand::OpenSeg(path)),
            DialogPurpose::Reference => self.run_edit(ctx, edit::EditCommand::LoadReference(path)),
            DialogPurpose::Export(kind) => self.export(ctx, kind, path),
            DialogPurpose::Screenshot => self.request_screenshot(ctx, path),
        }
    }

    fn take_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if let Some(path) = dropped.into_iter().next() {
            self.open(ctx, path);
        }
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
    fn export(&mut self, ctx: &egui::Context, kind: Export, path: PathBuf) {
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
        self.start(ctx, name, move |_| {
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
                    format!("Wrote {} parts into {}", parts.len(), path.display())
                }
            };
            Ok(Outcome::Wrote(wrote))
        });
    }

    fn request_screenshot(&mut self, ctx: &egui::Context, path: PathBuf) {
        let result = self.screenshot_result.clone();
        let closing = self.screenshot_plan.is_some();
        let ctx2 = ctx.clone();
        self.status = format!("Screenshot to {}", path.display());
        if let Ok(mut slot) = self.screenshot_to.lock() {
            *slot = Some(path.clone());
        }
        ctx.request_screenshot(move |image| {
            let saved = save_png(&image, &path);
            if closing {
                if let Ok(mut slot) = result.lock() {
                    *slot = Some(saved);
                }
                ctx2.send_viewport_cmd(egui::ViewportCommand::Close);
            } else if let Err(e) = saved {
                eprintln!("meshseg: {e}");
            }
            ctx2.request_repaint();
        });
    }

    fn run_screenshot_plan(&mut self, ctx: &egui::Context) {
        let Some((path, stage)) = &mut self.screenshot_plan else {
            return;
        };
        ctx.request_repaint();
        if let ScreenshotStage::Settling(frames) = stage {
            if *frames > 0 {
                *frames -= 1;
            } else {
                let path = path.clone();
                *stage = ScreenshotStage::Waiting;
                self.request_screenshot(ctx, path);
            }
        }
    }

    fn finish_screenshot(&mut self, result: Result<(), String>) {
        if let Ok(mut slot) = self.screenshot_result.lock() {
            *slot = Some(result);
        }
        self.screenshot_plan = None;
    }
}

/// The interactive steps after the binary split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    Partition,
    IncrementK,
    Recluster,
}

/// Gives each face from `first` on without a label the label most of its labelled
/// edge-neighbours have (ties: the lowest), over and over, so that faces reached only through
/// other new faces are labelled too. Faces with no labelled face in reach stay `None`.
fn take_neighbours_patch(mesh: &Mesh, labels: &mut [Option<u32>], first: usize) {
    loop {
        let mut changed = false;
        for f in first..labels.len().min(mesh.num_faces()) {
            if labels[f].is_some() {
                continue;
            }
            let mut around: Vec<u32> = mesh
                .face_halfedges(FaceId::new(f))
                .into_iter()
                .filter_map(|h| mesh.opposite(h))
                .filter_map(|o| labels[mesh.face(o).idx()])
                .collect();
            around.sort_unstable();
            let best = around
                .chunk_by(|a, b| a == b)
                .max_by_key(|run| (run.len(), std::cmp::Reverse(run[0])))
                .map(|run| run[0]);
            if best.is_some() {
                labels[f] = best;
                changed = true;
            }
        }
        if !changed {
            return;
        }
    }
}

/// How the distances were computed, in words.
fn path_words(path: decompose::distances::PathUsed) -> &'static str {
    use decompose::distances::PathUsed;
    match path {
        PathUsed::FloydWarshall => "exact (all pairs)",
        PathUsed::DijkstraAllPairs => "exact (from every face)",
        PathUsed::Scalable => "sampled",
    }
}

/// `n` with a comma every three digits: 1,000,000.
pub fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The centre of `mesh`'s bounding box, in its own coordinates (the origin when empty).
fn mesh_centre(mesh: &Mesh) -> Vec3 {
    let positions = mesh.positions();
    if positions.is_empty() {
        return Vec3::ZERO;
    }
    let (lo, hi) = positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    0.5 * (lo + hi)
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

/// eframe's wgpu setup with meshseg's device (see [`crate::render::device_descriptor`]):
/// indexed faces where the adapter has `PRIMITIVE_INDEX`, and its buffer limits for big
/// meshes. eframe fills in the display handle.
pub fn wgpu_setup() -> egui_wgpu::WgpuSetup {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = Arc::new(crate::render::device_descriptor);
    egui_wgpu::WgpuSetup::CreateNew(setup)
}

/// Writes a screenshot as a PNG file, all or nothing ([`halfedge::io::write_atomically`]).
fn save_png(image: &egui::ColorImage, path: &Path) -> Result<(), String> {
    let [w, h] = image.size;
    let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let img = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
        .ok_or("screenshot has the wrong number of pixels")?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| format!("encoding {}: {e}", path.display()))?;
    halfedge::io::write_atomically(path, |w| w.write_all(&png)).map_err(|e| e.to_string())
}

impl eframe::App for MeshsegApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        MeshsegApp::ui(self, ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.persisted());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keys typed while a native file dialog is on its way (its window not shown yet, or
    /// about to fail over to the built-in browser) are meant for it, not shortcuts.
    #[test]
    fn no_shortcut_fires_while_a_native_file_dialog_is_open() {
        let ctx = egui::Context::default();
        let mut app = MeshsegApp::new(&ctx, None, Persisted::default(), Launch::default());
        let press = |key| egui::RawInput {
            events: vec![egui::Event::Key {
                key,
                physical_key: None,
                pressed: true,
                repeat: false,
                modifiers: egui::Modifiers::NONE,
            }],
            ..Default::default()
        };
        let faces = app.scene.options.faces;
        let (answer, pending) = std::sync::mpsc::channel();
        app.dialog = Some((DialogPurpose::Open, pending, Instant::now()));
        // The output's texture deltas are for a painter; none here.
        let frame = |app: &mut MeshsegApp, key| {
            ctx.run_ui(press(key), |ui| app.ui(ui))
                .textures_delta
                .clear();
        };
        frame(&mut app, egui::Key::F);
        assert_eq!(app.scene.options.faces, faces, "F went to the dialog");
        assert!(app.dialog.is_some(), "still waiting for its answer");
        // Answered (nothing chosen), the letters are shortcuts again.
        drop(answer);
        app.dialog = None;
        frame(&mut app, egui::Key::F);
        assert_eq!(app.scene.options.faces, !faces, "F toggles the faces");
    }
}
