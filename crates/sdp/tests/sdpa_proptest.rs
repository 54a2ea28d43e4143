//! Property tests of the SDPA reader and writer: no input makes the reader
//! panic, and every problem survives write-then-read unchanged.

use lpvev_sdp::sdpa::{read_sdpa, read_sdpa_file, write_sdpa};
use lpvev_sdp::{Block, Problem};
use proptest::prelude::*;

const TRUSS1: &str = include_str!("data/sdplib/truss1.dat-s");
const MCP_HEAD: &str = "\" a comment\n 3 = mDIM\n 2 = nBLOCK\n {2, -3}\n{+1.0,-2.5e-1,3}\n0 1 1 2 1.5\n1 2 3 3 -1\n2 1 2 2 4\n3 1 2 1 0.5\n";

/// Reads `text`; if accepted, the problem must survive write-then-read.
fn check(text: &str) -> Result<(), TestCaseError> {
    if let Ok(p) = read_sdpa(text) {
        let again = read_sdpa(&write_sdpa(&p));
        prop_assert_eq!(again.ok(), Some(p));
    }
    Ok(())
}

/// Characters the format is made of, so random text gets past the first checks.
fn sdpa_like_text() -> impl Strategy<Value = String> {
    proptest::string::string_regex("[0-9 \\n\\t{}(),.+\\-eE\"*=a-z]{0,400}").expect("valid regex")
}

#[derive(Clone, Debug)]
enum Mutation {
    Replace(usize, char),
    Delete(usize, usize),
    Insert(usize, String),
    DuplicateLine(usize),
    SwapLines(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let token = prop_oneof![
        Just("-".to_string()),
        Just("0".to_string()),
        Just(" 99999999999999999999 ".to_string()),
        Just(" -1000000000000 ".to_string()),
        Just("\n".to_string()),
        Just("\"".to_string()),
        Just("inf".to_string()),
        Just("1e309".to_string()),
        Just("{".to_string()),
        Just(",".to_string()),
        Just("\u{e9}".to_string()),
        any::<String>(),
    ];
    prop_oneof![
        (any::<usize>(), any::<char>()).prop_map(|(i, c)| Mutation::Replace(i, c)),
        (any::<usize>(), 0usize..20).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<usize>(), token).prop_map(|(i, t)| Mutation::Insert(i, t)),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Mutation::SwapLines(i, j)),
    ]
}

/// Applies the mutation at char positions taken modulo the length.
fn apply(text: &str, m: &Mutation) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    let len = chars.len().max(1);
    match m {
        Mutation::Replace(i, c) => {
            if !chars.is_empty() {
                chars[i % len] = *c;
            }
            chars.into_iter().collect()
        }
        Mutation::Delete(i, n) => {
            let start = (i % len).min(chars.len());
            let end = (start + n).min(chars.len());
            chars.drain(start..end);
            chars.into_iter().collect()
        }
        Mutation::Insert(i, t) => {
            let at = (i % len).min(chars.len());
            chars.splice(at..at, t.chars());
            chars.into_iter().collect()
        }
        Mutation::DuplicateLine(i) => {
            let mut lines: Vec<&str> = text.lines().collect();
            if !lines.is_empty() {
                let k = i % lines.len();
                lines.insert(k, lines[k]);
            }
            lines.join("\n")
        }
        Mutation::SwapLines(i, j) => {
            let mut lines: Vec<&str> = text.lines().collect();
            if !lines.is_empty() {
                let n = lines.len();
                lines.swap(i % n, j % n);
            }
            lines.join("\n")
        }
    }
}

/// A random valid problem: up to 4 blocks of order ≤ 5, up to 5 variables,
/// any finite values (including subnormals and extremes).
fn problem() -> impl Strategy<Value = Problem> {
    let block = prop_oneof![
        (1usize..6).prop_map(Block::Psd),
        (1usize..6).prop_map(Block::Diagonal)
    ];
    let finite = any::<f64>().prop_filter("finite", |v| v.is_finite());
    (
        proptest::collection::vec(block, 1..5),
        proptest::collection::vec(finite.clone(), 0..6),
    )
        .prop_flat_map(move |(blocks, c)| {
            let m = c.len();
            let nb = blocks.len();
            let entry = (0..=m, 0..nb, 0usize..5, 0usize..5, finite.clone());
            (
                Just(blocks),
                Just(c),
                proptest::collection::vec(entry, 0..40),
            )
        })
        .prop_map(|(blocks, c, entries)| {
            let mut p = Problem::new(blocks.clone(), c).expect("valid header");
            for (matrix, block, row, col, value) in entries {
                let n = blocks[block].size();
                let (row, col) = (row % n, col % n);
                let col = if matches!(blocks[block], Block::Diagonal(_)) {
                    row
                } else {
                    col
                };
                // Only one value per position, so sums cannot overflow.
                let _ = p.add_entry(matrix, block, row, col, value);
            }
            p.finish()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_strings_never_panic(text in any::<String>()) {
        check(&text)?;
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        check(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn sdpa_like_strings_never_panic(text in sdpa_like_text()) {
        check(&text)?;
    }

    #[test]
    fn mutated_truss1_never_panics(mutations in proptest::collection::vec(mutation(), 1..6)) {
        let mut text = TRUSS1.to_string();
        for m in &mutations {
            text = apply(&text, m);
        }
        check(&text)?;
    }

    #[test]
    fn mutated_small_file_never_panics(mutations in proptest::collection::vec(mutation(), 1..4)) {
        let mut text = MCP_HEAD.to_string();
        for m in &mutations {
            text = apply(&text, m);
        }
        check(&text)?;
    }

    #[test]
    fn random_problems_round_trip_exactly(p in problem()) {
        let text = write_sdpa(&p);
        let q = read_sdpa(&text);
        prop_assert_eq!(q.ok(), Some(p));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_file_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let dir = std::env::temp_dir().join(format!("lpvev-sdpa-prop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("random.dat-s");
        std::fs::write(&path, &bytes).expect("write");
        let _ = read_sdpa_file(&path);
    }
}

#[test]
fn the_unmutated_inputs_are_valid() {
    assert!(read_sdpa(TRUSS1).is_ok());
    let p = read_sdpa(MCP_HEAD).expect("valid");
    assert_eq!(p.c(), &[1.0, -0.25, 3.0]);
}
