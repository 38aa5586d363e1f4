//! The Correct tools' widgets: the side panel's Correct section ([`panel`]) and the
//! Inspector's comparison with a reference ([`inspector`]).
//!
//! The widgets only ask: a click becomes an [`EditCommand`] (or a [`Command`]) run after the
//! frame's UI; only the brush's settings (radius, patch, snap) are edited in place.

use super::tool::{EditCommand, Tool};
use crate::gui::{Command, Export, MeshsegApp};

/// The side panel's Correct section: Undo and Redo, the tool, the tool's settings, the
/// `.seg` files and the reference.
pub fn panel(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    // A step that was clicked sets it; the last one set in the frame runs.
    let mut command = None;
    history_buttons(app, ui, &mut command);
    tool_choice(app, ui, &mut command);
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
        Tool::Merge => merge_options(app, ui, &mut command),
        Tool::Brush => brush_options(app, ui),
    }
    ui.separator();
    file_buttons(app, ui, &mut command);
    reference_options(app, ui, &mut command);
    if let Some(c) = command {
        app.command(Command::Edit(c));
    }
}

/// Undo and Redo, each naming on hover what it would take back or do again.
fn history_buttons(app: &MeshsegApp, ui: &mut egui::Ui, command: &mut Option<EditCommand>) {
    ui.horizontal(|ui| {
        let undo = app.correct.history.undo_name().map(str::to_owned);
        let redo = app.correct.history.redo_name().map(str::to_owned);
        let u = ui.add_enabled(undo.is_some(), egui::Button::new("Undo"));
        if u.on_hover_text(format!("Ctrl+Z: {}", undo.unwrap_or_default()))
            .clicked()
        {
            *command = Some(EditCommand::Undo);
        }
        let r = ui.add_enabled(redo.is_some(), egui::Button::new("Redo"));
        if r.on_hover_text(format!(
            "Ctrl+Shift+Z or Ctrl+Y: {}",
            redo.unwrap_or_default()
        ))
        .clicked()
        {
            *command = Some(EditCommand::Redo);
        }
    });
}

/// The four tools, the one in use selected.
fn tool_choice(app: &MeshsegApp, ui: &mut egui::Ui, command: &mut Option<EditCommand>) {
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
                *command = Some(EditCommand::Tool(tool));
            }
        }
    });
}

/// The Merge tool's selection, and its Merge and Clear buttons.
fn merge_options(app: &MeshsegApp, ui: &mut egui::Ui, command: &mut Option<EditCommand>) {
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
            *command = Some(EditCommand::Merge);
        }
        if ui.button("Clear").clicked() {
            *command = Some(EditCommand::ClearSelection);
        }
    });
}

/// The brush's settings, edited in place: radius, the patch painted into, the snap.
fn brush_options(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    ui.add(egui::Slider::new(&mut app.correct.brush_radius, 2.0..=80.0).text("radius (px)"));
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

/// Open and Save a `.seg`, and load a reference (Save queues its own command at once).
fn file_buttons(app: &mut MeshsegApp, ui: &mut egui::Ui, command: &mut Option<EditCommand>) {
    ui.horizontal_wrapped(|ui| {
        if ui.button("Open .seg…").clicked() {
            *command = Some(EditCommand::AskOpenSeg);
        }
        if ui.button("Save .seg…").clicked() {
            app.command(Command::AskExport(Export::Seg));
        }
        if ui.button("Reference .seg…").clicked() {
            *command = Some(EditCommand::AskReference);
        }
    });
}

/// With a reference for the selected model: the disagreement view's switch, and Drop.
fn reference_options(app: &MeshsegApp, ui: &mut egui::Ui, command: &mut Option<EditCommand>) {
    let has_reference = app
        .selected_record()
        .is_some_and(|r| app.correct.references.contains_key(&r.id));
    if has_reference {
        let mut on = app.correct.show_disagreement;
        if ui.checkbox(&mut on, "Show disagreement").changed() {
            *command = Some(EditCommand::ToggleDisagreement);
        }
        if ui.button("Drop the reference").clicked() {
            *command = Some(EditCommand::DropReference);
        }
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
