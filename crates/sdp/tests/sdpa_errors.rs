//! Every defect of an SDPA file is reported as an error naming the line and
//! what is wrong.

use lpvev_sdp::sdpa::{read_sdpa, read_sdpa_file, SdpaError};

/// The error message for `text`, which must be rejected.
fn message(text: &str) -> String {
    match read_sdpa(text) {
        Ok(p) => panic!("accepted {text:?} as {p:?}"),
        Err(e) => e.to_string(),
    }
}

fn assert_message(text: &str, expected: &str) {
    assert_eq!(message(text), expected, "for input {text:?}");
}

/// A valid file: m = 2, blocks {2, -3}; entries start on line 5.
const HEADER: &str = "2\n2\n2 -3\n1.0 2.0\n";

#[test]
fn block_index_out_of_range() {
    assert_message(
        "2\n3\n2 2 -3\n1.0 2.0\n0 1 1 1 1\n1 2 1 2 1\n1 4 1 1 1\n",
        "line 7: block index 4 out of range 1..=3",
    );
    assert_message(
        &format!("{HEADER}0 0 1 1 1\n"),
        "line 5: block index 0 out of range 1..=2",
    );
}

#[test]
fn non_numeric_block_size() {
    assert_message(
        "2\n2\nabc 2\n1 2\n",
        "line 3: expected block size, found 'abc'",
    );
}

#[test]
fn matrix_row_and_column_out_of_range() {
    assert_message(
        &format!("{HEADER}3 1 1 1 1\n"),
        "line 5: matrix index 3 out of range 0..=2",
    );
    assert_message(
        &format!("{HEADER}1 1 3 1 1\n"),
        "line 5: row index in block 1 3 out of range 1..=2",
    );
    assert_message(
        &format!("{HEADER}1 2 1 4 1\n"),
        "line 5: column index in block 2 4 out of range 1..=3",
    );
    assert_message(
        &format!("{HEADER}1 -1 1 1 1\n"),
        "line 5: block index -1 out of range 1..=2",
    );
}

#[test]
fn off_diagonal_entry_in_diagonal_block() {
    assert_message(
        &format!("{HEADER}\n0 2 1 1 1\n0 2 1 3 5.0\n"),
        "line 7: off-diagonal entry (1, 3) in diagonal block 2",
    );
}

#[test]
fn non_finite_values() {
    assert_message(
        &format!("{HEADER}1 1 1 1 inf\n"),
        "line 5: value of F1 block 1 (1, 1) is not finite: 'inf'",
    );
    assert_message(
        &format!("{HEADER}1 1 1 2 NaN\n"),
        "line 5: value of F1 block 1 (1, 2) is not finite: 'NaN'",
    );
    assert_message(
        &format!("{HEADER}1 1 1 2 1e400\n"),
        "line 5: value of F1 block 1 (1, 2) is not finite: '1e400'",
    );
    assert_message(
        "2\n1\n2\n1.0\n-infinity\n",
        "line 5: c[2] is not finite: '-infinity'",
    );
}

#[test]
fn sum_of_repeated_entries_overflowing() {
    assert_message(
        &format!("{HEADER}1 1 1 2 1e308\n1 1 2 1 1e308\n"),
        "line 6: the sum of repeated entries of F1 block 1 (1, 2) is not finite",
    );
}

#[test]
fn missing_c_entries() {
    assert_message(
        "3\n1\n2\n1.0 2.0\n",
        "line 4: missing entries of c: expected 3, found 2",
    );
    assert_message(
        "1000000000000000\n1\n2\n1.0 2.0\n",
        "line 4: missing entries of c: expected 1000000000000000, found 2",
    );
}

#[test]
fn truncated_header() {
    assert_message(
        "",
        "line 1: expected m (the number of variables), found end of file",
    );
    assert_message(
        "\"only a comment\n",
        "line 1: expected m (the number of variables), found end of file",
    );
    assert_message(
        "2\n",
        "line 1: expected the number of blocks, found end of file",
    );
    assert_message(
        "2\n3\n1 1\n",
        "line 3: expected block size, found end of file",
    );
}

#[test]
fn huge_integers_overflow() {
    assert_message(
        "99999999999999999999999\n1\n1\n",
        "line 1: m (the number of variables) '99999999999999999999999' is too large for a 64-bit integer",
    );
    assert_message(
        &format!("{HEADER}1 1 1 123456789012345678901234567890 1\n"),
        "line 5: column index in block 1 '123456789012345678901234567890' is too large for a 64-bit integer",
    );
    assert_message(
        "1\n1\n-9223372036854775808\n",
        "line 3: diagonal block size 9223372036854775808 exceeds the limit 100000000",
    );
}

#[test]
fn absurd_sizes_are_capped_without_allocating() {
    assert_message(
        "1\n1\n1000000000000\n1.0\n",
        "line 3: PSD block size 1000000000000 exceeds the limit 100000",
    );
    assert_message(
        "1\n1\n-1000000000000\n1.0\n",
        "line 3: diagonal block size 1000000000000 exceeds the limit 100000000",
    );
    assert_message(
        "1\n3\n-60000000 -60000000 1\n1.0\n",
        "line 3: the total block order 120000000 exceeds the limit 100000000",
    );
    // A huge block count is bounded by the sizes present in the file.
    assert_message(
        "1\n1000000000000\n2 2\n",
        "line 3: expected block size, found end of file",
    );
}

#[test]
fn counts_and_sizes_must_be_positive() {
    assert_message(
        "-1\n1\n2\n",
        "line 1: m (the number of variables) must be at least 0, found -1",
    );
    assert_message(
        "1\n0\n1.0\n",
        "line 2: the number of blocks must be at least 1, found 0",
    );
    assert_message("1\n2\n2 0\n1.0\n", "line 3: block size 0 (block 2)");
}

#[test]
fn wrong_number_of_fields_on_an_entry_line() {
    assert_message(
        &format!("{HEADER}1 1 1 1\n"),
        "line 5: expected 5 numbers (matrix block row col value), found 4",
    );
    assert_message(
        &format!("{HEADER}1 1 1 1 1 1\n"),
        "line 5: expected 5 numbers (matrix block row col value), found 6",
    );
    assert_message(
        &format!("{HEADER}1 1 1.5 1 1\n"),
        "line 5: expected row index in block 1, found '1.5'",
    );
}

#[test]
fn comments_only_before_the_data() {
    assert_message(
        &format!("{HEADER}\"late comment\n"),
        "line 5: comment lines are allowed only before the data begins",
    );
    assert_message(
        "2\n* late\n",
        "line 2: comment lines are allowed only before the data begins",
    );
}

#[test]
fn numbers_after_c_on_its_line() {
    assert_message(
        "2\n1\n2\n1.0 2.0 3.0\n",
        "line 4: expected end of line after the 2 entries of c, found '3.0'",
    );
}

#[test]
fn non_numeric_c_entry() {
    assert_message("2\n1\n2\n1.0 x\n", "line 4: expected c[2], found 'x'");
}

#[test]
fn long_garbage_is_quoted_shortened() {
    let garbage = "z".repeat(10_000);
    let msg = message(&format!("2\n1\n{garbage}\n"));
    assert!(
        msg.starts_with("line 3: expected block size, found 'zzzz"),
        "{msg}"
    );
    assert!(msg.len() < 200, "{msg}");
}

#[test]
fn unreadable_and_non_utf8_files() {
    let missing = std::path::Path::new("no/such/file.dat-s");
    match read_sdpa_file(missing) {
        Err(e @ SdpaError::Io { .. }) => {
            assert!(
                e.to_string()
                    .starts_with("cannot read no/such/file.dat-s: "),
                "{e}"
            );
            assert_eq!(e.line(), None);
        }
        other => panic!("expected an I/O error, got {other:?}"),
    }

    let dir = std::env::temp_dir().join(format!("lpvev-sdpa-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("latin1.dat-s");
    std::fs::write(&path, b"1\n1\n\"caf\xe9\n").expect("write");
    let result = read_sdpa_file(&path);
    let _ = std::fs::remove_dir_all(&dir);
    match result {
        Err(e) => {
            assert_eq!(e.to_string(), "line 3: invalid UTF-8");
            assert_eq!(e.line(), Some(3));
        }
        Ok(p) => panic!("accepted invalid UTF-8 as {p:?}"),
    }
}
