//! The `.seg` segmentation format of the Princeton Segmentation Benchmark: one
//! non-negative integer label per line, line `i` for face `i` of the mesh.

use std::path::Path;

use crate::{Error, Result};

/// Reads a `.seg` file: one label per face. Errors name the file and, where there is
/// one, the line (see [`parse_seg`]).
pub fn read_seg(path: &Path) -> Result<Vec<u32>> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::SegFile {
        path: name.clone(),
        message: e.to_string(),
    })?;
    parse_seg(&text, &name)
}

/// Parses the text of a `.seg` file; `name` is used in error messages.
///
/// Each line holds one label, surrounding whitespace allowed (so `\r\n` files parse).
/// Blank lines are allowed only at the end. A line that is not an integer, a negative
/// label, one beyond `u32`, a blank line before the last label, or a text without any
/// label is an [`Error::SegFile`].
pub fn parse_seg(text: &str, name: &str) -> Result<Vec<u32>> {
    let error = |message: String| Error::SegFile {
        path: name.to_string(),
        message,
    };
    // Some editors start a text file with a byte-order mark; it is not part of the label.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut labels = Vec::new();
    let mut first_blank = None;
    for (i, line) in text.lines().enumerate() {
        let line_number = i + 1;
        let token = line.trim();
        if token.is_empty() {
            first_blank.get_or_insert(line_number);
            continue;
        }
        if let Some(blank) = first_blank {
            return Err(error(format!(
                "line {blank}: empty line before the label on line {line_number}"
            )));
        }
        let value: i64 = token.parse().map_err(|_| {
            // Digits that overflow are an integer all the same, just not a label.
            let digits = token.strip_prefix(['-', '+']).unwrap_or(token);
            let integer = !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit());
            error(match (integer, token.starts_with('-')) {
                (true, true) => format!("line {line_number}: label {token} is negative"),
                (true, false) => format!("line {line_number}: label {token} is too large"),
                (false, _) => format!("line {line_number}: `{token}` is not an integer"),
            })
        })?;
        if value < 0 {
            return Err(error(format!(
                "line {line_number}: label {value} is negative"
            )));
        }
        let label = u32::try_from(value)
            .map_err(|_| error(format!("line {line_number}: label {value} is too large")))?;
        labels.push(label);
    }
    if labels.is_empty() {
        return Err(error("the file holds no labels".to_string()));
    }
    Ok(labels)
}

/// Writes `labels` as a `.seg` file, one per line.
///
/// The file is written with [`halfedge::io::write_atomically`]: to a temporary file in the
/// same folder, then renamed over `path`, so a reader (or a crash) never sees a half-written
/// segmentation. Fails with [`halfedge::Error::Io`] naming `path`.
pub fn write_seg(path: &Path, labels: &[u32]) -> halfedge::Result<()> {
    halfedge::io::write_atomically(path, |out| {
        for label in labels {
            writeln!(out, "{label}")?;
        }
        Ok(())
    })
}

/// Relabels to `0..m` in order of first appearance: the canonical form of a
/// segmentation, in which two labellings of the same partition are equal.
pub fn normalise_labels(labels: &[u32]) -> Vec<u32> {
    let mut renamed = std::collections::HashMap::new();
    labels
        .iter()
        .map(|&l| {
            let next = renamed.len() as u32;
            *renamed.entry(l).or_insert(next)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(result: Result<Vec<u32>>) -> String {
        match result {
            Err(e) => e.to_string(),
            Ok(labels) => panic!("expected an error, got {labels:?}"),
        }
    }

    #[test]
    fn parses_labels_with_trailing_blank_lines_and_crlf() {
        assert_eq!(parse_seg("5\n5\n0\n", "a.seg").unwrap(), vec![5, 5, 0]);
        assert_eq!(parse_seg("1\r\n2\r\n\r\n\n", "a.seg").unwrap(), vec![1, 2]);
        assert_eq!(parse_seg(" 3 \n4", "a.seg").unwrap(), vec![3, 4]);
        // A byte-order mark before the first label.
        assert_eq!(parse_seg("\u{feff}7\n8\n", "a.seg").unwrap(), vec![7, 8]);
    }

    #[test]
    fn errors_name_the_file_and_the_line() {
        assert_eq!(
            message(parse_seg("1\nx\n", "m.seg")),
            "m.seg: line 2: `x` is not an integer"
        );
        assert_eq!(
            message(parse_seg("1\n2\n-3\n", "m.seg")),
            "m.seg: line 3: label -3 is negative"
        );
        assert_eq!(
            message(parse_seg("1.5\n", "m.seg")),
            "m.seg: line 1: `1.5` is not an integer"
        );
        assert_eq!(
            message(parse_seg("4294967296\n", "m.seg")),
            "m.seg: line 1: label 4294967296 is too large"
        );
        assert_eq!(
            message(parse_seg("99999999999999999999\n", "m.seg")),
            "m.seg: line 1: label 99999999999999999999 is too large"
        );
        assert_eq!(
            message(parse_seg("-99999999999999999999\n", "m.seg")),
            "m.seg: line 1: label -99999999999999999999 is negative"
        );
        assert_eq!(
            message(parse_seg("1\n\n2\n", "m.seg")),
            "m.seg: line 2: empty line before the label on line 3"
        );
        assert_eq!(
            message(parse_seg("", "m.seg")),
            "m.seg: the file holds no labels"
        );
        assert_eq!(
            message(parse_seg("\n \n", "m.seg")),
            "m.seg: the file holds no labels"
        );
    }

    #[test]
    fn write_then_read_round_trips_and_leaves_no_temporary() {
        let folder = std::env::temp_dir().join(format!("meshseg-seg-test-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        let path = folder.join("model.seg");
        write_seg(&path, &[3, 1, 4, 1, 5]).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "3\n1\n4\n1\n5\n");
        // Overwriting replaces the whole file.
        write_seg(&path, &[2]).unwrap();
        assert_eq!(read_seg(&path).unwrap(), vec![2]);
        let entries: Vec<_> = std::fs::read_dir(&folder).unwrap().collect();
        assert_eq!(entries.len(), 1, "the temporary file was left behind");
        std::fs::remove_dir_all(&folder).unwrap();
    }

    #[test]
    fn read_of_a_missing_file_names_it() {
        let e = message(read_seg(Path::new("/nonexistent/meshseg/x.seg")));
        assert!(e.starts_with("/nonexistent/meshseg/x.seg: "), "{e}");
    }

    #[test]
    fn reads_a_benchmark_file() {
        // The repository's own benchmark-format file: the table's ground truth, one label per
        // face of `assets/table.obj` (8,868 faces), labels 0 to 4 (counted with awk).
        let path = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../assets/table.seg"
        ));
        let labels = read_seg(path).unwrap();
        assert_eq!(labels.len(), 8868);
        let mut counts = [0usize; 5];
        for &l in &labels {
            counts[l as usize] += 1;
        }
        assert_eq!(counts, [6601, 613, 551, 553, 550]);
    }

    #[test]
    fn normalise_relabels_by_first_appearance() {
        assert_eq!(
            normalise_labels(&[7, 7, 3, 9, 3, 7]),
            vec![0, 0, 1, 2, 1, 0]
        );
        assert_eq!(normalise_labels(&[]), Vec::<u32>::new());
        let once = normalise_labels(&[5, 2, 2, 8]);
        assert_eq!(normalise_labels(&once), once);
    }
}
