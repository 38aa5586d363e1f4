//! `.seg` files on a model, and the comparison with a reference segmentation.
//!
//! *Open .seg* and *Reference .seg* read one label per polygon of the file the model was
//! read from (one per triangle once an operation replaced its mesh) on the worker. The
//! reference's scores ([`decompose::metrics::evaluate`]) are computed on the worker once for
//! each change of the labels, while nothing else runs; the disagreement view greys the faces
//! that agree with the reference without changing the labels, and ends before any edit.

use std::path::PathBuf;

use halfedge::FaceId;

use super::geometry::disagreement;
use super::tool::{After, Corrected};
use crate::export;
use crate::gui::MeshsegApp;
use crate::gui::worker::{JobKind, Outcome, Target};

impl MeshsegApp {
    /// Reads a `.seg` for the selected model on the worker: its labels, or its reference.
    pub(super) fn read_seg(&mut self, ctx: &egui::Context, path: PathBuf, reference: bool) {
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
        self.start(
            ctx,
            JobKind::ReadSeg,
            format!("Reading the {what} {file}"),
            move |_| {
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
                        joins: None,
                    }
                };
                Ok(Outcome::Corrected(Box::new(corrected)))
            },
        );
    }

    /// Scores the selected model's labels against its reference on the worker, once for each
    /// change of its labels, when nothing else runs, the labels are complete and those are
    /// not the labels scored already. Called every frame: it looks at the labels only when
    /// their revision changed (the disagreement view, which greys faces without changing
    /// their labels, does not change it).
    pub(in crate::gui) fn rescore(&mut self, ctx: &egui::Context) {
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
        let name = "Scoring against the reference".into();
        self.start(ctx, JobKind::Score, name, move |_| {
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

    /// Greys the faces of the selected model that agree with its reference.
    pub(super) fn show_disagreement(&mut self) {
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
            self.status = format!(
                "{} with the reference (the rest grey)",
                if n == 1 {
                    "1 face disagrees".to_owned()
                } else {
                    format!("{n} faces disagree")
                }
            );
        }
    }

    /// Ends the disagreement view (before an edit, which would make it stale).
    pub(in crate::gui) fn hide_disagreement(&mut self) {
        self.correct.show_disagreement = false;
        let Some(id) = self.correct.greyed.take() else {
            return;
        };
        if let Some(i) = self.index_of(id) {
            let _ = self.scene.models[i].model.set_greyed(None);
        }
    }
}
