//! `segment edit`: one hand correction of a segmentation, as the window's Correct tools make
//! it ([`decompose::refine`]), for scripted pipelines.
//!
//! The mesh is read and built as `segment` builds it; the `.seg` holds one label per polygon
//! of the file, which [`crate::export::triangle_labels`] gives to the built triangles. Face
//! numbers on the command line are polygons too: a split's seed sets are the triangles of
//! faces A and B, a paint's the triangles of the faces listed, all checked against the file's
//! polygons first so that a message names the face as the user numbered it. The result goes
//! out through [`crate::export::Segmentation::write_seg`], the window's export: one label per
//! polygon, renumbered `0..m` in order of first appearance, written atomically.

use std::path::Path;

use anyhow::{Context, Result, bail};
use decompose::Params;
use decompose::refine::{self, Edit};
use halfedge::{Mesh, PolygonSoup};
use serde::Serialize;

use super::args::{EditArgs, parse_face_list};
use super::outputs::OutputGuard;
use crate::export::{self, Polygons, Segmentation};

/// What `segment edit` did, as `--json` prints it.
#[derive(Debug, Serialize)]
struct Report<'a> {
    mesh: &'a Path,
    labels: &'a Path,
    out: &'a Path,
    /// "split", "merge", "paint", "paint and snap" or "snap".
    operation: &'static str,
    /// Faces of the mesh (polygons) with a triangle whose patch changed.
    changed_faces: usize,
    patches_before: usize,
    patches_after: usize,
    /// The label in the new file of the patch the operation made or grew: the split's new
    /// patch (face B's), the merged patch, the painted one; `None` for a snap alone (and
    /// for a paint whose snap moved every face out of the patch).
    label: Option<u32>,
}

/// An input read for editing: its polygons, the mesh built from them and a label per
/// triangle.
struct Input {
    soup: PolygonSoup,
    mesh: Mesh,
    labels: Vec<u32>,
}

impl Input {
    fn read(mesh_path: &Path, labels_path: &Path) -> Result<Self> {
        let soup = halfedge::io::read(mesh_path)?;
        let (mesh, _) = Mesh::from_soup(&soup)
            .with_context(|| format!("{}: cannot build a mesh", mesh_path.display()))?;
        let by_polygon = decompose::seg::read_seg(labels_path)?;
        let labels = export::triangle_labels(&mesh, Polygons::Input(&soup), &by_polygon)
            .with_context(|| {
                format!(
                    "{} does not fit {}",
                    labels_path.display(),
                    mesh_path.display()
                )
            })?;
        Ok(Input { soup, mesh, labels })
    }

    /// The triangles of each polygon in `faces` (checked to be polygons of the file), in
    /// ascending order.
    fn triangles_of(&self, faces: &[u32], mesh_path: &Path) -> Result<Vec<u32>> {
        let np = self.soup.num_polygons();
        let mut wanted = vec![false; np];
        for &f in faces {
            if f as usize >= np {
                bail!(
                    "face {f} is out of range: {} has {np} faces (numbered from 0)",
                    mesh_path.display()
                );
            }
            wanted[f as usize] = true;
        }
        Ok((0..self.mesh.num_faces() as u32)
            .filter(|&t| wanted[self.mesh.face_source()[t as usize] as usize])
            .collect())
    }

    /// The triangles of polygon `face`; fails when the builder dropped it.
    fn seed(&self, face: u32, mesh_path: &Path) -> Result<Vec<u32>> {
        let triangles = self.triangles_of(&[face], mesh_path)?;
        if triangles.is_empty() {
            bail!(
                "face {face} of {} has no triangle in the mesh built from it (it repeats a \
                 vertex or duplicates an earlier face): choose another face",
                mesh_path.display()
            );
        }
        Ok(triangles)
    }
}

/// Runs `segment edit`; returns the exit code (0: written). Errors are failed inputs
/// (exit 1); clap has refused a bad command line before.
pub fn edit(args: &EditArgs) -> Result<u8> {
    let inputs = [
        Some(&args.mesh),
        Some(&args.labels),
        args.paint_file.as_ref(),
    ];
    OutputGuard::new(inputs.into_iter().flatten().map(|p| p.as_path())).check(&args.out)?;
    let input = Input::read(&args.mesh, &args.labels)?;
    let params = Params::default();
    let labels_name = args.labels.display();
    let (operation, edit, grown) = if let Some(split) = &args.split {
        let [a, b] = split[..] else {
            bail!("--split takes two faces");
        };
        if a == b {
            bail!("--split {a} {b}: a split needs two different faces, one on each side");
        }
        let (seeds_a, seeds_b) = (input.seed(a, &args.mesh)?, input.seed(b, &args.mesh)?);
        let (pa, pb) = (
            input.labels[seeds_a[0] as usize],
            input.labels[seeds_b[0] as usize],
        );
        if pa != pb {
            bail!(
                "--split {a} {b}: face {a} is in patch {pa} and face {b} in patch {pb} of \
                 {labels_name}; a split cuts one patch (merge or paint to move faces between \
                 patches)"
            );
        }
        let edit = refine::split(&input.mesh, &input.labels, pa, &seeds_a, &seeds_b, &params)
            .with_context(|| format!("{labels_name}: cannot split patch {pa}"))?;
        let fresh = edit.applied_to(&input.labels)?[seeds_b[0] as usize];
        ("split", edit, Some(fresh))
    } else if let Some(patches) = &args.merge {
        let edit = refine::merge(&input.labels, patches)
            .with_context(|| format!("{labels_name}: cannot merge"))?;
        ("merge", edit, patches.first().copied())
    } else if args.paint.is_some() || args.paint_file.is_some() {
        let faces = match (&args.paint, &args.paint_file) {
            (Some(list), _) => list.0.clone(),
            (None, Some(file)) => {
                let text = std::fs::read_to_string(file)
                    .with_context(|| format!("{}: cannot read", file.display()))?;
                parse_face_list(&text)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?
                    .0
            }
            (None, None) => Vec::new(),
        };
        let Some(patch) = args.label else {
            bail!("a paint needs --label");
        };
        let stroke = input.triangles_of(&faces, &args.mesh)?;
        let painted = refine::paint(&input.labels, &stroke, patch)
            .with_context(|| format!("{labels_name}: cannot paint into patch {patch}"))?;
        match args.snap {
            None => ("paint", painted, Some(patch)),
            Some(rings) => {
                let after = painted.applied_to(&input.labels)?;
                let snapped =
                    refine::snap_near(&input.mesh, &after, &stroke, rings as usize, &params)
                        .with_context(|| format!("{labels_name}: cannot snap the paint"))?;
                let last = snapped.applied_to(&after)?;
                (
                    "paint and snap",
                    Edit::between(&input.labels, &last)?,
                    Some(patch),
                )
            }
        }
    } else if let Some(rings) = args.snap {
        let edit = refine::snap(&input.mesh, &input.labels, rings as usize, &params)
            .with_context(|| format!("{labels_name}: cannot snap its boundaries"))?;
        ("snap", edit, None)
    } else {
        bail!("no operation given (--split, --merge, --paint or --snap)");
    };

    let after = edit.applied_to(&input.labels)?;
    let segmentation = Segmentation::new(&input.mesh, Polygons::Input(&input.soup), &after)?;
    segmentation.write_seg(&args.out)?;
    let before = Segmentation::new(&input.mesh, Polygons::Input(&input.soup), &input.labels)?;
    let changed: std::collections::BTreeSet<u32> = edit
        .changes()
        .iter()
        .map(|c| input.mesh.face_source()[c.face as usize])
        .collect();
    let patches = |s: &Segmentation| s.polygon_labels().iter().max().map_or(0, |&m| m + 1);
    let report = Report {
        mesh: &args.mesh,
        labels: &args.labels,
        out: &args.out,
        operation,
        changed_faces: changed.len(),
        patches_before: patches(&before) as usize,
        patches_after: patches(&segmentation) as usize,
        // The patch's label before the renumbering, looked up on a face that has it after.
        label: grown
            .and_then(|raw| after.iter().position(|&l| l == raw))
            .map(|t| segmentation.triangle_labels()[t]),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        let label = report
            .label
            .map_or(String::new(), |l| format!(", the patch is label {l}"));
        println!(
            "{}: {operation}: {} faces changed, {} -> {} patches{label}",
            args.out.display(),
            report.changed_faces,
            report.patches_before,
            report.patches_after,
        );
    }
    Ok(0)
}
