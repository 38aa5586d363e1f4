//! Where and how `segment` writes one input's outputs: the plan of folders and names, the
//! staged writing of the files of [`crate::export`] and the PNG, and the guards around the
//! output folder (never over an input, never after Ctrl-C).
//!
//! Every file is written under a temporary name in its own folder, and an input's files are
//! renamed into place together once all of them are written (see [`super::staging`]), so an
//! interrupted run (Ctrl-C, a full disk) never leaves a half-written output, nor a mix of
//! new files and an earlier run's.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use halfedge::Mesh;

use super::args::SegmentArgs;
use super::staging::Staging;
use crate::export::{self, Segmentation};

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

/// Where each input's files go: `(folder, NAME)`.
pub struct OutputPlan {
    /// The folder.
    pub dir: PathBuf,
    /// NAME: the input's file stem.
    pub name: String,
}

/// The [`OutputPlan`] of each input: its own `NAME.meshseg/` beside it, or `out` shared by
/// all (where two inputs of one stem are refused); `out` must not be a file.
pub fn plan_outputs(inputs: &[PathBuf], out: Option<&Path>) -> Result<Vec<OutputPlan>> {
    if let Some(out) = out
        && out.exists()
        && !out.is_dir()
    {
        bail!(
            "--out {}: is a file, not a folder (refusing to write over it)",
            out.display()
        );
    }
    let mut plans = Vec::with_capacity(inputs.len());
    let mut names = std::collections::HashMap::new();
    for input in inputs {
        let name = input
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
            .with_context(|| format!("{}: not a file name", input.display()))?;
        let dir = match out {
            Some(out) => {
                // One shared folder: two inputs with one stem would overwrite each other.
                if let Some(previous) = names.insert(name.clone(), input.clone()) {
                    bail!(
                        "{} and {} would both write {name}.* into {}; give them separate --out folders",
                        previous.display(),
                        input.display(),
                        out.display()
                    );
                }
                out.to_path_buf()
            }
            None => input
                .parent()
                .unwrap_or(Path::new(""))
                .join(format!("{name}.meshseg")),
        };
        plans.push(OutputPlan { dir, name });
    }
    Ok(plans)
}

/// Where one input's outputs go, and what stops a file from being written: the guard
/// against writing over an input, and Ctrl-C.
pub struct OutputWriter<'a> {
    /// Where the files go.
    pub plan: &'a OutputPlan,
    /// The inputs, never written over.
    pub guard: &'a OutputGuard,
    /// Ctrl-C.
    pub cancel: &'a AtomicBool,
}

/// The files of one input staged so far, and how long they took.
pub struct StagedOutputs {
    /// The staged files, renamed into place by [`OutputWriter::commit`].
    pub staging: Staging,
    /// Final paths, in the order written (the `.json` last, once it is staged).
    pub written: Vec<PathBuf>,
    /// Seconds the `.seg`, the coloured PLY and the parts took.
    pub outputs_seconds: f64,
    /// Seconds the PNG took, with `--png`.
    pub png_seconds: Option<f64>,
}

impl OutputWriter<'_> {
    /// Fails when the run was cancelled or `path` is an input.
    pub fn check(&self, path: &Path) -> Result<()> {
        if self.cancel.load(Ordering::Relaxed) {
            return Err(anyhow::Error::new(decompose::Error::Cancelled));
        }
        self.guard.check(path)
    }

    /// Stages the JSON document at `json_path`, then moves everything staged into place.
    /// Returns the final paths of the parts (see [`Staging::commit`]).
    pub fn commit(
        &self,
        mut staging: Staging,
        json_path: &Path,
        document: &impl serde::Serialize,
    ) -> Result<Vec<PathBuf>> {
        self.check(json_path)?;
        staging.file(json_path, |p| {
            let text = super::report::sorted_json(document)?;
            Ok(halfedge::io::write_atomically(p, |w| {
                w.write_all(text.as_bytes())
            })?)
        })?;
        staging.commit()
    }

    /// Makes the output folders and stages the `.seg`, the coloured PLY, the parts and, with
    /// `--png`, the picture. Everything is staged first and renamed into place once all of it
    /// is written, so a failure part of the way leaves an earlier run's outputs as they were.
    pub fn stage(
        &self,
        mesh: &Mesh,
        segmentation: &Segmentation<'_>,
        args: &SegmentArgs,
    ) -> Result<StagedOutputs> {
        let t = Instant::now();
        let (dir, name) = (&self.plan.dir, &self.plan.name);
        let parts_dir = dir.join("parts");
        // One folder at a time, so that the error names the one that failed.
        for folder in [dir, &parts_dir] {
            if folder.exists() && !folder.is_dir() {
                bail!(
                    "{}: is a file, not a folder (refusing to write over it)",
                    folder.display()
                );
            }
            std::fs::create_dir_all(folder)
                .with_context(|| format!("{}: cannot create the folder", folder.display()))?;
        }
        let mut staging = Staging::new(name);
        let mut written = Vec::new();
        let seg_path = dir.join(export::seg_file_name(name));
        self.check(&seg_path)?;
        staging.file(&seg_path, |p| Ok(segmentation.write_seg(p)?))?;
        written.push(seg_path);
        let ply_path = dir.join(export::coloured_file_name(name));
        self.check(&ply_path)?;
        staging.file(&ply_path, |p| Ok(segmentation.write_coloured(p)?))?;
        written.push(ply_path);
        self.check(&parts_dir)?;
        let staged_parts = staging.folder(&parts_dir)?;
        let parts = segmentation
            .write_parts(&staged_parts, name)
            .with_context(|| format!("{}: cannot write the parts", parts_dir.display()))?;
        // Checked before the commit moves any of them into place.
        for staged in parts {
            let path = parts_dir.join(staged.file_name().unwrap_or_default());
            self.check(&path)?;
            written.push(path);
        }
        let outputs_seconds = t.elapsed().as_secs_f64();
        let mut png_seconds = None;
        if args.png {
            let t = Instant::now();
            let png_path = dir.join(format!("{name}.png"));
            self.check(&png_path)?;
            staging.file(&png_path, |p| {
                write_png(
                    p,
                    name,
                    mesh,
                    segmentation.triangle_labels(),
                    args.size,
                    args.view,
                )
            })?;
            written.push(png_path);
            png_seconds = Some(t.elapsed().as_secs_f64());
        }
        Ok(StagedOutputs {
            staging,
            written,
            outputs_seconds,
            png_seconds,
        })
    }
}
