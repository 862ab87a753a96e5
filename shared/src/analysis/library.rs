//! The attractor library of a sweep and the early exit it allows (issue 8 §2).
//!
//! A basin grid spends most of its time integrating cells that long since settled on an
//! attractor other cells already found. The library holds, per Mach number, the attractors
//! a *discovery pass* found — a fixed, deterministic subset of the sweep's runs integrated
//! in full — and [`Matcher`] compares a later run with them section crossing by section
//! crossing, so the run can stop as soon as it is known where it goes.
//!
//! Determinism: the library is a function of the discovery runs alone (built in run-id
//! order by the same [`AttractorIds`] the tables use), so a run's result depends on its
//! own spec and that fixed library, never on the thread or worker count or on the order
//! tasks finish in. A run that matches nothing is integrated over its full span and
//! classified exactly as without early exit (the matcher only watches), so a new
//! attractor found after discovery is classified in full and gets its own id in the
//! tables; it does not join the library (that would make results depend on order).
//!
//! What "matches" means, per class of the known attractor (distances are the max-norm
//! over the 16 states, as in [`classify`](super::classify)):
//! - fixed point and period-k: the section point lies within `tolerance` of one of the
//!   attractor's k section points;
//! - nonperiodic: the recurrence idea of Attractors.jl's `AttractorsViaRecurrences`, with
//!   a ball in place of a grid cell (a 16-D grid cell splits neighbours apart in some
//!   coordinate almost always): the point lies within [`NONPERIODIC_RADIUS`] of a section
//!   point some discovery run recorded on the attractor, each component scaled by the
//!   attractor's extent in it.
//!
//! Each attractor has its own streak. A run stops after
//! `matches` consecutive section points match one attractor
//! (3 × `matches` for a nonperiodic one, whose section points only sample it), at least
//! two full periods of a period-k one, and only if the switching surfaces the run crossed
//! meanwhile are those the attractor crosses (x9 = ±C_N1, x10 = 0.7): the discontinuity
//! signature is part of an attractor's identity (a streak that crosses a surface the
//! attractor never crosses starts again). A nonperiodic attractor must moreover still be
//! crossing its surfaces: each was crossed within the last `matches` section points. The
//! chaotic set of fig4-ours crosses x10 = 0.7 about once a cycle, while a slow spiral onto
//! the stable cycle inside the set's extent crosses it once, early, and then never: 13
//! cells of a 300 × 300 grid were stopped as nonperiodic on such spirals before this rule
//! (sweeps/README.md, "The early exit").

use serde::{Deserialize, Serialize};

use super::attractors::{AttractorIds, attractor_points, signature};
use super::classify::{Class, distance};
use super::outcome::{EarlyStop, RunResult};

/// Radius of a nonperiodic attractor's recurrence ball, in units of the attractor's extent
/// in each component (max-norm).
pub const NONPERIODIC_RADIUS: f64 = 0.03;

/// Most section points kept to describe a nonperiodic attractor (the library travels with
/// every task leased after the discovery pass).
pub const MAX_CLOUD: usize = 1024;

/// Factor on `matches` for a nonperiodic attractor.
pub const NONPERIODIC_FACTOR: u32 = 3;

/// How a known attractor is recognised on the section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// The k section points of a period-k cycle (one for a fixed point: its state).
    Points(Vec<[f64; 16]>),
    /// Section points recorded on a nonperiodic attractor, and its scale per component
    /// (see [`Library::build`]; ∞ for the sectioned component).
    Cloud { points: Vec<[f64; 16]>, scale: [f64; 16] },
}

/// One attractor of the library.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Known {
    /// The attractor id the tables give it (ids of the discovery pass come first).
    pub id: u64,
    pub mach: f64,
    pub class: Class,
    pub period_s: Option<f64>,
    /// Crosses x9 = ±C_N1 / x10 = 0.7.
    pub x9: bool,
    pub x10: bool,
    /// Range of α on the attractor (rad), from its first discovery run.
    pub alpha_min: f64,
    pub alpha_max: f64,
    pub shape: Shape,
}

impl Known {
    fn period_points(&self) -> u32 {
        match self.class {
            Class::Periodic(k) => k,
            _ => 1,
        }
    }

    /// Is `y` inside the attractor's capture radius (`tol` around a cycle's points,
    /// [`NONPERIODIC_RADIUS`] of the scale around a cloud's)? The test is that of the
    /// smallest distance against the radius, `min_p(d_p) / r < 1`, taken point by point:
    /// correctly rounded division is monotone, so `min_p(d_p) / r < 1` holds exactly
    /// when `d_p / r < 1` for some p, and a point is given up as soon as the largest
    /// component ratio so far reaches the radius (the maximum only grows). Why: on a
    /// basin grid this runs at every section point of every run against clouds of up to
    /// [`MAX_CLOUD`] points, and most points are far in their first components.
    fn captures(&self, y: &[f64; 16], tol: f64) -> bool {
        match &self.shape {
            Shape::Points(ps) => ps.iter().any(|p| distance(p, y) / tol < 1.0),
            Shape::Cloud { points, scale } => points.iter().any(|p| {
                let mut m = 0.0f64;
                for ((a, b), s) in p.iter().zip(y).zip(scale) {
                    m = m.max((a - b).abs() / s);
                    if !(m / NONPERIODIC_RADIUS < 1.0) {
                        return false;
                    }
                }
                true
            }),
        }
    }

    /// Consecutive matching section points that identify this attractor.
    fn needed(&self, matches: u32) -> u32 {
        match self.class {
            Class::Nonperiodic => NONPERIODIC_FACTOR * matches,
            _ => matches.max(2 * self.period_points()),
        }
    }
}

/// The attractors a discovery pass found.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Library {
    pub attractors: Vec<Known>,
}

impl Library {
    /// Builds the library from the discovery runs (`(Mach, run)` in plan order): ids as
    /// [`AttractorIds`] hands them out, each attractor described by its first run, a
    /// nonperiodic one by the section points of all its runs (at most
    /// [`MAX_CLOUD`] of them, evenly strided). A cloud's scale per state is its extent,
    /// at least `tolerance / NONPERIODIC_RADIUS` (a state that barely moves must match to
    /// within the early exit's tolerance); the sectioned state (`section`, whose value at
    /// a section point is its level up to root-finding noise) is left out of the match.
    pub fn build<'a>(
        runs: impl IntoIterator<Item = (f64, &'a RunResult)>,
        attractor_tolerance: f64,
        section: usize,
        tolerance: f64,
    ) -> Library {
        let mut ids = AttractorIds::new(attractor_tolerance);
        let mut attractors: Vec<Known> = Vec::new();
        for (mach, r) in runs {
            let Some(id) = ids.assign(r, mach) else { continue };
            match attractors.iter_mut().find(|k| k.id == id) {
                Some(Known { shape: Shape::Cloud { points: cloud, .. }, .. }) => cloud.extend(attractor_points(r)),
                Some(_) => {}
                None => {
                    let (x9, x10) = signature(r);
                    let shape = match r.class {
                        Class::FixedPoint | Class::Periodic(_) => Shape::Points(attractor_points(r)),
                        _ => Shape::Cloud { points: attractor_points(r), scale: [1.0; 16] },
                    };
                    attractors.push(Known {
                        id,
                        mach,
                        class: r.class,
                        period_s: r.period_s,
                        x9,
                        x10,
                        alpha_min: r.alpha_min,
                        alpha_max: r.alpha_max,
                        shape,
                    });
                }
            }
        }
        let floor = tolerance / NONPERIODIC_RADIUS;
        for k in &mut attractors {
            if let Shape::Cloud { points, scale } = &mut k.shape {
                let stride = points.len().div_ceil(MAX_CLOUD).max(1);
                if stride > 1 {
                    *points = points.iter().step_by(stride).copied().collect();
                }
                for (c, s) in scale.iter_mut().enumerate() {
                    let lo = points.iter().map(|p| p[c]).fold(f64::INFINITY, f64::min);
                    let hi = points.iter().map(|p| p[c]).fold(f64::NEG_INFINITY, f64::max);
                    *s = if c == section { f64::INFINITY } else { (hi - lo).max(floor) };
                }
            }
        }
        Library { attractors }
    }

    /// The attractors at the Mach numbers `machs` only (what a task needs of the library).
    pub fn only_at(&self, machs: &[f64]) -> Library {
        let at = |m: f64| machs.iter().any(|x| x.to_bits() == m.to_bits());
        Library { attractors: self.attractors.iter().filter(|k| at(k.mach)).cloned().collect() }
    }

    /// A digest of the library's encoding: a worker keeps the libraries it was sent by
    /// their digests, and a leased task names its library by it (`crate::protocol`).
    pub fn digest(&self) -> u64 {
        crate::codec::hash_encoded(self, b"library").expect("libraries encode")
    }

    /// The attractors at Mach number `mach`.
    pub fn at(&self, mach: f64) -> Vec<&Known> {
        self.attractors.iter().filter(|k| k.mach.to_bits() == mach.to_bits()).collect()
    }
}

/// Watches one run's section points (from s = 0) against the attractors of its Mach: one
/// streak per attractor, so attractors near each other do not take a streak from one
/// another.
#[derive(Debug, Clone)]
pub struct Matcher<'a> {
    known: Vec<&'a Known>,
    tolerance: f64,
    matches: u32,
    /// Per attractor of `known`: consecutive matching section points, and x9, x10 crossed
    /// since its streak began.
    streaks: Vec<(u32, bool, bool)>,
    /// Section points since x9 = ±C_N1 and since x10 = 0.7 were last crossed (u32::MAX:
    /// never).
    since: (u32, u32),
}

impl<'a> Matcher<'a> {
    /// `nonperiodic`: also stop on nonperiodic attractors (else only on cycles and fixed
    /// points).
    pub fn new(library: &'a Library, mach: f64, tolerance: f64, matches: u32, nonperiodic: bool) -> Matcher<'a> {
        let known: Vec<&Known> =
            library.at(mach).into_iter().filter(|k| nonperiodic || !matches!(k.shape, Shape::Cloud { .. })).collect();
        let streaks = vec![(0, false, false); known.len()];
        Matcher { known, tolerance, matches, streaks, since: (u32::MAX, u32::MAX) }
    }

    /// Is there anything to match against?
    pub fn is_empty(&self) -> bool {
        self.known.is_empty()
    }

    /// Switching surfaces crossed since the last section point.
    pub fn crossed(&mut self, x9: bool, x10: bool) {
        if x9 {
            self.since.0 = 0;
        }
        if x10 {
            self.since.1 = 0;
        }
        for (k, st) in self.known.iter().zip(&mut self.streaks) {
            st.1 |= x9;
            st.2 |= x10;
            // A surface the attractor never crosses: not on it (yet).
            if (st.1 && !k.x9) || (st.2 && !k.x10) {
                *st = (0, false, false);
            }
        }
    }

    /// A section point: Some(attractor) when the run is now known to be on it (several at
    /// once: a cycle or fixed point before a nonperiodic attractor, then the first).
    pub fn point(&mut self, s: f64, y: &[f64; 16]) -> Option<EarlyStop> {
        let tol = self.tolerance;
        self.since = (self.since.0.saturating_add(1), self.since.1.saturating_add(1));
        for (k, st) in self.known.iter().zip(&mut self.streaks) {
            *st = if k.captures(y, tol) { (st.0 + 1, st.1, st.2) } else { (0, false, false) };
        }
        let (matches, since) = (self.matches, self.since);
        // A nonperiodic attractor's crossings go on: each surface it crosses was crossed
        // within the last `matches` section points (a slow spiral onto a cycle inside the
        // chaotic set's extent crossed x10 = 0.7 once, early, and never again).
        let recent = |k: &Known| (!k.x9 || since.0 <= matches) && (!k.x10 || since.1 <= matches);
        let going_on = |k: &Known| !matches!(k.shape, Shape::Cloud { .. }) || recent(k);
        let done =
            |(k, st): &(&&Known, &(u32, bool, bool))| st.0 >= k.needed(matches) && st.1 == k.x9 && st.2 == k.x10 && going_on(k);
        let ready = || self.known.iter().zip(&self.streaks).filter(done);
        let k = ready().find(|(k, _)| !matches!(k.shape, Shape::Cloud { .. })).or_else(|| ready().next()).map(|(k, _)| *k)?;
        Some(EarlyStop { s, attractor: k.id, x9: k.x9, x10: k.x10 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(a: f64, x: f64) -> [f64; 16] {
        let mut y = [0.0; 16];
        y[12] = a;
        y[14] = x;
        y
    }

    fn library() -> Library {
        let cycle = Known {
            id: 0,
            mach: 0.32,
            class: Class::Periodic(2),
            period_s: Some(40.0),
            x9: true,
            x10: false,
            alpha_min: -0.3,
            alpha_max: 0.3,
            shape: Shape::Points(vec![state(0.3, 0.1), state(0.2, 0.1)]),
        };
        let cloud: Vec<[f64; 16]> = (0..100).map(|i| state(0.1 + 0.001 * i as f64, 0.05)).collect();
        let mut scale = [1.0; 16];
        scale[12] = 0.099;
        let chaos =
            Known { id: 1, class: Class::Nonperiodic, x10: true, shape: Shape::Cloud { points: cloud, scale }, ..cycle.clone() };
        Library { attractors: vec![cycle, chaos] }
    }

    #[test]
    fn a_streak_on_a_cycle_stops_the_run_only_with_the_cycles_signature() {
        let lib = library();
        let mut m = Matcher::new(&lib, 0.32, 1e-3, 3, true);
        assert!(Matcher::new(&lib, 0.33, 1e-3, 3, true).is_empty(), "another Mach number has no attractors");
        // Period 2 needs 2k = 4 points even though matches = 3; the cycle crosses x9.
        let pts = [state(0.3, 0.1), state(0.2 + 5e-4, 0.1), state(0.3, 0.1), state(0.2, 0.1)];
        for (i, p) in pts.iter().enumerate() {
            m.crossed(true, false);
            let r = m.point(i as f64, p);
            assert_eq!(r.is_some(), i == 3, "point {i}: {r:?}");
        }
        // Crossing x10, which the cycle never does, starts the streak again.
        let mut m = Matcher::new(&lib, 0.32, 1e-3, 3, true);
        for (i, p) in pts.iter().enumerate() {
            m.crossed(true, i == 2);
            assert!(m.point(i as f64, p).is_none());
        }
        // A point off the cycle breaks the streak.
        let mut m = Matcher::new(&lib, 0.32, 1e-3, 3, true);
        let off = [state(0.3, 0.1), state(0.2, 0.1), state(0.25, 0.1), state(0.3, 0.1), state(0.2, 0.1)];
        let stops: Vec<bool> = off
            .iter()
            .map(|p| {
                m.crossed(true, false);
                m.point(0.0, p).is_some()
            })
            .collect();
        assert_eq!(stops, vec![false; 5]);
    }

    #[test]
    fn a_nonperiodic_attractor_is_matched_by_recurrence_near_its_points() {
        let lib = library();
        let mut m = Matcher::new(&lib, 0.32, 1e-3, 3, true);
        let mut stop = None;
        for i in 0..9 {
            // The surfaces crossed every other return, as on the chaotic set.
            m.crossed(i % 2 == 0, i % 2 == 1);
            // Between recorded points, within 3 % of the extent: a recurrence.
            stop = m.point(i as f64, &state(0.1005 + 0.01 * i as f64, 0.05 + 0.02));
            assert_eq!(stop.is_some(), i == 8, "3 x 3 matches: {i}");
        }
        assert_eq!(stop.unwrap().attractor, 1);
        // The same points with the surfaces crossed only at the start (a run spiralling
        // onto something inside the cloud's extent): no stop until they are crossed again.
        let mut m = Matcher::new(&lib, 0.32, 1e-3, 3, true);
        for i in 0..12 {
            m.crossed(i == 0 || i == 10, i == 1 || i == 11);
            let stop = m.point(i as f64, &state(0.1005 + 0.01 * (i % 9) as f64, 0.05 + 0.02));
            assert_eq!(stop.is_some(), i == 11, "crossings not recent: {i}");
        }
        // Far off the cloud in ξ (0.05 absolute when the extent is zero): no match.
        let mut m = Matcher::new(&lib, 0.32, 1e-3, 3, true);
        assert!((0..20).all(|i| m.point(i as f64, &state(0.12, 0.2)).is_none()));
    }

    #[test]
    fn attractors_near_each_other_keep_their_own_streaks() {
        let mut lib = library();
        // A second cycle 0.004 from the first, listed first: within 0.01 of both.
        let mut near = lib.attractors[0].clone();
        near.id = 2;
        near.shape = Shape::Points(vec![state(0.304, 0.1), state(0.204, 0.1)]);
        lib.attractors.insert(0, near);
        let run = |pts: &[[f64; 16]], nonperiodic: bool| {
            let mut m = Matcher::new(&lib, 0.32, 1e-2, 3, nonperiodic);
            (0..pts.len()).find_map(|i| {
                m.crossed(true, false);
                m.point(i as f64, &pts[i])
            })
        };
        // Both cycles' streaks reach 4 together: the first listed wins.
        let both: Vec<[f64; 16]> = (0..6).map(|i| if i % 2 == 0 { state(0.302, 0.1) } else { state(0.202, 0.1) }).collect();
        assert_eq!(run(&both, true).map(|e| (e.attractor, e.s)), Some((2, 3.0)));
        // A point outside the second cycle's radius (0.293 is 0.011 from it, 0.007 from the
        // first) resets its streak only: the first cycle stops the run.
        let drift = [state(0.293, 0.1), state(0.2, 0.1), state(0.3, 0.1), state(0.2, 0.1)];
        let mut m = Matcher::new(&lib, 0.32, 1e-2, 3, true);
        let got: Vec<Option<u64>> = drift
            .iter()
            .enumerate()
            .map(|(i, p)| {
                m.crossed(true, false);
                m.point(i as f64, p).map(|e| e.attractor)
            })
            .collect();
        assert_eq!(got, vec![None, None, None, Some(0)]);
        // Without nonperiodic matching, the cloud is ignored.
        assert_eq!(Matcher::new(&lib, 0.32, 1e-2, 3, false).known.len(), 2);
    }

    #[test]
    fn a_cloud_leaves_out_the_sectioned_state_and_floors_its_scales() {
        use crate::analysis::outcome::{RunResult, RunStatus};
        let mut runs: Vec<RunResult> = (0..2).map(|k| RunResult::empty(k, RunStatus::Ok, Class::Nonperiodic)).collect();
        for (k, r) in runs.iter_mut().enumerate() {
            r.x9_crossings = 3;
            r.x10_crossings = 2;
            r.alpha_min = -0.3;
            r.alpha_max = 0.3;
            // α spreads over [0.1, 1.08]; x14 (the section α' = 0) is 0 up to root noise;
            // x12 sits near 1 and barely moves.
            r.section = (0..50)
                .map(|i| {
                    let mut y = state(0.1 + 0.02 * i as f64 + 0.001 * k as f64, 0.05);
                    y[13] = 1e-12 * ((i * 7 + k) % 5) as f64 - 2e-12;
                    y[11] = 1.0 - 1e-9 * i as f64;
                    (i as f64, y)
                })
                .collect();
            r.maxima = r.section.iter().map(|p| (p.0, p.1[12])).collect();
        }
        let lib = Library::build(runs.iter().map(|r| (0.32, r)), 1e-3, 13, 1e-2);
        assert_eq!(lib.attractors.len(), 1, "both runs are one nonperiodic attractor");
        let Shape::Cloud { points, scale } = &lib.attractors[0].shape else { panic!() };
        assert_eq!(points.len(), 100, "the cloud gathers both runs");
        assert_eq!(scale[13], f64::INFINITY, "the sectioned state is left out");
        assert!((scale[12] - 0.981).abs() < 1e-9, "alpha: its extent {}", scale[12]);
        assert_eq!(scale[11], 1e-2 / NONPERIODIC_RADIUS, "x12: the floor");
        // A new point on the cloud matches even with another root noise in x14; one off it
        // in x12 by more than the early exit's tolerance does not.
        let mut m = Matcher::new(&lib, 0.32, 1e-2, 3, true);
        let mut on = state(0.2002, 0.05);
        on[13] = 3e-12;
        on[11] = 1.0;
        let stops: Vec<bool> = (0..9)
            .map(|i| {
                m.crossed(i % 3 == 1, i % 3 == 2);
                m.point(i as f64, &on).is_some()
            })
            .collect();
        assert_eq!(stops, [vec![false; 8], vec![true]].concat());
        let mut off = on;
        off[11] = 1.0 - 0.02;
        let mut m = Matcher::new(&lib, 0.32, 1e-2, 3, true);
        assert!((0..20).all(|i| m.point(i as f64, &off).is_none()));
        assert_eq!(lib.only_at(&[0.33]).attractors.len(), 0);
        assert_eq!(lib.only_at(&[0.32, 0.33]), lib);
    }
}
