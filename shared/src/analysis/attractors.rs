//! Attractor identity across the runs of a sweep: runs at the same Mach number (and
//! model) that land on the same attractor get the same id, so a basin map shows which
//! attractor each initial condition reaches, not only its class.
//!
//! Two runs match when their classes and discontinuity signatures (does the attractor
//! cross x9 = ±C_N1, x10 = 0.7?) agree and
//! - fixed points: the final states are within `tol` (max-norm);
//! - period-k: each of the last k section points of one is within `tol` of one of the
//!   other's (the same cycle, whatever the phase at which it was entered);
//! - nonperiodic: the sets of α maxima are within a Hausdorff distance of
//!   max(tol, 15% of the α-maximum spread) (a statistical match of the chaotic sets).
//!
//! Diverged, unconverged and failed runs get no id.

use super::classify::{Class, distance};
use super::outcome::RunResult;

/// Does the attractor cross x9 = ±C_N1 / x10 = 0.7? (A run stopped early on a known
/// attractor: that attractor's signature.)
pub fn signature(r: &RunResult) -> (bool, bool) {
    match r.early {
        Some(e) => (e.x9, e.x10),
        None => (r.x9_crossings > 0, r.x10_crossings > 0),
    }
}

/// The points that describe the attractor run `r` settled on: a fixed point's state, a
/// cycle's last k section points, every kept section point of anything else.
pub fn attractor_points(r: &RunResult) -> Vec<[f64; 16]> {
    let keep = match r.class {
        Class::FixedPoint => return vec![r.final_state],
        Class::Periodic(1) if r.orbit_point.is_some() => return r.orbit_point.into_iter().collect(),
        Class::Periodic(k) => k as usize,
        _ => r.section.len(),
    };
    r.section[r.section.len().saturating_sub(keep)..].iter().map(|p| p.1).collect()
}

/// A readable attractor type: class and the discontinuity lines it crosses.
pub fn attractor_type(r: &RunResult) -> String {
    let lines = match signature(r) {
        (false, false) => "no crossing",
        (true, false) => "crosses x9=±CN1",
        (false, true) => "crosses x10=0.7",
        (true, true) => "crosses x9=±CN1 and x10=0.7",
    };
    format!("{}, {lines}", r.class.name())
}

fn hausdorff_1d(a: &[f64], b: &[f64]) -> f64 {
    let one = |a: &[f64], b: &[f64]| {
        a.iter().map(|x| b.iter().map(|y| (x - y).abs()).fold(f64::INFINITY, f64::min)).fold(0.0, f64::max)
    };
    one(a, b).max(one(b, a))
}

fn same(a: &RunResult, b: &RunResult, tol: f64) -> bool {
    if a.class != b.class || signature(a) != signature(b) {
        return false;
    }
    match a.class {
        Class::FixedPoint => distance(&a.final_state, &b.final_state) < tol,
        Class::Periodic(k) => {
            let k = k as usize;
            let (pa, pb) = (&a.section[a.section.len().saturating_sub(k)..], &b.section[b.section.len().saturating_sub(k)..]);
            let covered =
                |p: &[(f64, [f64; 16])], q: &[(f64, [f64; 16])]| p.iter().all(|x| q.iter().any(|y| distance(&x.1, &y.1) < tol));
            !pa.is_empty() && covered(pa, pb) && covered(pb, pa)
        }
        Class::Nonperiodic => {
            let ma: Vec<f64> = a.maxima.iter().map(|m| m.1).collect();
            let mb: Vec<f64> = b.maxima.iter().map(|m| m.1).collect();
            if ma.is_empty() || mb.is_empty() {
                return false;
            }
            let spread =
                |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - v.iter().cloned().fold(f64::INFINITY, f64::min);
            hausdorff_1d(&ma, &mb) < tol.max(0.15 * spread(&ma).max(spread(&mb)))
        }
        Class::Diverged | Class::Unconverged | Class::Failed => false,
    }
}

/// Where a run sits on its sweep's axes: `axis` (Mach, or the swept parameter; a map's x)
/// and `line` (a map's y; 0 elsewhere). Attractor ids are handed out per point, and
/// attractors are followed along `axis` within each `line` ([`super::continuation`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coordinates {
    pub axis: f64,
    pub line: f64,
}

/// Attractor ids handed out run by run, in plan order: each run is compared with the
/// first run of every attractor seen so far at its Mach number, so a sweep's ids can be
/// assigned while its results stream past, holding one representative per attractor.
#[derive(Debug, Clone)]
pub struct AttractorIds {
    tol: f64,
    /// (id, bits of the axis and line coordinates, representative run without its
    /// trajectory and events).
    reps: Vec<(u64, (u64, u64), RunResult)>,
}

impl AttractorIds {
    pub fn new(tol: f64) -> AttractorIds {
        AttractorIds { tol, reps: Vec::new() }
    }

    /// The id of run `r` at Mach number `mach` (None: diverged, unconverged, failed). A run
    /// stopped early has its library attractor's id: the discovery runs that built the
    /// library come first in plan order, so they were given the same ids here.
    pub fn assign(&mut self, r: &RunResult, mach: f64) -> Option<u64> {
        self.assign_at(r, Coordinates { axis: mach, line: 0.0 })
    }

    /// [`Self::assign`] at a point of a sweep over any parameters: runs are compared only
    /// with the attractors of the same point.
    pub fn assign_at(&mut self, r: &RunResult, at: Coordinates) -> Option<u64> {
        if let Some(e) = r.early {
            return Some(e.attractor);
        }
        if matches!(r.class, Class::Diverged | Class::Unconverged | Class::Failed) {
            return None;
        }
        let bits = (at.axis.to_bits(), at.line.to_bits());
        if let Some((id, _, _)) = self.reps.iter().find(|(_, m, rep)| *m == bits && same(rep, r, self.tol)) {
            return Some(*id);
        }
        let id = self.reps.len() as u64;
        let mut rep = r.clone();
        rep.trajectory = Vec::new();
        rep.events = Vec::new();
        self.reps.push((id, bits, rep));
        Some(id)
    }

    /// Distinct ids handed out.
    pub fn count(&self) -> usize {
        self.reps.len()
    }

    /// Every attractor: (id, its coordinates, its representative run: the first run given
    /// the id). On a sweep over Mach, `axis` is the Mach number.
    pub fn attractors(&self) -> impl Iterator<Item = (u64, Coordinates, &RunResult)> {
        self.reps.iter().map(|(id, (a, l), r)| (*id, Coordinates { axis: f64::from_bits(*a), line: f64::from_bits(*l) }, r))
    }

    /// The attractors as [`continuation`](super::continuation) follows them across Mach:
    /// a fixed point by its state, a cycle by its last k section points, a nonperiodic
    /// attractor by every section point its representative kept.
    pub fn continuation_input(&self) -> Vec<super::continuation::AttractorAt> {
        self.attractors()
            .map(|(id, at, r)| super::continuation::AttractorAt {
                id,
                mach: at.axis,
                line: at.line,
                class: r.class,
                signature: signature(r),
                points: attractor_points(r),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::outcome::RunStatus;

    fn run(id: u64, class: Class, alpha: &[f64], x9_crossings: u64) -> RunResult {
        let state = |a: f64| {
            let mut y = [0.0; 16];
            y[12] = a;
            y
        };
        RunResult {
            alpha_min: 0.0,
            alpha_max: 0.0,
            maxima: alpha.iter().enumerate().map(|(i, a)| (i as f64, *a)).collect(),
            section: alpha.iter().enumerate().map(|(i, a)| (i as f64, state(*a))).collect(),
            x9_crossings,
            final_state: state(alpha.last().copied().unwrap_or(0.0)),
            ..RunResult::empty(id, RunStatus::Ok, class)
        }
    }

    #[test]
    fn ids_match_the_same_attractor_and_only_at_the_same_mach() {
        let runs = [
            run(0, Class::Periodic(2), &[0.3, 0.2, 0.3, 0.2], 0),
            run(1, Class::Periodic(2), &[0.2, 0.3, 0.2, 0.3], 0), // same cycle, other phase
            run(2, Class::Periodic(2), &[0.2, 0.3, 0.2, 0.3], 4), // crosses a line: another one
            run(3, Class::Periodic(1), &[0.25, 0.25], 0),
            run(4, Class::Nonperiodic, &[0.1, 0.31, 0.17, 0.25, 0.12, 0.29], 3),
            run(5, Class::Nonperiodic, &[0.29, 0.11, 0.3, 0.16, 0.24, 0.13], 3), // same chaotic set
            run(6, Class::Unconverged, &[0.1, 0.2], 0),
            run(7, Class::Periodic(2), &[0.3, 0.2, 0.3, 0.2], 0), // same cycle, other Mach
        ];
        let mach = [0.32, 0.32, 0.32, 0.32, 0.32, 0.32, 0.32, 0.33];
        let mut tracker = AttractorIds::new(1e-6);
        let ids: Vec<Option<u64>> = runs.iter().zip(mach).map(|(r, m)| tracker.assign(r, m)).collect();
        assert_eq!(ids, vec![Some(0), Some(0), Some(1), Some(2), Some(3), Some(3), None, Some(4)]);
        assert_eq!(attractor_type(&runs[2]), "period_2, crosses x9=±CN1");
    }
}
