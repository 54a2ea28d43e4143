//! Chapter 4 end to end (quick mode): certified designs, Table 4.1 trend,
//! threshold on calibration runs, no false alarms on other runs, both
//! faults detected.

use lpvev_apps::{ch4, RunOptions};

#[test]
fn chapter_4_quick_run_reproduces_the_claims() {
    let t = std::time::Instant::now();
    let out = ch4::run(&RunOptions { quick: true }).unwrap();
    eprintln!("ch4 quick run: {:.1} s", t.elapsed().as_secs_f64());
    eprintln!("{}", out.markdown);
    eprintln!("{}", out.checks_markdown());
    assert!(out.passed(), "{}", out.checks_markdown());
}

/// The full campaign (≥ 50 + 50 fault-free runs of 65 s); writes the
/// artefacts to `$CH4_OUT` if set.
#[test]
#[ignore]
fn chapter_4_full_run() {
    let t = std::time::Instant::now();
    let out = ch4::run(&RunOptions { quick: false }).unwrap();
    eprintln!("ch4 full run: {:.1} s", t.elapsed().as_secs_f64());
    eprintln!("{}", out.markdown);
    eprintln!("{}", out.checks_markdown());
    if let Ok(dir) = std::env::var("CH4_OUT") {
        std::fs::create_dir_all(&dir).unwrap();
        for f in &out.files {
            std::fs::write(std::path::Path::new(&dir).join(&f.name), &f.bytes).unwrap();
        }
        std::fs::write(
            std::path::Path::new(&dir).join("summary.json"),
            serde_json::to_string_pretty(&out.summary).unwrap(),
        )
        .unwrap();
    }
    assert!(out.passed(), "{}", out.checks_markdown());
    assert!(out.summary["false_alarms"]["runs"].as_u64().unwrap() >= 50);
}
