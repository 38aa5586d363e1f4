//! A generated 1,000,000-triangle mesh at 1280×720 with [`HeadlessRenderer`]: upload time and
//! per-frame time, faces only and with edges, for the configuration the product uses by
//! default and, in the same run, the old one (de-indexed, 4× MSAA) as the baseline, plus the
//! two in between (which of indexing and sample count buys what). Target: under 0.5 s a frame
//! on lavapipe. Each configuration's faces are also drawn with anti-aliasing on (multisampled
//! renderers resolve; single-sampled ones add the post-process pass), beside the same frames
//! without it, and the ratio printed. Last, the frame the window draws while the view moves
//! (faces, no anti-aliasing) with the mesh's level of detail ([`Lod`], simplified to
//! [`LodPolicy::default`]'s size), beside the full mesh's frame in the same run, with the
//! simplification's time. `RENDER_BENCH_FRAMES` sets the frames a measurement (default 5);
//! `RENDER_BENCH_LOD_ONLY` set runs the level of detail's comparison alone.

use std::sync::Arc;
use std::time::Instant;

use glam::Vec3;
use halfedge::Mesh;
use meshseg::render::{
    DisplayOptions, HeadlessOptions, HeadlessRenderer, Lod, LodPolicy, Model, OrbitCamera, Scene,
};

/// A torus of `2 n m` triangles, labelled in 8 sectors.
fn torus(n: usize, m: usize) -> Mesh {
    let mut positions = Vec::with_capacity(n * m);
    for i in 0..n {
        let u = i as f32 / n as f32 * std::f32::consts::TAU;
        for j in 0..m {
            let v = j as f32 / m as f32 * std::f32::consts::TAU;
            let r = 1.0 + 0.4 * v.cos();
            positions.push(Vec3::new(r * u.cos(), 0.4 * v.sin(), r * u.sin()));
        }
    }
    let mut triangles = Vec::with_capacity(2 * n * m);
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

/// Per-frame seconds (without read-back) of faces only and faces + edges (both without
/// anti-aliasing), and of faces with it, after printing the upload and the per-frame figures.
fn measure(
    name: &str,
    options: HeadlessOptions,
    scene: &mut Scene,
    camera: &mut OrbitCamera,
    frames: usize,
    read_back: bool,
) -> Option<[f64; 3]> {
    let (width, height) = (1280, 720);
    let mut renderer = match HeadlessRenderer::with_options(options) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("no renderer: {e}");
            return None;
        }
    };
    println!(
        "{name}: {}× MSAA, {} (adapter {:?}, {:?})",
        renderer.renderer().sample_count(),
        if renderer.renderer().indexed() {
            "indexed"
        } else {
            "de-indexed"
        },
        renderer.adapter_info().name,
        renderer.adapter_info().device_type,
    );
    let plain = DisplayOptions {
        antialiasing: false,
        ..DisplayOptions::default()
    };
    let mut result = [0.0; 3];
    for (slot, (layer, display)) in [
        ("faces", plain),
        (
            "faces+edges",
            DisplayOptions {
                edges: true,
                ..plain
            },
        ),
        (
            "faces, anti-aliased",
            DisplayOptions {
                antialiasing: true,
                ..plain
            },
        ),
    ]
    .into_iter()
    .enumerate()
    {
        scene.options = display;
        let t = Instant::now();
        renderer
            .prepare(scene, camera, width, height)
            .expect("prepare");
        renderer.draw(width, height).expect("first frame");
        println!(
            "  [{layer}] upload + first frame: {:.3} s",
            t.elapsed().as_secs_f64()
        );

        let t = Instant::now();
        for i in 0..frames {
            camera.orbit(0.05 * i as f32, 0.0);
            renderer
                .prepare(scene, camera, width, height)
                .expect("prepare");
            renderer.draw(width, height).expect("frame");
        }
        result[slot] = t.elapsed().as_secs_f64() / frames as f64;
        println!("  [{layer}] frame without read-back: {:.3} s", result[slot]);

        if read_back {
            let t = Instant::now();
            for _ in 0..frames {
                camera.orbit(0.05, 0.0);
                renderer
                    .render(scene, camera, width, height)
                    .expect("frame");
            }
            println!(
                "  [{layer}] frame with read-back: {:.3} s",
                t.elapsed().as_secs_f64() / frames as f64
            );
        }
    }

    if read_back {
        // A re-colour writes only the label buffer.
        scene.options = plain;
        let faces = scene.models[0].mesh().num_faces();
        let old = scene.models[0].labels().to_vec();
        scene.models[0]
            .set_labels((0..faces).map(|f| Some((f % 16) as u32)).collect())
            .expect("labels");
        let t = Instant::now();
        renderer
            .prepare(scene, camera, width, height)
            .expect("prepare");
        renderer.draw(width, height).expect("frame");
        println!(
            "  re-colour + frame: {:.3} s ({} bytes written)",
            t.elapsed().as_secs_f64(),
            renderer.renderer().upload_stats().bytes
        );
        scene.models[0].set_labels(old).expect("labels");
    }
    Some(result)
}

/// Seconds a frame of `scene` (faces, no anti-aliasing) drawn with the renderer's level of
/// detail on or off, over `frames` orbiting frames.
fn frame_time(
    renderer: &mut HeadlessRenderer,
    scene: &Scene,
    camera: &mut OrbitCamera,
    frames: usize,
    lod: bool,
) -> f64 {
    let (width, height) = (1280, 720);
    renderer.renderer_mut().set_level_of_detail(lod);
    renderer
        .prepare(scene, camera, width, height)
        .expect("prepare");
    renderer.draw(width, height).expect("first frame");
    assert_eq!(renderer.renderer().drew_level_of_detail(), lod);
    let t = Instant::now();
    for _ in 0..frames {
        camera.orbit(0.05, 0.0);
        renderer
            .prepare(scene, camera, width, height)
            .expect("prepare");
        renderer.draw(width, height).expect("frame");
    }
    t.elapsed().as_secs_f64() / frames as f64
}

/// The moving view's frame with the level of detail against the full mesh's, run beside it.
fn measure_lod(scene: &mut Scene, fitted: OrbitCamera, frames: usize) {
    let target = LodPolicy::default().target_faces;
    let t = Instant::now();
    let lod = match Lod::build(scene.models[0].mesh(), target) {
        Ok(lod) => lod,
        Err(e) => {
            eprintln!("no level of detail: {e}");
            return;
        }
    };
    println!(
        "\nlevel of detail: {} faces, simplified in {:.2} s",
        lod.mesh().num_faces(),
        t.elapsed().as_secs_f64()
    );
    scene.models[0].set_lod(Some(Arc::new(lod)));
    scene.options = DisplayOptions {
        antialiasing: false,
        ..DisplayOptions::default()
    };
    let Ok(mut renderer) = HeadlessRenderer::new() else {
        return;
    };
    let (mut full_camera, mut lod_camera) = (fitted, fitted);
    // Alternating, so that both see the machine alike.
    let (mut full, mut coarse) = (0.0, 0.0);
    for _ in 0..2 {
        full += frame_time(&mut renderer, scene, &mut full_camera, frames, false) / 2.0;
        coarse += frame_time(&mut renderer, scene, &mut lod_camera, frames, true) / 2.0;
    }
    println!(
        "moving view at 1280x720, faces, no anti-aliasing (full mesh | level of detail):\n  \
         {full:.3} s | {coarse:.3} s   ({:.1} | {:.1} frames/s, {:.1}x faster)",
        1.0 / full,
        1.0 / coarse,
        full / coarse
    );
}

fn main() {
    let frames = std::env::var("RENDER_BENCH_FRAMES")
        .ok()
        .and_then(|f| f.parse().ok())
        .unwrap_or(5);
    let t = Instant::now();
    let mesh = torus(1000, 500);
    println!(
        "mesh: {} triangles, built in {:.2} s",
        mesh.num_faces(),
        t.elapsed().as_secs_f64()
    );
    let mut model = Model::new("torus", Arc::new(mesh));
    let labels = (0..model.mesh().num_faces())
        .map(|f| Some((f * 8 / model.mesh().num_faces()) as u32))
        .collect();
    model.set_labels(labels).expect("one label a face");
    let mut scene = Scene {
        models: vec![model],
        selected: None,
        options: DisplayOptions::default(),
    };
    let fitted = {
        let mut camera = OrbitCamera::default();
        camera.fit(scene.bounding_box().expect("not empty"));
        camera
    };

    if std::env::var_os("RENDER_BENCH_LOD_ONLY").is_some() {
        return measure_lod(&mut scene, fitted, frames);
    }
    let mut run = |name, options, read_back| {
        // Every configuration sees the same views.
        let mut camera = fitted;
        measure(name, options, &mut scene, &mut camera, frames, read_back)
    };
    let Some(product) = run("default", HeadlessOptions::default(), true) else {
        return;
    };
    let Some(baseline) = run("baseline (old)", HeadlessOptions::legacy(), true) else {
        return;
    };
    let variants = [
        (
            "de-indexed, 1x",
            HeadlessOptions {
                sample_count: Some(1),
                indexed: false,
            },
        ),
        (
            "indexed, 4x",
            HeadlessOptions {
                sample_count: Some(4),
                indexed: true,
            },
        ),
    ];
    let mut rows = vec![("default", product), ("baseline (old)", baseline)];
    for (name, options) in variants {
        if let Some(r) = run(name, options, false) {
            rows.push((name, r));
        }
    }

    println!("\nper frame at 1280x720, without read-back (faces | faces+edges):");
    for (name, [faces, edges, _]) in &rows {
        println!(
            "  {name:<16} {faces:.3} s | {edges:.3} s   ({:.1}x | {:.1}x faster than the baseline)",
            baseline[0] / faces,
            baseline[1] / edges
        );
    }
    println!("\nanti-aliasing, faces only (with | without, run beside it):");
    for (name, [faces, _, aa]) in &rows {
        println!(
            "  {name:<16} {aa:.3} s | {faces:.3} s   ({:.2}x the frame time, {:.1} frames/s with it)",
            aa / faces,
            1.0 / aa
        );
    }
    measure_lod(&mut scene, fitted, frames);
}
