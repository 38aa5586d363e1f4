//! What the workspace's end-to-end tests share: where the workspace, its assets and the
//! benchmark data are, scratch folders, and the `segment` binary.
//!
//! # The binary under test
//!
//! Cargo tells an integration test where a binary is (`CARGO_BIN_EXE_<name>`) only for the
//! binaries of the test's own package, and `segment` belongs to `meshseg`. This package
//! therefore builds `segment`'s own source, `crates/app/src/bin/segment.rs`, as its binary
//! `segment-under-test`: the same `main`, linked with the same `meshseg` library and
//! features as the tests, built by the same `cargo test` in its profile and target folder,
//! with nothing compiled twice. [`segment_binary!`] gives its path. (Another name than
//! `segment`, so that `cargo run --bin segment` and the output file stay `meshseg`'s.)

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The path of the `segment` binary built for these tests (see the module documentation).
/// A macro, not a function: cargo sets `CARGO_BIN_EXE_*` for the tests only, not for this
/// library.
#[macro_export]
macro_rules! segment_binary {
    () => {
        ::std::path::Path::new(env!("CARGO_BIN_EXE_segment-under-test"))
    };
}

/// The workspace's root folder.
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from(".."), Path::to_path_buf)
}

/// A file of the repository's `assets/`.
pub fn asset(name: &str) -> PathBuf {
    workspace().join("assets").join(name)
}

/// The development slice of the Princeton benchmark, read in place beside the repository
/// (`../shared/data/psb-dev`, never copied into it). `None`, with the reason printed, when
/// it is absent and `CI` is unset; under `CI` its absence fails the test.
pub fn psb() -> Option<PathBuf> {
    let p = workspace().join("../shared/data/psb-dev");
    if p.join("off/341.off").exists() {
        Some(p)
    } else if std::env::var_os("CI").is_some() {
        panic!("{}: the benchmark data is missing", p.display());
    } else {
        eprintln!(
            "SKIPPED: {} not found (set CI=1 to make this a failure)",
            p.display()
        );
        None
    }
}

/// A fresh, empty folder under the system's temporary folder, removed when dropped.
pub struct Scratch(PathBuf);

impl Scratch {
    /// A folder whose name contains `name`, unique to this process and call.
    pub fn new(name: &str) -> Self {
        static N: AtomicUsize = AtomicUsize::new(0);
        let p = std::env::temp_dir().join(format!(
            "meshseg-test-{}-{}-{name}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&p);
        if let Err(e) = std::fs::create_dir_all(&p) {
            panic!("{}: cannot create a scratch folder: {e}", p.display());
        }
        Scratch(p)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
