//! Newton's method on the orbit equation P^k(x) − x = 0, x on the section, with one more
//! scalar equation that makes the Mach number an unknown or fixes it.
//!
//! **Unknowns.** The extended state on the section has 17 coordinates (16 states and τ_v);
//! the section fixes one, and the clock is an unknown only for an orbit that sheds a vortex
//! (otherwise τ_v = +∞ throughout and does not act), so 15 or 16 coordinates are free
//! ([`free`]). With the Mach number they make a branch vector of [`LEN`] components
//! ([`BranchVector`]; unused ones are 0).
//!
//! **Jacobian.** The Poincaré map's Jacobian is the monodromy M with the return-time
//! correction, DP = (I − f hᵀ / h·f) M, f the field after the return and h the section's
//! normal (the standard projection: a perturbation along f is a shift of the return time
//! and lies off the section). ∂P/∂M is a central difference of two plain return maps
//! at a tighter tolerance, needed only when the Mach number is an unknown.
//!
//! **Constraints.** `Constraint::Mach` (the Mach number fixed: one orbit), `Linear`
//! (wᵀZ = c: pseudo-arclength, [`super::branch`], or a fixed α at the section for the
//! first orbit from a Hopf point, [`super::seed`]).

use nalgebra::{DMatrix, DVector};

use super::floquet::Multipliers;
use super::flow::{Flow, FlowOptions, OrbitError, Point, monodromy, return_map};
use super::variational::{CLOCK, DIM};
use crate::analysis::section::Section;
use crate::error::ModelError;
use crate::model::Params;
use crate::ode::Tolerances;

/// Components of a branch vector: the extended state, then the Mach number.
pub const LEN: usize = DIM + 1;
/// The Mach number's place in a branch vector.
pub const MACH: usize = DIM;

/// The scale of each branch-vector component in lengths (arclength, Newton's damping):
/// the Mach number ×10 (a branch moves its states by ~0.1–1 while Mach moves by ~0.01),
/// the clock ×0.01 (seconds, not states).
pub fn scale(i: usize) -> f64 {
    match i {
        MACH => 10.0,
        CLOCK => 0.01,
        _ => 1.0,
    }
}

/// (extended state on the section, Mach); the clock is 0 when it does not act.
pub type BranchVector = [f64; LEN];

/// The parameters at a Mach number (the sweep's model options and overrides).
pub type ParamsAt<'a> = &'a dyn Fn(f64) -> Result<Params, ModelError>;

/// How orbits are solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solver {
    /// Returns to the section per period (period-k orbit).
    pub returns: usize,
    pub section: Section,
    pub flow: FlowOptions,
    /// Converged when every residual component is at most this (state units).
    pub tol: f64,
    pub max_iterations: usize,
    /// Largest Newton update (max-norm) before damping.
    pub max_update: f64,
}

impl Solver {
    pub fn new(returns: usize, section: Section) -> Solver {
        Solver { returns, section, flow: FlowOptions::default(), tol: 1e-8, max_iterations: 12, max_update: 0.05 }
    }
}

/// The α range (rad) under which a "periodic orbit" is the fixed point itself: near a
/// fixed point P(x) − x is as small as x − x_eq, so Newton can land on it.
pub const COLLAPSED: f64 = 1e-6;

/// The extra scalar equation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constraint {
    /// The Mach number stays where it is.
    Mach,
    /// wᵀZ = c.
    Linear { w: BranchVector, c: f64 },
}

/// A converged orbit: its point on the section, the flow from it with the monodromy, and
/// the derivatives the branch needs.
#[derive(Clone, Debug)]
pub struct Solution {
    pub mach: f64,
    pub start: Point,
    pub flow: Flow,
    /// The free coordinates ([`free`]) at this orbit.
    pub free: Vec<usize>,
    /// DP restricted to the free coordinates.
    pub dp: DMatrix<f64>,
    /// ∂P/∂M on the free coordinates (when asked for).
    pub p_mach: Option<DVector<f64>>,
    pub iterations: usize,
    pub residual: f64,
}

impl Solution {
    /// Does the orbit keep the vortex clock (shed every period)?
    pub fn clock(&self) -> bool {
        self.flow.sheddings > 0
    }

    pub fn multipliers(&self) -> Multipliers {
        Multipliers::of(self.flow.monodromy.as_ref().expect("a solution carries its monodromy"), self.clock())
    }

    /// The branch vector of this orbit.
    pub fn vector(&self) -> BranchVector {
        vector(&self.start, self.mach)
    }
}

/// The free coordinates of the extended state on `section`, with or without the clock.
pub fn free(section: &Section, clock: bool) -> Vec<usize> {
    (0..DIM).filter(|&i| i != section.index && (i != CLOCK || clock)).collect()
}

/// The branch vector of a point at a Mach number.
pub fn vector(p: &Point, mach: f64) -> BranchVector {
    let mut z = [0.0; LEN];
    z[..16].copy_from_slice(&p.y);
    z[CLOCK] = p.tau_v.unwrap_or(0.0);
    z[MACH] = mach;
    z
}

fn coordinate(p: &Point, i: usize) -> f64 {
    if i == CLOCK { p.tau_v.unwrap_or(0.0) } else { p.y[i] }
}

fn shift(p: &mut Point, i: usize, d: f64) {
    if i == CLOCK {
        p.tau_v = p.tau_v.map(|t| t + d);
    } else {
        p.y[i] += d;
    }
}

/// DP = (I − f hᵀ / h·f) M on the free coordinates.
fn poincare_jacobian(flow: &Flow, section: &Section, free: &[usize]) -> DMatrix<f64> {
    let m = flow.monodromy.as_ref().expect("the monodromy flow");
    let f = &flow.field_end;
    let hf = f[section.index];
    let mut proj = DMatrix::identity(DIM, DIM);
    for r in 0..DIM {
        proj[(r, section.index)] -= f[r] / hf;
    }
    let dp = proj * m;
    DMatrix::from_fn(free.len(), free.len(), |r, c| dp[(free[r], free[c])])
}

/// The Mach step of ∂P/∂M's central difference.
const MACH_DIFFERENCE: f64 = 1e-6;

/// The flows of ∂P/∂M are integrated at least this tightly, whatever the sweep's
/// tolerance (documented with `[integrator] rtol` of an orbits sweep): their difference
/// over 2·[`MACH_DIFFERENCE`] divides the integration error by 2e-6, so at rtol 1e-12 the
/// derivative is good to about 1e-6.
pub const MACH_DERIVATIVE_TOLERANCES: Tolerances = Tolerances::new(1e-12, 1e-14);

/// ∂P/∂M at `start` by central differences (module doc), one-sided when the switching
/// sequence changes between M − d and M + d (a corner of the branch there).
fn mach_derivative(
    params_at: ParamsAt,
    start: &Point,
    mach: f64,
    solver: &Solver,
    free: &[usize],
) -> Result<DVector<f64>, OrbitError> {
    let d = MACH_DIFFERENCE;
    let opts = FlowOptions { tol: solver.flow.tol.at_most(MACH_DERIVATIVE_TOLERANCES), ..solver.flow };
    let plus = return_map(&params_at(mach + d)?, start, solver.section, solver.returns, &opts)?;
    let minus = return_map(&params_at(mach - d)?, start, solver.section, solver.returns, &opts)?;
    let diff = |a: &Flow, b: &Flow, h: f64| {
        DVector::from_fn(free.len(), |r, _| (coordinate(&a.end, free[r]) - coordinate(&b.end, free[r])) / h)
    };
    if plus.sequence == minus.sequence {
        return Ok(diff(&plus, &minus, 2.0 * d));
    }
    // A corner of the branch within d: the one-sided difference on the orbit's own side.
    let centre = return_map(&params_at(mach)?, start, solver.section, solver.returns, &opts)?;
    Ok(if plus.sequence == centre.sequence { diff(&plus, &centre, d) } else { diff(&centre, &minus, d) })
}

/// Solves the orbit equation from `guess` at `mach` under `constraint`; `with_mach`
/// also returns ∂P/∂M at the solution (for a tangent). Newton's method, each iteration
/// one flow with the monodromy. (A chord method on plain return maps with the previous
/// branch point's Jacobian was measured slower on the upper stall branch, 77 s against
/// 33 s: it needs more iterations, and the branch's step adapts to them.)
pub fn correct(
    params_at: ParamsAt,
    guess: &Point,
    mach: f64,
    solver: &Solver,
    constraint: Constraint,
    with_mach: bool,
) -> Result<Solution, OrbitError> {
    let (mut x, mut m) = (*guess, mach);
    x.y[solver.section.index] = solver.section.level;
    let mut residual = f64::INFINITY;
    for it in 0..=solver.max_iterations {
        let params = params_at(m)?;
        let flow = monodromy(&params, &x, solver.section, solver.returns, &solver.flow)?;
        let clock = flow.sheddings > 0;
        if clock != x.tau_v.is_some() {
            // The clock starts or stops acting: take the return's reading (or none) and
            // go round again.
            x.tau_v = if clock { flow.end.tau_v } else { None };
            continue;
        }
        let free = free(&solver.section, clock);
        let r = DVector::from_fn(free.len(), |i, _| coordinate(&flow.end, free[i]) - coordinate(&x, free[i]));
        residual = r.amax();
        let dp = poincare_jacobian(&flow, &solver.section, &free);
        let n = free.len();
        // ∂P/∂M at x: needed by a linear constraint, and returned with the solution.
        let pm = match constraint {
            Constraint::Linear { .. } => Some(mach_derivative(params_at, &x, m, solver, &free)?),
            Constraint::Mach => None,
        };
        let delta = match constraint {
            Constraint::Mach => {
                let a = &dp - DMatrix::identity(n, n);
                a.lu().solve(&(-&r)).ok_or(OrbitError::Singular)?.insert_row(n, 0.0)
            }
            Constraint::Linear { w, c } => {
                let mut a = DMatrix::zeros(n + 1, n + 1);
                a.view_mut((0, 0), (n, n)).copy_from(&(&dp - DMatrix::identity(n, n)));
                a.view_mut((0, n), (n, 1)).copy_from(pm.as_ref().expect("computed for a linear constraint"));
                for (j, &i) in free.iter().chain(std::iter::once(&MACH)).enumerate() {
                    a[(n, j)] = w[i];
                }
                let z = vector(&x, m);
                let g: f64 = w.iter().zip(&z).map(|(a, b)| a * b).sum();
                let mut b = DVector::zeros(n + 1);
                b.rows_mut(0, n).copy_from(&(-&r));
                b[n] = c - g;
                a.lu().solve(&b).ok_or(OrbitError::Singular)?
            }
        };
        // Converged when both the residual and the update that would remove it are
        // small: near a Hopf point the residual alone is small for any Mach number.
        if residual <= solver.tol && delta.amax() <= solver.tol {
            let (lo, hi) = flow.extremes.alpha_range();
            if hi - lo < COLLAPSED {
                return Err(OrbitError::Collapsed { range: hi - lo });
            }
            let p_mach = match (with_mach, pm) {
                (false, _) => None,
                (true, Some(pm)) => Some(pm),
                (true, None) => Some(mach_derivative(params_at, &x, m, solver, &free)?),
            };
            return Ok(Solution { mach: m, start: x, flow, free, dp, p_mach, iterations: it, residual });
        }
        if it == solver.max_iterations {
            break;
        }
        // The largest update in branch units (the clock's seconds count 1/100, as in
        // arclength), so that a clock far off does not freeze the states' update.
        let size =
            free.iter().chain(std::iter::once(&MACH)).enumerate().map(|(j, &i)| (delta[j] * scale(i)).abs()).fold(0.0, f64::max);
        let scale = (solver.max_update / size).min(1.0);
        for (j, &i) in free.iter().enumerate() {
            shift(&mut x, i, scale * delta[j]);
        }
        m += scale * delta[free.len()];
    }
    Err(OrbitError::NoConvergence { iterations: solver.max_iterations, residual })
}
