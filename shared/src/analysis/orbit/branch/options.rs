//! The options of a continuation and its step control: the step grows after an easy
//! corrector, halves after a hard one, a failure or a jump, and the branch ends when it
//! falls below `ds_min` ([`super::continuation`]).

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

impl BranchOptions {
    /// Is the orbit at Mach `mach` inside the range?
    pub fn in_range(&self, mach: f64) -> bool {
        (self.mach.0..=self.mach.1).contains(&mach)
    }
}

/// A corrector that converges in at most this many Newton iterations started from a
/// predictor well inside its basin: the step may grow.
pub const EASY_ITERATIONS: usize = 3;

/// A corrector that needs at least this many iterations (the solver allows 12 by default),
/// started near the edge of its basin: the step halves before the next one fails.
pub const HARD_ITERATIONS: usize = 6;

/// The growth of the step after an easy corrector: modest, so that a run of easy steps
/// reaches `ds_max` in a few points without overshooting a bend ahead in one.
pub const GROW: f64 = 1.5;

/// The shrink of the step after a hard corrector, a failure or a jump: halving goes from
/// `ds_max` to `ds_min` in log2(ds_max / ds_min) ≈ 16 tries, each a corrector.
pub const SHRINK: f64 = 0.5;

/// The step after one whose corrector took `iterations`: grown (at most `ds_max`),
/// halved, or kept.
pub fn next_step(ds: f64, iterations: usize, ds_max: f64) -> f64 {
    if iterations <= EASY_ITERATIONS {
        (ds * GROW).min(ds_max)
    } else if iterations >= HARD_ITERATIONS {
        ds * SHRINK
    } else {
        ds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_grows_after_an_easy_corrector_up_to_its_largest() {
        let o = BranchOptions::default();
        assert!(next_step(o.ds, EASY_ITERATIONS, o.ds_max) > o.ds);
        assert_eq!(next_step(o.ds_max, 1, o.ds_max), o.ds_max);
        assert!(next_step(0.9 * o.ds_max, 1, o.ds_max) <= o.ds_max);
    }

    #[test]
    fn the_step_halves_after_a_hard_corrector_and_holds_between() {
        let ds = 1e-2;
        assert!(next_step(ds, HARD_ITERATIONS, 1.0) < ds);
        assert!(next_step(ds, HARD_ITERATIONS + 5, 1.0) < ds);
        for it in EASY_ITERATIONS + 1..HARD_ITERATIONS {
            assert_eq!(next_step(ds, it, 1.0), ds, "{it} iterations");
        }
    }

    #[test]
    fn the_range_holds_its_ends_and_nothing_outside() {
        let o = BranchOptions { mach: (0.31, 0.32), ..BranchOptions::default() };
        assert!(o.in_range(0.31) && o.in_range(0.32) && o.in_range(0.315));
        assert!(!o.in_range(0.3099) && !o.in_range(0.3201) && !o.in_range(f64::NAN));
    }
}
