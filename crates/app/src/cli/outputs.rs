//! What `segment` writes for one input, and the per-polygon labelling it writes.
//!
//! The decomposition labels the builder's triangles; the benchmark's `.seg` needs one label
//! per *input* face, in the input's face order. [`polygon_labels`] maps back (see there for
//! polygons the builder dropped), and every other output is derived from that labelling, so
//! the `.seg`, the coloured PLY, the parts and the statistics always agree.
//!
//! Every file is written under a temporary name in its own folder, and an input's files are
//! renamed into place together once all of them are written (see [`super::staging`]), so an
//! interrupted run (Ctrl-C, a full disk) never leaves a half-written output, nor a mix of
//! new files and an earlier run's.

use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use halfedge::{FaceId, Mesh, PolygonSoup};

/// One label per input polygon, normalised to `0..m` in order of first appearance, and how
/// many polygons had no triangle of their own.
///
/// A polygon takes the label of its largest-area triangle (ties: the first), which for a
/// triangle mesh is simply its triangle's label. A polygon the builder dropped (degenerate:
/// it repeats a vertex; or duplicate: an earlier face has the same vertices) takes the label
/// of the first polygon, in input order, that shares one of its vertices and has a label —
/// repeated until nothing changes, so chains of dropped polygons are reached too; one that
/// touches no labelled polygon at all gets 0.
pub fn polygon_labels(
    soup: &PolygonSoup,
    mesh: &Mesh,
    triangle_labels: &[u32],
) -> (Vec<u32>, usize) {
    let np = soup.num_polygons();
    let mut best: Vec<Option<(f64, u32)>> = vec![None; np];
    for (t, &p) in mesh.face_source().iter().enumerate() {
        let area = mesh.face_area(FaceId(t as u32));
        let slot = &mut best[p as usize];
        if slot.is_none_or(|(a, _)| area > a) {
            *slot = Some((area, triangle_labels[t]));
        }
    }
    let mut labels: Vec<Option<u32>> = best.iter().map(|b| b.map(|(_, l)| l)).collect();
    let dropped = labels.iter().filter(|l| l.is_none()).count();
    if dropped > 0 {
        let mut vertex_label: Vec<Option<u32>> = vec![None; soup.positions.len()];
        for (p, l) in labels.iter().enumerate() {
            if let Some(l) = *l {
                for &v in soup.polygon(p) {
                    vertex_label[v as usize].get_or_insert(l);
                }
            }
        }
        loop {
            let mut changed = false;
            for p in 0..np {
                if labels[p].is_some() {
                    continue;
                }
                let corners = soup.polygon(p);
                if let Some(l) = corners.iter().find_map(|&v| vertex_label[v as usize]) {
                    labels[p] = Some(l);
                    for &v in corners {
                        vertex_label[v as usize].get_or_insert(l);
                    }
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }
    let raw: Vec<u32> = labels.into_iter().map(|l| l.unwrap_or(0)).collect();
    (decompose::seg::normalise_labels(&raw), dropped)
}

/// Area, face counts and boundary length of each patch, by label.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PatchStats {
    /// The patch's label in the `.seg`.
    pub label: u32,
    /// Input polygons with this label.
    pub faces: usize,
    /// Triangles of the built mesh with this label.
    pub triangles: usize,
    /// Surface area (units of the input, squared).
    pub area: f64,
    /// Length of all its boundary edges: those shared with another patch and those open in
    /// the mesh.
    pub boundary_length: f64,
    /// The part of `boundary_length` shared with other patches (the cuts).
    pub cut_length: f64,
}

/// Statistics of each label `0..m` of `polygon_labels` (one label per polygon).
pub fn patch_stats(
    mesh: &Mesh,
    triangle_labels: &[u32],
    polygon_labels: &[u32],
) -> Vec<PatchStats> {
    let m = polygon_labels
        .iter()
        .map(|&l| l as usize + 1)
        .max()
        .unwrap_or(0);
    let mut stats: Vec<PatchStats> = (0..m as u32)
        .map(|label| PatchStats {
            label,
            faces: 0,
            triangles: 0,
            area: 0.0,
            boundary_length: 0.0,
            cut_length: 0.0,
        })
        .collect();
    for &l in polygon_labels {
        stats[l as usize].faces += 1;
    }
    for f in 0..mesh.num_faces() {
        let face = FaceId(f as u32);
        let s = &mut stats[triangle_labels[f] as usize];
        s.triangles += 1;
        s.area += mesh.face_area(face);
        for h in mesh.face_halfedges(face) {
            let length = mesh.edge_length(h);
            match mesh.opposite(h) {
                None => s.boundary_length += length,
                Some(o) if triangle_labels[mesh.face(o).idx()] != triangle_labels[f] => {
                    s.boundary_length += length;
                    s.cut_length += length;
                }
                Some(_) => {}
            }
        }
    }
    stats
}

/// An sRGB colour per label from the renderer's palette, so the PLY, the PNG and the GUI
/// show a patch in the same colour.
pub fn label_colours(labels: &[u32]) -> Vec<[u8; 3]> {
    labels
        .iter()
        .map(|&l| {
            crate::render::patch_colour(Some(l)).map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
        })
        .collect()
}

/// Refuses to write over an input: every output path goes through here first.
pub struct OutputGuard {
    inputs: HashSet<PathBuf>,
}

impl OutputGuard {
    /// A guard for these input files (canonicalised where they exist).
    pub fn new<'a>(inputs: impl IntoIterator<Item = &'a Path>) -> Self {
        OutputGuard {
            inputs: inputs
                .into_iter()
                .filter_map(|p| p.canonicalize().ok())
                .collect(),
        }
    }

    /// Fails when writing `path` would replace one of the inputs.
    pub fn check(&self, path: &Path) -> Result<()> {
        let resolved = match (path.parent(), path.file_name()) {
            (Some(dir), Some(name)) => {
                let dir = if dir.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    dir
                };
                dir.canonicalize().map(|d| d.join(name)).ok()
            }
            _ => None,
        };
        let resolved = path.canonicalize().ok().or(resolved);
        if resolved.is_some_and(|r| self.inputs.contains(&r)) {
            bail!(
                "{}: refusing to write over an input file (choose another --out)",
                path.display()
            );
        }
        Ok(())
    }
}

/// Removes the parts an earlier run of `name` left in `parts_dir` beyond those of this run
/// (`kept`): `<name>.part<N>.obj` and its `.mtl`, and nothing else, so that the folder holds
/// exactly the parts the `.seg` labels.
pub fn remove_stale_parts(parts_dir: &Path, name: &str, kept: &[PathBuf]) -> Result<()> {
    let prefix = format!("{name}.part");
    let entries = std::fs::read_dir(parts_dir)
        .with_context(|| format!("{}: cannot list", parts_dir.display()))?;
    for entry in entries {
        let path = entry
            .with_context(|| format!("{}: cannot list", parts_dir.display()))?
            .path();
        let Some(file_name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let Some(rest) = file_name.strip_prefix(&prefix) else {
            continue;
        };
        let Some(number) = rest
            .strip_suffix(".obj")
            .or_else(|| rest.strip_suffix(".mtl"))
        else {
            continue;
        };
        let ours = !number.is_empty() && number.bytes().all(|b| b.is_ascii_digit());
        if ours && path.is_file() && !kept.contains(&path) {
            std::fs::remove_file(&path).with_context(|| {
                format!("{}: cannot remove an earlier run's part", path.display())
            })?;
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file path", path.display()))?;
    let mut temporary_name = std::ffi::OsString::from(".");
    temporary_name.push(name);
    temporary_name.push(format!(".{}.tmp", std::process::id()));
    let temporary = path.with_file_name(temporary_name);
    let result = (|| -> std::io::Result<()> {
        let mut file = std::fs::File::create(&temporary)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temporary, path)
    })();
    if result.is_err() {
        // Best effort: the write's own error is the one worth reporting.
        let _ = std::fs::remove_file(&temporary);
    }
    result.with_context(|| format!("{}: cannot write", path.display()))
}

/// Renders `mesh` coloured by `triangle_labels` headless into a PNG file.
pub fn write_png(
    path: &Path,
    name: &str,
    mesh: &Mesh,
    triangle_labels: &[u32],
    size: crate::cli::args::ImageSize,
    view: crate::cli::args::View,
) -> Result<()> {
    use crate::render::{Model, OrbitCamera, Scene, render_to_image};
    let mut model = Model::new(name, std::sync::Arc::new(mesh.clone()));
    model.set_labels(triangle_labels.iter().map(|&l| Some(l)).collect())?;
    let scene = Scene {
        models: vec![model],
        ..Default::default()
    };
    let mut camera = OrbitCamera {
        azimuth: view.azimuth.to_radians(),
        elevation: view.elevation.to_radians(),
        ..Default::default()
    };
    // `--view` accepts any elevation inside (−90°, 90°); one that is (or rounds to) the pole
    // would leave "up" undefined, so it goes through the clamp the GUI's drag uses.
    camera.orbit(0.0, 0.0);
    if let Some(bounds) = scene.bounding_box() {
        camera.fit(bounds);
        // `fit` frames a square view; a wide image is limited by its height, a tall one by
        // its width, so step back by the aspect ratio when the image is taller than wide.
        let aspect = size.width as f32 / size.height as f32;
        if aspect < 1.0 {
            camera.distance /= aspect;
        }
    }
    let image = render_to_image(&scene, &camera, size.width, size.height)
        .with_context(|| format!("{}: rendering failed", path.display()))?;
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .with_context(|| format!("{}: PNG encoding failed", path.display()))?;
    write_atomically(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn dropped_polygons_take_a_neighbours_label() {
        // Two triangles, a quad split in two, and a degenerate polygon (repeats vertex 0)
        // touching the second triangle only through vertex 4.
        let mut soup = PolygonSoup::from_triangles(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(2.0, 1.0, 0.0),
            ],
            &[[0, 1, 2], [1, 3, 2], [1, 4, 3]],
        );
        soup.push_polygon(&[4, 4, 3]);
        let (mesh, report) = Mesh::from_soup(&soup).unwrap();
        assert_eq!(report.degenerate_faces, 1);
        assert_eq!(mesh.num_faces(), 3);
        let (labels, dropped) = polygon_labels(&soup, &mesh, &[7, 7, 3]);
        assert_eq!(dropped, 1);
        // 7 → 0, 3 → 1; the dropped polygon's first labelled vertex is 4, of label 3.
        assert_eq!(labels, vec![0, 0, 1, 1]);
        let stats = patch_stats(&mesh, &[0, 0, 1], &labels);
        assert_eq!(stats[1].faces, 2);
        assert_eq!(stats[1].triangles, 1);
        assert!((stats[0].area - 1.0).abs() < 1e-6);
        // The cut between the patches is the edge 1–3, of length 1.
        assert!((stats[0].cut_length - 1.0).abs() < 1e-6);
        assert!((stats[1].cut_length - 1.0).abs() < 1e-6);
    }
}
