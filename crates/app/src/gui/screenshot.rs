//! Pictures: of the whole window (File ▸ Save screenshot, `--screenshot`) and of the 3D view
//! alone at a chosen size (File ▸ Save view as PNG, `--screenshot-view`).
//!
//! The whole window is egui's screenshot of the next frame, panels included, at the window's
//! size. The view picture is the scene drawn again, as the camera sees it, into a target of
//! the chosen size on the window's device ([`super::view3d::Viewport::render_image`]): no
//! panels, no hover outline, and as large as the device allows, so it can be sharper than
//! the screen. [`ViewSize`] says how large.
//!
//! The `--screenshot` and `--screenshot-view` run is a small state machine that the frame loop and the job
//! outcomes step: [`Stage::Loading`] until the file opened (then the automatic
//! decomposition starts), [`Stage::Decomposing`] until it finished (then smooth faces and no
//! edges), [`Stage::Settling`] for a few frames so that the picture is the settled one,
//! then the picture: a view picture is written at once, a window picture waits in
//! [`Stage::Waiting`] for egui's screenshot, whose callback writes the PNG. The result goes
//! to `main` through [`ScreenshotResult`] and the window closes. A failure while loading or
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

/// How large a view picture is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ViewSize {
    /// The view's size on screen (in pixels) times this factor (1 to [`MAX_SCALE`]).
    Scale(u32),
    /// This many pixels wide and high, whatever the view's shape: the camera keeps its
    /// vertical field of view, so a wider picture shows more at the sides.
    Pixels([u32; 2]),
}

/// The largest [`ViewSize::Scale`] the menu offers.
pub const MAX_SCALE: u32 = 4;

impl Default for ViewSize {
    fn default() -> Self {
        ViewSize::Scale(1)
    }
}

impl ViewSize {
    /// The picture's size for a view of `view` pixels.
    pub fn pixels(self, view: [u32; 2]) -> [u32; 2] {
        match self {
            ViewSize::Scale(k) => [view[0] * k, view[1] * k],
            ViewSize::Pixels(size) => size,
        }
    }
}

impl std::str::FromStr for ViewSize {
    type Err = String;

    /// `WxH` in pixels (`1920x1080`), or a scale of the view (`2x`).
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "`{s}` is not a picture size: WIDTHxHEIGHT in pixels (1920x1080) or a scale of the view (2x)"
            )
        };
        let lower = s.trim().to_ascii_lowercase();
        let (a, b) = lower.split_once(['x', '×']).ok_or_else(bad)?;
        if b.is_empty() {
            let k: u32 = a.trim().parse().map_err(|_| bad())?;
            if !(1..=MAX_SCALE).contains(&k) {
                return Err(format!(
                    "a scale of the view is 1x to {MAX_SCALE}x, not {s}"
                ));
            }
            return Ok(ViewSize::Scale(k));
        }
        let w: u32 = a.trim().parse().map_err(|_| bad())?;
        let h: u32 = b.trim().parse().map_err(|_| bad())?;
        if w == 0 || h == 0 {
            return Err(bad());
        }
        Ok(ViewSize::Pixels([w, h]))
    }
}

/// What a `--screenshot` run takes a picture of.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Screenshot {
    /// The PNG to write.
    pub path: PathBuf,
    /// `None`: the whole window; else the 3D view alone, this large.
    pub view: Option<ViewSize>,
}

/// Outcome of a `--screenshot` run, read by `main` after the window closed.
pub type ScreenshotResult = Arc<Mutex<Option<Result<(), String>>>>;

/// The `--screenshot` run, if there is one, and where its outcome goes.
pub(super) struct Screenshots {
    plan: Option<(Screenshot, Stage)>,
    result: ScreenshotResult,
}

impl Screenshots {
    /// A `--screenshot` run when there is one.
    pub(super) fn new(shot: Option<Screenshot>) -> Self {
        Self {
            plan: shot.map(|s| (s, Stage::Loading)),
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
            let saved = window_picture(&image).and_then(|img| save_png(&img, &path));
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
        let Some((shot, stage)) = &mut self.screenshots.plan else {
            return;
        };
        // While the mesh opens and decomposes, the job's frames step the run (as they would
        // in a window someone watches: the decomposition then takes as long as there);
        // afterwards every frame counts.
        if !matches!(stage, Stage::Loading | Stage::Decomposing) {
            ctx.request_repaint();
        }
        if let Stage::Settling(frames) = stage {
            if *frames > 0 {
                *frames -= 1;
                return;
            }
            *stage = Stage::Waiting;
            let shot = shot.clone();
            match shot.view {
                None => self.request_screenshot(ctx, shot.path),
                Some(size) => {
                    let saved = self.save_view_picture(&shot.path, size).map(|_| ());
                    if let Ok(mut slot) = self.screenshots.result.lock() {
                        *slot = Some(saved);
                    }
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
        }
    }

    /// Draws the 3D view alone at `size` (File ▸ Save view as PNG, `--screenshot-view`) and
    /// writes it to `path` as a PNG, all or nothing; returns the picture's size. The view
    /// must have been drawn once, so that its size on screen is known.
    pub fn save_view_picture(&mut self, path: &Path, size: ViewSize) -> Result<[u32; 2], String> {
        let on_screen = self
            .viewport
            .pixel_size()
            .ok_or("the view has not been drawn yet")?;
        let pixels = size.pixels(on_screen);
        let picture = self.viewport.render_image(&self.scene, pixels)?;
        save_png(&picture, path)?;
        Ok(pixels)
    }

    /// File ▸ Save view as PNG answered with `path`: saves the view at the size chosen in
    /// the menu and says so, or shows why not.
    pub(super) fn save_view_to(&mut self, path: PathBuf) {
        match self.save_view_picture(&path, self.view_size) {
            Ok([w, h]) => self.status = format!("View saved to {} ({w}×{h})", path.display()),
            Err(e) => self.error = Some(format!("Saving the view to {}: {e}", path.display())),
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

    /// A job of the `--screenshot` run finished: its name and time go to stderr ("meshseg:
    /// Decomposing table.obj took 0.412 s"), as a batch run's log, and for
    /// `scripts/window-parity.sh`, which compares the window's decomposition with the CLI's.
    pub(super) fn screenshot_job_done(&self, name: &str, elapsed: std::time::Duration) {
        if self.screenshots.plan.is_some() {
            eprintln!("meshseg: {name} took {:.3} s", elapsed.as_secs_f64());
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

/// egui's screenshot of the window as an image.
fn window_picture(image: &egui::ColorImage) -> Result<image::RgbaImage, String> {
    let [w, h] = image.size;
    let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    image::RgbaImage::from_raw(w as u32, h as u32, bytes)
        .ok_or_else(|| "screenshot has the wrong number of pixels".into())
}

/// Writes a picture as a PNG file, all or nothing ([`halfedge::io::write_atomically`]).
fn save_png(img: &image::RgbaImage, path: &Path) -> Result<(), String> {
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| format!("encoding {}: {e}", path.display()))?;
    halfedge::io::write_atomically(path, |w| w.write_all(&png)).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_sizes_parse_and_scale() {
        assert_eq!("2x".parse(), Ok(ViewSize::Scale(2)));
        assert_eq!(" 1920X1080 ".parse(), Ok(ViewSize::Pixels([1920, 1080])));
        assert_eq!("640×480".parse(), Ok(ViewSize::Pixels([640, 480])));
        for bad in ["", "x", "0x", "5x", "0x10", "10x0", "axb", "10", "-1x5"] {
            assert!(bad.parse::<ViewSize>().is_err(), "{bad:?} parsed");
        }
        assert_eq!(ViewSize::Scale(3).pixels([100, 50]), [300, 150]);
        assert_eq!(ViewSize::Pixels([7, 9]).pixels([100, 50]), [7, 9]);
        assert_eq!(ViewSize::default(), ViewSize::Scale(1));
    }
}
