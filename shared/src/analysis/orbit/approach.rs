//! A record still closing in on a stable periodic orbit it has not reached. Near the
//! upper orbit's Neimark–Sacker point (M = 0.3230739) its nontrivial multipliers have
//! modulus ≈ 0.99 and turn ≈ 120° a return, so a run converging onto it spirals in over
//! thousands of seconds: its section points look like three arms (period 3 to the
//! classifier's tolerance) or like nothing periodic at all, and no monotone drift shows.
//!
//! Such a record is recognised in two steps, the second only when the first passes:
//! 1. **The record's own return map is linear and contracting** ([`recurrence`]): over
//!    the tail, α at every return (x13) obeys a_{i+2} = c1 a_{i+1} + c0 a_i + c to
//!    within [`FIT`] of its spread (exactly so for a linear map dominated by one pair or
//!    two real multipliers), and the roots of z² = c1 z + c0 lie inside the unit circle.
//!    Chaotic records do not fit a linear recurrence; a true k-cycle's fits with roots on
//!    the circle.
//! 2. **An orbit is there and its multipliers are those the record shows**: the period-1
//!    orbit is solved by shooting from the run's final state
//!    ([`super::seed::solve_from`]), must be stable, and its dominant nontrivial multiplier
//!    must agree with the fitted root to [`AGREE`], and its point must lie inside the
//!    record's neighbourhood ([`NEAR`]).
//!
//! When both hold the contraction onto that orbit is established: the run is that orbit's,
//! and its section point (the orbit's, not the run's last) stands for it.

use nalgebra::{Complex, Matrix3, Vector3};

use super::seed::solve_from;
use super::{FlowOptions, Solver};
use crate::analysis::classify::distance;
use crate::analysis::section::Section;
use crate::model::{ModelOptions, Params};

/// Largest rms residual of the recurrence fit, relative to the rms spread of α about its
/// mean over the tail.
pub const FIT: f64 = 0.05;

/// Largest distance, in the complex plane, between the fitted dominant root and the
/// orbit's dominant nontrivial multiplier (or its conjugate).
pub const AGREE: f64 = 0.05;

/// The orbit's point may lie this far from the record's last point whatever the record's
/// extent: the record is integrated at the sweep's tolerance (rtol 1e-8 leaves its section
/// points ≈ 3e-6 from the orbit's at rtol 1e-10), and another orbit of the map lies
/// orders of magnitude farther.
pub const NEAR: f64 = 1e-3;

/// Fewest returns the fit needs: three unknowns, twice as many equations.
pub const MIN_RETURNS: usize = 8;

/// The orbit a record is established to be approaching.
#[derive(Clone, Debug, PartialEq)]
pub struct Approach {
    /// The orbit's point on the section and its clock.
    pub point: [f64; 16],
    pub tau_v: Option<f64>,
    /// Its dominant nontrivial multiplier, and the record's fitted root.
    pub multiplier: Complex<f64>,
    pub fitted: Complex<f64>,
    /// The period in s.
    pub period_s: f64,
}

/// The roots of the recurrence a_{i+2} = c1 a_{i+1} + c0 a_i + c fitted by least squares to
/// `a`, the dominant (larger modulus) first, when the fit explains `a` to [`FIT`].
pub fn recurrence(a: &[f64]) -> Option<[Complex<f64>; 2]> {
    if a.len() < MIN_RETURNS {
        return None;
    }
    let mean = a.iter().sum::<f64>() / a.len() as f64;
    let spread = (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
    if !(spread > 0.0) {
        return None;
    }
    // Centred and scaled, so the normal equations are well conditioned.
    let u: Vec<f64> = a.iter().map(|x| (x - mean) / spread).collect();
    let (mut m, mut rhs) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
    for w in u.windows(3) {
        let row = Vector3::new(w[1], w[0], 1.0);
        m += row * row.transpose();
        rhs += row * w[2];
    }
    let c = m.lu().solve(&rhs)?;
    let residual = u.windows(3).map(|w| (w[2] - c[0] * w[1] - c[1] * w[0] - c[2]).powi(2)).sum::<f64>();
    if !((residual / (u.len() - 2) as f64).sqrt() <= FIT) {
        return None;
    }
    let disc = Complex::new(c[0] * c[0] + 4.0 * c[1], 0.0).sqrt();
    let (r1, r2) = ((c[0] + disc) / 2.0, (c[0] - disc) / 2.0);
    Some(if r1.norm() >= r2.norm() { [r1, r2] } else { [r2, r1] })
}

/// Is the record `tail` (section points (s, state), in order) closing in on a stable
/// period-1 orbit? `end` is the run's final state and clock, `model` and `mach` its
/// parameters, `section` its section. See the module doc.
pub fn approach(
    model: &ModelOptions,
    mach: f64,
    section: Section,
    tail: &[(f64, [f64; 16])],
    end: (&[f64; 16], Option<f64>),
) -> Option<Approach> {
    let alpha: Vec<f64> = tail.iter().map(|p| p.1[12]).collect();
    let [fitted, _] = recurrence(&alpha)?;
    if !(fitted.norm() < 1.0) {
        return None;
    }
    let params_at = |m: f64| Params::at_mach(m, model);
    let mut solver = Solver::new(1, section);
    solver.flow = FlowOptions::default();
    let sol = solve_from(&params_at, end.0, end.1, mach, &solver, false).ok()?;
    let mult = sol.multipliers();
    let lambda = *mult.others.first()?;
    if !mult.stable() || (fitted - lambda).norm().min((fitted - lambda.conj()).norm()) > AGREE {
        return None;
    }
    // The orbit is the one the record closes in on: its point lies inside the record's
    // own neighbourhood (a spiral surrounds its limit), not at another orbit of the map.
    let p = sol.start.y;
    let last = &tail[tail.len() - 1].1;
    let extent = tail.iter().map(|q| distance(&q.1, last)).fold(0.0, f64::max);
    (distance(last, &p) <= (2.0 * extent).max(NEAR)).then_some(Approach {
        point: p,
        tau_v: sol.start.tau_v,
        multiplier: lambda,
        fitted,
        period_s: sol.flow.period,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recurrence_finds_a_spirals_multipliers_and_refuses_noise() {
        let (rho, theta) = (0.99f64, 120.7f64.to_radians());
        let a: Vec<f64> = (0..30).map(|i| 0.3 + 1e-3 * rho.powi(i) * (theta * i as f64 + 0.4).cos()).collect();
        let [z, w] = recurrence(&a).expect("a linear spiral fits");
        assert!((z.norm() - rho).abs() < 1e-6 && (z.arg().abs() - theta).abs() < 1e-6, "{z}");
        assert!((w - z.conj()).norm() < 1e-6);
        // A true 3-cycle fits with roots on the unit circle.
        let c: Vec<f64> = (0..30).map(|i| [0.1, 0.3, 0.2][i % 3]).collect();
        assert!((recurrence(&c).unwrap()[0].norm() - 1.0).abs() < 1e-9);
        // An irregular sequence (the logistic map's chaos) does not fit.
        let mut x = 0.3f64;
        let chaos: Vec<f64> = (0..30)
            .map(|_| {
                x = 3.9 * x * (1.0 - x);
                x
            })
            .collect();
        assert!(recurrence(&chaos).is_none());
    }
}
