//! The binary body, little- or big-endian: elements of scalars only are sliced into
//! fixed-size rows, face and strip rows of the usual layout (a `uchar` count and 32-bit
//! indices) are read without walking their properties, and any other row property by
//! property. Errors name the element, the row and the byte offset.

use super::PROGRESS_ROWS;
use super::header::{Element, Encoding, Header, Property, Scalar};
use super::polygons::{ListError, Polygons, read_index_list};
use super::target::{Surface, Target, VertexLayout};
use crate::error::{Error, Result};
use crate::io::{Frame, parse_error};
use crate::soup::PolygonSoup;
use glam::{Vec2, Vec3};
use std::path::Path;

/// The first `$n` bytes of `$b` as a `$t`, big-endian when `$big`.
macro_rules! get {
    ($b:expr, $big:expr, $t:ty, $n:expr) => {{
        let mut a = [0u8; $n];
        a.copy_from_slice(&$b[..$n]);
        if $big {
            <$t>::from_be_bytes(a)
        } else {
            <$t>::from_le_bytes(a)
        }
    }};
}

impl Scalar {
    /// The value at the start of `b` (at least `size()` bytes) as an integer; floats are
    /// truncated, which only matters for properties we skip.
    #[inline]
    pub(super) fn int(self, b: &[u8], big: bool) -> i64 {
        match self {
            Scalar::I8 => i64::from(b[0] as i8),
            Scalar::U8 => i64::from(b[0]),
            Scalar::I16 => i64::from(get!(b, big, i16, 2)),
            Scalar::U16 => i64::from(get!(b, big, u16, 2)),
            Scalar::I32 => i64::from(get!(b, big, i32, 4)),
            Scalar::U32 => i64::from(get!(b, big, u32, 4)),
            Scalar::F32 => get!(b, big, f32, 4) as i64,
            Scalar::F64 => get!(b, big, f64, 8) as i64,
        }
    }

    /// The value at the start of `b` (at least `size()` bytes) as a coordinate.
    #[inline]
    pub(super) fn float(self, b: &[u8], big: bool) -> f32 {
        match self {
            Scalar::F32 => get!(b, big, f32, 4),
            Scalar::F64 => get!(b, big, f64, 8) as f32,
            _ => self.int(b, big) as f32,
        }
    }

    /// The value at the start of `b` (at least `size()` bytes) in its own precision.
    pub(super) fn float64(self, b: &[u8], big: bool) -> f64 {
        match self {
            Scalar::F64 => get!(b, big, f64, 8),
            _ => f64::from(self.float(b, big)),
        }
    }
}

/// The message for a binary vertex whose position is not finite in `f32`; `xyz` are its
/// coordinates in the file's precision, where a double can be finite but beyond `f32`.
fn non_finite_position(xyz: [f64; 3]) -> String {
    let beyond = xyz.iter().find(|x| !(**x as f32).is_finite());
    match beyond {
        Some(x) if xyz.iter().all(|x| x.is_finite()) => {
            format!("coordinate {x:e} is beyond single precision (largest magnitude 3.4e38)")
        }
        _ => format!(
            "non-finite coordinate {}",
            Vec3::from(xyz.map(|x| x as f32))
        ),
    }
}

/// A binary body and what reading its rows needs.
pub(super) struct Body<'a> {
    /// The bytes after the header.
    bytes: &'a [u8],
    big: bool,
    target: &'a Target,
    path: &'a Path,
}

/// Reads a binary body.
pub(super) fn read_binary(
    bytes: &[u8],
    header: &Header,
    target: &Target,
    soup: &mut PolygonSoup,
    path: &Path,
    progress: &mut dyn FnMut(usize),
) -> Result<()> {
    let offset = header.body_start;
    let body = Body {
        bytes: &bytes[offset..],
        big: header.encoding == Encoding::BigEndian,
        target,
        path,
    };
    let element_error = |name: &[u8], row: u64, at: usize, message: String| -> Error {
        parse_error(
            path,
            None,
            format!(
                "{} {row} (byte offset {}): {message}",
                String::from_utf8_lossy(name),
                offset + at
            ),
        )
    };
    let mut pos = 0usize;
    for (e, element) in header.elements.iter().enumerate() {
        let fixed: Option<Vec<(usize, Scalar)>> = element
            .properties
            .iter()
            .scan(0usize, |at, (_, p)| match p {
                Property::Scalar(s) => {
                    let here = *at;
                    *at += s.size();
                    Some(Some((here, *s)))
                }
                Property::List { .. } => Some(None),
            })
            .collect();
        // Elements of scalars only have a fixed row size: slice them in one go.
        if let Some(fields) = fixed {
            let stride: usize = fields.iter().map(|(_, s)| s.size()).sum();
            // The size check before reading guarantees the rows are there, but a cheap
            // check here keeps this function safe on its own.
            let len = (element.count as usize)
                .checked_mul(stride)
                .filter(|&len| len <= body.bytes.len() - pos)
                .ok_or_else(|| element_error(element.name, 0, pos, "truncated file".to_string()))?;
            if e == target.vertex {
                let rows = &body.bytes[pos..pos + len];
                read_fixed_vertices(rows, stride, &fields, body.big, target, soup)
                    .map_err(|(r, m)| element_error(b"vertex", r as u64, pos + r * stride, m))?;
            }
            pos += len;
            progress(offset + pos);
            continue;
        }
        let mut polygons = Polygons::new(soup, target.vertex_count);
        let mut report = |at: usize| progress(offset + at);
        pos = match plain_index_rows(element, e, target) {
            Some(layout) => {
                read_plain_index_rows(&body, pos, element, &layout, &mut polygons, &mut report)
            }
            None => read_rows(&body, pos, element, e, &mut polygons, &mut report),
        }
        .map_err(|(row, at, m)| element_error(element.name, row, at, m))?;
        progress(offset + pos);
    }
    Ok(())
}

/// Reads the vertex element's rows of scalars, `stride` bytes each; on a bad vertex, its
/// row and the message.
fn read_fixed_vertices(
    rows: &[u8],
    stride: usize,
    fields: &[(usize, Scalar)],
    big: bool,
    target: &Target,
    soup: &mut PolygonSoup,
) -> std::result::Result<(), (usize, String)> {
    let [x, y, z] = target.layout.xyz.map(|i| fields[i]);
    let uv = target.layout.uv.map(|[u, v]| [fields[u], fields[v]]);
    let mut frame = Frame::default();
    for (r, row) in rows.chunks_exact(stride.max(1)).enumerate() {
        let get = |(at, s): (usize, Scalar)| s.float(&row[at..], big);
        let p = if frame.is_plain() {
            Vec3::new(get(x), get(y), get(z))
        } else {
            let get = |(at, s): (usize, Scalar)| s.float64(&row[at..], big);
            frame.place(glam::DVec3::new(get(x), get(y), get(z)))
        };
        if !p.is_finite() {
            let get = |(at, s): (usize, Scalar)| s.float64(&row[at..], big);
            return Err((r, non_finite_position([get(x), get(y), get(z)])));
        }
        soup.positions.push(p);
        if let Some([u, v]) = uv {
            let t = Vec2::new(get(u), get(v));
            if !t.is_finite() {
                return Err((r, format!("non-finite texture coordinate {t}")));
            }
            soup.uvs.push(t);
        }
    }
    soup.origin = frame.origin();
    Ok(())
}

/// The row layout of a surface element whose only list is its index list, with a
/// `uchar` count and 32-bit indices, as nearly every writer writes it.
struct PlainIndexRows {
    surface: Surface,
    /// Sizes of the scalars before the list and after it, and their sums.
    before: Vec<usize>,
    after: Vec<usize>,
    before_len: usize,
    after_len: usize,
    signed: bool,
}

impl PlainIndexRows {
    /// Where, reading scalars of `sizes` from `pos`, the first one past the body's end
    /// starts.
    fn first_missing(sizes: &[usize], mut pos: usize, body_len: usize) -> usize {
        for &size in sizes {
            if pos + size > body_len {
                return pos;
            }
            pos += size;
        }
        pos
    }
}

fn plain_index_rows(element: &Element, e: usize, target: &Target) -> Option<PlainIndexRows> {
    let (list, surface) = target
        .surfaces
        .iter()
        .find(|&&(s, _, _)| s == e)
        .map(|&(_, list, surface)| (list, surface))?;
    let signed = match element.properties[list].1 {
        Property::List {
            count: Scalar::U8,
            item: Scalar::I32,
        } => true,
        Property::List {
            count: Scalar::U8,
            item: Scalar::U32,
        } => false,
        _ => return None,
    };
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for (i, (_, p)) in element.properties.iter().enumerate() {
        match p {
            Property::Scalar(s) if i < list => before.push(s.size()),
            Property::Scalar(s) => after.push(s.size()),
            Property::List { .. } if i == list => {}
            Property::List { .. } => return None,
        }
    }
    Some(PlainIndexRows {
        surface,
        before_len: before.iter().sum(),
        after_len: after.iter().sum(),
        before,
        after,
        signed,
    })
}

/// A binary row's error: the row, the byte offset in the body, and the message.
type RowError = (u64, usize, String);

/// The error of row `row` cut short where a value at `at` should start.
fn truncated(row: u64, at: usize) -> RowError {
    (row, at, "truncated file: the file ends".to_string())
}

/// An index list's error as a binary row's: placed at the row's start `at`, except a
/// truncation, which has its own place.
fn list_error(e: ListError<RowError>, row: u64, at: usize) -> RowError {
    match e {
        ListError::Source(e) => e,
        ListError::Row(m) => (row, at, m),
        ListError::FewCorners(n) => (
            row,
            at,
            format!("face has {n} corners, at least 3 are needed"),
        ),
        ListError::Soup(e) => (row, at, e.to_string()),
    }
}

/// Reads the rows of a [`PlainIndexRows`] element from `pos`, with the same checks and
/// messages as [`read_rows`]; returns where the element ends. Not inlined: inside
/// `read_binary`, the row loop's values would live on the stack rather than in registers.
#[inline(never)]
fn read_plain_index_rows(
    body: &Body,
    mut pos: usize,
    element: &Element,
    layout: &PlainIndexRows,
    polygons: &mut Polygons,
    progress: &mut dyn FnMut(usize),
) -> std::result::Result<usize, RowError> {
    let (bytes, big) = (body.bytes, body.big);
    let index = |c: &[u8]| {
        let raw = get!(c, big, u32, 4);
        if layout.signed {
            i64::from(raw as i32)
        } else {
            i64::from(raw)
        }
    };
    for row in 0..element.count {
        if row % PROGRESS_ROWS == 0 {
            progress(pos);
        }
        let row_start = pos;
        if bytes.len() < pos + layout.before_len + 1 {
            let at = PlainIndexRows::first_missing(&layout.before, pos, bytes.len());
            return Err(truncated(row, at));
        }
        pos += layout.before_len;
        let n = usize::from(bytes[pos]);
        pos += 1;
        let items = |n: usize| match bytes.get(pos..pos + 4 * n) {
            Some(items) => Ok(items.chunks_exact(4).map(|c| Ok(index(c)))),
            None => Err(truncated(row, pos)),
        };
        read_index_list(polygons, Some(layout.surface), n as i64, items, body.path)
            .map_err(|e| list_error(e, row, row_start))?;
        pos += 4 * n;
        if bytes.len() < pos + layout.after_len {
            let at = PlainIndexRows::first_missing(&layout.after, pos, bytes.len());
            return Err(truncated(row, at));
        }
        pos += layout.after_len;
    }
    Ok(pos)
}

/// Reads the rows of an element with lists from `pos`, property by property; returns where
/// the element ends. Not inlined, as [`read_plain_index_rows`] is not.
#[inline(never)]
fn read_rows(
    body: &Body,
    mut pos: usize,
    element: &Element,
    e: usize,
    polygons: &mut Polygons,
    progress: &mut dyn FnMut(usize),
) -> std::result::Result<usize, RowError> {
    let layout = &body.target.layout;
    let is_vertex = e == body.target.vertex;
    let mut frame = Frame::default();
    for row in 0..element.count {
        if row % PROGRESS_ROWS == 0 {
            progress(pos);
        }
        let row_start = pos;
        let mut vertex = RowVertex::default();
        for (i, (_, p)) in element.properties.iter().enumerate() {
            pos = match *p {
                Property::Scalar(s) => {
                    let b = body.field(pos, s.size(), row)?;
                    if is_vertex {
                        vertex.take(layout, i, s, b, body.big);
                    }
                    pos + s.size()
                }
                Property::List { count, item } => {
                    let surface = body.target.surface(e, i);
                    body.read_list(pos, (row, row_start), count, item, surface, polygons)?
                }
            };
        }
        if is_vertex {
            vertex
                .push(&mut frame, layout, polygons.soup)
                .map_err(|m| (row, row_start, m))?;
        }
    }
    if is_vertex {
        polygons.soup.origin = frame.origin();
    }
    Ok(pos)
}

impl Body<'_> {
    /// The `size` bytes of a value of row `row` at `pos`.
    fn field(&self, pos: usize, size: usize, row: u64) -> std::result::Result<&[u8], RowError> {
        self.bytes
            .get(pos..pos + size)
            .ok_or_else(|| truncated(row, pos))
    }

    /// Reads the list property at `pos` of the row `(row, row_start)`, its count and its
    /// items, into `polygons` as `surface` says; returns where the next property starts.
    fn read_list(
        &self,
        pos: usize,
        (row, row_start): (u64, usize),
        count: Scalar,
        item: Scalar,
        surface: Option<Surface>,
        polygons: &mut Polygons,
    ) -> std::result::Result<usize, RowError> {
        let n = count.int(self.field(pos, count.size(), row)?, self.big);
        let pos = pos + count.size();
        let items = |n: usize| {
            let len = n
                .checked_mul(item.size())
                .filter(|&len| len <= self.bytes.len() - pos)
                .ok_or_else(|| truncated(row, pos))?;
            let values = self.bytes[pos..pos + len].chunks_exact(item.size());
            Ok(values.map(move |c| Ok(item.int(c, self.big))))
        };
        read_index_list(polygons, surface, n, items, self.path)
            .map_err(|e| list_error(e, row, row_start))?;
        // `read_index_list` took the list: `n` is a length whose items are there.
        Ok(pos + n as usize * item.size())
    }
}

/// A vertex row's values of interest as the general reader meets them: the position in the
/// file's precision, so that a double beyond `f32` is named as such, and the texture
/// coordinate.
#[derive(Default)]
struct RowVertex {
    position: [f64; 3],
    uv: [f32; 2],
}

impl RowVertex {
    /// Keeps scalar property `i`, a value of type `s` at the start of `b`, where it is a
    /// coordinate or a texture coordinate.
    fn take(&mut self, layout: &VertexLayout, i: usize, s: Scalar, b: &[u8], big: bool) {
        if let Some(axis) = layout.xyz.iter().position(|&a| a == i) {
            self.position[axis] = s.float64(b, big);
        }
        if let Some(k) = layout.uv.and_then(|uv| uv.iter().position(|&a| a == i)) {
            self.uv[k] = s.float(b, big);
        }
    }

    /// Places the vertex in `frame` and adds it to `soup`, or says why it cannot be.
    fn push(
        self,
        frame: &mut Frame,
        layout: &VertexLayout,
        soup: &mut PolygonSoup,
    ) -> std::result::Result<(), String> {
        let p = frame.place(glam::DVec3::from(self.position));
        let t = Vec2::from(self.uv);
        if !p.is_finite() {
            return Err(non_finite_position(self.position));
        }
        if !t.is_finite() {
            return Err(format!("non-finite texture coordinate {t}"));
        }
        soup.positions.push(p);
        if layout.uv.is_some() {
            soup.uvs.push(t);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::header::parse_header;
    use super::super::target::{allocate, locate};
    use super::super::tests::{check_square, parse};
    use super::*;
    use crate::io::test_support::parse_failure;

    /// A square of two triangles and a quad over it, as a header and a binary body in
    /// the given byte order, with types that exercise the conversions.
    fn binary_square(big: bool) -> Vec<u8> {
        let format = if big {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let mut bytes = format!(
            "ply\r\nformat {format} 1.0\r\ncomment mixed types\r\nelement vertex 4\r\n\
             property double x\r\nproperty float y\r\nproperty short z\r\nproperty uchar \
             confidence\r\nproperty float u\r\nproperty float v\r\nelement face 2\r\n\
             property uchar flags\r\nproperty list ushort uint vertex_index\r\nproperty list \
             uchar float texcoord\r\nelement edge 1\r\nproperty int vertex1\r\n\
             property int vertex2\r\nend_header\r\n"
        )
        .into_bytes();
        fn put<const N: usize>(bytes: &mut Vec<u8>, le: [u8; N], big: bool) {
            let mut b = le;
            if big {
                b.reverse();
            }
            bytes.extend_from_slice(&b);
        }
        for (i, (x, y, z)) in [(0.0, 0.0, 0), (1.0, 0.0, 0), (1.0, 1.0, -2), (0.0, 1.0, 0)]
            .into_iter()
            .enumerate()
        {
            put(&mut bytes, f64::to_le_bytes(x), big);
            put(&mut bytes, f32::to_le_bytes(y), big);
            put(&mut bytes, i16::to_le_bytes(z), big);
            bytes.push(7);
            put(&mut bytes, f32::to_le_bytes(i as f32 / 4.0), big);
            put(&mut bytes, f32::to_le_bytes(0.5), big);
        }
        for (corners, texcoords) in [(&[0u32, 1, 2][..], 2u8), (&[0, 2, 3, 1][..], 0)] {
            bytes.push(0xff);
            put(&mut bytes, (corners.len() as u16).to_le_bytes(), big);
            for &c in corners {
                put(&mut bytes, c.to_le_bytes(), big);
            }
            bytes.push(texcoords);
            for _ in 0..texcoords {
                put(&mut bytes, 9.0f32.to_le_bytes(), big);
            }
        }
        put(&mut bytes, 0i32.to_le_bytes(), big);
        put(&mut bytes, 1i32.to_le_bytes(), big);
        bytes
    }

    #[test]
    fn binary_both_byte_orders() {
        check_square(&parse(&binary_square(false)).unwrap());
        check_square(&parse(&binary_square(true)).unwrap());
    }

    #[test]
    fn binary_doubles_beyond_single_precision_are_named() {
        // Both readers of binary rows: fixed-size rows, and rows with a list to walk.
        for list in [false, true] {
            let mut bytes = format!(
                "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n\
                 property double y\nproperty double z\n{}element face 1\n\
                 property list uchar int vertex_indices\nend_header\n",
                if list {
                    "property list uchar uchar extra\n"
                } else {
                    ""
                }
            )
            .into_bytes();
            let header = bytes.len();
            let vertices = [[0.0, 0.0, 0.0], [1.0, 1e308, 0.0], [0.0, f64::NAN, 1e308]];
            for v in vertices {
                for x in v {
                    bytes.extend_from_slice(&x.to_le_bytes());
                }
                if list {
                    bytes.push(0);
                }
            }
            bytes.push(3);
            for c in [0i32, 1, 2] {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
            let row = 24 + usize::from(list);
            let (_, message) = parse_failure(parse(&bytes));
            assert_eq!(
                message,
                format!(
                    "vertex 1 (byte offset {}): coordinate 1e308 is beyond single precision \
                     (largest magnitude 3.4e38)",
                    header + row
                )
            );
            // With a NaN beside it, the row is non-finite whatever the precision.
            let at = header + row + 8;
            bytes[at..at + 8].copy_from_slice(&1.0f64.to_le_bytes());
            let (_, message) = parse_failure(parse(&bytes));
            assert!(
                message.starts_with(&format!(
                    "vertex 2 (byte offset {}): non-finite coordinate",
                    header + 2 * row
                )),
                "{message}"
            );
        }
    }

    #[test]
    fn plain_face_rows_read_as_the_general_reader_does() {
        // The fast reader of `uchar`-counted 32-bit index rows against the walk over the
        // properties, on the same rows: every truncation of the body, and bad rows.
        let head = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n\
                    property float y\nproperty float z\nelement face 3\nproperty uchar flags\n\
                    property list uchar uint vertex_indices\nproperty short a\n\
                    property uchar b\nend_header\n";
        let mut full = head.as_bytes().to_vec();
        for i in 0..9 {
            full.extend_from_slice(&(i as f32).to_be_bytes());
        }
        let face = |bytes: &mut Vec<u8>, corners: &[u32]| {
            bytes.push(1);
            bytes.push(corners.len() as u8);
            for c in corners {
                bytes.extend_from_slice(&c.to_be_bytes());
            }
            bytes.extend_from_slice(&[0, 2, 3]);
        };
        face(&mut full, &[0, 1, 2]);
        face(&mut full, &[2, 1, 0, 1]);
        face(&mut full, &[1, 2, 0]);
        let mut bad_index = full.clone();
        let at = bad_index.len() - 7;
        bad_index[at] = 9;
        let mut two_corners = full.clone();
        let at = two_corners.len() - 3 - 12 - 1;
        two_corners[at] = 2;
        let mut variants: Vec<Vec<u8>> = (0..=full.len() - head.len())
            .map(|cut| full[..head.len() + cut].to_vec())
            .collect();
        variants.extend([bad_index, two_corners]);
        for bytes in &variants {
            let header = parse_header(bytes, Path::new("t.ply")).unwrap();
            let target = locate(&header.elements).unwrap();
            let body = Body {
                bytes: &bytes[header.body_start..],
                big: true,
                target: &target,
                path: Path::new("t.ply"),
            };
            let element = &header.elements[1];
            let layout = plain_index_rows(element, 1, &target).expect("a plain layout");
            let start = 36.min(body.bytes.len());
            let (mut a, mut b) = (
                allocate(&header.elements, &target),
                allocate(&header.elements, &target),
            );
            let mut polygons = Polygons::new(&mut a, 3);
            let fast =
                read_plain_index_rows(&body, start, element, &layout, &mut polygons, &mut |_| {});
            let mut polygons = Polygons::new(&mut b, 3);
            let general = read_rows(&body, start, element, 1, &mut polygons, &mut |_| {});
            assert_eq!(fast, general, "{} bytes of body", body.bytes.len());
            if fast.is_ok() {
                assert_eq!(a, b);
            }
        }
    }
}
