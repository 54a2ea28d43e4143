//! Tests of the `finite_frequency_observer` recipe's spec readers.

use super::*;
use proptest::prelude::*;

/// `text` as a TOML basic string (escapes written here, independently
/// of the reader).
fn toml_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || c == '\u{7f}' => {
                out.push_str(&format!("\\u{:04X}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[test]
fn band_units() {
    let w = |t: &str| band_omega(&Quantity::Text(t.into()));
    let pi = std::f64::consts::PI;
    assert!((w("0.4 Hz").unwrap().unwrap() - 0.8 * pi).abs() < 1e-15);
    assert_eq!(w("2.5 rad/s").unwrap(), Some(2.5));
    assert_eq!(band_omega(&Quantity::Si(3.0)).unwrap(), Some(3.0));
    assert_eq!(w("entire").unwrap(), None);
    for bad in ["0 Hz", "-1 rad/s", "1 kHz", "fast", "1e9 rad/s"] {
        let e = w(bad).unwrap_err().to_string();
        assert!(e.contains("recipe.band"), "{bad}: {e}");
    }
}

proptest! {
    #[test]
    fn synthesis_reads_only_book_and_tight_and_names_the_field(text in ".{0,12}") {
        let toml = format!("synthesis = {}", toml_string(&text));
        #[derive(Deserialize)]
        struct T {
            synthesis: Synthesis,
        }
        match toml::from_str::<T>(&toml) {
            Ok(t) => prop_assert_eq!(
                Some(t.synthesis),
                match text.as_str() {
                    "book" => Some(Synthesis::Book),
                    "tight" => Some(Synthesis::Tight),
                    _ => None,
                }
            ),
            Err(e) => {
                prop_assert!(text != "book" && text != "tight");
                prop_assert!(e.to_string().contains("recipe.synthesis"), "{}", e);
            }
        }
    }

    #[test]
    fn band_text_never_panics_and_hz_is_two_pi_rad_per_s(x in 1e-6f64..1e4, text in ".{0,20}") {
        let _ = band_omega(&Quantity::Text(text));
        let hz = band_omega(&Quantity::Text(format!("{x} Hz"))).unwrap().unwrap();
        let rad = band_omega(&Quantity::Text(format!("{} rad/s", 2.0 * std::f64::consts::PI * x)));
        if let Ok(Some(r)) = rad {
            prop_assert!((hz - r).abs() <= 1e-12 * r);
        }
    }
}
