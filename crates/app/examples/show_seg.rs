//! Renders a mesh coloured by a segmentation, from four sides, into one PNG: for looking at
//! what the decomposition (or a human) did.
//!
//! ```text
//! cargo run --release -p meshseg --example show_seg -- MESH OUT.png [--seg FILE.seg] [--segments M] [key=value ...]
//! ```
//! Without `--seg` the mesh is decomposed with the given parameters (`key=value` sets a
//! `decompose::Params` field).

use anyhow::{Context, Result, bail};
use decompose::Params;
use halfedge::Mesh;
use meshseg::render::{HeadlessRenderer, Model, OrbitCamera, Scene};
use std::sync::Arc;

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let mesh_path = args
        .next()
        .context("usage: show_seg MESH OUT.png [--seg F] [key=value]")?;
    let out = args.next().context("missing OUT.png")?;
    let mut seg = None;
    let mut fuzzy = false;
    let mut params = Params::default();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--fuzzy" => fuzzy = true,
            "--seg" => seg = Some(args.next().context("--seg needs a file")?),
            "--segments" => {
                params.target_segments = Some(args.next().context("--segments N")?.parse()?)
            }
            kv if kv.contains('=') => {
                let (k, v) = kv.split_once('=').context("key=value")?;
                let mut json = serde_json::to_value(&params)?;
                let parsed = serde_json::from_str(v).unwrap_or(serde_json::Value::String(v.into()));
                json.as_object_mut()
                    .context("params")?
                    .insert(k.into(), parsed);
                params = serde_json::from_value(json)?;
            }
            other => bail!("unknown argument {other}"),
        }
    }
    let soup = halfedge::io::read(mesh_path.as_ref())?;
    let (mesh, _) = Mesh::from_soup(&soup)?;
    let fuzzy_labels = if fuzzy {
        let s = decompose::Interactive::binary(&mesh, &params)?;
        eprintln!("{} fuzzy faces of {}", s.fuzzy_count(), mesh.num_faces());
        Some(s.labels().into_vec())
    } else {
        None
    };
    let labels = match seg {
        Some(s) => decompose::seg::read_seg(s.as_ref())?,
        None if fuzzy => Vec::new(),
        None => {
            let d = decompose::segment(&mesh, &params)?;
            eprintln!(
                "{} segments, {:?}, {:.2} s",
                d.segments, d.report.root_path, d.report.timings.total
            );
            d.labels.into_vec()
        }
    };
    let mut model = Model::new("mesh", Arc::new(mesh));
    model.set_labels(fuzzy_labels.unwrap_or_else(|| labels.iter().map(|&l| Some(l)).collect()))?;
    let mut scene = Scene {
        models: vec![model],
        ..Default::default()
    };
    scene.options.edges = false;
    let mut renderer = HeadlessRenderer::new()?;
    let (w, h) = (480u32, 480u32);
    let mut sheet = image::RgbaImage::new(w * 4, h);
    let bounds = scene.bounding_box().context("empty scene")?;
    for (i, az) in [0.0f32, 90.0, 180.0, 270.0].iter().enumerate() {
        let mut camera = OrbitCamera::default();
        camera.fit(bounds);
        camera.azimuth = az.to_radians();
        camera.elevation = 20f32.to_radians();
        let img = renderer.render(&scene, &camera, w, h)?;
        image::imageops::overlay(&mut sheet, &img, (i as u32 * w) as i64, 0);
    }
    sheet.save(&out)?;
    Ok(())
}
