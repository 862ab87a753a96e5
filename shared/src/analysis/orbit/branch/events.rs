//! The events of one step of a branch, told apart and located: a jump to another branch,
//! a corner (the switching sequence changes with no grazing), a test function through 0
//! between two orbits (fold, flip, torus, or a grazing of a margin), and the grazing a
//! branch that cannot go on ends at. The thresholds that tell them apart are here, each
//! with its reason; the continuation ([`super::continuation`]) acts on what they find.

use crate::analysis::orbit::arc::{BranchPoint, distance, dot, predict, step};
use crate::analysis::orbit::flow::OrbitError;
use crate::analysis::orbit::locate::{Bifurcation, Bracket, Kind, grazing_end, locate, locate_sequence, same_cycle};
use crate::analysis::orbit::shoot::{ParamsAt, Solver};

/// The fold, flip and torus tests come first in [`BranchPoint::tests`], the margins after.
pub const SMOOTH_TESTS: usize = 3;

/// A tangent that turns by more than arccos 0.9 ≈ 26° over one step is a jump to another
/// branch, not a bend: the step is short beside the branch's curvature (it grows only
/// after easy correctors), so along one branch the tangent turns little between orbits.
pub const JUMP_COS: f64 = 0.9;

/// A corrector that lands farther from the predictor than this many steps has converged
/// onto another orbit: on the branch the predictor's error is second order in the step.
pub const JUMP_MOVED: f64 = 1.0;

/// A margin under which a branch that cannot go on is taken to end at that surface.
pub const GRAZING_NEAR: f64 = 1e-2;

/// The orbits either side of a corner are this close (scaled), or the "corner" was a jump.
pub const CORNER_GAP: f64 = 1e-3;

/// Or within this many times the square root of the arclength between them: a guard met
/// tangentially (like c_v' = 0 opening a short interval of the other mode) moves the orbit
/// like the square root of the distance past it, as a grazing does, with a constant of
/// order one in scaled coordinates; another branch is farther (states ~0.1–1 apart).
pub const CORNER_SQRT_GAP: f64 = 10.0;

/// A grazing's bracket wider than this many `mach_tol` did not close (the branch folds
/// next to the grazing, and the arclength meets it twice): it is located again in Mach
/// ([`grazing_end`]). Regula falsi closes to `mach_tol` where it can, so this flags only
/// the brackets that stalled.
pub const UNCLOSED_BRACKET: f64 = 10.0;

/// The trial step past a grazing, as a fraction of the first step: short, so that it
/// stays on the new piece next to the grazing while it shows which way the margin grows.
pub const PAST_TRIAL: f64 = 0.1;

/// Does test `kind` change sign between values `ta` and `tb` (both finite)? The torus test
/// compares only orbits with as many complex pairs of multipliers (`pairs`): it changes
/// sign where a pair is born on the real axis too, which is no bifurcation.
pub fn crosses(kind: Kind, ta: f64, tb: f64, pairs: (usize, usize)) -> bool {
    let comparable = kind != Kind::NeimarkSacker || pairs.0 == pairs.1;
    comparable && ta.is_finite() && tb.is_finite() && (ta > 0.0) != (tb > 0.0)
}

/// The tests (index, kind) that change sign between the tests `ta` and `tb` of two orbits
/// of an orbit with `returns` returns per period.
pub fn changed(ta: &[f64], tb: &[f64], returns: usize, pairs: (usize, usize)) -> Vec<(usize, Kind)> {
    (0..ta.len().min(tb.len()))
        .filter(|&k| crosses(Kind::of_test(k, returns).0, ta[k], tb[k], pairs))
        .map(|k| (k, Kind::of_test(k, returns).0))
        .collect()
}

/// The complex pairs of multipliers of two orbits, for [`crosses`].
fn pairs(a: &BranchPoint, b: &BranchPoint) -> (usize, usize) {
    (a.multipliers.complex_pairs(), b.multipliers.complex_pairs())
}

/// The tests that change sign from `a` to `b`.
pub fn changed_between(a: &BranchPoint, b: &BranchPoint) -> Vec<(usize, Kind)> {
    changed(&a.tests(), &b.tests(), a.orbit.returns, pairs(a, b))
}

/// Does a margin change sign between margins `ma` and `mb` (a grazing of a level)?
pub fn margin_changes(ma: &[f64], mb: &[f64]) -> bool {
    ma.iter().zip(mb).any(|(x, y)| (*x > 0.0) != (*y > 0.0))
}

/// Is the step from `a` to `b` a candidate corner: the switching sequence changes (not
/// just rotated by the section) while no margin, of the period or of a turn, changes sign?
pub fn is_corner(a: &BranchPoint, b: &BranchPoint) -> bool {
    !same_cycle(&b.solution.flow.sequence, &a.solution.flow.sequence)
        && !margin_changes(&a.orbit.margin_tests(), &b.orbit.margin_tests())
}

/// Are the orbits either side of a located corner, `gap` apart (scaled) across the
/// arclength `ds_far`, one branch: within [`CORNER_GAP`] or [`CORNER_SQRT_GAP`] √ds_far?
pub fn is_continuous(gap: f64, ds_far: f64) -> bool {
    gap < CORNER_GAP.max(CORNER_SQRT_GAP * ds_far.sqrt())
}

/// Is a corrected orbit whose tangent has cosine `turn` with the last one's, and which
/// lies `moved` from the predictor of step `ds`, on another branch?
pub fn is_jump(turn: f64, moved: f64, ds: f64) -> bool {
    turn < JUMP_COS || moved > JUMP_MOVED * ds
}

/// `b`, the corrected orbit of the step `ds` from `a`, unless it is a jump to another
/// branch ([`is_jump`]).
pub fn on_branch(a: &BranchPoint, b: BranchPoint, ds: f64) -> Result<BranchPoint, OrbitError> {
    let (zp, _) = predict(&a.solution.vector(), &a.tangent, ds);
    let moved = distance(&zp, &b.solution.vector());
    if is_jump(dot(&a.tangent, &b.tangent), moved, ds) { Err(OrbitError::LeftBranch { moved, ds }) } else { Ok(b) }
}

/// The indices of `margins` under [`GRAZING_NEAR`] in size.
pub fn near_margins(margins: &[f64]) -> impl Iterator<Item = usize> + '_ {
    (0..margins.len()).filter(|&j| margins[j].abs() < GRAZING_NEAR)
}

/// Where the calls below find a branch's orbits and locate its points.
#[derive(Clone, Copy)]
pub struct Locator<'a> {
    pub params_at: ParamsAt<'a>,
    pub solver: &'a Solver,
    pub mach_tol: f64,
}

/// A corner or a grazing located on a step: the points located on the way to it and the
/// point itself (`located`), the last orbit before it when the step had room for one
/// (`near`), and the bracket's far end.
pub struct Crossing {
    pub located: Vec<Bifurcation>,
    pub near: Option<BranchPoint>,
    pub far: Option<BranchPoint>,
}

impl Locator<'_> {
    /// The corner between `a` and `b` (`ds` from `a`), located, if the orbits either side
    /// of it are one branch ([`is_continuous`]); None when it is a jump.
    pub fn corner(&self, a: &BranchPoint, b: &BranchPoint, ds: f64) -> Option<Crossing> {
        let (bif, bracket) = locate_sequence(self.params_at, a, b, ds, self.solver, self.mach_tol);
        let continuous = bracket.far.as_ref().is_some_and(|f| {
            let gap = distance(&f.solution.vector(), &bracket.near.solution.vector());
            is_continuous(gap, bracket.s_far - bracket.s_near)
        });
        continuous.then(|| self.crossing(a, bracket, bif))
    }

    /// The first grazing among the tests `changed` between `a` and `b` (`ds` from `a`),
    /// located, with `prev` (the orbit before `a`) for a bracket that did not close; and
    /// its test. None when no grazing is among them.
    pub fn grazing(
        &self,
        prev: Option<&BranchPoint>,
        a: &BranchPoint,
        b: &BranchPoint,
        changed: &[(usize, Kind)],
        ds: f64,
    ) -> Option<(usize, Crossing)> {
        let (k, (mut bif, bracket)) = changed
            .iter()
            .filter(|(_, kind)| kind.surface().is_some())
            .map(|&(k, kind)| (k, locate(self.params_at, a, b, kind, k, ds, self.solver, self.mach_tol)))
            .min_by(|x, y| x.1.1.s_near.total_cmp(&y.1.1.s_near))?;
        // A bracket that did not close: located in Mach from the orbits before it.
        if bif.mach_error > UNCLOSED_BRACKET * self.mach_tol {
            let pair = if bracket.s_near > 0.0 { Some((a, &bracket.near)) } else { prev.map(|p| (p, a)) };
            if let Some(better) = pair.and_then(|(p, q)| grazing_end(self.params_at, p, q, k, self.solver, self.mach_tol))
                && better.mach_error < bif.mach_error
            {
                bif = better;
            }
        }
        Some((k, self.crossing(a, bracket, bif)))
    }

    /// The fold, flip and torus points between `a` and the near end of `bracket`, then
    /// `bif`; the near end if it is not `a`; the far end.
    fn crossing(&self, a: &BranchPoint, bracket: Bracket, bif: Bifurcation) -> Crossing {
        let mut located = self.others(a, &bracket);
        located.push(bif);
        let near = (bracket.s_near > 0.0).then_some(bracket.near);
        Crossing { located, near, far: bracket.far }
    }

    /// The fold, flip and torus points between `a` and the near end of a bracket (a
    /// grazing or a corner found on the step): located on the way to it.
    fn others(&self, a: &BranchPoint, bracket: &Bracket) -> Vec<Bifurcation> {
        let mut out = Vec::new();
        if bracket.s_near <= 0.0 {
            return out;
        }
        for k in 0..SMOOTH_TESTS {
            let kind = Kind::of_test(k, a.orbit.returns).0;
            if crosses(kind, a.tests()[k], bracket.near.tests()[k], pairs(a, &bracket.near)) {
                out.push(locate(self.params_at, a, &bracket.near, kind, k, bracket.s_near, self.solver, self.mach_tol).0);
            }
        }
        out
    }

    /// The points of the tests `changed` between `a` and `b` (`ds` from `a`), located.
    pub fn smooth(&self, a: &BranchPoint, b: &BranchPoint, changed: &[(usize, Kind)], ds: f64) -> Vec<Bifurcation> {
        changed.iter().map(|&(k, kind)| locate(self.params_at, a, b, kind, k, ds, self.solver, self.mach_tol).0).collect()
    }

    /// The first orbit past a grazing (test `k` through 0), from the bracket's far end
    /// `far`, with its tangent along the new piece of the branch: the orientation in which
    /// the test goes on away from 0, tried with a short step each way from `ds`. None when
    /// neither way continues.
    pub fn past_grazing(&self, far: BranchPoint, k: usize, ds: f64) -> Option<BranchPoint> {
        let m0 = far.tests()[k];
        let trial = PAST_TRIAL * ds;
        for sign in [1.0, -1.0] {
            let mut p = far.clone();
            p.tangent = far.tangent.map(|v| sign * v);
            if let Ok(q) = step(self.params_at, &p, trial, self.solver)
                && q.tests().get(k).is_some_and(|v| v.signum() == m0.signum() && v.abs() > m0.abs())
            {
                return Some(p);
            }
        }
        None
    }

    /// When the branch cannot go on: a surface its last orbits `prev`, `last` approach,
    /// located ([`grazing_end`]), if any margin is within [`GRAZING_NEAR`].
    pub fn grazing_ahead(&self, prev: &BranchPoint, last: &BranchPoint) -> Option<Bifurcation> {
        near_margins(&last.orbit.margin_tests())
            .find_map(|j| grazing_end(self.params_at, prev, last, SMOOTH_TESTS + j, self.solver, self.mach_tol))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::margins::Surface;

    #[test]
    fn a_test_through_zero_is_found_with_its_kind() {
        // A period-1 orbit's tests: fold, flip, torus, then the four margins.
        let a = vec![0.5, -0.2, -0.3, 0.1, 0.2, 0.3, 0.4];
        let b = vec![-0.5, 0.2, -0.3, 0.1, -0.2, 0.3, 0.4];
        let found = changed(&a, &b, 1, (0, 0));
        assert_eq!(found, vec![(0, Kind::Fold), (1, Kind::PeriodDoubling), (4, Kind::Grazing(Surface::ALL[1]))]);
        assert_eq!(changed(&a, &a, 1, (0, 0)), Vec::new());
    }

    #[test]
    fn a_torus_test_between_orbits_of_unlike_multipliers_and_a_nan_test_are_no_change() {
        let a = vec![0.5, 0.2, -0.3, 0.1, 0.2, 0.3, 0.4];
        let mut b = a.clone();
        b[2] = 0.3;
        assert_eq!(changed(&a, &b, 1, (1, 1)), vec![(2, Kind::NeimarkSacker)]);
        assert_eq!(changed(&a, &b, 1, (0, 1)), Vec::new(), "a complex pair born on the real axis");
        b[2] = a[2];
        b[1] = f64::NAN;
        assert_eq!(changed(&a, &b, 1, (0, 0)), Vec::new());
    }

    #[test]
    fn the_margins_of_a_period_two_orbit_are_told_by_turn() {
        let a = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1];
        let mut b = a;
        b[3 + 4 + 2] = -0.1;
        let found = changed(&a, &b, 2, (0, 0));
        assert_eq!(found, vec![(9, Kind::Grazing(Surface::ALL[2]))]);
        assert!(Kind::of_test(9, 2).1.ends_with("on turn 2"));
    }

    #[test]
    fn a_margin_through_zero_is_a_grazing_and_not_a_corner() {
        assert!(margin_changes(&[0.1, -0.2], &[-0.1, -0.2]));
        assert!(!margin_changes(&[0.1, -0.2], &[0.3, -1e-9]));
        assert!(!margin_changes(&[], &[]));
    }

    #[test]
    fn a_turn_of_the_tangent_or_a_corrector_far_from_the_predictor_is_a_jump() {
        let ds = 1e-3;
        assert!(!is_jump(1.0, 0.1 * ds, ds));
        assert!(!is_jump(JUMP_COS + 1e-6, ds, ds), "a step of exactly its length is on the branch");
        assert!(is_jump(JUMP_COS - 1e-6, 0.0, ds));
        assert!(is_jump(-1.0, 0.0, ds), "a tangent that reverses");
        assert!(is_jump(1.0, 1.01 * ds, ds));
    }

    #[test]
    fn a_corner_is_continuous_within_its_gap_or_the_square_root_law() {
        assert!(is_continuous(0.5 * CORNER_GAP, 0.0));
        assert!(!is_continuous(2.0 * CORNER_GAP, 0.0));
        // Past the fixed gap, the √ law of a guard met tangentially.
        let ds_far: f64 = 1e-4;
        let law = CORNER_SQRT_GAP * ds_far.sqrt();
        assert!(law > CORNER_GAP);
        assert!(is_continuous(0.9 * law, ds_far) && !is_continuous(1.1 * law, ds_far));
        assert!(!is_continuous(f64::NAN, ds_far));
    }

    #[test]
    fn only_margins_near_zero_are_grazings_ahead() {
        let m = [0.5, -0.5 * GRAZING_NEAR, 2.0 * GRAZING_NEAR, 1e-9];
        assert_eq!(near_margins(&m).collect::<Vec<_>>(), vec![1, 3]);
    }
}
