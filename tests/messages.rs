//! The unit's messages show computed numbers to meaningful digits: a time the unit adds up
//! (start time + T) reads as the decimal it is, not with the rounding of its double.

mod common;

use common::logged::Logged;
use crane::fmi::abi::*;
use crane::fmi::c_types::*;

/// Significant digits of every decimal number in `m` (integers and names left out).
fn decimal_digits(m: &str) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    let b = m.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
            j += 1;
        }
        let token = m[i..j].trim_end_matches('.');
        if token.contains('.') {
            let digits = token.bytes().filter(u8::is_ascii_digit).skip_while(|&c| c == b'0').count();
            out.push((token.to_string(), digits));
        }
        i = j.max(i + 1);
    }
    out
}

#[test]
fn the_move_end_after_a_start_time_reads_as_its_decimal() {
    // SPEC §7: Table 1's MSIC (n = 1, negated deceleration) takes 5 steps of 0.24 s and
    // cruises d / v_f = 2 s, so T = 3.2 s; from start time 0.1 s it ends at 3.3 s, which in
    // doubles is 3.3000000000000003. A stop time of 3.1 s stops it mid-move: the warning says so.
    let f = Logged::logging(true);
    assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.1, 1, 3.1), fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
    assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK, "{}", f.last_error());
    let messages: Vec<String> = f.log.lock().unwrap().last.iter().map(|(.., m)| m.clone()).collect();
    let warning = messages.iter().find(|m| m.contains("ends before the move does")).expect("the warning");
    assert!(warning.contains("ends at 3.3 s"), "{warning}");
    for m in &messages {
        for (token, digits) in decimal_digits(m) {
            assert!(digits < crane::digits::NOISY_DIGITS, "{token} in {m:?}");
        }
    }
}
