//! Render tests on a real adapter (lavapipe in CI): shaders validate, images match committed
//! references within a software-rasteriser tolerance, and each picture shows what it must.

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};
use halfedge::{FaceId, Mesh};
use image::{Rgba, RgbaImage};
use meshseg::render::{
    DisplayOptions, HeadlessRenderer, Kind, Lod, LodPolicy, Model, OrbitCamera, RenderError, Scene,
    THICKNESS_RAMP, Theme, slot_colour,
};
use meshseg_tests::workspace;

const W: u32 = 256;
const H: u32 = 256;

/// The headless renderer, or `None` (test skipped) when no adapter exists and `CI` is unset.
fn headless() -> Option<HeadlessRenderer> {
    match HeadlessRenderer::new() {
        Ok(r) => Some(r),
        Err(RenderError::NoAdapter(why)) if std::env::var_os("CI").is_none() => {
            eprintln!("SKIPPED: no GPU adapter ({why}); set CI=1 to make this a failure");
            None
        }
        Err(e) => panic!("no renderer: {e}"),
    }
}

/// Torus about +Y: `n` segments around, `m` around the tube.
fn torus(n: usize, m: usize) -> Mesh {
    let (big, small) = (1.0f32, 0.4f32);
    let mut positions = Vec::new();
    for i in 0..n {
        let u = i as f32 / n as f32 * std::f32::consts::TAU;
        for j in 0..m {
            let v = j as f32 / m as f32 * std::f32::consts::TAU;
            let r = big + small * v.cos();
            positions.push(Vec3::new(r * u.cos(), small * v.sin(), r * u.sin()));
        }
    }
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let a = (i * m + j) as u32;
            let b = (((i + 1) % n) * m + j) as u32;
            let c = (((i + 1) % n) * m + (j + 1) % m) as u32;
            let d = (i * m + (j + 1) % m) as u32;
            triangles.push([a, d, c]);
            triangles.push([a, c, b]);
        }
    }
    Mesh::from_triangles(positions, &triangles)
        .expect("torus builds")
        .0
}

/// An open grid in z = 0 over [−1, 1]² with the centre cell pairs removed: an outer boundary
/// and a hole, both drawn blue. With `uvs`, corner UVs span [0, 1]².
fn grid_with_hole(k: usize, uvs: bool, hole: bool) -> Mesh {
    let mut positions = Vec::new();
    for y in 0..=k {
        for x in 0..=k {
            positions.push(Vec3::new(
                2.0 * x as f32 / k as f32 - 1.0,
                2.0 * y as f32 / k as f32 - 1.0,
                0.0,
            ));
        }
    }
    let mut triangles = Vec::new();
    let mut corner_uvs = Vec::new();
    let uv = |i: u32| {
        let (x, y) = (i as usize % (k + 1), i as usize / (k + 1));
        Vec2::new(x as f32 / k as f32, y as f32 / k as f32)
    };
    let centre = k / 2;
    for y in 0..k {
        for x in 0..k {
            if hole && (centre - 1..=centre).contains(&x) && (centre - 1..=centre).contains(&y) {
                continue;
            }
            let a = (y * (k + 1) + x) as u32;
            let (b, c, d) = (a + 1, a + 1 + (k + 1) as u32, a + (k + 1) as u32);
            for t in [[a, b, c], [a, c, d]] {
                corner_uvs.extend(t.map(uv));
                triangles.push(t);
            }
        }
    }
    Mesh::from_triangles_with_uvs(positions, &triangles, uvs.then_some(corner_uvs))
        .expect("grid builds")
        .0
}

fn scene_of(mesh: Mesh, options: DisplayOptions) -> Scene {
    Scene {
        models: vec![Model::new("test", Arc::new(mesh))],
        selected: None,
        options,
    }
}

fn fitted(scene: &Scene, azimuth: f32, elevation: f32) -> OrbitCamera {
    let mut camera = OrbitCamera {
        azimuth,
        elevation,
        ..OrbitCamera::default()
    };
    camera.fit(scene.bounding_box().expect("scene is not empty"));
    camera
}

fn to_f32(p: &Rgba<u8>) -> [f32; 3] {
    [
        p[0] as f32 / 255.0,
        p[1] as f32 / 255.0,
        p[2] as f32 / 255.0,
    ]
}

/// Whether `p` is `colour` under some lighting (a scale in [0.2, 1.1]) within `tolerance`.
fn is_lit(p: [f32; 3], colour: [f32; 3], tolerance: f32) -> bool {
    let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let s = dot(p, colour) / dot(colour, colour);
    let residual = (0..3)
        .map(|i| (p[i] - s * colour[i]).abs())
        .fold(0.0, f32::max);
    (0.2..=1.1).contains(&s) && residual < tolerance
}

fn near(p: [f32; 3], colour: [f32; 3], tolerance: f32) -> bool {
    (0..3).all(|i| (p[i] - colour[i]).abs() <= tolerance)
}

fn share(image: &RgbaImage, mut test: impl FnMut([f32; 3]) -> bool) -> f64 {
    let n = image.pixels().filter(|p| test(to_f32(p))).count();
    n as f64 / (image.width() * image.height()) as f64
}

fn background_at_corners(image: &RgbaImage, inverted: bool) {
    let bg = Theme::new(inverted).background;
    let (w, h) = (image.width() - 1, image.height() - 1);
    for (x, y) in [(0, 0), (w, 0), (0, h), (w, h)] {
        let p = to_f32(image.get_pixel(x, y));
        assert!(
            near(p, bg, 2.0 / 255.0),
            "corner ({x}, {y}) is {p:?}, not the background {bg:?}"
        );
    }
}

/// Compares with `tests/reference/<name>.png`: a pixel differs when a channel is off by more
/// than 40/255 (software rasterisers and MSAA differ along edges), and at most 1% may differ.
fn check_reference(name: &str, actual: &RgbaImage) {
    let reference = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference")
        .join(format!("{name}.png"));
    if std::env::var_os("UPDATE_REFERENCES").is_some() || !reference.exists() {
        let existed = reference.exists();
        std::fs::create_dir_all(reference.parent().expect("has a parent"))
            .expect("reference folder");
        actual.save(&reference).expect("reference written");
        if !existed {
            panic!(
                "reference {} was missing and has been written: look at it, then commit it",
                reference.display()
            );
        }
        return;
    }
    let expected = image::open(&reference)
        .expect("reference readable")
        .to_rgba8();
    let out = workspace().join("target/render-test-output");
    let fail = |why: String, diff: Option<RgbaImage>| -> ! {
        std::fs::create_dir_all(&out).expect("output folder");
        let actual_path = out.join(format!("{name}-actual.png"));
        actual.save(&actual_path).expect("actual written");
        if let Some(diff) = diff {
            diff.save(out.join(format!("{name}-diff.png")))
                .expect("diff written");
        }
        panic!("{name}: {why}; actual and diff images in {}", out.display());
    };
    if expected.dimensions() != actual.dimensions() {
        fail(
            format!(
                "size {:?} differs from the reference's {:?}",
                actual.dimensions(),
                expected.dimensions()
            ),
            None,
        );
    }
    let mut diff = RgbaImage::new(actual.width(), actual.height());
    let mut differing = 0usize;
    for ((a, e), d) in actual
        .pixels()
        .zip(expected.pixels())
        .zip(diff.pixels_mut())
    {
        let delta = (0..3).map(|i| a[i].abs_diff(e[i])).max().unwrap_or(0);
        if delta > 40 {
            differing += 1;
            *d = Rgba([255, 0, 255, 255]);
        } else {
            *d = Rgba([delta * 4, delta * 4, delta * 4, 255]);
        }
    }
    let fraction = differing as f64 / (actual.width() * actual.height()) as f64;
    if fraction > 0.01 {
        fail(
            format!(
                "{:.2}% of pixels differ from the reference (allowed 1%)",
                100.0 * fraction
            ),
            Some(diff),
        );
    }
}

#[test]
fn every_shader_parses_and_validates() {
    let folder = workspace().join("shaders");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&folder).expect("shaders folder") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            let text = std::fs::read_to_string(&path).expect("shader readable");
            if path.file_name().is_some_and(|n| n == "common.wgsl") {
                assert_eq!(
                    text,
                    meshseg::render::SHADER_PRELUDE,
                    "common.wgsl is the prelude"
                );
                continue;
            }
            // Each pipeline is validated as the renderer compiles it: behind the prelude.
            let source = meshseg::render::shader_source(&text);
            let module = naga::front::wgsl::parse_str(&source)
                .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
            // Only the shaders that enable an extension get its capability (the renderer
            // uses them only where the device has the matching feature).
            let capabilities = if source.contains("enable primitive_index;") {
                naga::valid::Capabilities::PRIMITIVE_INDEX
            } else {
                naga::valid::Capabilities::empty()
            };
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
                .validate(&module)
                .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
            for stage in ["vs_main", "fs_main"] {
                assert!(
                    module.entry_points.iter().any(|e| e.name == stage),
                    "{}: no {stage}",
                    path.display()
                );
            }
            names.push(
                path.file_name()
                    .expect("file")
                    .to_string_lossy()
                    .into_owned(),
            );
        }
    }
    names.sort();
    let mut compiled: Vec<String> = meshseg::render::SHADERS
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    compiled.sort();
    assert_eq!(
        names, compiled,
        "every shader file is compiled by the renderer and no other"
    );
    for (name, text) in meshseg::render::SHADERS {
        assert_eq!(
            std::fs::read_to_string(folder.join(name)).expect("readable"),
            text,
            "{name} is the file's text"
        );
    }
}

fn two_patch_torus() -> Scene {
    let mut scene = scene_of(torus(64, 24), DisplayOptions::default());
    let model = &mut scene.models[0];
    let labels = (0..model.mesh().num_faces())
        .map(|f| {
            Some(if model.mesh().face_centroid(FaceId::new(f)).x < 0.0 {
                0
            } else {
                3
            })
        })
        .collect();
    model.set_labels(labels).expect("one label a face");
    scene
}

#[test]
fn two_patches_cover_their_share_and_no_grey() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let scene = two_patch_torus();
    let camera = fitted(&scene, 0.0, 0.6);
    let image = renderer.render(&scene, &camera, W, H).expect("renders");
    check_reference("torus_two_patches", &image);
    background_at_corners(&image, false);
    let colours = scene.models[0].patch_colours();
    let (a, b) = (colours.colour(Some(0)), colours.colour(Some(3)));
    assert_ne!(colours.slot(0), colours.slot(3), "touching patches differ");
    let (sa, sb) = (
        share(&image, |p| is_lit(p, a, 0.05)),
        share(&image, |p| is_lit(p, b, 0.05)),
    );
    // Seen from +Z above, the torus covers about a fifth of the picture, half of it each.
    assert!(
        sa > 0.07 && sb > 0.07 && sa / sb < 1.3 && sb / sa < 1.3,
        "patch shares {sa:.3} and {sb:.3}"
    );
    let grey = share(&image, |p| is_lit(p, slot_colour(None), 0.02) && p[0] > 0.2);
    assert!(grey < 0.001, "grey without fuzzy faces: {grey:.4}");
    // Left half of the picture is x < 0: patch 0.
    let left = to_f32(image.get_pixel(W / 2 - 60, H / 2));
    assert!(is_lit(left, a, 0.05), "left of the torus is {left:?}");
}

#[test]
fn fuzzy_faces_are_grey() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let mut scene = two_patch_torus();
    let model = &mut scene.models[0];
    let mesh = model.mesh().clone();
    for (f, label) in model.labels_mut().iter_mut().enumerate() {
        if mesh.face_centroid(FaceId::new(f)).x.abs() < 0.3 {
            *label = None;
        }
    }
    let camera = fitted(&scene, 0.0, 0.6);
    let image = renderer.render(&scene, &camera, W, H).expect("renders");
    check_reference("torus_fuzzy_band", &image);
    let grey = share(&image, |p| is_lit(p, slot_colour(None), 0.02) && p[0] > 0.2);
    assert!(grey > 0.03, "fuzzy band share {grey:.4}");
}

#[test]
fn boundary_edges_are_blue_and_interior_edges_dark_and_see_through() {
    let Some(mut renderer) = headless() else {
        return;
    };
    // Without anti-aliasing, which blends one-pixel lines with what lies beside them.
    let options = DisplayOptions {
        edges: true,
        antialiasing: false,
        ..DisplayOptions::default()
    };
    let blue = Theme::new(false).colour(Kind::BoundaryEdge);
    let is_blue = |p: [f32; 3]| near(p, blue, 0.12);

    let closed = scene_of(torus(32, 12), options);
    let camera = fitted(&closed, 0.0, 0.6);
    let image = renderer.render(&closed, &camera, W, H).expect("renders");
    check_reference("torus_edges", &image);
    let mut bare = scene_of(torus(32, 12), options);
    bare.options.edges = false;
    let faces = renderer.render(&bare, &camera, W, H).expect("renders");
    // An interior edge darkens the face under it and keeps its colour. Where one line
    // crosses a face (most edge pixels; several meet at a vertex), 60 % of near-black over
    // it leaves about 0.45 of its lightness: the face shows through.
    let (mut ratios, mut covered) = (Vec::new(), 0usize);
    for (p, q) in image.pixels().zip(faces.pixels()) {
        let (p, q) = (to_f32(p), to_f32(q));
        if near(q, Theme::new(false).background, 2.0 / 255.0) {
            continue;
        }
        covered += 1;
        if near(p, q, 3.0 / 255.0) {
            continue;
        }
        let (lp, lq) = (p.iter().sum::<f32>(), q.iter().sum::<f32>());
        assert!(lp < lq, "an edge pixel {p:?} is darker than its face {q:?}");
        ratios.push(lp / lq);
    }
    ratios.sort_by(f32::total_cmp);
    let median = ratios[ratios.len() / 2];
    assert!(
        (0.3..0.8).contains(&median),
        "edge pixels keep {median:.2} of the face"
    );
    let drawn = ratios.len() as f64 / covered as f64;
    assert!(
        drawn > 0.05,
        "interior edges drawn over {drawn:.3} of the torus"
    );
    assert_eq!(
        share(&image, is_blue),
        0.0,
        "a closed torus has no boundary"
    );

    let open = scene_of(grid_with_hole(8, false, true), options);
    let image = renderer
        .render(&open, &fitted(&open, 0.3, 0.5), W, H)
        .expect("renders");
    check_reference("grid_hole_edges", &image);
    background_at_corners(&image, false);
    let blue_share = share(&image, is_blue);
    assert!(blue_share > 0.003, "boundary edges drawn: {blue_share:.4}");
    // The hole's inside shows the background through the mesh.
    let centre = renderer
        .render(&open, &fitted(&open, 0.0, 0.0), W, H)
        .expect("renders");
    assert!(near(
        to_f32(centre.get_pixel(W / 2, H / 2)),
        Theme::new(false).background,
        2.0 / 255.0
    ));
}

/// Hue in degrees of an sRGB colour, or `None` for a grey.
fn hue(p: [f32; 3]) -> Option<f32> {
    let (max, min) = (
        p.iter().copied().fold(0.0, f32::max),
        p.iter().copied().fold(1.0, f32::min),
    );
    let d = max - min;
    if d < 0.04 {
        return None;
    }
    let h = if max == p[0] {
        ((p[1] - p[2]) / d).rem_euclid(6.0)
    } else if max == p[1] {
        (p[2] - p[0]) / d + 2.0
    } else {
        (p[0] - p[1]) / d + 4.0
    };
    Some(60.0 * h)
}

fn hue_gap(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// A 70k-face model with its edges on still shows its patches' colours: where each patch
/// is drawn, the mean colour keeps the patch's palette hue (an opaque bright wireframe would
/// pull it towards the line colour) and most of its lightness.
#[test]
fn a_dense_model_with_edges_on_keeps_its_patch_colours() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let mut scene = scene_of(torus(350, 100), DisplayOptions::default());
    assert_eq!(scene.models[0].mesh().num_faces(), 70_000);
    // Four patches, by quarter of the ring.
    let mesh = scene.models[0].mesh().clone();
    let labels: Vec<Option<u32>> = (0..mesh.num_faces())
        .map(|f| {
            let c = mesh.face_centroid(FaceId::new(f));
            let quarter = (c.z.atan2(c.x) / std::f32::consts::FRAC_PI_2).floor() as i32;
            Some(quarter.rem_euclid(4) as u32)
        })
        .collect();
    scene.models[0]
        .set_labels(labels)
        .expect("one label a face");
    let camera = fitted(&scene, 0.4, 0.9);
    let (w, h) = (512, 512);
    let bare = renderer.render(&scene, &camera, w, h).expect("renders");
    scene.options.edges = true;
    let edged = renderer.render(&scene, &camera, w, h).expect("renders");
    let colours = scene.models[0].patch_colours().clone();
    let palette: Vec<(u32, [f32; 3])> = (0..4)
        .map(|l| (l, colours.colour_bytes(Some(l)).map(|c| c as f32 / 255.0)))
        .collect();
    for (label, colour) in &palette {
        let want = hue(*colour).expect("palette colours are not grey");
        // The patch's pixels: those the edge-less picture shows in its hue.
        let (mut sum, mut sum_bare, mut n) = ([0.0f32; 3], 0.0f32, 0usize);
        for (p, q) in edged.pixels().zip(bare.pixels()) {
            let q = to_f32(q);
            let ours = palette
                .iter()
                .filter_map(|(l, c)| Some((l, hue_gap(hue(q)?, hue(*c)?))))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .is_some_and(|(l, gap)| l == label && gap < 10.0);
            if ours {
                let p = to_f32(p);
                (0..3).for_each(|i| sum[i] += p[i]);
                sum_bare += q.iter().sum::<f32>();
                n += 1;
            }
        }
        assert!(n > 2000, "patch {label} shows ({n} pixels)");
        let mean = sum.map(|c| c / n as f32);
        let got = hue(mean).expect("the patch keeps a colour");
        assert!(
            hue_gap(got, want) < 12.0,
            "patch {label}: mean hue {got:.0}° against its palette's {want:.0}° ({mean:?})"
        );
        let kept = mean.iter().sum::<f32>() * n as f32 / sum_bare;
        assert!(kept > 0.6, "patch {label} keeps {kept:.2} of its lightness");
    }
}

#[test]
fn highlighted_loop_is_wide_and_inverted_theme_is_light() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let mut scene = scene_of(
        grid_with_hole(8, false, true),
        DisplayOptions {
            inverted: true,
            antialiasing: false,
            ..Default::default()
        },
    );
    let loops = scene.models[0].mesh().boundary_loops();
    let hole = loops
        .into_iter()
        .min_by_key(|l| l.len())
        .expect("two loops");
    assert_eq!(hole.len(), 8);
    scene.models[0].highlighted_loop = Some(hole);
    let image = renderer
        .render(&scene, &fitted(&scene, 0.3, 0.5), W, H)
        .expect("renders");
    check_reference("grid_hole_highlight_inverted", &image);
    background_at_corners(&image, true);
    // The loop is a wide line of the theme's loop colour with a border of its border colour:
    // on the inverted theme nearly black inside, white around, on a grey fuzzy grid. The hole
    // of 2/8 of the grid's side seen from 256 px covers about 50 px a side: its loop of
    // 6 px is some 4 × 50 × 6 = 1200 pixels, a share of 0.018, of which the core is a third.
    let theme = Theme::new(true);
    let core = share(&image, |p| {
        near(p, theme.colour(Kind::HighlightedLoop), 0.05)
    });
    let border = share(&image, |p| {
        near(p, theme.colour(Kind::HighlightBorder), 0.05)
    });
    assert!(core > 0.003, "highlighted loop drawn: {core:.4}");
    assert!(border > 0.003, "its border drawn: {border:.4}");
}

#[test]
fn dual_graph_vertices_and_normals_show() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let mut scene = two_patch_torus();
    scene.options = DisplayOptions {
        faces: false,
        dual_graph: true,
        antialiasing: false,
        ..Default::default()
    };
    scene.models[0].representatives = vec![FaceId(0), FaceId(700)];
    let camera = fitted(&scene, 0.0, 0.6);
    let image = renderer.render(&scene, &camera, W, H).expect("renders");
    check_reference("torus_dual_graph", &image);
    let white = share(&image, |p| near(p, [1.0; 3], 0.02));
    // Two 7×7 squares (one may be partly hidden): between 20 and 120 pixels.
    let pixels = white * (W * H) as f64;
    assert!((20.0..=120.0).contains(&pixels), "{pixels} white pixels");
    assert!(
        share(&image, |p| !near(p, Theme::new(false).background, 0.02)) > 0.05,
        "arcs drawn"
    );

    scene.options = DisplayOptions {
        faces: false,
        vertices: true,
        normals: true,
        ..Default::default()
    };
    let image = renderer.render(&scene, &camera, W, H).expect("renders");
    check_reference("torus_vertices_normals", &image);
    let vertex = Theme::new(false).colour(Kind::Vertex);
    assert!(
        share(&image, |p| near(p, vertex, 0.03)) > 0.01,
        "vertex squares drawn"
    );
}

#[test]
fn relabel_writes_only_labels_and_a_move_only_a_uniform() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let mut scene = two_patch_torus();
    let camera = fitted(&scene, 0.0, 0.6);
    let first = renderer.render(&scene, &camera, 64, 64).expect("renders");
    let stats = renderer.renderer().upload_stats();
    assert_eq!(
        (stats.meshes, stats.labels, stats.model_uniforms),
        (1, 1, 1)
    );

    renderer.render(&scene, &camera, 64, 64).expect("renders");
    let stats = renderer.renderer().upload_stats();
    assert_eq!(
        (
            stats.meshes,
            stats.labels,
            stats.model_uniforms,
            stats.layers
        ),
        (0, 0, 0, 0)
    );

    let faces = scene.models[0].mesh().num_faces();
    scene.models[0]
        .set_labels(vec![Some(5); faces])
        .expect("labels");
    let recoloured = renderer.render(&scene, &camera, 64, 64).expect("renders");
    let stats = renderer.renderer().upload_stats();
    assert_eq!(
        (stats.meshes, stats.labels, stats.model_uniforms),
        (0, 1, 0)
    );
    assert!(
        stats.bytes <= 4 * faces as u64 + 1024,
        "{} bytes for a re-colour",
        stats.bytes
    );
    assert_ne!(first, recoloured);

    scene.models[0].transform = Mat4::from_translation(Vec3::new(0.2, 0.0, 0.0));
    renderer.render(&scene, &camera, 64, 64).expect("renders");
    let stats = renderer.renderer().upload_stats();
    assert_eq!(
        (stats.meshes, stats.labels, stats.model_uniforms),
        (0, 0, 1)
    );
    assert!(stats.bytes < 1024);
}

#[test]
fn a_frame_that_draws_what_the_last_did_is_reported_unchanged() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let mut scene = two_patch_torus();
    let mut camera = fitted(&scene, 0.0, 0.6);
    let mut prepared = |scene: &_, camera: &_, size: u32| {
        renderer
            .prepare(scene, camera, size, size)
            .expect("prepares");
        renderer.renderer().changed()
    };
    assert!(prepared(&scene, &camera, 64), "the first frame draws");
    assert!(
        !prepared(&scene, &camera, 64),
        "the same scene again: nothing to draw"
    );
    assert!(prepared(&scene, &camera, 80), "another size");
    assert!(!prepared(&scene, &camera, 80));
    camera.azimuth += 0.1;
    assert!(prepared(&scene, &camera, 80), "the camera turned");
    assert!(!prepared(&scene, &camera, 80));
    let faces = scene.models[0].mesh().num_faces();
    scene.models[0]
        .set_labels(vec![Some(3); faces])
        .expect("labels");
    assert!(prepared(&scene, &camera, 80), "new labels");
    scene.options.edges = !scene.options.edges;
    assert!(prepared(&scene, &camera, 80), "edges toggled");
    scene.models[0].visible = false;
    assert!(prepared(&scene, &camera, 80), "the model hidden");
    assert!(!prepared(&scene, &camera, 80));
}

#[test]
fn texture_and_selection() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let mut scene = scene_of(
        grid_with_hole(4, true, false),
        DisplayOptions {
            texture: true,
            ..Default::default()
        },
    );
    // Quadrants: top left red, bottom right blue, the others white (image row 0 is v = 1).
    // Large enough that linear filtering only blends along the quadrant borders.
    let texture = RgbaImage::from_fn(64, 64, |x, y| match (x < 32, y < 32) {
        (true, true) => Rgba([255, 0, 0, 255]),
        (false, false) => Rgba([0, 0, 255, 255]),
        _ => Rgba([255, 255, 255, 255]),
    });
    scene.models[0].set_texture(Some(Arc::new(texture)));
    let camera = fitted(&scene, 0.0, 0.0);
    let image = renderer.render(&scene, &camera, W, H).expect("renders");
    check_reference("grid_texture", &image);
    // Facing the camera: the top-left quarter samples red, the bottom-right blue.
    let top_left = to_f32(image.get_pixel(W / 2 - 40, H / 2 - 40));
    let bottom_right = to_f32(image.get_pixel(W / 2 + 40, H / 2 + 40));
    assert!(
        is_lit(top_left, [1.0, 0.0, 0.0], 0.1),
        "top left {top_left:?}"
    );
    assert!(
        is_lit(bottom_right, [0.0, 0.0, 1.0], 0.1),
        "bottom right {bottom_right:?}"
    );

    // A lone model is not singled out: selected or not, it looks the same.
    scene.options.texture = false;
    scene.options.antialiasing = false;
    scene.selected = Some(0);
    let selected = renderer.render(&scene, &camera, W, H).expect("renders");
    scene.selected = None;
    let plain = renderer.render(&scene, &camera, W, H).expect("renders");
    let centre = |i: &RgbaImage| to_f32(i.get_pixel(W / 2 + 10, H / 2 + 10));
    assert!(is_lit(centre(&plain), slot_colour(None), 0.02));
    assert_eq!(selected, plain, "a lone model is not highlighted");

    // Of two models, the selected one gets an outline of the selection colour outside its
    // silhouette, and its faces keep their colour (no tint).
    let mut other = scene.models[0].clone();
    other.transform = Mat4::from_translation(Vec3::new(2.5, 0.0, 0.0));
    scene.models.push(other);
    let camera = fitted(&scene, 0.0, 0.0);
    let orange = Theme::new(false).colour(Kind::Selection);
    let is_outline = |p: [f32; 3]| near(p, orange, 0.05);
    scene.selected = None;
    let neither = renderer.render(&scene, &camera, W, H).expect("renders");
    scene.selected = Some(0);
    let first = renderer.render(&scene, &camera, W, H).expect("renders");
    assert_eq!(share(&neither, is_outline), 0.0);
    // The first grid spans about 256 × 2/4.5 ≈ 114 px; a 3 px outline around it is some
    // 4 × 114 × 3 ≈ 1400 pixels, a share of about 0.02.
    let outline = share(&first, is_outline);
    assert!(outline > 0.008, "outline share {outline:.4}");
    // The outline lies behind the faces: every grey face pixel stays grey.
    let grey = |i: &RgbaImage| share(i, |p| is_lit(p, slot_colour(None), 0.02) && p[0] > 0.2);
    let (g_first, g_neither) = (grey(&first), grey(&neither));
    assert!(g_neither > 0.1, "both grids show: {g_neither:.3}");
    assert!(
        (g_first - g_neither).abs() < 0.002,
        "no tint: grey share {g_first:.4} selected, {g_neither:.4} not"
    );
}

#[test]
fn genus4_asset_renders() {
    let path = workspace().join("assets/genus4.obj");
    if !path.exists() {
        eprintln!("SKIPPED: {} not generated yet", path.display());
        return;
    }
    let Some(mut renderer) = headless() else {
        return;
    };
    let soup = halfedge::io::read(&path).expect("genus-4 asset reads");
    let (mesh, _) = Mesh::from_soup(&soup).expect("genus-4 mesh builds");
    assert_eq!(mesh.genus(), Some(4));
    let mut scene = scene_of(mesh, DisplayOptions::default());
    let mesh = scene.models[0].mesh().clone();
    let labels = (0..mesh.num_faces())
        .map(|f| {
            Some(if mesh.face_centroid(FaceId::new(f)).x < 0.0 {
                1
            } else {
                4
            })
        })
        .collect();
    scene.models[0].set_labels(labels).expect("labels");
    // Straight through the holes: the centre row crosses four islands of background inside
    // the slab's silhouette.
    let image = renderer
        .render(&scene, &fitted(&scene, 0.0, 0.0), W, H)
        .expect("renders");
    check_reference("genus4", &image);
    background_at_corners(&image, false);
    let background = Theme::new(false).background;
    let row: Vec<bool> = (0..W)
        .map(|x| near(to_f32(image.get_pixel(x, H / 2)), background, 0.02))
        .collect();
    let first = row.iter().position(|b| !b).expect("slab on the centre row");
    let last = row
        .iter()
        .rposition(|b| !b)
        .expect("slab on the centre row");
    let islands = row[first..=last]
        .windows(2)
        .filter(|w| !w[0] && w[1])
        .count();
    assert_eq!(islands, 4, "background islands on the centre row");
}

#[test]
fn a_mesh_beyond_the_device_buffer_limit_is_an_error_not_a_crash() {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = match meshseg::render::request_adapter(&instance) {
        Ok(a) => a,
        Err(e) if std::env::var_os("CI").is_none() => {
            return eprintln!("SKIPPED: no GPU adapter ({e}); set CI=1 to make this a failure");
        }
        Err(e) => panic!("no GPU adapter in CI: {e}"),
    };
    // A device that allows 64 KiB buffers stands in for a mesh beyond a real GPU's limit.
    let mut descriptor = meshseg::render::device_descriptor(&adapter);
    descriptor.required_limits.max_buffer_size = 64 * 1024;
    let (device, queue) =
        pollster::block_on(adapter.request_device(&descriptor)).expect("a device");
    device.on_uncaptured_error(Arc::new(|e| panic!("wgpu validation error: {e}")));
    let mut renderer = meshseg::render::Renderer::new(&device, meshseg::render::HEADLESS_FORMAT, 1);

    let big = scene_of(torus(128, 64), DisplayOptions::default());
    let camera = fitted(&big, 0.0, 0.6);
    for _ in 0..2 {
        match renderer.prepare(&device, &queue, &big, &camera, [64, 64]) {
            Err(RenderError::TooLarge {
                model,
                bytes,
                limit,
                ..
            }) => {
                assert_eq!(model, big.models[0].name);
                assert!(bytes > limit && limit == 64 * 1024, "{bytes} > {limit}");
            }
            other => panic!("expected TooLarge, got {other:?}"),
        }
    }
    let message = renderer
        .prepare(&device, &queue, &big, &camera, [64, 64])
        .expect_err("still too large")
        .to_string();
    assert!(message.contains("too large to draw"), "{message}");

    // The same renderer still draws what fits.
    let small = scene_of(torus(8, 6), DisplayOptions::default());
    renderer
        .prepare(&device, &queue, &small, &fitted(&small, 0.0, 0.6), [64, 64])
        .expect("a small mesh fits");
}

/// Which of `colours` (palette colours, then grey) the pixel `p` shows lit, `None` for the
/// background or a pixel none explains.
fn class_of(p: [f32; 3], colours: &[[f32; 3]]) -> Option<usize> {
    colours.iter().position(|&c| is_lit(p, c, 0.06))
}

#[test]
fn the_level_of_detail_covers_the_full_frame_and_shows_its_colours() {
    let Some(mut renderer) = headless() else {
        return;
    };
    // 120,000 faces in three sectors about +Y, with a fuzzy band between two of them.
    let mut scene = scene_of(torus(400, 150), DisplayOptions::default());
    let faces = scene.models[0].mesh().num_faces();
    let policy = LodPolicy {
        min_faces: 50_000,
        target_faces: 20_000,
    };
    let target = policy
        .target_for(faces)
        .expect("above the lowered threshold");
    let model = &mut scene.models[0];
    let labels = (0..faces)
        .map(|f| {
            let c = model.mesh().face_centroid(FaceId::new(f));
            let turn = (c.z.atan2(c.x) / std::f32::consts::TAU).rem_euclid(1.0);
            match turn {
                t if t < 0.3 => Some(0),
                t if t < 0.36 => None,
                t if t < 0.7 => Some(1),
                _ => Some(2),
            }
        })
        .collect();
    model.set_labels(labels).expect("one label a face");
    let lod = Lod::build(model.mesh(), target).expect("simplifies");
    assert!(
        lod.mesh().num_faces() <= target,
        "{}",
        lod.mesh().num_faces()
    );
    assert!(model.set_lod(Some(Arc::new(lod))));

    let camera = fitted(&scene, 0.3, 0.7);
    let full = renderer.render(&scene, &camera, W, H).expect("renders");
    assert!(!renderer.renderer().drew_level_of_detail());
    renderer.renderer_mut().set_level_of_detail(true);
    let coarse = renderer.render(&scene, &camera, W, H).expect("renders");
    assert!(renderer.renderer().drew_level_of_detail());

    let bg = Theme::new(false).background;
    let covered = |image: &RgbaImage, x, y| !near(to_f32(image.get_pixel(x, y)), bg, 2.0 / 255.0);
    let patches = scene.models[0].patch_colours();
    let colours = [
        patches.colour(Some(0)),
        patches.colour(Some(1)),
        patches.colour(Some(2)),
        slot_colour(None),
    ];
    let (mut silhouette, mut both, mut agree, mut area) = (0, 0, 0, 0);
    let mut shares = [[0usize; 4]; 2];
    for y in 0..H {
        for x in 0..W {
            let (a, b) = (covered(&full, x, y), covered(&coarse, x, y));
            area += a as usize;
            silhouette += (a != b) as usize;
            if a && b {
                both += 1;
                let ca = class_of(to_f32(full.get_pixel(x, y)), &colours);
                let cb = class_of(to_f32(coarse.get_pixel(x, y)), &colours);
                agree += (ca == cb) as usize;
                for (image, c) in [(0, ca), (1, cb)] {
                    if let Some(c) = c {
                        shares[image][c] += 1;
                    }
                }
            }
        }
    }
    println!(
        "LOD: silhouettes differ at {silhouette} of {area} pixels, colours agree at {agree} of {both}, shares {shares:?}"
    );
    // The torus covers about a fifth of the picture; the LOD's outline may differ along it by
    // a pixel here and there.
    assert!(area > 8000, "the torus covers {area} pixels");
    assert!(
        (silhouette as f64) < 0.015 * area as f64,
        "silhouettes differ at {silhouette} of {area} pixels"
    );
    assert!(
        agree as f64 > 0.97 * both as f64,
        "colours agree at {agree} of {both} pixels"
    );
    for c in 0..4 {
        let (a, b) = (shares[0][c] as f64, shares[1][c] as f64);
        assert!(
            a > 100.0,
            "colour {c} shows at {a} pixels of the full frame"
        );
        assert!(
            (a - b).abs() < 0.05 * a,
            "colour {c}: {a} pixels in the full frame, {b} in the LOD's"
        );
    }
}

/// Colours of the faces' own (what Display ▸ Thickness gives) are drawn instead of the
/// patches', lit as they are, on the full mesh and on its level of detail; taken away, the
/// patches come back.
#[test]
fn own_face_colours_replace_the_patches_on_the_mesh_and_its_level_of_detail() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let mut scene = two_patch_torus();
    let camera = fitted(&scene, 0.0, 0.6);
    let patches = renderer.render(&scene, &camera, W, H).expect("renders");
    // The two ends of the thickness ramp, split the other way than the patches (by y, not x).
    let (thin, thick) = (THICKNESS_RAMP[0], THICKNESS_RAMP[4]);
    let unit = |c: [u8; 3]| c.map(|v| v as f32 / 255.0);
    let model = &mut scene.models[0];
    let colours: Arc<[[u8; 3]]> = (0..model.mesh().num_faces())
        .map(|f| {
            let c = model.mesh().face_centroid(FaceId::new(f));
            if c.z < 0.0 { thin } else { thick }
        })
        .collect();
    model.set_face_colours(Some(colours)).expect("one a face");
    let lod = Lod::build(model.mesh(), 600).expect("simplifies");
    assert!(model.set_lod(Some(Arc::new(lod))));
    let own = renderer.render(&scene, &camera, W, H).expect("renders");
    // Seen from above and in front, -z is the far side of the ring, +z the near side.
    let (top, bottom) = (
        to_f32(own.get_pixel(W / 2, H / 2 - 30)),
        to_f32(own.get_pixel(W / 2, H / 2 + 35)),
    );
    assert!(is_lit(top, unit(thin), 0.05), "top {top:?}");
    assert!(is_lit(bottom, unit(thick), 0.05), "bottom {bottom:?}");
    let patch = scene.models[0].patch_colours().colour(Some(0));
    let left = share(&own, |p| is_lit(p, patch, 0.05));
    assert!(left < 0.001, "patch colour still shows at {left:.4}");
    let thin_share = share(&own, |p| is_lit(p, unit(thin), 0.05));
    let thick_share = share(&own, |p| is_lit(p, unit(thick), 0.05));
    assert!(
        thin_share > 0.05 && thick_share > 0.05,
        "{thin_share:.3} {thick_share:.3}"
    );

    renderer.renderer_mut().set_level_of_detail(true);
    let coarse = renderer.render(&scene, &camera, W, H).expect("renders");
    assert!(renderer.renderer().drew_level_of_detail());
    let coarse_thin = share(&coarse, |p| is_lit(p, unit(thin), 0.05));
    assert!(
        (coarse_thin - thin_share).abs() < 0.1 * thin_share,
        "the LOD shows the thin colour at {coarse_thin:.3}, the mesh at {thin_share:.3}"
    );
    renderer.renderer_mut().set_level_of_detail(false);

    scene.models[0].set_face_colours(None).expect("off");
    let back = renderer.render(&scene, &camera, W, H).expect("renders");
    let differ = (back.pixels().zip(patches.pixels()))
        .filter(|(a, b)| {
            to_f32(a)
                .iter()
                .zip(to_f32(b))
                .any(|(x, y)| (x - y).abs() > 0.02)
        })
        .count();
    assert!(
        differ < 50,
        "{differ} pixels differ from the patches' picture"
    );
}

/// `segment --png` where no Wayland display can exist (no `XDG_RUNTIME_DIR`: batch nodes,
/// containers, ssh) prints no `error:` line: nothing failed, and a cluster's log must not say
/// so. Where the machine has no adapter at all it says so once, clearly.
#[test]
fn a_png_without_a_runtime_folder_prints_no_false_error() {
    if headless().is_none() {
        return;
    }
    let dir = meshseg_tests::Scratch::new("render-no-runtime-dir");
    let out = std::process::Command::new(meshseg_tests::segment_binary!())
        .arg(workspace().join("assets/table.obj"))
        .args(["--png", "--out"])
        .arg(dir.path())
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .expect("the segment binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "segment failed: {stderr}");
    assert!(
        !stderr.lines().any(|l| l.to_lowercase().contains("error")),
        "no error line: {stderr}"
    );
    assert!(dir.path().join("table.png").is_file(), "the PNG is written");

    // No adapter (no Vulkan driver to load): one message that says what is missing. (This
    // package's build of `segment` also has wgpu's GL backend, which egui_kittest turns on:
    // `WGPU_BACKEND` keeps it to the product's Vulkan.)
    let out = std::process::Command::new(meshseg_tests::segment_binary!())
        .arg(workspace().join("assets/table.obj"))
        .args(["--png", "--out"])
        .arg(dir.path().join("none"))
        .env("VK_ICD_FILENAMES", dir.path().join("no-such-driver.json"))
        .env("VK_DRIVER_FILES", dir.path().join("no-such-driver.json"))
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .expect("the segment binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "no PNG without an adapter");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.contains("adapter")).collect();
    assert_eq!(
        errors.len(),
        1,
        "one message names the missing adapter: {stderr}"
    );
}

/// The table moved by 1e7 on every axis (written with nine decimals, as a georeferenced
/// file would be) renders the picture of the table at the origin: the renderer draws the
/// offsets from the mesh's f64 origin, so the camera, the depth and the lighting see the
/// same model.
#[test]
fn a_model_far_from_the_origin_renders_as_at_the_origin() {
    let Some(mut renderer) = headless() else {
        return;
    };
    let clean = halfedge::io::read(&workspace().join("assets/table.obj")).expect("table reads");
    let mut text = String::new();
    for p in &clean.positions {
        let q = p.as_dvec3() + glam::DVec3::splat(1e7);
        text += &format!("v {:.9} {:.9} {:.9}\n", q.x, q.y, q.z);
    }
    for f in 0..clean.num_polygons() {
        let corners: Vec<String> = clean
            .polygon(f)
            .iter()
            .map(|v| (v + 1).to_string())
            .collect();
        text += &format!("f {}\n", corners.join(" "));
    }
    let moved = halfedge::io::read_bytes(
        text.as_bytes(),
        halfedge::io::Format::Obj,
        Path::new("moved.obj"),
    )
    .expect("moved table reads");
    assert!(moved.origin.min_element() > 9.9e6);
    let mut picture = |soup: &halfedge::PolygonSoup| {
        let (mesh, _) = Mesh::from_soup(soup).expect("builds");
        let scene = scene_of(mesh, DisplayOptions::default());
        renderer
            .render(&scene, &fitted(&scene, 0.6, 0.4), W, H)
            .expect("renders")
    };
    let (want, got) = (picture(&clean), picture(&moved));
    let background = Theme::new(false).background;
    assert!(
        share(&want, |p| !near(p, background, 0.02)) > 0.05,
        "the table shows"
    );
    // The same picture up to the rasteriser's rounding of slightly different offsets.
    let mut off = 0usize;
    for (a, b) in want.pixels().zip(got.pixels()) {
        let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
        assert!(d <= 64, "a pixel differs by {d}");
        off += usize::from(d > 2);
    }
    assert!(
        off as f64 <= 0.002 * f64::from(W * H),
        "{off} pixels differ by more than 2 levels"
    );
}
