//! Bifurcations on a branch, located: between two points whose test function differs in
//! sign ([`super::branch`]), the arclength from the first is bracketed by the Illinois
//! variant of regula falsi on the test function of orbits corrected at that arclength,
//! until the bracket's two orbits are within `mach_tol` of each other in Mach. Where the
//! corrector fails inside the bracket (past a grazing the orbit may not exist) the point
//! counts as on the far side, so the bracket still closes on the last orbit that exists.

use nalgebra::Complex;

use super::arc::{BranchPoint, step};
use super::flow::Point;
use super::shoot::MACH;
use super::shoot::scale;
use super::shoot::{ParamsAt, Solver};
use crate::analysis::margins::Surface;

/// What happens at a located point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Kind {
    /// A turning point in Mach: a multiplier through +1, two orbits merge.
    Fold,
    /// A multiplier through −1.
    PeriodDoubling,
    /// A complex pair through the unit circle.
    NeimarkSacker,
    /// The orbit touches a switching surface: from there on it crosses it (or stops).
    Grazing(Surface),
    /// The order of the orbit's switches changes (two switches meet, or a guard that is
    /// not a level of a state is met tangentially: c_v' = 0, a window edge of the vortex
    /// clock): a corner of the branch.
    SwitchingSequence,
}

impl Kind {
    /// The kind of test function `i` of [`BranchPoint::tests`] of an orbit with `returns`
    /// returns per period, and its detail (the surface, and the turn of a period-k orbit).
    pub fn of_test(i: usize, returns: usize) -> (Kind, String) {
        match i {
            0 => (Kind::Fold, String::new()),
            1 => (Kind::PeriodDoubling, String::new()),
            2 => (Kind::NeimarkSacker, String::new()),
            _ => {
                let s = Surface::ALL[(i - 3) % 4];
                let detail = if returns > 1 { format!("{} on turn {}", s.name(), (i - 3) / 4 + 1) } else { s.name().to_string() };
                (Kind::Grazing(s), detail)
            }
        }
    }

    /// The table's name of the kind.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Fold => "fold",
            Kind::PeriodDoubling => "period_doubling",
            Kind::NeimarkSacker => "neimark_sacker",
            Kind::Grazing(Surface::X9Upper | Surface::X9Lower) => "grazing_x9",
            Kind::Grazing(Surface::X10) => "grazing_x10",
            Kind::Grazing(Surface::Alpha) => "grazing_alpha",
            Kind::SwitchingSequence => "switching_sequence",
        }
    }

    /// The surface of a grazing.
    pub fn surface(&self) -> Option<Surface> {
        match self {
            Kind::Grazing(s) => Some(*s),
            _ => None,
        }
    }
}

/// A located bifurcation.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bifurcation {
    pub kind: Kind,
    pub mach: f64,
    /// Half the bracket's width in Mach.
    pub mach_error: f64,
    pub period_s: f64,
    /// The multiplier that crosses (fold: nearest +1, period doubling: nearest −1,
    /// Neimark–Sacker: the complex one nearest the unit circle).
    #[serde(with = "super::floquet::complex_pairs::option")]
    pub multiplier: Option<Complex<f64>>,
    /// The orbit's point on the section at the bracket's end before the point.
    pub point: Point,
    /// Bisection steps taken.
    pub iterations: usize,
    /// What it concerns, in words: the surface of a grazing, the switches whose order
    /// changes; empty otherwise.
    pub detail: String,
    /// The error bar includes the extrapolation of the margin to 0 from the last orbit
    /// found (a grazing approached from the crossing side, where Newton fails before the
    /// margin vanishes: the orbit depends on the parameter like a square root there).
    pub extrapolated: bool,
    /// The test function at the reported orbit (the margin of a grazing, the tangent's
    /// Mach component of a fold, Π(μ + 1) of a period doubling, ...): how close to 0 the
    /// location came.
    pub test_value: f64,
}

fn crossing_multiplier(kind: Kind, p: &BranchPoint) -> Option<Complex<f64>> {
    let m = &p.multipliers;
    let nearest = |target: Complex<f64>, pool: &mut dyn Iterator<Item = Complex<f64>>| {
        pool.min_by(|a, b| (a - target).norm().total_cmp(&(b - target).norm()))
    };
    match kind {
        Kind::Fold => nearest(Complex::new(1.0, 0.0), &mut m.others.iter().copied()),
        Kind::PeriodDoubling => nearest(Complex::new(-1.0, 0.0), &mut m.others.iter().copied()),
        Kind::NeimarkSacker => m
            .others
            .iter()
            .copied()
            .filter(|z| z.im > 1e-9)
            .min_by(|a, b| (a.norm() - 1.0).abs().total_cmp(&(b.norm() - 1.0).abs())),
        Kind::Grazing(_) | Kind::SwitchingSequence => None,
    }
}

/// The two orbits that close a bracket: the last one on the side of `a` (at arclength
/// `s_near` from it) and the first one past the point, if the corrector found one.
pub struct Bracket {
    pub s_near: f64,
    pub near: BranchPoint,
    /// The arclength of the far end.
    pub s_far: f64,
    pub far: Option<BranchPoint>,
}

/// Locates the point of `kind` (test function `k` of [`BranchPoint::tests`]) between `a`
/// and `b`, which lies `ds` from `a` along its tangent.
#[allow(clippy::too_many_arguments)]
pub fn locate(
    params_at: ParamsAt,
    a: &BranchPoint,
    b: &BranchPoint,
    kind: Kind,
    k: usize,
    ds: f64,
    solver: &Solver,
    mach_tol: f64,
) -> (Bifurcation, Bracket) {
    let test = |p: &BranchPoint| p.tests()[k];
    // The bracket's ends: arclength, test value, Mach number, orbit (the far end may have
    // none: the corrector failed there, and its Mach number is the predictor's).
    let predicted = |s: f64| a.solution.mach + s * a.tangent[MACH] / scale(MACH);
    let (mut lo, mut hi) = ((0.0, test(a), a.solution.mach, a.clone()), (ds, test(b), b.solution.mach, Some(b.clone())));
    let side_a = lo.1 > 0.0;
    let mut stale = 0i8;
    let mut iterations = 0;
    while (hi.2 - lo.2).abs() > 2.0 * mach_tol && iterations < 60 {
        iterations += 1;
        let (fa, fb) = (lo.1, hi.1);
        let mut s = if fa.is_finite() && fb.is_finite() && fa != fb {
            lo.0 - fa * (hi.0 - lo.0) / (fb - fa)
        } else {
            0.5 * (lo.0 + hi.0)
        };
        // Keep regula falsi inside and off the ends; bisect when one end is stuck.
        let width = hi.0 - lo.0;
        if !(s > lo.0 + 0.01 * width && s < hi.0 - 0.01 * width) || stale.abs() > 2 {
            s = 0.5 * (lo.0 + hi.0);
            stale = 0;
        }
        match step(params_at, a, s, solver) {
            Ok(p) if (test(&p) > 0.0) == side_a => {
                lo = (s, test(&p), p.solution.mach, p);
                hi.1 *= if stale < 0 { 0.5 } else { 1.0 };
                stale = if stale < 0 { stale - 1 } else { -1 };
            }
            Ok(p) => {
                hi = (s, test(&p), p.solution.mach, Some(p));
                lo.1 *= if stale > 0 { 0.5 } else { 1.0 };
                stale = if stale > 0 { stale + 1 } else { 1 };
            }
            Err(_) => {
                hi = (s, f64::NAN, predicted(s), None);
                stale = 0;
            }
        }
    }
    let best = match &hi.3 {
        Some(h) if hi.1.abs() < lo.1.abs() => h,
        _ => &lo.3,
    };
    let (ma, mb) = (lo.2, hi.2);
    let bif = Bifurcation {
        kind,
        mach: 0.5 * (ma + mb),
        mach_error: 0.5 * (ma - mb).abs(),
        period_s: best.orbit.period_s,
        multiplier: crossing_multiplier(kind, best),
        point: best.solution.start,
        iterations,
        detail: Kind::of_test(k, a.orbit.returns).1,
        extrapolated: false,
        test_value: test(best),
    };
    (bif, Bracket { s_near: lo.0, near: lo.3, s_far: hi.0, far: hi.3 })
}

/// A grazing approached by the last two orbits `prev`, `last` of a branch (their margin
/// test `k` of [`BranchPoint::tests`] shrinks towards 0, on either side), located in Mach:
/// secant steps from the side the orbits are on, and regula falsi (bisection where no
/// orbit is found) once an orbit fails or is found on the other side. Used where the
/// arclength cannot cross: no orbit exists past the grazing (the branch ends there), or
/// the branch folds next to it. None when the margin is not shrinking.
///
/// The secant runs on the margin's law near the grazing. From the side where the orbits
/// do not cross the surface they are smooth in Mach up to the touch, so the margin goes
/// to 0 linearly. From the side where they cross it, the switch happens at a time
/// √(2 d / |ẍ|) before the excursion's peak (d its depth), so the orbit depends on √d and
/// d = O((M − M*)²): the secant runs on √d there, which is linear in Mach, and so does the
/// predictor of the next orbit (linear in Mach from the last two: the orbit's state is
/// smooth in √d). Measured on the upper stall orbit's grazing of +C_N1
/// (sweeps/orbits-upper.toml): the margin's own secant left an error bar of 1.1e-5 in
/// Mach; on √d it is closed to the bracket.
pub fn grazing_end(
    params_at: ParamsAt,
    prev: &BranchPoint,
    last: &BranchPoint,
    k: usize,
    solver: &Solver,
    mach_tol: f64,
) -> Option<Bifurcation> {
    use super::shoot::{Constraint, correct};
    use super::summary::Orbit;
    // Test `k` (a margin, of the period or of one turn), signed so that the side of
    // `last` is positive; on the crossing side, its signed square root.
    let (kind, detail) = Kind::of_test(k, last.orbit.returns);
    let value = |o: &Orbit| o.margin_tests().get(k - 3).copied().unwrap_or(f64::NAN);
    let raw = value(&last.orbit);
    let side = raw.signum();
    let crossing = raw < 0.0;
    let law = |g: f64| if crossing { g.signum() * g.abs().sqrt() } else { g };
    let margin = |o: &Orbit| law(side * value(o));
    let (m1, g1) = (prev.solution.mach, margin(&prev.orbit));
    let (m2, g2) = (last.solution.mach, margin(&last.orbit));
    if !(g2 > 0.0 && g2 < g1 && m1 != m2) {
        return None;
    }
    // lo: the last orbit that exists with a positive margin; before: the one found before
    // it (their states predict the next orbit); hi: the nearest Mach number past lo where
    // none does (or it crosses).
    let mut lo = (m2, g2, last.orbit.clone(), last.solution.start);
    let mut before = (m1, g1, prev.solution.start);
    let mut hi: Option<(f64, f64)> = None;
    // How far past `lo` the secant through `before` and `lo` reaches 0.
    let reach = |lo: &(f64, f64, Orbit, Point), before: &(f64, f64, Point)| (lo.1 * (lo.0 - before.0) / (before.1 - lo.1)).abs();
    let (mut iterations, mut stuck, mut reopened) = (0, 0u32, 0);
    // Every orbit of the family found: (Mach, margin on its law).
    let mut found = vec![(m1, g1), (m2, g2)];
    while iterations < 40 {
        iterations += 1;
        let m = match hi {
            None => {
                let slope = (lo.1 - before.1) / (lo.0 - before.0);
                let m = lo.0 - lo.1 / slope;
                // At most twice the last step beyond, so a flat margin cannot run away.
                let cap = 2.0 * (lo.0 - before.0).abs();
                lo.0 + (m - lo.0).clamp(-cap, cap)
            }
            // Regula falsi while it moves both ends; bisection once the far end is stuck
            // (the far orbit is another one, whose margin says nothing of this one's).
            Some((mh, gh)) if gh.is_finite() && stuck < 2 => lo.0 - lo.1 * (mh - lo.0) / (gh - lo.1),
            Some((mh, _)) => 0.5 * (lo.0 + mh),
        };
        let guess = predict(&before.2, before.0, &lo.3, lo.0, m);
        match correct(params_at, &guess, m, solver, Constraint::Mach, false).map(|s| (Orbit::of(&s), s.start)) {
            Ok((o, start)) if margin(&o) > 0.0 => {
                before = (lo.0, lo.1, lo.3);
                lo = (m, margin(&o), o, start);
                found.push((lo.0, lo.1));
                stuck += hi.is_some() as u32;
            }
            Ok((o, _)) => {
                hi = Some((m, margin(&o)));
                stuck = 0;
            }
            Err(_) => {
                hi = Some((m, f64::NAN));
                stuck = 0;
            }
        }
        let closed = hi.is_some_and(|(mh, _)| (mh - lo.0).abs() <= 2.0 * mach_tol);
        // A bracket closed while the secant says the family goes on past its far end: that
        // end was a failure of a poor guess (or another orbit found), made before the
        // orbits came close enough to predict well. Try past it again, a few times.
        if closed && reach(&lo, &before) > 2.0 * mach_tol && reopened < REOPEN {
            reopened += 1;
            hi = None;
            continue;
        }
        if closed || lo.1 < 1e-12 {
            break;
        }
    }
    // The bracket, or the distance to where the secant reaches 0 if that is larger (the
    // last orbit found may still be a margin away from touching).
    let reach = reach(&lo, &before);
    let bracket = hi.map_or(f64::INFINITY, |(mh, _)| 0.5 * (mh - lo.0).abs());
    let extrapolated = hi.is_none() || !(reach <= bracket);
    let (mach, mach_error) = match hi {
        Some((mh, _)) if !extrapolated => (0.5 * (mh + lo.0), bracket),
        _ => extrapolate(&found).unwrap_or((lo.0 + (lo.0 - before.0).signum() * reach, reach)),
    };
    Some(Bifurcation {
        kind,
        mach,
        mach_error,
        period_s: lo.2.period_s,
        multiplier: None,
        point: lo.3,
        iterations,
        detail,
        extrapolated,
        test_value: side * if crossing { lo.1 * lo.1 } else { lo.1 },
    })
}

/// The Mach number where the margin (on its law) of the orbits `found` reaches 0, and
/// its error, when the orbits stop short of it: the root of the secant through the last
/// orbit and the latest one whose margin is at least [`SPREAD`] times larger, and as the
/// error its distance to the root of the secant through that one and the next such
/// before it. (For a margin smooth in Mach, a secant's root is off by about c·s₁·s₂, s
/// the two margins: the two roots differ by more than the error of the first.) None with
/// fewer than three such orbits, or a root behind the last orbit.
fn extrapolate(found: &[(f64, f64)]) -> Option<(f64, f64)> {
    let &n = found.last()?;
    let larger = |than: f64, upto: usize| (0..upto).rev().find(|&k| found[k].1 >= SPREAD * than);
    let j = larger(n.1, found.len() - 1)?;
    let i = larger(found[j].1, j)?;
    let root = |a: (f64, f64), b: (f64, f64)| b.0 - b.1 * (b.0 - a.0) / (b.1 - a.1);
    let (r1, r0) = (root(found[j], n), root(found[i], found[j]));
    let ahead = (r1 - n.0) * (n.0 - found[j].0) >= 0.0;
    (ahead && r1.is_finite() && r0.is_finite()).then_some((r1, (r1 - r0).abs()))
}

/// Margins this far apart make the secants of [`extrapolate`].
const SPREAD: f64 = 1.5;

/// How often [`grazing_end`] opens a closed bracket again.
const REOPEN: usize = 3;

/// The orbit at Mach `m`, predicted linearly from the orbits `a` at `ma` and `b` at `mb`
/// (the clock too, where both have one).
fn predict(a: &Point, ma: f64, b: &Point, mb: f64, m: f64) -> Point {
    let t = (m - mb) / (mb - ma);
    let lin = |x: f64, y: f64| y + t * (y - x);
    Point {
        y: std::array::from_fn(|i| lin(a.y[i], b.y[i])),
        tau_v: match (a.tau_v, b.tau_v) {
            (Some(x), Some(y)) => Some(lin(x, y)),
            (_, t) => t,
        },
    }
}

/// Are two switching sequences the same cycle? The section sliding past a switch (an α
/// maximum meeting a shedding) rotates the sequence without changing the orbit.
pub fn same_cycle(a: &[(u8, bool)], b: &[(u8, bool)]) -> bool {
    a.len() == b.len() && (a.is_empty() || (0..a.len()).any(|r| a.iter().cycle().skip(r).zip(b).all(|(x, y)| x == y)))
}

/// Where two orbits' switching sequences first differ, in words ("tau_v_window up /
/// alpha down at switch 5"), for the table's `surface` column.
pub fn sequence_difference(a: &[(u8, bool)], b: &[(u8, bool)]) -> String {
    let name = |e: Option<&(u8, bool)>| {
        e.map_or("none".to_string(), |(g, up)| {
            format!("{} {}", crate::model::Guard::from_index(*g as usize).name(), if *up { "up" } else { "down" })
        })
    };
    let k = a.iter().zip(b).position(|(x, y)| x != y).unwrap_or(a.len().min(b.len()));
    format!("{} / {} at switch {}", name(a.get(k)), name(b.get(k)), k + 1)
}

/// Locates the change of switching sequence between `a` and `b` (`ds` from `a` along its
/// tangent) by bisection on the arclength, the predicate being "the same sequence as
/// `a`"; a failed corrector counts as the far side. Returns the point and the bracket.
pub fn locate_sequence(
    params_at: ParamsAt,
    a: &BranchPoint,
    b: &BranchPoint,
    ds: f64,
    solver: &Solver,
    mach_tol: f64,
) -> (Bifurcation, Bracket) {
    let same = |p: &BranchPoint| same_cycle(&p.solution.flow.sequence, &a.solution.flow.sequence);
    let predicted = |s: f64| a.solution.mach + s * a.tangent[MACH] / scale(MACH);
    let (mut lo, mut hi) = ((0.0, a.clone()), (ds, Some(b.clone()), b.solution.mach));
    let mut iterations = 0;
    while (hi.2 - lo.1.solution.mach).abs() > 2.0 * mach_tol && iterations < 60 {
        iterations += 1;
        let s = 0.5 * (lo.0 + hi.0);
        match step(params_at, a, s, solver) {
            Ok(p) if same(&p) => lo = (s, p),
            Ok(p) => hi = (s, Some(p.clone()), p.solution.mach),
            Err(_) => hi = (s, None, predicted(s)),
        }
    }
    let far_seq = hi.1.as_ref().map_or(&b.solution.flow.sequence, |p| &p.solution.flow.sequence);
    let bif = Bifurcation {
        kind: Kind::SwitchingSequence,
        mach: 0.5 * (lo.1.solution.mach + hi.2),
        mach_error: 0.5 * (hi.2 - lo.1.solution.mach).abs(),
        period_s: lo.1.orbit.period_s,
        multiplier: None,
        point: lo.1.solution.start,
        iterations,
        detail: sequence_difference(&a.solution.flow.sequence, far_seq),
        extrapolated: false,
        test_value: 0.0,
    };
    (bif, Bracket { s_near: lo.0, near: lo.1, s_far: hi.0, far: hi.1 })
}
