//! The window's own file browser, for when no native file dialog answers (no XDG desktop
//! portal and no zenity: minimal and tiling desktops, ssh -X, containers).
//!
//! One modal window: the current folder's listing (folders first, then the files whose
//! extension the purpose accepts, or every file when "all files" is ticked), a button to the
//! parent folder, and one text field holding a file name or a path, absolute or relative to the
//! folder, which Enter submits. Clicking a folder enters it; clicking a file puts its name in
//! the field, double-clicking chooses it. Choosing a folder that way enters it instead. A save
//! over an existing file asks first. Escape or Cancel closes it choosing nothing.

use std::path::{Path, PathBuf};

use egui::{Key, RichText};

/// What is being chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BrowseFor {
    /// An existing file to open.
    Open,
    /// A file to write (asks before replacing one).
    Save,
    /// A folder to write into.
    Folder,
}

/// What the browser returned this frame.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Browsed {
    /// Still open.
    Pending,
    /// Closed without a choice.
    Cancelled,
    /// This path was chosen.
    Chosen(PathBuf),
}

/// One row of the listing.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Entry {
    name: String,
    folder: bool,
}

/// The browser's state, kept across frames while it is open.
pub struct FileBrowser {
    title: String,
    mode: BrowseFor,
    folder: PathBuf,
    /// The text field: a name in `folder`, or a path.
    typed: String,
    extensions: Vec<String>,
    all_files: bool,
    entries: Vec<Entry>,
    /// Why the folder could not be listed, or why the typed path was refused.
    problem: Option<String>,
    /// A file a save would replace, waiting for the user's yes.
    replace: Option<PathBuf>,
    /// The text field takes the keyboard when the browser opens.
    focus_field: bool,
}

impl FileBrowser {
    /// A browser titled `title` for `mode`, listing `folder` (the current folder when it
    /// cannot be read), its field holding `file_name`, showing files ending in one of
    /// `extensions` (any file when empty).
    pub fn new(
        title: &str,
        mode: BrowseFor,
        folder: PathBuf,
        file_name: &str,
        extensions: &[&str],
    ) -> Self {
        let mut out = Self {
            title: title.to_owned(),
            mode,
            folder: normalised(&folder),
            typed: file_name.to_owned(),
            extensions: extensions.iter().map(|e| e.to_ascii_lowercase()).collect(),
            all_files: extensions.is_empty(),
            entries: Vec::new(),
            problem: None,
            replace: None,
            focus_field: true,
        };
        out.list();
        out
    }

    /// The folder listed.
    pub fn folder(&self) -> &Path {
        &self.folder
    }

    /// The text field's content.
    pub fn typed(&self) -> &str {
        &self.typed
    }

    /// Reads the folder's entries again.
    fn list(&mut self) {
        self.entries.clear();
        self.problem = None;
        let read = match std::fs::read_dir(&self.folder) {
            Ok(read) => read,
            Err(e) => {
                self.problem = Some(format!("cannot list {}: {e}", self.folder.display()));
                return;
            }
        };
        for entry in read.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') {
                continue;
            }
            // Follows links, so that a link to a folder is entered.
            let folder = entry.path().is_dir();
            if folder || self.all_files || self.accepts(&name) {
                self.entries.push(Entry { name, folder });
            }
        }
        self.entries.sort_by(|a, b| {
            (!a.folder, a.name.to_lowercase()).cmp(&(!b.folder, b.name.to_lowercase()))
        });
    }

    fn accepts(&self, name: &str) -> bool {
        let lower = name.to_ascii_lowercase();
        self.extensions
            .iter()
            .any(|e| lower.ends_with(&format!(".{e}")))
    }

    fn enter(&mut self, folder: PathBuf) {
        self.folder = normalised(&folder);
        if self.mode != BrowseFor::Folder {
            // The name stays for a save; a path typed into the field does not.
            if Path::new(&self.typed).components().count() > 1 {
                self.typed.clear();
            }
        } else {
            self.typed.clear();
        }
        self.list();
    }

    /// The path the field names: itself when absolute, else in the folder; the folder itself
    /// for an empty field.
    fn target(&self) -> PathBuf {
        let typed = self.typed.trim();
        if typed.is_empty() {
            return self.folder.clone();
        }
        let typed = expand_home(typed);
        normalised(&self.folder.join(typed))
    }

    /// Tries to choose what the field names: enters a folder (except when choosing one),
    /// refuses what cannot be, asks before a save replaces a file.
    fn submit(&mut self) -> Browsed {
        let path = self.target();
        self.problem = None;
        match self.mode {
            BrowseFor::Folder => {
                if path.is_dir() {
                    return Browsed::Chosen(path);
                }
                self.problem = Some(format!("{} is not a folder", path.display()));
            }
            BrowseFor::Open => {
                if path.is_dir() {
                    self.enter(path);
                } else if path.is_file() {
                    return Browsed::Chosen(path);
                } else {
                    self.problem = Some(format!("{} does not exist", path.display()));
                }
            }
            BrowseFor::Save => {
                if path.is_dir() {
                    self.enter(path);
                } else if !path.parent().is_some_and(Path::is_dir) {
                    self.problem = Some(format!("no folder {}", parent_text(&path)));
                } else if path.exists() {
                    self.replace = Some(path);
                } else {
                    return Browsed::Chosen(path);
                }
            }
        }
        // The field keeps the keyboard: Enter took it away, and the next try is typed there.
        self.focus_field = true;
        Browsed::Pending
    }

    /// Makes the folder the field names (a name in the folder listed, or a path) and enters
    /// it, so that a save can go into a new folder; says why where it cannot.
    fn make_folder(&mut self) {
        if self.typed.trim().is_empty() {
            self.problem = Some("type the new folder's name in the field first".into());
            return;
        }
        let path = self.target();
        if path.is_dir() {
            return self.enter(path);
        }
        match std::fs::create_dir_all(&path) {
            Ok(()) => self.enter(path),
            Err(e) => self.problem = Some(format!("cannot make {}: {e}", path.display())),
        }
        self.focus_field = true;
    }

    /// Draws the browser; returns what was chosen this frame.
    pub fn show(&mut self, ctx: &egui::Context) -> Browsed {
        if let Some(path) = self.replace.clone() {
            return self.ask_replace(ctx, path);
        }
        let mut outcome = Browsed::Pending;
        let modal = egui::Modal::new(egui::Id::unique("meshseg file browser")).show(ctx, |ui| {
            ui.set_width(560.0);
            ui.heading(&self.title);
            self.folder_bar(ui);
            ui.separator();
            if let Some((entry, double)) = self.listing(ui) {
                if entry.folder {
                    self.enter(self.folder.join(&entry.name));
                } else {
                    self.typed = entry.name;
                    if double {
                        outcome = self.submit();
                    }
                }
            }
            ui.separator();
            let entered = self.name_field(ui);
            if let Some(problem) = &self.problem {
                ui.colored_label(ui.visuals().error_fg_color, problem);
            }
            self.buttons(ui, entered, &mut outcome)
        });
        if outcome == Browsed::Pending && (modal.inner || modal.should_close()) {
            outcome = Browsed::Cancelled;
        }
        if outcome == Browsed::Pending && self.replace.is_some() {
            ctx.request_repaint();
        }
        outcome
    }

    /// The "Replace?" question for `path`, which a save would overwrite: Replace chooses it,
    /// Keep it goes back to the browser.
    fn ask_replace(&mut self, ctx: &egui::Context, path: PathBuf) -> Browsed {
        let mut outcome = Browsed::Pending;
        egui::Modal::new(egui::Id::unique("meshseg replace file")).show(ctx, |ui| {
            ui.label(format!("{} exists. Replace it?", path.display()));
            ui.horizontal(|ui| {
                if ui.button("Replace").clicked() || ui.input(|i| i.key_pressed(Key::Enter)) {
                    outcome = Browsed::Chosen(path.clone());
                }
                if ui.button("Keep it").clicked() || ui.input(|i| i.key_pressed(Key::Escape)) {
                    self.replace = None;
                    self.focus_field = true;
                }
            });
        });
        outcome
    }

    /// The Up button and the folder shown.
    fn folder_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let up = self.folder.parent().map(Path::to_path_buf);
            if ui
                .add_enabled(up.is_some(), egui::Button::new("Up"))
                .on_hover_text("The parent folder")
                .clicked()
                && let Some(up) = up
            {
                self.enter(up);
            }
            ui.label(RichText::new(self.folder.display().to_string()).monospace());
        });
    }

    /// The folder's listing; returns the entry clicked, and whether twice.
    fn listing(&self, ui: &mut egui::Ui) -> Option<(Entry, bool)> {
        let mut clicked: Option<(Entry, bool)> = None;
        egui::ScrollArea::vertical()
            .max_height(320.0)
            .auto_shrink([false, false])
            .show(ui, |ui| {
                for entry in &self.entries {
                    let text = if entry.folder {
                        format!("{}/", entry.name)
                    } else {
                        entry.name.clone()
                    };
                    let selected = !entry.folder && entry.name == self.typed;
                    let r = ui.selectable_label(selected, text);
                    if r.double_clicked() {
                        clicked = Some((entry.clone(), true));
                    } else if r.clicked() {
                        clicked = Some((entry.clone(), false));
                    }
                }
                if self.entries.is_empty() && self.problem.is_none() {
                    ui.weak("(nothing here to choose)");
                }
            });
        clicked
    }

    /// The text field (focused when the browser opened); returns whether Enter submitted it.
    fn name_field(&mut self, ui: &mut egui::Ui) -> bool {
        let hint = match self.mode {
            BrowseFor::Folder => "a folder (empty: this one)",
            _ => "a file name or a path",
        };
        let field = ui.add(
            egui::TextEdit::singleline(&mut self.typed)
                .hint_text(hint)
                .desired_width(f32::INFINITY),
        );
        if self.focus_field {
            field.request_focus();
            self.focus_field = false;
        }
        field.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter))
    }

    /// The action (Open, Save, Choose this folder: also what `entered` asks), Cancel, New
    /// folder and "all files"; sets `outcome` when the action chose; returns whether Cancel
    /// was clicked.
    fn buttons(&mut self, ui: &mut egui::Ui, entered: bool, outcome: &mut Browsed) -> bool {
        let mut cancel = false;
        ui.horizontal(|ui| {
            let action = match self.mode {
                BrowseFor::Open => "Open",
                BrowseFor::Save => "Save",
                BrowseFor::Folder => "Choose this folder",
            };
            if ui.button(action).clicked() || entered {
                *outcome = self.submit();
            }
            cancel = ui.button("Cancel").clicked();
            if self.mode != BrowseFor::Open
                && ui
                    .button("New folder")
                    .on_hover_text("Make the folder named in the field, and enter it")
                    .clicked()
            {
                self.make_folder();
            }
            if !self.extensions.is_empty() {
                let before = self.all_files;
                ui.checkbox(&mut self.all_files, "all files")
                    .on_hover_text(format!(
                        "Show every file, not only .{}",
                        self.extensions.join(", .")
                    ));
                if before != self.all_files {
                    self.list();
                }
            }
        });
        cancel
    }
}

/// `path` made absolute (from the current folder) and without `.` and `..` components, as
/// far as that can be done without the file system: `a/b/../c` is `a/c`.
pub fn normalised(path: &Path) -> PathBuf {
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .unwrap_or_else(|_| PathBuf::from("/"))
            .join(path)
    };
    let mut out = PathBuf::new();
    for c in absolute.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

fn expand_home(typed: &str) -> PathBuf {
    match typed.strip_prefix("~/") {
        Some(rest) => std::env::var_os("HOME")
            .map_or_else(|| PathBuf::from(typed), |h| PathBuf::from(h).join(rest)),
        None => PathBuf::from(typed),
    }
}

fn parent_text(path: &Path) -> String {
    path.parent()
        .map_or_else(|| "/".into(), |p| p.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("meshseg-browser-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).expect("a temporary folder");
        std::fs::write(dir.join("a.obj"), "").expect("a file");
        std::fs::write(dir.join("b.txt"), "").expect("a file");
        std::fs::write(dir.join(".hidden.obj"), "").expect("a file");
        dir
    }

    #[test]
    fn paths_are_normalised_without_the_file_system() {
        assert_eq!(
            normalised(Path::new("/a/b/../c/./d")),
            PathBuf::from("/a/c/d")
        );
        assert_eq!(normalised(Path::new("/..")), PathBuf::from("/"));
        assert!(normalised(Path::new("x")).is_absolute());
    }

    #[test]
    fn the_listing_has_folders_first_and_filters_by_extension() {
        let dir = scratch("list");
        let mut b = FileBrowser::new("t", BrowseFor::Open, dir.clone(), "", &["obj"]);
        let names: Vec<(&str, bool)> = b
            .entries
            .iter()
            .map(|e| (e.name.as_str(), e.folder))
            .collect();
        assert_eq!(names, [("sub", true), ("a.obj", false)]);
        b.all_files = true;
        b.list();
        assert_eq!(b.entries.len(), 3, "b.txt too, never the hidden file");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn submitting_opens_files_enters_folders_and_refuses_what_is_missing() {
        let dir = scratch("submit");
        let mut b = FileBrowser::new("t", BrowseFor::Open, dir.clone(), "a.obj", &["obj"]);
        assert_eq!(b.submit(), Browsed::Chosen(dir.join("a.obj")));
        b.typed = "sub".into();
        assert_eq!(b.submit(), Browsed::Pending);
        assert_eq!(b.folder(), dir.join("sub"));
        b.typed = "../missing.obj".into();
        assert_eq!(b.submit(), Browsed::Pending);
        assert!(
            b.problem
                .as_deref()
                .is_some_and(|p| p.contains("does not exist"))
        );
        // An absolute path is taken as it is.
        b.typed = dir.join("a.obj").display().to_string();
        assert_eq!(b.submit(), Browsed::Chosen(dir.join("a.obj")));

        let mut s = FileBrowser::new("t", BrowseFor::Save, dir.clone(), "new.ply", &["ply"]);
        assert_eq!(s.submit(), Browsed::Chosen(dir.join("new.ply")));
        s.typed = "a.obj".into();
        assert_eq!(
            s.submit(),
            Browsed::Pending,
            "an existing file is not replaced at once"
        );
        assert_eq!(s.replace, Some(dir.join("a.obj")));
        s.typed = "nowhere/x.ply".into();
        s.replace = None;
        assert_eq!(s.submit(), Browsed::Pending);
        assert!(
            s.problem
                .as_deref()
                .is_some_and(|p| p.contains("no folder"))
        );

        let mut f = FileBrowser::new("t", BrowseFor::Folder, dir.clone(), "", &[]);
        assert_eq!(
            f.submit(),
            Browsed::Chosen(dir.clone()),
            "empty: this folder"
        );
        f.typed = "a.obj".into();
        assert_eq!(f.submit(), Browsed::Pending);
        // A folder that is not there yet is made, and entered.
        f.typed = "parts/new".into();
        f.make_folder();
        assert!(dir.join("parts/new").is_dir(), "made");
        assert_eq!(f.folder(), dir.join("parts/new"));
        assert_eq!(f.submit(), Browsed::Chosen(dir.join("parts/new")));
        f.typed = String::new();
        f.make_folder();
        assert!(f.problem.as_deref().is_some_and(|p| p.contains("name")));
        std::fs::remove_dir_all(&dir).ok();
    }
}
