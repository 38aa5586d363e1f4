//! The window driven through egui_kittest on a real wgpu device (lavapipe in CI): buttons are
//! found and clicked through the accessibility tree, the scene is checked, and the window is
//! compared with committed snapshots (`UPDATE_SNAPSHOTS=1` rewrites them).

use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use meshseg::gui::{Launch, MeshsegApp, ViewSize};
use meshseg_tests::asset;

mod window;
use window::{click, harness, harness_on, render_state_with, settle, snapshot};

/// The window with the asset `name` loaded, or `None` (skipped) as [`harness`].
fn opened(name: &str) -> Option<Harness<'static, MeshsegApp>> {
    let mut h = harness(Launch {
        mesh: Some(asset(name)),
        ..Launch::default()
    })?;
    settle(&mut h);
    Some(h)
}

/// An empty folder of this test's own under the system's temporary folder.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("meshseg-gui-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    dir
}

#[test]
fn decompose_partition_increment_cut() {
    let Some(mut h) = opened("genus4.obj") else {
        return;
    };
    let app = h.state();
    assert_eq!(app.scene.models.len(), 1);
    let faces = app.scene.models[0].model.mesh().num_faces();
    assert_eq!(faces, 5900);
    assert!(
        app.scene.models[0].model.texture().is_some(),
        "the OBJ's map_Kd texture loads"
    );
    assert_eq!(app.fuzzy_count(), faces, "nothing decomposed yet");
    // Cut is disabled, with its reason shown.
    h.get_by_label("Cut: not decomposed yet");
    assert!(
        h.state().status.starts_with("Opening genus4.obj: done in"),
        "status names the file: {}",
        h.state().status
    );
    snapshot(&mut h, "opened");

    click(&mut h, "Decompose");
    let fuzzy = h.state().fuzzy_count();
    assert!(
        fuzzy > 0 && fuzzy < faces,
        "a binary split leaves some fuzzy faces: {fuzzy}"
    );
    let labels: std::collections::BTreeSet<u32> = h.state().scene.models[0]
        .model
        .labels()
        .iter()
        .flatten()
        .copied()
        .collect();
    assert_eq!(labels.into_iter().collect::<Vec<_>>(), vec![0, 1]);
    assert!(
        h.state().cut_blocker().is_some(),
        "cut waits for the fuzzy faces"
    );

    click(&mut h, "Partition");
    assert_eq!(h.state().fuzzy_count(), 0);
    snapshot(&mut h, "partitioned");

    click(&mut h, "Increment k");
    let k = h.state().scene.models[0]
        .state
        .session
        .as_ref()
        .map(|s| s.k());
    assert_eq!(k, Some(3));
    click(&mut h, "Partition");
    assert_eq!(h.state().fuzzy_count(), 0);
    assert_eq!(h.state().cut_blocker(), None);
    let whole = h.state().scene.models[0].model.patch_colours().clone();

    click(&mut h, "Cut");
    let app = h.state();
    // Each part keeps the colour its patch had.
    for r in &app.scene.models {
        let label = r.model.labels()[0].expect("a part is one patch");
        assert_eq!(
            r.model.patch_colours().colour_bytes(Some(label)),
            whole.colour_bytes(Some(label)),
            "{}",
            r.model.name
        );
    }
    let parts = app.scene.models.len();
    assert!(parts >= 3, "one model per patch: {parts}");
    let total: usize = (app.scene.models.iter())
        .map(|r| r.model.mesh().num_faces())
        .sum();
    assert_eq!(total, faces, "the parts share out the faces");
    for r in &app.scene.models {
        assert!(
            !r.model.mesh().boundary_loops().is_empty(),
            "{} has a cut boundary",
            r.model.name
        );
    }
    snapshot(&mut h, "cut");

    // A part's cut boundary is a hole: find it (h) and fill it (z) on the worker.
    // A part whose colour is not the palette's first, which a fresh colouring would give.
    let i = (h.state().scene.models.iter())
        .position(|r| r.model.patch_colours().pairs().all(|(_, slot)| slot != 0))
        .expect("a part in another colour than the first");
    h.state_mut().scene.selected = Some(i);
    let before = h.state().scene.models[i].model.mesh().clone();
    let colour_of = |h: &Harness<'_, MeshsegApp>| {
        let m = &h.state().scene.models[i].model;
        m.patch_colours().colour_bytes(m.labels()[0])
    };
    let colour_before = colour_of(&h);
    let holes = before.boundary_loops().len();
    h.key_press(egui::Key::H);
    h.step();
    let hole = h.state().scene.models[i]
        .model
        .highlighted_loop
        .clone()
        .expect("h highlights a hole");
    // The camera turns to it: the view's centre is the hole's centre.
    let centre = {
        let r = &h.state().scene.models[i].model;
        let mesh = r.mesh();
        let sum: glam::Vec3 = (hole.iter())
            .map(|&e| {
                r.transform
                    .transform_point3(mesh.positions()[mesh.origin(e).idx()])
            })
            .sum();
        sum / hole.len() as f32
    };
    let camera = &h.state().viewport.camera;
    assert!(
        camera.target.distance(centre) < 1e-4 * camera.scene_radius.max(1.0),
        "the camera looks at the hole: {} against {centre}",
        camera.target
    );
    h.key_press(egui::Key::Z);
    settle(&mut h);
    let after = h.state().scene.models[i].model.mesh().clone();
    assert_eq!(after.boundary_loops().len(), holes - 1, "one hole closed");
    assert_eq!(
        after.num_faces(),
        before.num_faces() + hole.len(),
        "the default fan closes a loop of n edges with n triangles"
    );
    assert!(h.state().scene.models[i].model.highlighted_loop.is_none());
    after.validate().expect("the filled mesh is valid");
    // The new faces take their neighbours' patch: nothing is fuzzy, Cut stays possible.
    assert_eq!(h.state().fuzzy_count(), 0, "filled faces are not fuzzy");
    assert_eq!(colour_of(&h), colour_before, "the part keeps its colour");
    assert_eq!(h.state().cut_blocker(), None);
}

#[test]
fn keys_toggle_display_and_help_lists_them() {
    let Some(mut h) = opened("dumbbell.obj") else {
        return;
    };
    assert!(!h.state().scene.options.edges);
    h.key_press(egui::Key::E);
    h.step();
    assert!(h.state().scene.options.edges);
    h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::D);
    h.step();
    assert!(h.state().scene.options.dual_graph);
    // The plain d decomposes instead.
    h.key_press(egui::Key::D);
    settle(&mut h);
    assert!(h.state().scene.models[0].state.session.is_some());
    h.key_press(egui::Key::P);
    settle(&mut h);
    assert_eq!(h.state().fuzzy_count(), 0);
    h.key_press(egui::Key::F1);
    h.step();
    h.step();
    h.get_by_label("decompose (k = 2, fuzzy faces grey)");
    // The window takes its size from its content over a few frames.
    h.run();
    h.get_by_label("Shift+D");
    // Every key of the list shows, inside the 1280 × 800 window and inside the Keys window
    // (not scrolled out of its view).
    let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 800.0));
    let window = (h.get_all_by_label("Keys").map(|n| n.rect()))
        .max_by(|a, b| a.area().total_cmp(&b.area()))
        .expect("the Keys window")
        .intersect(screen);
    for s in meshseg::gui::shortcuts::SHORTCUTS {
        for node in h.get_all_by_label(s.description) {
            let rect = node.rect();
            assert!(
                window.contains_rect(rect),
                "{:?} lies at {rect:?}",
                s.description
            );
        }
    }
    // A long message is cut short at the window's edge instead of running off it.
    h.key_press(egui::Key::F1);
    h.state_mut().status = "a long message ".repeat(40);
    h.step();
    h.step();
    let status = h.get_by_label_contains("a long message").rect();
    assert!(
        status.max.x <= 1280.0,
        "the status ends at {}",
        status.max.x
    );
}

#[test]
fn a_bad_file_shows_an_error_and_keeps_the_scene() {
    let Some(mut h) = opened("table.obj") else {
        return;
    };
    let dir = scratch("bad");
    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nf 1 2 3 oops\n").unwrap();
    h.state_mut().command(meshseg::gui::Command::Open(bad));
    h.step();
    while h.state().busy() {
        h.step();
    }
    h.step();
    assert!(h.state().error.is_some(), "the error is shown");
    assert_eq!(h.state().scene.models.len(), 1);
    assert_eq!(h.state().scene.models[0].model.name, "table.obj");
    click_dismiss(&mut h);
    assert_eq!(h.state().error, None);
}

fn click_dismiss(h: &mut Harness<'_, MeshsegApp>) {
    h.get_by_label("Dismiss").click();
    h.step();
    h.step();
}

#[test]
fn a_long_decomposition_keeps_the_ui_running_and_cancels() {
    let Some(mut h) = harness(Launch::default()) else {
        return;
    };
    // A big mesh with the exact path forced and many levels: seconds of work per split.
    let soup = halfedge::shapes::torus(96, 40, 1.0, 0.35);
    let (mesh, _) = halfedge::Mesh::from_soup(&soup).unwrap();
    let dir = scratch("long");
    let path = dir.join("torus.obj");
    halfedge::io::write(&path, &mesh, &Default::default()).unwrap();
    h.state_mut().command(meshseg::gui::Command::Open(path));
    settle(&mut h);
    {
        let app = h.state_mut();
        app.params.distance_path = decompose::DistancePath::Dijkstra;
        app.params.max_depth = 12;
        app.params.exact_max_faces = 1_000_000;
    }
    click_no_wait(&mut h, "Auto");
    assert!(h.state().busy(), "the decomposition runs");
    let frames = h.state().viewport.frames();
    let start = Instant::now();
    while start.elapsed() < Duration::from_millis(1500) {
        h.step();
    }
    // Software rendering of a 1280×800 window in a debug build takes a good part of 100 ms a
    // frame; what matters is that frames keep coming while the worker computes.
    let stepped = h.state().viewport.frames() - frames;
    assert!(
        stepped >= 3,
        "the view kept drawing: {stepped} frames in 0.5 s"
    );
    assert!(h.state().busy(), "still running after 0.5 s");
    h.get_by_label("Cancel").click();
    h.step();
    h.step();
    assert!(!h.state().busy(), "Cancel ends the job at once for the UI");
    let running = h.state().cancelled_running.clone().unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    while running.load(Ordering::Acquire) {
        assert!(Instant::now() < deadline, "the worker did not stop");
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(h.state().error, None);
    assert!(
        h.state().scene.models[0]
            .model
            .labels()
            .iter()
            .all(|l| l.is_none())
    );
}

fn click_no_wait(h: &mut Harness<'_, MeshsegApp>, label: &str) {
    h.get_by_label(label).click();
    h.step();
    h.step();
}

#[test]
fn exports_write_the_seg_the_coloured_mesh_and_the_parts() {
    use meshseg::gui::{Command, Export};
    let Some(mut h) = opened("dumbbell.obj") else {
        return;
    };
    let dir = scratch("export");
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    let seg = dir.join("dumbbell.seg");

    // Fuzzy faces block an export, with the reason shown, and nothing is written.
    click(&mut h, "Decompose");
    h.state_mut()
        .command(Command::Export(Export::Seg, seg.clone()));
    h.run();
    assert!(
        h.state()
            .error
            .as_deref()
            .is_some_and(|e| e.contains("fuzzy")),
        "{:?}",
        h.state().error
    );
    assert!(!seg.exists());
    for _ in 0..3 {
        h.step();
    }
    click_dismiss(&mut h);

    click(&mut h, "Partition");
    let faces = h.state().scene.models[0].model.mesh().num_faces();
    let coloured = dir.join("dumbbell.colored.ply");
    for (kind, path) in [
        (Export::Seg, seg.clone()),
        (Export::Coloured, coloured.clone()),
        (Export::Parts, dir.join("parts")),
    ] {
        h.state_mut().command(Command::Export(kind, path));
        settle(&mut h);
        assert!(
            h.state().status.starts_with("Wrote"),
            "{}",
            h.state().status
        );
    }
    let labels = std::fs::read_to_string(&seg).unwrap();
    assert_eq!(labels.lines().count(), faces, "one label per face");
    let soup = halfedge::io::read(&coloured).expect("the coloured PLY reads back");
    assert_eq!(soup.polygon_offsets.len() - 1, faces);
    // Each face of the file has the colour its patch has in the window. The PLY is binary
    // little-endian and ends with its faces, one row each of a count byte, three 4-byte
    // indices and the red, green and blue bytes (the dumbbell is all triangles).
    let bytes = std::fs::read(&coloured).unwrap();
    let rows = &bytes[bytes.len() - 16 * faces..];
    let model = &h.state().scene.models[0].model;
    for (f, row) in rows.chunks(16).enumerate() {
        assert_eq!(row[0], 3, "face {f} is a triangle");
        let file_colour = [row[13], row[14], row[15]];
        let face = model
            .mesh()
            .face_source()
            .iter()
            .position(|&p| p as usize == f);
        let window = model
            .patch_colours()
            .colour_bytes(face.and_then(|t| model.labels()[t]));
        assert_eq!(file_colour, window, "face {f}");
    }
    let parts = std::fs::read_dir(dir.join("parts")).unwrap().count();
    assert_eq!(parts, 2, "one OBJ per patch of a binary split");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_mesh_too_large_for_the_gpu_is_reported_once_and_the_window_goes_on() {
    // A device allowing 48 KiB buffers: egui's own fit, genus4's 5,900 faces do not.
    let Some(rs) = render_state_with(Some(48 * 1024)) else {
        return;
    };
    let Some(mut h) = harness_on(
        rs,
        Launch {
            mesh: Some(asset("genus4.obj")),
            ..Launch::default()
        },
    ) else {
        return;
    };
    h.step();
    while h.state().busy() {
        h.step();
    }
    for _ in 0..3 {
        h.step();
    }
    let error = h.state().error.clone().expect("the view reports the mesh");
    assert!(
        error.contains("genus4.obj") && error.contains("too large to draw"),
        "{error}"
    );
    click_dismiss(&mut h);
    for _ in 0..5 {
        h.step();
    }
    assert_eq!(
        h.state().error,
        None,
        "a dismissed view error stays dismissed"
    );
    assert_eq!(h.state().scene.models.len(), 1, "the model is still there");
    // The rest of the window still works.
    h.key_press(egui::Key::E);
    h.step();
    assert!(h.state().scene.options.edges);
}

/// The pixels of the 3D view in the harness's last picture, and its scale (pixels a point).
fn view_pixels(h: &mut Harness<'_, MeshsegApp>) -> (image::RgbaImage, egui::Rect) {
    let image = h.render().expect("the harness renders");
    let rect = h.state().viewport.rect.expect("the view was drawn");
    let ppp = h.ctx.pixels_per_point();
    let px = egui::Rect::from_min_max(
        (rect.min.to_vec2() * ppp).to_pos2(),
        (rect.max.to_vec2() * ppp).to_pos2(),
    );
    (image, px)
}

/// The dumbbell as one patch over the whole model, so the view shows one palette colour, and
/// that colour; `None` (skipped) as [`harness`].
fn one_patch_dumbbell() -> Option<(Harness<'static, MeshsegApp>, [u8; 3])> {
    let mut h = opened("dumbbell.obj")?;
    let record = &mut h.state_mut().scene.models[0];
    let n = record.model.mesh().num_faces();
    record
        .model
        .set_labels(vec![Some(0); n])
        .expect("one label a face");
    let swatch = record.model.patch_colours().colour_bytes(Some(0));
    h.run();
    Some((h, swatch))
}

#[test]
fn the_view_shows_the_theme_background_and_the_swatch_colours() {
    let Some((mut h, swatch)) = one_patch_dumbbell() else {
        return;
    };
    let (image, view) = view_pixels(&mut h);
    let channel_gap = |a: [u8; 3], b: [u8; 3]| {
        (0..3)
            .map(|i| (a[i] as i32 - b[i] as i32).abs())
            .max()
            .unwrap_or(0)
    };
    let rgb = |x: f32, y: f32| {
        let p = image.get_pixel(x as u32, y as u32);
        [p[0], p[1], p[2]]
    };

    // The view's corners show the theme's background, byte for byte within 2/255 (the
    // double sRGB conversion made (28, 28, 33) show as (3, 3, 4)).
    let background = meshseg::render::Theme::new(false).background_bytes();
    for (x, y) in [
        (view.left() + 3.0, view.top() + 3.0),
        (view.right() - 4.0, view.top() + 3.0),
        (view.left() + 3.0, view.bottom() - 4.0),
        (view.right() - 4.0, view.bottom() - 4.0),
    ] {
        let got = rgb(x, y);
        assert!(
            channel_gap(got, background) <= 2,
            "background at ({x}, {y}) is {got:?}, the theme's {background:?}"
        );
    }

    // Faces are lit as colour × (0.3 + 0.7 |n·l|): the dumbbell's round ends have faces
    // that nearly face the light, whose pixels are the swatch itself. The brightest pixel
    // that is a shade of the swatch must match it within 6/255.
    let lum = |c: [u8; 3]| c[0] as u32 * 3 + c[1] as u32 * 6 + c[2] as u32;
    let shade_of = |c: [u8; 3]| {
        // The same hue: each channel the swatch's times one factor, within 4/255.
        let s = c[0].max(c[1]).max(c[2]) as f32 / swatch[0].max(swatch[1]).max(swatch[2]) as f32;
        (0..3).all(|i| (c[i] as f32 - s * swatch[i] as f32).abs() <= 4.0) && s > 0.5
    };
    let mut brightest: Option<[u8; 3]> = None;
    for y in view.top() as u32..view.bottom() as u32 {
        for x in view.left() as u32..view.right() as u32 {
            let p = image.get_pixel(x, y);
            let c = [p[0], p[1], p[2]];
            if shade_of(c) && brightest.is_none_or(|b| lum(c) > lum(b)) {
                brightest = Some(c);
            }
        }
    }
    let brightest = brightest.expect("the model shows in its patch colour");
    assert!(
        channel_gap(brightest, swatch) <= 6,
        "the lit patch is {brightest:?}, its swatch {swatch:?}"
    );
}

#[test]
fn the_view_alone_saves_at_its_own_size_or_the_one_asked() {
    let Some((mut h, swatch)) = one_patch_dumbbell() else {
        return;
    };
    let (window, view) = view_pixels(&mut h);
    let dir = scratch("view-png");

    // At the view's own size the picture is the view as the window shows it.
    let same = dir.join("same.png");
    let size = (h.state_mut())
        .save_view_picture(&same, ViewSize::Scale(1))
        .expect("the view saves");
    assert_eq!(Some(size), h.state().viewport.pixel_size());
    let picture = image::open(&same).expect("a PNG").to_rgba8();
    assert_eq!(picture.dimensions(), (size[0], size[1]));
    let (mut gap, mut count) = (0u64, 0u64);
    for y in (4..size[1] - 4).step_by(3) {
        for x in (4..size[0] - 4).step_by(3) {
            let a = picture.get_pixel(x, y);
            let b = window.get_pixel(view.left() as u32 + x, view.top() as u32 + y);
            gap += (0..3)
                .map(|i| (a[i] as i32 - b[i] as i32).unsigned_abs() as u64)
                .sum::<u64>();
            count += 3;
        }
    }
    let mean = gap as f64 / count as f64;
    assert!(
        mean < 3.0,
        "the saved view differs from the shown one by {mean:.2}/255 a channel"
    );

    // At a size of its own: that many pixels, the theme's background in the corners, the
    // model in its patch colour, and the window's view drawn as before afterwards.
    let wide = dir.join("wide.png");
    let asked = ViewSize::Pixels([480, 200]);
    assert_eq!(
        h.state_mut().save_view_picture(&wide, asked),
        Ok([480, 200])
    );
    let picture = image::open(&wide).expect("a PNG").to_rgba8();
    assert_eq!(picture.dimensions(), (480, 200));
    let background = meshseg::render::Theme::new(false).background_bytes();
    for (x, y) in [(2, 2), (477, 2), (2, 197), (477, 197)] {
        let p = picture.get_pixel(x, y);
        let gap = (0..3)
            .map(|i| (p[i] as i32 - background[i] as i32).abs())
            .max();
        assert!(
            gap <= Some(2),
            "corner ({x}, {y}) is {p:?}, the background {background:?}"
        );
    }
    let near_swatch = picture.pixels().filter(|p| {
        let s = p[0].max(p[1]).max(p[2]) as f32 / swatch[0].max(swatch[1]).max(swatch[2]) as f32;
        s > 0.5 && (0..3).all(|i| (p[i] as f32 - s * swatch[i] as f32).abs() <= 4.0)
    });
    assert!(
        near_swatch.count() > 1000,
        "the model shows in its patch colour"
    );
    h.run();
    let (again, _) = view_pixels(&mut h);
    assert_eq!(again.as_raw(), window.as_raw(), "the view draws as before");

    // Where it cannot be written, nothing is, and the window says why.
    let nowhere = dir.join("missing folder").join("v.png");
    h.state_mut().view_size = ViewSize::Scale(2);
    let Err(e) = h
        .state_mut()
        .save_view_picture(&nowhere, ViewSize::Scale(2))
    else {
        panic!("saved into a folder that does not exist");
    };
    assert!(
        e.contains("missing folder"),
        "the error names the path: {e}"
    );
    assert!(!nowhere.exists());
    assert!(
        (h.state_mut()
            .save_view_picture(&wide, ViewSize::Pixels([0, 10])))
        .is_err(),
        "an empty picture is refused"
    );
    let huge = h
        .state_mut()
        .save_view_picture(&wide, ViewSize::Pixels([1_000_000, 8]));
    assert!(
        huge.as_ref().is_err_and(|e| e.contains("cannot be drawn")),
        "a side longer than the device allows is refused: {huge:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The text field of the window's file browser.
fn browser_field<'a>(h: &'a Harness<'_, MeshsegApp>) -> egui_kittest::Node<'a> {
    h.get_by(|n| n.role() == egui::accesskit::Role::TextInput)
}

#[test]
fn an_export_goes_through_the_built_in_browser_where_no_dialog_answers() {
    use meshseg::gui::{Command, Export};
    let Some(mut h) = opened("dumbbell.obj") else {
        return;
    };
    click(&mut h, "Decompose");
    click(&mut h, "Partition");
    // As where no portal or zenity runs.
    h.state_mut().native_dialogs = false;
    h.state_mut().command(Command::AskExport(Export::Coloured));
    h.run();
    assert!(h.state().browser.is_some(), "the built-in browser opened");
    // It proposes the export's own name in the folder of the file opened.
    assert_eq!(
        browser_field(&h).value().as_deref(),
        Some("dumbbell.colored.ply")
    );

    let dir = scratch("browser");
    let target = dir.join("typed.ply");
    let field = browser_field(&h);
    field.focus();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    browser_field(&h).type_text(&target.display().to_string());
    h.run();
    h.key_press(egui::Key::Enter);
    settle(&mut h);
    assert!(h.state().browser.is_none(), "Enter submitted and closed it");
    assert!(target.is_file(), "{} written", target.display());
    assert!(
        h.state().status.starts_with("Wrote"),
        "{}",
        h.state().status
    );

    // Saving over it asks first; Replace writes.
    h.state_mut().command(Command::AskExport(Export::Coloured));
    h.run();
    browser_field(&h).focus();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    browser_field(&h).type_text(&target.display().to_string());
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
    assert!(h.state().browser.is_some(), "not replaced without asking");
    h.get_by_label("Replace").click();
    settle(&mut h);
    assert!(h.state().browser.is_none());
    assert!(
        h.state().status.starts_with("Wrote"),
        "{}",
        h.state().status
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shortcuts_work_after_tab_and_never_while_typing() {
    use meshseg::gui::Command;
    let Some(mut h) = opened("genus4.obj") else {
        return;
    };
    let faces = |h: &Harness<'_, MeshsegApp>| h.state().scene.options.faces;
    let edges = |h: &Harness<'_, MeshsegApp>| h.state().scene.options.edges;

    // Tab, which egui would use to move the keyboard focus onto the File button, leaves
    // the letters as shortcuts.
    h.key_press(egui::Key::Tab);
    h.run();
    h.key_press(egui::Key::Tab);
    h.run();
    let before = faces(&h);
    h.key_press(egui::Key::F);
    h.run();
    assert_eq!(faces(&h), !before, "F toggles faces after Tab");

    // Letters typed into a text field are text: no toggles, no keyframe, no decomposition.
    h.state_mut().native_dialogs = false;
    h.state_mut()
        .command(Command::Act(meshseg::gui::shortcuts::Action::Open));
    h.run();
    let field = browser_field(&h);
    field.focus();
    h.run();
    let (f0, e0) = (faces(&h), edges(&h));
    for key in [
        egui::Key::F,
        egui::Key::E,
        egui::Key::D,
        egui::Key::Slash,
        egui::Key::Period,
    ] {
        h.key_press(key);
    }
    browser_field(&h).type_text("fed/.");
    h.run();
    assert_eq!((faces(&h), edges(&h)), (f0, e0), "no display toggled");
    assert!(!h.state().busy(), "no decomposition started");
    assert!(
        h.state().animation.keyframes.is_empty(),
        "no keyframe added"
    );
    assert!(!h.state().animation.playing);
    assert!(
        browser_field(&h)
            .value()
            .is_some_and(|v| v.ends_with("fed/.")),
        "the text went into the field: {:?}",
        browser_field(&h).value()
    );
    // Enter submits: a folder that does not exist is refused with a reason, and the
    // browser stays open.
    h.key_press(egui::Key::Enter);
    h.run();
    assert!(h.state().browser.is_some());
    // Escape closes it; the letters are shortcuts again.
    h.key_press(egui::Key::Escape);
    h.run();
    assert!(h.state().browser.is_none(), "Escape cancels the browser");
    h.key_press(egui::Key::E);
    h.run();
    assert_eq!(edges(&h), !e0, "E toggles edges once the browser is gone");
}

#[test]
fn a_big_model_draws_its_level_of_detail_while_the_view_moves() {
    let Some(mut h) = harness(Launch::default()) else {
        return;
    };
    // 7,680 faces, above a threshold lowered for the test.
    h.state_mut().lod_policy = meshseg::render::LodPolicy {
        min_faces: 2_000,
        target_faces: 1_000,
    };
    let soup = halfedge::shapes::torus(96, 40, 1.0, 0.35);
    let (mesh, _) = halfedge::Mesh::from_soup(&soup).unwrap();
    let dir = scratch("lod");
    let path = dir.join("torus.obj");
    halfedge::io::write(&path, &mesh, &Default::default()).unwrap();
    h.state_mut().command(meshseg::gui::Command::Open(path));
    settle(&mut h);
    let lod = |h: &Harness<'_, MeshsegApp>| h.state().scene.models[0].model.lod().cloned();
    let deadline = Instant::now() + Duration::from_secs(60);
    while lod(&h).is_none() {
        assert!(Instant::now() < deadline, "no level of detail");
        std::thread::sleep(Duration::from_millis(10));
        h.step();
    }
    let built = lod(&h).unwrap();
    assert!(built.mesh().num_faces() <= 1_000);
    assert_eq!(built.full_faces(), 7_680);
    assert!(
        !h.state().viewport.drew_level_of_detail(),
        "still: the full mesh"
    );

    // A drag draws the LOD; the frame after it the full mesh again.
    let centre = h.state().viewport.rect.unwrap().center();
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    h.hover_at(centre);
    h.step();
    h.event(button(centre, true));
    h.step();
    let mut drew = false;
    for k in 1..=6 {
        h.hover_at(centre + egui::vec2(12.0 * k as f32, 4.0 * k as f32));
        h.step();
        drew |= h.state().viewport.drew_level_of_detail();
    }
    assert!(drew, "the moving view drew the level of detail");
    h.event(button(centre + egui::vec2(72.0, 24.0), false));
    h.step();
    h.step();
    assert!(!h.state().viewport.drew_level_of_detail(), "still again");

    // New labels keep the LOD (it is coloured afresh); a new mesh replaces it.
    click(&mut h, "Auto");
    let after = lod(&h).expect("kept through a decomposition");
    assert!(std::sync::Arc::ptr_eq(&built, &after));
    let subdivided =
        halfedge::subdivide::loop_subdivide(h.state().scene.models[0].model.mesh()).unwrap();
    h.state_mut().scene.models[0].set_mesh(std::sync::Arc::new(subdivided));
    assert!(lod(&h).is_none(), "the old mesh's LOD goes with it");
    let deadline = Instant::now() + Duration::from_secs(60);
    while lod(&h).is_none() {
        assert!(
            Instant::now() < deadline,
            "no level of detail for the new mesh"
        );
        std::thread::sleep(Duration::from_millis(10));
        h.step();
    }
    assert_eq!(lod(&h).unwrap().full_faces(), 4 * 7_680);
    let _ = std::fs::remove_dir_all(dir);
}

/// Queues `text` as one frame's burst, as a person typing fast gives it to the window: each
/// character's key press, its text and its release, then a press of `last` (Enter); the next
/// step runs them all in one frame.
fn burst(h: &mut Harness<'_, MeshsegApp>, text: &str, last: egui::Key) {
    let key = |key, pressed| egui::Event::Key {
        key,
        physical_key: None,
        pressed,
        repeat: false,
        modifiers: egui::Modifiers::NONE,
    };
    let events = &mut h.input_mut().events;
    for c in text.chars() {
        let named = match c {
            '/' => Some(egui::Key::Slash),
            '.' => Some(egui::Key::Period),
            '-' => Some(egui::Key::Minus),
            c => egui::Key::from_name(&c.to_ascii_uppercase().to_string()),
        };
        if let Some(k) = named {
            events.push(key(k, true));
        }
        events.push(egui::Event::Text(c.to_string()));
        if let Some(k) = named {
            events.push(key(k, false));
        }
    }
    events.push(key(last, true));
    events.push(key(last, false));
}

/// What a leaked shortcut would change: the mesh, the labels, the layers shown, the keyframes.
fn untouched_by_keys(h: &Harness<'_, MeshsegApp>) -> (usize, Vec<Option<u32>>, String, usize) {
    let app = h.state();
    let model = &app.scene.models[0].model;
    (
        model.mesh().num_faces(),
        model.labels().to_vec(),
        format!("{:?}", app.scene.options),
        app.animation.keyframes.len(),
    )
}

#[test]
fn a_burst_typed_into_a_field_then_enter_runs_no_shortcut() {
    use meshseg::gui::{Command, Export};
    let Some(mut h) = opened("dumbbell.obj") else {
        return;
    };
    click(&mut h, "Decompose");
    click(&mut h, "Partition");
    let before = untouched_by_keys(&h);
    assert_eq!(h.state().scene.models.len(), 1);

    // The file browser: a path full of shortcut letters (s subdivides, e and t toggle
    // layers, d decomposes, / adds a keyframe), then Enter, all in the frame that closes it.
    h.state_mut().native_dialogs = false;
    h.state_mut().command(Command::AskExport(Export::Seg));
    h.run();
    let dir = scratch("burst");
    let target = dir.join("seeds-test.seg");
    browser_field(&h).focus();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    burst(&mut h, &target.display().to_string(), egui::Key::Enter);
    h.step();
    assert!(h.state().browser.is_none(), "Enter chose the file");
    settle(&mut h);
    assert!(target.is_file(), "{} written", target.display());
    assert_eq!(
        untouched_by_keys(&h),
        before,
        "no shortcut ran in the browser"
    );
    assert_eq!(h.state().scene.models.len(), 1);

    // A refused name keeps the browser open, and its field the keyboard.
    h.state_mut().command(Command::AskExport(Export::Seg));
    h.run();
    browser_field(&h).focus();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    burst(&mut h, "/nowhere/seeds.seg", egui::Key::Enter);
    h.step();
    h.run();
    assert!(h.state().browser.is_some(), "refused, still open");
    assert!(
        h.ctx.text_edit_focused(),
        "the field keeps the keyboard after the refusal"
    );
    burst(&mut h, "sed", egui::Key::Escape);
    h.step();
    h.run();
    assert!(h.state().browser.is_none(), "Escape closed it");
    assert_eq!(untouched_by_keys(&h), before, "no shortcut ran");

    // A parameter field (the value box of the first parameter slider): letters, then Enter,
    // Escape or Tab in the same frame.
    for last in [egui::Key::Enter, egui::Key::Escape, egui::Key::Tab] {
        let params = format!("{:?}", h.state().params);
        h.get_all_by(|n| n.role() == egui::accesskit::Role::SpinButton)
            .next()
            .expect("a parameter's value box")
            .click();
        h.run();
        assert!(h.ctx.text_edit_focused(), "the value box has the keyboard");
        burst(&mut h, "setd/", last);
        h.step();
        h.run();
        assert_eq!(untouched_by_keys(&h), before, "no shortcut ran ({last:?})");
        assert!(!h.state().busy(), "no decomposition started ({last:?})");
        assert_eq!(
            format!("{:?}", h.state().params),
            params,
            "letters are no number"
        );
    }
    // And the letters are shortcuts again once no field has the keyboard (Tab may have
    // handed it to the next value box: Escape takes it from there).
    h.key_press(egui::Key::Escape);
    h.run();
    assert!(!h.ctx.text_edit_focused());
    h.key_press(egui::Key::E);
    h.run();
    assert_ne!(untouched_by_keys(&h).2, before.2, "E toggles the edges");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_new_mesh_is_seen_from_the_starting_direction() {
    use meshseg::gui::Command;
    let Some(mut h) = opened("dumbbell.obj") else {
        return;
    };
    let start = meshseg::render::OrbitCamera::default();
    h.state_mut().viewport.camera.orbit(1.3, 0.5);
    assert_ne!(h.state().viewport.camera.azimuth, start.azimuth);
    h.state_mut().command(Command::Open(asset("table.obj")));
    settle(&mut h);
    assert_eq!(h.state().scene.models[0].model.name, "table.obj");
    let camera = &h.state().viewport.camera;
    assert_eq!(
        (camera.azimuth, camera.elevation),
        (start.azimuth, start.elevation),
        "not turned as the dumbbell was left"
    );
}

/// Writes an OBJ of a box of side 2 about the origin and, 0.3 above its top, a rod
/// 0.2 × 0.2 × 2.8 standing on the z axis: two closed cuboids, each side a grid of quads
/// (so that each side has faces of its own to look at), sharing their grid's vertices.
fn box_and_rod_obj(dir: &std::path::Path) -> PathBuf {
    use std::collections::HashMap;
    use std::fmt::Write;
    let mut obj = String::new();
    let mut vertices = 0usize;
    for (lo, hi, n) in [
        ([-1.0f32, -1.0, -1.0], [1.0f32, 1.0, 1.0], [6usize, 6, 6]),
        ([-0.1, -0.1, 1.3], [0.1, 0.1, 4.1], [2, 2, 14]),
    ] {
        let mut index: HashMap<[usize; 3], usize> = HashMap::new();
        let mut vertex = |obj: &mut String, g: [usize; 3]| {
            *index.entry(g).or_insert_with(|| {
                let p: Vec<f32> = (0..3)
                    .map(|a| lo[a] + (hi[a] - lo[a]) * g[a] as f32 / n[a] as f32)
                    .collect();
                let _ = writeln!(obj, "v {} {} {}", p[0], p[1], p[2]);
                vertices += 1;
                vertices
            })
        };
        // Each side: the axis it faces along and which end; its grid runs along the other
        // two axes (u, v) with u × v = the axis, reversed for the low end, so that every quad
        // turns counter-clockwise seen from outside.
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for high in [false, true] {
                for i in 0..n[u] {
                    for j in 0..n[v] {
                        let corner = |di: usize, dj: usize| {
                            let mut g = [0; 3];
                            g[axis] = if high { n[axis] } else { 0 };
                            g[u] = i + di;
                            g[v] = j + dj;
                            g
                        };
                        let mut quad = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                        if !high {
                            quad.reverse();
                        }
                        let ids: Vec<String> = quad
                            .iter()
                            .map(|&g| vertex(&mut obj, g).to_string())
                            .collect();
                        let _ = writeln!(obj, "f {}", ids.join(" "));
                    }
                }
            }
        }
    }
    let path = dir.join("box_and_rod.obj");
    std::fs::write(&path, obj).expect("writes the OBJ");
    path
}

/// The colour of the pixel of the view where the centroid of face `f` of model 0 shows.
fn pixel_of(h: &mut Harness<'_, MeshsegApp>, f: halfedge::FaceId) -> [u8; 3] {
    let (image, _) = view_pixels(h);
    let app = h.state();
    let model = &app.scene.models[0].model;
    let p = (app.viewport.project(model, model.mesh().face_centroid(f)))
        .expect("in front of the camera");
    let ppp = h.ctx.pixels_per_point();
    let px = image.get_pixel((p.x * ppp) as u32, (p.y * ppp) as u32);
    [px[0], px[1], px[2]]
}

/// The first face of model 0 whose centroid satisfies `wanted` and is what the view shows
/// there (not hidden behind another face).
fn shown_face(
    h: &Harness<'_, MeshsegApp>,
    wanted: impl Fn(glam::Vec3) -> bool,
) -> halfedge::FaceId {
    let app = h.state();
    let model = &app.scene.models[0].model;
    let mesh = model.mesh();
    (0..mesh.num_faces())
        .map(halfedge::FaceId::new)
        .filter(|&f| wanted(mesh.face_centroid(f)))
        .find(|&f| {
            (app.viewport.project(model, mesh.face_centroid(f)))
                .is_some_and(|p| app.viewport.pick(&app.scene, p) == Some((0, f)))
        })
        .expect("a face of the kind wanted is in view")
}

/// Steps until no thickness measurement runs and model 0 shows colours of its own.
fn measured(h: &mut Harness<'_, MeshsegApp>) {
    let deadline = Instant::now() + Duration::from_secs(120);
    h.step();
    while h.state().thickness.measuring()
        || h.state().scene.models[0].model.face_colours().is_none()
    {
        assert!(Instant::now() < deadline, "the thickness was not measured");
        std::thread::sleep(Duration::from_millis(5));
        h.step();
    }
    h.step();
    h.step();
}

/// Whether `c` is `colour` shaded, each channel the same factor of it within 8/255 (the
/// faces are lit as colour × (0.3 + 0.7 |n·l|)).
fn shade_of(c: [u8; 3], colour: [u8; 3]) -> bool {
    let s =
        (0..3).map(|i| c[i] as f32).sum::<f32>() / (0..3).map(|i| colour[i] as f32).sum::<f32>();
    (0.25..=1.05).contains(&s) && (0..3).all(|i| (c[i] as f32 - s * colour[i] as f32).abs() <= 8.0)
}

#[test]
fn thickness_colours_a_thin_rod_apart_from_its_box_and_the_inspector_reads_it() {
    use meshseg::render::ramp_colour;
    let dir = scratch("thickness");
    let Some(mut h) = harness(Launch {
        mesh: Some(box_and_rod_obj(&dir)),
        ..Launch::default()
    }) else {
        return;
    };
    settle(&mut h);
    h.run();
    let rod = shown_face(&h, |c| c.z > 2.0 && c.x.abs() < 0.11 && c.y.abs() < 0.11);
    // A face amid a side of the box: near its edges, rays meet the next side soon.
    let body = shown_face(&h, |c| {
        c.z < 1.2 && [c.x, c.y, c.z].iter().filter(|v| v.abs() < 0.4).count() == 2
    });
    // Undecomposed, both are the fuzzy grey.
    let (rod_before, body_before) = (pixel_of(&mut h, rod), pixel_of(&mut h, body));
    let grey = meshseg::render::FUZZY_GREY;
    assert!(
        shade_of(rod_before, grey) && shade_of(body_before, grey),
        "{rod_before:?} {body_before:?}"
    );

    // The Inspector holds the rod's face; Shift+T turns Thickness on, and the next frame
    // shows it being measured (the result is taken at a frame's end, after the panels).
    let at = {
        let app = h.state();
        let model = &app.scene.models[0].model;
        app.viewport
            .project(model, model.mesh().face_centroid(rod))
            .expect("in view")
    };
    h.hover_at(at);
    h.run();
    assert_eq!(h.state().viewport.hovered, Some((0, rod)));
    h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::T);
    h.step();
    assert!(h.state().scene.options.thickness);
    assert!(h.state().thickness.measuring(), "measured off the frame");
    h.step();
    h.get_by_label("thickness: computing…");
    measured(&mut h);

    let (values, colours) = {
        let record = &h.state().scene.models[0];
        let values = record
            .current_thickness()
            .expect("measured")
            .values()
            .to_vec();
        (
            values,
            record.model.face_colours().expect("coloured").clone(),
        )
    };
    // By the definition of the shape diameter, about the rod's width against the box's.
    assert!(values[rod.idx()] < 0.5, "rod {}", values[rod.idx()]);
    assert!(values[body.idx()] > 1.2, "box {}", values[body.idx()]);
    // The Inspector reads the face's value.
    let text = (h.get_by_label_contains("thickness: ").value()).unwrap_or_default();
    let shown: f32 = (text.trim_start_matches("thickness: ").parse())
        .unwrap_or_else(|e| panic!("{text:?}: {e}"));
    let v = values[rod.idx()];
    assert!(
        (shown - v).abs() <= 1e-3 * v,
        "the Inspector says {shown}, the face is {v}"
    );
    // The pointer, drawn in the picture, goes where it covers no face.
    let corner = h.state().viewport.rect.expect("drawn").right_top() + egui::vec2(-5.0, 5.0);
    h.hover_at(corner);
    h.run();
    let (rod_px, body_px) = (pixel_of(&mut h, rod), pixel_of(&mut h, body));
    // Each shows its own face's colour, lit: the thin rod from the ramp's blue end, the box
    // from its yellow end.
    assert!(
        shade_of(rod_px, colours[rod.idx()]),
        "rod {rod_px:?} for {:?}",
        colours[rod.idx()]
    );
    assert!(
        shade_of(body_px, colours[body.idx()]),
        "box {body_px:?} for {:?}",
        colours[body.idx()]
    );
    assert!(
        rod_px[2] as u32 > 2 * rod_px[0] as u32,
        "the rod is blue: {rod_px:?}"
    );
    assert!(
        body_px[0] as u32 > 2 * body_px[2] as u32,
        "the box is yellow: {body_px:?}"
    );

    // The legend in the view's bottom left corner: the ramp from one end to the other.
    let (image, view) = view_pixels(&mut h);
    let ppp = h.ctx.pixels_per_point();
    let corner = |c: [u8; 3]| {
        (view.left() as u32..(view.left() + 260.0 * ppp) as u32).any(|x| {
            ((view.bottom() - 100.0 * ppp) as u32..view.bottom() as u32).any(|y| {
                let p = image.get_pixel(x, y);
                (0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() <= 6)
            })
        })
    };
    assert!(
        corner(ramp_colour(0.0)) && corner(ramp_colour(1.0)),
        "the legend's ramp shows"
    );

    // New labels keep the measurement and the colours.
    let n = values.len();
    h.state_mut().scene.models[0]
        .model
        .set_labels(vec![Some(0); n])
        .expect("one a face");
    h.step();
    assert!(!h.state().thickness.measuring());
    let kept = h.state().scene.models[0].model.face_colours().cloned();
    assert!(
        kept.is_some_and(|k| std::sync::Arc::ptr_eq(&k, &colours)),
        "labels changed nothing"
    );

    // A subdivision is new geometry: measured again, one value a new face; undone, the old
    // mesh comes back with its measurement, nothing measured anew.
    h.key_press(egui::Key::S);
    settle(&mut h);
    measured(&mut h);
    let record = &h.state().scene.models[0];
    assert_eq!(record.model.mesh().num_faces(), 4 * n);
    assert_eq!(record.model.face_colours().map(|c| c.len()), Some(4 * n));
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.step();
    assert!(
        !h.state().thickness.measuring(),
        "the undone mesh's measurement was kept"
    );
    let record = &h.state().scene.models[0];
    assert_eq!(record.model.mesh().num_faces(), n);
    assert_eq!(record.model.face_colours().map(|c| c.len()), Some(n));

    // Off, the patches show again.
    h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::T);
    h.step();
    h.step();
    assert!(h.state().scene.models[0].model.face_colours().is_none());
    let _ = std::fs::remove_dir_all(&dir);
}
