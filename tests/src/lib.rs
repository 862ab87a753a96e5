//! Helpers shared by the end-to-end tests of the lbsweep library: run a trajectory and
//! collect its α maxima, measure state differences, build attractor starts; the harmonic
//! oscillator the integrator's tests check against sin s.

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

/// y0' = y1, y1' = −y0; from (0, 1), y0 = sin s. One guard y0 − level, both directions;
/// a crossing restarts the integration (the default `apply`).
pub struct Oscillator {
    pub level: f64,
}

impl lbsweep::ode::System<2> for Oscillator {
    fn rhs(&self, _s: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }
}

impl lbsweep::ode::Hybrid<2> for Oscillator {
    fn guard_count(&self) -> usize {
        1
    }
    fn guards(&self, _s: f64, y: &[f64; 2], out: &mut [f64]) {
        out[0] = y[0] - self.level;
    }
    fn armed(&self, _k: usize) -> lbsweep::ode::Direction {
        lbsweep::ode::Direction::Either
    }
}
