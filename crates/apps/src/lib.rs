//! The book's applications end to end.
//!
//! Each chapter module builds its LPV model from the vehicle parameters of
//! `lpvev-vehicle`, runs the design recipes of `lpvev-lpv` (certified),
//! runs the scenarios on the nonlinear simulator with the online blocks of
//! `lpvev-rt`, computes the metrics the book reports, and returns a
//! [`ChapterOutput`]: CSV traces, figures, a markdown summary, a
//! `summary.json` value, the checks of the software's guarantees and the
//! claims of the book with their verdicts.  Each chapter has one entry
//! point `chN::run(&RunOptions)`.

pub mod ch2;
pub mod ch3;
pub mod ch4;
pub mod ch5;
pub mod ch6;
pub mod ch7;
pub mod design_model;
pub mod error;
pub mod metrics;
pub mod output;
pub mod plot;
pub mod sideslip_benchmark;

pub use error::AppError;
pub use output::{
    claim_verdict, claims_markdown, claims_not_reproduced_first, Artifact, ChapterOutput, Check,
    Claim,
};

/// Options shared by every chapter's run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunOptions {
    /// Fewer seeds and shorter sweeps (for tests); the checks and claims
    /// stay the same.  Default `false`.
    pub quick: bool,
}
