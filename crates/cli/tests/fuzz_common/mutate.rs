//! Deterministic mutations of valid input files, shared by the in-process
//! reader fuzz tests of the `lpvev` binary (`src/fuzz/`) and the
//! end-to-end `tests/fuzz_*.rs`.  A mutation is a pure function of the
//! original bytes and a seed, so every failing case is reproduced by its
//! seed alone (the test messages print it).
#![allow(dead_code)]

/// SplitMix64: a small, fixed, portable pseudo-random generator.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// The generator for `seed`.
    pub fn new(seed: u64) -> Self {
        Rng(seed ^ 0x9e37_79b9_7f4a_7c15)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A number in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// One element of `items`.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Replacement values for a TOML `key = value`: out-of-range numbers,
/// non-finite numbers, empty and nonsense strings, unit strings with
/// unknown or non-finite magnitudes, wrong types.
pub const TOML_VALUES: &[&str] = &[
    "1e999",
    "-1e999",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "5e-324",
    "0",
    "-0.0",
    "-1",
    "-273.15",
    "9223372036854775807",
    "-9223372036854775808",
    "\"\"",
    "\" \"",
    "\"3 parsecs\"",
    "\"NaN m/s\"",
    "\"inf s\"",
    "\"1e999 km/h\"",
    "\"-5 km/h\"",
    "\"0 s\"",
    "\"1e-300 ms\"",
    "\"36\"",
    "\"km/h\"",
    "\"\u{e9}\u{1f600}\"",
    "[]",
    "[[]]",
    "[1, \"a\", true]",
    "{}",
    "{ x = 1 }",
    "true",
    "1979-05-27T07:32:00Z",
];

/// Replacement fields of a CSV row.
pub const CSV_VALUES: &[&str] = &[
    "",
    " ",
    "abc",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e999",
    "-1e999",
    "1e308",
    "-1e308",
    "5e-324",
    "0",
    "-0",
    "-1",
    "1e6",
    "-1e6",
    "0x10",
    "1.2.3",
    "\"\"",
    "\"1",
    "3 parsecs",
    "\u{2212}1",
    "1,2",
    "\u{e9}",
];

/// Replacement values of a JSON document.
pub const JSON_VALUES: &[&str] = &[
    "null",
    "NaN",
    "1e999",
    "-1e999",
    "1e308",
    "-1e308",
    "5e-324",
    "0",
    "-1",
    "18446744073709551616",
    "\"\"",
    "\"3 parsecs\"",
    "\"observer\"",
    "\"fault_detector\"",
    "\"sliding_mode_observer\"",
    "[]",
    "[[]]",
    "[[1e308, 1e308], [1e308, 1e308]]",
    "{}",
    "true",
];

/// Replacement tokens of an SDPA file.
pub const SDPA_VALUES: &[&str] = &[
    "0",
    "-1",
    "99999",
    "100001",
    "18446744073709551616",
    "1e999",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "{",
    "}",
    ",",
    "\"",
    "*",
    "=",
    "x",
    "",
];

/// Invalid UTF-8 sequences.
const NOT_UTF8: &[&[u8]] = &[
    b"\xff",
    b"\xfe\xfe",
    b"\xc3\x28",
    b"\xe2\x82",
    b"\xed\xa0\x80",
];

/// Characters with a meaning in the formats (quotes, brackets, separators).
const SPECIAL: &[u8] = b"\"'[]{}=,#\n\r\t\\ 0-.e";

/// Kinds of mutation, numbered for the messages.
pub const KINDS: [&str; 9] = [
    "bit flip",
    "truncation",
    "deleted line",
    "duplicated line",
    "swapped lines",
    "value replaced",
    "invalid UTF-8 inserted",
    "special character",
    "two value replacements",
];

/// Line ranges `[start, end)` of `bytes` (without the newline).
fn lines(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\n' {
            out.push((start, i));
            start = i + 1;
        }
    }
    if start < bytes.len() {
        out.push((start, bytes.len()));
    }
    out
}

/// Byte ranges of the value-like tokens of `bytes`: maximal runs of
/// characters other than whitespace and `,=:[]{}` (a quoted string is one
/// token, quotes included); header rows and comments are tokens too.
fn tokens(bytes: &[u8]) -> Vec<(usize, usize)> {
    let delim = |b: u8| b" \t\r\n,=:[]{}".contains(&b);
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'"' {
            let start = i;
            i += 1;
            while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                i += 1;
            }
            i = (i + 1).min(bytes.len());
            out.push((start, i));
        } else if delim(bytes[i]) {
            i += 1;
        } else {
            let start = i;
            while i < bytes.len() && !delim(bytes[i]) && bytes[i] != b'"' {
                i += 1;
            }
            out.push((start, i));
        }
    }
    out
}

fn replace_value(bytes: &[u8], rng: &mut Rng, values: &[&str]) -> Vec<u8> {
    let t = tokens(bytes);
    if t.is_empty() {
        return bytes.to_vec();
    }
    let (a, b) = *rng.pick(&t);
    let mut out = bytes[..a].to_vec();
    out.extend_from_slice(rng.pick(values).as_bytes());
    out.extend_from_slice(&bytes[b..]);
    out
}

/// The mutation `kind` (an index of [`KINDS`]) of `bytes` with random
/// choices drawn from `rng`; `values`: the format's replacement values.
pub fn mutate_kind(bytes: &[u8], kind: usize, rng: &mut Rng, values: &[&str]) -> Vec<u8> {
    let n = bytes.len();
    let mut out = bytes.to_vec();
    let ls = lines(bytes);
    match kind % KINDS.len() {
        0 => {
            if n > 0 {
                out[rng.below(n)] ^= 1 << rng.below(8);
            }
        }
        1 => out.truncate(rng.below(n + 1)),
        2 | 3 => {
            if !ls.is_empty() {
                let (a, b) = ls[rng.below(ls.len())];
                let end = (b + 1).min(n);
                if kind % KINDS.len() == 2 {
                    out.drain(a..end);
                } else {
                    let mut line = bytes[a..b].to_vec();
                    line.push(b'\n');
                    out.splice(a..a, line);
                }
            }
        }
        4 => {
            if ls.len() >= 2 {
                let i = rng.below(ls.len());
                let j = rng.below(ls.len());
                let mut l: Vec<&[u8]> = ls.iter().map(|&(a, b)| &bytes[a..b]).collect();
                l.swap(i, j);
                out = l.join(&b'\n');
                out.push(b'\n');
            }
        }
        5 => out = replace_value(bytes, rng, values),
        6 => {
            let at = rng.below(n + 1);
            out.splice(at..at, rng.pick(NOT_UTF8).iter().copied());
        }
        7 => {
            if n > 0 {
                out[rng.below(n)] = *rng.pick(SPECIAL);
            }
        }
        _ => {
            out = replace_value(bytes, rng, values);
            out = replace_value(&out, rng, values);
        }
    }
    out
}

/// Mutation number `case` of `bytes`: its kind cycles through [`KINDS`]
/// and its random choices come from the seed `case`.
pub fn mutate(bytes: &[u8], case: u64, values: &[&str]) -> (usize, Vec<u8>) {
    let mut rng = Rng::new(case);
    let kind = (case % KINDS.len() as u64) as usize;
    (kind, mutate_kind(bytes, kind, &mut rng, values))
}

/// `text` with the value of the first `key = …` line (after optional
/// spaces) replaced by `value`: a hand-picked mutation.
pub fn set_toml_value(text: &str, key: &str, value: &str) -> String {
    let mut done = false;
    text.lines()
        .map(|l| {
            let t = l.trim_start();
            let is_key = t
                .strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='));
            if !done && is_key {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}
