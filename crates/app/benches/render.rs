//! A generated 1,000,000-triangle mesh at 1280×720 with [`HeadlessRenderer`]: upload time,
//! and per-frame time with and without read-back. Target: under 0.5 s a frame on lavapipe.

use std::sync::Arc;
use std::time::Instant;

use glam::Vec3;
use halfedge::Mesh;
use meshseg::render::{DisplayOptions, HeadlessRenderer, Model, OrbitCamera, Scene};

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

fn main() {
    let (width, height, frames) = (1280, 720, 5);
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
    let mut camera = OrbitCamera::default();
    camera.fit(scene.bounding_box().expect("not empty"));

    let mut renderer = match HeadlessRenderer::new() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("no renderer: {e}");
            return;
        }
    };
    println!("adapter: {:?}", renderer.adapter_info().name);

    for (name, options) in [
        ("faces", DisplayOptions::default()),
        (
            "faces+edges",
            DisplayOptions {
                edges: true,
                ..DisplayOptions::default()
            },
        ),
    ] {
        scene.options = options;
        let t = Instant::now();
        renderer
            .prepare(&scene, &camera, width, height)
            .expect("prepare");
        renderer.draw(width, height).expect("first frame");
        println!(
            "[{name}] upload + first frame: {:.3} s",
            t.elapsed().as_secs_f64()
        );

        let t = Instant::now();
        for i in 0..frames {
            camera.orbit(0.05 * i as f32, 0.0);
            renderer
                .prepare(&scene, &camera, width, height)
                .expect("prepare");
            renderer.draw(width, height).expect("frame");
        }
        println!(
            "[{name}] frame without read-back: {:.3} s",
            t.elapsed().as_secs_f64() / frames as f64
        );

        let t = Instant::now();
        for _ in 0..frames {
            camera.orbit(0.05, 0.0);
            renderer
                .render(&scene, &camera, width, height)
                .expect("frame");
        }
        println!(
            "[{name}] frame with read-back: {:.3} s",
            t.elapsed().as_secs_f64() / frames as f64
        );
    }

    // A re-colour writes only the label buffer.
    let faces = scene.models[0].mesh().num_faces();
    scene.models[0]
        .set_labels((0..faces).map(|f| Some((f % 16) as u32)).collect())
        .expect("labels");
    let t = Instant::now();
    renderer
        .prepare(&scene, &camera, width, height)
        .expect("prepare");
    renderer.draw(width, height).expect("frame");
    println!(
        "re-colour + frame: {:.3} s ({} bytes written)",
        t.elapsed().as_secs_f64(),
        renderer.renderer().upload_stats().bytes
    );
}
