//! The PLY header: the `format` line, the elements and their properties, up to
//! `end_header`; the value types and what they are called in a header.

use crate::error::Result;
use crate::io::{Lines, Tokens, parse_error, quote};
use std::path::Path;

/// How the body after the header is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// A property's value type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    pub(super) fn parse(name: &[u8]) -> Option<Scalar> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub(super) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The type's name in a header, for messages.
    pub(super) fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "char",
            Scalar::U8 => "uchar",
            Scalar::I16 => "short",
            Scalar::U16 => "ushort",
            Scalar::I32 => "int",
            Scalar::U32 => "uint",
            Scalar::F32 => "float",
            Scalar::F64 => "double",
        }
    }

    /// The values of an integer type; `None` for floats.
    pub(super) fn range(self) -> Option<(i64, i64)> {
        Some(match self {
            Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
            Scalar::U8 => (0, u8::MAX.into()),
            Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
            Scalar::U16 => (0, u16::MAX.into()),
            Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
            Scalar::U32 => (0, u32::MAX.into()),
            Scalar::F32 | Scalar::F64 => return None,
        })
    }
}

/// One property of an element.
#[derive(Clone, Debug)]
pub(super) enum Property {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

/// An element declared in the header.
#[derive(Clone, Debug)]
pub(super) struct Element<'a> {
    pub(super) name: &'a [u8],
    pub(super) count: u64,
    pub(super) properties: Vec<(&'a [u8], Property)>,
}

impl Element<'_> {
    pub(super) fn property(&self, names: &[&[u8]]) -> Option<usize> {
        self.properties.iter().position(|(n, _)| names.contains(n))
    }

    /// Bytes (binary) or characters (ASCII) that a row needs at the least. Lists count as
    /// empty, so that a face with too few corners gets its own message rather than this
    /// bound's.
    pub(super) fn min_row(&self, encoding: Encoding) -> u128 {
        let mut total = 0u128;
        for (_, p) in &self.properties {
            let size = match p {
                Property::Scalar(s) => s.size(),
                Property::List { count, .. } => count.size(),
            };
            total += match encoding {
                // A token and a separator.
                Encoding::Ascii => 2,
                _ => size as u128,
            };
        }
        total
    }
}

/// A parsed header: the body's encoding and the elements it holds, in order.
pub(super) struct Header<'a> {
    pub(super) encoding: Encoding,
    pub(super) elements: Vec<Element<'a>>,
    /// The number of the `end_header` line.
    pub(super) end_line: usize,
    /// The byte offset where the body starts.
    pub(super) body_start: usize,
}

/// Reads the header up to and including `end_header`.
pub(super) fn parse_header<'a>(bytes: &'a [u8], path: &Path) -> Result<Header<'a>> {
    let err = |line: usize, message: String| parse_error(path, Some(line), message);
    let mut lines = Lines::new(bytes);
    match lines.next() {
        Some((_, b"ply")) => {}
        Some((_, first)) if crate::io::looks_binary(first) => {
            return Err(err(
                1,
                "binary data where the 'ply' header was expected".into(),
            ));
        }
        _ => return Err(err(1, "not a PLY file: the first line is not 'ply'".into())),
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut header_lines = 1;
    let mut ended = false;
    for (number, line) in lines.by_ref() {
        header_lines = number;
        if crate::io::looks_binary(line) {
            return Err(err(number, "binary data in the PLY header".into()));
        }
        let mut tokens = Tokens::new(line);
        match tokens.next() {
            None | Some(b"comment" | b"obj_info") => {}
            Some(b"format") => {
                encoding = Some(parse_format(&mut tokens).map_err(|m| err(number, m))?);
            }
            Some(b"element") => {
                let (Some(name), Some(count)) = (tokens.next(), tokens.next()) else {
                    return Err(err(number, "'element' needs a name and a count".into()));
                };
                let count = crate::io::parse_i64(count)
                    .and_then(|c| u64::try_from(c).ok())
                    .ok_or_else(|| {
                        err(
                            number,
                            format!("element count {} is not a count", quote(count)),
                        )
                    })?;
                // Which of two would be the one meant is a guess.
                if elements.iter().any(|e| e.name == name) {
                    return Err(err(
                        number,
                        format!("element {} is declared twice", quote(name)),
                    ));
                }
                elements.push(Element {
                    name,
                    count,
                    properties: Vec::new(),
                });
            }
            Some(b"property") => {
                let Some(element) = elements.last_mut() else {
                    return Err(err(number, "'property' before any 'element'".into()));
                };
                let (name, property) = parse_property(&mut tokens).map_err(|m| err(number, m))?;
                if element.properties.iter().any(|(n, _)| *n == name) {
                    return Err(err(
                        number,
                        format!(
                            "property {} is declared twice in element {}",
                            quote(name),
                            quote(element.name)
                        ),
                    ));
                }
                element.properties.push((name, property));
            }
            Some(b"end_header") => {
                ended = true;
                break;
            }
            Some(other) => {
                return Err(err(
                    number,
                    format!("unexpected {} in the header", quote(other)),
                ));
            }
        }
    }
    if !ended {
        return Err(err(
            header_lines,
            "truncated file: the header has no 'end_header'".into(),
        ));
    }
    let encoding =
        encoding.ok_or_else(|| err(header_lines, "the header has no 'format' line".into()))?;
    Ok(Header {
        encoding,
        elements,
        end_line: header_lines,
        body_start: lines.offset(),
    })
}

/// The rest of a `format` line: the encoding, and the version, which must be 1.0.
fn parse_format(tokens: &mut Tokens<'_>) -> std::result::Result<Encoding, String> {
    let encoding = match tokens.next() {
        Some(b"ascii") => Encoding::Ascii,
        Some(b"binary_little_endian") => Encoding::LittleEndian,
        Some(b"binary_big_endian") => Encoding::BigEndian,
        other => {
            return Err(format!(
                "unknown format {}",
                quote(other.unwrap_or_default())
            ));
        }
    };
    // 1.0 is the only version there is; another would be a format we do not know,
    // whatever its body looks like.
    match tokens.next() {
        Some(b"1.0") => Ok(encoding),
        Some(version) => Err(format!(
            "unsupported PLY version {} (expected 1.0)",
            quote(version)
        )),
        None => Err("the 'format' line has no version (expected 1.0)".into()),
    }
}

/// The rest of a `property` line: the name and the type.
fn parse_property<'a>(
    tokens: &mut Tokens<'a>,
) -> std::result::Result<(&'a [u8], Property), String> {
    let ty = tokens.next().unwrap_or_default();
    let unknown = |t: &[u8]| format!("unknown property type {}", quote(t));
    let property = if ty == b"list" {
        let count = tokens.next().unwrap_or_default();
        let count_ty = Scalar::parse(count).ok_or_else(|| unknown(count))?;
        if !count_ty.is_integer() {
            return Err("a list's count type must be an integer".into());
        }
        let item = tokens.next().unwrap_or_default();
        Property::List {
            count: count_ty,
            item: Scalar::parse(item).ok_or_else(|| unknown(item))?,
        }
    } else {
        Property::Scalar(Scalar::parse(ty).ok_or_else(|| unknown(ty))?)
    };
    let name = tokens.next().ok_or("'property' without a name")?;
    Ok((name, property))
}
#[cfg(test)]
mod tests {
    use super::super::tests::{TRIANGLE_HEADER, parse};
    use crate::io::test_support::parse_failure;

    #[test]
    fn header_rejects_duplicates_and_unknown_versions() {
        let cases: &[(String, usize, &str)] = &[
            // x_ply_dup_x.ply
            (
                TRIANGLE_HEADER.replace("property float x\n", "property float x\nproperty float x\n"),
                5,
                "property \"x\" is declared twice in element \"vertex\"",
            ),
            // x_ply_dup_prop.ply
            (
                TRIANGLE_HEADER.replace(
                    "property list uchar int vertex_indices\n",
                    "property list uchar int vertex_indices\nproperty list uchar int vertex_indices\n",
                ),
                9,
                "property \"vertex_indices\" is declared twice in element \"face\"",
            ),
            (
                TRIANGLE_HEADER.replace("element face 1\n", "element vertex 1\nelement face 1\n"),
                7,
                "element \"vertex\" is declared twice",
            ),
            // x_ply_ascii_v2.ply
            (
                TRIANGLE_HEADER.replace("1.0", "2.0"),
                2,
                "unsupported PLY version \"2.0\" (expected 1.0)",
            ),
            (
                TRIANGLE_HEADER.replace(" 1.0", ""),
                2,
                "the 'format' line has no version (expected 1.0)",
            ),
        ];
        for (text, line, problem) in cases {
            let (l, message) = parse_failure(parse(
                format!("{text}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").as_bytes(),
            ));
            assert_eq!(l, Some(*line), "{text:?}: {message}");
            assert!(message.contains(problem), "{text:?}: {message}");
        }
    }
}
