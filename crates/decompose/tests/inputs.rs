//! Meshes as they come: the same model written inside out, half reversed, as an unwelded
//! triangle soup (OBJ, OFF and PLY) or with floating specks gives the clean model's
//! labels, face for face in the input's order.

use decompose::{Params, segment};
use glam::Vec3;
use halfedge::io::{self, Attributes};
use halfedge::{Mesh, PolygonSoup};
use std::path::{Path, PathBuf};

fn asset(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name)
}

/// One label per polygon of `soup`, by building and decomposing it with defaults.
fn labels(soup: &PolygonSoup) -> (Vec<u32>, halfedge::BuildReport, usize) {
    let (mesh, report) = Mesh::from_soup(soup).expect("builds");
    let d = segment(&mesh, &Params::default()).expect("decomposes");
    let mut by_polygon = vec![u32::MAX; soup.num_polygons()];
    for (t, &p) in mesh.face_source().iter().enumerate() {
        by_polygon[p as usize] = d.labels[t];
    }
    (by_polygon, report, d.report.specks)
}

/// `soup` with the corner order of the polygons `which` picks reversed.
fn reversed(soup: &PolygonSoup, which: impl Fn(usize) -> bool) -> PolygonSoup {
    let mut out = soup.clone();
    out.reverse_polygons(which);
    out
}

/// `soup` with every polygon given corners of its own.
fn unwelded(soup: &PolygonSoup) -> PolygonSoup {
    let mut out = PolygonSoup::default();
    for p in 0..soup.num_polygons() {
        let base = out.positions.len() as u32;
        let corners = soup.polygon(p);
        out.positions
            .extend(corners.iter().map(|&v| soup.positions[v as usize]));
        out.push_polygon(&(base..base + corners.len() as u32).collect::<Vec<_>>());
    }
    out
}

fn table() -> PolygonSoup {
    io::read(&asset("table.obj")).expect("table.obj reads")
}

#[test]
fn an_inside_out_table_gives_the_clean_parts() {
    let clean = table();
    let (want, report, _) = labels(&clean);
    assert_eq!(report.inverted_components, 0);
    assert_eq!(want.iter().max(), Some(&4), "the table is 5 parts");
    let (got, report, _) = labels(&reversed(&clean, |_| true));
    assert_eq!(report.inverted_components, 1, "{}", report.summary());
    assert_eq!(got, want);
}

#[test]
fn a_half_reversed_table_gives_the_clean_parts() {
    let clean = table();
    let (want, _, _) = labels(&clean);
    // The first half reversed: the orientation pass keeps the majority's side, which
    // may be either; the outward pass then decides.
    for which in [|p: usize| p % 2 == 1, |p: usize| p < 4434] {
        let (got, report, _) = labels(&reversed(&clean, which));
        assert!(report.flipped_faces > 0, "{}", report.summary());
        assert_eq!(got, want);
    }
}

#[test]
fn table_soups_in_every_text_format_give_the_clean_parts() {
    let clean = table();
    let (want, _, _) = labels(&clean);
    let soup = unwelded(&clean);
    let dir = std::env::temp_dir().join(format!("meshseg-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp folder");
    for ext in ["obj", "off", "ply"] {
        let path = dir.join(format!("table-soup.{ext}"));
        io::write_soup(&path, &soup, &Attributes::default()).expect("writes");
        let read = io::read(&path).expect("reads back");
        assert_eq!(
            read.positions.len(),
            soup.positions.len(),
            "{ext}: unwelded"
        );
        let (got, report, _) = labels(&read);
        assert_eq!(
            report.welded_vertices,
            soup.positions.len() - clean.positions.len(),
            "{ext}: {}",
            report.summary()
        );
        assert_eq!(got, want, "{ext}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `soup` with `n` small tetrahedra floating beside it (a speck is about 1e-5 of the
/// table's area), placed by a fixed sequence.
fn speckled(soup: &PolygonSoup, n: usize) -> PolygonSoup {
    let (lo, hi) = soup.positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let size = (hi - lo).length();
    let mut out = soup.clone();
    let mut x = 12345u32;
    let mut next = || {
        x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        f32::from(u16::try_from(x >> 16).unwrap_or(0)) / 65535.0
    };
    for _ in 0..n {
        // Outside the box by a quarter of the diagonal or more.
        let o = lo + (hi - lo) * Vec3::new(next(), next(), 1.0) + Vec3::Z * size * 0.25;
        let s = size * 0.003;
        let base = out.positions.len() as u32;
        out.positions
            .extend([o, o + s * Vec3::X, o + s * Vec3::Y, o + s * Vec3::Z]);
        for t in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
            out.push_polygon(&t.map(|v| base + v));
        }
    }
    out
}

#[test]
fn a_speckled_table_gives_the_clean_parts_and_counts_its_specks() {
    let clean = table();
    let (want, _, specks) = labels(&clean);
    assert_eq!(specks, 0);
    let (got, _, specks) = labels(&speckled(&clean, 30));
    assert_eq!(specks, 30);
    assert_eq!(&got[..want.len()], &want[..]);
    let parts = *want.iter().max().expect("labels");
    assert!(got[want.len()..].iter().all(|&l| l <= parts));
}

/// A generated shape: a capsule with two knobs, as a marching-tetrahedra soup.
fn generated() -> PolygonSoup {
    let field = |p: Vec3| {
        let body = Vec3::new(p.x.clamp(-1.0, 1.0), 0.0, 0.0).distance(p) - 0.5;
        let knob = |c: Vec3| c.distance(p) - 0.35;
        body.min(knob(Vec3::new(0.0, 0.75, 0.0)))
            .min(knob(Vec3::new(0.0, -0.75, 0.0)))
    };
    let (positions, triangles) =
        halfedge::implicit::polygonise(&field, Vec3::splat(-1.8), Vec3::splat(1.8), 0.08);
    PolygonSoup::from_triangles(positions, &triangles)
}

#[test]
fn a_generated_shape_inside_out_or_unwelded_gives_the_clean_parts() {
    let clean = generated();
    let (want, report, _) = labels(&clean);
    assert!(report.is_clean(), "{}", report.summary());
    assert!(*want.iter().max().expect("labels") >= 1);
    let (got, report, _) = labels(&reversed(&clean, |_| true));
    assert_eq!(report.inverted_components, 1);
    assert_eq!(got, want);
    let (got, report, _) = labels(&unwelded(&clean));
    assert!(report.welded_vertices > 0);
    assert_eq!(got, want);
}

#[test]
fn inside_out_and_non_orientable_still_says_so() {
    // A Möbius strip, inside out or not, has no inside: the build says so.
    let mut soup = halfedge::shapes::mobius_strip(12);
    soup.reverse_polygons(|_| true);
    let (_, report) = Mesh::from_soup(&soup).expect("builds");
    assert!(report.non_orientable_edges >= 1);
    assert_eq!(report.unoriented_components, 1);
    assert!(
        report
            .summary()
            .contains("non-orientable components left as written (they have no inside)"),
        "{}",
        report.summary()
    );
}

#[test]
fn a_table_moved_by_1e7_gives_the_clean_parts_and_exports_its_coordinates() {
    let clean = table();
    let (want, _, _) = labels(&clean);
    // The table's coordinates moved by 1e7 on every axis, written with nine decimals.
    let moved: Vec<[f64; 3]> = clean
        .positions
        .iter()
        .map(|p| p.as_dvec3().to_array().map(|x| x + 1e7))
        .collect();
    let mut text = String::new();
    for p in &moved {
        text += &format!("v {:.9} {:.9} {:.9}\n", p[0], p[1], p[2]);
    }
    for f in 0..clean.num_polygons() {
        let corners: Vec<String> = clean
            .polygon(f)
            .iter()
            .map(|v| (v + 1).to_string())
            .collect();
        text += &format!("f {}\n", corners.join(" "));
    }
    let soup =
        io::read_bytes(text.as_bytes(), io::Format::Obj, Path::new("moved.obj")).expect("reads");
    assert!(soup.origin.min_element() > 9.9e6, "{}", soup.origin);
    let (got, _, _) = labels(&soup);
    assert_eq!(got, want);

    // Every part, written as the exports write it, holds the input's coordinates.
    let (mesh, _) = Mesh::from_soup(&soup).expect("builds");
    let d = segment(&mesh, &Params::default()).expect("decomposes");
    let parts = halfedge::cut::cut_by_labels(&mesh, &d.labels).expect("cuts");
    let dir = std::env::temp_dir().join(format!("meshseg-moved-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp folder");
    for part in &parts {
        let path = dir.join(format!("part{}.obj", part.label));
        io::write(&path, &part.mesh, &Attributes::default()).expect("writes");
        let read = io::read(&path).expect("reads back");
        for (i, p) in read.positions.iter().enumerate() {
            let got = read.origin + p.as_dvec3();
            let source = mesh.vertex_source()[part.vertex_map[i].idx()] as usize;
            let want = moved[source];
            for a in 0..3 {
                assert!(
                    (got[a] - want[a]).abs() <= 1e-9 * want[a].abs(),
                    "part {} vertex {i}: {got} vs {want:?}",
                    part.label
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
