//! End-to-end fuzz of every file `lpvev` reads: for each reader, a dozen
//! deterministic mutations of a valid file that make it invalid by the
//! rules of its format (invalid UTF-8, a TOML key given twice, a value of
//! the wrong type, a key without a value, a unit that does not exist, JSON
//! cut short, a log row whose number is text or whose time goes back, an
//! SDPA header cut short), each run through the binary.  Every run must
//! exit with code 2, name the file on stderr (and the line or row where the
//! mutation put it), print nothing on stdout, leave its `-o` output absent
//! and its input byte-identical, and write nothing else.  The in-process
//! counterpart with thousands of cases is `src/fuzz.rs`; the guarantees
//! are listed in `crates/cli/SPECS.md` ("Bad input").

mod common;
#[path = "fuzz_common/mutate.rs"]
mod mutate;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::{lpvev, scratch};
use mutate::{mutate_kind, set_toml_value, Rng};

/// The workspace's `examples/` file `name`.
fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// Valid inputs made once: a certified observer design and a log written
/// by `simulate`.
struct Fixture {
    design: PathBuf,
    log: PathBuf,
    map: PathBuf,
    scenario: PathBuf,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = scratch("fixture");
        let design = dir.join("observer.json");
        let o = lpvev(&[
            "-q",
            "design",
            &example("ch1_observer.toml").to_string_lossy(),
            "-o",
            &design.to_string_lossy(),
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        // A short scenario so that the control runs (unmutated) are quick.
        let scenario = dir.join("scenario_sine.toml");
        let text = std::fs::read_to_string(example("scenario_sine.toml")).expect("example");
        let text = set_toml_value(&text, "duration", "\"2 s\"");
        std::fs::write(&scenario, text).expect("scenario");
        let sim = dir.join("sim");
        let o = lpvev(&[
            "-q",
            "simulate",
            &scenario.to_string_lossy(),
            "--design",
            &design.to_string_lossy(),
            "-o",
            &sim.to_string_lossy(),
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        Fixture {
            design,
            log: sim.join("trace.csv"),
            map: example("replay_columns.toml"),
            scenario,
        }
    })
}

/// One end-to-end case: the mutated bytes of `file_name`, and what stderr
/// must contain besides the file's path.
struct Case {
    what: String,
    bytes: Vec<u8>,
    expect: Vec<String>,
}

impl Case {
    fn new(what: impl Into<String>, bytes: Vec<u8>) -> Self {
        Case {
            what: what.into(),
            bytes,
            expect: Vec::new(),
        }
    }

    fn expecting(mut self, s: impl Into<String>) -> Self {
        self.expect.push(s.into());
        self
    }
}

/// Everything under `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p.clone());
                out.push((p, Vec::new()));
            } else {
                let bytes = std::fs::read(&p).unwrap_or_default();
                out.push((p, bytes));
            }
        }
    }
    out.sort();
    out
}

/// Runs every case: the mutated file is written to `CASE/in/file_name`;
/// `args(input, output)` gives the command line, whose output (when it
/// has one) goes to `CASE/out/result`.  The unmutated file runs first and
/// must succeed, so that every refusal is the mutation's.
fn check_all(
    tag: &str,
    file_name: &str,
    original: &[u8],
    cases: &[Case],
    args: &dyn Fn(&str, &str) -> Vec<String>,
) {
    let root = scratch(tag);
    let mut failures = Vec::new();
    for (k, case) in std::iter::once(Case::new("unmutated (control)", original.to_vec()))
        .chain(cases.iter().map(|c| Case {
            what: c.what.clone(),
            bytes: c.bytes.clone(),
            expect: c.expect.clone(),
        }))
        .enumerate()
    {
        let dir = root.join(format!("case{k}"));
        std::fs::create_dir_all(dir.join("in")).expect("case folder");
        std::fs::create_dir_all(dir.join("out")).expect("case folder");
        let input = dir.join("in").join(file_name);
        std::fs::write(&input, &case.bytes).expect("write the case");
        let output = dir.join("out").join("result");
        let before = snapshot(&dir);
        let argv = args(&input.to_string_lossy(), &output.to_string_lossy());
        let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
        let o = lpvev(&argv);
        let stderr = String::from_utf8_lossy(&o.stderr);
        let mut why = Vec::new();
        if k == 0 {
            if o.status.code() != Some(0) {
                why.push(format!("the control run failed: {stderr}"));
            }
        } else {
            if o.status.code() != Some(2) {
                why.push(format!("exit code {:?}", o.status.code()));
            }
            if !stderr.contains(&input.to_string_lossy().to_string()) {
                why.push("stderr does not name the file".into());
            }
            for e in &case.expect {
                if !stderr.contains(e.as_str()) {
                    why.push(format!("stderr does not say `{e}`"));
                }
            }
            if !o.stdout.is_empty() {
                why.push(format!("stdout: {}", String::from_utf8_lossy(&o.stdout)));
            }
            if output.exists() {
                why.push("the -o output exists".into());
            }
            if snapshot(&dir) != before {
                why.push("the input changed or something was written".into());
            }
        }
        if !why.is_empty() {
            failures.push(format!(
                "{tag} case {k} ({}): {}\n    stderr: {}",
                case.what,
                why.join("; "),
                stderr.trim()
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Lines `key = value` of a TOML text (not comments, not table headers).
fn assignments(text: &str) -> Vec<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            let code = t.split('#').next().unwrap_or("");
            !t.starts_with('#') && !t.starts_with('[') && code.contains(" = ")
        })
        .map(|(i, _)| i)
        .collect()
}

fn with_line(text: &str, i: usize, f: impl Fn(&str) -> Vec<String>) -> String {
    let mut out = Vec::new();
    for (k, l) in text.lines().enumerate() {
        if k == i {
            out.extend(f(l));
        } else {
            out.push(l.to_string());
        }
    }
    out.join("\n") + "\n"
}

/// Byte offset of the start of line `i` (0-based).
fn line_start(text: &str, i: usize) -> usize {
    text.lines().take(i).map(|l| l.len() + 1).sum()
}

/// A dozen TOML mutations that break the format's rules whatever the key:
/// invalid UTF-8 (with its line), a key given twice, a value that is an
/// inline table with an unknown key, a key without a value; plus `unit_key`
/// set to a unit that does not exist.
fn toml_cases(text: &str, seed: u64, unit_key: &str) -> Vec<Case> {
    let mut rng = Rng::new(seed);
    let lines = assignments(text);
    let mut cases = Vec::new();
    for _ in 0..3 {
        let i = *rng.pick(&lines);
        let at = line_start(text, i) + rng.below(text.lines().nth(i).unwrap_or("").len());
        let at = (0..=at)
            .rev()
            .find(|&a| text.is_char_boundary(a))
            .unwrap_or(0);
        let mut bytes = text.as_bytes().to_vec();
        bytes.splice(at..at, [0xffu8, 0xfe]);
        cases.push(
            Case::new(format!("invalid UTF-8 on line {}", i + 1), bytes)
                .expecting(format!("line {}", i + 1)),
        );
    }
    for _ in 0..3 {
        let i = *rng.pick(&lines);
        let t = with_line(text, i, |l| vec![l.to_string(), l.to_string()]);
        cases.push(Case::new(
            format!("line {} given twice", i + 1),
            t.into_bytes(),
        ));
    }
    for _ in 0..3 {
        let i = *rng.pick(&lines);
        let t = with_line(text, i, |l| {
            let key = l.split(" = ").next().unwrap_or(l);
            vec![format!("{key} = {{ not_a_field = 1 }}")]
        });
        cases.push(Case::new(
            format!("line {}: an inline table", i + 1),
            t.into_bytes(),
        ));
    }
    for _ in 0..2 {
        let i = *rng.pick(&lines);
        let l = text.lines().nth(i).unwrap_or("");
        let cut = line_start(text, i) + l.find(" = ").map_or(0, |p| p + 2);
        cases.push(Case::new(
            format!("cut after the `=` of line {}", i + 1),
            text.as_bytes()[..cut].to_vec(),
        ));
    }
    cases.push(
        Case::new(
            format!("{unit_key} in parsecs"),
            set_toml_value(text, unit_key, "\"3 parsecs\"").into_bytes(),
        )
        .expecting(unit_key)
        .expecting("3 parsecs"),
    );
    cases
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn design_specs_exit_2_and_write_no_design_file() {
    for (k, name) in ["ch1_observer.toml", "ch3_finite_frequency_observer.toml"]
        .iter()
        .enumerate()
    {
        let text = std::fs::read_to_string(example(name)).expect("example");
        check_all(
            &format!("design-spec{k}"),
            "spec.toml",
            text.as_bytes(),
            &toml_cases(&text, 10 + k as u64, "v_max"),
            &|input, output| strings(&["-q", "design", input, "-o", output]),
        );
    }
}

#[test]
fn scenarios_exit_2_and_write_no_run_folder() {
    let f = fixture();
    let text = std::fs::read_to_string(&f.scenario).expect("scenario");
    let design = f.design.to_string_lossy().into_owned();
    check_all(
        "scenario",
        "scenario.toml",
        text.as_bytes(),
        &toml_cases(&text, 20, "speed"),
        &|input, output| strings(&["-q", "simulate", input, "--design", &design, "-o", output]),
    );
}

#[test]
fn campaign_specs_exit_2_and_write_no_output_folder() {
    let f = fixture();
    let text = std::fs::read_to_string(example("campaign.toml")).expect("example");
    // The scenario the spec names, next to it (a short one).
    let text = text.replace(
        "scenario = \"scenario_sine.toml\"",
        &format!("scenario = {:?}", f.scenario.to_string_lossy()),
    );
    let design = f.design.to_string_lossy().into_owned();
    let mut cases = toml_cases(&text, 30, "metric");
    // The last case named a metric no run has: the error names it.
    cases.last_mut().expect("cases").expect = strings(&["metric", "3 parsecs"]);
    check_all(
        "campaign",
        "campaign.toml",
        text.as_bytes(),
        &cases,
        &|input, output| strings(&["-q", "campaign", input, "--design", &design, "-o", output]),
    );
}

#[test]
fn column_maps_exit_2_and_write_no_run_folder() {
    let f = fixture();
    let text = std::fs::read_to_string(&f.map).expect("map");
    let (design, log) = (
        f.design.to_string_lossy().into_owned(),
        f.log.to_string_lossy().into_owned(),
    );
    let mut cases = toml_cases(&text, 40, "unit");
    // A design that uses the steering angle and a map without [steering].
    let start = text.find("[steering]").expect("steering table");
    let end = start + text[start..].find("[reference]").expect("reference table");
    let without = format!("{}{}", &text[..start], &text[end..]);
    cases.push(Case::new("no [steering] table", without.into_bytes()).expecting("steering"));
    check_all(
        "columns",
        "columns.toml",
        text.as_bytes(),
        &cases,
        &|input, output| {
            strings(&[
                "-q", "replay", &log, "--design", &design, "--map", input, "-o", output,
            ])
        },
    );
}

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
            text.replace("lpvev-design/1", "lpvev-design/9")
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
