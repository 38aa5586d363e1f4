//! End-to-end tests of the `segment` binary: they run the executable of this build (see
//! [`meshseg_tests::segment_binary!`]) on the assets, on meshes made here and on a Princeton
//! benchmark model, and check the files it writes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use decompose::Params;
use halfedge::Mesh;
use halfedge::io::Attributes;
use meshseg_tests::{Scratch, psb, segment_binary, workspace};
use serde_json::Value;

fn segment(args: &[&str]) -> Output {
    Command::new(segment_binary!())
        .args(args)
        .output()
        .expect("the segment binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        out.status.code(),
        text(&out.stdout),
        text(&out.stderr)
    );
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A small mesh written to `dir/name`: two spheres far apart (two components) or a torus.
fn small_mesh(dir: &Path, name: &str) -> PathBuf {
    let soup = if name.contains("torus") {
        halfedge::shapes::torus(24, 12, 1.0, 0.3)
    } else {
        halfedge::shapes::icosphere(2)
    };
    let (mesh, _) = Mesh::from_soup(&soup).unwrap();
    let path = dir.join(name);
    halfedge::io::write(&path, &mesh, &Attributes::default()).unwrap();
    path
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn seg_lines(path: &Path) -> Vec<u32> {
    decompose::seg::read_seg(path).unwrap()
}

/// Faces of the PSB model from its OFF header (`V F E` on the second line).
fn off_face_count(path: &Path) -> usize {
    let t = std::fs::read_to_string(path).unwrap();
    let counts = t.lines().nth(1).unwrap();
    counts.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[test]
fn psb_model_outputs_agree_and_rerun_is_byte_identical() {
    let Some(psb) = psb() else { return };
    let dir = Scratch::new("psb");
    let mesh = psb.join("off/341.off");
    let out = segment(&[s(&mesh), "--out", s(dir.path()), "--quiet"]);
    ok(&out);
    let faces = off_face_count(&mesh);
    assert_eq!(faces, 3322);

    let seg = dir.path().join("341.seg");
    let labels = seg_lines(&seg);
    assert_eq!(labels.len(), faces, "one label per input face");
    let m = *labels.iter().max().unwrap() as usize + 1;
    assert!(m >= 2, "the bearing splits");

    // Parts: one file per label, their faces add up to the mesh's.
    let mut part_faces = 0;
    for k in 0..m {
        let part = dir.path().join(format!("parts/341.part{k}.obj"));
        let soup = halfedge::io::read(&part).unwrap();
        assert_eq!(
            soup.num_polygons(),
            labels.iter().filter(|&&l| l as usize == k).count()
        );
        part_faces += soup.num_polygons();
    }
    assert_eq!(part_faces, faces);
    assert!(!dir.path().join(format!("parts/341.part{m}.obj")).exists());

    // The coloured PLY keeps the input's faces, one colour per label.
    let ply = halfedge::io::read(&dir.path().join("341.colored.ply")).unwrap();
    assert_eq!(ply.num_polygons(), faces);

    let doc = read_json(&dir.path().join("341.json"));
    for key in [
        "input",
        "input_faces",
        "input_vertices",
        "repairs",
        "params",
        "distance_path",
        "k",
        "levels",
        "tree",
        "patches",
        "timings",
        "peak_distance_bytes",
    ] {
        assert!(!doc[key].is_null(), "{key} missing from the JSON");
    }
    assert_eq!(doc["input_faces"], faces);
    assert_eq!(
        doc["params"],
        serde_json::to_value(Params::default()).unwrap()
    );
    assert_eq!(doc["k"]["mode"], "automatic");
    assert!(!doc["k"]["g_curve"].as_array().unwrap().is_empty());
    assert_eq!(doc["tree"][0]["faces"], faces);
    let patches = doc["patches"].as_array().unwrap();
    assert_eq!(patches.len(), m);
    let sum: u64 = patches.iter().map(|p| p["faces"].as_u64().unwrap()).sum();
    assert_eq!(sum as usize, faces);
    assert!(patches.iter().all(|p| p["area"].as_f64().unwrap() > 0.0));
    assert!(
        patches
            .iter()
            .all(|p| p["cut_length"].as_f64().unwrap() > 0.0)
    );
    // Each patch's mean shape diameter, in the mesh's units.
    assert!(
        patches
            .iter()
            .all(|p| p["thickness"].as_f64().unwrap() > 0.0)
    );

    // The line on stdout names the file and the segments.
    let line = text(&out.stdout);
    assert!(
        line.contains("341.off") && line.contains(&format!("{m} segments")),
        "{line}"
    );

    let first = std::fs::read(&seg).unwrap();
    ok(&segment(&[s(&mesh), "--out", s(dir.path()), "--quiet"]));
    assert_eq!(
        std::fs::read(&seg).unwrap(),
        first,
        "rerun changed the .seg"
    );
    // Nothing temporary is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn eval_of_a_human_segmentation_against_itself_is_zero() {
    let Some(psb) = psb() else { return };
    let mesh = psb.join("off/341.off");
    let human = psb.join("seg/341/341_0.seg");
    let other = psb.join("seg/341/341_1.seg");
    let out = segment(&["eval", s(&mesh), s(&human), s(&human), "--json"]);
    ok(&out);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    for (key, value) in doc["mean"].as_object().unwrap() {
        assert_eq!(value.as_f64().unwrap(), 0.0, "{key}");
    }
    // Against a different human the errors are positive, and the table prints.
    let out = segment(&["eval", s(&mesh), s(&human), s(&human), s(&other)]);
    ok(&out);
    let table = text(&out.stdout);
    assert!(
        table.contains("RandErr") && table.contains("mean of 2"),
        "{table}"
    );
}

#[test]
fn eval_dir_scores_the_models_that_have_candidates() {
    let Some(psb) = psb() else { return };
    let dir = Scratch::new("evaldir");
    std::fs::copy(psb.join("seg/341/341_3.seg"), dir.path().join("341.seg")).unwrap();
    let out = segment(&[
        "eval",
        "--dir",
        s(&psb),
        "--seg-dir",
        s(dir.path()),
        "--json",
    ]);
    ok(&out);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["n_models"], 1);
    assert_eq!(doc["models"][0]["id"], "341");
    assert_eq!(doc["models"][0]["references"], 14);
    let rand = doc["mean"]["rand_index_error"].as_f64().unwrap();
    // One human against all 14 (itself among them): some but not total disagreement.
    assert!(rand > 0.0 && rand < 0.5, "{rand}");
    assert!(text(&out.stderr).contains("skipped"));
}

#[test]
fn assets_with_ground_truth_segment_and_evaluate() {
    let assets = workspace().join("assets");
    let mesh = assets.join("dumbbell.obj");
    if !mesh.exists() {
        eprintln!("SKIPPED: {} not there yet", mesh.display());
        return;
    }
    let dir = Scratch::new("assets");
    ok(&segment(&[
        s(&mesh),
        "--out",
        s(dir.path()),
        "--quiet",
        "--segments",
        "3",
    ]));
    let labels = seg_lines(&dir.path().join("dumbbell.seg"));
    let truth = seg_lines(&assets.join("dumbbell.seg"));
    assert_eq!(labels.len(), truth.len());
    let doc = read_json(&dir.path().join("dumbbell.json"));
    assert_eq!(doc["segments"], 3);
    let out = segment(&[
        "eval",
        s(&mesh),
        s(&dir.path().join("dumbbell.seg")),
        s(&assets.join("dumbbell.seg")),
        "--json",
    ]);
    ok(&out);
    let scores: Value = serde_json::from_slice(&out.stdout).unwrap();
    // Two spheres and a bar: the decomposition should find them.
    let rand = scores["mean"]["rand_index_error"].as_f64().unwrap();
    assert!(rand < 0.2, "Rand index error {rand} on the dumbbell");
}

#[test]
fn bad_file_fails_on_one_line_and_the_others_go_on() {
    let dir = Scratch::new("bad");
    let good = small_mesh(dir.path(), "good.obj");
    let bad = dir.path().join("bad.off");
    std::fs::write(&bad, "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n").unwrap();
    let missing = dir.path().join("missing.obj");
    let out = segment(&[
        s(&bad),
        s(&good),
        s(&missing),
        "--quiet",
        "--min-faces",
        "400",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines.iter().any(|l| l.contains("bad.off:4")),
        "line number missing: {err}"
    );
    let missing_line = lines
        .iter()
        .find(|l| l.contains("missing.obj"))
        .unwrap_or_else(|| panic!("{err}"));
    // The OS's reason once, not again as the error's cause.
    assert_eq!(
        missing_line.matches("os error").count(),
        1,
        "{missing_line}"
    );
    assert!(err.contains("2 of 3 inputs failed"), "{err}");
    // The good file was still decomposed, into its default folder beside it.
    assert!(dir.path().join("good.meshseg/good.seg").exists());
    assert!(!dir.path().join("bad.meshseg/bad.seg").exists());
}

#[test]
fn out_never_overwrites_an_input() {
    let dir = Scratch::new("guard");
    let mesh = small_mesh(dir.path(), "m.obj");
    let before = std::fs::read(&mesh).unwrap();
    // --out naming the input file itself.
    let out = segment(&[s(&mesh), "--out", s(&mesh), "--quiet"]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("refusing"),
        "{}",
        text(&out.stderr)
    );
    // An input where another input's output would go: m.obj writes m.colored.ply.
    let ply = dir.path().join("m.colored.ply");
    let (m, _) = Mesh::from_soup(&halfedge::io::read(&mesh).unwrap()).unwrap();
    halfedge::io::write(&ply, &m, &Attributes::default()).unwrap();
    let ply_before = std::fs::read(&ply).unwrap();
    let out = segment(&[
        s(&mesh),
        s(&ply),
        "--out",
        s(dir.path()),
        "--quiet",
        "--min-faces",
        "400",
    ]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(err.contains("refusing to write over an input"), "{err}");
    assert_eq!(std::fs::read(&mesh).unwrap(), before);
    assert_eq!(std::fs::read(&ply).unwrap(), ply_before);
}

#[test]
fn forced_floyd_warshall_over_budget_names_the_memory() {
    let Some(psb) = psb() else { return };
    let dir = Scratch::new("fw");
    let mesh = psb.join("off/341.off");
    let out = segment(&[
        s(&mesh),
        "--out",
        s(dir.path()),
        "--apsp",
        "fw",
        "--memory-budget",
        "1M",
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    let line = err.lines().find(|l| l.starts_with("error:")).unwrap();
    assert!(line.contains("341.off"), "{err}");
    // At least 3322² × 4 bytes (the matrix may be padded to whole tiles).
    let needed: u64 = line
        .split("needs ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no byte count in {line}"));
    assert!(needed >= 3322 * 3322 * 4, "{line}");
    assert!(!dir.path().join("341.seg").exists());
}

#[test]
fn bad_parameters_are_named() {
    let out = segment(&["whatever.off", "--epsilon", "0.7"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert_eq!(
        err.trim_end(),
        "error: --epsilon 0.7 is invalid: must be a number in [0, 0.5)"
    );
    // By the option the user typed, never the library's field name.
    for (args, expected) in [
        (["--k", "1"], "--k 1 is invalid: must be in [2, 64]"),
        (["--k", "65"], "--k 65 is invalid: must be in [2, 64]"),
        (
            ["--levels", "0"],
            "--levels 0 is invalid: must be at least 1",
        ),
        (
            ["--segments", "0"],
            "--segments 0 is invalid: must be at least 1",
        ),
        (
            ["--join-gap", "0.5"],
            "--join-gap 0.5 is invalid: must be a number in [0, 0.1]",
        ),
    ] {
        let out = segment(&["whatever.off", args[0], args[1]]);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(
            !err.contains("max_depth") && !err.contains("target_segments"),
            "{err}"
        );
    }
    // The value as typed, even where the f32 it becomes prints otherwise.
    let out = segment(&["whatever.off", "--epsilon", "0.49999999999"]);
    let err = text(&out.stderr);
    assert!(
        err.contains("--epsilon 0.49999999999 is invalid: must be a number in [0, 0.5)"),
        "{err}"
    );
    // A malformed option value is clap's usage error.
    assert_eq!(
        segment(&["whatever.off", "--shard", "3/2"]).status.code(),
        Some(2)
    );
}

#[test]
fn view_accepts_the_open_interval_it_names() {
    // Accepted: the run goes on to the (missing) file and fails there, not on the option.
    let out = segment(&["missing.off", "--view", "0,-89.99999", "--quiet"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("missing.off"));
    let out = segment(&["missing.off", "--view", "0,90"]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("elevation 90° is not in (-90°, 90°)"), "{err}");
}

#[test]
fn memory_budget_that_rounds_to_zero_or_overflows_is_refused() {
    for (value, expected) in [
        ("0.5", "less than one byte"),
        ("1e-300", "less than one byte"),
        ("99999999T", "more than 2^64 − 1 bytes"),
        ("100000000000000000000", "more than 2^64 − 1 bytes"),
    ] {
        let out = segment(&["missing.off", "--memory-budget", value]);
        assert_eq!(out.status.code(), Some(2), "{value}");
        let err = text(&out.stderr);
        assert!(
            err.contains("--memory-budget") && err.contains(value) && err.contains(expected),
            "{value}: {err}"
        );
    }
    // The largest budget there is still parses.
    let out = segment(&["missing.off", "--memory-budget", "18446744073709551615"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
}

#[test]
fn segments_beyond_what_the_tree_gives_are_reported() {
    let dir = Scratch::new("shortfall");
    let mesh = small_mesh(dir.path(), "ball.obj");
    let out_dir = dir.path().join("out");
    let out = segment(&[
        s(&mesh),
        "--out",
        s(&out_dir),
        "--quiet",
        "--segments",
        "1000",
    ]);
    ok(&out);
    let doc = read_json(&out_dir.join("ball.json"));
    let segments = doc["segments"].as_u64().unwrap();
    // 320 faces, no patch of 60 or more left unsplit: between 6 and 319 segments.
    assert!((6..320).contains(&segments), "{segments}");
    let tree = doc["tree"].as_array().unwrap();
    let leaves: Vec<&Value> = tree
        .iter()
        .filter(|n| n["children"].as_array().unwrap().is_empty())
        .collect();
    assert!(leaves.iter().all(|n| n["faces"].as_u64().unwrap() < 60));
    let err = text(&out.stderr);
    let expected = format!(
        "warning: {}: asked for 1000 segments, stopped at {segments}: no patch can be split \
         further, each has fewer than --min-faces 60 faces",
        mesh.display()
    );
    assert_eq!(err.trim_end(), expected);
    let reason = doc["k"]["reason"].as_str().unwrap();
    assert!(
        reason.ends_with(&format!(
            "until 1000 segments; stopped at {segments}: no patch can be split further, \
             each has fewer than --min-faces 60 faces"
        )),
        "{reason}"
    );
    // A target that is reached says nothing.
    let out = segment(&[s(&mesh), "--out", s(&out_dir), "--quiet", "--segments", "2"]);
    ok(&out);
    assert_eq!(text(&out.stderr), "");
    let doc = read_json(&out_dir.join("ball.json"));
    assert!(
        !doc["k"]["reason"].as_str().unwrap().contains("stopped"),
        "{}",
        doc["k"]["reason"]
    );
}

#[test]
fn an_unsplit_mesh_says_why_in_words() {
    let dir = Scratch::new("unsplit");
    let mesh = small_mesh(dir.path(), "ball.obj");
    let out = segment(&[
        s(&mesh),
        "--out",
        s(dir.path()),
        "--quiet",
        "--min-faces",
        "400",
    ]);
    ok(&out);
    let json = std::fs::read_to_string(dir.path().join("ball.json")).unwrap();
    let doc: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(doc["k"]["mode"], "none");
    assert_eq!(
        doc["k"]["reason"],
        "the mesh was not split: it has fewer than --min-faces 400 faces"
    );
    assert!(!json.contains("Some("), "debug text in the JSON");
}

#[test]
fn a_file_where_the_parts_folder_goes_is_named() {
    let dir = Scratch::new("parts");
    let mesh = small_mesh(dir.path(), "ball.obj");
    let out_dir = dir.path().join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let parts = out_dir.join("parts");
    std::fs::write(&parts, "not a folder").unwrap();
    let out = segment(&[
        s(&mesh),
        "--out",
        s(&out_dir),
        "--quiet",
        "--min-faces",
        "400",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    let line = err.lines().find(|l| l.starts_with("error:")).unwrap();
    assert!(
        line.contains(&format!("{}: is a file, not a folder", parts.display())),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&parts).unwrap(), "not a folder");
}

#[test]
fn eval_reads_a_bom_and_calls_a_long_label_too_large() {
    let dir = Scratch::new("evalseg");
    let mesh = small_mesh(dir.path(), "ball.obj");
    let faces = halfedge::io::read(&mesh).unwrap().num_polygons();
    let zeros = "0\n".repeat(faces);
    let reference = dir.path().join("reference.seg");
    std::fs::write(&reference, &zeros).unwrap();
    let bom = dir.path().join("bom.seg");
    std::fs::write(&bom, format!("\u{feff}{zeros}")).unwrap();
    let out = segment(&["eval", s(&mesh), s(&bom), s(&reference), "--json"]);
    ok(&out);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["mean"]["rand_index_error"], 0.0);

    for (label, expected) in [
        ("5000000000", "line 2: label 5000000000 is too large"),
        (
            "99999999999999999999",
            "line 2: label 99999999999999999999 is too large",
        ),
        (
            "-99999999999999999999",
            "line 2: label -99999999999999999999 is negative",
        ),
        ("x1", "line 2: `x1` is not an integer"),
    ] {
        let bad = dir.path().join("bad.seg");
        std::fs::write(&bad, format!("0\n{label}\n{}", "0\n".repeat(faces - 2))).unwrap();
        let out = segment(&["eval", s(&mesh), s(&bad), s(&reference)]);
        assert_eq!(out.status.code(), Some(1), "{label}");
        let err = text(&out.stderr);
        assert!(
            err.contains(&format!("{}: {expected}", bad.display())),
            "{label}: {err}"
        );
    }
}

#[test]
fn help_shows_the_library_defaults() {
    let out = segment(&["--help"]);
    ok(&out);
    let help = text(&out.stdout);
    let d = Params::default();
    for (flag, value) in [
        ("--epsilon", d.epsilon.to_string()),
        ("--delta", d.delta.to_string()),
        ("--eta-convex", d.eta_convex.to_string()),
        ("--levels", d.max_depth.to_string()),
        ("--min-faces", d.min_faces.to_string()),
        ("--samples", d.samples.to_string()),
        ("--exact-max-faces", d.exact_max_faces.to_string()),
    ] {
        let line = help
            .lines()
            .position(|l| l.contains(flag))
            .unwrap_or_else(|| panic!("{flag}"));
        // The default is printed at the end of the option's (possibly wrapped) text.
        let tail: String = help.lines().skip(line).take(4).collect();
        assert!(
            tail.contains(&format!("[default: {value}]")),
            "{flag}: {tail}"
        );
    }
    for flag in [
        "--boundary",
        "--apsp",
        "--geodesic",
        "--detail",
        "--join-gap",
        "--min-island",
        "--max-iterations",
        "--memory-budget",
        "--segments",
        "--auto",
    ] {
        assert!(help.contains(flag), "{flag}");
    }
}

#[test]
fn info_reports_topology_and_repairs() {
    let dir = Scratch::new("info");
    let torus = small_mesh(dir.path(), "torus.obj");
    let out = segment(&["info", s(&torus), "--json"]);
    ok(&out);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["genus"], 1);
    assert_eq!(doc["components"], 1);
    assert_eq!(doc["boundary_loops"], 0);
    assert_eq!(doc["triangles"], 24 * 12 * 2);
    assert_eq!(doc["repairs"]["clean"], true);
    let genus4 = workspace().join("assets/genus4.obj");
    if genus4.exists() {
        let out = segment(&["info", s(&genus4)]);
        ok(&out);
        assert!(
            text(&out.stdout).contains("genus            4"),
            "{}",
            text(&out.stdout)
        );
    }
}

#[test]
fn jobs_and_shards_split_the_sorted_inputs() {
    let dir = Scratch::new("shard");
    let a = small_mesh(dir.path(), "a.obj");
    let b = small_mesh(dir.path(), "b_torus.obj");
    let c = small_mesh(dir.path(), "c.obj");
    let out_dir = dir.path().join("out");
    let run = |extra: &[&str]| {
        let mut args = vec![
            s(&c),
            s(&a),
            s(&b),
            "--out",
            s(&out_dir),
            "--json",
            "--quiet",
        ];
        args.extend_from_slice(extra);
        let out = segment(&args);
        ok(&out);
        let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
        doc.as_array()
            .unwrap()
            .iter()
            .map(|r| {
                Path::new(r["input"].as_str().unwrap())
                    .file_name()
                    .unwrap()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(&["--shard", "0/2"]), ["a.obj", "c.obj"]);
    assert_eq!(run(&["--shard", "1/2"]), ["b_torus.obj"]);
    let first = std::fs::read(out_dir.join("b_torus.seg")).unwrap();
    assert_eq!(run(&["--jobs", "2"]), ["a.obj", "b_torus.obj", "c.obj"]);
    assert_eq!(
        std::fs::read(out_dir.join("b_torus.seg")).unwrap(),
        first,
        "--jobs changed the result"
    );
    let labels = seg_lines(&out_dir.join("b_torus.seg"));
    assert_eq!(labels.len(), 24 * 12 * 2);
}

#[test]
fn a_file_of_only_degenerate_faces_says_so() {
    let dir = Scratch::new("degenerate");
    // Every face repeats a corner (an STL whose triangles collapsed when welded reads so).
    let points = dir.path().join("points.obj");
    std::fs::write(&points, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 2\nf 2 3 3\n").unwrap();
    let out = segment(&[s(&points), "--out", s(dir.path()), "--quiet"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("points.obj: no face left to decompose: all 2 faces were dropped"),
        "{err}"
    );
    // Faces whose corners are distinct but collinear have no area either.
    let line = dir.path().join("line.obj");
    std::fs::write(
        &line,
        "v 0 0 0\nv 1 1 1\nv 2 2 2\nv 3 3 3\nf 1 2 3\nf 2 4 3\n",
    )
    .unwrap();
    let out = segment(&[s(&line), "--out", s(dir.path()), "--quiet"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("line.obj") && err.contains("zero area"),
        "{err}"
    );
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_run_that_fails_part_way_leaves_the_earlier_outputs_whole() {
    let dir = Scratch::new("staged");
    let mesh = small_mesh(dir.path(), "torus.obj");
    let out_dir = dir.path().join("out");
    let first = segment(&[s(&mesh), "--out", s(&out_dir), "--quiet", "--segments", "2"]);
    ok(&first);
    let seg = std::fs::read(out_dir.join("torus.seg")).unwrap();
    let json = std::fs::read(out_dir.join("torus.json")).unwrap();
    let parts = listing(&out_dir.join("parts"));
    assert_eq!(parts, ["torus.part0.obj", "torus.part1.obj"]);
    // A folder where the image goes: the run fails after the .seg, the coloured mesh and
    // the parts are written, and none of them may replace the first run's.
    std::fs::create_dir(out_dir.join("torus.png")).unwrap();
    let second = segment(&[
        s(&mesh),
        "--out",
        s(&out_dir),
        "--quiet",
        "--segments",
        "4",
        "--png",
    ]);
    assert_eq!(second.status.code(), Some(1));
    let err = text(&second.stderr);
    let png = out_dir.join("torus.png");
    assert!(
        err.contains(&format!("{}: is a folder, not a file", png.display())),
        "{err}"
    );
    assert!(
        std::fs::read(out_dir.join("torus.seg")).unwrap() == seg,
        "the first run's .seg was replaced"
    );
    assert!(
        std::fs::read(out_dir.join("torus.json")).unwrap() == json,
        "the first run's .json was replaced"
    );
    assert_eq!(listing(&out_dir.join("parts")), parts);
    assert_eq!(
        listing(&out_dir),
        [
            "parts",
            "torus.colored.ply",
            "torus.json",
            "torus.png",
            "torus.seg"
        ],
        "no temporary file or folder left"
    );
}

#[test]
fn a_rerun_with_fewer_segments_leaves_only_its_own_parts() {
    let dir = Scratch::new("fewer");
    let mesh = small_mesh(dir.path(), "torus.obj");
    let out_dir = dir.path().join("out");
    ok(&segment(&[
        s(&mesh),
        "--out",
        s(&out_dir),
        "--quiet",
        "--segments",
        "4",
    ]));
    let parts_dir = out_dir.join("parts");
    assert_eq!(listing(&parts_dir).len(), 4);
    // Files that are not this input's parts stay.
    std::fs::write(parts_dir.join("other.part7.obj"), "another input's part").unwrap();
    std::fs::write(parts_dir.join("torus.part9.obj.bak"), "the user's copy").unwrap();
    ok(&segment(&[
        s(&mesh),
        "--out",
        s(&out_dir),
        "--quiet",
        "--segments",
        "2",
    ]));
    assert_eq!(
        listing(&parts_dir),
        [
            "other.part7.obj",
            "torus.part0.obj",
            "torus.part1.obj",
            "torus.part9.obj.bak"
        ]
    );
    let doc = read_json(&out_dir.join("torus.json"));
    assert_eq!(doc["segments"], 2);
    let max_label = *seg_lines(&out_dir.join("torus.seg")).iter().max().unwrap();
    assert_eq!(max_label, 1, "the .seg and the parts agree");
}

/// The bounding box of the pixels that are not the background (the corner pixel's colour),
/// as fractions of the image's width and height.
fn covered(png: &Path) -> (f32, f32) {
    let image = image::open(png).expect("the PNG reads").to_rgba8();
    let background = *image.get_pixel(0, 0);
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in image.enumerate_pixels() {
        let far = (0..3).any(|c| (p[c] as i32 - background[c] as i32).abs() > 8);
        if far {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
    assert!(x1 >= x0, "{}: the model shows", png.display());
    (
        (x1 - x0 + 1) as f32 / image.width() as f32,
        (y1 - y0 + 1) as f32 / image.height() as f32,
    )
}

#[test]
fn the_png_frames_the_model_tightly_and_stands_a_z_up_shape_upright() {
    let instance = wgpu::Instance::default();
    if let Err(e) = meshseg::render::request_adapter(&instance) {
        if std::env::var_os("CI").is_none() {
            eprintln!("SKIPPED: no GPU adapter ({e}); set CI=1 to make this a failure");
            return;
        }
        panic!("no GPU adapter in CI: {e}");
    }
    let dir = Scratch::new("framing");
    // A slab standing on the XY plane, Z up: 2 long (x), 0.4 thick (y), 1.2 tall (z).
    let (a, b, c) = (1.0, 0.2, 1.2);
    let mut obj = String::new();
    for i in 0..8 {
        let x = if i & 1 == 0 { -a } else { a };
        let y = if i & 2 == 0 { -b } else { b };
        let z = if i & 4 == 0 { 0.0 } else { c };
        obj.push_str(&format!("v {x} {y} {z}\n"));
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        obj.push_str(&format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]));
    }
    let mesh = dir.path().join("slab.obj");
    std::fs::write(&mesh, obj).unwrap();
    let run = |up: Option<&str>, out: &str| {
        let out_dir = dir.path().join(out);
        let mut args = vec![s(&mesh), "--out", s(&out_dir), "--quiet", "--png"];
        if let Some(up) = up {
            args.extend(["--up", up]);
        }
        ok(&segment(&args));
        covered(&out_dir.join("slab.png"))
    };
    let guessed = run(None, "guessed");
    let z_up = run(Some("z"), "z");
    let y_up = run(Some("y"), "y");
    // Tight: the model spans most of the 800×600 image one way or the other.
    for (w, h) in [guessed, z_up, y_up] {
        assert!(
            w > 0.7 || h > 0.7,
            "the model spans {w:.2} × {h:.2} of the image"
        );
        assert!(w <= 1.0 && h <= 1.0);
    }
    // Narrowest in y: guessed +Z up, so it stands (taller on the screen than lying down).
    assert_eq!(guessed, z_up, "the guess is +Z");
    let aspect = |(w, h): (f32, f32)| h / w;
    assert!(
        aspect(z_up) > 1.3 * aspect(y_up),
        "standing {z_up:?} against lying {y_up:?}"
    );
}

/// Without `--brief` every node of the tree is printed under the input's line, indented by
/// depth, with why it was split or left whole; the JSON tree carries the same reasons and
/// their figures.
#[test]
fn every_node_says_why_it_was_split_or_left_whole() {
    let dir = Scratch::new("explain");
    let mesh = workspace().join("assets/table.obj");
    let out = segment(&[s(&mesh), "--out", s(dir.path()), "--quiet"]);
    ok(&out);
    let stdout = text(&out.stdout);
    let mut lines = stdout.lines();
    let first = lines.next().unwrap();
    assert!(first.contains("automatic, detail normal"), "{first}");
    let doc = read_json(&dir.path().join("table.json"));
    let tree = doc["tree"].as_array().unwrap();
    let node_lines: Vec<&str> = lines.collect();
    assert_eq!(node_lines.len(), tree.len(), "{stdout}");
    // The root was split by a salient cut, and its line and record say so with the figures.
    assert!(
        node_lines[0].starts_with("  8868 faces: kept: "),
        "{stdout}"
    );
    assert_eq!(tree[0]["decision"]["decision"], "salient");
    let salience = tree[0]["decision"]["salience"]["score"].as_f64().unwrap();
    let threshold = tree[0]["decision"]["threshold"].as_f64().unwrap();
    assert!(salience >= threshold, "{}", tree[0]);
    assert!(
        tree[0]["reason"].as_str().unwrap().contains("≥"),
        "{}",
        tree[0]
    );
    // Every leaf was left whole, for a reason given in words.
    for node in tree
        .iter()
        .filter(|n| n["children"].as_array().unwrap().is_empty())
    {
        assert!(
            node["reason"].as_str().unwrap().starts_with("left whole"),
            "{node}"
        );
    }
    // `--brief` keeps the one line.
    let out = segment(&[s(&mesh), "--out", s(dir.path()), "--quiet", "--brief"]);
    ok(&out);
    assert_eq!(text(&out.stdout).lines().count(), 1);
}

/// Above 1.25 times `--proxy-faces` the proxy path runs; the line and the JSON say so.
#[test]
fn the_proxy_path_says_it_ran() {
    let dir = Scratch::new("multires");
    let mesh = workspace().join("assets/dumbbell.obj");
    let out = segment(&[
        s(&mesh),
        "--out",
        s(dir.path()),
        "--quiet",
        "--brief",
        "--proxy-faces",
        "500",
    ]);
    ok(&out);
    let line = text(&out.stdout);
    assert!(line.contains("on a proxy of"), "{line}");
    let doc = read_json(&dir.path().join("dumbbell.json"));
    let proxy = &doc["run"]["proxy"];
    assert_eq!(proxy["mesh_faces"], 5908);
    let faces = proxy["proxy_faces"].as_u64().unwrap();
    assert!((100..=500).contains(&faces), "{proxy}");
    // Every face of the full mesh is labelled.
    assert_eq!(seg_lines(&dir.path().join("dumbbell.seg")).len(), 5908);
    // `off` keeps the exact path.
    let out = segment(&[
        s(&mesh),
        "--out",
        s(dir.path()),
        "--quiet",
        "--brief",
        "--proxy-faces",
        "off",
    ]);
    ok(&out);
    assert!(
        !text(&out.stdout).contains("on a proxy"),
        "{}",
        text(&out.stdout)
    );
    assert!(read_json(&dir.path().join("dumbbell.json"))["run"]["proxy"].is_null());
}

/// `segment info` counts the pieces and the objects they make once touching ones are joined.
#[test]
fn info_reports_the_joins() {
    let dir = Scratch::new("joins");
    // Two unit cubes pushed into each other by a tenth, and a third far away.
    let mut soup = halfedge::PolygonSoup::default();
    for x in [0.0f32, 0.9, 5.0] {
        let cube = halfedge::shapes::cube();
        let base = soup.positions.len() as u32;
        soup.positions.extend(
            cube.positions
                .iter()
                .map(|p| *p + glam::Vec3::new(x, 0.0, 0.0)),
        );
        for p in 0..cube.num_polygons() {
            let corners: Vec<u32> = cube.polygon(p).iter().map(|v| v + base).collect();
            soup.push_polygon(&corners);
        }
    }
    let path = dir.path().join("cubes.obj");
    halfedge::io::write_soup(&path, &soup, &Attributes::default()).unwrap();
    let out = segment(&["info", s(&path), "--json"]);
    ok(&out);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["components"], 3);
    assert_eq!(doc["joins"]["pieces"], 3);
    assert_eq!(doc["joins"]["objects"], 2, "{}", doc["joins"]);
    assert!(doc["joins"]["arcs"].as_u64().unwrap() > 0);
    let out = segment(&["info", s(&path)]);
    ok(&out);
    assert!(
        text(&out.stdout).contains("objects          2"),
        "{}",
        text(&out.stdout)
    );
}
