//! Pseudo-arclength continuation of a periodic orbit in Mach, through folds and unstable
//! segments, with an adaptive step and the bifurcations on the way detected and located.
//!
//! **The branch** is a curve Z(σ) = (x on the section, M) of solutions of P^k(x) = x. From
//! a point Z_a with unit tangent t_a (the null vector of [DP − I, ∂P/∂M], oriented like the
//! previous one) the predictor is Z_a + Δσ t_a and the corrector solves the orbit equation
//! with tᵀ(Z − Z_a − Δσ t_a) = 0 ([`super::shoot`], `Constraint::Linear`). Lengths are
//! measured in scaled coordinates ([`scale`]): the Mach number ×10 (a branch moves its
//! states by ~0.1–1 while Mach moves by ~0.01), the clock ×0.01 (seconds, not states).
//!
//! **The step** grows ×1.5 after a corrector of at most 3 iterations, halves after a
//! failure or a turn of the tangent by more than ~25° (a jump to another branch), and the
//! branch ends when it falls below `ds_min`.
//!
//! **Test functions**, evaluated at every point, whose sign change between two points
//! marks a bifurcation between them ([`Kind`]): the tangent's Mach component (fold), the
//! flip test Π(μ + 1) (period doubling), the torus test (Neimark–Sacker), the grazing
//! margins to x9 = ±C_N1, x10 = 0.7 and α = 0 (a crossing appears or disappears: the
//! orbit's crossing signature changes). Each is located by [`super::locate`].

pub use super::arc::{BranchPoint, first, step, tangent};
use super::arc::{distance, dot, predict};
use super::flow::OrbitError;
use super::locate::{Bifurcation, Bracket, Kind, grazing_end, locate, locate_sequence, same_cycle};
pub use super::shoot::scale;
use super::shoot::{Constraint, LEN, MACH, ParamsAt, Solution, Solver, correct};
use crate::analysis::margins::Surface;

/// Settings of one continuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BranchOptions {
    /// The Mach range the branch is followed in.
    pub mach: (f64, f64),
    /// First, smallest and largest steps (scaled arclength).
    pub ds: f64,
    pub ds_min: f64,
    pub ds_max: f64,
    pub max_points: usize,
    /// Locate bifurcations to this half-width in Mach.
    pub mach_tol: f64,
}

impl Default for BranchOptions {
    fn default() -> Self {
        BranchOptions { mach: (0.30, 0.80), ds: 2e-3, ds_min: 1e-6, ds_max: 0.05, max_points: 400, mach_tol: 5e-7 }
    }
}

/// Why a branch ended.
#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// It left the Mach range.
    MachRange,
    /// `max_points` reached.
    MaxPoints,
    /// The orbits reach a grazing and none continues past it (located).
    Grazing(Surface),
    /// The corrector failed at the smallest step (the last error).
    Stuck(String),
}

impl End {
    pub fn text(&self) -> String {
        match self {
            End::MachRange => "left the Mach range".into(),
            End::MaxPoints => "max_points reached".into(),
            End::Grazing(s) => format!("ends where it grazes {}", s.name()),
            End::Stuck(e) => format!("no continuation at the smallest step: {e}"),
        }
    }
}

/// A followed branch.
#[derive(Clone, Debug)]
pub struct Branch {
    pub points: Vec<BranchPoint>,
    pub bifurcations: Vec<Bifurcation>,
    pub end: End,
}

/// When the branch cannot go on: a surface its last orbits approach, located
/// ([`super::locate::grazing_end`]), if any is within [`GRAZING_NEAR`].
fn grazing_ahead(
    params_at: ParamsAt,
    points: &[BranchPoint],
    solver: &Solver,
    mach_tol: f64,
) -> Option<super::locate::Bifurcation> {
    let [.., prev, last] = points else { return None };
    let margins = last.orbit.margin_tests();
    (0..margins.len())
        .filter(|&j| margins[j].abs() < GRAZING_NEAR)
        .find_map(|j| super::locate::grazing_end(params_at, prev, last, 3 + j, solver, mach_tol))
}

/// A margin under which a branch that cannot go on is taken to end at that surface.
pub const GRAZING_NEAR: f64 = 1e-2;

/// Does a margin, of the period or of a turn, change sign between `a` and `b` (a grazing
/// of a level)?
fn margin_changes(a: &BranchPoint, b: &BranchPoint) -> bool {
    a.orbit.margin_tests().iter().zip(b.orbit.margin_tests()).any(|(x, y)| (*x > 0.0) != (y > 0.0))
}

/// The orbits either side of a corner are this close (scaled), or the "corner" was a jump.
pub const CORNER_GAP: f64 = 1e-3;

/// The fold, flip and torus points between `a` and the near end of a bracket (a grazing
/// or a corner found on the step): located on the way to it.
fn locate_others(
    params_at: ParamsAt,
    a: &BranchPoint,
    bracket: &Bracket,
    solver: &Solver,
    mach_tol: f64,
    out: &mut Vec<Bifurcation>,
) {
    if bracket.s_near <= 0.0 {
        return;
    }
    for k in 0..3 {
        let kind = Kind::of_test(k, a.orbit.returns).0;
        let (ta, tn) = (a.tests()[k], bracket.near.tests()[k]);
        let comparable = kind != Kind::NeimarkSacker || a.multipliers.complex_pairs() == bracket.near.multipliers.complex_pairs();
        if comparable && ta.is_finite() && tn.is_finite() && (ta > 0.0) != (tn > 0.0) {
            out.push(locate(params_at, a, &bracket.near, kind, k, bracket.s_near, solver, mach_tol).0);
        }
    }
}

/// The first orbit past a grazing (test `k` through 0), with its tangent along the new
/// piece of the branch: the orientation in which the test goes on away from 0, tried with
/// a short step each way. None when neither way continues.
fn past_grazing(params_at: ParamsAt, far: BranchPoint, k: usize, solver: &Solver, ds: f64) -> Option<BranchPoint> {
    let m0 = far.tests()[k];
    let trial = 0.1 * ds;
    for sign in [1.0, -1.0] {
        let mut p = far.clone();
        p.tangent = far.tangent.map(|v| sign * v);
        if let Ok(q) = step(params_at, &p, trial, solver)
            && q.tests().get(k).is_some_and(|v| v.signum() == m0.signum() && v.abs() > m0.abs())
        {
            return Some(p);
        }
    }
    None
}

/// Follows the branch from `start`; `progress` hears of every point.
pub fn follow(
    params_at: ParamsAt,
    start: BranchPoint,
    solver: &Solver,
    opts: &BranchOptions,
    mut progress: impl FnMut(&BranchPoint),
) -> Branch {
    progress(&start);
    let mut points = vec![start];
    let mut bifurcations = Vec::new();
    let mut ds = opts.ds;
    let mut corner_refused = false;
    let end = loop {
        if points.len() >= opts.max_points {
            break End::MaxPoints;
        }
        let a = points.last().expect("a branch has a first point");
        let next = step(params_at, a, ds, solver);
        // A change of the switching sequence with no grazing of a level: a corner of the
        // branch (the return map is continuous, its derivative jumps). Located, and the
        // branch goes on from the first orbit past it, along the new piece.
        if let Ok(b) = &next
            && !corner_refused
            && !same_cycle(&b.solution.flow.sequence, &a.solution.flow.sequence)
            && !margin_changes(a, b)
        {
            let (bif, bracket) = locate_sequence(params_at, a, b, ds, solver, opts.mach_tol);
            // The orbits either side are close: within CORNER_GAP, or within ten times the
            // square root of the arclength between them (a guard met tangentially, like
            // c_v' = 0 opening a short interval of the other mode, moves the orbit like
            // the square root of the distance past it, as a grazing does).
            let continuous = bracket.far.as_ref().is_some_and(|f| {
                let gap = distance(&f.solution.vector(), &bracket.near.solution.vector());
                let ds_far = bracket.s_far - bracket.s_near;
                gap < CORNER_GAP.max(10.0 * ds_far.sqrt())
            });
            if continuous {
                let a = a.clone();
                locate_others(params_at, &a, &bracket, solver, opts.mach_tol, &mut bifurcations);
                bifurcations.push(bif);
                if bracket.s_near > 0.0 {
                    progress(&bracket.near);
                    points.push(bracket.near);
                }
                let far = bracket.far.expect("continuous means found");
                ds = opts.ds;
                if !in_range(&far, opts) {
                    break stop_at_range_end(params_at, far, solver, opts, &mut points, &mut progress);
                }
                progress(&far);
                points.push(far);
                continue;
            }
            // Not a corner the branch crosses: the smaller steps that follow do not
            // locate it again.
            corner_refused = true;
        }
        let next = next.and_then(|b| {
            // A jump to another branch, not a bend: the tangent turns sharply, or the
            // corrector moves farther from the predictor than the step is long.
            let (zp, _) = predict(&a.solution.vector(), &a.tangent, ds);
            let moved = distance(&zp, &b.solution.vector());
            if dot(&a.tangent, &b.tangent) < 0.9 || moved > ds { Err(OrbitError::LeftBranch { moved, ds }) } else { Ok(b) }
        });
        let b = match next {
            Ok(b) => b,
            Err(e) => {
                ds *= 0.5;
                if ds < opts.ds_min {
                    if let Some(bif) = grazing_ahead(params_at, &points, solver, opts.mach_tol) {
                        let surface = bif.kind.surface().expect("a grazing");
                        bifurcations.push(bif);
                        break End::Grazing(surface);
                    }
                    break End::Stuck(e.to_string());
                }
                continue;
            }
        };
        let (ta, tb) = (a.tests(), b.tests());
        let changed: Vec<(usize, Kind)> = (0..ta.len().min(tb.len()))
            .filter(|&k| {
                let kind = Kind::of_test(k, a.orbit.returns).0;
                let comparable = kind != Kind::NeimarkSacker || a.multipliers.complex_pairs() == b.multipliers.complex_pairs();
                comparable && ta[k].is_finite() && tb[k].is_finite() && (ta[k] > 0.0) != (tb[k] > 0.0)
            })
            .map(|k| (k, Kind::of_test(k, a.orbit.returns).0))
            .collect();
        // A grazing is a corner of the branch: the orbits past it are another smooth
        // piece, which the step may have overshot. The first grazing on the way is
        // located, the branch goes on from the first orbit past it along the new piece,
        // and `b` is dropped (what else changed is tested again on the new piece).
        let grazing = changed
            .iter()
            .filter(|(_, kind)| kind.surface().is_some())
            .map(|&(k, kind)| (k, locate(params_at, a, &b, kind, k, ds, solver, opts.mach_tol)))
            .min_by(|x, y| x.1.1.s_near.total_cmp(&y.1.1.s_near));
        if let Some((k_grazing, (mut bif, bracket))) = grazing {
            let a = a.clone();
            // A bracket that did not close (the branch folds next to the grazing, and the
            // arclength meets it twice): locate it in Mach from the orbits before it.
            if bif.mach_error > 10.0 * opts.mach_tol {
                let pair =
                    if bracket.s_near > 0.0 { Some((&a, &bracket.near)) } else { points.iter().rev().nth(1).map(|p| (p, &a)) };
                if let Some(better) = pair.and_then(|(p, q)| grazing_end(params_at, p, q, k_grazing, solver, opts.mach_tol))
                    && better.mach_error < bif.mach_error
                {
                    bif = better;
                }
            }
            locate_others(params_at, &a, &bracket, solver, opts.mach_tol, &mut bifurcations);
            let surface = bif.kind.surface().expect("a grazing");
            bifurcations.push(bif);
            if bracket.s_near > 0.0 {
                progress(&bracket.near);
                points.push(bracket.near);
            }
            match bracket.far.and_then(|far| past_grazing(params_at, far, k_grazing, solver, opts.ds)) {
                Some(far) => {
                    progress(&far);
                    points.push(far);
                    ds = opts.ds;
                    continue;
                }
                // No orbit past it: the branch ends at the grazing.
                None => break End::Grazing(surface),
            }
        }
        for (k, kind) in changed {
            bifurcations.push(locate(params_at, a, &b, kind, k, ds, solver, opts.mach_tol).0);
        }
        ds = if b.solution.iterations <= 3 {
            (ds * 1.5).min(opts.ds_max)
        } else if b.solution.iterations >= 6 {
            ds * 0.5
        } else {
            ds
        };
        corner_refused = false;
        if !in_range(&b, opts) {
            break stop_at_range_end(params_at, b, solver, opts, &mut points, &mut progress);
        }
        progress(&b);
        points.push(b);
    };
    // A bifurcation located between the last point inside and one past the end is not
    // in the range asked for.
    bifurcations.retain(|x| (opts.mach.0..=opts.mach.1).contains(&x.mach));
    Branch { points, bifurcations, end }
}

fn in_range(p: &BranchPoint, opts: &BranchOptions) -> bool {
    (opts.mach.0..=opts.mach.1).contains(&p.solution.mach)
}

/// The end of a branch whose next point `past` lies outside the Mach range: the orbit at
/// the range's end itself (solved with the Mach number fixed there, from `past`, beside
/// it) is its last point, so that no orbit outside the range is reported. If that orbit
/// cannot be solved the branch ends at its last point inside.
fn stop_at_range_end(
    params_at: ParamsAt,
    past: BranchPoint,
    solver: &Solver,
    opts: &BranchOptions,
    points: &mut Vec<BranchPoint>,
    progress: &mut impl FnMut(&BranchPoint),
) -> End {
    let end = if past.solution.mach > opts.mach.1 { opts.mach.1 } else { opts.mach.0 };
    let at_end =
        correct(params_at, &past.solution.start, end, solver, Constraint::Mach, true).and_then(|sol| first(sol, &past.tangent));
    if let Ok(q) = at_end {
        progress(&q);
        points.push(q);
    }
    End::MachRange
}

/// The orbit of the branch through `start` at the Mach number `target`: the branch is
/// followed from `start` towards it (in Mach, `opts.mach` narrowed to the way there) and
/// the orbit solved at `target` with the Mach number fixed, from the branch's nearest
/// point. An error names where the branch ended if it does not reach `target`.
pub fn to_mach(
    params_at: ParamsAt,
    start: Solution,
    target: f64,
    solver: &Solver,
    opts: &BranchOptions,
) -> Result<Solution, OrbitError> {
    if start.mach == target {
        return Ok(start);
    }
    let mut towards = [0.0; LEN];
    towards[MACH] = (target - start.mach).signum();
    let (lo, hi) = (start.mach.min(target), start.mach.max(target));
    let b = follow(params_at, first(start, &towards)?, solver, &BranchOptions { mach: (lo, hi), ..*opts }, |_| {});
    let reached = b.points.iter().any(|p| (p.solution.mach - target) * towards[MACH] >= 0.0);
    if !reached {
        let last = b.points.last().map_or(f64::NAN, |p| p.solution.mach);
        return Err(OrbitError::Unreached(format!(
            "the branch does not reach M = {target}: it ends at M = {last} ({})",
            b.end.text()
        )));
    }
    let near = b
        .points
        .iter()
        .min_by(|x, y| (x.solution.mach - target).abs().total_cmp(&(y.solution.mach - target).abs()))
        .expect("points");
    // The branch ends with the orbit at the end of its range, `target` itself.
    if near.solution.mach == target {
        return Ok(near.solution.clone());
    }
    correct(params_at, &near.solution.start, target, solver, Constraint::Mach, false)
}
