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
    /// The file's labels, one a polygon.
    polygon_labels: Vec<u32>,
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
        Ok(Input {
            soup,
            mesh,
            polygon_labels: by_polygon,
            labels,
        })
    }

    /// The triangles of each polygon in `faces` (checked to be polygons of the file), in
    /// ascending order: [`refine::polygon_triangles`].
    fn triangles_of(&self, faces: &[u32], mesh_path: &Path) -> Result<Vec<u32>> {
        let (np, name) = (self.soup.num_polygons(), mesh_path.display().to_string());
        Ok(refine::polygon_triangles(&self.mesh, np, faces, &name)?)
    }

    /// The triangles of polygon `face`; fails when the builder dropped it:
    /// [`refine::polygon_seed`].
    fn seed(&self, face: u32, mesh_path: &Path) -> Result<Vec<u32>> {
        let (np, name) = (self.soup.num_polygons(), mesh_path.display().to_string());
        Ok(refine::polygon_seed(&self.mesh, np, face, &name)?)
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
    let (operation, edit, grown) = if let Some(split) = &args.split {
        split_operation(args, &input, split, &params)?
    } else if let Some(patches) = &args.merge {
        let edit = refine::merge(&input.labels, patches)
            .with_context(|| format!("{}: cannot merge", args.labels.display()))?;
        ("merge", edit, patches.first().copied())
    } else if args.paint.is_some() || args.paint_file.is_some() {
        paint_operation(args, &input, &params)?
    } else if let Some(rings) = args.snap {
        let edit = refine::snap(&input.mesh, &input.labels, rings as usize, &params)
            .with_context(|| format!("{}: cannot snap its boundaries", args.labels.display()))?;
        ("snap", edit, None)
    } else {
        bail!("no operation given (--split, --merge, --paint or --snap)");
    };
    write_and_report(args, &input, operation, &edit, grown)?;
    Ok(0)
}

/// An operation's name, its edit, and the raw label of the patch it made or grew.
type Operation = (&'static str, Edit, Option<u32>);

/// `--split A B`: the patch of A cut between A and B along its crease.
fn split_operation(
    args: &EditArgs,
    input: &Input,
    split: &[u32],
    params: &Params,
) -> Result<Operation> {
    let labels_name = args.labels.display();
    let [a, b] = split[..] else {
        bail!("--split takes two faces");
    };
    let (seeds_a, seeds_b) = (input.seed(a, &args.mesh)?, input.seed(b, &args.mesh)?);
    // The library's one rule for a split, on the file's faces (whose labels their
    // triangles carry), so that the message names the faces as they were given.
    let pa = refine::split_patch(&input.polygon_labels, &[a], &[b])
        .map_err(|e| anyhow::anyhow!("--split {a} {b}: {e} ({labels_name})"))?;
    let edit = refine::split(&input.mesh, &input.labels, pa, &seeds_a, &seeds_b, params)
        .with_context(|| format!("{labels_name}: cannot split patch {pa}"))?;
    let fresh = edit.applied_to(&input.labels)?[seeds_b[0] as usize];
    Ok(("split", edit, Some(fresh)))
}

/// `--paint FACES` or `--paint-file FILE` into `--label`, then `--snap RINGS` if given.
fn paint_operation(args: &EditArgs, input: &Input, params: &Params) -> Result<Operation> {
    let labels_name = args.labels.display();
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
    let Some(rings) = args.snap else {
        return Ok(("paint", painted, Some(patch)));
    };
    let after = painted.applied_to(&input.labels)?;
    let snapped = refine::snap_near(&input.mesh, &after, &stroke, rings as usize, params)
        .with_context(|| format!("{labels_name}: cannot snap the paint"))?;
    let last = snapped.applied_to(&after)?;
    Ok((
        "paint and snap",
        Edit::between(&input.labels, &last)?,
        Some(patch),
    ))
}

/// Writes the edited labels to `--out` and prints what changed (JSON with `--json`).
fn write_and_report(
    args: &EditArgs,
    input: &Input,
    operation: &'static str,
    edit: &Edit,
    grown: Option<u32>,
) -> Result<()> {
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
    Ok(())
}
