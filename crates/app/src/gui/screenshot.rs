//! Screenshots of the window: File ▸ Save screenshot, and the `--screenshot` run.
//!
//! The `--screenshot` run is a small state machine that the frame loop and the job
//! outcomes step: [`Stage::Loading`] until the file opened (then the automatic
//! decomposition starts), [`Stage::Decomposing`] until it finished (then smooth faces and no
//! edges), [`Stage::Settling`] for a few frames so that the picture is the settled one,
//! [`Stage::Waiting`] for egui's screenshot; its callback writes the PNG, hands the result
//! to `main` through [`ScreenshotResult`] and closes the window. A failure while loading or
//! decomposing ends the run with that error instead.
//!
//! The PNG is written all or nothing ([`halfedge::io::write_atomically`]).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use super::MeshsegApp;

/// Frames drawn after the decomposition before the picture is taken.
const SETTLING_FRAMES: u32 = 5;

/// Where the `--screenshot` run is.
#[derive(Debug)]
enum Stage {
    /// The mesh is being opened.
    Loading,
    /// The automatic decomposition runs.
    Decomposing,
    /// Frames left to draw before the picture.
    Settling(u32),
    /// egui was asked for the picture.
    Waiting,
}

/// Outcome of a `--screenshot` run, read by `main` after the window closed.
pub type ScreenshotResult = Arc<Mutex<Option<Result<(), String>>>>;

/// The `--screenshot` run, if there is one, and where its outcome goes.
pub(super) struct Screenshots {
    plan: Option<(PathBuf, Stage)>,
    result: ScreenshotResult,
}

impl Screenshots {
    /// A `--screenshot` run to `path` when there is one.
    pub(super) fn new(path: Option<PathBuf>) -> Self {
        Self {
            plan: path.map(|p| (p, Stage::Loading)),
            result: Arc::new(Mutex::new(None)),
        }
    }
}

impl MeshsegApp {
    /// Where main reads the `--screenshot` outcome.
    pub fn screenshot_result(&self) -> ScreenshotResult {
        self.screenshots.result.clone()
    }

    /// Writes a PNG of the window to `path` once egui has drawn it; in the `--screenshot`
    /// run, the result goes to `main` and the window closes.
    pub(super) fn request_screenshot(&mut self, ctx: &egui::Context, path: PathBuf) {
        let result = self.screenshots.result.clone();
        let closing = self.screenshots.plan.is_some();
        let ctx2 = ctx.clone();
        self.status = format!("Screenshot to {}", path.display());
        ctx.request_screenshot(move |image| {
            let saved = save_png(&image, &path);
            if closing {
                if let Ok(mut slot) = result.lock() {
                    *slot = Some(saved);
                }
                ctx2.send_viewport_cmd(egui::ViewportCommand::Close);
            } else if let Err(e) = saved {
                eprintln!("meshseg: {e}");
            }
            ctx2.request_repaint();
        });
    }

    /// Steps the `--screenshot` run each frame: keeps the frames coming, and asks for the
    /// picture once the settling frames are drawn.
    pub(super) fn run_screenshot_plan(&mut self, ctx: &egui::Context) {
        let Some((path, stage)) = &mut self.screenshots.plan else {
            return;
        };
        ctx.request_repaint();
        if let Stage::Settling(frames) = stage {
            if *frames > 0 {
                *frames -= 1;
            } else {
                let path = path.clone();
                *stage = Stage::Waiting;
                self.request_screenshot(ctx, path);
            }
        }
    }

    /// The run's mesh opened: the automatic decomposition starts.
    pub(super) fn screenshot_loaded(&mut self, ctx: &egui::Context) {
        if let Some((_, stage @ Stage::Loading)) = &mut self.screenshots.plan {
            *stage = Stage::Decomposing;
            self.auto(ctx);
        }
    }

    /// The run's decomposition finished: the picture settles, showing the patches
    /// themselves (smooth surfaces, no edges).
    pub(super) fn screenshot_decomposed(&mut self) {
        if let Some((_, stage @ Stage::Decomposing)) = &mut self.screenshots.plan {
            *stage = Stage::Settling(SETTLING_FRAMES);
            self.scene.options.smooth_shading = true;
            self.scene.options.edges = false;
        }
    }

    /// An operation failed (the message is in the status bar): a run still loading or
    /// decomposing ends with it.
    pub(super) fn screenshot_failed(&mut self) {
        if let Some((_, Stage::Loading | Stage::Decomposing)) = &self.screenshots.plan {
            if let Ok(mut slot) = self.screenshots.result.lock() {
                *slot = Some(Err(self.status.clone()));
            }
            self.screenshots.plan = None;
        }
    }
}

/// Writes a screenshot as a PNG file, all or nothing ([`halfedge::io::write_atomically`]).
fn save_png(image: &egui::ColorImage, path: &Path) -> Result<(), String> {
    let [w, h] = image.size;
    let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let img = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
        .ok_or("screenshot has the wrong number of pixels")?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| format!("encoding {}: {e}", path.display()))?;
    halfedge::io::write_atomically(path, |w| w.write_all(&png)).map_err(|e| e.to_string())
}
