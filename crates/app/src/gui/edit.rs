//! The window's Correct tools (issue #17): fix a segmentation by hand with
//! [`decompose::refine`], undo and redo it ([`super::history`]), open and save `.seg` files,
//! and compare with a reference segmentation.
//!
//! # Tools
//!
//! - **Split**: the first click on the model picks a face, the second a face of the same
//!   patch on the other side; the patch is cut by [`refine::split`] along its cheapest cut
//!   between them (the concave crease), on the worker thread. The first face's side keeps
//!   the label, the second's becomes a new patch.
//! - **Merge**: clicks select patches (a second click deselects); *Merge* gives them all
//!   the first one's label ([`refine::merge`]).
//! - **Brush**: a stroke paints the faces under a disc of the screen radius chosen into the
//!   chosen patch (by default the patch where the stroke starts). The disc becomes
//!   geodesic rings: from the face under the pointer, rings of edge neighbours are added
//!   while their centroids project inside the disc and they face the camera as that face
//!   does, so a stroke never jumps to a surface behind or beside the one under the pointer.
//!   On release the paint is one history entry, and with *Snap* on the boundaries within
//!   the chosen rings of the stroke move onto the best cut nearby ([`refine::snap_near`],
//!   on the worker), a second entry.
//!
//! Every tool needs labels on every face (a decomposition partitioned, or a `.seg`
//! opened); bad input (a seed in another patch, both seeds on one face, fuzzy faces) is a
//! message in the status bar, never a panic.
//!
//! # Files and comparison
//!
//! *Open .seg* reads one label per polygon of the file the model was read from (one per
//! triangle once an operation replaced its mesh), as File ▸ Export writes it
//! ([`crate::export::triangle_labels`]). *Reference .seg* loads a segmentation to compare
//! with: the Inspector shows the benchmark's scores of the model's labels against it
//! ([`decompose::metrics::evaluate`], on the worker, again after each change of the labels
//! while nothing else runs; Undo and Redo cancel a scoring in progress), and *Show
//! disagreement* greys every
//! face where the two agree. A face disagrees when the model's label there is not the
//! label that covers most of the area of the face's reference segment: the faces counted
//! by the Hamming missing rate `Rm`, so the area shown is `Rm` of the total.

use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;

use decompose::metrics::Scores;
use decompose::refine::{self, Edit};
use egui::{Color32, Pos2, Stroke as LineStroke};
use halfedge::{FaceId, Mesh};

use super::history::History;
use super::model::{ModelId, ModelRecord};
use super::worker::{Outcome, Target};
use super::{Command, MeshsegApp};
use crate::export;

/// What a click or a drag on the model does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tool {
    /// A click shows the face in the Inspector; a drag orbits.
    #[default]
    Inspect,
    /// Two clicks split a patch between them.
    Split,
    /// Clicks select patches to merge.
    Merge,
    /// A drag paints faces into a patch.
    Brush,
}

/// A request from the Correct panel, the view or a key.
#[derive(Clone, Debug)]
pub enum EditCommand {
    /// Choose a tool.
    Tool(Tool),
    /// A click on face `.1` of model `.0` (scene index) with the current tool.
    Click(usize, FaceId),
    /// Merge the selected patches.
    Merge,
    /// Forget the split's first face and the merge's selection.
    ClearSelection,
    /// Undo the last change.
    Undo,
    /// Redo the last undone change.
    Redo,
    /// Ask (with a file dialog) for a `.seg` to open on the selected model.
    AskOpenSeg,
    /// Open this `.seg` on the selected model.
    OpenSeg(PathBuf),
    /// Ask (with a file dialog) for a reference `.seg`.
    AskReference,
    /// Load this `.seg` as the selected model's reference.
    LoadReference(PathBuf),
    /// Drop the selected model's reference.
    DropReference,
    /// Show or hide where the labels and the reference disagree.
    ToggleDisagreement,
}

/// A worker's result for the Correct tools.
pub enum Corrected {
    /// New labels for a model, from a split, a snap or a `.seg` read.
    Labels {
        /// The model.
        target: Target,
        /// For the history and the status bar ("split patch 0").
        name: String,
        /// The labels after.
        after: After,
    },
    /// A reference segmentation read for a model, one label per triangle.
    Reference {
        /// The model.
        target: Target,
        /// The file's name, for the Inspector.
        file: String,
        /// One label per triangle.
        labels: Vec<u32>,
    },
    /// The benchmark scores of a model's labels against its reference.
    Scores {
        /// The model.
        target: Target,
        /// The scores.
        scores: Scores,
        /// The labels they were computed for.
        labels: Vec<u32>,
        /// The revision of those labels.
        revision: u64,
    },
}

/// How a job's new labels are given.
pub enum After {
    /// As a refinement edit of the labels the job read (refused if they changed since).
    Edit(Edit),
    /// Whole.
    Labels(Vec<u32>),
}

/// A reference segmentation of a model.
pub struct Reference {
    /// The file it came from.
    pub file: String,
    /// One label per triangle.
    pub labels: Vec<u32>,
    /// The scores of the model's labels against it, with the labels they are for.
    pub scores: Option<(Scores, Vec<u32>)>,
    /// The labels revision last looked at for scoring.
    looked_at: Option<u64>,
    /// The labels revision the scores are of.
    scored: Option<u64>,
}

/// The name of the scoring job, which Undo and Redo may cancel.
const SCORING: &str = "Scoring against the reference";

/// A brush stroke in progress.
struct Stroke {
    id: ModelId,
    label: u32,
    before: Vec<Option<u32>>,
    faces: BTreeSet<u32>,
}

/// The Correct tools' state.
pub struct Correct {
    /// The tool in use.
    pub tool: Tool,
    /// Undo and redo.
    pub history: History,
    /// The split's first face.
    pub split_first: Option<(ModelId, FaceId)>,
    /// The patches selected for a merge, and their model.
    pub merge: Option<(ModelId, Vec<u32>)>,
    /// The brush's radius in points.
    pub brush_radius: f32,
    /// The patch the brush paints into; `None`: the patch where a stroke starts.
    pub paint_label: Option<u32>,
    /// Snap a stroke's boundaries afterwards.
    pub snap: bool,
    /// Rings of faces around a stroke that a snap moves boundaries within.
    pub snap_rings: u32,
    /// Reference segmentations, by model.
    pub references: HashMap<ModelId, Reference>,
    /// The disagreement view is on.
    pub show_disagreement: bool,
    stroke: Option<Stroke>,
    /// The model whose agreeing faces the disagreement view greys, while it shows.
    greyed: Option<ModelId>,
}

impl Default for Correct {
    fn default() -> Self {
        Self {
            tool: Tool::Inspect,
            history: History::default(),
            split_first: None,
            merge: None,
            brush_radius: 12.0,
            paint_label: None,
            snap: true,
            snap_rings: 4,
            references: HashMap::new(),
            show_disagreement: false,
            stroke: None,
            greyed: None,
        }
    }
}

impl Correct {
    /// A new scene: the history, the references and the selections go; the tool and the
    /// brush's settings stay.
    pub fn new_scene(&mut self) {
        *self = Self {
            tool: self.tool,
            brush_radius: self.brush_radius,
            paint_label: None,
            snap: self.snap,
            snap_rings: self.snap_rings,
            ..Self::default()
        };
    }
}

/// One label per face, or how many faces are fuzzy.
pub fn complete(labels: &[Option<u32>]) -> Result<Vec<u32>, usize> {
    let fuzzy = labels.iter().filter(|l| l.is_none()).count();
    if fuzzy > 0 {
        return Err(fuzzy);
    }
    Ok(labels.iter().map(|l| l.unwrap_or(0)).collect())
}

/// The faces where `ours` disagrees with `reference` (see the module docs): for each
/// reference segment, the faces outside the label of `ours` that covers most of its area
/// (the smallest such label on a tie).
pub fn disagreement(ours: &[u32], reference: &[u32], areas: &[f64]) -> Vec<bool> {
    let mut overlap: HashMap<(u32, u32), f64> = HashMap::new();
    for ((&o, &r), &a) in ours.iter().zip(reference).zip(areas) {
        *overlap.entry((r, o)).or_default() += a;
    }
    let mut best: HashMap<u32, (f64, u32)> = HashMap::new();
    for (&(r, o), &a) in &overlap {
        let slot = best.entry(r).or_insert((a, o));
        if a > slot.0 || (a == slot.0 && o < slot.1) {
            *slot = (a, o);
        }
    }
    ours.iter()
        .zip(reference)
        .map(|(&o, r)| best.get(r).is_some_and(|&(_, b)| b != o))
        .collect()
}

/// The faces a brush disc covers: from `hit`, rings of edge neighbours whose centroids
/// `project` inside the disc of `radius` around `centre` and that face the same way on the
/// screen as `hit` (the sign of their projected area). `project` gives a point's screen
/// position, `None` behind the camera.
pub fn brush_faces(
    mesh: &Mesh,
    hit: FaceId,
    centre: Pos2,
    radius: f32,
    project: impl Fn(glam::Vec3) -> Option<Pos2>,
) -> Vec<u32> {
    let facing = |f: FaceId| {
        let [a, b, c] = mesh.face_positions(f).map(&project);
        let (Some(a), Some(b), Some(c)) = (a, b, c) else {
            return 0.0;
        };
        (b - a).x * (c - a).y - (b - a).y * (c - a).x
    };
    let side = facing(hit).signum();
    let inside = |f: FaceId| {
        project(mesh.face_centroid(f)).is_some_and(|p| p.distance(centre) <= radius)
            && facing(f).signum() == side
    };
    let mut seen = BTreeSet::from([hit.idx() as u32]);
    let mut ring = vec![hit];
    while !ring.is_empty() {
        let mut next = Vec::new();
        for f in ring {
            for g in mesh.face_neighbours(f).into_iter().flatten() {
                if !seen.contains(&(g.idx() as u32)) && inside(g) {
                    seen.insert(g.idx() as u32);
                    next.push(g);
                }
            }
        }
        ring = next;
    }
    seen.into_iter().collect()
}

impl MeshsegApp {
    /// Runs a Correct command.
    pub(super) fn run_edit(&mut self, ctx: &egui::Context, command: EditCommand) {
        if !matches!(command, EditCommand::ToggleDisagreement) {
            self.hide_disagreement();
        }
        match command {
            EditCommand::Tool(tool) => {
                self.correct.tool = tool;
                self.correct.split_first = None;
                self.viewport.tool_drag = tool == Tool::Brush;
                self.status = match tool {
                    Tool::Inspect => "Inspect: click a face".into(),
                    Tool::Split => "Split: click a face on one side of the cut".into(),
                    Tool::Merge => "Merge: click the patches to merge, then Merge".into(),
                    Tool::Brush => "Brush: drag over the faces to paint".into(),
                };
            }
            EditCommand::Click(i, face) => self.tool_click(ctx, i, face),
            EditCommand::Merge => self.merge_selected(),
            EditCommand::ClearSelection => {
                self.correct.split_first = None;
                self.correct.merge = None;
            }
            EditCommand::Undo => self.undo_redo(false),
            EditCommand::Redo => self.undo_redo(true),
            EditCommand::AskOpenSeg => self.ask_path(ctx, super::DialogPurpose::OpenSeg),
            EditCommand::AskReference => self.ask_path(ctx, super::DialogPurpose::Reference),
            EditCommand::OpenSeg(path) => self.read_seg(ctx, path, false),
            EditCommand::LoadReference(path) => self.read_seg(ctx, path, true),
            EditCommand::DropReference => {
                if let Some(r) = self.selected_record() {
                    let id = r.id;
                    self.correct.references.remove(&id);
                }
            }
            EditCommand::ToggleDisagreement => {
                if self.correct.greyed.is_some() {
                    self.hide_disagreement();
                } else {
                    self.show_disagreement();
                }
            }
        }
    }

    fn undo_redo(&mut self, redo: bool) {
        if self.job.as_ref().is_some_and(|j| j.name == SCORING) {
            self.cancel_job();
        }
        if self.busy() {
            return self.status = "Wait for the running operation (or cancel it) first".into();
        }
        self.correct.stroke = None;
        let done = if redo {
            self.correct.history.redo(&mut self.scene)
        } else {
            self.correct.history.undo(&mut self.scene)
        };
        match done {
            Ok(Some(name)) => {
                self.status = format!("{} {name}", if redo { "Redid" } else { "Undid" });
                self.inspected = None;
                self.after_label_change();
            }
            Ok(None) => {
                self.status = format!("Nothing to {}", if redo { "redo" } else { "undo" });
            }
            Err(e) => self.fail(e),
        }
    }

    /// The selected model's labels, complete, for a tool; the reason as a status if not.
    fn editable(&self, i: usize) -> Result<(&ModelRecord, Vec<u32>), String> {
        let record = self.scene.models.get(i).ok_or("no such model")?;
        let labels = complete(record.model.labels()).map_err(|fuzzy| {
            if fuzzy == record.model.labels().len() {
                "not decomposed yet: decompose (d or Auto) or open a .seg first".to_string()
            } else {
                format!("{fuzzy} faces are fuzzy: partition them first (p)")
            }
        })?;
        Ok((record, labels))
    }

    fn tool_click(&mut self, ctx: &egui::Context, i: usize, face: FaceId) {
        match self.correct.tool {
            Tool::Inspect | Tool::Brush => {}
            Tool::Split => self.split_click(ctx, i, face),
            Tool::Merge => {
                let (record, labels) = match self.editable(i) {
                    Ok(found) => found,
                    Err(e) => return self.status = format!("Merge: {e}"),
                };
                let id = record.id;
                let patch = labels[face.idx()];
                let selection = match &mut self.correct.merge {
                    Some((m, s)) if *m == id => s,
                    slot => &mut slot.insert((id, Vec::new())).1,
                };
                if let Some(k) = selection.iter().position(|&p| p == patch) {
                    selection.remove(k);
                } else {
                    selection.push(patch);
                }
                self.status = format!("Merge: patches {selection:?} selected");
            }
        }
    }

    fn split_click(&mut self, ctx: &egui::Context, i: usize, face: FaceId) {
        let (record, labels) = match self.editable(i) {
            Ok(found) => found,
            Err(e) => return self.status = format!("Split: {e}"),
        };
        let id = record.id;
        let target = Target {
            id,
            mesh: record.model.mesh().clone(),
        };
        let patch = labels[face.idx()];
        let Some((first_id, first)) = self.correct.split_first.filter(|(m, _)| *m == id) else {
            self.correct.split_first = Some((id, face));
            return self.status = format!(
                "Split: face {} of patch {patch}; now click a face on the other side",
                face.idx()
            );
        };
        debug_assert_eq!(first_id, id);
        if first == face {
            return self.status =
                "Split: both clicks hit one face; click a face on the other side".into();
        }
        let first_patch = labels[first.idx()];
        if first_patch != patch {
            self.correct.split_first = None;
            return self.status = format!(
                "Split: the faces are in patches {first_patch} and {patch}; a split cuts one \
                 patch (click again)"
            );
        }
        self.correct.split_first = None;
        let params = self.params.clone();
        let (a, b) = (first.idx() as u32, face.idx() as u32);
        let name = format!("split patch {patch}");
        self.start(ctx, format!("Splitting patch {patch}"), move |_| {
            let edit = refine::split(&target.mesh, &labels, patch, &[a], &[b], &params)
                .map_err(|e| e.to_string())?;
            Ok(Outcome::Corrected(Box::new(Corrected::Labels {
                target,
                name,
                after: After::Edit(edit),
            })))
        });
    }

    fn merge_selected(&mut self) {
        let Some((id, patches)) = self.correct.merge.take() else {
            return self.status = "Merge: click the patches to merge first".into();
        };
        if patches.len() < 2 {
            self.correct.merge = Some((id, patches));
            return self.status = "Merge: select two patches or more".into();
        }
        let Some(i) = self.index_of(id) else {
            return;
        };
        let (_, labels) = match self.editable(i) {
            Ok(found) => found,
            Err(e) => return self.status = format!("Merge: {e}"),
        };
        match refine::merge(&labels, &patches) {
            Ok(edit) => {
                let name = format!("merge patches {patches:?}");
                if let Err(e) = self.relabel(i, &name, After::Edit(edit), &labels) {
                    self.fail(e);
                }
            }
            Err(e) => self.status = format!("Merge: {e}"),
        }
    }

    /// Gives model `i` new labels (`after`, from the complete labels `base`), recorded in the
    /// history as `name`.
    fn relabel(&mut self, i: usize, name: &str, after: After, base: &[u32]) -> Result<(), String> {
        let labels = match after {
            After::Edit(edit) => edit.applied_to(base).map_err(|e| e.to_string())?,
            After::Labels(labels) => labels,
        };
        let record = &mut self.scene.models[i];
        let before = record.model.labels().to_vec();
        let reps = record.model.representatives.clone();
        record
            .model
            .set_labels(labels.into_iter().map(Some).collect())
            .map_err(|e| e.to_string())?;
        // A tree shown at a depth or a node no longer describes the labels.
        record.state.node = None;
        self.correct
            .history
            .record_labels(name, record, &before, reps)?;
        self.status = format!("{}: {name}", record.model.name);
        self.after_label_change();
        Ok(())
    }

    /// Applies a worker's result for the Correct tools.
    pub(super) fn apply_corrected(&mut self, corrected: Corrected) -> Result<(), String> {
        match corrected {
            Corrected::Labels {
                target,
                name,
                after,
            } => {
                let i = self.still_there(&target)?;
                let base = match &after {
                    After::Edit(_) => self.editable(i)?.1,
                    After::Labels(_) => Vec::new(),
                };
                self.relabel(i, &name, after, &base)
            }
            Corrected::Reference {
                target,
                file,
                labels,
            } => {
                self.still_there(&target)?;
                self.correct.references.insert(
                    target.id,
                    Reference {
                        file,
                        labels,
                        scores: None,
                        looked_at: None,
                        scored: None,
                    },
                );
                Ok(())
            }
            Corrected::Scores {
                target,
                scores,
                labels,
                revision,
            } => {
                self.still_there(&target)?;
                if let Some(r) = self.correct.references.get_mut(&target.id) {
                    r.scores = Some((scores, labels));
                    r.scored = Some(revision);
                }
                Ok(())
            }
        }
    }

    /// After labels changed: the merge selection and the split's first face may no longer
    /// hold.
    fn after_label_change(&mut self) {
        self.correct.merge = None;
        self.correct.split_first = None;
    }

    /// Reads a `.seg` for the selected model on the worker: its labels, or its reference.
    fn read_seg(&mut self, ctx: &egui::Context, path: PathBuf, reference: bool) {
        let Some(record) = self.selected_record() else {
            return self.status = "Open a mesh first".into();
        };
        let target = Target {
            id: record.id,
            mesh: record.model.mesh().clone(),
        };
        let soup = record.input_soup();
        let file = path.file_name().map_or_else(
            || path.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        );
        let what = if reference {
            "reference"
        } else {
            "segmentation"
        };
        self.start(ctx, format!("Reading the {what} {file}"), move |_| {
            let polygon_labels = decompose::seg::read_seg(&path).map_err(|e| e.to_string())?;
            let polygons = match &soup {
                Some(soup) => export::Polygons::Input(soup),
                None => export::Polygons::Triangles,
            };
            let labels = export::triangle_labels(&target.mesh, polygons, &polygon_labels)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            let corrected = if reference {
                Corrected::Reference {
                    target,
                    file,
                    labels,
                }
            } else {
                Corrected::Labels {
                    target,
                    name: format!("open {file}"),
                    after: After::Labels(labels),
                }
            };
            Ok(Outcome::Corrected(Box::new(corrected)))
        });
    }

    /// Scores the selected model's labels against its reference on the worker, once for each
    /// change of its labels, when nothing else runs, the labels are complete and those are
    /// not the labels scored already. Called every frame: it looks at the labels only when
    /// their revision changed (the disagreement view, which greys faces without changing
    /// their labels, does not change it).
    pub(super) fn rescore(&mut self, ctx: &egui::Context) {
        if self.busy() {
            return;
        }
        let Some(record) = self.selected_record() else {
            return;
        };
        let (id, revision) = (record.id, record.model.labels_revision());
        let Some(reference) = self.correct.references.get_mut(&id) else {
            return;
        };
        if reference.looked_at == Some(revision) {
            return;
        }
        reference.looked_at = Some(revision);
        let Some(i) = self.scene.selected else {
            return;
        };
        let Ok((record, labels)) = self.editable(i) else {
            return;
        };
        let id = record.id;
        let target = Target {
            id,
            mesh: record.model.mesh().clone(),
        };
        let Some(reference) = self.correct.references.get_mut(&id) else {
            return;
        };
        if reference.scores.as_ref().is_some_and(|(_, l)| *l == labels) {
            reference.scored = Some(revision);
            return;
        }
        let truth = reference.labels.clone();
        self.start(ctx, SCORING.into(), move |_| {
            let scores = decompose::metrics::evaluate(
                target.mesh.triangles(),
                target.mesh.positions(),
                &labels,
                &truth,
            )
            .map_err(|e| e.to_string())?;
            Ok(Outcome::Corrected(Box::new(Corrected::Scores {
                target,
                scores,
                labels,
                revision,
            })))
        });
    }

    /// The faces of model `i` where its labels disagree with its reference, if it has one
    /// and complete labels.
    pub fn disagreeing_faces(&self, i: usize) -> Option<Vec<bool>> {
        let (record, labels) = self.editable(i).ok()?;
        let reference = self.correct.references.get(&record.id)?;
        let mesh = record.model.mesh();
        let areas: Vec<f64> = (0..mesh.num_faces())
            .map(|f| mesh.face_area(FaceId::new(f)))
            .collect();
        Some(disagreement(&labels, &reference.labels, &areas))
    }

    fn show_disagreement(&mut self) {
        let Some(i) = self.scene.selected else {
            return;
        };
        let Some(disagree) = self.disagreeing_faces(i) else {
            return self.status =
                "Load a reference .seg first (and give every face a label)".into();
        };
        let record = &mut self.scene.models[i];
        let n = disagree.iter().filter(|&&d| d).count();
        // A view over the labels: the agreeing faces are drawn grey, the labels stay.
        let agree = disagree.iter().map(|&d| !d).collect();
        if record.model.set_greyed(Some(agree)).is_ok() {
            self.correct.greyed = Some(record.id);
            self.correct.show_disagreement = true;
            self.status = format!("{n} faces disagree with the reference (the rest grey)");
        }
    }

    /// Ends the disagreement view (before an edit, which would make it stale).
    pub(super) fn hide_disagreement(&mut self) {
        self.correct.show_disagreement = false;
        let Some(id) = self.correct.greyed.take() else {
            return;
        };
        if let Some(i) = self.index_of(id) {
            let _ = self.scene.models[i].model.set_greyed(None);
        }
    }

    /// The view's part of the tools, each frame: clicks go to the tool, a brush stroke
    /// paints, the split's first face and the brush disc are drawn.
    pub(super) fn tool_frame(&mut self, ui: &egui::Ui, response: &super::view3d::ViewResponse) {
        if let Some((i, face)) = response.clicked
            && self.correct.tool != Tool::Inspect
        {
            self.command(Command::Edit(EditCommand::Click(i, face)));
        }
        if let Some((id, face)) = self.correct.split_first
            && let Some(i) = self.index_of(id)
        {
            let stroke = LineStroke::new(3.0, Color32::from_rgb(255, 64, 200));
            self.viewport
                .outline_faces(ui, &self.scene.models[i].model, [face], stroke);
        }
        if self.correct.tool != Tool::Brush {
            return;
        }
        let radius = self.correct.brush_radius;
        if let Some(p) = response.pointer {
            ui.painter().circle_stroke(
                p,
                radius,
                LineStroke::new(1.5, Color32::from_rgb(255, 220, 0)),
            );
        }
        if response.pressed_at.is_some() && self.correct.stroke.is_none() {
            self.hide_disagreement();
            self.begin_stroke(response.pressed_at);
        }
        if response.primary_down {
            if let Some(p) = response.pointer {
                self.paint_at(p);
            }
        } else if self.correct.stroke.is_some() {
            let ctx = ui.ctx().clone();
            self.end_stroke(&ctx);
        }
    }

    fn begin_stroke(&mut self, at: Option<Pos2>) {
        let Some(at) = at else { return };
        let Some((i, face)) = self.viewport.pick(&self.scene, at) else {
            return;
        };
        if self.busy() {
            return self.status = "Brush: wait for the running operation first".into();
        }
        let (record, labels) = match self.editable(i) {
            Ok(found) => found,
            Err(e) => return self.status = format!("Brush: {e}"),
        };
        let label = match self.correct.paint_label {
            Some(l) if labels.contains(&l) => l,
            Some(l) => return self.status = format!("Brush: no face has patch {l}"),
            None => labels[face.idx()],
        };
        self.correct.stroke = Some(Stroke {
            id: record.id,
            label,
            before: record.model.labels().to_vec(),
            faces: BTreeSet::new(),
        });
        self.status = format!("Brush: painting into patch {label}");
    }

    fn paint_at(&mut self, p: Pos2) {
        let Some(stroke) = &mut self.correct.stroke else {
            return;
        };
        let Some((i, hit)) = self.viewport.pick(&self.scene, p) else {
            return;
        };
        let record = &self.scene.models[i];
        if record.id != stroke.id {
            return;
        }
        let model = &record.model;
        let faces = brush_faces(model.mesh(), hit, p, self.correct.brush_radius, |x| {
            self.viewport.project(model, x)
        });
        let new: Vec<u32> = faces
            .into_iter()
            .filter(|f| stroke.faces.insert(*f))
            .collect();
        if new.is_empty() {
            return;
        }
        let label = stroke.label;
        let labels = self.scene.models[i].model.labels_mut();
        for f in new {
            labels[f as usize] = Some(label);
        }
    }

    fn end_stroke(&mut self, ctx: &egui::Context) {
        let Some(stroke) = self.correct.stroke.take() else {
            return;
        };
        let Some(i) = self.index_of(stroke.id) else {
            return;
        };
        if stroke.faces.is_empty() {
            return;
        }
        let record = &self.scene.models[i];
        let name = format!(
            "paint {} faces into patch {}",
            stroke.faces.len(),
            stroke.label
        );
        if let Err(e) = self.correct.history.record_labels(
            &name,
            record,
            &stroke.before,
            record.model.representatives.clone(),
        ) {
            return self.fail(e);
        }
        self.status = format!("Brush: {name}");
        self.after_label_change();
        if !self.correct.snap {
            return;
        }
        let Ok((record, labels)) = self.editable(i) else {
            return;
        };
        let target = Target {
            id: record.id,
            mesh: record.model.mesh().clone(),
        };
        let params = self.params.clone();
        let rings = self.correct.snap_rings.max(1) as usize;
        let faces: Vec<u32> = stroke.faces.into_iter().collect();
        self.start(ctx, "Snapping the stroke".into(), move |_| {
            let edit = refine::snap_near(&target.mesh, &labels, &faces, rings, &params)
                .map_err(|e| e.to_string())?;
            Ok(Outcome::Corrected(Box::new(Corrected::Labels {
                target,
                name: format!("snap the stroke ({rings} rings)"),
                after: After::Edit(edit),
            })))
        });
    }
}

/// The side panel's Correct section.
pub fn panel(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    let mut command = None;
    ui.horizontal(|ui| {
        let undo = app.correct.history.undo_name().map(str::to_owned);
        let redo = app.correct.history.redo_name().map(str::to_owned);
        let u = ui.add_enabled(undo.is_some(), egui::Button::new("Undo"));
        if u.on_hover_text(format!("Ctrl+Z: {}", undo.unwrap_or_default()))
            .clicked()
        {
            command = Some(EditCommand::Undo);
        }
        let r = ui.add_enabled(redo.is_some(), egui::Button::new("Redo"));
        if r.on_hover_text(format!(
            "Ctrl+Shift+Z or Ctrl+Y: {}",
            redo.unwrap_or_default()
        ))
        .clicked()
        {
            command = Some(EditCommand::Redo);
        }
    });
    ui.horizontal_wrapped(|ui| {
        for (tool, name) in [
            (Tool::Inspect, "Inspect"),
            (Tool::Split, "Split"),
            (Tool::Merge, "Merge"),
            (Tool::Brush, "Brush"),
        ] {
            if ui
                .selectable_label(app.correct.tool == tool, name)
                .clicked()
            {
                command = Some(EditCommand::Tool(tool));
            }
        }
    });
    match app.correct.tool {
        Tool::Inspect => {
            ui.label("Click a face to inspect it.");
        }
        Tool::Split => {
            ui.label(match app.correct.split_first {
                None => "Click a face on one side of the cut.".to_string(),
                Some((_, f)) => format!("First face {}: click one on the other side.", f.idx()),
            });
        }
        Tool::Merge => {
            let selected = app
                .correct
                .merge
                .as_ref()
                .map_or(&[][..], |(_, s)| s.as_slice());
            ui.label(format!("Selected patches: {selected:?}"));
            ui.horizontal(|ui| {
                if ui
                    .add_enabled(selected.len() >= 2, egui::Button::new("Merge selected"))
                    .clicked()
                {
                    command = Some(EditCommand::Merge);
                }
                if ui.button("Clear").clicked() {
                    command = Some(EditCommand::ClearSelection);
                }
            });
        }
        Tool::Brush => {
            ui.add(
                egui::Slider::new(&mut app.correct.brush_radius, 2.0..=80.0).text("radius (px)"),
            );
            let mut chosen = app.correct.paint_label.is_some();
            ui.horizontal(|ui| {
                ui.checkbox(&mut chosen, "into patch");
                let mut l = app.correct.paint_label.unwrap_or(0);
                if chosen {
                    ui.add(egui::DragValue::new(&mut l).range(0..=u32::MAX - 1));
                }
                app.correct.paint_label = chosen.then_some(l);
            });
            if !chosen {
                ui.label("(the patch where the stroke starts)");
            }
            ui.horizontal(|ui| {
                ui.checkbox(&mut app.correct.snap, "snap within");
                ui.add(egui::DragValue::new(&mut app.correct.snap_rings).range(1..=64));
                ui.label("rings");
            });
            ui.label("Drag to paint; the right button orbits.");
        }
    }
    ui.separator();
    ui.horizontal_wrapped(|ui| {
        if ui.button("Open .seg…").clicked() {
            command = Some(EditCommand::AskOpenSeg);
        }
        if ui.button("Save .seg…").clicked() {
            app.command(Command::AskExport(super::Export::Seg));
        }
        if ui.button("Reference .seg…").clicked() {
            command = Some(EditCommand::AskReference);
        }
    });
    let has_reference = app
        .selected_record()
        .is_some_and(|r| app.correct.references.contains_key(&r.id));
    if has_reference {
        let mut on = app.correct.show_disagreement;
        if ui.checkbox(&mut on, "Show disagreement").changed() {
            command = Some(EditCommand::ToggleDisagreement);
        }
        if ui.button("Drop the reference").clicked() {
            command = Some(EditCommand::DropReference);
        }
    }
    if let Some(c) = command {
        app.command(Command::Edit(c));
    }
}

/// The Inspector's comparison with the selected model's reference.
pub fn inspector(app: &MeshsegApp, ui: &mut egui::Ui) {
    let Some(record) = app.selected_record() else {
        return;
    };
    let Some(reference) = app.correct.references.get(&record.id) else {
        return;
    };
    ui.separator();
    ui.label(format!("Reference: {}", reference.file));
    let stale = reference.scored != Some(record.model.labels_revision());
    match &reference.scores {
        Some((s, _)) => {
            if stale {
                ui.label("(scores of the labels before the last change)");
            }
            egui::Grid::new("meshseg reference scores").show(ui, |ui| {
                for (name, value) in [
                    ("Rand Index error", s.rand_index_error),
                    ("Hamming distance", s.hamming_distance),
                    ("Hamming Rm", s.hamming_rm),
                    ("Hamming Rf", s.hamming_rf),
                    ("GCE", s.gce),
                    ("LCE", s.lce),
                    ("Cut discrepancy", s.cut_discrepancy),
                ] {
                    ui.label(name);
                    ui.label(format!("{value:.4}"));
                    ui.end_row();
                }
            });
        }
        None => {
            ui.label("Scores: give every face a label to score.");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complete_labels_or_the_fuzzy_count() {
        assert_eq!(complete(&[Some(1), Some(0)]), Ok(vec![1, 0]));
        assert_eq!(complete(&[Some(1), None, None]), Err(2));
    }

    #[test]
    fn disagreement_is_the_faces_outside_each_reference_segments_best_label() {
        // Reference: faces 0..4 segment 7, faces 4..6 segment 8. Ours: 0, 0, 1, 1, 1, 1
        // with face 2 heavy. Segment 7 overlaps label 0 by area 2, label 1 by area 5 (face
        // 2 weighs 4): its best label is 1, so faces 0 and 1 disagree. Segment 8 lies in
        // label 1 whole.
        let reference = [7, 7, 7, 7, 8, 8];
        let ours = [0, 0, 1, 1, 1, 1];
        let areas = [1.0, 1.0, 4.0, 1.0, 1.0, 1.0];
        assert_eq!(
            disagreement(&ours, &reference, &areas),
            [true, true, false, false, false, false]
        );
        // Equal segmentations under other names agree everywhere.
        assert!(
            disagreement(&[3, 3, 5], &[0, 0, 1], &[1.0; 3])
                .iter()
                .all(|d| !d)
        );
    }

    #[test]
    fn a_brush_disc_grows_over_the_surface_facing_the_viewer() {
        // A 4 × 4 grid of squares in the z = 0 plane, each cut into two triangles, seen
        // from +z: screen = (100 + 10x, 100 − 10y). A flap folds back under its right
        // column (x from 4 back to 3, at z = −1): on the screen it covers that column,
        // turned the other way.
        let (mut positions, mut triangles) = (Vec::new(), Vec::new());
        for y in 0..5 {
            for x in 0..5 {
                positions.push(glam::Vec3::new(x as f32, y as f32, 0.0));
            }
        }
        for y in 0..5 {
            positions.push(glam::Vec3::new(3.0, y as f32, -1.0));
        }
        for y in 0..4u32 {
            for x in 0..4u32 {
                let v = y * 5 + x;
                triangles.push([v, v + 1, v + 6]);
                triangles.push([v, v + 6, v + 5]);
            }
        }
        for y in 0..4u32 {
            let (a, b) = (y * 5 + 9, y * 5 + 4);
            triangles.push([a, b, 25 + y]);
            triangles.push([a, 25 + y, 26 + y]);
        }
        let (mesh, _) = Mesh::from_triangles(positions, &triangles).unwrap();
        assert_eq!(mesh.num_faces(), 40);
        let project = |p: glam::Vec3| Some(Pos2::new(100.0 + 10.0 * p.x, 100.0 - 10.0 * p.y));
        // Square (x, y) is faces 2(4y + x) (centroid (x + 2/3, y + 1/3)) and 2(4y + x) + 1
        // (centroid (x + 1/3, y + 2/3)). Square (1, 1)'s faces 10 and 11 are 2.36 px from the
        // pointer at (1.5, 1.5); their neighbours' centroids are 8.50 px away.
        let centre = Pos2::new(115.0, 85.0);
        let hit = FaceId::new(10);
        assert_eq!(brush_faces(&mesh, hit, centre, 6.0, project), [10, 11]);
        // Radius 9: the four triangles across their outer edges join, centroids (4/3, 2/3),
        // (7/3, 5/3), (2/3, 4/3), (5/3, 7/3), all 8.50 px away; the ring after them starts
        // at 11.8 px.
        assert_eq!(
            brush_faces(&mesh, hit, centre, 9.0, project),
            [3, 8, 10, 11, 13, 18]
        );
        // A disc holding everything reaches every face of the grid through the rings, and
        // none of the flap, which turns away.
        assert_eq!(
            brush_faces(&mesh, hit, centre, 1000.0, project),
            (0..32).collect::<Vec<u32>>()
        );
    }
}
