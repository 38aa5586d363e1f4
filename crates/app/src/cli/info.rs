//! `segment info`: what a mesh file holds and what the builder had to repair.

use anyhow::{Context, Result};
use halfedge::{BuildReport, Mesh};
use serde_json::{Value, json};

use super::args::InfoArgs;

/// What the mesh builder repaired, as `segment` and `segment info` report it in JSON.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Repairs {
    /// Polygons in the source.
    pub polygons: usize,
    /// Polygons with more than three corners that were triangulated.
    pub triangulated_polygons: usize,
    /// Faces dropped because they repeat a vertex.
    pub degenerate_faces: usize,
    /// Faces dropped because an earlier one has the same vertices.
    pub duplicate_faces: usize,
    /// Triangles kept although their corners are collinear (zero area).
    pub zero_area_faces: usize,
    /// Source vertices no face uses, removed.
    pub unused_vertices: usize,
    /// Faces flipped to agree with their neighbours' orientation.
    pub flipped_faces: usize,
    /// Edges left open because the surface is not orientable there.
    pub non_orientable_edges: usize,
    /// Edges with three or more faces, split.
    pub non_manifold_edges: usize,
    /// Extra vertices made by splitting non-manifold vertices.
    pub non_manifold_vertices: usize,
    /// Vertices merged into another at the same position (`--weld`).
    pub welded_vertices: usize,
    /// Components whose faces pointed inwards, turned inside out.
    pub inverted_components: usize,
    /// Non-orientable components, left as written: they have no inside.
    pub unoriented_components: usize,
    /// Whether nothing had to be dropped, flipped or split.
    pub clean: bool,
    /// The repairs in one line.
    pub summary: String,
}

impl Repairs {
    /// The record of `report`.
    pub fn of(r: &BuildReport) -> Self {
        Self {
            polygons: r.polygons,
            triangulated_polygons: r.triangulated_polygons,
            degenerate_faces: r.degenerate_faces,
            duplicate_faces: r.duplicate_faces,
            zero_area_faces: r.zero_area_faces,
            unused_vertices: r.unused_vertices,
            flipped_faces: r.flipped_faces,
            non_orientable_edges: r.non_orientable_edges,
            non_manifold_edges: r.non_manifold_edges,
            non_manifold_vertices: r.non_manifold_vertices,
            welded_vertices: r.welded_vertices,
            inverted_components: r.inverted_components,
            unoriented_components: r.unoriented_components,
            clean: r.is_clean(),
            summary: r.summary(),
        }
    }
}

/// A corner of the mesh's bounding box in the input's coordinates, for JSON: the f32 values
/// as they are for a mesh at the origin, the origin added in f64 for one far from it.
pub fn corner_json(mesh: &Mesh, p: glam::Vec3) -> [Value; 3] {
    let origin = mesh.coordinate_origin();
    if origin == glam::DVec3::ZERO {
        p.to_array().map(|x| json!(x))
    } else {
        (origin + p.as_dvec3()).to_array().map(|x| json!(x))
    }
}

fn describe(path: &std::path::Path, args: &InfoArgs) -> Result<Value> {
    let join_gap = args.join_gap;
    let soup = halfedge::io::read(path)?;
    let options = halfedge::BuildOptions {
        weld: args.weld,
        ..Default::default()
    };
    let (mesh, repairs) = Mesh::from_soup_with(&soup, options)
        .with_context(|| format!("{}: cannot build a mesh", path.display()))?;
    let (components, _) = mesh.connected_components();
    let params = decompose::Params {
        join_gap,
        ..Default::default()
    };
    let joins = decompose::join_report(&mesh, &params);
    let (lo, hi) = mesh.bounding_box();
    Ok(json!({
        "input": path,
        "input_faces": soup.num_polygons(),
        "input_vertices": soup.positions.len(),
        "triangles": mesh.num_faces(),
        "vertices": mesh.num_vertices(),
        "edges": mesh.num_edges(),
        "euler_characteristic": mesh.euler_characteristic(),
        "genus": mesh.genus(),
        "boundary_loops": mesh.boundary_loops().len(),
        "components": components,
        "area": mesh.area(),
        // The size in f64: the difference of two f32 corners can be beyond f32.
        "bounding_box": {
            "min": corner_json(&mesh, lo),
            "max": corner_json(&mesh, hi),
            "size": (hi.as_dvec3() - lo.as_dvec3()).to_array(),
        },
        "repairs": Repairs::of(&repairs),
        "joins": joins,
    }))
}

/// Prints each mesh's description; returns the exit code (1 when any file failed).
pub fn info(args: &InfoArgs) -> u8 {
    let mut records = Vec::new();
    let mut failed = 0;
    for path in &args.meshes {
        match describe(path, args) {
            Ok(v) => {
                if !args.json {
                    print_text(&v);
                }
                records.push(v);
            }
            Err(e) => {
                failed += 1;
                eprintln!("error: {}", super::run::one_line(path, &e));
            }
        }
    }
    if args.json {
        let out = if args.meshes.len() == 1 && records.len() == 1 {
            records.remove(0)
        } else {
            Value::Array(records)
        };
        match serde_json::to_string_pretty(&out) {
            Ok(s) => println!("{s}"),
            Err(e) => {
                eprintln!("error: cannot format JSON: {e}");
                return 1;
            }
        }
    }
    u8::from(failed > 0)
}

fn print_text(v: &Value) {
    let genus = match v["genus"].as_i64() {
        Some(g) => g.to_string(),
        None => "undefined (several components)".to_string(),
    };
    let bb = &v["bounding_box"];
    let triple = |x: &Value| {
        x.as_array()
            .map(|a| {
                a.iter()
                    .map(|c| format!("{:.6}", c.as_f64().unwrap_or(f64::NAN)))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default()
    };
    println!("{}", v["input"].as_str().unwrap_or("?"));
    println!("  input faces      {}", v["input_faces"]);
    println!("  input vertices   {}", v["input_vertices"]);
    println!("  triangles        {}", v["triangles"]);
    println!("  vertices         {}", v["vertices"]);
    println!("  edges            {}", v["edges"]);
    println!("  genus            {genus}");
    println!("  boundary loops   {}", v["boundary_loops"]);
    println!("  components       {}", v["components"]);
    let joins = &v["joins"];
    println!(
        "  objects          {} (pieces within {} of each other, {:.3} of the bounding box's diagonal, are one object; {} join arcs)",
        joins["objects"],
        joins["tolerance"]
            .as_f64()
            .map_or("?".into(), |t| format!("{t:.6}")),
        joins["gap"].as_f64().unwrap_or(f64::NAN),
        joins["arcs"]
    );
    println!(
        "  area             {:.6}",
        v["area"].as_f64().unwrap_or(f64::NAN)
    );
    println!(
        "  bounding box     ({}) .. ({})",
        triple(&bb["min"]),
        triple(&bb["max"])
    );
    println!("  size             ({})", triple(&bb["size"]));
    println!(
        "  repairs          {}",
        v["repairs"]["summary"].as_str().unwrap_or("?")
    );
    let r = &v["repairs"];
    for key in [
        "triangulated_polygons",
        "degenerate_faces",
        "duplicate_faces",
        "zero_area_faces",
        "unused_vertices",
        "flipped_faces",
        "non_orientable_edges",
        "non_manifold_edges",
        "non_manifold_vertices",
        "welded_vertices",
        "inverted_components",
        "unoriented_components",
    ] {
        println!("    {key:<22} {}", r[key]);
    }
}
