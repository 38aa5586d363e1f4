//! The window's File ▸ Export and the `segment` tool write the same bytes for the same mesh:
//! the `.seg` (one label per input polygon), the coloured PLY over the input's polygons and
//! the parts, under the same names. The mesh is made of quads and has one face the builder
//! drops, so that a `.seg` of one label per built triangle would differ from the benchmark's
//! one label per input face.
//!
//! The window runs headless: no GPU, its commands driven through egui_kittest.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use meshseg::export;
use meshseg::gui::{self, Export, Launch, MeshsegApp, Persisted};
use meshseg_tests::{Scratch, segment_binary};

/// Quads around a torus, `n` around the axis by `m` around the tube, then a face that
/// repeats a corner (which the builder drops), as OBJ text.
fn quad_torus_obj(n: usize, m: usize) -> String {
    let mut text = String::from("# a torus of quads, and a degenerate face\n");
    for i in 0..n {
        let u = i as f32 / n as f32 * std::f32::consts::TAU;
        for j in 0..m {
            let v = j as f32 / m as f32 * std::f32::consts::TAU;
            let r = 1.0 + 0.35 * v.cos();
            let _ = writeln!(text, "v {} {} {}", r * u.cos(), 0.35 * v.sin(), r * u.sin());
        }
    }
    // OBJ indices count from 1.
    let vertex = |i: usize, j: usize| (i % n) * m + (j % m) + 1;
    for i in 0..n {
        for j in 0..m {
            let _ = writeln!(
                text,
                "f {} {} {} {}",
                vertex(i, j),
                vertex(i, j + 1),
                vertex(i + 1, j + 1),
                vertex(i + 1, j)
            );
        }
    }
    text.push_str("f 1 1 2\n");
    text
}

/// Steps the window until its job is done, and fails on an error it shows.
fn settle(h: &mut Harness<'_, MeshsegApp>) {
    let deadline = Instant::now() + Duration::from_secs(300);
    h.step();
    while h.state().busy() {
        assert!(Instant::now() < deadline, "the job did not finish");
        std::thread::sleep(Duration::from_millis(5));
        h.step();
    }
    h.step();
    assert_eq!(h.state().error, None, "no error expected");
}

/// The window, headless (no GPU), with `mesh` loaded.
fn window_with(mesh: &Path) -> Harness<'static, MeshsegApp> {
    let ctx = egui::Context::default();
    let app = MeshsegApp::new(
        &ctx,
        None,
        Persisted::default(),
        Launch {
            mesh: Some(mesh.to_path_buf()),
            ..Launch::default()
        },
    );
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .build_ui_state(|ui, app: &mut MeshsegApp| app.ui(ui), app);
    settle(&mut h);
    h
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The file names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn the_window_exports_what_segment_writes() {
    let (n, m) = (24, 12);
    let scratch = Scratch::new("parity");
    let mesh = scratch.path().join("quads.obj");
    std::fs::write(&mesh, quad_torus_obj(n, m)).unwrap();

    let cli = scratch.path().join("cli");
    let out = Command::new(segment_binary!())
        .arg(&mesh)
        .arg("--out")
        .arg(&cli)
        .args(["--quiet", "--segments", "3"])
        .output()
        .expect("segment runs");
    assert!(
        out.status.success(),
        "segment failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );

    let mut h = window_with(&mesh);
    h.state_mut().params.target_segments = Some(3);
    h.state_mut().command(gui::Command::Auto);
    settle(&mut h);
    let window = scratch.path().join("window");
    let window_parts = window.join("parts");
    std::fs::create_dir_all(&window_parts).unwrap();
    let seg = export::seg_file_name("quads");
    let ply = export::coloured_file_name("quads");
    for (kind, path) in [
        (Export::Seg, window.join(&seg)),
        (Export::Coloured, window.join(&ply)),
        (Export::Parts, window_parts.clone()),
    ] {
        h.state_mut().command(gui::Command::Export(kind, path));
        settle(&mut h);
        assert!(
            h.state().status.starts_with("Wrote"),
            "{}",
            h.state().status
        );
    }

    // One label per input face: the quads and the dropped face, not the 2·n·m triangles.
    let labels = decompose::seg::read_seg(&cli.join(&seg)).unwrap();
    assert_eq!(labels.len(), n * m + 1);
    assert_eq!(labels.iter().max(), Some(&2), "three segments");
    assert_eq!(read(&window.join(&seg)), read(&cli.join(&seg)), "the .seg");
    assert_eq!(read(&window.join(&ply)), read(&cli.join(&ply)), "the PLY");
    let parts = listing(&cli.join("parts"));
    assert_eq!(
        parts,
        (0..3)
            .map(|k| export::part_file_name("quads", k))
            .collect::<Vec<_>>()
    );
    assert_eq!(listing(&window_parts), parts);
    for part in &parts {
        assert_eq!(
            read(&window_parts.join(part)),
            read(&cli.join("parts").join(part)),
            "{part}"
        );
    }
}

#[test]
fn the_detail_slider_cuts_what_segment_writes_at_that_detail() {
    let scratch = Scratch::new("detail");
    let mesh = meshseg_tests::asset("table.obj");
    let mut h = window_with(&mesh);
    h.state_mut().command(gui::Command::Auto);
    settle(&mut h);
    let after_auto = h.state().scene.models[0].model.labels().to_vec();
    let seg = export::seg_file_name("table");
    let mut written = Vec::new();
    let mut after_finer = Vec::new();
    // Auto made the tree at the slider's detail (normal). The first move is finer: the
    // tree is made once more at the finest detail, a job. Every later move is a cut.
    for (n, detail) in ["0.9", "0.5", "0.3", "0.1"].into_iter().enumerate() {
        let cli = scratch.path().join(format!("cli-{detail}"));
        let out = Command::new(segment_binary!())
            .arg(&mesh)
            .args(["--out"])
            .arg(&cli)
            .args(["--quiet", "--detail", detail])
            .output()
            .expect("segment runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        h.state_mut().params.detail = detail.parse().unwrap();
        h.state_mut().command(gui::Command::Recut);
        h.step();
        if n == 0 {
            settle(&mut h);
            after_finer = h.state().scene.models[0].model.labels().to_vec();
        } else {
            // Cut again in the frame, with no job.
            assert!(!h.state().busy(), "detail {detail}: no job runs");
            assert!(
                h.state().status.starts_with(&format!("Detail {detail}")),
                "{}",
                h.state().status
            );
        }
        let window = scratch.path().join(format!("window-{detail}"));
        std::fs::create_dir_all(&window).unwrap();
        h.state_mut()
            .command(gui::Command::Export(Export::Seg, window.join(&seg)));
        settle(&mut h);
        let bytes = read(&window.join(&seg));
        assert_eq!(bytes, read(&cli.join(&seg)), "detail {detail}: the .seg");
        written.push(bytes);
    }
    written.sort();
    written.dedup();
    assert!(
        written.len() >= 2,
        "the details tried cut the table differently"
    );
    // The slider's cuts are one change: one undo goes back to what the finer tree showed
    // first (or, when the last detail shows the same, so that the cuts add up to no
    // change, the undo takes back that tree, back to what Auto showed).
    let moved = h.state().scene.models[0].model.labels() != &after_finer[..];
    h.state_mut()
        .command(gui::Command::Act(gui::shortcuts::Action::Undo));
    h.step();
    let labels = h.state().scene.models[0].model.labels();
    if moved {
        assert_eq!(labels, &after_finer[..]);
    } else {
        assert_eq!(labels, &after_auto[..]);
    }
}
