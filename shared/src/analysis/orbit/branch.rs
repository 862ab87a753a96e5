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
//! **The continuation** is an iterator of steps ([`Continuation`], [`Step`]): the next
//! orbit, a corner or a grazing crossed, a jump to another branch or a failed corrector
//! (refused), or the end; [`follow`] collects them into a [`Branch`]. The problem is the
//! orbit equation ([`super::shoot`]), one predictor–corrector step is [`step`]
//! ([`super::arc`]), the options and step control are [`options`] (the step grows by
//! [`options::GROW`] after a corrector of at most [`options::EASY_ITERATIONS`]
//! iterations, shrinks by [`options::SHRINK`] after [`options::HARD_ITERATIONS`] or more, a
//! failure or a jump, and the branch ends when it falls below `ds_min`), and the events
//! are told apart and located by [`events`] (a jump: the tangent turns by more than
//! arccos [`events::JUMP_COS`]).
//!
//! **Test functions**, evaluated at every point, whose sign change between two points
//! marks a bifurcation between them ([`super::locate::Kind`]): the tangent's Mach component (fold), the
//! flip test Π(μ + 1) (period doubling), the torus test (Neimark–Sacker), the grazing
//! margins to x9 = ±C_N1, x10 = 0.7 and α = 0 (a crossing appears or disappears: the
//! orbit's crossing signature changes). Each is located by [`super::locate`].

mod continuation;
pub mod events;
pub mod options;

pub use super::arc::{BranchPoint, first, step, tangent};
use super::flow::OrbitError;
use super::locate::Bifurcation;
pub use super::shoot::scale;
use super::shoot::{Constraint, LEN, MACH, ParamsAt, Solution, Solver, correct};
pub use continuation::{Continuation, End, Step};
pub use options::BranchOptions;

/// A followed branch.
#[derive(Clone, Debug)]
pub struct Branch {
    pub points: Vec<BranchPoint>,
    pub bifurcations: Vec<Bifurcation>,
    pub end: End,
}

/// Follows the branch from `start` ([`Continuation`]); `progress` hears of every point.
pub fn follow(
    params_at: ParamsAt,
    start: BranchPoint,
    solver: &Solver,
    opts: &BranchOptions,
    mut progress: impl FnMut(&BranchPoint),
) -> Branch {
    let (mut points, mut bifurcations, mut end) = (Vec::new(), Vec::new(), None);
    for step in Continuation::new(params_at, start, solver, opts) {
        step.points().for_each(&mut progress);
        let (new, located, why) = step.into_parts();
        points.extend(new);
        bifurcations.extend(located);
        end = why;
    }
    // A bifurcation located between the last point inside and one past the end is not
    // in the range asked for.
    bifurcations.retain(|x| opts.in_range(x.mach));
    Branch { points, bifurcations, end: end.expect("a continuation ends with its end") }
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
