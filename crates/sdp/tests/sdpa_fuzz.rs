//! Fuzz of the SDPA file reader against where the defect was put: SDPLIB
//! files with invalid UTF-8 inserted, an entry's value or block made
//! invalid, or the file cut short, read from disk with `read_sdpa_file`.
//! The reader must not panic and must name the line the mutation made
//! invalid; the line is known independently, from where the mutation was
//! made (the file is valid up to it).  The command line adds the file's
//! path to these errors (`crates/cli/SPECS.md`, "Bad input").

use lpvev_sdp::sdpa::{read_sdpa_file, ParseError, SdpaError};
use proptest::prelude::*;

const FILES: [(&str, &str); 5] = [
    ("truss1", include_str!("data/sdplib/truss1.dat-s")),
    ("control1", include_str!("data/sdplib/control1.dat-s")),
    ("hinf1", include_str!("data/sdplib/hinf1.dat-s")),
    ("infp1", include_str!("data/sdplib/infp1.dat-s")),
    ("qap5", include_str!("data/sdplib/qap5.dat-s")),
];

/// Reads `bytes` as a file (the reader's own entry point).
fn read(tag: &str, bytes: &[u8]) -> Result<lpvev_sdp::Problem, SdpaError> {
    let dir = std::env::temp_dir().join(format!("lpvev-sdpa-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("{tag}-{:?}.dat-s", std::thread::current().id()));
    std::fs::write(&path, bytes).expect("write");
    let r = read_sdpa_file(&path);
    let _ = std::fs::remove_file(&path);
    r
}

/// Line numbers (1-based) of the entry lines: five numbers, after the header.
fn entry_lines(text: &str) -> Vec<usize> {
    let lines: Vec<&str> = text.lines().collect();
    let first = lines
        .iter()
        .position(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            f.len() == 5 && f[..4].iter().all(|x| x.parse::<usize>().is_ok())
        })
        .expect("an entry line");
    (first + 1..=lines.len())
        .filter(|&i| lines[i - 1].split_whitespace().count() == 5)
        .collect()
}

fn with_line(text: &str, line: usize, new: &str) -> String {
    text.lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == line { new } else { l })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// The number of blocks (second header number) of a valid SDPLIB file.
fn block_count(text: &str) -> usize {
    let p = lpvev_sdp::sdpa::read_sdpa(text).expect("valid file");
    p.blocks().len()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn invalid_utf8_is_reported_on_its_line(
        f in 0usize..FILES.len(),
        at in any::<prop::sample::Index>(),
        seq in prop::sample::select(vec![&b"\xff"[..], b"\xc3\x28", b"\xe2\x82", b"\xed\xa0\x80"]),
    ) {
        let (tag, text) = FILES[f];
        let at = at.index(text.len() + 1);
        let at = (0..=at).rev().find(|&a| text.is_char_boundary(a)).unwrap_or(0);
        let mut bytes = text.as_bytes().to_vec();
        bytes.splice(at..at, seq.iter().copied());
        let line = 1 + text.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count();
        match read(tag, &bytes) {
            Err(SdpaError::Parse { line: l, kind: ParseError::InvalidUtf8 }) => prop_assert_eq!(l, line),
            other => prop_assert!(false, "{tag}: expected invalid UTF-8 on line {line}, got {other:?}"),
        }
    }

    #[test]
    fn a_bad_entry_value_is_reported_on_its_line(
        f in 0usize..FILES.len(),
        k in any::<prop::sample::Index>(),
        token in prop::sample::select(vec!["x", "nan", "inf", "-inf", "1e999", "--1", "1..2", "0x1"]),
    ) {
        let (tag, text) = FILES[f];
        let lines = entry_lines(text);
        let line = lines[k.index(lines.len())];
        let old: Vec<&str> = text.lines().nth(line - 1).unwrap_or("").split_whitespace().collect();
        let new = format!("{} {} {} {} {token}", old[0], old[1], old[2], old[3]);
        let e = read(tag, with_line(text, line, &new).as_bytes());
        prop_assert!(e.is_err(), "{tag}: `{token}` on line {line} was accepted");
        let e = e.expect_err("error");
        prop_assert_eq!(e.line(), Some(line), "{}: {}", tag, e);
        let shown = e.to_string();
        prop_assert!(shown.starts_with(&format!("line {line}:")), "{}", shown);
        prop_assert!(shown.contains(token), "{}", shown);
    }

    #[test]
    fn a_block_out_of_range_is_reported_on_its_line(
        f in 0usize..FILES.len(),
        k in any::<prop::sample::Index>(),
        over in 0usize..1000,
    ) {
        let (tag, text) = FILES[f];
        let lines = entry_lines(text);
        let line = lines[k.index(lines.len())];
        let old: Vec<&str> = text.lines().nth(line - 1).unwrap_or("").split_whitespace().collect();
        // 0, or beyond the number of blocks.
        let block = if over == 0 { 0 } else { block_count(text) + over };
        let new = format!("{} {block} {} {} {}", old[0], old[2], old[3], old[4]);
        let e = read(tag, with_line(text, line, &new).as_bytes()).err();
        prop_assert!(e.is_some(), "{tag}: block {block} on line {line} was accepted");
        let e = e.expect("error");
        prop_assert_eq!(e.line(), Some(line), "{}: {}", tag, e);
    }

    #[test]
    fn a_file_cut_short_is_valid_or_wrong_on_its_last_line(
        f in 0usize..FILES.len(),
        at in any::<prop::sample::Index>(),
    ) {
        let (tag, text) = FILES[f];
        let first_entry = entry_lines(text)[0];
        let header_end: usize = text.lines().take(first_entry - 1).map(|l| l.len() + 1).sum();
        let cut = at.index(text.len());
        let cut = (0..=cut).rev().find(|&a| text.is_char_boundary(a)).unwrap_or(0);
        let cut_text = &text[..cut];
        // The line the text ends on (a final newline ends the line before).
        let last = cut_text.lines().count().max(1);
        match read(tag, cut_text.as_bytes()) {
            Ok(p) => {
                // Only whole entry lines were lost, or the header's last line
                // lost its trailing blanks or the tail of its last number
                // (a cut file that ends on a valid token is indistinguishable
                // from a complete one): every header token is there.
                let tokens_end = text[..header_end].trim_end().len();
                let last_token = text[..tokens_end]
                    .rfind(char::is_whitespace)
                    .map_or(0, |i| i + 1);
                prop_assert!(cut > last_token, "{tag}: a header cut at byte {cut} was accepted");
                prop_assert_eq!(p.num_vars(), lpvev_sdp::sdpa::read_sdpa(text).expect("valid").num_vars());
            }
            Err(e) => {
                let line = e.line().expect("a parse error");
                prop_assert!(line <= last + 1, "{tag}: cut at byte {cut} (line {last}), error on line {line}: {e}");
                if cut > header_end {
                    // Every line before the last is an intact entry line.
                    prop_assert_eq!(line, last, "{}: cut at byte {}: {}", tag, cut, e);
                }
            }
        }
    }
}

/// Every cut inside the header of every file, exhaustively: a cut is
/// accepted only once every header token has begun (a cut in the trailing
/// blanks of the header's last line, as `truss1` cut at byte 48, is a
/// complete header), and then reads the same number of variables.
#[test]
fn every_cut_in_a_header_is_refused_until_its_last_token() {
    for (tag, text) in FILES {
        let first_entry = entry_lines(text)[0];
        let header_end: usize = text
            .lines()
            .take(first_entry - 1)
            .map(|l| l.len() + 1)
            .sum();
        let tokens_end = text[..header_end].trim_end().len();
        let last_token = text[..tokens_end]
            .rfind(char::is_whitespace)
            .map_or(0, |i| i + 1);
        let m = lpvev_sdp::sdpa::read_sdpa(text).expect("valid").num_vars();
        for cut in (0..=header_end).filter(|&c| text.is_char_boundary(c)) {
            match read(tag, &text.as_bytes()[..cut]) {
                Ok(p) => {
                    assert!(
                        cut > last_token,
                        "{tag}: a header cut at byte {cut} was accepted"
                    );
                    assert_eq!(p.num_vars(), m, "{tag}: cut at byte {cut}");
                }
                Err(e) => assert!(e.line().is_some(), "{tag}: cut at byte {cut}: {e}"),
            }
        }
        // The complete header without its entries is a valid (empty) problem.
        assert!(read(tag, &text.as_bytes()[..tokens_end]).is_ok(), "{tag}");
    }
}
