//! The view's part of the Correct tools, each frame: a click goes to the tool as an
//! [`EditCommand::Click`] of the model's id, the split's first face is outlined, and the
//! brush paints.
//!
//! A brush stroke starts where the primary button goes down on a model with complete labels
//! while nothing runs, paints the faces under its disc ([`brush_faces`]) of that model only
//! while the button is held, and on release becomes one history entry; with *Snap* on, the
//! stroke's boundaries then move onto the best cut nearby on the worker
//! ([`refine::snap_near`]), which joins the stroke's entry: one Undo takes back the stroke
//! and its snap.

use std::collections::BTreeSet;

use decompose::refine;
use egui::{Color32, Pos2, Stroke as LineStroke};

use super::geometry::brush_faces;
use super::tool::{After, Corrected, EditCommand, Stroke, Tool};
use crate::gui::view3d::ViewResponse;
use crate::gui::worker::{JobKind, Outcome, Target};
use crate::gui::{Command, MeshsegApp};

impl MeshsegApp {
    /// The view's part of the tools, each frame: clicks go to the tool, a brush stroke
    /// paints, the split's first face and the brush disc are drawn.
    pub(in crate::gui) fn tool_frame(&mut self, ui: &egui::Ui, response: &ViewResponse) {
        if let Some((i, face)) = response.clicked
            && self.correct.tool != Tool::Inspect
            && let Some(record) = self.scene.models.get(i)
        {
            self.command(Command::Edit(EditCommand::Click(record.id, face)));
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

    /// Starts a stroke on the model under `at`, into the chosen patch or the one there.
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

    /// Paints the faces under the disc at `p` into the stroke's patch.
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

    /// Ends the stroke: its history entry, then the snap on the worker when it is on.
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
        self.start(
            ctx,
            JobKind::Snap,
            "Snapping the stroke".into(),
            move |_| {
                let edit = refine::snap_near(&target.mesh, &labels, &faces, rings, &params)
                    .map_err(|e| e.to_string())?;
                Ok(Outcome::Corrected(Box::new(Corrected::Labels {
                    target,
                    name: format!("{name}, snapped ({rings} rings)"),
                    after: After::Edit(edit),
                    joins: Some(name),
                })))
            },
        );
    }
}
