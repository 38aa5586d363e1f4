//! The meshseg window.
//!
//! `meshseg [MESH [TEXTURE]] [--screenshot FILE | --screenshot-view FILE [--view-size SIZE]]`:
//! opens MESH (default `assets/genus4.obj`, looked up in the working directory, then beside
//! the sources) with TEXTURE or the texture its OBJ names. With `--screenshot FILE` it
//! decomposes the mesh, writes a PNG of the window to FILE and exits; `--screenshot-view`
//! writes the 3D view alone, at SIZE (`WIDTHxHEIGHT` in pixels, or `2x` the view; default
//! the view's size).

use std::path::PathBuf;

use anyhow::{Context as _, bail};
use meshseg::gui::{Launch, MeshsegApp, Persisted, Screenshot, ViewSize};

const USAGE: &str = "usage: meshseg [MESH [TEXTURE]] \
    [--screenshot FILE.png | --screenshot-view FILE.png [--view-size WIDTHxHEIGHT|2x]]";

fn default_mesh() -> PathBuf {
    let here = PathBuf::from("assets/genus4.obj");
    if here.is_file() {
        return here;
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/genus4.obj")
}

fn parse_args() -> anyhow::Result<Launch> {
    let mut launch = Launch::default();
    let mut positional = Vec::new();
    let mut view_size = None;
    let mut view_shot = false;
    let mut args = std::env::args_os().skip(1);
    while let Some(arg) = args.next() {
        match arg.to_str() {
            Some(flag @ ("--screenshot" | "--screenshot-view")) => {
                let file = args
                    .next()
                    .with_context(|| format!("{flag} needs a file name"))?;
                if launch.screenshot.is_some() {
                    bail!("one of --screenshot and --screenshot-view, once");
                }
                view_shot = flag == "--screenshot-view";
                launch.screenshot = Some(Screenshot {
                    path: file.into(),
                    view: None,
                });
            }
            Some("--view-size") => {
                let size = args.next().context("--view-size needs a size")?;
                let size = size.to_string_lossy();
                view_size = Some(
                    size.parse::<ViewSize>()
                        .map_err(|e| anyhow::anyhow!("--view-size: {e}"))?,
                );
            }
            Some("-h" | "--help") => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            Some(s) if s.starts_with("--") => bail!("unknown option {s}\n{USAGE}"),
            _ => positional.push(PathBuf::from(arg)),
        }
    }
    match &mut launch.screenshot {
        Some(shot) if view_shot => shot.view = Some(view_size.unwrap_or_default()),
        _ if view_size.is_some() => bail!("--view-size goes with --screenshot-view"),
        _ => {}
    }
    if positional.len() > 2 {
        bail!(
            "at most a mesh and a texture, got {} files",
            positional.len()
        );
    }
    let mut positional = positional.into_iter();
    launch.mesh = Some(positional.next().unwrap_or_else(default_mesh));
    launch.texture = positional.next();
    Ok(launch)
}

fn main() -> anyhow::Result<()> {
    // SAFETY: first thing in `main`, before any other thread starts.
    unsafe { meshseg::render::quiet_vulkan_probes() };
    let launch = parse_args()?;
    let screenshot = launch.screenshot.is_some();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("meshseg")
            .with_app_id("meshseg")
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        // A screenshot run shows the defaults, not the last session's window and toggles.
        persist_window: !screenshot,
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: meshseg::gui::wgpu_setup(),
            ..Default::default()
        },
        ..Default::default()
    };
    let result_slot = std::sync::Arc::new(std::sync::Mutex::new(None));
    let slot = result_slot.clone();
    eframe::run_native(
        "meshseg",
        options,
        Box::new(move |cc| {
            let persisted = match cc.storage {
                Some(storage) if !screenshot => {
                    eframe::get_value(storage, eframe::APP_KEY).unwrap_or_default()
                }
                _ => Persisted::default(),
            };
            let app = MeshsegApp::new(
                &cc.egui_ctx,
                cc.wgpu_render_state.clone(),
                persisted,
                launch,
            );
            if let Ok(mut s) = slot.lock() {
                *s = Some(app.screenshot_result());
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("could not open the window: {e}"))?;
    if screenshot {
        let outcome = result_slot
            .lock()
            .ok()
            .and_then(|s| s.clone())
            .and_then(|r| r.lock().ok().and_then(|r| r.clone()));
        match outcome {
            Some(Ok(())) => {}
            Some(Err(e)) => bail!("screenshot failed: {e}"),
            None => bail!("the window closed before the screenshot was taken"),
        }
    }
    Ok(())
}
