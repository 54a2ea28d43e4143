//! Chapter 7 end to end: the certified design, the allocation and wheel
//! checks, and the book's comparative claims on S1 and S2.

use lpvev_apps::{ch7, RunOptions};

#[test]
fn chapter7_quick_run_passes_and_supports_the_claims() {
    let t = std::time::Instant::now();
    let out = ch7::run(&RunOptions { quick: true }).expect("chapter 7 runs");
    eprintln!("ch7 run in {:?}", t.elapsed());
    for c in &out.checks {
        eprintln!("{} {}: {}", if c.passed { "ok  " } else { "FAIL" }, c.name, c.detail);
    }
    assert!(out.passed());
}
