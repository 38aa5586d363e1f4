//! What `segment` writes for one input besides the files of [`crate::export`]: the
//! per-patch statistics, the PNG, and the guards around the output folder.
//!
//! Every file is written under a temporary name in its own folder, and an input's files are
//! renamed into place together once all of them are written (see [`super::staging`]), so an
//! interrupted run (Ctrl-C, a full disk) never leaves a half-written output, nor a mix of
//! new files and an earlier run's.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use halfedge::{FaceId, Mesh};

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
/// (`kept`): `<name>.part<N>.obj` and its `.mtl` ([`crate::export::part_label`]), and
/// nothing else, so that the folder holds exactly the parts the `.seg` labels.
pub fn remove_stale_parts(parts_dir: &Path, name: &str, kept: &[PathBuf]) -> Result<()> {
    let entries = std::fs::read_dir(parts_dir)
        .with_context(|| format!("{}: cannot list", parts_dir.display()))?;
    for entry in entries {
        let path = entry
            .with_context(|| format!("{}: cannot list", parts_dir.display()))?
            .path();
        let Some(file_name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let ours = crate::export::part_label(name, file_name).is_some();
        if ours && path.is_file() && !kept.contains(&path) {
            std::fs::remove_file(&path).with_context(|| {
                format!("{}: cannot remove an earlier run's part", path.display())
            })?;
        }
    }
    Ok(())
}

/// How much of the image's width or height the model's bounding box fills.
pub const FRAME_FILL: f32 = 0.9;

/// Renders `mesh` coloured by `triangle_labels` headless into a PNG file, seen from `view`
/// about its up axis (`view.up`, or [`crate::render::UpAxis::guess`]), framed tightly.
pub fn write_png(
    path: &Path,
    name: &str,
    mesh: &Mesh,
    triangle_labels: &[u32],
    size: crate::cli::args::ImageSize,
    view: crate::cli::args::View,
) -> Result<()> {
    use crate::render::{Model, OrbitCamera, Scene, UpAxis, render_to_image};
    let mut model = Model::new(name, std::sync::Arc::new(mesh.clone()));
    model.set_labels(triangle_labels.iter().map(|&l| Some(l)).collect())?;
    let scene = Scene {
        models: vec![model],
        ..Default::default()
    };
    let up = view.up.unwrap_or_else(|| UpAxis::guess(mesh));
    let mut camera = OrbitCamera {
        azimuth: view.angles.azimuth.to_radians(),
        elevation: view.angles.elevation.to_radians(),
        up: up.vector(),
        ..Default::default()
    };
    // `--view` accepts any elevation inside (−90°, 90°); one that is (or rounds to) the pole
    // would leave "up" undefined, so it goes through the clamp the GUI's drag uses.
    camera.orbit(0.0, 0.0);
    if let Some(bounds) = scene.bounding_box() {
        // Tight: the bounding box's corners fill 90 % of the image's width or height.
        let aspect = size.width as f32 / size.height as f32;
        camera.fit_view(bounds, aspect, FRAME_FILL);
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
    Ok(halfedge::io::write_atomically(path, |w| {
        w.write_all(&bytes)
    })?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use halfedge::PolygonSoup;

    #[test]
    fn patches_count_their_polygons_triangles_area_and_cuts() {
        // A unit square as two triangles (patch 0) and a unit quad beside it (patch 1), its
        // two triangles labelled by their polygon.
        let mut soup = PolygonSoup::from_triangles(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(2.0, 1.0, 0.0),
                Vec3::new(2.0, 0.0, 0.0),
            ],
            &[[0, 1, 2], [1, 3, 2]],
        );
        soup.push_polygon(&[1, 5, 4, 3]);
        let (mesh, _) = Mesh::from_soup(&soup).unwrap();
        let stats = patch_stats(&mesh, &[0, 0, 1, 1], &[0, 0, 1]);
        assert_eq!(stats.len(), 2);
        assert_eq!((stats[0].faces, stats[0].triangles), (2, 2));
        assert_eq!((stats[1].faces, stats[1].triangles), (1, 2));
        for s in &stats {
            assert!((s.area - 1.0).abs() < 1e-6, "{s:?}");
            // Each is a unit square: boundary 4, of which the shared edge 1–3 is the cut.
            assert!((s.boundary_length - 4.0).abs() < 1e-6, "{s:?}");
            assert!((s.cut_length - 1.0).abs() < 1e-6, "{s:?}");
        }
    }
}
