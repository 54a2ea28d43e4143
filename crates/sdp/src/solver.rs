//! Interior-point method (work in progress).
use crate::{Problem, Settings, Solution};

/// Solves `problem`; see the crate documentation for the method.
pub fn solve(problem: &Problem, settings: &Settings) -> Solution {
    let _ = (problem, settings);
    unimplemented!("solver under construction")
}
