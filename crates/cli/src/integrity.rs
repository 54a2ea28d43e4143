//! Integrity of design files: `lpvev design` seals every design file it
//! writes with a SHA-256 digest, and `simulate`, `replay`, `campaign` and
//! `export` verify it before they use the design, so that a gain edited
//! after certification never reaches a simulation result or an ECU
//! unnoticed.  The rules are those of `crates/cli/SPECS.md`, "Design file
//! (`design.json`) and its integrity record":
//!
//! * The record is the top-level key `integrity`:
//!   `{"algorithm": "sha-256", "covers": COVERS, "digest": "<64 hex digits>"}`.
//! * The digest is SHA-256 of the UTF-8 bytes of the *canonical form* of
//!   the design file without its `integrity` key ([`canonical`]): objects
//!   with their keys sorted (by code point), no whitespace, strings with
//!   the minimal JSON escapes, integers as written, every other number as
//!   the shortest decimal that reads back as the same `f64`
//!   ([`canonical_f64`]).  Reformatting (indentation, key order, `1e-7`
//!   written `1E-7` or `0.0000001`) leaves it unchanged; changing any
//!   value changes it.
//! * [`verify`] (the study commands: `simulate`, `replay`, `campaign`) and
//!   [`verify_for_export`] (after [`check`]) first check the recipe's data the commands use
//!   (so that a corrupted field is reported by name), then the digest, then
//!   the certificate (`certificate.holds`, `certificate.lmi_margin > 0`,
//!   `certificate.robustness.holds`).  A file that fails, or has no record
//!   (an earlier lpvev), is refused with exit 2 and nothing written; the
//!   study commands run it with [`ALLOW_OPTION`] (a warning on stderr and
//!   an `integrity` entry in `run.json`), `export` never does.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;
use serde_json::{json, Value};
use sha2::{Digest, Sha256};

use crate::error::CliError;
use crate::recipe::design_file::{AnyDesign, DetailedDesign, IntegrityJson};

/// The digest algorithm of this version.
pub const ALGORITHM: &str = "sha-256";

/// What the digest covers (the `covers` field, checked on reading).
pub const COVERS: &str =
    "every key except integrity, canonical JSON (sorted keys, no whitespace, shortest round-trip numbers)";

/// The command-line option that lets a study command run an unverified
/// design.
pub const ALLOW_OPTION: &str = "--allow-uncertified";

/// The canonical form of a JSON value (see the module documentation and
/// `crates/cli/SPECS.md`).
pub fn canonical(v: &Value) -> String {
    let mut out = String::new();
    write_canonical(v, &mut out);
    out
}

fn write_canonical(v: &Value, out: &mut String) {
    match v {
        Value::Null => out.push_str("null"),
        Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                let _ = write!(out, "{u}");
            } else if let Some(i) = n.as_i64() {
                let _ = write!(out, "{i}");
            } else {
                // A JSON number is finite (serde_json reads no NaN).
                out.push_str(&canonical_f64(n.as_f64().unwrap_or(f64::NAN)));
            }
        }
        Value::String(s) => write_string(s, out),
        Value::Array(a) => {
            out.push('[');
            for (k, x) in a.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                write_canonical(x, out);
            }
            out.push(']');
        }
        Value::Object(o) => {
            let mut keys: Vec<&String> = o.keys().collect();
            keys.sort();
            out.push('{');
            for (k, key) in keys.into_iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                write_string(key, out);
                out.push(':');
                write_canonical(&o[key.as_str()], out);
            }
            out.push('}');
        }
    }
}

/// A JSON string with the minimal escapes: `\"`, `\\`, `\b`, `\f`, `\n`,
/// `\r`, `\t`, `\u00xx` (lowercase hex) for the other control characters
/// below U+0020, every other character as its UTF-8 bytes.
fn write_string(s: &str, out: &mut String) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

/// The canonical text of a finite `f64`: the shortest digit string
/// `d₁d₂…dₙ` that reads back as `x` (Rust's `{:e}`), with its decimal
/// exponent `e` (`|x| = d₁.d₂…dₙ · 10ᵉ`), laid out as
/// * `-5 ≤ e ≤ 15`: positional, with at least one digit after the point
///   (`0.0`, `12.34`, `0.00001234`, `1234000.0`);
/// * otherwise: `d₁` then `.d₂…dₙ` when `n > 1`, `e`, the exponent with a
///   `-` only when negative (`1e-7`, `1.5e300`, `1e16`);
///
/// with a leading `-` for a negative number (and `-0.0`).
pub fn canonical_f64(x: f64) -> String {
    let sci = format!("{:e}", x.abs());
    let (mantissa, exp) = sci.split_once('e').unwrap_or((sci.as_str(), "0"));
    let e: i32 = exp.parse().unwrap_or(0);
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let n = digits.len() as i32;
    let mut s = String::new();
    if x.is_sign_negative() {
        s.push('-');
    }
    if (-5..=15).contains(&e) {
        if e < 0 {
            s.push_str("0.");
            s.extend(std::iter::repeat_n('0', (-e - 1) as usize));
            s.push_str(&digits);
        } else if e + 1 >= n {
            s.push_str(&digits);
            s.extend(std::iter::repeat_n('0', (e + 1 - n) as usize));
            s.push_str(".0");
        } else {
            let (int, frac) = digits.split_at((e + 1) as usize);
            let _ = write!(s, "{int}.{frac}");
        }
    } else {
        let (first, rest) = digits.split_at(1);
        s.push_str(first);
        if !rest.is_empty() {
            let _ = write!(s, ".{rest}");
        }
        let _ = write!(s, "e{e}");
    }
    s
}

/// SHA-256 of the canonical form of `v` without its top-level
/// `integrity` key, as 64 lowercase hexadecimal digits.
pub fn digest(v: &Value) -> String {
    let mut v = v.clone();
    if let Value::Object(o) = &mut v {
        o.remove("integrity");
    }
    let hash = Sha256::digest(canonical(&v).as_bytes());
    hash.iter().fold(String::with_capacity(64), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// A design file that carries an `integrity` record.
pub trait Sealed: Serialize {
    /// The record.
    fn integrity_mut(&mut self) -> &mut Option<IntegrityJson>;
}

impl Sealed for crate::recipe::design_file::BicycleDesign {
    fn integrity_mut(&mut self) -> &mut Option<IntegrityJson> {
        &mut self.integrity
    }
}

impl Sealed for DetailedDesign {
    fn integrity_mut(&mut self) -> &mut Option<IntegrityJson> {
        &mut self.integrity
    }
}

/// Seals `design` (sets its `integrity` record) and returns the file text
/// `lpvev design` writes; the digest is checked once more on that text.
pub fn sealed_text<T: Sealed>(design: &mut T) -> Result<String, CliError> {
    *design.integrity_mut() = None;
    let record = IntegrityJson {
        algorithm: ALGORITHM.into(),
        covers: COVERS.into(),
        digest: digest(&serde_json::to_value(&*design)?),
    };
    let want = record.digest.clone();
    *design.integrity_mut() = Some(record);
    let text = serde_json::to_string_pretty(&*design)?;
    let back: Value = serde_json::from_str(&text)?;
    let got = digest(&back);
    if got != want {
        return Err(CliError::DesignFailed(format!(
            "the design file text hashes to {got}, not to the sealed {want}"
        )));
    }
    Ok(text)
}

/// What reading a design file found about its integrity.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Integrity {
    /// Everything that stops the design from being trusted (empty: the
    /// digest verifies and the certificate holds).
    pub problems: Vec<String>,
}

impl Integrity {
    /// The digest verifies and the certificate holds.
    pub fn verified(&self) -> bool {
        self.problems.is_empty()
    }

    /// The entry of `run.json` (`allowed`: the run used [`ALLOW_OPTION`]).
    pub fn record(&self, allowed: bool) -> Value {
        if self.verified() {
            json!({ "verified": true })
        } else {
            json!({
                "verified": false,
                "problems": self.problems,
                "allowed_by": if allowed { Some(ALLOW_OPTION) } else { None },
            })
        }
    }
}

fn input(path: &Path, message: String) -> CliError {
    CliError::Input {
        path: path.to_path_buf(),
        message,
    }
}

/// Checks the recipe data that `simulate`, `replay` and `campaign` extract
/// from a detailed design ([`crate::recipe::Recipe::check_data`]), so that
/// a corrupted field is reported by name before the digest is checked.
fn check_data(path: &Path, d: &DetailedDesign) -> Result<(), CliError> {
    match crate::recipe::named(&d.recipe) {
        Some(r) => r.check_data(d).map_err(|m| input(path, m)),
        None => Ok(()),
    }
}

/// The digest and certificate of the design file at `path`, whose parsed
/// contents are `any` (the file is read once more; it must still hold the
/// same design).
pub fn check(path: &Path, any: &AnyDesign) -> Result<Integrity, CliError> {
    let text = crate::spec::read_text(path)?;
    let again = AnyDesign::from_text(path, &text)?;
    let same = match (any, &again) {
        (AnyDesign::Bicycle(a), AnyDesign::Bicycle(b)) => a == b,
        (AnyDesign::Detailed(a), AnyDesign::Detailed(b)) => a == b,
        _ => false,
    };
    if !same {
        return Err(input(
            path,
            "the file changed while it was being read; nothing was written".into(),
        ));
    }
    let value: Value = serde_json::from_str(&text).map_err(|e| CliError::Parse {
        path: path.to_path_buf(),
        message: format!("not a design file: {e}"),
    })?;
    let (record, holds, margin, robust) = match any {
        AnyDesign::Bicycle(d) => (
            &d.integrity,
            d.certificate.holds,
            d.certificate.lmi_margin,
            d.certificate.robustness.as_ref().map(|r| r.holds),
        ),
        AnyDesign::Detailed(d) => (
            &d.integrity,
            d.certificate.holds,
            d.certificate.lmi_margin,
            None,
        ),
    };
    let mut problems = Vec::new();
    match record {
        None => problems.push(
            "it has no `integrity` record (a design file of an earlier lpvev), so its gains \
             cannot be verified; run `lpvev design` on its spec again"
                .to_string(),
        ),
        Some(r) if r.algorithm != ALGORITHM => problems.push(format!(
            "field `integrity.algorithm` = \"{}\": expected \"{ALGORITHM}\", so the digest cannot be verified",
            r.algorithm
        )),
        Some(r) if r.covers != COVERS => problems.push(format!(
            "field `integrity.covers` = \"{}\": expected \"{COVERS}\", so the digest cannot be verified",
            r.covers
        )),
        Some(r) => {
            let found = digest(&value);
            if found != r.digest {
                problems.push(format!(
                    "digest mismatch: `integrity.digest` expected {} but the contents hash to {found} \
                     (sha-256 of the canonical form, crates/cli/SPECS.md): the design was edited \
                     after it was certified",
                    r.digest
                ));
            }
        }
    }
    if !holds {
        problems.push("the certificate failed (`certificate.holds` = false)".into());
    }
    if margin.is_nan() || margin <= 0.0 {
        problems.push(format!(
            "the certificate failed (`certificate.lmi_margin` = {margin}, expected > 0)"
        ));
    }
    if robust == Some(false) {
        problems
            .push("the certificate failed (`certificate.robustness.holds` = false)".to_string());
    }
    Ok(Integrity { problems })
}

/// Verification by `simulate`, `replay` and `campaign` (`what`: how the
/// design is named in messages, e.g. `"design"`): the recipe's data, then
/// [`check`].  An unverified design is refused (exit 2) unless
/// `allow_uncertified`, when a warning goes to stderr and the run goes on.
pub fn verify(
    path: &Path,
    any: &AnyDesign,
    allow_uncertified: bool,
) -> Result<Integrity, CliError> {
    if let AnyDesign::Detailed(d) = any {
        check_data(path, d)?;
    }
    let found = check(path, any)?;
    if !found.verified() {
        let problems = found.problems.join("; ");
        if !allow_uncertified {
            return Err(input(
                path,
                format!(
                    "refused: {problems}; nothing was written (to run it anyway for study, pass {ALLOW_OPTION})"
                ),
            ));
        }
        eprintln!(
            "warning: {}: {problems}; running it anyway ({ALLOW_OPTION}): the results are not those of a certified design, and run.json records it",
            path.display()
        );
    }
    Ok(found)
}

/// Verification by `export` of what [`check`] found (called after the
/// export data have been built, so that a corrupted field is reported by
/// name): an unverified design is always refused (exit 2).
pub fn verify_for_export(path: &Path, found: &Integrity) -> Result<(), CliError> {
    if found.verified() {
        Ok(())
    } else {
        Err(input(
            path,
            format!(
                "refused: {}; nothing was written (export takes only a design whose digest verifies and whose certificate holds: run `lpvev design` on its spec again)",
                found.problems.join("; ")
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kept_design_file_verifies_its_digest() {
        // The design files of `tests/data/designs/` (format 1) and
        // `tests/data/designs/format2/`, one per recipe each, as earlier
        // lpvevs wrote and sealed them.
        for (folder, r) in ["", "format2"]
            .into_iter()
            .flat_map(|f| crate::recipe::RECIPES.map(|r| (f, r)))
        {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/data/designs")
                .join(folder)
                .join(format!("{}.json", r.name()));
            let any = AnyDesign::read(&path).expect("reads");
            let found = check(&path, &any).expect("checked");
            assert!(found.verified(), "{}: {:?}", r.name(), found.problems);
        }
    }

    #[test]
    fn canonical_numbers_follow_the_documented_layout() {
        // Hand-derived from the rules of crates/cli/SPECS.md.
        let cases: [(f64, &str); 16] = [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (-2.5, "-2.5"),
            (0.1, "0.1"),
            (12.34, "12.34"),
            (1e-5, "0.00001"),
            (1.234e-5, "0.00001234"),
            (1e-6, "1e-6"),
            (-1.5e-7, "-1.5e-7"),
            (1e15, "1000000000000000.0"),
            (1.5e15, "1500000000000000.0"),
            (1e16, "1e16"),
            (1.5e300, "1.5e300"),
            (123456.789, "123456.789"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
        ];
        for (x, want) in cases {
            assert_eq!(canonical_f64(x), want, "{x:e}");
            assert_eq!(want.parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn canonical_json_sorts_keys_and_drops_whitespace() {
        let v: Value = serde_json::from_str(
            "{ \"b\": [1, 2.0, -3, 1E-7], \"a\": {\"é\": \"q\\\"\\n\\u0001\", \"Z\": null},\n \"c\": true }",
        )
        .unwrap();
        assert_eq!(
            canonical(&v),
            "{\"a\":{\"Z\":null,\"é\":\"q\\\"\\n\\u0001\"},\"b\":[1,2.0,-3,1e-7],\"c\":true}"
        );
    }

    #[test]
    fn the_digest_ignores_the_integrity_key_and_layout_but_not_values() {
        // SHA-256 of the three bytes "{}" (FIPS 180-4 test vector family;
        // value from `printf '{}' | sha256sum`).
        assert_eq!(
            digest(&json!({"integrity": {"digest": "x"}})),
            "44136fa355b3678a1146ad16f7e8649e94fb4fc21fe77e8310c060f61caaff8a"
        );
        let a: Value = serde_json::from_str("{\"g\": [[0.5, 1e3]], \"h\": 1}").unwrap();
        let b: Value = serde_json::from_str("{\"h\":1,\n\"g\":[[5E-1,1000.0]]}").unwrap();
        let c: Value =
            serde_json::from_str("{\"h\":1,\"g\":[[0.5000000000000001,1000.0]]}").unwrap();
        assert_eq!(digest(&a), digest(&b));
        assert_ne!(digest(&a), digest(&c));
    }
}
