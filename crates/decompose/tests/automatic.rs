//! The automatic decomposition (no `k`, no target count) on shapes made here, none from the
//! benchmark: a creature of fused ellipsoids and capsules, a teapot of four touching
//! pieces, a smooth blob, and the assets with known parts. The parts expected are those of
//! the primitives each shape was built from. Last, a tree re-cut at a coarser detail
//! ([`decompose::Segmentation::recut`], what the window's detail slider does) against a run
//! at that detail (what `segment --detail` does): the same nodes, decisions and labels.

use decompose::metrics::rand_index_error;
use decompose::{Decision, SplitDecision};
use decompose::{Detail, Params, segment as decompose};
use glam::Vec3;
use halfedge::{Mesh, PolygonSoup, shapes};
use std::collections::HashMap;
use std::path::PathBuf;

mod common;
use common::{Prim, polygonise, primitive_labels, reasons, union};

/// A four-legged creature: body, head, four legs and a tail.
fn creature() -> Vec<Prim> {
    let leg = |x: f32, z: f32| Prim::Capsule {
        a: Vec3::new(x, -0.1, z),
        b: Vec3::new(x * 1.1, -1.2, z * 1.2),
        r: 0.17,
    };
    vec![
        Prim::Ellipsoid {
            c: Vec3::ZERO,
            r: Vec3::new(1.2, 0.5, 0.55),
        },
        Prim::Ellipsoid {
            c: Vec3::new(1.3, 0.4, 0.0),
            r: Vec3::new(0.42, 0.36, 0.34),
        },
        leg(0.75, 0.3),
        leg(0.75, -0.3),
        leg(-0.75, 0.3),
        leg(-0.75, -0.3),
        Prim::Capsule {
            a: Vec3::new(-1.0, 0.1, 0.0),
            b: Vec3::new(-2.0, 0.7, 0.0),
            r: 0.13,
        },
    ]
}

/// The creature polygonised at step 0.075.
fn creature_mesh(prims: &[Prim]) -> Mesh {
    let field = |p: Vec3| union(prims, p);
    polygonise(
        &field,
        Vec3::new(-2.3, -1.5, -1.0),
        Vec3::new(2.2, 1.1, 1.0),
        0.075,
    )
}

#[test]
fn a_creature_of_fused_primitives_comes_out_in_its_parts() {
    let prims = creature();
    let mesh = creature_mesh(&prims);
    assert_eq!(mesh.connected_components().0, 1);
    let truth = primitive_labels(&mesh, &prims);
    let d = decompose(&mesh, &Params::default()).expect("decomposes");
    let ri = rand_index_error(&d.labels, &truth).expect("same length");
    assert!(
        (4..=14).contains(&d.segments),
        "{} segments for 7 parts ({} faces){}",
        d.segments,
        mesh.num_faces(),
        reasons(&d)
    );
    assert!(
        ri < 0.15,
        "Rand index error {ri:.3} against the primitives{}",
        reasons(&d)
    );
}

#[test]
fn the_automatic_root_measures_katz_and_tals_k_way_split_too() {
    // The creature's root: its G-curve is drawn to ten representatives (nine values, G(2)
    // to G(10)), which the k-way split tried beside the binary cuts takes its k from.
    let mesh = creature_mesh(&creature());
    let d = decompose(&mesh, &Params::default()).expect("decomposes");
    let split = d.root().split().expect("the creature's root is split");
    let g = &split.g_curve;
    assert_eq!(g.len(), 9, "G(2)..G(10): {g:?}");
    assert!(g.windows(2).all(|w| w[0] >= w[1]), "G falls: {g:?}");
    let decompose::SplitDecision::Salient { salience, .. } = split.decision else {
        panic!("an automatic root split is salient: {:?}", split.decision);
    };
    assert!(salience.tried >= 2, "{}", salience.tried);
}

#[test]
fn a_smooth_blob_stays_whole() {
    // A sphere with gentle bumps: no concave crease, no neck, no part.
    let field = |p: Vec3| {
        let r = p.length();
        let bump = 0.08 * (3.0 * p.x).sin() * (2.0 * p.y).cos() + 0.05 * (2.5 * p.z).sin();
        r - (1.0 + bump)
    };
    let mesh = polygonise(&field, Vec3::splat(-1.3), Vec3::splat(1.3), 0.07);
    let d = decompose(&mesh, &Params::default()).expect("decomposes");
    assert!(
        (1..=3).contains(&d.segments),
        "{} segments on a blob of {} faces",
        d.segments,
        mesh.num_faces()
    );
}

/// `soup` moved by `offset` and scaled by `scale`, appended to `into`.
fn append(into: &mut PolygonSoup, soup: &PolygonSoup, scale: Vec3, offset: Vec3) {
    let base = into.positions.len() as u32;
    into.positions
        .extend(soup.positions.iter().map(|p| *p * scale + offset));
    for p in 0..soup.num_polygons() {
        let corners: Vec<u32> = soup.polygon(p).iter().map(|v| v + base).collect();
        into.push_polygon(&corners);
    }
}

/// A teapot of four separate closed pieces, each pushed into the body (no shared edge):
/// body, spout, handle and lid, each tessellated about as finely as the body (so that face
/// counts weigh the pieces as their areas do), and the piece of each face.
fn teapot() -> (Mesh, Vec<u32>) {
    let (soup, piece) = teapot_soup();
    let (mesh, _) = Mesh::from_soup(&soup).expect("the teapot builds");
    let truth = mesh
        .face_source()
        .iter()
        .map(|&p| piece[p as usize])
        .collect();
    (mesh, truth)
}

/// The polygons of [`teapot`] and the piece of each.
fn teapot_soup() -> (PolygonSoup, Vec<u32>) {
    let mut soup = PolygonSoup::default();
    let mut piece = Vec::new();
    let sphere = shapes::icosphere(4);
    append(&mut soup, &sphere, Vec3::new(1.0, 0.75, 1.0), Vec3::ZERO);
    piece.resize(soup.num_polygons(), 0);
    // The spout: a thin ellipsoid leaning out of the body's side.
    let mut spout = shapes::icosphere(2);
    let lean = glam::Quat::from_rotation_z(-0.8);
    for p in &mut spout.positions {
        *p = lean * (*p * Vec3::new(0.14, 0.6, 0.14));
    }
    append(&mut soup, &spout, Vec3::ONE, Vec3::new(1.15, 0.25, 0.0));
    piece.resize(soup.num_polygons(), 1);
    // The handle: a ring upright in the xy plane on the other side, partly inside the body.
    let handle = shapes::torus(40, 10, 0.45, 0.08);
    append(&mut soup, &handle, Vec3::ONE, Vec3::new(-1.05, 0.05, 0.0));
    piece.resize(soup.num_polygons(), 2);
    // The lid: a flattened sphere sitting in the top of the body.
    append(
        &mut soup,
        &shapes::icosphere(2),
        Vec3::new(0.45, 0.15, 0.45),
        Vec3::new(0.0, 0.72, 0.0),
    );
    piece.resize(soup.num_polygons(), 3);
    (soup, piece)
}

#[test]
fn a_teapot_of_touching_pieces_is_one_object() {
    let (mesh, truth) = teapot();
    assert_eq!(mesh.connected_components().0, 4, "four separate pieces");
    let d = decompose(&mesh, &Params::default()).expect("decomposes");
    let joins = d.report.joins;
    assert_eq!((joins.pieces, joins.objects), (4, 1), "{joins:?}");
    assert!(joins.arcs > 0);
    assert!(
        !matches!(
            d.nodes[0].decision(),
            Decision::Split(SplitDecision::Pieces { .. })
        ),
        "the root is one object, not split into pieces: {}",
        d.nodes[0].decision()
    );
    assert!(
        (2..=8).contains(&d.segments),
        "{} segments for a teapot of 4 pieces{}",
        d.segments,
        reasons(&d)
    );
    let ri = rand_index_error(&d.labels, &truth).expect("same length");
    assert!(
        ri < 0.2,
        "Rand index error {ri:.3} against the pieces{}",
        reasons(&d)
    );
    // The spout and the handle are segments of their own: the label most of each piece's
    // faces carry is not the body's.
    let majority = |piece: u32| {
        let mut count: HashMap<u32, usize> = HashMap::new();
        for (l, _) in d.labels.iter().zip(&truth).filter(|(_, t)| **t == piece) {
            *count.entry(*l).or_default() += 1;
        }
        count
            .into_iter()
            .max_by_key(|&(l, c)| (c, u32::MAX - l))
            .map(|(l, _)| l)
    };
    let body = majority(0);
    assert!(
        majority(1) != body && majority(2) != body,
        "{}",
        reasons(&d)
    );
    // Without joins the four pieces are decomposed each on its own.
    let apart = Params {
        join_gap: 0.0,
        ..Default::default()
    };
    let d = decompose(&mesh, &apart).expect("decomposes");
    assert_eq!(d.report.joins.objects, 4);
    assert!(matches!(
        d.nodes[0].decision(),
        Decision::Split(SplitDecision::Pieces { pieces: 4 })
    ));
}

/// `soup` with the polygons that `apart` picks (by index and centroid) rebuilt on copies of
/// their vertices, so that the two sets meet along an unwelded seam (every vertex on it
/// written twice, at one place), built without welding.
fn unwelded(soup: &PolygonSoup, apart: impl Fn(usize, Vec3) -> bool) -> Mesh {
    let mut out = PolygonSoup {
        positions: soup.positions.clone(),
        ..PolygonSoup::default()
    };
    let mut copy: HashMap<u32, u32> = HashMap::new();
    for p in 0..soup.num_polygons() {
        let corners = soup.polygon(p);
        let centroid = corners
            .iter()
            .map(|&v| soup.positions[v as usize])
            .sum::<Vec3>()
            / corners.len() as f32;
        let corners: Vec<u32> = if apart(p, centroid) {
            (corners.iter())
                .map(|&v| {
                    *copy.entry(v).or_insert_with(|| {
                        out.positions.push(soup.positions[v as usize]);
                        out.positions.len() as u32 - 1
                    })
                })
                .collect()
        } else {
            corners.to_vec()
        };
        out.push_polygon(&corners);
    }
    let options = halfedge::BuildOptions {
        weld: halfedge::Weld::Off,
        ..Default::default()
    };
    let (mesh, _) = Mesh::from_soup_with(&out, options).expect("the halves build");
    mesh
}

#[test]
fn an_unwelded_seam_across_a_smooth_surface_is_no_cut() {
    // A sphere in two unwelded halves is one smooth object: one part.
    let sphere = unwelded(&shapes::icosphere(4), |_, c| c.z < 0.0);
    assert_eq!(sphere.connected_components().0, 2, "two pieces");
    let d = decompose(&sphere, &Params::default()).expect("decomposes");
    assert_eq!(d.report.joins.objects, 1, "{:?}", d.report.joins);
    assert_eq!(d.segments, 1, "the sphere is one part{}", reasons(&d));

    // The dumbbell built as two pieces meeting in the middle of its bar is still cut at its
    // necks, as the welded one is, not along the seam.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/dumbbell.obj");
    let soup = halfedge::io::read(&path).expect("the dumbbell reads");
    let halves = unwelded(&soup, |_, c| c.x < 0.0);
    assert_eq!(halves.connected_components().0, 2, "two pieces");
    let whole = decompose(&asset("dumbbell.obj"), &Params::default()).expect("decomposes");
    let d = decompose(&halves, &Params::default()).expect("decomposes");
    assert_eq!(d.segments, whole.segments, "{}", reasons(&d));
    let ri = rand_index_error(&d.labels, &whole.labels).expect("same faces");
    assert!(
        ri < 0.01,
        "RI {ri:.4} against the welded dumbbell{}",
        reasons(&d)
    );
}

#[test]
fn a_teapot_whose_body_halves_are_unwelded_keeps_its_body_whole() {
    let (soup, piece) = teapot_soup();
    let body_faces = piece.iter().filter(|&&p| p == 0).count();
    // The body's back half on vertices of its own: a seam all round it, as the Utah teapot's.
    let mesh = unwelded(&soup, |p, c| piece[p] == 0 && c.z < 0.0);
    assert_eq!(
        mesh.connected_components().0,
        5,
        "the body in two, and three pieces"
    );
    let d = decompose(&mesh, &Params::default()).expect("decomposes");
    let truth: Vec<u32> = (mesh.face_source().iter())
        .map(|&p| piece[p as usize])
        .collect();
    let mut count: HashMap<u32, usize> = HashMap::new();
    for (l, _) in d.labels.iter().zip(&truth).filter(|(_, t)| **t == 0) {
        *count.entry(*l).or_default() += 1;
    }
    let (&body, &most) = count
        .iter()
        .max_by_key(|&(l, c)| (*c, u32::MAX - l))
        .expect("a body");
    assert!(
        most as f64 >= 0.9 * body_faces as f64,
        "the body's largest segment holds {most} of its {body_faces} faces{}",
        reasons(&d)
    );
    let spout_or_handle_apart = truth
        .iter()
        .zip(&d.labels)
        .filter(|(t, _)| **t == 1 || **t == 2)
        .any(|(_, &l)| l != body);
    assert!(
        spout_or_handle_apart,
        "spout and handle are not all body{}",
        reasons(&d)
    );
}

#[test]
fn pieces_far_apart_stay_separate() {
    let sphere = shapes::icosphere(3);
    let mut soup = PolygonSoup::default();
    append(&mut soup, &sphere, Vec3::ONE, Vec3::ZERO);
    append(&mut soup, &sphere, Vec3::ONE, Vec3::new(4.0, 0.0, 0.0));
    let (mesh, _) = Mesh::from_soup(&soup).expect("two spheres");
    let d = decompose(&mesh, &Params::default()).expect("decomposes");
    assert_eq!((d.report.joins.pieces, d.report.joins.objects), (2, 2));
    assert_eq!(d.report.joins.arcs, 0);
    assert!(matches!(
        d.nodes[0].decision(),
        Decision::Split(SplitDecision::Pieces { pieces: 2 })
    ));
    // A sphere has no parts: each stays whole.
    assert_eq!(
        d.segments,
        2,
        "{:?}",
        d.nodes
            .iter()
            .map(|n| n.decision().describe())
            .collect::<Vec<_>>()
    );
}

fn asset(name: &str) -> Mesh {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name);
    let soup = halfedge::io::read(&path).expect("asset reads");
    Mesh::from_soup(&soup).expect("asset builds").0
}

/// The assets with known parts, decomposed with no count given: about their parts.
#[test]
fn assets_come_out_near_their_known_parts_with_no_count_given() {
    for (name, parts) in [("dumbbell", 3), ("table", 5), ("shuttle", 4)] {
        let mesh = asset(&format!("{name}.obj"));
        let path =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../assets/{name}.seg"));
        let truth = decompose::seg::read_seg(&path).expect("seg");
        let d = decompose(&mesh, &Params::default()).expect("decomposes");
        let ri = rand_index_error(&d.labels, &truth).expect("same length");
        assert!(
            d.segments >= parts - 1 && d.segments <= 2 * parts,
            "{name}: {} segments for {parts} parts",
            d.segments
        );
        assert!(ri < 0.15, "{name}: Rand index error {ri:.3}");
    }
}

/// Finer detail never gives fewer segments, and every node says why, with its figures.
#[test]
fn detail_orders_the_segment_counts_and_every_node_has_a_reason() {
    let mesh = asset("table.obj");
    let count = |detail| {
        let d = decompose(
            &mesh,
            &Params {
                detail,
                ..Default::default()
            },
        )
        .expect("decomposes");
        for n in &d.nodes {
            let text = n.decision().describe();
            assert_eq!(n.children().is_empty(), !n.decision().is_split(), "{text}");
            if let Some(s) = n.decision().salience() {
                assert!(text.contains(&format!("{:.3}", s.score)), "{text}");
                assert!(
                    text.contains(&format!("{:.3}", d.report.salience_threshold)),
                    "{text}"
                );
            }
        }
        d.segments
    };
    let (coarse, normal, fine) = (
        count(Detail::Coarse),
        count(Detail::Normal),
        count(Detail::Fine),
    );
    assert!(
        coarse <= normal && normal <= fine,
        "{coarse} {normal} {fine}"
    );
    assert_eq!(
        count(Detail::Value(0.0)).min(coarse),
        count(Detail::Value(0.0))
    );
}

/// A torus with a small cube floating beside it: the speck path.
fn torus_with_speck() -> Mesh {
    let built = |soup: &PolygonSoup| Mesh::from_soup(soup).expect("builds").0;
    let (torus, cube) = (
        built(&shapes::torus(48, 16, 1.0, 0.35)),
        built(&shapes::cube()),
    );
    let mut positions = torus.positions().to_vec();
    let mut triangles = torus.triangles().to_vec();
    let base = positions.len() as u32;
    positions.extend(
        cube.positions()
            .iter()
            .map(|p| *p * 0.01 + glam::Vec3::new(2.0, 0.0, 0.0)),
    );
    triangles.extend(cube.triangles().iter().map(|t| t.map(|v| v + base)));
    Mesh::from_triangles(positions, &triangles)
        .expect("builds")
        .0
}

/// A node's faces, parent and decision in words.
type NodePrint = (Vec<u32>, Option<usize>, String);

/// Every node's [`NodePrint`], and the labels: what must agree.
fn fingerprint(d: &decompose::Segmentation) -> (Vec<NodePrint>, Vec<u32>) {
    let nodes = d
        .nodes
        .iter()
        .map(|n| {
            (
                n.faces.clone(),
                n.parent.map(|p| p.idx()),
                n.decision().describe(),
            )
        })
        .collect();
    (nodes, d.labels.to_vec())
}

fn at(detail: f32) -> Params {
    Params {
        detail: Detail::Value(detail),
        ..Params::default()
    }
}

#[test]
fn a_recut_tree_is_the_tree_of_a_run_at_that_detail() {
    let meshes = [
        ("dumbbell", asset("dumbbell.obj")),
        ("table", asset("table.obj")),
        ("shuttle", asset("shuttle.obj")),
        ("torus with a speck", torus_with_speck()),
    ];
    let mut varied = 0;
    for (name, mesh) in &meshes {
        let finest = decompose(mesh, &at(1.0)).expect("decomposes");
        if name.contains("speck") {
            assert_eq!(finest.report.specks, 1, "{name} takes the speck path");
        }
        let mut counts = Vec::new();
        for detail in [0.0, 0.2, 0.35, 0.5, 0.65, 0.8, 1.0] {
            let direct = decompose(mesh, &at(detail)).expect("decomposes");
            let cut = finest
                .recut(&at(detail), Detail::Value(detail))
                .unwrap_or_else(|| panic!("{name}: {detail} can be cut"));
            assert_eq!(
                fingerprint(&cut),
                fingerprint(&direct),
                "{name} at detail {detail}"
            );
            assert_eq!(cut.segments, direct.segments, "{name} at {detail}");
            counts.push(cut.segments);
        }
        // Coarser never has more segments.
        assert!(
            counts.windows(2).all(|w| w[0] <= w[1]),
            "{name}: {counts:?}"
        );
        varied += usize::from(counts.first() != counts.last());
    }
    // The details tried really cut trees differently (else the comparison proves little).
    assert!(varied >= 2, "{varied} meshes changed with the detail");
}

#[test]
fn a_finer_detail_a_target_count_or_a_proxy_cannot_be_cut() {
    let mesh = asset("table.obj");
    let normal = decompose(&mesh, &Params::default()).expect("decomposes");
    assert!(normal.recut(&at(0.9), Detail::Value(0.9)).is_none());
    assert!(normal.recut(&Params::default(), Detail::Normal).is_some());
    let target = Params {
        target_segments: Some(4),
        ..Params::default()
    };
    let counted = decompose(&mesh, &target).expect("decomposes");
    assert!(counted.recut(&target, Detail::Coarse).is_none());
    let proxy = Params {
        proxy_faces: Some(100),
        ..Params::default()
    };
    let big = shapes::torus(64, 32, 1.0, 0.3);
    let big = Mesh::from_soup(&big).expect("builds").0;
    assert!(big.num_faces() > 8 * 100);
    let via_proxy = decompose(&big, &proxy).expect("decomposes");
    assert!(via_proxy.report.proxy.is_some());
    assert!(via_proxy.recut(&proxy, Detail::Coarse).is_none());
}
