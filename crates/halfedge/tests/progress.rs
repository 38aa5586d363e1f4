//! `io::read_with_progress` reads what `io::read` reads, and reports a fraction that starts
//! at 0, never decreases, ends at 1, and moves while large OBJ and PLY files are parsed.

use halfedge::io::{self, Attributes, PROGRESS_LINES};
use std::path::PathBuf;

/// A folder of its own under the system's temporary folder, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("halfedge-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn progress_runs_from_zero_to_one_and_moves_while_parsing() {
    let scratch = Scratch::new("progress");
    // More faces than PROGRESS_LINES, so that parsing reports along the way.
    let n = 300;
    let mut soup = halfedge::shapes::grid(n, n);
    soup.uvs.clear();
    soup.polygon_uvs = None;
    assert!(soup.num_polygons() > 2 * PROGRESS_LINES);
    for name in ["grid.obj", "grid.ply", "grid.off"] {
        let path = scratch.0.join(name);
        io::write_soup(&path, &soup, &Attributes::default()).unwrap();
        let mut seen = Vec::new();
        let read = io::read_with_progress(&path, &mut |f| seen.push(f)).unwrap();
        assert_eq!(read, io::read(&path).unwrap(), "{name}");
        assert_eq!(seen.first(), Some(&0.0), "{name}");
        assert_eq!(seen.last(), Some(&1.0), "{name}");
        assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{name}: {seen:?}");
        // Reports strictly inside the parse, beyond the read's share (at most 0.4).
        let parsing = seen.iter().filter(|&&f| f > 0.4 && f < 1.0).count();
        if name.ends_with(".off") {
            assert_eq!(parsing, 0, "{name}: OFF is parsed in one step");
        } else {
            assert!(parsing >= 2, "{name}: {seen:?}");
        }
    }
    // Errors are those of `read`.
    let missing = scratch.0.join("missing.obj");
    let e = io::read_with_progress(&missing, &mut |_| {}).unwrap_err();
    assert_eq!(e.to_string(), io::read(&missing).unwrap_err().to_string());
}
