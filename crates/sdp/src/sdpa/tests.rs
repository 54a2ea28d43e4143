//! Unit tests of the parent module.

use super::*;

#[test]
fn numbers_are_written_in_shortest_round_trip_form() {
    for v in [
        0.0,
        -0.0,
        1.0,
        -2.5,
        0.1,
        1.0 / 3.0,
        1e-300,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        -1.7976931348623157e308,
        123456789012345680.0,
        1e-5,
        f64::from_bits(1e16f64.to_bits() - 1),
    ] {
        let text = format_f64(v);
        assert_eq!(text.parse::<f64>().ok(), Some(v), "{v} written as {text}");
    }
    assert_eq!(format_f64(1.0), "1");
    assert_eq!(format_f64(-0.25), "-0.25");
    assert_eq!(format_f64(1e-300), "1e-300");
}

#[test]
fn long_tokens_are_shortened_in_messages() {
    let long = "x".repeat(1000);
    assert_eq!(quote(&long).chars().count(), MAX_QUOTED_CHARS + 1);
    assert_eq!(quote("abc"), "abc");
}
