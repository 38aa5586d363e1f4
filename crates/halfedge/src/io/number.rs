//! Number tokens of the text formats: one fast decimal parser for every float read from
//! text (OBJ's plain vertex lines, and through [`parse_f32`] every coordinate of OBJ, OFF,
//! ASCII PLY and ASCII STL), and the integer parser.
//!
//! [`plain_decimal`] converts the common form, `[-+]digits[.digits][(e|E)[-+]digits]` with
//! up to 19 digits and a power of ten within 10^±22, several times faster than the
//! standard library, and hands back anything it cannot promise to round as the standard
//! library does; [`parse_f32`] then asks the standard library. So every float read from
//! text is the correctly rounded `f32` of its token, whichever path took it.

/// Parses a decimal floating-point token; `None` when it is not a number. The result is
/// the standard library's (`nan` and `inf` included), by [`plain_decimal`] where it can.
#[inline]
pub(crate) fn parse_f32(token: &[u8]) -> Option<f32> {
    match plain_decimal(token) {
        Some((value, len)) if len == token.len() => Some(value),
        _ => std::str::from_utf8(token).ok()?.parse().ok(),
    }
}

/// A decimal `[-+]digits[.digits][(e|E)[-+]digits]` at the start of `b`, ended by a blank
/// or the end of `b`, and its length; `None` where it is not one, or where the fast
/// conversion below cannot promise the correctly rounded `f32` (the general parser's
/// answer). The conversion is Clinger's: a mantissa below 2^53 and a power of ten within
/// 10^±22 are exact in f64, so one multiplication or division is correctly rounded in
/// f64; rounding that to f32 is then correct unless the f64 value falls exactly halfway
/// between two f32 values, which is handed back.
#[inline]
pub(crate) fn plain_decimal(b: &[u8]) -> Option<(f32, usize)> {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    let mut at = 0;
    let negative = match b.first()? {
        b'-' => {
            at = 1;
            true
        }
        b'+' => {
            at = 1;
            false
        }
        _ => false,
    };
    let mut mantissa: u64 = 0;
    let mut digits = 0usize;
    let mut exponent: i32 = 0;
    let mut seen_point = false;
    while let Some(&c) = b.get(at) {
        let d = c.wrapping_sub(b'0');
        if d <= 9 {
            // 19 digits always fit in u64; more are rare enough to hand back.
            if digits == 19 {
                return None;
            }
            mantissa = mantissa * 10 + u64::from(d);
            digits += 1;
            exponent -= i32::from(seen_point);
        } else if c == b'.' && !seen_point {
            seen_point = true;
        } else {
            break;
        }
        at += 1;
    }
    if digits == 0 {
        return None;
    }
    if let Some(b'e' | b'E') = b.get(at) {
        at += 1;
        let sign = match b.get(at) {
            Some(b'-') => {
                at += 1;
                -1
            }
            Some(b'+') => {
                at += 1;
                1
            }
            _ => 1,
        };
        let start = at;
        let mut e: i32 = 0;
        while let Some(&c) = b.get(at) {
            let d = c.wrapping_sub(b'0');
            if d > 9 || at - start == 4 {
                break;
            }
            e = e * 10 + i32::from(d);
            at += 1;
        }
        if at == start {
            return None;
        }
        exponent += sign * e;
    }
    if b.get(at).is_some_and(|&c| !super::is_blank(c)) || mantissa >= 1 << 53 {
        return None;
    }
    let m = mantissa as f64;
    let wide = match exponent {
        0..=22 => m * POW10[exponent as usize],
        -22..=-1 => m / POW10[(-exponent) as usize],
        _ => return None,
    };
    // Halfway between two f32 values: the 29 bits f32 drops are exactly 1000…0.
    let dropped = wide.to_bits() & ((1 << 29) - 1);
    if dropped == 1 << 28 || (wide != 0.0 && wide.abs() < f64::from(f32::MIN_POSITIVE)) {
        return None;
    }
    let x = wide as f32;
    if !x.is_finite() {
        return None;
    }
    Some((if negative { -x } else { x }, at))
}

/// Parses a decimal integer token with an optional sign; `None` on anything else or overflow
/// (which [`is_integer`] tells apart).
#[inline]
pub(crate) fn parse_i64(token: &[u8]) -> Option<i64> {
    let (negative, digits) = match token.first()? {
        b'-' => (true, &token[1..]),
        b'+' => (false, &token[1..]),
        _ => (false, token),
    };
    if digits.is_empty() {
        return None;
    }
    // The magnitude in u64, so that i64::MIN, whose magnitude i64 lacks, still parses.
    let mut magnitude: u64 = 0;
    for &b in digits {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        magnitude = magnitude.checked_mul(10)?.checked_add(u64::from(d))?;
    }
    if negative {
        0i64.checked_sub_unsigned(magnitude)
    } else {
        i64::try_from(magnitude).ok()
    }
}

/// Whether `token` is a decimal integer with an optional sign, of any size: a token that
/// is one but that [`parse_i64`] rejects is out of range, not malformed.
pub(crate) fn is_integer(token: &[u8]) -> bool {
    let digits = token
        .strip_prefix(b"-")
        .or(token.strip_prefix(b"+"))
        .unwrap_or(token);
    !digits.is_empty() && digits.iter().all(u8::is_ascii_digit)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic stream of pseudo-random numbers from `seed`.
    fn lcg(seed: u64) -> impl Iterator<Item = u64> {
        std::iter::successors(Some(seed), |x| {
            Some(
                x.wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407),
            )
        })
        .skip(1)
    }

    /// Tokens where the fast parser's rounding, range and syntax could go wrong: edge
    /// cases, short decimals (at most 8 digits, at most 9 after the point), and decimals
    /// of up to 19 digits with exponents and signs.
    fn tokens() -> Vec<String> {
        let mut tokens: Vec<String> = [
            "0",
            "-0",
            "+0.0",
            "1.",
            ".5",
            "-.5",
            "+3.25",
            "16777216",
            "16777217",
            "0.1",
            "0.30000001",
            "1e5",
            "1.5E-3",
            "2.5e+2",
            "123456.7",
            "9999999999",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            "3.4028235e38",
            "3.4028236e38",
            "1e-38",
            "1.1754944e-38",
            "9007199254740993",
            "1234567890123456789",
            "12345678901234567890",
            "0.0000000001",
            "0.00000000001",
            "1e",
            "1e+",
            "e5",
            ".",
            "-",
            "",
            "1.2.3",
            "nan",
            "inf",
            "-infinity",
            "1_0",
            "0x10",
            "1e00005",
            // Exactly halfway between two f32 values: 1 + 2^-24, and below f32's range.
            "1.000000059604644775390625",
            "16777217.0",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for x in lcg(12345).take(20000) {
            let digits = (x >> 33) % 100_000_000;
            let point = ((x >> 20) % 10) as usize;
            let mut s = digits.to_string();
            if point < s.len() {
                s.insert(s.len() - point, '.');
            }
            tokens.push(s);
        }
        for x in lcg(987654321).take(200_000) {
            let digits = ((x >> 11) % 10u64.pow(1 + (x % 19) as u32)).to_string();
            let point = ((x >> 7) % 24) as usize;
            let mut s = digits.clone();
            if point < s.len() {
                s.insert(s.len() - point, '.');
            }
            if x.is_multiple_of(5) {
                s.push_str(&format!("e{}", ((x >> 40) % 50) as i64 - 25));
            }
            if x.is_multiple_of(7) {
                s.insert(0, '-');
            }
            tokens.push(s);
        }
        tokens
    }

    #[test]
    fn floats_agree_with_the_standard_parser() {
        let tokens = tokens();
        let mut fast = 0;
        for t in &tokens {
            let expected: Option<f32> = t.parse().ok();
            let got = parse_f32(t.as_bytes());
            assert_eq!(
                got.map(f32::to_bits),
                expected.map(f32::to_bits),
                "{t:?}: {got:?} vs {expected:?}"
            );
            if let Some((got, len)) = plain_decimal(t.as_bytes()) {
                fast += 1;
                assert_eq!(len, t.len(), "{t:?}");
                assert_eq!(
                    Some(got.to_bits()),
                    expected.filter(|x| x.is_finite()).map(f32::to_bits),
                    "{t:?}: {got}"
                );
            }
        }
        // Most plain tokens take the fast path.
        assert!(fast > tokens.len() / 2, "{fast} of {}", tokens.len());
        assert_eq!(plain_decimal(b"1.5 2"), Some((1.5, 3)));
        assert_eq!(plain_decimal(b"1.5#"), None);
        // Both round in f64 to 1 + 2^-24, halfway between two f32 values, though one lies
        // above it and one below: only the standard parser can tell.
        assert_eq!(plain_decimal(b"1.0000000596046448"), None);
        assert_eq!(plain_decimal(b"1.0000000596046446"), None);
        assert_ne!(
            "1.0000000596046448".parse::<f32>(),
            "1.0000000596046446".parse::<f32>()
        );
    }

    #[test]
    fn integers_reject_overflow_and_junk() {
        assert_eq!(parse_i64(b"-12"), Some(-12));
        assert_eq!(parse_i64(b"+7"), Some(7));
        assert_eq!(parse_i64(b"99999999999999999999"), None);
        assert_eq!(parse_i64(b"-9223372036854775808"), Some(i64::MIN));
        assert_eq!(parse_i64(b"9223372036854775807"), Some(i64::MAX));
        assert_eq!(parse_i64(b"9223372036854775808"), None);
        assert_eq!(parse_i64(b"-9223372036854775809"), None);
        assert_eq!(parse_i64(b"1.0"), None);
        assert_eq!(parse_i64(b"-"), None);
    }
}
