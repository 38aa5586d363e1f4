//! The window's panels: menu bar, side panel (scene, decomposition, display, transform,
//! geometry, animation, correct), inspector, status bar, Help and error windows. They only read the
//! app and queue [`Command`]s; the app runs them after the frame.

use decompose::{BoundaryMode, DistancePath, GeodesicMode, Parameter, Params};
use egui::{Color32, RichText};

use super::shortcuts::{Action, SHORTCUTS, describe};
use super::thickness::{Legend, Reading};
use super::{Command, Export, FillMethod, MAX_SCALE, MeshsegApp, TransformMode, ViewSize};
use crate::render::{UpAxis, ramp_colour};
use crate::words::count;

/// Lays out one frame.
pub fn show(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    egui::Panel::top("meshseg menu").show(ui, |ui| menu_bar(app, ui));
    egui::Panel::bottom("meshseg status").show(ui, |ui| status_bar(app, ui));
    // Fixed widths: the view does not shift when a panel's text changes.
    egui::Panel::left("meshseg controls")
        .resizable(false)
        .exact_size(330.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| side_panel(app, ui));
        });
    egui::Panel::right("meshseg inspector")
        .resizable(false)
        .exact_size(230.0)
        .show(ui, |ui| inspector(app, ui));
    egui::CentralPanel::default()
        .frame(egui::Frame::NONE)
        .show(ui, |ui| {
            let response = app.viewport.show(ui, &app.scene);
            if let (Some(legend), Some(rect)) =
                (super::thickness::legend(&app.scene), app.viewport.rect)
            {
                thickness_legend(ui, rect, &legend);
            }
            app.tool_frame(ui, &response);
            if let Some(hit) = response.clicked {
                app.inspected = Some(hit);
                app.scene.selected = Some(hit.0);
            }
            if response.error.is_some() && response.error != app.view_error {
                app.error = response.error.clone();
            }
            app.view_error = response.error;
        });
    let ctx = ui.ctx().clone();
    help_window(app, &ctx);
    error_window(app, &ctx);
}

fn act(app: &mut MeshsegApp, action: Action) {
    app.command(Command::Act(action));
}

fn menu_bar(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| {
            if ui.button("Open…").clicked() {
                act(app, Action::Open);
            }
            ui.menu_button("Open recent", |ui| {
                if app.recent.is_empty() {
                    ui.label("(none yet)");
                }
                for path in app.recent.clone() {
                    if ui.button(path.display().to_string()).clicked() {
                        app.command(Command::Open(path));
                    }
                }
            });
            let builtin = ui
                .checkbox(&mut app.native_dialogs, "Native file dialogs")
                .on_hover_text(
                    "Use the desktop's file dialog (through the XDG portal or zenity); \
                     off, or where none answers, the window's own browser opens",
                );
            if builtin.changed() {
                ui.close();
            }
            ui.separator();
            let blocked = app.cut_blocker();
            for (label, command) in [
                (
                    "Export segmentation (.seg)…",
                    Command::AskExport(Export::Seg),
                ),
                (
                    "Export coloured mesh (PLY/OBJ)…",
                    Command::AskExport(Export::Coloured),
                ),
                (
                    "Export parts into a folder…",
                    Command::AskExport(Export::Parts),
                ),
            ] {
                let r = ui.add_enabled(blocked.is_none(), egui::Button::new(label));
                if r.clicked() {
                    app.command(command);
                }
                if let Some(reason) = &blocked {
                    r.on_disabled_hover_text(reason);
                }
            }
            ui.separator();
            if ui.button("Save screenshot (PNG)…").clicked() {
                app.command(Command::SaveScreenshot);
            }
            let view = ui
                .button("Save view as PNG…")
                .on_hover_text("The 3D view alone, without the panels, at the size chosen below");
            if view.clicked() {
                app.command(Command::SaveView);
            }
            // The size menu stays open while its pixel fields are edited.
            let config = egui::containers::menu::MenuConfig::new()
                .close_behavior(egui::PopupCloseBehavior::CloseOnClickOutside);
            egui::containers::menu::SubMenuButton::new("View picture size")
                .config(config)
                .ui(ui, |ui| view_size_menu(app, ui));
        });
        ui.menu_button("View", |ui| view_menu(app, ui));
        if ui.button("Help").clicked() {
            act(app, Action::Help);
        }
    });
}

/// The sizes File ▸ Save view as PNG can draw at: a multiple of the view on screen, or a
/// number of pixels.
fn view_size_menu(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    let on_screen = app.viewport.pixel_size();
    for k in 1..=MAX_SCALE {
        let text = match on_screen {
            Some([w, h]) => format!("{k}× the view ({}×{})", w * k, h * k),
            None => format!("{k}× the view"),
        };
        if (ui.selectable_value(&mut app.view_size, ViewSize::Scale(k), text)).clicked() {
            ui.close();
        }
    }
    ui.horizontal(|ui| {
        let mut pixels = matches!(app.view_size, ViewSize::Pixels(_));
        if ui.checkbox(&mut pixels, "Pixels").changed() {
            app.view_size = if pixels {
                ViewSize::Pixels(on_screen.unwrap_or([1920, 1080]))
            } else {
                ViewSize::Scale(1)
            };
        }
        if let ViewSize::Pixels([w, h]) = &mut app.view_size {
            ui.add(egui::DragValue::new(w).range(1..=16384));
            ui.label("×");
            ui.add(egui::DragValue::new(h).range(1..=16384));
        }
    });
}

fn status_bar(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        if let Some(job) = &app.job {
            // Not animated while the fraction is unknown: an animated bar asks for every
            // frame it can get, and frames (drawn on the CPU with a software adapter) would
            // take the cores from the job; the job's own frames (worker::JOB_FRAME) move
            // the seconds.
            let bar = egui::ProgressBar::new(job.progress().unwrap_or(0.0)).show_percentage();
            ui.add(bar.desired_width(160.0));
            let stage = job.stage().map_or(String::new(), |s| format!(": {s}"));
            ui.label(format!(
                "{}{stage} ({:.1} s)",
                job.name,
                job.elapsed().as_secs_f32()
            ));
            if ui.button("Cancel").clicked() {
                app.command(Command::Cancel);
            }
            ui.separator();
        }
        if let Some(m) = app.selected_model() {
            let mesh = m.mesh();
            ui.label(format!(
                "{}: {} vertices, {} edges, {} faces",
                m.name,
                mesh.num_vertices(),
                mesh.num_edges(),
                mesh.num_faces()
            ));
            ui.separator();
        }
        if let Some((name, t)) = &app.last_op {
            ui.label(format!("last: {name} {:.2} s", t.as_secs_f64()));
            ui.separator();
        }
        if let Some(path) = &app.last_path {
            ui.label(format!("distances: {path}"));
            ui.separator();
        }
        // The last message takes the room that is left, cut short with "…" (the whole of it
        // on hover) rather than running off the window's edge.
        ui.add(egui::Label::new(&app.status).truncate());
    });
}

fn display_toggles(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    let o = &mut app.scene.options;
    ui.checkbox(&mut o.faces, "Faces (f)");
    ui.checkbox(&mut o.edges, "Edges (e)");
    ui.checkbox(&mut o.vertices, "Vertices (v)");
    ui.checkbox(&mut o.dual_graph, "Dual graph (Shift+D)");
    ui.checkbox(&mut o.normals, "Normals (n)");
    ui.checkbox(&mut o.texture, "Texture (t)");
    ui.checkbox(&mut o.inverted, "Inverted colours (c)");
    ui.checkbox(&mut o.smooth_shading, "Smooth shading");
    ui.checkbox(&mut o.boundaries, "Patch boundaries (b)");
    ui.checkbox(&mut o.thickness, "Thickness (Shift+T)")
        .on_hover_text(
            "Colour the faces by their thickness (shape diameter): blue thin, yellow thick, on one \
         scale for the scene (the legend in the view's corner). Measured on a thread of its \
         own once per shape; moving, turning and new labels keep it",
        );
    ui.checkbox(&mut o.antialiasing, "Anti-aliasing")
        .on_hover_text("Smooth jagged silhouettes: multisampling on a GPU, a post-process pass on a CPU adapter");
}

fn view_menu(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    display_toggles(app, ui);
    ui.separator();
    if ui.button("Frame all (Home)").clicked() {
        act(app, Action::FrameAll);
        ui.close();
    }
    ui.menu_button("Up axis", |ui| {
        let current = app.viewport.up;
        let mut choice = current;
        ui.radio_value(
            &mut choice,
            None,
            format!("guessed ({})", app.viewport.up_axis().name()),
        )
        .on_hover_text(
            "+Y or +Z, whichever stands the model on more of its footprint (feet, a base, \
             table legs); where neither does, +Z when it is narrowest in y, as scans stored \
             Z-up are",
        );
        for axis in [UpAxis::X, UpAxis::Y, UpAxis::Z] {
            ui.radio_value(
                &mut choice,
                Some(axis),
                format!("+{}", axis.name().to_uppercase()),
            );
        }
        if choice != current {
            app.viewport.up = choice;
            act(app, Action::FrameAll);
        }
    });
}

fn side_panel(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    egui::CollapsingHeader::new("Scene")
        .default_open(true)
        .show(ui, |ui| scene_list(app, ui));
    egui::CollapsingHeader::new("Decomposition")
        .default_open(true)
        .show(ui, |ui| decomposition(app, ui));
    egui::CollapsingHeader::new("Parameters")
        .default_open(false)
        .show(ui, |ui| parameters(&mut app.params, ui));
    egui::CollapsingHeader::new("Display")
        .default_open(false)
        .show(ui, |ui| display_toggles(app, ui));
    egui::CollapsingHeader::new("Transform")
        .default_open(false)
        .show(ui, |ui| transform(app, ui));
    egui::CollapsingHeader::new("Geometry")
        .default_open(false)
        .show(ui, |ui| geometry(app, ui));
    egui::CollapsingHeader::new("Animation")
        .default_open(false)
        .show(ui, |ui| animation(app, ui));
    egui::CollapsingHeader::new("Correct")
        .default_open(false)
        .show(ui, |ui| super::edit::panel(app, ui));
}

fn scene_list(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    if app.scene.models.is_empty() {
        ui.label("Open a mesh (Ctrl+O) or drop one here.");
    }
    for i in 0..app.scene.models.len() {
        ui.horizontal(|ui| {
            let model = &mut app.scene.models[i].model;
            ui.checkbox(&mut model.visible, "").on_hover_text("visible");
            let selected = app.scene.selected == Some(i);
            let text = format!(
                "{} ({})",
                model.name,
                count(model.mesh().num_faces(), "face")
            );
            if ui.selectable_label(selected, text).clicked() {
                app.scene.selected = Some(i);
            }
        });
    }
    if app.scene.models.len() > 1 {
        ui.label(RichText::new("Tab or a lone Ctrl selects the next").weak());
    }
}

fn decomposition(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    let has_model = app.scene.selected.is_some();
    let has_session = app
        .scene
        .selected
        .and_then(|i| app.scene.models.get(i))
        .is_some_and(|r| r.state.session.is_some());
    ui.horizontal_wrapped(|ui| {
        if ui
            .add_enabled(has_model, egui::Button::new("Decompose"))
            .on_hover_text("binary split, k = 2; fuzzy faces grey (d)")
            .clicked()
        {
            act(app, Action::Decompose);
        }
        for (label, action, hint) in [
            ("Partition", Action::Partition, "assign the fuzzy faces (p)"),
            ("Increment k", Action::IncrementK, "one patch more (i)"),
            (
                "Recluster",
                Action::Recluster,
                "refine the representatives (k)",
            ),
        ] {
            let r = ui.add_enabled(has_session, egui::Button::new(label));
            if r.clicked() {
                act(app, action);
            }
            if has_session {
                r.on_hover_text(hint);
            } else {
                r.on_disabled_hover_text("decompose first (d)");
            }
        }
    });
    ui.horizontal(|ui| {
        if ui
            .add_enabled(has_model, egui::Button::new("Auto"))
            .on_hover_text("the full hierarchical decomposition, k chosen automatically")
            .clicked()
        {
            app.command(Command::Auto);
        }
        if detail_slider(&mut app.params, ui) {
            app.command(Command::Recut);
        }
    });
    ui.horizontal(|ui| {
        let blocker = app.cut_blocker();
        let r = ui.add_enabled(blocker.is_none(), egui::Button::new("Cut"));
        if r.clicked() {
            act(app, Action::Cut);
        }
        match &blocker {
            Some(reason) => {
                r.on_disabled_hover_text(reason);
            }
            None => {
                r.on_hover_text("cut into one model per patch (x)");
            }
        }
    });
    if let Some(reason) = app.cut_blocker()
        && has_model
    {
        ui.label(RichText::new(format!("Cut: {reason}")).weak());
    }
    if let Some(i) = app.scene.selected {
        let fuzzy = app.fuzzy_count();
        if let Some(session) = (app.scene.models.get(i)).and_then(|r| r.state.session.as_ref()) {
            ui.label(format!(
                "k = {}, {}",
                session.k(),
                count(fuzzy, "fuzzy face")
            ));
        }
        hierarchy(app, ui, i);
    }
}

fn hierarchy(app: &mut MeshsegApp, ui: &mut egui::Ui, i: usize) {
    let Some(record) = app.scene.models.get(i) else {
        return;
    };
    let state = &record.state;
    let Some(d) = &state.decomposition else {
        return;
    };
    ui.separator();
    // The patches on view: the leaves', or another labelling (a depth or node picked
    // below, or corrections by hand), which the header must not hide.
    let shown = record.model.patch_colours().pairs().count();
    if shown == d.segments {
        ui.label(format!("Hierarchy: {}", count(d.segments, "segment")));
    } else {
        ui.label(format!(
            "Hierarchy: {}, {shown} on view",
            count(d.segments, "segment")
        ))
        .on_hover_text(
            "The view shows another labelling than the hierarchy's leaves: a depth or a node \
                 picked below, or corrections made in the Correct panel",
        );
    }
    if let Some(proxy) = &d.report.proxy {
        ui.label(format!(
            "decomposed through a proxy of {} faces (of {})",
            crate::gui::thousands(proxy.proxy_faces),
            crate::gui::thousands(proxy.mesh_faces)
        ))
        .on_hover_text(format!(
            "Big meshes are simplified first; the boundaries found on the proxy were carried back \
             and refined on {} faces at full resolution",
            crate::gui::thousands(proxy.band_faces)
        ));
    }
    let mut depth = state.depth;
    let max = d.depth();
    let mut command = None;
    if ui
        .add(egui::Slider::new(&mut depth, 0..=max).text("depth"))
        .changed()
    {
        command = Some(Command::ShowDepth(depth));
    }
    let shown = state.node;
    let mut picked = None;
    egui::ScrollArea::vertical()
        .id_salt("hierarchy tree")
        .max_height(220.0)
        .show(ui, |ui| node_tree(ui, d, 0, shown, &mut picked));
    if let Some(n) = picked {
        command = Some(Command::ShowNode(n));
    }
    if let Some(c) = command {
        app.command(c);
    }
}

fn node_tree(
    ui: &mut egui::Ui,
    d: &decompose::Segmentation,
    n: usize,
    shown: Option<usize>,
    picked: &mut Option<usize>,
) {
    let node = &d.nodes[n];
    let decision = node.decision().describe();
    if node.is_leaf() {
        let text = format!("node {n}: {}: {decision}", count(node.faces.len(), "face"));
        if ui.selectable_label(shown == Some(n), text).clicked() {
            *picked = Some(n);
        }
        return;
    }
    // A header does not wrap: it says what was decided, the line under it why.
    let verdict = decision.split(':').next().unwrap_or("");
    let text = format!("node {n}: {}, {verdict}", count(node.faces.len(), "face"));
    egui::CollapsingHeader::new(text)
        .id_salt(("node", n))
        .default_open(node.depth < 1)
        .show(ui, |ui| {
            ui.label(RichText::new(&decision).weak());
            if ui
                .selectable_label(shown == Some(n), format!("show split into {}", node.k()))
                .clicked()
            {
                *picked = Some(n);
            }
            for &c in node.children() {
                node_tree(ui, d, c.idx(), shown, picked);
            }
        });
}

/// The detail of Auto in words: coarse, normal or fine, or the number between them.
fn detail_words(detail: f64) -> String {
    match detail {
        d if (d - 0.25).abs() < 0.01 => "coarse".into(),
        d if (d - 0.5).abs() < 0.01 => "normal".into(),
        d if (d - 0.75).abs() < 0.01 => "fine".into(),
        d => format!("{d:.2}"),
    }
}

/// The detail slider of Auto: coarse … fine. Returns whether it moved (the tree shown is
/// then cut again at the new detail).
fn detail_slider(p: &mut Params, ui: &mut egui::Ui) -> bool {
    let mut detail = p.detail.value();
    let mut moved = false;
    ui.horizontal(|ui| {
        ui.spacing_mut().slider_width = 80.0;
        ui.label("coarse");
        let r = ui
            .add(
                egui::Slider::new(&mut detail, 0.0..=1.0)
                    .custom_formatter(|v, _| detail_words(v))
                    .custom_parser(|t| t.parse().ok())
                    .trailing_fill(true),
            )
            .on_hover_text(Parameter::DETAIL.help());
        ui.label("fine");
        if r.changed() {
            p.detail = decompose::Detail::Value(detail);
            moved = true;
        }
    });
    moved
}

/// A slider for the real parameter `p`: the table's span, label and doc.
fn real_slider(ui: &mut egui::Ui, value: &mut f32, p: &Parameter) {
    let (lo, hi) = p.span.unwrap_or((0.0, 1.0));
    ui.add(egui::Slider::new(value, lo as f32..=hi as f32).text(p.label))
        .on_hover_text(p.help());
}

/// A slider for the count parameter `p`: the table's span, label and doc; `log` for spans
/// over orders of magnitude.
fn count_slider(ui: &mut egui::Ui, value: &mut usize, p: &Parameter, log: bool) {
    let (lo, hi) = p.span.unwrap_or((0.0, 100.0));
    ui.add(
        egui::Slider::new(value, lo as usize..=hi as usize)
            .logarithmic(log)
            .text(p.label),
    )
    .on_hover_text(p.help());
}

/// A menu of an enum parameter `p`'s variants `all`, in `words`.
fn choice<T: Copy + PartialEq>(
    ui: &mut egui::Ui,
    value: &mut T,
    p: &Parameter,
    all: &[T],
    words: fn(T) -> &'static str,
) {
    egui::ComboBox::from_label(p.label)
        .selected_text(words(*value))
        .show_ui(ui, |ui| {
            for &v in all {
                ui.selectable_value(value, v, words(v));
            }
        })
        .response
        .on_hover_text(p.help());
}

/// A checkbox for the optional count parameter `p` and, when checked, its value; unchecked
/// is unset. A newly checked box starts at the default, or at the span's low end.
fn optional_count(ui: &mut egui::Ui, value: &mut Option<usize>, p: &Parameter, text: &str) {
    let mut on = value.is_some();
    ui.horizontal(|ui| {
        ui.checkbox(&mut on, text).on_hover_text(p.help());
        if on {
            let (lo, hi) = p.span.unwrap_or((0.0, 100.0));
            let start = match p.default_value() {
                decompose::params::Value::Count(n) => n as usize,
                _ => lo as usize,
            };
            let mut n = value.unwrap_or(start);
            ui.add(egui::DragValue::new(&mut n).range(lo as usize..=hi as usize));
            *value = Some(n);
        }
    });
    if !on {
        *value = None;
    }
}

/// The parameters the Parameters section shows, each by its table entry (the inventory its
/// test checks against the library's table). The others have their control elsewhere
/// ([`ELSEWHERE`]).
#[cfg(test)]
const SHOWN: [&Parameter; 19] = [
    &Parameter::EPSILON,
    &Parameter::DELTA,
    &Parameter::THICKNESS_WEIGHT,
    &Parameter::ETA_CONVEX,
    &Parameter::MAX_DEPTH,
    &Parameter::MAX_ITERATIONS,
    &Parameter::MIN_FACES,
    &Parameter::MIN_ISLAND,
    &Parameter::JOIN_GAP,
    &Parameter::SPECK_AREA,
    &Parameter::SAMPLES,
    &Parameter::EXACT_MAX_FACES,
    &Parameter::PAIR_CANDIDATES,
    &Parameter::CANDIDATE_EPSILON,
    &Parameter::BOUNDARY,
    &Parameter::DISTANCE_PATH,
    &Parameter::GEODESIC,
    &Parameter::K,
    &Parameter::PROXY_FACES,
];

/// Parameters set outside the Parameters section: detail by the slider beside Auto, the
/// segment count by the Decomposition section's count, and the memory budget, which the
/// window leaves at its default (half the physical memory) as `segment` does.
#[cfg(test)]
const ELSEWHERE: [&Parameter; 3] = [
    &Parameter::DETAIL,
    &Parameter::TARGET_SEGMENTS,
    &Parameter::MEMORY_BUDGET,
];

/// The Parameters section: a control per entry of `SHOWN`, its range, label and tooltip
/// read from the parameter table; the error of an invalid combination; Reset.
fn parameters(p: &mut Params, ui: &mut egui::Ui) {
    real_slider(ui, &mut p.epsilon, &Parameter::EPSILON);
    real_slider(ui, &mut p.delta, &Parameter::DELTA);
    real_slider(ui, &mut p.thickness_weight, &Parameter::THICKNESS_WEIGHT);
    real_slider(ui, &mut p.eta_convex, &Parameter::ETA_CONVEX);
    count_slider(ui, &mut p.max_depth, &Parameter::MAX_DEPTH, false);
    count_slider(ui, &mut p.max_iterations, &Parameter::MAX_ITERATIONS, false);
    count_slider(ui, &mut p.min_faces, &Parameter::MIN_FACES, false);
    count_slider(ui, &mut p.min_island, &Parameter::MIN_ISLAND, false);
    real_slider(ui, &mut p.join_gap, &Parameter::JOIN_GAP);
    real_slider(ui, &mut p.speck_area, &Parameter::SPECK_AREA);
    count_slider(ui, &mut p.samples, &Parameter::SAMPLES, false);
    count_slider(
        ui,
        &mut p.exact_max_faces,
        &Parameter::EXACT_MAX_FACES,
        true,
    );
    count_slider(
        ui,
        &mut p.pair_candidates,
        &Parameter::PAIR_CANDIDATES,
        false,
    );
    real_slider(ui, &mut p.candidate_epsilon, &Parameter::CANDIDATE_EPSILON);
    choice(
        ui,
        &mut p.boundary,
        &Parameter::BOUNDARY,
        &BoundaryMode::ALL,
        BoundaryMode::words,
    );
    choice(
        ui,
        &mut p.distance_path,
        &Parameter::DISTANCE_PATH,
        &DistancePath::ALL,
        DistancePath::words,
    );
    choice(
        ui,
        &mut p.geodesic,
        &Parameter::GEODESIC,
        &GeodesicMode::ALL,
        GeodesicMode::words,
    );
    optional_count(ui, &mut p.k, &Parameter::K, "fixed k (off: automatic)");
    optional_count(
        ui,
        &mut p.proxy_faces,
        &Parameter::PROXY_FACES,
        "proxy for big meshes, faces",
    );
    if let Err(e) = p.validate() {
        ui.colored_label(Color32::from_rgb(230, 90, 70), e.to_string());
    }
    if ui.button("Reset parameters").clicked() {
        *p = Params::default();
    }
}

fn transform(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.label("Keys apply:");
        for (mode, label) in [
            (TransformMode::Translate, "translate"),
            (TransformMode::Scale, "scale"),
            (TransformMode::Rotate, "rotate"),
        ] {
            ui.selectable_value(&mut app.mode, mode, label);
        }
    });
    let Some(i) = app.scene.selected.filter(|&i| i < app.scene.models.len()) else {
        ui.label("No model selected");
        return;
    };
    let playing = app.animation.playing;
    let trs = &mut app.scene.models[i].state.trs;
    let mut changed = false;
    ui.add_enabled_ui(!playing, |ui| {
        ui.horizontal(|ui| {
            ui.label("translate");
            for (a, name) in ["x", "y", "z"].iter().enumerate() {
                changed |= ui
                    .add(
                        egui::DragValue::new(&mut trs.translation[a])
                            .speed(0.01)
                            .custom_formatter(no_negative_zero)
                            .prefix(*name),
                    )
                    .changed();
            }
        });
        let (ex, ey, ez) = trs.rotation.to_euler(glam::EulerRot::XYZ);
        let mut euler = [ex.to_degrees(), ey.to_degrees(), ez.to_degrees()];
        let mut turned = false;
        ui.horizontal(|ui| {
            ui.label("rotate °");
            for (a, name) in ["x", "y", "z"].iter().enumerate() {
                turned |= ui
                    .add(
                        egui::DragValue::new(&mut euler[a])
                            .speed(1.0)
                            .custom_formatter(no_negative_zero)
                            .prefix(*name),
                    )
                    .changed();
            }
        });
        if turned {
            trs.rotation = glam::Quat::from_euler(
                glam::EulerRot::XYZ,
                euler[0].to_radians(),
                euler[1].to_radians(),
                euler[2].to_radians(),
            );
            changed = true;
        }
        ui.horizontal(|ui| {
            ui.label("scale");
            for (a, name) in ["x", "y", "z"].iter().enumerate() {
                changed |= ui
                    .add(
                        egui::DragValue::new(&mut trs.scale[a])
                            .speed(0.01)
                            .range(0.001..=1000.0)
                            .prefix(*name),
                    )
                    .changed();
            }
        });
    });
    if changed {
        let record = &mut app.scene.models[i];
        record.model.transform = record.state.trs.matrix();
    }
    if ui
        .add_enabled(!playing, egui::Button::new("Reset transform"))
        .clicked()
    {
        app.command(Command::ResetTransform);
    }
}

fn geometry(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    let has_model = app.scene.selected.is_some();
    ui.add_enabled_ui(has_model, |ui| {
        if ui.button("Loop subdivide (s)").clicked() {
            act(app, Action::Subdivide);
        }
        ui.horizontal(|ui| {
            if ui.button("Previous hole").clicked() {
                app.command(Command::PreviousHole);
            }
            if ui.button("Next hole (h)").clicked() {
                act(app, Action::NextHole);
            }
        });
        ui.horizontal(|ui| {
            ui.selectable_value(&mut app.fill, FillMethod::Fan, "fan");
            ui.selectable_value(&mut app.fill, FillMethod::Minimal, "minimal");
            let has_hole = app
                .selected_model()
                .is_some_and(|m| m.highlighted_loop.is_some());
            if ui
                .add_enabled(has_hole, egui::Button::new("Fill hole (z)"))
                .clicked()
            {
                act(app, Action::FillHole);
            }
        });
    });
}

fn animation(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        if ui.button("Add keyframe (/)").clicked() {
            act(app, Action::AddKeyframe);
        }
        let label = if app.animation.playing {
            "Stop (.)"
        } else {
            "Play (.)"
        };
        if ui
            .add_enabled(app.animation.can_play(), egui::Button::new(label))
            .clicked()
        {
            act(app, Action::ToggleAnimation);
        }
    });
    ui.checkbox(&mut app.animation.looping, "loop");
    ui.add(egui::Slider::new(&mut app.animation.speed, 0.1..=5.0).text("keys / s"));
    let mut delete = None;
    for k in 0..app.animation.keyframes.len() {
        ui.horizontal(|ui| {
            ui.label(format!("keyframe {}", k + 1));
            if ui.small_button("delete").clicked() {
                delete = Some(k);
            }
        });
    }
    if let Some(k) = delete {
        app.command(Command::DeleteKeyframe(k));
    }
}

/// A field's number with at most three decimals and never "-0" (what rounding a tiny
/// negative number gives).
fn no_negative_zero(value: f64, decimals: std::ops::RangeInclusive<usize>) -> String {
    let places = (*decimals.end()).min(3);
    let text = format!("{value:.places$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => text,
    }
}

fn inspector(app: &mut MeshsegApp, ui: &mut egui::Ui) {
    ui.heading("Inspector");
    let proxy = (app.selected_record())
        .and_then(|r| r.state.decomposition.as_ref())
        .and_then(|d| d.report.proxy.as_ref());
    if let Some(proxy) = proxy {
        ui.label(format!(
            "Decomposed through a proxy: {} of {} faces, boundaries refined on {}",
            crate::gui::thousands(proxy.proxy_faces),
            crate::gui::thousands(proxy.mesh_faces),
            crate::gui::thousands(proxy.band_faces)
        ));
        ui.separator();
    }
    super::edit::inspector(app, ui);
    // The face clicked, else the one under the pointer; the heading says which.
    let shown = app.inspected.or(app.viewport.hovered);
    let Some((m, f)) = shown else {
        ui.label("Point at a face to inspect it; click to keep it.");
        return;
    };
    if app.inspected.is_some() {
        ui.label("The face clicked (its patch lit in the view):");
    } else {
        ui.weak("The face under the pointer (click to keep it):");
    }
    let Some(record) = app.scene.models.get(m) else {
        return;
    };
    let model = &record.model;
    if f.idx() >= model.mesh().num_faces() {
        return;
    }
    ui.label(format!("model: {}", model.name));
    ui.label(format!("face: {}", f.idx()));
    let label = model.labels()[f.idx()];
    match label {
        Some(l) => {
            let [r, g, b] = model.patch_colours().colour_bytes(Some(l));
            ui.horizontal(|ui| {
                ui.label(format!("patch: {l}"));
                swatch(ui, Color32::from_rgb(r, g, b));
            });
            if let Some(rep) = model.representatives.get(l as usize) {
                ui.label(format!("representative: face {}", rep.idx()));
            }
        }
        None => {
            ui.label("patch: fuzzy (unassigned)");
        }
    }
    ui.label(format!("area: {}", significant(model.mesh().face_area(f))));
    match super::thickness::reading(record, f, app.scene.options.thickness) {
        Some(Reading::Value(v)) => {
            ui.horizontal(|ui| {
                ui.label(format!("thickness: {}", significant(v as f64)));
                if let Some(scale) = super::thickness::scene_scale(&app.scene) {
                    let [r, g, b] = ramp_colour(scale.normalise(v));
                    swatch(ui, Color32::from_rgb(r, g, b));
                }
            });
        }
        Some(Reading::Measuring) => {
            ui.label("thickness: computing…");
        }
        None => {}
    }
    if let Some(session) = record.state.session.as_ref() {
        ui.separator();
        ui.label("P(face in patch):");
        for (j, p) in session.probabilities(f.idx()).iter().enumerate() {
            ui.horizontal(|ui| {
                let [r, g, b] = model.patch_colours().colour_bytes(Some(j as u32));
                swatch(ui, Color32::from_rgb(r, g, b));
                ui.add(
                    egui::ProgressBar::new(*p)
                        .desired_width(110.0)
                        .text(format!("{j}: {p:.3}")),
                );
            });
        }
    }
    if app.inspected.is_some() && ui.button("Clear").clicked() {
        app.inspected = None;
    }
}

/// `x` to four significant digits, in scientific notation where fixed would need more than
/// four decimals or five digits before the point: an area of a millimetre-scale mesh reads
/// 2.417e-7, not 0.00000.
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if (-4..5).contains(&magnitude) {
        let decimals = (3 - magnitude).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

fn help_window(app: &mut MeshsegApp, ctx: &egui::Context) {
    let mut open = app.show_help;
    egui::Window::new("Keys")
        .open(&mut open)
        .resizable(false)
        .show(ctx, |ui| {
            ui.label(
                "Mouse: drag to orbit about the point grabbed (left or right button), \
                 middle-drag or scroll to zoom, Shift+drag to pan (the point grabbed follows \
                 the pointer), click a face to inspect it. Keys work whenever no text field \
                 has the keyboard.",
            );
            ui.separator();
            // Two columns of keys, so that the list fits a laptop's window; a window smaller
            // still scrolls it.
            let room = (ctx.content_rect().height() - 160.0).max(120.0);
            egui::ScrollArea::vertical()
                .max_height(room)
                .min_scrolled_height(room)
                .show(ui, |ui| {
                    let rows = SHORTCUTS.len().div_ceil(2);
                    egui::Grid::new("keys").striped(true).show(ui, |ui| {
                        for row in 0..rows {
                            for s in [row, row + rows].iter().filter_map(|&i| SHORTCUTS.get(i)) {
                                ui.monospace(describe(s.trigger));
                                ui.label(s.description);
                            }
                            ui.end_row();
                        }
                    });
                });
        });
    app.show_help = open;
}

fn error_window(app: &mut MeshsegApp, ctx: &egui::Context) {
    let Some(message) = app.error.clone() else {
        return;
    };
    let mut dismissed = false;
    egui::Window::new("Error")
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_TOP, [0.0, 40.0])
        .show(ctx, |ui| {
            ui.colored_label(Color32::from_rgb(230, 90, 70), &message);
            if ui.button("Dismiss").clicked() {
                dismissed = true;
            }
        });
    if dismissed {
        app.error = None;
    }
}

/// Display ▸ Thickness's legend, painted over the bottom left corner of the view `rect`: the
/// ramp from the scene's thinnest value to its thickest, marked at both ends and at its middle
/// (which the log scale puts nearer the thin end), or "computing…" while models are measured.
fn thickness_legend(ui: &egui::Ui, rect: egui::Rect, legend: &Legend) {
    const BAR: egui::Vec2 = egui::vec2(220.0, 14.0);
    const PAD: f32 = 10.0;
    let font = egui::FontId::proportional(13.0);
    let text = Color32::from_gray(235);
    let height = if legend.scale.is_some() { 64.0 } else { 30.0 };
    let frame = egui::Rect::from_min_size(
        rect.left_bottom() + egui::vec2(12.0, -12.0 - height),
        egui::vec2(BAR.x + 2.0 * PAD, height),
    );
    let painter = ui.painter_at(rect);
    painter.rect_filled(frame, 6.0, Color32::from_black_alpha(200));
    let title = if legend.measuring {
        "Thickness: computing…"
    } else {
        "Thickness"
    };
    let top = frame.min + egui::vec2(PAD, 7.0);
    painter.text(top, egui::Align2::LEFT_TOP, title, font.clone(), text);
    let Some(scale) = legend.scale else {
        return;
    };
    let bar = egui::Rect::from_min_size(top + egui::vec2(0.0, 20.0), BAR);
    // The ramp as a strip of quads, one colour a vertex column.
    const STEPS: u32 = 64;
    let mut mesh = egui::Mesh::default();
    for i in 0..=STEPS {
        let t = i as f32 / STEPS as f32;
        let [r, g, b] = ramp_colour(t);
        let colour = Color32::from_rgb(r, g, b);
        let x = egui::lerp(bar.left()..=bar.right(), t);
        mesh.colored_vertex(egui::pos2(x, bar.top()), colour);
        mesh.colored_vertex(egui::pos2(x, bar.bottom()), colour);
        if i > 0 {
            let k = 2 * i;
            mesh.add_triangle(k - 2, k - 1, k);
            mesh.add_triangle(k - 1, k + 1, k);
        }
    }
    painter.add(mesh);
    for (t, align) in [
        (0.0, egui::Align2::LEFT_TOP),
        (0.5, egui::Align2::CENTER_TOP),
        (1.0, egui::Align2::RIGHT_TOP),
    ] {
        let x = egui::lerp(bar.left()..=bar.right(), t);
        painter.vline(x, bar.bottom()..=bar.bottom() + 4.0, (1.0, text));
        let value = significant(scale.value_at(t) as f64);
        let at = egui::pos2(x, bar.bottom() + 5.0);
        painter.text(at, align, value, font.clone(), text);
    }
}

/// A small square of a patch's colour (drawn, not a glyph: the bundled fonts lack "■").
fn swatch(ui: &mut egui::Ui, colour: Color32) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
    ui.painter().rect_filled(rect, 2.0, colour);
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_parameter_has_one_control() {
        // Each table entry is shown in the Parameters section or named as set elsewhere,
        // exactly once, so a parameter added to the library cannot be left without one.
        let mut named: Vec<&str> = super::SHOWN
            .iter()
            .chain(super::ELSEWHERE.iter())
            .map(|p| p.name)
            .collect();
        named.sort_unstable();
        let mut all: Vec<&str> = decompose::PARAMETERS.iter().map(|p| p.name).collect();
        all.sort_unstable();
        assert_eq!(named, all);
        // A slider offers only values the library accepts.
        for p in super::SHOWN {
            if let Some((lo, hi)) = p.span {
                let params = |v: f64| {
                    let mut json = serde_json::to_value(decompose::Params::default()).unwrap();
                    json[p.name] = match p.range {
                        decompose::params::Range::Real { .. } => serde_json::json!(v as f32),
                        _ => serde_json::json!(v as u64),
                    };
                    serde_json::from_value::<decompose::Params>(json).unwrap()
                };
                params(lo)
                    .validate()
                    .unwrap_or_else(|e| panic!("{}: {e}", p.name));
                params(hi)
                    .validate()
                    .unwrap_or_else(|e| panic!("{}: {e}", p.name));
            }
        }
    }

    #[test]
    fn fields_never_read_minus_zero() {
        assert_eq!(super::no_negative_zero(-0.0001, 0..=3), "0.000");
        assert_eq!(super::no_negative_zero(-0.0, 0..=0), "0");
        assert_eq!(super::no_negative_zero(-0.25, 0..=3), "-0.250");
        assert_eq!(super::no_negative_zero(12.5, 0..=1), "12.5");
    }

    #[test]
    fn small_areas_stay_legible() {
        assert_eq!(super::significant(2.417e-7), "2.417e-7");
        assert_eq!(super::significant(0.012346), "0.01235");
        assert_eq!(super::significant(1.5), "1.500");
        assert_eq!(super::significant(1234.4), "1234");
        assert_eq!(super::significant(123456.0), "1.235e5");
        assert_eq!(super::significant(0.0), "0");
    }
}
