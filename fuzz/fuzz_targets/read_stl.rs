//! Any bytes given to the STL reader give a soup or an error, never a panic; a soup they
//! give builds into a mesh whose invariants hold, or the builder says why it cannot.
#![no_main]

use halfedge::Mesh;
use halfedge::io::{Format, read_bytes};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|bytes: &[u8]| {
    if let Ok(soup) = read_bytes(bytes, Format::Stl, Path::new("fuzz.stl"))
        && let Ok((mesh, _report)) = Mesh::from_soup(&soup)
    {
        mesh.validate().expect("a built mesh must be valid");
    }
});
