//! Mutated data files: CSV logs name the row, design files are refused by
//! replay, simulate and export, SDPA files name the line, and system files
//! are exit 2.

use super::*;

#[test]
fn csv_logs_exit_2_name_the_row_and_write_no_run_folder() {
    let f = fixture();
    let text = std::fs::read_to_string(&f.log).expect("log");
    let lines: Vec<&str> = text.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = header
        .iter()
        .position(|c| *c == "r_meas_radps")
        .expect("yaw-rate column");
    let mut rng = Rng::new(50);
    let mut cases = Vec::new();
    for bad in ["abc", "NaN", "1e999", "3 parsecs", ""] {
        let row = 1 + rng.below(lines.len() - 1);
        let mut fields: Vec<&str> = lines[row].split(',').collect();
        fields[col] = bad;
        let l = fields.join(",");
        let mut v = lines.clone();
        v[row] = &l;
        cases.push(
            Case::new(
                format!("`{bad}` on data row {row}"),
                (v.join("\n") + "\n").into_bytes(),
            )
            .expecting(format!("row {row} (line {})", row + 1))
            .expecting("r_meas_radps"),
        );
    }
    for _ in 0..2 {
        // Rows i < j swapped: time goes back right after row i.
        let i = 1 + rng.below(lines.len() / 2);
        let j = i + 2 + rng.below(lines.len() / 2 - 3);
        let mut v = lines.clone();
        v.swap(i, j);
        cases.push(
            Case::new(
                format!("data rows {i} and {j} swapped"),
                (v.join("\n") + "\n").into_bytes(),
            )
            .expecting(format!("row {} (line {})", i + 1, i + 2)),
        );
    }
    for _ in 0..2 {
        let row = 1 + rng.below(lines.len() - 1);
        let at = line_start(&text, row) + rng.below(lines[row].len());
        let mut bytes = text.as_bytes().to_vec();
        bytes.splice(at..at, [0xc3u8, 0x28]);
        cases.push(
            Case::new(format!("invalid UTF-8 on line {}", row + 1), bytes)
                .expecting(format!("line {}", row + 1)),
        );
    }
    let row = 1 + rng.below(lines.len() - 2);
    let cut = line_start(&text, row) + lines[row].find(',').expect("comma");
    let mut bytes = text.as_bytes()[..cut].to_vec();
    bytes.extend_from_slice(b"\n");
    bytes.extend_from_slice(&text.as_bytes()[line_start(&text, row + 1)..]);
    cases.push(
        Case::new(format!("data row {row} cut after its first field"), bytes)
            .expecting(format!("row {row} (line {})", row + 1)),
    );
    let cut = 1 + rng.below(lines[0].find("r_meas_radps").expect("column") - 1);
    cases.push(
        Case::new("header cut short", text.as_bytes()[..cut].to_vec())
            .expecting("not in the header"),
    );
    cases.push(Case::new("empty", Vec::new()).expecting("empty"));
    cases.push(
        Case::new("header only", format!("{}\n", lines[0]).into_bytes()).expecting("0 data rows"),
    );
    let (design, map) = (
        f.design.to_string_lossy().into_owned(),
        f.map.to_string_lossy().into_owned(),
    );
    check_all(
        "log",
        "log.csv",
        text.as_bytes(),
        &cases,
        &|input, output| {
            strings(&[
                "-q", "replay", input, "--design", &design, "--map", &map, "-o", output,
            ])
        },
    );
}

/// Mutations that make any JSON document invalid or of the wrong shape.
/// `names_key`: the reader names the key of a value of the wrong type
/// (otherwise it names its line).
fn json_cases(text: &str, seed: u64, number_key: &str, names_key: bool) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    let mut cases = Vec::new();
    for _ in 0..3 {
        let cut = 1 + rng.below(text.trim_end().len() - 2);
        let cut = (0..=cut)
            .rev()
            .find(|&a| text.is_char_boundary(a))
            .unwrap_or(0);
        cases.push(
            Case::new(
                format!("cut at byte {cut}"),
                text.as_bytes()[..cut].to_vec(),
            )
            .expecting("line"),
        );
    }
    for _ in 0..2 {
        let i = rng.below(text.lines().count());
        let at = line_start(text, i);
        let mut bytes = text.as_bytes().to_vec();
        bytes.splice(at..at, [0xffu8]);
        cases.push(
            Case::new(format!("invalid UTF-8 on line {}", i + 1), bytes)
                .expecting(format!("line {}", i + 1)),
        );
    }
    let key = format!("\"{number_key}\":");
    let at = text.find(&key).expect("key") + key.len();
    let end = at + text[at..].find([',', '\n', '}']).expect("value end");
    cases.push(
        Case::new(
            format!("{number_key} in parsecs"),
            format!("{} \"3 parsecs\"{}", &text[..at], &text[end..]).into_bytes(),
        )
        .expecting(if names_key { number_key } else { "line" }),
    );
    let mut rng2 = Rng::new(seed + 1);
    cases.push(Case::new("bit flips", {
        let mut b = text.as_bytes().to_vec();
        for _ in 0..3 {
            b = mutate_kind(&b, 0, &mut rng2, &[]);
        }
        // A flipped byte may leave valid JSON; a trailing brace never does.
        b.extend_from_slice(b"}");
        b
    }));
    cases
}

#[test]
fn design_files_exit_2_in_replay_simulate_and_export() {
    let f = fixture();
    let text = std::fs::read_to_string(&f.design).expect("design");
    let mut cases = json_cases(&text, 60, "gamma", false);
    cases.push(
        Case::new(
            "another format",
            text.replace("lpvev-design/2", "lpvev-design/9")
                .into_bytes(),
        )
        .expecting("format"),
    );
    // The first vertex gain with a row too few.
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["gains"][0].as_array_mut().expect("gain rows").pop();
    let short = serde_json::to_string_pretty(&v).expect("json");
    cases.push(Case::new("a gain a row short", short.into_bytes()).expecting("gains[0]"));
    let (log, map, scenario) = (
        f.log.to_string_lossy().into_owned(),
        f.map.to_string_lossy().into_owned(),
        f.scenario.to_string_lossy().into_owned(),
    );
    let counter = std::cell::Cell::new(0usize);
    check_all(
        "design-file",
        "design.json",
        text.as_bytes(),
        &cases,
        &|input, output| {
            let k = counter.get();
            counter.set(k + 1);
            match k % 3 {
                0 => strings(&[
                    "-q", "replay", &log, "--design", input, "--map", &map, "-o", output,
                ]),
                1 => strings(&["-q", "simulate", &scenario, "--design", input, "-o", output]),
                _ => strings(&["-q", "export", input, "--c", output]),
            }
        },
    );
}

#[test]
fn sdpa_files_exit_2_with_the_line() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../sdp/tests/data/sdplib/control1.dat-s");
    let text = std::fs::read_to_string(path).expect("SDPLIB file");
    let lines: Vec<&str> = text.lines().collect();
    // The first entry line: 5 numbers.
    let first_entry = lines
        .iter()
        .position(|l| l.split_whitespace().count() == 5)
        .expect("an entry line");
    let mut rng = Rng::new(70);
    let mut cases = Vec::new();
    for _ in 0..3 {
        let i = first_entry + rng.below(lines.len() - first_entry);
        let mut v = lines.clone();
        let fields: Vec<&str> = v[i].split_whitespace().collect();
        let l = format!("{} {} {} {} x", fields[0], fields[1], fields[2], fields[3]);
        v[i] = &l;
        cases.push(
            Case::new(
                format!("a value on line {} is `x`", i + 1),
                (v.join("\n") + "\n").into_bytes(),
            )
            .expecting(format!("line {}", i + 1)),
        );
    }
    for _ in 0..2 {
        let i = first_entry + rng.below(lines.len() - first_entry);
        let mut v = lines.clone();
        let fields: Vec<&str> = v[i].split_whitespace().collect();
        let l = format!("{} 99 {} {} {}", fields[0], fields[2], fields[3], fields[4]);
        v[i] = &l;
        cases.push(
            Case::new(
                format!("block 99 on line {}", i + 1),
                (v.join("\n") + "\n").into_bytes(),
            )
            .expecting(format!("line {}", i + 1)),
        );
    }
    for _ in 0..2 {
        let i = rng.below(lines.len());
        let at = line_start(&text, i);
        let mut bytes = text.as_bytes().to_vec();
        bytes.splice(at..at, [0xffu8]);
        cases.push(
            Case::new(format!("invalid UTF-8 on line {}", i + 1), bytes)
                .expecting(format!("line {}", i + 1)),
        );
    }
    let header_end = line_start(&text, first_entry);
    cases.push(Case::new(
        "header cut short",
        text.as_bytes()[..rng.below(header_end / 2)].to_vec(),
    ));
    check_all(
        "sdpa",
        "problem.dat-s",
        text.as_bytes(),
        &cases,
        &|input, _| strings(&["sdp", input]),
    );
}

#[test]
fn system_files_exit_2() {
    let text = "{\n  \"a\": [[0, 1], [-4, -0.4]],\n  \"b\": [[0], [1]],\n  \"c\": [[4, 0]],\n  \"d\": [[0]]\n}\n";
    let mut cases = json_cases(text, 80, "d", true);
    cases.push(Case::new(
        "c too wide",
        text.replace("[[4, 0]]", "[[4, 0, 1]]").into_bytes(),
    ));
    cases.push(Case::new("no b", text.replace("\"b\"", "\"bb\"").into_bytes()).expecting("`b`"));
    check_all(
        "norm",
        "system.json",
        text.as_bytes(),
        &cases,
        &|input, _| strings(&["norm", input]),
    );
}
