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

/// Section points per block of the convergence test of a cycle or fixed point
/// ([`converging`]): one turn of a spiral whose multipliers turn ≈ 120° a return, as the
/// upper orbit's do near its Neimark–Sacker point, so that a block's largest distance
/// falls without the turn's wobble.
pub const BLOCK: usize = 3;

/// Blocks of the convergence test: 12 section points. Measured at M = 0.3230 and
/// 0.32305 (sweeps/README.md, "Labels near a torus point"): chaotic runs that come within
/// the capture radius of the upper orbit linger near a period-3 saddle ≈ 3e-3 from it,
/// closing in for at most ~6 returns before they spiral out at ×1.02–1.09 a return, while
/// converging runs close in at 0.92–0.99 a return, return after return.
pub const CONTRACTION_BLOCKS: usize = 4;

/// A block's largest distance at most this fraction of the one before, block after block:
/// a steady contraction no passage near a saddle shows (see [`converging`]).
pub const FAST: f64 = 0.8;

/// Does a run whose last distances to a cycle are `d` (oldest first) converge onto it?
/// Over the last [`CONTRACTION_BLOCKS`] blocks of [`BLOCK`] points, either
/// - each block's largest distance is at most [`FAST`] times the one before (a steady
///   contraction over 9 returns: the upper orbit's multipliers, 0.90 at 119.7° at
///   M = 0.3228, give 0.72 a block), or
/// - each block's largest distance is below the one before and the last is within
///   `radius` (the attractor tolerance: the run is then the cycle's by the tables' own
///   rule of identity), or
/// - every distance is within `floor` (the classification tolerance: on the cycle to
///   what the classifier resolves, where the integration's own error leaves nothing to
///   contract).
///
/// Why: a chaotic run passing near the weakly stable upper orbit closes in on a period-3
/// saddle ≈ 3e-3 from it for a few returns, its block maxima falling as a converging
/// run's do, then lingers and leaves. Measured over every cell of fig4-ours's window at
/// M = 0.3230 and 0.32305 from s = 0, falling maxima alone stop 16 and 66 chaotic runs,
/// these rules none (sweeps/README.md, "Labels near a torus point").
pub fn converging(d: &[f64], floor: f64, radius: f64) -> bool {
    let n = BLOCK * CONTRACTION_BLOCKS;
    if d.len() < n {
        return false;
    }
    let last = &d[d.len() - n..];
    if last.iter().all(|x| *x <= floor) {
        return true;
    }
    let maxima: Vec<f64> = last.chunks(BLOCK).map(|b| b.iter().copied().fold(0.0, f64::max)).collect();
    let fast = maxima.windows(2).all(|w| w[1] <= FAST * w[0]);
    fast || (maxima.windows(2).all(|w| w[1] < w[0]) && maxima[maxima.len() - 1] <= radius)
}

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

    /// The distance of `y` to a cycle's or fixed point's nearest point (None for a cloud).
    fn distance(&self, y: &[f64; 16]) -> Option<f64> {
        match &self.shape {
            Shape::Points(ps) => Some(ps.iter().map(|p| distance(p, y)).fold(f64::INFINITY, f64::min)),
            Shape::Cloud { .. } => None,
        }
    }

    /// Consecutive matching section points that identify this attractor: for a cycle or
    /// fixed point at least the convergence test's window too.
    fn needed(&self, matches: u32) -> u32 {
        match self.class {
            Class::Nonperiodic => NONPERIODIC_FACTOR * matches,
            _ => matches.max(2 * self.period_points()).max((BLOCK * CONTRACTION_BLOCKS) as u32),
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
    /// Per attractor: the distances of its streak's last points to it (cycles and fixed
    /// points), for [`converging`].
    distances: Vec<Vec<f64>>,
    /// Distances within this need no contraction, and the contraction must end within
    /// `radius` ([`converging`]).
    floor: f64,
    radius: f64,
}

impl<'a> Matcher<'a> {
    /// `nonperiodic`: also stop on nonperiodic attractors (else only on cycles and fixed
    /// points).
    pub fn new(library: &'a Library, mach: f64, tolerance: f64, matches: u32, nonperiodic: bool) -> Matcher<'a> {
        let known: Vec<&Known> =
            library.at(mach).into_iter().filter(|k| nonperiodic || !matches!(k.shape, Shape::Cloud { .. })).collect();
        let streaks = vec![(0, false, false); known.len()];
        let distances = vec![Vec::new(); known.len()];
        Matcher { known, tolerance, matches, streaks, since: (u32::MAX, u32::MAX), distances, floor: 0.0, radius: tolerance }
    }

    /// Distances to a cycle within `floor` (the classification tolerance) need no
    /// contraction to stop on it; a contraction must end within `radius` (the attractor
    /// tolerance). See [`converging`].
    pub fn with_floor(mut self, floor: f64, radius: f64) -> Matcher<'a> {
        self.floor = floor;
        self.radius = radius;
        self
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
        for ((k, st), d) in self.known.iter().zip(&mut self.streaks).zip(&mut self.distances) {
            // A cycle's distance, computed once: its capture and its convergence test.
            let near = k.distance(y);
            let captured = match near {
                Some(x) => x / tol < 1.0,
                None => k.captures(y, tol),
            };
            if captured {
                *st = (st.0 + 1, st.1, st.2);
                if let Some(x) = near {
                    if d.len() == BLOCK * CONTRACTION_BLOCKS {
                        d.remove(0);
                    }
                    d.push(x);
                }
            } else {
                *st = (0, false, false);
                d.clear();
            }
        }
        let (matches, since, floor, radius) = (self.matches, self.since, self.floor, self.radius);
        // A nonperiodic attractor's crossings go on: each surface it crosses was crossed
        // within the last `matches` section points (a slow spiral onto a cycle inside the
        // chaotic set's extent crossed x10 = 0.7 once, early, and never again).
        let recent = |k: &Known| (!k.x9 || since.0 <= matches) && (!k.x10 || since.1 <= matches);
        // A cycle or fixed point: the run converges onto it, not merely passes near it.
        let going_on =
            |k: &Known, d: &[f64]| if matches!(k.shape, Shape::Cloud { .. }) { recent(k) } else { converging(d, floor, radius) };
        let done = |((k, st), d): &((&&Known, &(u32, bool, bool)), &Vec<f64>)| {
            st.0 >= k.needed(matches) && st.1 == k.x9 && st.2 == k.x10 && going_on(k, d)
        };
        let ready = || self.known.iter().zip(&self.streaks).zip(&self.distances).filter(done);
        let k = ready()
            .find(|((k, _), _)| !matches!(k.shape, Shape::Cloud { .. }))
            .or_else(|| ready().next())
            .map(|((k, _), _)| *k)?;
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
        let mut m = Matcher::new(&lib, 0.32, 1e-3, 3, true).with_floor(1e-3, 1e-3);
        assert!(Matcher::new(&lib, 0.33, 1e-3, 3, true).is_empty(), "another Mach number has no attractors");
        // A cycle needs the convergence test's 12 points even though matches = 3; it
        // crosses x9. (Within the floor: on it.)
        let pts: Vec<[f64; 16]> = (0..12).map(|i| if i % 2 == 0 { state(0.3, 0.1) } else { state(0.2 + 5e-4, 0.1) }).collect();
        for (i, p) in pts.iter().enumerate() {
            m.crossed(true, false);
            let r = m.point(i as f64, p);
            assert_eq!(r.is_some(), i == 11, "point {i}: {r:?}");
        }
        // Crossing x10, which the cycle never does, starts the streak again.
        let mut m = Matcher::new(&lib, 0.32, 1e-3, 3, true).with_floor(1e-3, 1e-3);
        for (i, p) in pts.iter().enumerate() {
            m.crossed(true, i == 2);
            assert!(m.point(i as f64, p).is_none());
        }
        // A point off the cycle breaks the streak.
        let mut m = Matcher::new(&lib, 0.32, 1e-3, 3, true).with_floor(1e-3, 1e-3);
        let mut off = pts.clone();
        off[5] = state(0.25, 0.1);
        let stops: Vec<bool> = off
            .iter()
            .map(|p| {
                m.crossed(true, false);
                m.point(0.0, p).is_some()
            })
            .collect();
        assert_eq!(stops, vec![false; 12]);
    }

    #[test]
    fn a_run_stops_on_a_cycle_when_it_converges_onto_it_not_when_it_passes_near() {
        // The upper orbit's approach near its Neimark–Sacker point: 0.97 a return, turning
        // 120.5°; a chaotic passage closes in for 6 returns, then spirals out at x1.03.
        let lib = library();
        let near = |d: f64, i: usize| {
            let a = 120.5f64.to_radians() * i as f64;
            state(0.3 + d * a.cos(), 0.1 + 0.7 * d * a.sin())
        };
        let first_stop = |dist: &dyn Fn(usize) -> f64| {
            let mut m = Matcher::new(&lib, 0.32, 1e-2, 3, true).with_floor(1e-5, 1e-3);
            (0..80).find(|&i| {
                m.crossed(true, false);
                m.point(i as f64, &near(dist(i), i)).is_some()
            })
        };
        assert_eq!(first_stop(&|i| 5e-3 * 0.97f64.powi(i as i32)), Some(51), "converging: stops once within 1e-3");
        let passing =
            |i: usize| if i < 6 { 8e-3 * 0.6f64.powi(i as i32) } else { 8e-3 * 0.6f64.powi(6) * 1.03f64.powi(i as i32 - 6) };
        assert!(passing(79) < 1e-2, "the passage stays within the capture radius");
        assert_eq!(first_stop(&passing), None, "passing near: never stopped");
        // The test itself: falling block maxima, or everything within the floor.
        let d: Vec<f64> = (0..12).map(|i| 0.9f64.powi(i)).collect();
        assert!(converging(&d, 0.0, 1.0) && !converging(&d[1..], 0.0, 1.0), "12 points needed");
        let slow: Vec<f64> = (0..12).map(|i| 0.97f64.powi(i)).collect();
        assert!(!converging(&slow, 0.0, 0.1) && converging(&slow, 0.0, 1.0), "falling at 0.91 a block: only within the radius");
        assert!(converging(&d, 0.0, 1e-9), "falling at 0.73 a block: converging far from the cycle too");
        let rising: Vec<f64> = d.iter().rev().copied().collect();
        assert!(!converging(&rising, 0.0, 1.0) && converging(&rising, 1.0, 1.0));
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
            let mut m = Matcher::new(&lib, 0.32, 1e-2, 3, nonperiodic).with_floor(1e-2, 1e-2);
            (0..pts.len()).find_map(|i| {
                m.crossed(true, false);
                m.point(i as f64, &pts[i])
            })
        };
        // Both cycles' streaks reach 12 together (within the floor of both): the first
        // listed wins.
        let both: Vec<[f64; 16]> = (0..14).map(|i| if i % 2 == 0 { state(0.302, 0.1) } else { state(0.202, 0.1) }).collect();
        assert_eq!(run(&both, true).map(|e| (e.attractor, e.s)), Some((2, 11.0)));
        // A point outside the second cycle's radius (0.293 is 0.011 from it, 0.007 from the
        // first) resets its streak only: the first cycle stops the run.
        let mut drift: Vec<[f64; 16]> = (0..12).map(|i| if i % 2 == 0 { state(0.3, 0.1) } else { state(0.2, 0.1) }).collect();
        drift[0] = state(0.293, 0.1);
        let mut m = Matcher::new(&lib, 0.32, 1e-2, 3, true).with_floor(1e-2, 1e-2);
        let got: Vec<Option<u64>> = drift
            .iter()
            .enumerate()
            .map(|(i, p)| {
                m.crossed(true, false);
                m.point(i as f64, p).map(|e| e.attractor)
            })
            .collect();
        assert_eq!(got, [vec![None; 11], vec![Some(0)]].concat());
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
