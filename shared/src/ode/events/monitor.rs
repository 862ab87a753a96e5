//! The event monitor: after each accepted step it samples every armed guard at
//! `event_samples` points of the step's dense output (the last one at the step end, exact),
//! finds the first sample interval in which some guard leaves its side, locates each such
//! crossing by [`super::root::illinois`] on the dense output, and reports the earliest,
//! together with every crossing within the root tolerance of it (simultaneous events,
//! reported in time order).
//!
//! Sampling inside the step is what finds a pair of roots inside one step: a sign check
//! at the two ends alone would see no change.

use crate::ode::dense::Dense;
use crate::ode::stats::Stats;
use crate::ode::system::MAX_GUARDS;
use crate::ode::system::{Crossing, Direction, Hybrid};

/// Relative floor of the root tolerance: roots are located to max(1e-12, 8 ulp(s)).
pub const ROOT_TOL_ABS: f64 = 1e-12;

/// Guard values at the start of the part of the step still to scan (the step start, or
/// an event inside the step after which the step went on), kept between steps.
pub struct Monitor {
    n: usize,
    samples: usize,
    s0: f64,
    g0: [f64; MAX_GUARDS],
}

/// A located event: the crossings that happen together at `s`, in time order.
pub struct Found {
    pub s: f64,
    crossings: Vec<Crossing>,
}

impl Found {
    pub fn crossings(&self) -> &[Crossing] {
        &self.crossings
    }
}

/// The root tolerance in s at `s`.
pub fn root_tol(s: f64) -> f64 {
    ROOT_TOL_ABS.max(8.0 * f64::EPSILON * s.abs())
}

impl Monitor {
    pub fn new<S: Hybrid<N>, const N: usize>(sys: &S, s: f64, y: &[f64; N], samples: usize, st: &mut Stats) -> Self {
        let n = sys.guard_count();
        assert!(n <= MAX_GUARDS, "at most {MAX_GUARDS} guards");
        let mut m = Monitor { n, samples: samples.max(1), s0: s, g0: [0.0; MAX_GUARDS] };
        m.restart(sys, s, y, st);
        m
    }

    /// Re-reads the start values at (s, y) after the mode changed (or the state was reset):
    /// the next [`Monitor::scan`] looks for crossings after s.
    pub fn restart<S: Hybrid<N>, const N: usize>(&mut self, sys: &S, s: f64, y: &[f64; N], st: &mut Stats) {
        self.s0 = s;
        if self.n > 0 {
            sys.guards(s, y, &mut self.g0[..self.n]);
            st.guard_evals += 1;
        }
    }

    /// Looks for crossings in the step from the start values (dense.s0, or an event inside
    /// the step the integration went on from) to s1; `y1` is the exact end state.
    pub fn scan<S: Hybrid<N>, const N: usize>(
        &mut self,
        sys: &S,
        dense: &Dense<N>,
        s1: f64,
        y1: &[f64; N],
        st: &mut Stats,
    ) -> Option<Found> {
        let n = self.n;
        if n == 0 {
            return None;
        }
        let s0 = self.s0;
        debug_assert!(s0 >= dense.s0 && s0 <= s1, "scan from {s0} outside the step [{}, {s1}]", dense.s0);
        let mut prev = self.g0;
        let mut s_prev = s0;
        let mut cur = [0.0; MAX_GUARDS];
        let mut y = [0.0; N];
        for j in 1..=self.samples {
            let s = if j == self.samples { s1 } else { s0 + (s1 - s0) * (j as f64 / self.samples as f64) };
            let yj = if j == self.samples {
                y1
            } else {
                dense.eval(s, &mut y);
                &y
            };
            sys.guards(s, yj, &mut cur[..n]);
            st.guard_evals += 1;
            let mut found: Vec<Crossing> = Vec::new();
            for k in 0..n {
                let dir = sys.armed(k);
                if dir.crossed(prev[k], cur[k]) {
                    let rising = prev[k] < 0.0;
                    let sk = locate(sys, dense, k, dir, rising, s_prev, prev[k], s, cur[k], st);
                    found.push(Crossing { s: sk, guard: k, rising });
                }
            }
            if !found.is_empty() {
                // Keep the crossings simultaneous with the first one, in time order.
                let first = found.iter().map(|c| c.s).fold(f64::INFINITY, f64::min);
                let tol = root_tol(first);
                found.retain(|c| c.s <= first + 2.0 * tol);
                found.sort_by(|a, b| a.s.total_cmp(&b.s).then(a.guard.cmp(&b.guard)));
                let s = found.last().map_or(first, |c| c.s);
                return Some(Found { s, crossings: found });
            }
            prev = cur;
            s_prev = s;
        }
        self.g0 = prev;
        self.s0 = s1;
        None
    }
}

/// Locates guard `k`'s crossing in [a, b] on the dense output.
#[allow(clippy::too_many_arguments)]
fn locate<S: Hybrid<N>, const N: usize>(
    sys: &S,
    dense: &Dense<N>,
    k: usize,
    dir: Direction,
    rising: bool,
    a: f64,
    ga: f64,
    b: f64,
    gb: f64,
    st: &mut Stats,
) -> f64 {
    let mut y = [0.0; N];
    let mut evals = 0u64;
    let f = |s: f64| {
        dense.eval(s, &mut y);
        sys.guard(k, s, &y)
    };
    let before = |v: f64| match dir {
        Direction::Rising => v < 0.0,
        Direction::Falling => v > 0.0,
        _ => {
            if rising {
                v < 0.0
            } else {
                v > 0.0
            }
        }
    };
    let r = super::root::illinois(f, before, a, ga, b, gb, root_tol(b), &mut evals);
    st.guard_evals += evals;
    r
}
