//! One input's outputs, written all or none.
//!
//! Every output is first written under a temporary name beside its final place, and the set
//! is renamed into place only once each of its files is written. A run that fails or is
//! cancelled part of the way (a full disk, a folder where a file should go, Ctrl-C) removes
//! what it staged and leaves the outputs of an earlier run as they were, rather than some
//! files new and the others old. Only a failing rename, after every file is written, can
//! leave a mix; the error then names the file.
//!
//! A single file is staged as `.meshseg-<pid>-<tag>-<name>` in its own folder: the same extension,
//! so the writers pick the same format. A folder of files that refer to one another (an OBJ
//! part names its `.mtl` beside it, and the `.mtl` its texture by a relative path) is staged
//! as a sibling folder, at the same depth, under the final file names, and each of its files
//! is moved into the final folder on commit.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// The staged files of one input, removed when dropped uncommitted.
#[derive(Debug)]
pub struct Staging {
    /// Part of every temporary name, so that inputs staging into one folder at once (with
    /// `--jobs`) keep apart.
    tag: String,
    /// Single files: (temporary, final), in the order staged.
    files: Vec<(PathBuf, PathBuf)>,
    /// Staged folders: (temporary, final).
    folders: Vec<(PathBuf, PathBuf)>,
}

/// The temporary name of a file or folder staged for `path`: `.meshseg-<pid>-<tag>-<name>`.
fn staged_path(path: &Path, tag: &str) -> Result<PathBuf> {
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file path", path.display()))?;
    let mut staged = std::ffi::OsString::from(format!(".meshseg-{}-{tag}-", std::process::id()));
    staged.push(name);
    Ok(path.with_file_name(staged))
}

/// Refuses a final path that a rename cannot replace: an existing folder.
fn check_file_target(path: &Path) -> Result<()> {
    if path.is_dir() {
        bail!(
            "{}: is a folder, not a file (refusing to write over it)",
            path.display()
        );
    }
    Ok(())
}

impl Staging {
    /// An empty set whose temporary names carry `tag` (the input's output name).
    pub fn new(tag: &str) -> Self {
        Staging {
            tag: tag.to_string(),
            files: Vec::new(),
            folders: Vec::new(),
        }
    }

    /// Writes the file that will be `path` on commit: `write` is given the temporary path
    /// (same folder, same extension) and must leave the whole file there.
    pub fn file(&mut self, path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
        check_file_target(path)?;
        let staged = staged_path(path, &self.tag)?;
        // Registered first, so that a writer failing half-way is cleaned up too.
        self.files.push((staged.clone(), path.to_path_buf()));
        write(&staged).with_context(|| format!("{}: cannot write", path.display()))
    }

    /// The temporary folder whose files will be moved into `folder` on commit (made on the
    /// first call for that folder).
    pub fn folder(&mut self, folder: &Path) -> Result<PathBuf> {
        if let Some((staged, _)) = self.folders.iter().find(|(_, f)| f == folder) {
            return Ok(staged.clone());
        }
        let staged = staged_path(folder, &self.tag)?;
        // A leftover of a run killed in the middle (same process id): its files are not
        // anybody's outputs.
        if staged.exists() {
            std::fs::remove_dir_all(&staged)
                .with_context(|| format!("{}: cannot clear the folder", staged.display()))?;
        }
        std::fs::create_dir(&staged)
            .with_context(|| format!("{}: cannot create the folder", staged.display()))?;
        self.folders.push((staged.clone(), folder.to_path_buf()));
        Ok(staged)
    }

    /// Moves every staged file to its final place: the folders' files first, then the single
    /// files in the order they were staged. Returns the final paths of the folders' files.
    pub fn commit(mut self) -> Result<Vec<PathBuf>> {
        let mut moved = Vec::new();
        // On an error, `drop` removes what is still staged.
        for (staged, folder) in &self.folders {
            let mut entries: Vec<PathBuf> = std::fs::read_dir(staged)
                .and_then(|entries| entries.map(|e| e.map(|e| e.path())).collect())
                .with_context(|| format!("{}: cannot list", staged.display()))?;
            entries.sort();
            for from in entries {
                let Some(name) = from.file_name() else {
                    continue;
                };
                let to = folder.join(name);
                check_file_target(&to)?;
                std::fs::rename(&from, &to)
                    .with_context(|| format!("{}: cannot write", to.display()))?;
                moved.push(to);
            }
        }
        while !self.files.is_empty() {
            let (staged, path) = self.files.remove(0);
            if let Err(e) = std::fs::rename(&staged, &path) {
                let _ = std::fs::remove_file(&staged);
                return Err(e).with_context(|| format!("{}: cannot write", path.display()));
            }
        }
        Ok(moved)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // Best effort: the error that stopped the run is the one worth reporting.
        for (staged, _) in &self.files {
            let _ = std::fs::remove_file(staged);
        }
        for (staged, _) in &self.folders {
            let _ = std::fs::remove_dir_all(staged);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let p = std::env::temp_dir().join(format!("staging-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        p
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn nothing_is_replaced_until_commit_and_a_failure_leaves_the_old_files() {
        let dir = scratch("fail");
        std::fs::write(dir.join("a.seg"), "old a").unwrap();
        std::fs::write(dir.join("b.ply"), "old b").unwrap();
        let mut staging = Staging::new("x");
        staging
            .file(&dir.join("a.seg"), |p| {
                assert!(p.to_string_lossy().ends_with("a.seg"), "keeps the name");
                Ok(std::fs::write(p, "new a")?)
            })
            .unwrap();
        let failed = staging.file(&dir.join("b.ply"), |p| {
            std::fs::write(p, "half")?;
            bail!("disk full")
        });
        assert!(failed.is_err());
        drop(staging);
        assert_eq!(std::fs::read_to_string(dir.join("a.seg")).unwrap(), "old a");
        assert_eq!(std::fs::read_to_string(dir.join("b.ply")).unwrap(), "old b");
        assert_eq!(names(&dir), ["a.seg", "b.ply"], "no temporary left");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn commit_moves_files_and_folders_into_place() {
        let dir = scratch("commit");
        let parts = dir.join("parts");
        std::fs::create_dir(&parts).unwrap();
        std::fs::write(parts.join("x.part0.obj"), "old").unwrap();
        let mut staging = Staging::new("x");
        staging
            .file(&dir.join("x.seg"), |p| Ok(std::fs::write(p, "seg")?))
            .unwrap();
        let staged = staging.folder(&parts).unwrap();
        assert_eq!(
            staged.parent(),
            parts.parent(),
            "a sibling, at the same depth"
        );
        assert_eq!(staging.folder(&parts).unwrap(), staged, "one per folder");
        std::fs::write(staged.join("x.part0.obj"), "mtllib x.part0.mtl").unwrap();
        std::fs::write(staged.join("x.part0.mtl"), "newmtl m").unwrap();
        // Until the commit, the old part is still there.
        assert_eq!(
            std::fs::read_to_string(parts.join("x.part0.obj")).unwrap(),
            "old"
        );
        let moved = staging.commit().unwrap();
        assert_eq!(
            moved,
            [parts.join("x.part0.mtl"), parts.join("x.part0.obj")]
        );
        assert_eq!(
            std::fs::read_to_string(parts.join("x.part0.obj")).unwrap(),
            "mtllib x.part0.mtl"
        );
        assert_eq!(std::fs::read_to_string(dir.join("x.seg")).unwrap(), "seg");
        assert_eq!(names(&dir), ["parts", "x.seg"], "no staging folder left");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_folder_where_a_file_goes_is_refused_before_anything_is_written() {
        let dir = scratch("folder");
        std::fs::create_dir(dir.join("x.png")).unwrap();
        let mut staging = Staging::new("x");
        let mut called = false;
        let err = staging
            .file(&dir.join("x.png"), |_| {
                called = true;
                Ok(())
            })
            .unwrap_err();
        assert!(!called);
        assert!(
            err.to_string().contains("x.png: is a folder, not a file"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
