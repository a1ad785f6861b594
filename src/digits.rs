//! Numbers in messages, rounded to meaningful digits.
//!
//! Messages are written with `{}` of an `f64`, which prints the shortest text that reads back
//! to the same double: exact for a value the user gave (`h = 0.55`), but a computed one shows
//! its rounding (`T = 3.200000000000001 s`, `d = 0.6000000000000077 m`). Rather than each of
//! the hundred-odd messages choosing a precision, the places where messages leave the crate
//! (the importer's logger, the command line's errors) pass them through [`round_long_numbers`]:
//! a decimal number of [`NOISY_DIGITS`] or more significant digits is the print of a
//! computation and is shown to [`SHOWN_DIGITS`]; a shorter one was given that way and stays.
//! Integers (counts, bytes, value references) and the digits inside names (`q1_0`, `A_15`,
//! `fmi2SetReal`, a GUID) are never touched.

use std::borrow::Cow;

/// Significant digits from which a decimal number is taken as a computation's print: a double
/// prints with 15–17 digits unless it is a short decimal, and no setting is given with more
/// than a dozen.
pub const NOISY_DIGITS: usize = 13;

/// Significant digits a computed number is shown with.
pub const SHOWN_DIGITS: usize = 6;

/// `x` to `digits` significant digits, trailing zeros dropped, in exponent form outside
/// 1e-4 ≤ |x| < 1e6 (`3.2`, `0.285`, `4.44731e16`, `1.5e-7`).
pub fn significant(x: f64, digits: usize) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let digits = digits.max(1);
    let sci = format!("{:.*e}", digits - 1, x);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let trim = |t: String| -> String {
        if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t }
    };
    if (-4..6).contains(&exp) {
        // the rounded value in fixed notation, with the decimals its significant digits need
        let rounded: f64 = sci.parse().unwrap_or(x);
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        trim(format!("{rounded:.decimals$}"))
    } else {
        format!("{}e{exp}", trim(mantissa.to_string()))
    }
}

/// `message` with every decimal number of [`NOISY_DIGITS`] or more significant digits shown to
/// [`SHOWN_DIGITS`].
pub fn round_long_numbers(message: &str) -> Cow<'_, str> {
    let b = message.as_bytes();
    let mut out = String::new();
    let mut copied = 0;
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() && (i == 0 || !is_word(b[i - 1]));
        if !starts {
            i += 1;
            continue;
        }
        let end = number_end(b, i);
        let token = &message[i..end];
        let decimal = token.contains(['.', 'e', 'E']);
        // a number glued to letters is part of a name (a GUID's group, `2n`)
        let inside_word = end < b.len() && (b[end].is_ascii_alphanumeric() || b[end] == b'_');
        if decimal && !inside_word && significant_digits(token) >= NOISY_DIGITS {
            if let Ok(x) = token.parse::<f64>() {
                out.push_str(&message[copied..i]);
                out.push_str(&significant(x, SHOWN_DIGITS));
                copied = end;
            }
        }
        i = end.max(i + 1);
    }
    if copied == 0 {
        return Cow::Borrowed(message);
    }
    out.push_str(&message[copied..]);
    Cow::Owned(out)
}

/// A byte that continues a name or a number (so a digit after it does not start one).
fn is_word(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_' || c == b'.'
}

/// The end of the number starting at `i`: digits, an optional fraction, an optional exponent.
fn number_end(b: &[u8], i: usize) -> usize {
    let digits = |mut j: usize| {
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        j
    };
    let mut j = digits(i);
    if j + 1 < b.len() && b[j] == b'.' && b[j + 1].is_ascii_digit() {
        j = digits(j + 1);
    }
    if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
        let k = if j + 1 < b.len() && (b[j + 1] == b'-' || b[j + 1] == b'+') { j + 2 } else { j + 1 };
        if k < b.len() && b[k].is_ascii_digit() {
            j = digits(k);
        }
    }
    j
}

/// Significant digits of a decimal token's mantissa (leading zeros are not significant).
fn significant_digits(token: &str) -> usize {
    let mantissa = token.split(['e', 'E']).next().unwrap_or("");
    mantissa.bytes().filter(u8::is_ascii_digit).skip_while(|&c| c == b'0').count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_computed_number_reads_as_the_decimal_it_rounds() {
        // the sums of doubles that print with their rounding: 0.1·32, 0.1 + 0.2, …
        let t = (0..32).map(|_| 0.1).sum::<f64>();
        assert_ne!(format!("{t}"), "3.2", "the print shows the rounding");
        assert_eq!(round_long_numbers(&format!("T = {t} s")), "T = 3.2 s");
        assert_eq!(round_long_numbers(&format!("{} m", 0.1 + 0.2)), "0.3 m");
        assert_eq!(round_long_numbers("TORB over 0.6000000000000077 m"), "TORB over 0.6 m");
        assert_eq!(round_long_numbers("dtau = 0.28500000000000003 s"), "dtau = 0.285 s");
        assert_eq!(round_long_numbers("|A_15| = 44473092042196832.5 m/s2"), "|A_15| = 4.44731e16 m/s2");
        assert_eq!(round_long_numbers("h = 1.2345678901234e-7 m"), "h = 1.23457e-7 m");
        assert_eq!(round_long_numbers("x = -2.0000000000000004"), "x = -2");
    }

    #[test]
    fn given_numbers_names_and_integers_stay() {
        for m in [
            "h = 0.55 m is above H = 0.5 m",
            "a_max = 1e-9 m/s2, dtau_grid = 0.01 s",
            "q1_0 = 0.123456789012 m",
            "memory allocation of 1040387072 bytes; value reference 4294967295",
            "fmi2SetReal on q[12]; guid {8c4e810f-3df3-4a00-8276-176fa3c9f000}",
            "A_15, 2n + 3 = 13 steps, version 0.1.0",
            "NaN and inf, 1.5e308",
        ] {
            assert!(matches!(round_long_numbers(m), Cow::Borrowed(_)), "{m} -> {}", round_long_numbers(m));
        }
    }

    #[test]
    fn significant_digits_in_fixed_and_exponent_form() {
        assert_eq!(significant(3.200000000000001, 6), "3.2");
        assert_eq!(significant(123456.7, 6), "123457");
        assert_eq!(significant(1234567.8, 6), "1.23457e6");
        assert_eq!(significant(99999.95, 6), "99999.9");
        assert_eq!(significant(0.000123456789, 6), "0.000123457");
        assert_eq!(significant(0.0000123456789, 6), "1.23457e-5");
        assert_eq!(significant(-0.6000000000000077, 6), "-0.6");
        assert_eq!(significant(9.9999999, 6), "10");
        assert_eq!(significant(f64::INFINITY, 6), "inf");
    }
}
