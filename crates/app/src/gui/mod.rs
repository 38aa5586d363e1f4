//! The meshseg window: look at a mesh, decompose it step by step (the seed program's keys) or
//! automatically, cut it into parts, repair and animate them.
//!
//! [`MeshsegApp`] holds the scene and the session; [`MeshsegApp::ui`] draws one frame and
//! is what both eframe (`main.rs`) and the egui_kittest tests call. The GUI holds no
//! algorithm: every operation calls `halfedge` or `decompose`, the long ones on a
//! [`worker::Job`] thread while the view keeps drawing.
//!
//! This module holds the app's state and the frame loop: each frame polls the job, the file
//! dialogs and the `--screenshot` run, draws the panels, turns keys into [`Command`]s and
//! runs the frame's commands once nothing is borrowed. What a command does lives in rooms of
//! one job each:
//!
//! - `commands.rs`: the [`Command`]s and the shortcuts' actions, and those done at once
//!   (display toggles, transforms, holes, the tree's depth and nodes, keyframes).
//! - `operations.rs`: the operations that run as a job: what each hands the worker.
//! - `outcomes.rs`: a finished job's result applied to the scene, only while its model is
//!   still there.
//! - `dialogs.rs`: the native file dialogs, the fallback to the window's own browser, and
//!   what a chosen path is for.
//! - `screenshot.rs`: the `--screenshot` run's stages and the PNG writing.
//!
//! And the parts the window is drawn with:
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
//! - [`thickness`]: Display ▸ Thickness: each model's shape diameter, measured off the
//!   frame and kept per model, as face colours, a legend and the Inspector's value.
//!
//! File ▸ Export writes what `segment` writes, through [`crate::export`]: the same names and
//! the same bytes for the same mesh and labels, one label per polygon of the file while a
//! model's mesh is the one built from it (see [`ModelRecord::export_polygons`]).

pub mod animation;
mod commands;
mod dialogs;
pub mod edit;
pub mod file_browser;
pub mod history;
pub mod model;
mod operations;
mod outcomes;
pub mod panels;
mod screenshot;
pub mod shortcuts;
pub mod thickness;
pub mod view3d;
pub mod worker;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

use decompose::Params;
use halfedge::FaceId;
use serde::{Deserialize, Serialize};

use crate::render::{DisplayOptions, Model, Scene};
use animation::Animation;
pub use commands::Command;
pub use dialogs::DialogPurpose;
use file_browser::FileBrowser;
use model::ModelIds;
pub use model::{ModelId, ModelRecord, ModelState};
pub use operations::Export;
use screenshot::Screenshots;
pub use screenshot::{MAX_SCALE, Screenshot, ScreenshotResult, ViewSize};
use shortcuts::TapDetector;
use view3d::Viewport;
use worker::Job;

/// What the window opens with.
#[derive(Clone, Debug, Default)]
pub struct Launch {
    /// Mesh to open at start.
    pub mesh: Option<PathBuf>,
    /// Texture for it, instead of the one its OBJ names.
    pub texture: Option<PathBuf>,
    /// Decompose the mesh, write a PNG of the window (or of the view alone) and close.
    pub screenshot: Option<Screenshot>,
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
    /// How large File ▸ Save view as PNG draws the view.
    pub view_size: ViewSize,
}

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
    /// How large File ▸ Save view as PNG draws the view.
    pub view_size: ViewSize,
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
    /// The folder the last dialog chose in, where the next one opens.
    pub last_folder: Option<PathBuf>,
    /// The window's own file browser while it is open, and what its answer is for.
    pub browser: Option<(DialogPurpose, FileBrowser)>,
    /// The Correct tools, undo and redo, the references.
    pub correct: edit::Correct,
    /// Display ▸ Thickness's measurements.
    pub thickness: thickness::Meter,
    taps: TapDetector,
    /// A text field had the keyboard at the end of the last frame.
    typing_last_frame: bool,
    model_ids: ModelIds,
    commands: Vec<Command>,
    /// The native dialog's answer to come, what it is for, and when it opened.
    dialog: Option<(DialogPurpose, Receiver<Option<PathBuf>>, Instant)>,
    /// The `--screenshot` run and the screenshots asked for.
    screenshots: Screenshots,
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
            view_size: persisted.view_size,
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
            native_dialogs: dialogs::native_dialog_may_answer(),
            lod_policy: crate::render::LodPolicy::default(),
            browser: None,
            last_folder: None,
            correct: edit::Correct::default(),
            thickness: thickness::Meter::default(),
            taps: TapDetector::default(),
            typing_last_frame: false,
            model_ids: ModelIds::default(),
            commands: Vec::new(),
            dialog: None,
            screenshots: Screenshots::new(launch.screenshot),
            pending_texture: launch.texture,
        };
        if let Some(mesh) = launch.mesh {
            app.open(ctx, mesh);
        }
        app
    }

    /// What to persist.
    pub fn persisted(&self) -> Persisted {
        Persisted {
            display: self.scene.options,
            recent: self.recent.clone(),
            params: self.params.clone(),
            fill: self.fill,
            view_size: self.view_size,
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

        // A button or other widget that egui's Tab (or arrow) navigation focused lets the
        // keyboard go, so that Tab selects the next model and letters stay shortcuts.
        let typing_at_start = ctx.text_edit_focused();
        if !typing_at_start && let Some(id) = ctx.memory(|m| m.focused()) {
            ctx.memory_mut(|m| m.surrender_focus(id));
        }
        let modal_at_start = self.modal_open();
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
        self.collect_shortcuts(&ctx, typing_at_start || modal_at_start);

        for command in std::mem::take(&mut self.commands) {
            self.run(&ctx, command);
        }
        // After the commands, so that a toggle, a transform or an undo of this frame is
        // seen at once; the view, drawn before them, shows what changed in the next frame.
        if self.thickness.update(&mut self.scene, &ctx) {
            ctx.request_repaint();
        }
        self.rescore(&ctx);
        self.show_selected_patches();
        // Keep drawing while something moves on its own: the player every frame, a job's
        // progress bar and seconds at JOB_FRAME, so that the frames (each one tens of
        // milliseconds of CPU with a software adapter) leave the cores to the job.
        // Otherwise egui sleeps until input, which is what an idle viewer should do.
        if self.animation.playing || self.dialog.is_some() {
            ctx.request_repaint();
        } else if self.job.is_some() {
            ctx.request_repaint_after(worker::JOB_FRAME);
        }
    }

    /// Highlights in the view the patches the panels speak of: those picked for a merge, and
    /// the patch of the face the Inspector holds (clicked, not merely hovered).
    fn show_selected_patches(&mut self) {
        for (i, record) in self.scene.models.iter_mut().enumerate() {
            let mut patches = std::collections::BTreeSet::new();
            if let Some((id, picked)) = &self.correct.merge
                && *id == record.id
            {
                patches.extend(picked.iter().copied());
            }
            if let Some((m, f)) = self.inspected
                && m == i
                && let Some(Some(label)) = record.model.labels().get(f.idx())
            {
                patches.insert(*label);
            }
            record.model.set_highlighted(patches);
        }
    }

    /// Whether a modal holds the keyboard: the window's file browser (with its "Replace?"
    /// question), or a native file dialog on its way, whose window may take a moment to show
    /// (or fail and hand over to the browser) while the keys meant for it come.
    fn modal_open(&self) -> bool {
        self.browser.is_some() || self.dialog.is_some()
    }

    /// Turns this frame's keys into shortcut commands, after the panels have drawn, and only
    /// when nothing else wanted the keyboard in this frame. One frame can carry a burst (a
    /// name typed fast, then Enter): its letters are text for the field that had the
    /// keyboard at the frame's start, at its end, or at the end of the frame before (egui
    /// drops the focus on Escape before the panels draw); and no key is a shortcut while a
    /// modal is open at the frame's start or end (`taken_at_start` says what held at the
    /// start).
    fn collect_shortcuts(&mut self, ctx: &egui::Context, taken_at_start: bool) {
        let typing_at_end = ctx.text_edit_focused();
        let taken = taken_at_start || typing_at_end || self.typing_last_frame || self.modal_open();
        self.typing_last_frame = typing_at_end;
        if taken {
            // The modifier taps still follow the keyboard, so that a Ctrl held in a field
            // and released outside it is no tap.
            ctx.input(|input| {
                self.taps.step(input);
            });
            return;
        }
        let actions = shortcuts::collect(ctx, &mut self.taps);
        self.commands.extend(actions.into_iter().map(Command::Act));
    }

    /// Shows an error; the scene stays as it was.
    fn fail(&mut self, message: String) {
        self.status = message.clone();
        self.error = Some(message);
        self.screenshot_failed();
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

/// eframe's wgpu setup with meshseg's device (see [`crate::render::device_descriptor`]):
/// indexed faces where the adapter has `PRIMITIVE_INDEX`, and its buffer limits for big
/// meshes. eframe fills in the display handle.
pub fn wgpu_setup() -> egui_wgpu::WgpuSetup {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = Arc::new(crate::render::device_descriptor);
    egui_wgpu::WgpuSetup::CreateNew(setup)
}

impl eframe::App for MeshsegApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        MeshsegApp::ui(self, ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.persisted());
    }
}
