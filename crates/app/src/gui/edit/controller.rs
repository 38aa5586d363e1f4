//! What a Correct request does ([`EditCommand`]), and a worker's result for the tools
//! applied to the labels ([`Corrected`]).
//!
//! Contracts: every tool needs labels on every face ([`MeshsegApp::editable`] says why
//! not, as a status message); a split or a snap runs on the worker and comes back as an
//! [`After::Edit`] of the labels it read, refused if they changed meanwhile; each change of
//! labels is one history entry; Undo and Redo cancel a scoring in progress and wait for any
//! other job.

use decompose::refine;
use halfedge::FaceId;

use super::geometry::complete;
use super::tool::{After, Corrected, EditCommand, Reference, Tool};
use crate::gui::model::{ModelId, ModelRecord};
use crate::gui::worker::{JobKind, Outcome, Target};
use crate::gui::{DialogPurpose, MeshsegApp};
use crate::words::count;

impl MeshsegApp {
    /// Runs a Correct command.
    pub(in crate::gui) fn run_edit(&mut self, ctx: &egui::Context, command: EditCommand) {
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
            EditCommand::Click(id, face) => self.tool_click(ctx, id, face),
            EditCommand::Merge => self.merge_selected(),
            EditCommand::ClearSelection => {
                self.correct.split_first = None;
                self.correct.merge = None;
            }
            EditCommand::Undo => self.undo_redo(false),
            EditCommand::Redo => self.undo_redo(true),
            EditCommand::AskOpenSeg => self.ask_path(ctx, DialogPurpose::OpenSeg),
            EditCommand::AskReference => self.ask_path(ctx, DialogPurpose::Reference),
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

    /// Undoes (or redoes) the last change: a scoring in progress is cancelled, since it only
    /// reads the labels; any other job is waited for.
    fn undo_redo(&mut self, redo: bool) {
        if self.job.as_ref().is_some_and(|j| j.kind == JobKind::Score) {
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

    /// Model `i`'s record and its labels, complete, for a tool; the reason as a status if not.
    pub(super) fn editable(&self, i: usize) -> Result<(&ModelRecord, Vec<u32>), String> {
        let record = self.scene.models.get(i).ok_or("no such model")?;
        let labels = complete(record.model.labels()).map_err(|fuzzy| {
            if fuzzy == record.model.labels().len() {
                "not decomposed yet: decompose (d or Auto) or open a .seg first".to_string()
            } else {
                format!(
                    "{} fuzzy: partition {} first (p)",
                    count(fuzzy, "face"),
                    if fuzzy == 1 { "it" } else { "them" }
                )
            }
        })?;
        Ok((record, labels))
    }

    /// A click on `face` of model `id` with the current tool.
    fn tool_click(&mut self, ctx: &egui::Context, id: ModelId, face: FaceId) {
        let Some(i) = self.index_of(id) else {
            return;
        };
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

    /// The Split tool's click on `face` of model `i`: the first face, or the second, which
    /// starts the split on the worker.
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
        // The library's one rule for a split between two faces.
        let (a, b) = (first.idx() as u32, face.idx() as u32);
        match refine::split_patch(&labels, &[a], &[b]) {
            Ok(_) => {}
            Err(decompose::Error::Edit(decompose::EditError::SeedOnBothSides { .. })) => {
                return self.status =
                    "Split: both clicks hit one face; click a face on the other side".into();
            }
            Err(e) => {
                self.correct.split_first = None;
                return self.status = format!("Split: {e} (click again)");
            }
        }
        self.correct.split_first = None;
        let params = self.params.clone();
        let name = format!("split patch {patch}");
        self.start(
            ctx,
            JobKind::Split,
            format!("Splitting patch {patch}"),
            move |_| {
                let edit = refine::split(&target.mesh, &labels, patch, &[a], &[b], &params)
                    .map_err(|e| e.to_string())?;
                Ok(Outcome::Corrected(Box::new(Corrected::Labels {
                    target,
                    name,
                    after: After::Edit(edit),
                    joins: None,
                })))
            },
        );
    }

    /// Merges the patches selected into the first one's label.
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
                if let Err(e) = self.relabel(i, &name, After::Edit(edit), &labels, None) {
                    self.fail(e);
                }
            }
            Err(e) => self.status = format!("Merge: {e}"),
        }
    }

    /// Gives model `i` new labels (`after`, from the complete labels `base`), recorded in the
    /// history as `name`, joined into the last entry when it is the one named `joins`.
    fn relabel(
        &mut self,
        i: usize,
        name: &str,
        after: After,
        base: &[u32],
        joins: Option<&str>,
    ) -> Result<(), String> {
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
        let history = &mut self.correct.history;
        match joins {
            Some(joins) => history.record_labels_onto(joins, name, record, &before, reps)?,
            None => history.record_labels(name, record, &before, reps)?,
        }
        self.status = format!("{}: {name}", record.model.name);
        self.after_label_change();
        Ok(())
    }

    /// Applies a worker's result for the Correct tools.
    pub(in crate::gui) fn apply_corrected(&mut self, corrected: Corrected) -> Result<(), String> {
        match corrected {
            Corrected::Labels {
                target,
                name,
                after,
                joins,
            } => {
                let i = self.still_there(&target)?;
                let base = match &after {
                    After::Edit(_) => self.editable(i)?.1,
                    After::Labels(_) => Vec::new(),
                };
                self.relabel(i, &name, after, &base, joins.as_deref())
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
    pub(super) fn after_label_change(&mut self) {
        self.correct.merge = None;
        self.correct.split_first = None;
    }
}
