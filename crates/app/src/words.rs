//! Words both front-ends print: a count with its noun in the right number, so that the window
//! and `segment` say "1 segment" and "2 segments" alike.

/// `n` followed by `noun` (given in the singular), in the plural unless `n` is 1: "1 face",
/// "0 faces", "3 patches". English's regular rule: `-es` after s, x, z, ch and sh, `-s`
/// otherwise (every noun meshseg counts is regular).
pub fn count(n: usize, noun: &str) -> String {
    format!("{n} {}", number(n, noun))
}

/// `noun` (given in the singular) in the number that `n` asks for: "face" for 1, "faces"
/// otherwise. For sentences that format the figure themselves (with thousands separators).
pub fn number(n: usize, noun: &str) -> String {
    if n == 1 {
        return noun.to_owned();
    }
    let sibilant = ["s", "x", "z", "ch", "sh"]
        .iter()
        .any(|e| noun.ends_with(e));
    if sibilant {
        format!("{noun}es")
    } else {
        format!("{noun}s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_agree_with_their_nouns() {
        assert_eq!(count(1, "segment"), "1 segment");
        assert_eq!(count(0, "segment"), "0 segments");
        assert_eq!(count(2, "face"), "2 faces");
        assert_eq!(count(1, "patch"), "1 patch");
        assert_eq!(count(3, "patch"), "3 patches");
        assert_eq!(count(12, "part"), "12 parts");
        assert_eq!(number(1, "file"), "file");
        assert_eq!(number(7, "box"), "boxes");
    }
}
