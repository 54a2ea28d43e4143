//! End-to-end fuzz of every file `lpvev` reads: for each reader, a dozen
//! deterministic mutations of a valid file that make it invalid by the
//! rules of its format (invalid UTF-8, a TOML key given twice, a value of
//! the wrong type, a key without a value, a unit that does not exist, JSON
//! cut short, a log row whose number is text or whose time goes back, an
//! SDPA header cut short), each run through the binary.  Every run must
//! exit with code 2, name the file on stderr (and the line or row where the
//! mutation put it), print nothing on stdout, leave its `-o` output absent
//! and its input byte-identical, and write nothing else.  The in-process
//! counterpart with thousands of cases is `src/fuzz/`; the guarantees
//! are listed in `crates/cli/SPECS.md` ("Bad input").

#[path = "../common/mod.rs"]
mod common;
#[path = "../fuzz_common/mutate.rs"]
mod mutate;

mod data;
mod specs;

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
