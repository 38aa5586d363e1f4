//! Native file dialogs and the fallback to the window's own browser.
//!
//! Open, Export and Save screenshot ask for a path through [`MeshsegApp::ask_path`]: with
//! the native dialog (rfd: the XDG desktop portal, else zenity) where one may answer, on a
//! thread of its own so the view keeps drawing behind it; else, or once a native dialog
//! failed or answered "nothing" sooner than a person could ([`DIALOG_NEVER_SHOWN`]), with
//! the window's own [`FileBrowser`]. At most one dialog or browser is open at a time, and
//! while one is the keys are not shortcuts. Every dialog opens in the folder the last one
//! chose in ([`MeshsegApp::start_folder`]). A chosen path goes to what its
//! [`DialogPurpose`] says ([`MeshsegApp::answer`]); a file dropped on the window opens.

use std::path::{Path, PathBuf};
use std::sync::mpsc::TryRecvError;
use std::time::{Duration, Instant};

use super::file_browser::{self, BrowseFor, Browsed, FileBrowser};
use super::{Export, MeshsegApp, edit};
use crate::export;

/// Where a file dialog's answer goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogPurpose {
    /// A mesh to open.
    Open,
    /// A segmentation of the selected model to open.
    OpenSeg,
    /// A reference segmentation to compare with.
    Reference,
    /// Where to export the selected model's patches.
    Export(Export),
    /// Where to save a screenshot.
    Screenshot,
    /// Where to save a picture of the 3D view alone.
    ViewPicture,
}

/// A native dialog that answers "nothing chosen" sooner than this after it opened was never
/// shown: no person cancels that fast.
const DIALOG_NEVER_SHOWN: Duration = Duration::from_millis(400);

/// Whether a native file dialog may answer: rfd asks the XDG desktop portal over the session
/// bus, then falls back to zenity. `MESHSEG_FILE_DIALOG=builtin` always uses the window's own.
pub(super) fn native_dialog_may_answer() -> bool {
    if std::env::var("MESHSEG_FILE_DIALOG").is_ok_and(|v| v == "builtin") {
        return false;
    }
    let bus = std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|a| !a.is_empty());
    let zenity = std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join("zenity").is_file()));
    bus || zenity
}

impl MeshsegApp {
    /// What a dialog for `purpose` shows: its title, the file name it proposes, the
    /// extensions it lists, and whether it picks a file to open, one to write or a folder.
    fn dialog_plan(
        &self,
        purpose: DialogPurpose,
    ) -> (&'static str, String, &'static [&'static str], BrowseFor) {
        let stem = self
            .selected_record()
            .map_or("model", |r| r.export_name.as_str());
        match purpose {
            DialogPurpose::Open => (
                "Open a mesh",
                String::new(),
                &["obj", "off", "ply", "stl"],
                BrowseFor::Open,
            ),
            DialogPurpose::OpenSeg => (
                "Open a segmentation of the model",
                String::new(),
                &["seg"],
                BrowseFor::Open,
            ),
            DialogPurpose::Reference => (
                "Open a reference segmentation",
                String::new(),
                &["seg"],
                BrowseFor::Open,
            ),
            DialogPurpose::Export(Export::Seg) => (
                "Export the segmentation",
                export::seg_file_name(stem),
                &["seg"],
                BrowseFor::Save,
            ),
            DialogPurpose::Export(Export::Coloured) => (
                "Export coloured by patch",
                export::coloured_file_name(stem),
                &["ply", "obj", "off"],
                BrowseFor::Save,
            ),
            DialogPurpose::Export(Export::Parts) => (
                "Folder for the parts",
                String::new(),
                &[],
                BrowseFor::Folder,
            ),
            DialogPurpose::Screenshot => (
                "Save a screenshot",
                "meshseg.png".into(),
                &["png"],
                BrowseFor::Save,
            ),
            DialogPurpose::ViewPicture => (
                "Save the view as PNG",
                format!("{stem}-view.png"),
                &["png"],
                BrowseFor::Save,
            ),
        }
    }

    /// Asks where `purpose` goes: with the native dialog where one may answer, else (or when
    /// it did not) with the window's own browser.
    pub(super) fn ask_path(&mut self, ctx: &egui::Context, purpose: DialogPurpose) {
        if self.dialog.is_some() || self.browser.is_some() {
            return;
        }
        if !self.native_dialogs {
            // Drawn from the next frame on.
            ctx.request_repaint();
            return self.open_browser(purpose);
        }
        let (title, file_name, extensions, mode) = self.dialog_plan(purpose);
        let (tx, rx) = std::sync::mpsc::channel();
        let wake = ctx.clone();
        let mut dialog = (rfd::FileDialog::new())
            .set_title(title)
            .set_directory(self.start_folder());
        if !file_name.is_empty() {
            dialog = dialog.set_file_name(file_name);
        }
        if !extensions.is_empty() {
            dialog = dialog.add_filter(title, extensions);
        }
        // A native dialog blocks its thread: it runs on one of its own so the view keeps
        // drawing behind it.
        let spawned = std::thread::Builder::new()
            .name("meshseg file dialog".into())
            .spawn(move || {
                let path = match mode {
                    BrowseFor::Open => dialog.pick_file(),
                    BrowseFor::Folder => dialog.pick_folder(),
                    BrowseFor::Save => dialog.save_file(),
                };
                let _ = tx.send(path);
                wake.request_repaint();
            });
        match spawned {
            Ok(_) => self.dialog = Some((purpose, rx, Instant::now())),
            Err(e) => {
                self.status = format!("No file dialog ({e}): using the built-in browser");
                self.native_dialogs = false;
                ctx.request_repaint();
                self.open_browser(purpose);
            }
        }
    }

    /// The folder a dialog opens in: the last one a dialog chose in, else that of the last
    /// file opened, else the current one.
    fn start_folder(&self) -> PathBuf {
        (self.last_folder.as_deref().into_iter())
            .chain(self.recent.first().and_then(|p| p.parent()))
            .find(|p| p.is_dir())
            .map_or_else(
                || std::env::current_dir().unwrap_or_else(|_| PathBuf::from("/")),
                Path::to_path_buf,
            )
    }

    /// Opens the window's own browser for `purpose`, in [`MeshsegApp::start_folder`].
    fn open_browser(&mut self, purpose: DialogPurpose) {
        let (title, file_name, extensions, mode) = self.dialog_plan(purpose);
        let folder = self.start_folder();
        let browser = FileBrowser::new(title, mode, folder, &file_name, extensions);
        self.browser = Some((purpose, browser));
    }

    pub(super) fn poll_dialog(&mut self, ctx: &egui::Context) {
        if let Some((purpose, browser)) = &mut self.browser {
            let purpose = *purpose;
            match browser.show(ctx) {
                Browsed::Pending => {}
                Browsed::Cancelled => self.browser = None,
                Browsed::Chosen(path) => {
                    self.browser = None;
                    self.answer(ctx, purpose, path);
                }
            }
        }
        let Some((_, rx, _)) = &self.dialog else {
            return;
        };
        let path = match rx.try_recv() {
            Ok(path) => path,
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => None,
        };
        let Some((purpose, _, opened)) = self.dialog.take() else {
            return;
        };
        match path {
            Some(path) => self.answer(ctx, purpose, path),
            None if opened.elapsed() < DIALOG_NEVER_SHOWN => {
                // No portal or zenity answered: from now on the window's own browser.
                self.native_dialogs = false;
                self.status =
                    "No file dialog answered (no desktop portal or zenity): using the built-in browser"
                        .into();
                ctx.request_repaint();
                self.open_browser(purpose);
            }
            None => {}
        }
    }

    /// Does what the chosen `path` was asked for.
    fn answer(&mut self, ctx: &egui::Context, purpose: DialogPurpose, path: PathBuf) {
        // The next dialog opens where this one chose.
        let folder = if matches!(purpose, DialogPurpose::Export(Export::Parts)) {
            Some(path.as_path())
        } else {
            path.parent()
        };
        self.last_folder = folder.map(file_browser::normalised);
        match purpose {
            DialogPurpose::Open => self.open(ctx, path),
            DialogPurpose::OpenSeg => self.run_edit(ctx, edit::EditCommand::OpenSeg(path)),
            DialogPurpose::Reference => self.run_edit(ctx, edit::EditCommand::LoadReference(path)),
            DialogPurpose::Export(kind) => self.export(ctx, kind, path),
            DialogPurpose::Screenshot => self.request_screenshot(ctx, path),
            DialogPurpose::ViewPicture => self.save_view_to(path),
        }
    }

    pub(super) fn take_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if let Some(path) = dropped.into_iter().next() {
            self.open(ctx, path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::{Launch, Persisted};

    /// Keys typed while a native file dialog is on its way (its window not shown yet, or
    /// about to fail over to the built-in browser) are meant for it, not shortcuts.
    #[test]
    fn no_shortcut_fires_while_a_native_file_dialog_is_open() {
        let ctx = egui::Context::default();
        let mut app = MeshsegApp::new(&ctx, None, Persisted::default(), Launch::default());
        let press = |key| egui::RawInput {
            events: vec![egui::Event::Key {
                key,
                physical_key: None,
                pressed: true,
                repeat: false,
                modifiers: egui::Modifiers::NONE,
            }],
            ..Default::default()
        };
        let faces = app.scene.options.faces;
        let (answer, pending) = std::sync::mpsc::channel();
        app.dialog = Some((DialogPurpose::Open, pending, Instant::now()));
        // The output's texture deltas are for a painter; none here.
        let frame = |app: &mut MeshsegApp, key| {
            ctx.run_ui(press(key), |ui| app.ui(ui))
                .textures_delta
                .clear();
        };
        frame(&mut app, egui::Key::F);
        assert_eq!(app.scene.options.faces, faces, "F went to the dialog");
        assert!(app.dialog.is_some(), "still waiting for its answer");
        // Answered (nothing chosen), the letters are shortcuts again.
        drop(answer);
        app.dialog = None;
        frame(&mut app, egui::Key::F);
        assert_eq!(app.scene.options.faces, !faces, "F toggles the faces");
    }

    /// Every dialog opens in the folder the last one chose in, whatever it was for.
    #[test]
    fn dialogs_open_in_the_last_folder_used() {
        let ctx = egui::Context::default();
        let mut app = MeshsegApp::new(&ctx, None, Persisted::default(), Launch::default());
        let dir = std::env::temp_dir().join(format!("meshseg-last-folder-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("parts")).expect("a temporary folder");
        let here = std::env::current_dir().expect("a current folder");
        assert_eq!(app.start_folder(), here, "nothing chosen or opened yet");
        // A save chosen in `dir` (nothing to export: it only reports why).
        app.answer(&ctx, DialogPurpose::Export(Export::Seg), dir.join("x.seg"));
        assert_eq!(app.start_folder(), dir);
        app.open_browser(DialogPurpose::Open);
        let browser = app.browser.take().expect("the browser opened");
        assert_eq!(browser.1.folder(), dir, "Open starts where the save went");
        // A folder chosen for the parts is itself where the next dialog opens.
        app.answer(
            &ctx,
            DialogPurpose::Export(Export::Parts),
            dir.join("parts"),
        );
        assert_eq!(app.start_folder(), dir.join("parts"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
