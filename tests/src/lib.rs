//! Helpers shared by the end-to-end tests of the lbsweep library: run a trajectory and
//! collect its α maxima, measure state differences, build attractor starts.

use lbsweep::analysis::section::{Section, SectionRecorder};
use lbsweep::run::{TrajectorySpec, TrajectoryStart, trajectory};

/// Largest component difference of two states (the library's own measure).
pub use lbsweep::analysis::classify::distance as max_diff;

/// Local maxima of α (s, α in rad) after `s_from`, and the end state.
pub fn alpha_maxima(spec: &TrajectorySpec, s_from: f64) -> (Vec<(f64, f64)>, [f64; 16]) {
    let mut rec = SectionRecorder::<16>::new(Section::ALPHA_MAXIMA, s_from);
    let (out, _) = trajectory(spec, &mut rec).expect("trajectory");
    (rec.points.iter().map(|(s, y)| (*s, y[12])).collect(), out.y)
}

/// End state of `spec`, used as a start on (or near) its attractor.
pub fn settle(spec: &TrajectorySpec) -> TrajectoryStart {
    let (out, _) = trajectory(spec, &mut ()).expect("transient");
    TrajectoryStart::State(out.y)
}
