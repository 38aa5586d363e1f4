//! What the window's tests (`gui.rs`, `gui_edit.rs`) share: the render state and the
//! harness around the app, waiting for the worker, clicking a label, and the snapshots. Each
//! test file includes it as a module and uses a part of it.

#![allow(dead_code)]

use std::path::Path;
use std::time::{Duration, Instant};

use egui_kittest::kittest::Queryable;
use egui_kittest::{Harness, SnapshotOptions};
use meshseg::gui::{Launch, MeshsegApp, Persisted};

/// A render state for the harness and the app, or `None` (test skipped) when no adapter
/// exists and `CI` is unset; with `CI` set a missing adapter fails the test.
pub fn render_state() -> Option<egui_wgpu::RenderState> {
    render_state_with(None)
}

/// [`render_state`], with the device's `max_buffer_size` lowered to `max_buffer` if given.
pub fn render_state_with(max_buffer: Option<u64>) -> Option<egui_wgpu::RenderState> {
    let instance = wgpu::Instance::default();
    if let Err(e) = meshseg::render::request_adapter(&instance) {
        if std::env::var_os("CI").is_none() {
            eprintln!("SKIPPED: no GPU adapter ({e}); set CI=1 to make this a failure");
            return None;
        }
        panic!("no GPU adapter in CI: {e}");
    }
    // kittest's setup (software adapters first) with the device the app asks for.
    let mut setup = egui_kittest::wgpu::default_wgpu_setup();
    if let egui_wgpu::WgpuSetup::CreateNew(create) = &mut setup {
        create.device_descriptor = std::sync::Arc::new(move |adapter| {
            let mut descriptor = meshseg::render::device_descriptor(adapter);
            if let Some(bytes) = max_buffer {
                descriptor.required_limits.max_buffer_size = bytes;
            }
            descriptor
        });
    }
    Some(egui_kittest::wgpu::create_render_state(
        setup,
        egui_wgpu::RendererOptions::PREDICTABLE,
    ))
}

/// The window around a fresh app, or `None` (skipped) as [`render_state`].
pub fn harness(launch: Launch) -> Option<Harness<'static, MeshsegApp>> {
    harness_on(render_state()?, launch)
}

/// [`harness`] on the render state `rs`.
pub fn harness_on(
    rs: egui_wgpu::RenderState,
    launch: Launch,
) -> Option<Harness<'static, MeshsegApp>> {
    let ctx = egui::Context::default();
    let app = MeshsegApp::new(&ctx, Some(rs.clone()), Persisted::default(), launch);
    let harness = Harness::builder()
        .with_size([1280.0, 800.0])
        .with_max_steps(10_000)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut MeshsegApp| app.ui(ui), app);
    Some(harness)
}

/// Steps until no job runs (the worker's result has been applied).
pub fn settle(h: &mut Harness<'_, MeshsegApp>) {
    let deadline = Instant::now() + Duration::from_secs(300);
    h.step();
    while h.state().busy() {
        assert!(Instant::now() < deadline, "job did not finish");
        std::thread::sleep(Duration::from_millis(5));
        h.step();
    }
    h.step();
    h.step();
    assert_eq!(h.state().error, None, "no error expected");
}

/// Clicks the widget labelled `label` and waits for the job it starts.
pub fn click(h: &mut Harness<'_, MeshsegApp>, label: &str) {
    h.get_by_label(label).click();
    settle(h);
}

/// How close a snapshot must be to its committed image.
pub fn snapshot_options() -> SnapshotOptions {
    // Software rasterisers and GPUs differ in the last bit of shading and antialiasing; the
    // scene-state assertions beside each snapshot carry the exact checks.
    SnapshotOptions::new()
        .threshold(6.0)
        .max_failed_pixels(2000)
        .output_path(Path::new(env!("CARGO_MANIFEST_DIR")).join("snapshots"))
}

/// Height in pixels of the status bar at the window's bottom, left out of snapshots.
pub const STATUS_BAR_PX: u32 = 40;

/// Compares the window, less its status bar, with `tests/snapshots/{name}.png`. The status bar
/// reports timings and the path the test was run from, which differ from machine to machine;
/// tests check its text through `status` instead.
#[track_caller]
pub fn snapshot(h: &mut Harness<'_, MeshsegApp>, name: &str) {
    let image = h.render().expect("the harness renders");
    let (w, ht) = image.dimensions();
    let body = image::imageops::crop_imm(&image, 0, 0, w, ht - STATUS_BAR_PX).to_image();
    egui_kittest::image_snapshot_options(&body, name, &snapshot_options());
}
