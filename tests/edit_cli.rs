//! End-to-end tests of `segment edit`: the real binary (see
//! [`meshseg_tests::segment_binary!`]) on the dumbbell asset, whose parts meet at concave
//! creases on known circles: the spheres of radius 0.55 at x = ±1 meet the bar of radius 0.2
//! where `(|x| − 1)² + 0.2² = 0.55²`, at |x| = 1 − √(0.55² − 0.2²) = 0.4877.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use halfedge::{FaceId, Mesh};
use meshseg_tests::{Scratch, asset, segment_binary};
use serde_json::Value;

/// |x| of the dumbbell's two neck creases (module docs).
const CREASE_X: f32 = 0.4877;

fn segment(args: &[&str]) -> Output {
    Command::new(segment_binary!())
        .args(args)
        .output()
        .expect("the segment binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn code(out: &Output) -> Option<i32> {
    out.status.code()
}

fn ok(out: &Output) {
    assert_eq!(
        code(out),
        Some(0),
        "stdout: {}\nstderr: {}",
        text(&out.stdout),
        text(&out.stderr)
    );
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

/// The dumbbell as `segment` builds it (its OBJ is triangles, so face `i` of the file is
/// triangle `i`; checked).
fn dumbbell() -> Mesh {
    let soup = halfedge::io::read(&asset("dumbbell.obj")).expect("the asset reads");
    let (mesh, _) = Mesh::from_soup(&soup).expect("the asset builds");
    assert_eq!(mesh.num_faces(), soup.num_polygons());
    assert!(
        mesh.face_source()
            .iter()
            .enumerate()
            .all(|(t, &p)| t == p as usize)
    );
    mesh
}

fn read_seg(path: &Path) -> Vec<u32> {
    decompose::seg::read_seg(path).expect("a .seg")
}

fn write_seg(path: &Path, labels: &[u32]) {
    decompose::seg::write_seg(path, labels).expect("a .seg is written");
}

/// `labels` renumbered `0..m` in order of first appearance, as every `.seg` segment writes.
fn renumbered(labels: &[u32]) -> Vec<u32> {
    let mut seen = std::collections::HashMap::new();
    labels
        .iter()
        .map(|l| {
            let next = seen.len() as u32;
            *seen.entry(*l).or_insert(next)
        })
        .collect()
}

/// Faces with an edge neighbour of another label.
fn boundary_faces(mesh: &Mesh, labels: &[u32]) -> Vec<FaceId> {
    (0..mesh.num_faces())
        .map(FaceId::new)
        .filter(|&f| {
            mesh.face_neighbours(f)
                .iter()
                .flatten()
                .any(|g| labels[g.idx()] != labels[f.idx()])
        })
        .collect()
}

/// The dumbbell with every face in patch 0, written to `dir`.
fn one_patch(dir: &Path, mesh: &Mesh) -> PathBuf {
    let path = dir.join("one.seg");
    write_seg(&path, &vec![0; mesh.num_faces()]);
    path
}

/// The face whose centroid has the smallest (`sign` < 0) or largest x: a bulb's far end.
fn far_face(mesh: &Mesh, sign: f32) -> u32 {
    (0..mesh.num_faces())
        .max_by(|&a, &b| {
            let x = |f| sign * mesh.face_centroid(FaceId::new(f)).x;
            x(a).total_cmp(&x(b))
        })
        .expect("faces") as u32
}

#[test]
fn split_between_the_bulbs_cuts_along_a_neck_crease() {
    let dir = Scratch::new("edit-split");
    let mesh = dumbbell();
    let labels = one_patch(dir.path(), &mesh);
    let before = std::fs::read(&labels).unwrap();
    let (a, b) = (far_face(&mesh, -1.0), far_face(&mesh, 1.0));
    let out_path = dir.path().join("split.seg");
    let out = segment(&[
        "edit",
        s(&asset("dumbbell.obj")),
        s(&labels),
        "--split",
        &a.to_string(),
        &b.to_string(),
        "--out",
        s(&out_path),
        "--json",
    ]);
    ok(&out);
    assert_eq!(
        std::fs::read(&labels).unwrap(),
        before,
        "the input is untouched"
    );
    let split = read_seg(&out_path);
    assert_eq!(split.len(), mesh.num_faces());
    assert_eq!(split[a as usize], 0, "A's side keeps the first label");
    assert_eq!(split[b as usize], 1, "B's side is the new patch");
    assert!(split.iter().all(|&l| l < 2), "two patches");
    // The cut is one of the two neck creases: every boundary face lies on it (its centroid
    // within 0.08, about one face's width near the crease, where the triangles are large),
    // all on one side of the middle.
    let boundary = boundary_faces(&mesh, &split);
    assert!(!boundary.is_empty());
    let xs: Vec<f32> = boundary.iter().map(|&f| mesh.face_centroid(f).x).collect();
    let side = xs[0].signum();
    for x in &xs {
        assert_eq!(x.signum(), side, "boundary faces at {xs:?}");
        assert!(
            (x.abs() - CREASE_X).abs() < 0.08,
            "a boundary face at x = {x}, off the crease at ±{CREASE_X}"
        );
    }
    // The cut's length is one crease's circumference, 2π·0.2 = 1.26: the faces around it
    // are a ring, about 1.26 / edge-length of them on each side, not a wandering path.
    assert!(boundary.len() < 120, "{} boundary faces", boundary.len());

    let doc: Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(doc["operation"], "split");
    assert_eq!(doc["patches_before"], 1);
    assert_eq!(doc["patches_after"], 2);
    assert_eq!(doc["label"], 1);
    let moved = split.iter().filter(|&&l| l == 1).count();
    assert_eq!(doc["changed_faces"], moved);
}

#[test]
fn merge_gives_the_listed_patches_the_first_ones_label() {
    let dir = Scratch::new("edit-merge");
    let truth = read_seg(&asset("dumbbell.seg"));
    let out_path = dir.path().join("merged.seg");
    let out = segment(&[
        "edit",
        s(&asset("dumbbell.obj")),
        s(&asset("dumbbell.seg")),
        "--merge",
        "2",
        "0",
        "--out",
        s(&out_path),
    ]);
    ok(&out);
    let expected: Vec<u32> = truth.iter().map(|&l| if l == 0 { 2 } else { l }).collect();
    assert_eq!(read_seg(&out_path), renumbered(&expected));
    let line = text(&out.stdout);
    assert!(
        line.contains("merge") && line.contains("3 -> 2 patches"),
        "stdout: {line}"
    );
}

#[test]
fn paint_from_a_list_or_a_file_moves_exactly_those_faces() {
    let dir = Scratch::new("edit-paint");
    let truth = read_seg(&asset("dumbbell.seg"));
    let painted = [3u32, 4, 5, 6, 7, 40, 41, 900];
    let mut expected = truth.clone();
    for &f in &painted {
        expected[f as usize] = 1;
    }
    let expected = renumbered(&expected);

    let inline = dir.path().join("inline.seg");
    let out = segment(&[
        "edit",
        s(&asset("dumbbell.obj")),
        s(&asset("dumbbell.seg")),
        "--paint",
        "3-7,40,41,900,5",
        "--label",
        "1",
        "--out",
        s(&inline),
    ]);
    ok(&out);
    assert_eq!(read_seg(&inline), expected);

    let list = dir.path().join("faces.txt");
    std::fs::write(&list, "# a stroke\n3 4 5\n6-7\n40,41 # two more\n900\n").unwrap();
    let from_file = dir.path().join("file.seg");
    let out = segment(&[
        "edit",
        s(&asset("dumbbell.obj")),
        s(&asset("dumbbell.seg")),
        "--paint-file",
        s(&list),
        "--label",
        "1",
        "--out",
        s(&from_file),
        "--json",
    ]);
    ok(&out);
    assert_eq!(read_seg(&from_file), expected);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let moved = painted.iter().filter(|&&f| truth[f as usize] != 1).count();
    assert_eq!(doc["changed_faces"], moved);
    assert_eq!(doc["operation"], "paint");
}

#[test]
fn a_rough_paint_snaps_back_onto_the_crease() {
    let dir = Scratch::new("edit-snap");
    let mesh = dumbbell();
    let truth = read_seg(&asset("dumbbell.seg"));
    // Paint the left bulb's faces out to x = −0.62 into the bar: the boundary now runs
    // round the bulb 0.13 from the crease, where the surface is smooth.
    let stroke: Vec<String> = (0..mesh.num_faces())
        .filter(|&f| truth[f] == 0 && mesh.face_centroid(FaceId::new(f)).x > -0.62)
        .map(|f| f.to_string())
        .collect();
    assert!(stroke.len() > 50, "the stroke covers a band");
    let list = dir.path().join("stroke.txt");
    std::fs::write(&list, stroke.join(",")).unwrap();
    let (mesh_path, labels_path) = (asset("dumbbell.obj"), asset("dumbbell.seg"));
    let run = |snap: Option<&str>, name: &str| {
        let out_path = dir.path().join(name);
        let mut args = vec![
            "edit",
            s(&mesh_path),
            s(&labels_path),
            "--paint-file",
            s(&list),
            "--label",
            "1",
            "--out",
            s(&out_path),
        ];
        args.extend(snap.map(|r| ["--snap", r]).into_iter().flatten());
        let out = segment(&args);
        ok(&out);
        read_seg(&out_path)
    };
    // The left boundary's faces (x < 0), how far the farthest is from the crease.
    let worst = |labels: &[u32]| {
        boundary_faces(&mesh, labels)
            .iter()
            .map(|&f| mesh.face_centroid(f).x)
            .filter(|x| *x < 0.0)
            .map(|x| (x.abs() - CREASE_X).abs())
            .fold(0.0f32, f32::max)
    };
    let rough = run(None, "rough.seg");
    assert!(
        worst(&rough) > 0.1,
        "the paint moved the boundary off the crease"
    );
    let snapped = run(Some("8"), "snapped.seg");
    assert!(
        worst(&snapped) < 0.08,
        "after the snap a boundary face is {} from the crease",
        worst(&snapped)
    );
    // The right neck, far from the stroke, is left as it was.
    let right = |labels: &[u32]| -> Vec<usize> {
        boundary_faces(&mesh, labels)
            .into_iter()
            .filter(|&f| mesh.face_centroid(f).x > 0.0)
            .map(FaceId::idx)
            .collect()
    };
    assert_eq!(right(&snapped), right(&truth));
}

#[test]
fn bad_input_fails_with_exit_1_naming_the_problem() {
    let dir = Scratch::new("edit-bad");
    let mesh_path = asset("dumbbell.obj");
    let labels = asset("dumbbell.seg");
    let short = dir.path().join("short.seg");
    write_seg(&short, &[0; 10]);
    let out_path = dir.path().join("new.seg");
    let out_s = s(&out_path).to_string();
    let (m, l) = (s(&mesh_path).to_string(), s(&labels).to_string());
    let face_in = |label: u32| {
        read_seg(&labels)
            .iter()
            .position(|&x| x == label)
            .unwrap()
            .to_string()
    };
    let (f0, f2) = (face_in(0), face_in(2));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--split", &f0, "99999"],
            "face 99999 is out of range: ",
        ),
        (vec!["--split", &f0, &f2], "a split cuts one patch"),
        (vec!["--split", &f0, &f0], "two different faces"),
        (vec!["--merge", "0", "7"], "patch 7 does not exist"),
        (vec!["--paint", "1,2", "--label", "9"], "patch 9"),
        (
            vec!["--paint", "1,6000", "--label", "0"],
            "face 6000 is out of range",
        ),
        (
            vec!["--paint-file", "/nonexistent/faces.txt", "--label", "0"],
            "/nonexistent/faces.txt",
        ),
    ];
    for (op, message) in cases {
        let mut args = vec!["edit", &m, &l];
        args.extend(&op);
        args.extend(["--out", &out_s]);
        let out = segment(&args);
        let err = text(&out.stderr);
        assert_eq!(code(&out), Some(1), "{op:?}: {err}");
        assert!(err.contains(message), "{op:?}: {err}");
        assert!(!out_path.exists(), "{op:?} wrote an output");
    }
    // A .seg that is not of this mesh.
    let out = segment(&["edit", &m, s(&short), "--merge", "0", "0", "--out", &out_s]);
    assert_eq!(code(&out), Some(1));
    assert!(
        text(&out.stderr).contains("10 labels for 5908 input polygons"),
        "{}",
        text(&out.stderr)
    );
    // Missing inputs, a missing output folder.
    let out = segment(&[
        "edit",
        "/nonexistent.obj",
        &l,
        "--merge",
        "0",
        "1",
        "--out",
        &out_s,
    ]);
    assert_eq!(code(&out), Some(1));
    assert!(text(&out.stderr).contains("/nonexistent.obj"));
    let nowhere = dir.path().join("no/such/folder/new.seg");
    let out = segment(&["edit", &m, &l, "--merge", "0", "1", "--out", s(&nowhere)]);
    assert_eq!(code(&out), Some(1), "{}", text(&out.stderr));
    // Nothing but what the runs above wrote: no temporary files left behind.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, [std::ffi::OsString::from("short.seg")]);
}

#[test]
fn out_never_replaces_an_input() {
    let dir = Scratch::new("edit-inputs");
    let mesh = dir.path().join("m.obj");
    std::fs::copy(asset("dumbbell.obj"), &mesh).unwrap();
    let labels = dir.path().join("l.seg");
    std::fs::copy(asset("dumbbell.seg"), &labels).unwrap();
    let list = dir.path().join("faces.txt");
    std::fs::write(&list, "1,2,3").unwrap();
    let originals: Vec<Vec<u8>> = [&mesh, &labels, &list]
        .iter()
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    // The same files named another way too: through `..`.
    let roundabout = dir.path().join("sub/../l.seg");
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    for target in [&mesh, &labels, &roundabout, &list] {
        let out = segment(&[
            "edit",
            s(&mesh),
            s(&labels),
            "--paint-file",
            s(&list),
            "--label",
            "1",
            "--out",
            s(target),
        ]);
        assert_eq!(code(&out), Some(1), "--out {}", target.display());
        assert!(
            text(&out.stderr).contains("refusing to write over an input file"),
            "{}",
            text(&out.stderr)
        );
    }
    for (p, original) in [&mesh, &labels, &list].iter().zip(&originals) {
        assert_eq!(&std::fs::read(p).unwrap(), original, "{}", p.display());
    }
    // An existing output that is not an input is replaced whole.
    let out_path = dir.path().join("new.seg");
    std::fs::write(
        &out_path,
        "junk that is longer than nothing\n".repeat(10_000),
    )
    .unwrap();
    let out = segment(&[
        "edit",
        s(&mesh),
        s(&labels),
        "--merge",
        "0",
        "1",
        "2",
        "--out",
        s(&out_path),
    ]);
    ok(&out);
    assert_eq!(read_seg(&out_path), vec![0; 5908]);
}

#[test]
fn a_bad_command_line_is_exit_2() {
    let (m, l) = (asset("dumbbell.obj"), asset("dumbbell.seg"));
    for op in [
        &[][..],
        &["--split", "1"],
        &["--split", "1", "2", "--merge", "0", "1"],
        &["--merge", "0"],
        &["--paint", "1,2"],
        &["--paint", "x", "--label", "0"],
        &["--paint", "5-3", "--label", "0"],
        &["--snap", "0"],
    ] {
        let mut args = vec!["edit", s(&m), s(&l), "--out", "/tmp/never-written.seg"];
        args.extend(op);
        let out = segment(&args);
        assert_eq!(code(&out), Some(2), "{op:?}: {}", text(&out.stderr));
    }
    let out = segment(&["edit", s(&m), s(&l), "--merge", "0", "1"]);
    assert_eq!(code(&out), Some(2), "--out is required");
    assert!(!Path::new("/tmp/never-written.seg").exists());
}

#[test]
fn help_describes_the_operations_and_the_face_lists() {
    let out = segment(&["edit", "--help"]);
    ok(&out);
    let help = text(&out.stdout);
    for needle in [
        "--split <A> <B>",
        "--merge <P> <Q>",
        "--paint <FACES>",
        "--paint-file <FILE>",
        "--snap <RINGS>",
        "10-20,35",
        "Exit status: 0",
        "never over MESH or LABELS.seg",
    ] {
        assert!(help.contains(needle), "`{needle}` missing from:\n{help}");
    }
    let out = segment(&["--help"]);
    ok(&out);
    assert!(
        text(&out.stdout).contains("edit"),
        "segment --help names edit"
    );
}
