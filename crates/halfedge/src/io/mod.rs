//! Reading and writing mesh files: OBJ, OFF, PLY and STL, one format a file.
//!
//! [`read`] and [`write`] dispatch by the file's extension (case-insensitive);
//! [`read_bytes`] parses bytes already in memory (what tests and fuzzing use).
//! Readers produce a [`PolygonSoup`] and never build connectivity: the caller does
//! `Mesh::from_soup`, which also triangulates polygons.
//!
//! Every reader checks at the boundary what the mesh builder trusts: each polygon has at
//! least three corners, every index is in range, every coordinate is finite, and counts
//! from a header are checked against the file's size before anything is allocated. A bad
//! file gives an [`Error::Parse`] naming the file, the line (text formats) or the element
//! and byte offset (binary formats), and the problem; no input makes a reader panic.
//!
//! Writers write to a temporary file beside the target and rename it over the target
//! ([`write_atomically`], which the rest of meshseg uses for its own files too), so an
//! interrupted write never leaves a half-written mesh behind.

pub mod obj;
pub mod off;
pub mod ply;
pub mod stl;

mod number;
pub(crate) use number::{is_integer, parse_f32, parse_i64};

use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::soup::PolygonSoup;
use glam::{DVec3, Vec3};
use std::collections::HashMap;
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A mesh file format, chosen by the file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// Wavefront OBJ (`.obj`), with its material library (`.mtl`) for colours and texture.
    Obj,
    /// Object File Format (`.off`), ASCII.
    Off,
    /// Stanford polygon format (`.ply`): ASCII, binary little- or big-endian.
    Ply,
    /// Stereolithography (`.stl`): ASCII or binary triangles.
    Stl,
}

impl Format {
    /// The format named by `path`'s extension, compared case-insensitively.
    ///
    /// Fails with [`Error::UnknownFormat`] when the extension is missing or unknown.
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("obj") => Ok(Format::Obj),
            Some("off") => Ok(Format::Off),
            Some("ply") => Ok(Format::Ply),
            Some("stl") => Ok(Format::Stl),
            _ => Err(Error::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Per-face attributes a writer stores beside the geometry, where the format carries them.
#[derive(Clone, Copy, Debug, Default)]
pub struct Attributes<'a> {
    /// One sRGB colour per face (OBJ: one material per distinct colour; OFF: after the
    /// indices; PLY: `red green blue` face properties; STL: not stored).
    pub face_colors: Option<&'a [[u8; 3]]>,
}

/// Reads the mesh file at `path` into a polygon soup; the format is chosen by extension.
///
/// Fails with [`Error::UnknownFormat`] for an unknown extension, [`Error::Io`] when the
/// file cannot be read, and [`Error::Parse`] when its contents are malformed.
pub fn read(path: &Path) -> Result<PolygonSoup> {
    let format = Format::from_path(path)?;
    let bytes = fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    read_bytes(&bytes, format, path)
}

/// Reads like [`read`], telling `progress` the fraction done, from 0 to 1 and never
/// decreasing, for a progress bar: first while the file is read from disk (in pieces of
/// [`PROGRESS_CHUNK`] bytes), then while OBJ and PLY files are parsed (every
/// [`PROGRESS_LINES`] lines or rows; OFF and STL files are parsed in one step). The last
/// call, on success, says 1. Building the mesh (`Mesh::from_soup`) is the caller's next
/// step, not counted here.
///
/// Fails as [`read`] does.
pub fn read_with_progress(path: &Path, progress: &mut dyn FnMut(f32)) -> Result<PolygonSoup> {
    let format = Format::from_path(path)?;
    // The share of the time spent reading the file rather than parsing it, as the load
    // bench measures it: text is slow to parse, binary PLY quick.
    let read_share = match format {
        Format::Obj | Format::Off => 0.15,
        Format::Ply | Format::Stl => 0.4,
    };
    let mut last = 0.0f32;
    let mut report = |fraction: f32| {
        // Never backwards, whatever rounding does.
        last = last.max(fraction.clamp(0.0, 1.0));
        progress(last);
    };
    report(0.0);
    let bytes = read_file(path, &mut |f| report(read_share * f))?;
    let len = bytes.len().max(1) as f32;
    let soup = parse(&bytes, format, path, &mut |parsed| {
        report(read_share + (1.0 - read_share) * (parsed as f32 / len))
    })?;
    report(1.0);
    Ok(soup)
}

/// Bytes read from disk between two progress reports of [`read_with_progress`].
pub const PROGRESS_CHUNK: usize = 8 << 20;

/// Lines (OBJ, ASCII PLY) or rows (binary PLY) parsed between two progress reports.
pub const PROGRESS_LINES: usize = 1 << 16;

/// The whole file at `path`, read in pieces, telling `progress` the fraction read.
fn read_file(path: &Path, progress: &mut dyn FnMut(f32)) -> Result<Vec<u8>> {
    use std::io::Read;
    let io_error = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = fs::File::open(path).map_err(io_error)?;
    // The size is a hint only: a special file reports 0 and is read to its end.
    let size = file.metadata().map(|m| m.len() as usize).unwrap_or(0);
    let mut bytes = Vec::with_capacity(size);
    loop {
        let got = (&mut file)
            .take(PROGRESS_CHUNK as u64)
            .read_to_end(&mut bytes)
            .map_err(io_error)?;
        if got == 0 {
            return Ok(bytes);
        }
        if size > 0 {
            progress((bytes.len() as f32 / size as f32).min(1.0));
        }
    }
}

/// Parses the contents of a mesh file already in memory.
///
/// `name` is used in error messages and, for OBJ, to find the material library and the
/// texture it names (relative to `name`'s folder).
pub fn read_bytes(bytes: &[u8], format: Format, name: &Path) -> Result<PolygonSoup> {
    parse(bytes, format, name, &mut |_| {})
}

/// [`read_bytes`], telling `progress` how many bytes the OBJ and PLY readers have parsed.
fn parse(
    bytes: &[u8],
    format: Format,
    name: &Path,
    progress: &mut dyn FnMut(usize),
) -> Result<PolygonSoup> {
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(parse_error(name, None, "empty file"));
    }
    let soup = match format {
        Format::Obj => obj::read_reporting(bytes, name, progress)?,
        Format::Off => off::read(bytes, name)?,
        Format::Ply => ply::read_reporting(bytes, name, progress)?,
        Format::Stl => stl::read(bytes, name)?,
    };
    if soup.num_polygons() == 0 {
        return Err(parse_error(name, None, "the file holds no polygons"));
    }
    let mut soup = soup;
    recentre(&mut soup);
    debug_assert!(soup_is_consistent(&soup));
    Ok(soup)
}

/// Coordinates of at least this magnitude on a file's first vertex place the model far
/// from its origin: 2^16, where f32's spacing is 2^-8. Such an axis is read in f64 and
/// stored as an offset from an f64 origin ([`PolygonSoup::origin`]); below it every value
/// is stored exactly as an f32 reading gives it, so a model near the origin reads as it
/// always has.
pub(crate) const FAR: f32 = 65536.0;

/// Where a reader measures positions from, decided by the file's first vertex: per axis,
/// that vertex's coordinate when it is at least [`FAR`] in magnitude, else 0.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Frame {
    origin: Option<DVec3>,
}

impl Frame {
    /// Whether the origin is decided and zero: positions are stored as read.
    #[inline]
    pub(crate) fn is_plain(&self) -> bool {
        self.origin == Some(DVec3::ZERO)
    }

    /// The origin (zero before any vertex).
    pub(crate) fn origin(&self) -> DVec3 {
        self.origin.unwrap_or(DVec3::ZERO)
    }

    /// The stored position of a point read from text: `p` as parsed in f32 from `tokens`,
    /// whose far axes are parsed again in f64 and stored as offsets from the origin.
    #[inline]
    pub(crate) fn place_text(&mut self, p: Vec3, tokens: [&[u8]; 3]) -> Vec3 {
        let wide = |axis: usize| {
            std::str::from_utf8(tokens[axis])
                .ok()
                .and_then(|t| t.parse::<f64>().ok())
                .unwrap_or(f64::from(p[axis]))
        };
        let o = *self.origin.get_or_insert_with(|| {
            DVec3::from_array(std::array::from_fn(|a| {
                if p[a].abs() >= FAR { wide(a) } else { 0.0 }
            }))
        });
        if o == DVec3::ZERO {
            return p;
        }
        Vec3::from_array(std::array::from_fn(|a| {
            if o[a] == 0.0 {
                p[a]
            } else {
                (wide(a) - o[a]) as f32
            }
        }))
    }

    /// The stored position of a point read as binary numbers (f32 or f64): the f32 value
    /// where the origin is zero, else the offset from the origin.
    #[inline]
    pub(crate) fn place(&mut self, p: DVec3) -> Vec3 {
        let o = *self.origin.get_or_insert_with(|| {
            DVec3::from_array(std::array::from_fn(|a| {
                if p[a].abs() >= f64::from(FAR) {
                    p[a]
                } else {
                    0.0
                }
            }))
        });
        if o == DVec3::ZERO {
            p.as_vec3()
        } else {
            (p - o).as_vec3()
        }
    }
}

/// Writes position `p` of `soup` as three numbers separated by spaces: for a soup at the
/// origin, the f32 values (`{}` prints the shortest text that reads back to the same
/// value); for a far one, `origin + p` in f64, so the file holds the input's coordinates
/// and not offsets.
pub(crate) fn write_position(
    w: &mut dyn Write,
    soup: &PolygonSoup,
    p: Vec3,
) -> std::io::Result<()> {
    if soup.origin == DVec3::ZERO {
        write!(w, "{} {} {}", p.x, p.y, p.z)
    } else {
        let q = soup.origin + p.as_dvec3();
        write!(w, "{} {} {}", q.x, q.y, q.z)
    }
}

/// Moves a far soup's origin (set by its first vertex) to the centre of its bounding box,
/// so that computations run in a frame centred on the mesh. A soup at the origin is left
/// as read.
fn recentre(soup: &mut PolygonSoup) {
    if soup.origin == DVec3::ZERO || soup.positions.is_empty() {
        return;
    }
    let (lo, hi) = soup.positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let centre = ((lo.as_dvec3() + hi.as_dvec3()) * 0.5).as_vec3();
    for p in &mut soup.positions {
        *p -= centre;
    }
    soup.origin += centre.as_dvec3();
}

/// Writes `mesh` to `path` in the format named by its extension, with `attributes` where
/// the format carries them.
///
/// The file is written to a temporary file in the same folder and renamed over `path`,
/// so `path` holds either its old contents or the whole new mesh. Fails with
/// [`Error::UnknownFormat`], [`Error::Io`], or [`Error::Precondition`] when
/// `attributes.face_colors` does not have one colour per face.
pub fn write(path: &Path, mesh: &Mesh, attributes: &Attributes) -> Result<()> {
    write_soup(path, &soup_of(mesh), attributes)
}

/// Writes a polygon soup to `path` in the format named by its extension, with `attributes` where
/// the format carries them.
///
/// The file is written to a temporary file in the same folder and renamed over `path`,
/// so `path` holds either its old contents or the whole new mesh. Fails with
/// [`Error::UnknownFormat`], [`Error::Io`], or [`Error::Precondition`] when
/// `attributes.face_colors` does not have one colour per face.
///
/// STL stores triangles only, so polygons are written as fans from their first corner.
pub fn write_soup(path: &Path, soup: &PolygonSoup, attributes: &Attributes) -> Result<()> {
    let format = Format::from_path(path)?;
    check_colors(path, soup, attributes)?;
    match format {
        Format::Obj => obj::write(path, soup, attributes),
        Format::Off => write_atomically(path, |w| off::write_to(w, soup, attributes)),
        Format::Ply => write_atomically(path, |w| ply::write_binary_to(w, soup, attributes)),
        Format::Stl => write_atomically(path, |w| stl::write_binary_to(w, soup)),
    }
}

/// The mesh's triangles as a soup, with its corner uvs (equal ones shared) when it has any.
fn soup_of(mesh: &Mesh) -> PolygonSoup {
    let mut soup = PolygonSoup::from_triangles(mesh.positions().to_vec(), mesh.triangles());
    soup.origin = mesh.coordinate_origin();
    if let Some(corner_uvs) = mesh.corner_uvs() {
        let mut index: HashMap<[u32; 2], u32> = HashMap::new();
        let mut corners = Vec::with_capacity(corner_uvs.len());
        for t in corner_uvs {
            let next = soup.uvs.len() as u32;
            let i = *index
                .entry([t.x.to_bits(), t.y.to_bits()])
                .or_insert_with(|| {
                    soup.uvs.push(*t);
                    next
                });
            corners.push(i);
        }
        soup.polygon_uvs = Some(corners);
    }
    soup
}

/// Checks that face colours, when given, are one per face.
pub(crate) fn check_colors(path: &Path, soup: &PolygonSoup, attributes: &Attributes) -> Result<()> {
    match attributes.face_colors {
        Some(colors) if colors.len() != soup.num_polygons() => Err(Error::Precondition(format!(
            "{}: {} face colours for {} faces",
            path.display(),
            colors.len(),
            soup.num_polygons()
        ))),
        _ => Ok(()),
    }
}

/// Whether the soup satisfies what every reader promises (checked in debug builds).
fn soup_is_consistent(soup: &PolygonSoup) -> bool {
    let n = soup.positions.len();
    soup.polygon_offsets.first() == Some(&0)
        && soup.polygon_offsets.windows(2).all(|w| w[1] >= w[0] + 3)
        && soup.polygon_offsets.last().map(|&e| e as usize) == Some(soup.polygon_vertices.len())
        && soup.polygon_vertices.iter().all(|&v| (v as usize) < n)
        && soup.positions.iter().all(|p| p.is_finite())
        && soup.polygon_uvs.as_ref().is_none_or(|c| {
            c.len() == soup.polygon_vertices.len()
                && c.iter().all(|&t| (t as usize) < soup.uvs.len())
        })
}

/// A parse error at `line` (1-based; `None` for binary formats or whole-file problems).
pub(crate) fn parse_error(path: &Path, line: Option<usize>, message: impl Into<String>) -> Error {
    Error::Parse {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// Writes a file all or nothing: runs `body` on a buffered temporary file beside `path`,
/// flushes it to disk, then renames it over `path`.
///
/// A reader of `path` (or a crash) sees either its old contents or everything `body` wrote,
/// never part of it: a rename within one folder is atomic. The temporary file is named
/// `.NAME.<pid>-<n>.tmp`, `n` from a process-wide counter, so that two threads, or two
/// processes, writing the same target at once each write a file of their own; the last
/// rename wins and leaves one writer's whole file. When anything fails the temporary file is
/// removed again, so no half-written file is left under either name.
///
/// Every writer of meshseg goes through here: the mesh formats of this module, `.seg` files,
/// and the `segment` tool's and the window's outputs.
///
/// Fails with [`Error::Io`] naming `path` when the file cannot be created, written, flushed
/// or renamed, or when `body` fails (its error is passed on), and when `path` has no file
/// name.
pub fn write_atomically(
    path: &Path,
    body: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let io_error = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file_name = path.file_name().ok_or_else(|| {
        io_error(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(file_name);
    tmp_name.push(format!(
        ".{}-{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let tmp: PathBuf = path.with_file_name(tmp_name);
    let result = (|| {
        let file = fs::File::create(&tmp)?;
        let mut w = BufWriter::with_capacity(1 << 16, file);
        body(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        // Durable before the rename, or a crash could leave an empty file under `path`.
        file.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.map_err(io_error)
}

/// The UTF-8 byte-order mark, which some editors on Windows put before any text.
const BYTE_ORDER_MARK: &[u8] = b"\xef\xbb\xbf";

/// Lines of a text file with their 1-based numbers, without the line terminator
/// (`\n`, `\r\n` or a lone `\r`).
#[derive(Clone)]
pub(crate) struct Lines<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Lines<'a> {
    /// The lines of a whole file, `bytes` from its first byte on. One leading UTF-8
    /// byte-order mark is skipped, which is where every text reader wants it skipped.
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Lines {
            bytes,
            pos: if bytes.starts_with(BYTE_ORDER_MARK) {
                BYTE_ORDER_MARK.len()
            } else {
                0
            },
            line: 0,
        }
    }

    /// The byte offset in the file where the next line starts.
    pub(crate) fn offset(&self) -> usize {
        self.pos
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a [u8]);

    fn next(&mut self) -> Option<Self::Item> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let end = rest
            .iter()
            .position(|&b| b == b'\n' || b == b'\r')
            .unwrap_or(rest.len());
        let mut next = end;
        if next < rest.len() {
            next += if rest[next] == b'\r' && rest.get(next + 1) == Some(&b'\n') {
                2
            } else {
                1
            };
        }
        self.pos += next;
        self.line += 1;
        Some((self.line, &rest[..end]))
    }
}

/// Whitespace-separated tokens of one line.
#[derive(Clone)]
pub(crate) struct Tokens<'a> {
    rest: &'a [u8],
}

impl<'a> Tokens<'a> {
    pub(crate) fn new(line: &'a [u8]) -> Self {
        Tokens { rest: line }
    }

    /// What is left of the line after the tokens taken so far, leading blanks removed.
    pub(crate) fn remainder(&self) -> &'a [u8] {
        let start = self
            .rest
            .iter()
            .position(|b| !is_blank(*b))
            .unwrap_or(self.rest.len());
        &self.rest[start..]
    }
}

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a [u8];

    #[inline]
    fn next(&mut self) -> Option<&'a [u8]> {
        let rest = self.remainder();
        if rest.is_empty() {
            self.rest = rest;
            return None;
        }
        let end = rest.iter().position(|b| is_blank(*b)).unwrap_or(rest.len());
        self.rest = &rest[end..];
        Some(&rest[..end])
    }
}

/// Blanks between tokens: space, tab, vertical tab, form feed (and NUL-free otherwise).
#[inline]
pub(crate) fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\x0b' | b'\x0c')
}

/// A token quoted for an error message: escaped and cut to a readable length.
pub(crate) fn quote(token: &[u8]) -> String {
    const MAX: usize = 24;
    let shown = &token[..token.len().min(MAX)];
    let text: String = shown.escape_ascii().to_string();
    if token.len() > MAX {
        format!("\"{text}…\"")
    } else {
        format!("\"{text}\"")
    }
}

/// Whether `line` holds bytes no text mesh file has (NUL and other control characters),
/// which means the file is binary or corrupt.
pub(crate) fn looks_binary(line: &[u8]) -> bool {
    line.iter()
        .any(|&b| b < 0x20 && !matches!(b, b'\t' | b'\x0b' | b'\x0c') || b == 0x7f)
}

/// Whether `bytes` hold, anywhere, bytes no text file has (line terminators allowed).
pub(crate) fn looks_binary_anywhere(bytes: &[u8]) -> bool {
    bytes
        .iter()
        .any(|&b| b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r' | b'\x0b' | b'\x0c') || b == 0x7f)
}

/// The next three tokens of a text line as a finite point (the `v` of OBJ, a vertex line of
/// OFF, an STL `vertex`), or the message saying what is missing or wrong. `vertex` numbers
/// the vertex in that message where the format counts them.
#[inline]
pub(crate) fn read_point(
    tokens: &mut Tokens<'_>,
    line: &[u8],
    vertex: Option<usize>,
    frame: &mut Frame,
) -> std::result::Result<glam::Vec3, String> {
    let mut p = [0.0f32; 3];
    let mut text: [&[u8]; 3] = [&[]; 3];
    for (axis, value) in p.iter_mut().enumerate() {
        let t = tokens.next().ok_or_else(|| match vertex {
            Some(v) => format!("vertex {v} has {axis} coordinates, expected 3"),
            None => format!("vertex has {axis} coordinates, expected 3"),
        })?;
        *value = parse_coordinate(t, line, "coordinate")?;
        text[axis] = t;
    }
    Ok(frame.place_text(glam::Vec3::from(p), text))
}

/// Parses `token` of `line` as a finite `f32`, or says what is wrong with it; `what` names
/// the value in that message ("coordinate", "texture coordinate").
#[inline]
pub(crate) fn parse_coordinate(
    token: &[u8],
    line: &[u8],
    what: &str,
) -> std::result::Result<f32, String> {
    let value = parse_f32(token).ok_or_else(|| bad_number(&format!("a {what}"), token, line))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(non_finite(token, what))
    }
}

/// The message for a number token that does not fit in a finite `f32`: a value that is
/// finite in f64 (`1e308`) is too large for single precision, which is worth saying,
/// since "non-finite" would send the reader looking for a NaN in the file.
pub(crate) fn non_finite(token: &[u8], what: &str) -> String {
    let finite_in_f64 = std::str::from_utf8(token)
        .ok()
        .and_then(|t| t.parse::<f64>().ok())
        .is_some_and(f64::is_finite);
    if finite_in_f64 {
        format!(
            "{what} {} is beyond single precision (largest magnitude 3.4e38)",
            quote(token)
        )
    } else {
        format!("non-finite {what} {}", quote(token))
    }
}

/// The message for a token that should have been a number, naming binary data as such.
pub(crate) fn bad_number(what: &str, token: &[u8], line: &[u8]) -> String {
    if looks_binary(line) {
        "binary data in a text file".to_string()
    } else {
        format!("expected {what}, found {}", quote(token))
    }
}

/// Checks that a text format's file has no binary bytes in its first few kilobytes,
/// so that a binary file gets one clear message instead of a confusing parse error.
pub(crate) fn check_text(bytes: &[u8], path: &Path) -> Result<()> {
    let head = &bytes[..bytes.len().min(4096)];
    for (number, line) in Lines::new(head) {
        if looks_binary(line) {
            return Err(parse_error(
                path,
                Some(number),
                "binary data where a text file was expected",
            ));
        }
    }
    Ok(())
}

/// Converts a count or index to `u32`, the width the soup stores.
pub(crate) fn to_u32(value: usize, path: &Path, what: &str) -> Result<u32> {
    u32::try_from(value).map_err(|_| {
        parse_error(
            path,
            None,
            format!("{what} ({value}) exceeds the supported 2^32 - 1"),
        )
    })
}

#[cfg(test)]
pub(crate) mod test_support {
    //! A scratch folder for tests that touch the file system.

    use std::path::{Path, PathBuf};
    use std::sync::atomic::{AtomicU64, Ordering};

    /// A fresh folder under the system's temporary folder, removed on drop.
    pub(crate) struct ScratchDir(PathBuf);

    impl ScratchDir {
        pub(crate) fn new() -> Self {
            static COUNTER: AtomicU64 = AtomicU64::new(0);
            let dir = std::env::temp_dir().join(format!(
                "halfedge-io-test-{}-{}",
                std::process::id(),
                COUNTER.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::create_dir_all(&dir).unwrap();
            ScratchDir(dir)
        }

        pub(crate) fn path(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for ScratchDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// The message of a parse error and its line, panicking on any other result.
    pub(crate) fn parse_failure<T: std::fmt::Debug>(
        result: crate::error::Result<T>,
    ) -> (Option<usize>, String) {
        match result {
            Err(crate::error::Error::Parse { line, message, .. }) => (line, message),
            other => panic!("expected a parse error, got {other:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_from_extension_ignores_case() {
        assert_eq!(
            Format::from_path(Path::new("a/b.OBJ")).unwrap(),
            Format::Obj
        );
        assert_eq!(Format::from_path(Path::new("b.Off")).unwrap(), Format::Off);
        assert_eq!(Format::from_path(Path::new("b.ply")).unwrap(), Format::Ply);
        assert_eq!(Format::from_path(Path::new("b.sTl")).unwrap(), Format::Stl);
        for bad in ["b.dae", "b", "obj", "b.obj.gz"] {
            let err = Format::from_path(Path::new(bad)).unwrap_err();
            assert!(matches!(err, Error::UnknownFormat { .. }), "{bad}");
            assert!(err.to_string().contains(bad), "{err}");
        }
    }

    #[test]
    fn read_names_unknown_extension_and_missing_file() {
        let err = read(Path::new("/nonexistent/mesh.xyz")).unwrap_err();
        assert!(matches!(err, Error::UnknownFormat { .. }));
        let err = read(Path::new("/nonexistent/mesh.off")).unwrap_err();
        assert!(matches!(err, Error::Io { .. }));
        assert!(err.to_string().contains("/nonexistent/mesh.off"), "{err}");
    }

    #[test]
    fn empty_files_are_errors_in_every_format() {
        for format in [Format::Obj, Format::Off, Format::Ply, Format::Stl] {
            for bytes in [&b""[..], b"  \n\r\n\t"] {
                let err = read_bytes(bytes, format, Path::new("empty.x")).unwrap_err();
                assert!(err.to_string().starts_with("empty.x"), "{err}");
                assert!(err.to_string().contains("empty file"), "{err}");
            }
        }
    }

    #[test]
    fn lines_handle_every_terminator() {
        let lines: Vec<_> = Lines::new(b"a\nb\r\nc\rd").collect();
        assert_eq!(
            lines,
            vec![
                (1, &b"a"[..]),
                (2, &b"b"[..]),
                (3, &b"c"[..]),
                (4, &b"d"[..])
            ]
        );
        let tokens: Vec<_> = Tokens::new(b"  f 1/2  3\t4 ").collect();
        assert_eq!(tokens, vec![&b"f"[..], b"1/2", b"3", b"4"]);
    }

    #[test]
    fn lines_skip_one_leading_byte_order_mark() {
        let lines: Vec<_> = Lines::new(b"\xef\xbb\xbfa\nb").collect();
        assert_eq!(lines, vec![(1, &b"a"[..]), (2, &b"b"[..])]);
        // Only one, and only at the start: a second mark is content.
        let lines: Vec<_> = Lines::new(b"\xef\xbb\xbf\xef\xbb\xbfa").collect();
        assert_eq!(lines, vec![(1, &b"\xef\xbb\xbfa"[..])]);
    }

    #[test]
    fn every_text_format_reads_after_a_byte_order_mark() {
        let files: [(Format, &str); 4] = [
            (Format::Obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            (Format::Off, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
            (
                Format::Ply,
                "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                 property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
                 end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
            ),
            (
                Format::Stl,
                "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                 vertex 0 1 0\nendloop\nendfacet\nendsolid x\n",
            ),
        ];
        for (format, text) in files {
            let bytes = [&b"\xef\xbb\xbf"[..], text.as_bytes()].concat();
            let soup = read_bytes(&bytes, format, Path::new("bom.x"))
                .unwrap_or_else(|e| panic!("{format:?}: {e}"));
            assert_eq!(soup.positions.len(), 3, "{format:?}");
            assert_eq!(soup.polygon_vertices, vec![0, 1, 2], "{format:?}");
        }
    }

    /// A tetrahedron's corners, in the file's digits, moved by `shift` on every axis.
    fn far_tetrahedron(shift: f64) -> Vec<[f64; 3]> {
        [
            [0.052175050, 0.850809100, 0.435413300],
            [1.018365870, 0.003254100, 0.501273190],
            [0.124698310, 1.207743900, 0.611239710],
            [0.383715600, 0.392187330, 1.381553200],
        ]
        .iter()
        .map(|p| p.map(|x| x + shift))
        .collect()
    }

    fn text(format: Format, corners: &[[f64; 3]]) -> String {
        let faces = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        let v: Vec<String> = corners
            .iter()
            .map(|p| format!("{:.9} {:.9} {:.9}", p[0], p[1], p[2]))
            .collect();
        let f = |prefix: &str, base: usize| -> Vec<String> {
            faces
                .iter()
                .map(|t| format!("{prefix}{} {} {}", t[0] + base, t[1] + base, t[2] + base))
                .collect()
        };
        match format {
            Format::Obj => {
                let v: Vec<String> = v.iter().map(|l| format!("v {l}")).collect();
                format!("{}\n{}\n", v.join("\n"), f("f ", 1).join("\n"))
            }
            Format::Off => format!("OFF\n4 4 0\n{}\n{}\n", v.join("\n"), f("3 ", 0).join("\n")),
            Format::Ply => format!(
                "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n\
                 property double z\nelement face 4\nproperty list uchar int vertex_indices\n\
                 end_header\n{}\n{}\n",
                v.join("\n"),
                f("3 ", 0).join("\n")
            ),
            Format::Stl => unreachable!("STL is not written here"),
        }
    }

    /// The soup's positions in the file's coordinates.
    fn absolute(soup: &PolygonSoup) -> Vec<[f64; 3]> {
        soup.positions
            .iter()
            .map(|p| (soup.origin + p.as_dvec3()).to_array())
            .collect()
    }

    fn assert_close(got: &[[f64; 3]], want: &[[f64; 3]], relative: f64) {
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            for a in 0..3 {
                assert!(
                    (g[a] - w[a]).abs() <= relative * w[a].abs().max(1.0),
                    "{g:?} vs {w:?}"
                );
            }
        }
    }

    #[test]
    fn far_coordinates_keep_their_digits_through_reading_and_writing() {
        let want = far_tetrahedron(1e7);
        let dir = std::env::temp_dir().join(format!("halfedge-far-{}", std::process::id()));
        fs::create_dir_all(&dir).expect("temp folder");
        for format in [Format::Obj, Format::Off, Format::Ply] {
            let name = Path::new("far");
            let soup = read_bytes(text(format, &want).as_bytes(), format, name).expect("reads");
            // Centred on the mesh: the offsets are within the tetrahedron's size.
            assert!(
                (soup.origin - glam::DVec3::splat(1e7 + 0.7))
                    .abs()
                    .max_element()
                    < 0.3
            );
            assert!(soup.positions.iter().all(|p| p.abs().max_element() < 1.0));
            // f32 offsets from an f64 origin: about 1e-7 of the model's size, absolute.
            assert_close(&absolute(&soup), &want, 1e-13);
            // Every writer puts the coordinates back, and they read back the same.
            for ext in ["obj", "off", "ply"] {
                let path = dir.join(format!("out.{ext}"));
                write_soup(&path, &soup, &Attributes::default()).expect("writes");
                let again = read(&path).expect("reads back");
                assert_close(&absolute(&again), &want, 1e-13);
            }
            // And the mesh built from it exports the same coordinates.
            let (mesh, _) = Mesh::from_soup(&soup).expect("builds");
            let path = dir.join("mesh.obj");
            write(&path, &mesh, &Attributes::default()).expect("writes");
            assert_close(&absolute(&read(&path).expect("reads")), &want, 1e-13);
        }
        fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn coordinates_near_the_origin_are_stored_as_read() {
        let want = far_tetrahedron(1000.0);
        for format in [Format::Obj, Format::Off, Format::Ply] {
            let soup = read_bytes(text(format, &want).as_bytes(), format, Path::new("near"))
                .expect("reads");
            assert_eq!(soup.origin, glam::DVec3::ZERO);
            for (p, w) in soup.positions.iter().zip(&want) {
                assert_eq!(
                    p.to_array(),
                    w.map(|x| format!("{x:.9}").parse::<f32>().unwrap())
                );
            }
        }
    }

    #[test]
    fn coordinates_beyond_single_precision_are_not_called_non_finite() {
        let point = |line: &str| {
            let mut frame = Frame::default();
            read_point(
                &mut Tokens::new(line.as_bytes()),
                line.as_bytes(),
                None,
                &mut frame,
            )
        };
        for big in ["1e308", "-1e308", "3.41e38", "1e39"] {
            let message = point(&format!("0 {big} 0")).unwrap_err();
            assert_eq!(
                message,
                format!(
                    "coordinate \"{big}\" is beyond single precision (largest magnitude 3.4e38)"
                )
            );
        }
        for bad in ["nan", "inf", "-infinity", "1e400"] {
            let message = point(&format!("0 0 {bad}")).unwrap_err();
            assert_eq!(message, format!("non-finite coordinate \"{bad}\""));
        }
        // After a first vertex near the origin, the largest f32 is stored as read.
        let mut frame = Frame::default();
        for (line, x) in [("0 0 0", 0.0), ("3.4e38 0 0", 3.4e38)] {
            let mut tokens = Tokens::new(line.as_bytes());
            let p = read_point(&mut tokens, line.as_bytes(), None, &mut frame).unwrap();
            assert_eq!(p.x, x);
        }
    }

    #[test]
    fn meshes_round_trip_through_every_format() {
        use glam::Vec3;
        let (mesh, _) = Mesh::from_soup(&crate::shapes::torus(6, 4, 2.0, 0.5)).unwrap();
        let colors: Vec<[u8; 3]> = (0..mesh.num_faces()).map(|f| [f as u8, 7, 9]).collect();
        let attributes = Attributes {
            face_colors: Some(&colors),
        };
        let dir = test_support::ScratchDir::new();
        for name in ["m.obj", "m.off", "m.ply", "m.stl"] {
            let path = dir.path().join(name);
            write(&path, &mesh, &attributes).unwrap();
            let (back, _) = Mesh::from_soup(&read(&path).unwrap()).unwrap();
            // STL numbers vertices by first use, so compare triangles by their corners.
            let corners = |m: &Mesh| -> Vec<[Vec3; 3]> {
                m.triangles()
                    .iter()
                    .map(|t| t.map(|v| m.positions()[v as usize]))
                    .collect()
            };
            assert_eq!(corners(&back), corners(&mesh), "{name}");
            if name != "m.stl" {
                assert_eq!(back.positions(), mesh.positions(), "{name}");
                assert_eq!(back.triangles(), mesh.triangles(), "{name}");
            }
            if name == "m.obj" {
                // Only OBJ carries per-corner uvs (the torus has seams).
                assert_eq!(back.corner_uvs(), mesh.corner_uvs(), "{name}");
            }
        }
        let err = write(
            &dir.path().join("m.off"),
            &mesh,
            &Attributes {
                face_colors: Some(&colors[1..]),
            },
        )
        .unwrap_err();
        assert!(matches!(err, Error::Precondition(_)), "{err}");
    }

    #[test]
    fn two_threads_writing_one_target_leave_one_writers_whole_file() {
        let dir = test_support::ScratchDir::new();
        let target = dir.path().join("shared.seg");
        // Large enough that a write takes several system calls, so that the two threads'
        // writes overlap in time; each file is one byte repeated, so a mix shows.
        const LEN: usize = 256 * 1024;
        const ROUNDS: usize = 50;
        std::thread::scope(|scope| {
            for byte in [b'a', b'b'] {
                let target = &target;
                scope.spawn(move || {
                    let contents = vec![byte; LEN];
                    for _ in 0..ROUNDS {
                        write_atomically(target, |w| w.write_all(&contents)).unwrap();
                    }
                });
            }
            // A reader meanwhile only ever finds a whole file of one writer.
            scope.spawn(|| {
                for _ in 0..ROUNDS {
                    if let Ok(read) = std::fs::read(&target) {
                        assert_eq!(read.len(), LEN);
                        assert!(read.iter().all(|&b| b == read[0]), "a mix of two writers");
                    }
                }
            });
        });
        let read = std::fs::read(&target).unwrap();
        assert_eq!(read.len(), LEN);
        assert!(read == vec![b'a'; LEN] || read == vec![b'b'; LEN]);
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["shared.seg"], "no temporary file is left");
    }

    #[test]
    fn failed_write_leaves_nothing_behind() {
        let dir = test_support::ScratchDir::new();
        let target = dir.path().join("m.off");
        std::fs::write(&target, "old").unwrap();
        let err = write_atomically(&target, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(err.to_string().contains("disk full"));
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
