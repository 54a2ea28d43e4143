//! The SDPA reader on every SDPLIB file of the test data, checked against
//! the sizes published in the SDPLIB table and against entries copied by
//! hand from the files, and the writer checked by write-then-read.

use std::path::PathBuf;

use lpvev_sdp::sdpa::{read_sdpa, read_sdpa_file, write_sdpa};
use lpvev_sdp::{Block, Problem};

fn sdplib_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/sdplib")
}

/// (problem, m, n = Σ |block size|) from the table of SDPLIB 1.2 (README.md).
const SDPLIB_SIZES: &[(&str, usize, usize)] = &[
    ("truss1", 6, 13),
    ("truss3", 27, 31),
    ("truss4", 12, 19),
    ("hinf1", 13, 14),
    ("hinf2", 13, 16),
    ("hinf3", 13, 16),
    ("hinf4", 13, 16),
    ("hinf5", 13, 16),
    ("hinf6", 13, 16),
    ("hinf7", 13, 16),
    ("hinf8", 13, 16),
    ("hinf9", 13, 16),
    ("control1", 21, 15),
    ("control2", 66, 30),
    ("theta1", 104, 50),
    ("mcp100", 100, 100),
    ("arch0", 174, 335),
    ("qap5", 136, 26),
    ("infp1", 10, 30),
    ("infp2", 10, 30),
    ("infd1", 10, 30),
    ("infd2", 10, 30),
];

fn read(name: &str) -> Problem {
    let path = sdplib_dir().join(format!("{name}.dat-s"));
    match read_sdpa_file(&path) {
        Ok(p) => p,
        Err(e) => panic!("{name}: {e}"),
    }
}

#[test]
fn every_sdplib_file_has_its_published_size() {
    for &(name, m, n) in SDPLIB_SIZES {
        let p = read(name);
        assert_eq!(p.num_vars(), m, "{name}: m");
        assert_eq!(p.c().len(), m, "{name}: length of c");
        assert_eq!(p.degree(), n, "{name}: n");
    }
}

#[test]
fn every_sdplib_file_is_in_the_size_table() {
    let mut names: Vec<String> = std::fs::read_dir(sdplib_dir())
        .expect("test data folder")
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_suffix(".dat-s").map(str::to_string)
        })
        .collect();
    names.sort();
    let mut table: Vec<String> = SDPLIB_SIZES.iter().map(|s| s.0.to_string()).collect();
    table.sort();
    assert_eq!(names, table);
}

#[test]
fn every_sdplib_file_survives_write_then_read() {
    for &(name, _, _) in SDPLIB_SIZES {
        let p = read(name);
        let text = write_sdpa(&p);
        let q = read_sdpa(&text).unwrap_or_else(|e| panic!("{name}: re-reading: {e}"));
        assert_eq!(p, q, "{name}: round trip changed the problem");
        assert_eq!(write_sdpa(&q), text, "{name}: writing is not deterministic");
    }
}

#[test]
fn block_structures_match_the_files() {
    assert_eq!(
        read("arch0").blocks(),
        &[Block::Psd(161), Block::Diagonal(174)]
    );
    assert_eq!(
        read("hinf1").blocks(),
        &[Block::Psd(4), Block::Psd(4), Block::Psd(6)]
    );
    let truss1 = read("truss1");
    assert_eq!(truss1.blocks().len(), 7);
    assert_eq!(truss1.blocks()[6], Block::Psd(1));
}

#[test]
#[allow(clippy::excessive_precision)] // values copied verbatim from the files
fn entries_match_lines_of_the_files() {
    // hinf1 line 5: "0 1 1 4 3.190383014044817500e-01"
    let hinf1 = read("hinf1");
    let b = hinf1.f0().block(0).expect("F0 block 1");
    assert!(b.entries.contains(&(0, 3, 3.190383014044817500e-01)));
    assert_eq!(hinf1.c()[0], -1.0);

    // mcp100 has c = {+1.0,+1.0,...} with braces and commas.
    let mcp = read("mcp100");
    assert!(mcp.c().iter().all(|&v| v == 1.0));
    // last line: "100 1 100 100 1.0"
    assert_eq!(
        mcp.f(99).block(0).map(|s| s.entries.clone()),
        Some(vec![(99, 99, 1.0)])
    );

    // qap5 starts with a comment line holding numbers, and lists explicit zeros
    // ("0 1   2   2   0"), which are dropped.
    let qap = read("qap5");
    assert_eq!(qap.c()[0], 25.0);
    assert_eq!(qap.c()[35], 26.0);
    assert!(qap
        .f0()
        .parts
        .iter()
        .all(|(_, s)| s.entries.iter().all(|e| e.2 != 0.0)));

    // arch0 last line: "174 2 174 174 1.0" (diagonal block 2)
    let arch = read("arch0");
    assert_eq!(
        arch.f(173).block(1).map(|s| s.entries.clone()),
        Some(vec![(173, 173, 1.0)])
    );
}

#[test]
fn sdpa_manual_example_with_trailing_text_is_read() {
    // The example of the SDPA user's manual (example1.dat-s).
    let text = "\"Example 1: mDim = 3, nBLOCK = 1, {2}\"\n   3  =  mDIM\n   1  =  nBOLCK\n   2  =  bLOCKsTRUCT\n{48, -8, 20}\n0 1 1 1 -11\n0 1 2 2 23\n1 1 1 1 10\n1 1 1 2 4\n2 1 2 2 -8\n3 1 1 2 -8\n3 1 2 2 -2\n";
    let p = read_sdpa(text).expect("manual example");
    assert_eq!(p.c(), &[48.0, -8.0, 20.0]);
    assert_eq!(p.blocks(), &[Block::Psd(2)]);
    assert_eq!(
        p.f0().block(0).map(|s| s.entries.clone()),
        Some(vec![(0, 0, -11.0), (1, 1, 23.0)])
    );
    assert_eq!(
        p.f(2).block(0).map(|s| s.entries.clone()),
        Some(vec![(0, 1, -8.0), (1, 1, -2.0)])
    );
}

#[test]
fn header_may_be_spread_over_lines_and_entries_may_be_lower_triangle() {
    let compact = "2 2 (3, -2) 1.5 -2.5\n1 1 1 2 4.0\n2 2 2 2 1.0\n0 1 3 1 7\n";
    let spread = "* comment\n\n2\n2\n3\n-2\n1.5\n-2.5\n1 1 2 1 4.0\n\n2 2 2 2 1.0\n0 1 1 3 7\n";
    let a = read_sdpa(compact).expect("compact");
    let b = read_sdpa(spread).expect("spread");
    assert_eq!(a, b);
    assert_eq!(
        a.f(0).block(0).map(|s| s.entries.clone()),
        Some(vec![(0, 1, 4.0)])
    );
    assert_eq!(
        a.f0().block(0).map(|s| s.entries.clone()),
        Some(vec![(0, 2, 7.0)])
    );
}

#[test]
fn repeated_entries_are_summed() {
    let text = "1\n1\n2\n1\n1 1 1 2 1.5\n1 1 2 1 2.0\n1 1 1 1 1\n1 1 1 1 -1\n";
    let p = read_sdpa(text).expect("valid");
    assert_eq!(
        p.f(0).block(0).map(|s| s.entries.clone()),
        Some(vec![(0, 1, 3.5)])
    );
}

#[test]
fn crlf_line_ends_are_accepted() {
    let text = "1\r\n1\r\n2\r\n1\r\n1 1 1 1 1\r\n";
    let p = read_sdpa(text).expect("CRLF file");
    assert_eq!(p.c(), &[1.0]);
}

#[test]
fn a_problem_without_variables_round_trips() {
    let mut p = Problem::new(vec![Block::Psd(2)], vec![]).expect("valid");
    p.add_entry(0, 0, 0, 1, 2.0).expect("valid");
    let p = p.finish();
    assert_eq!(read_sdpa(&write_sdpa(&p)).expect("re-read"), p);
}
