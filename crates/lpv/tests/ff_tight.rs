//! Scratch: the tight synthesis on the chapter-3 model.
use lpvev_lpv::synthesis::finite_frequency_observer::*;

fn ch3_model() -> UncertainBicycle {
    UncertainBicycle { m: 880.0, lf: 1.082, lr: 0.808, iz: 629.9938112219857, cf: 36017.92091065475, cr: 46134.505749704535, dcf: 7203.584182130951, dcr: 9226.901149940908 }
}

#[test]
fn scratch() {
    let m = ch3_model();
    for syn in [FfSynthesis::Book, FfSynthesis::Tight] {
        let o = FfObserverOptions { synthesis: syn, grid_speeds: 12, grid_uncertainty: 3, ..FfObserverOptions::default() };
        let t0 = std::time::Instant::now();
        let d = finite_frequency_observer(&m, 1.0, 10.0, &o).unwrap();
        let el = t0.elapsed();
        let t = d.tightness(91, 9, &o.settings).unwrap();
        println!("{syn:?}: γ {} history {:?} gains {:?} time {:?}", d.gamma, d.tight_history, d.gains.iter().map(|g| (g[(0,0)], g[(1,0)])).collect::<Vec<_>>(), el);
        println!("  {t:?}");
    }
}
