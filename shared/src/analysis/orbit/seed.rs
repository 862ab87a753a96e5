//! Where a branch starts: the small orbit of the Hopf point, or any state (the end of a
//! run of a sweep, or one given), carried onto the section.
//!
//! **From the Hopf point.** At the first loss of stability along Mach, M_H
//! ([`crate::analysis::stability::first_hopf`]), the critical pair ±iω of the frozen-mode
//! Jacobian at the fixed point has eigenvector v (inverse iteration). Near M_H the orbit
//! is x_eq + a Re(v e^{iωs}) to first order; with v turned so that its α component is
//! real and positive, the phase 0 is an α maximum, on the section α' = 0 falling. The
//! first orbit is then solved with its α at the section fixed to α_eq + a and the Mach
//! number free (an amplitude, not a Mach number, is what is known near a Hopf point, and
//! the equation stays regular there).

use nalgebra::{Complex, DMatrix};

use super::flow::{FlowOptions, OrbitError, Point, return_map};
use super::shoot::{BranchVector, Constraint, LEN, ParamsAt, Solution, Solver, correct};
use crate::analysis::section::Section;
use crate::analysis::stability::{equilibrium, first_hopf, jacobian};
use crate::model::{ModelOptions, Params};

/// α amplitude of the first orbit from the Hopf point (rad): small enough for the linear
/// guess, large enough that its α maxima are clear of the fixed point's (0.06°).
pub const HOPF_AMPLITUDE: f64 = 1e-3;

/// The Hopf point and the first orbit of its branch.
pub struct HopfSeed {
    pub mach_hopf: f64,
    pub frequency: f64,
    pub solution: Solution,
}

/// The eigenvector of the eigenvalue nearest `lambda` (two steps of inverse iteration).
fn eigenvector(j: &DMatrix<f64>, lambda: Complex<f64>) -> Vec<Complex<f64>> {
    let n = j.nrows();
    let shift = lambda * (1.0 + 1e-9);
    let a = DMatrix::from_fn(n, n, |r, c| Complex::new(j[(r, c)], 0.0) - if r == c { shift } else { Complex::new(0.0, 0.0) });
    let lu = a.lu();
    let mut v = nalgebra::DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..3 {
        if let Some(w) = lu.solve(&v) {
            let norm = w.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            v = w / Complex::new(norm, 0.0);
        }
    }
    v.iter().copied().collect()
}

/// The first orbit of the Hopf branch (module doc); `options` are the model options.
pub fn hopf(options: &ModelOptions, params_at: ParamsAt, solver: &Solver, amplitude: f64) -> Result<HopfSeed, OrbitError> {
    let hopf = first_hopf(options).map_err(|e| OrbitError::Seed(e.to_string()))?;
    let Some((mach_hopf, frequency)) = hopf.crossing else {
        return Err(OrbitError::Seed(
            "the fixed point does not lose stability in Table 1's Mach range: no Hopf point to start from".into(),
        ));
    };
    let p = params_at(mach_hopf)?;
    let (sys, y_eq) = equilibrium(&p).map_err(|e| OrbitError::Seed(e.to_string()))?;
    let j = jacobian(&sys, &y_eq);
    let v = eigenvector(&j, Complex::new(0.0, frequency));
    let turn = v[12].conj() / v[12].norm();
    let mut y = y_eq;
    for i in 0..16 {
        y[i] += amplitude * (v[i] * turn).re / v[12].norm();
    }
    let start = Point { y, tau_v: None };
    let mut w: BranchVector = [0.0; LEN];
    w[12] = 1.0;
    let constraint = Constraint::Linear { w, c: y_eq[12] + amplitude };
    let solution = correct(params_at, &start, mach_hopf, solver, constraint, true)?;
    Ok(HopfSeed { mach_hopf, frequency, solution })
}

/// A point of `section` reached from (y, τ_v) at the parameters `p`: a state anywhere (a
/// run's final state) becomes a guess on the section. With the clock unknown (a table
/// without τ_v) the flow goes on for [`CLOCK_TURNS`] returns, so that the clock is the
/// flow's own (set by its sheddings), not the "no vortex yet" of the start.
pub fn onto_section(
    p: &Params,
    y: &[f64; 16],
    tau_v: Option<f64>,
    section: Section,
    opts: &FlowOptions,
) -> Result<Point, OrbitError> {
    let start = Point { y: *y, tau_v };
    if start.y[section.index] == section.level && tau_v.is_some() {
        return Ok(start);
    }
    let turns = if tau_v.is_some() { 1 } else { CLOCK_TURNS };
    Ok(return_map(p, &start, section, turns, opts)?.end)
}

/// Returns to the section that set the clock of a state whose clock is unknown.
pub const CLOCK_TURNS: usize = 3;

/// The orbit through a state (y, τ_v) anywhere, at `mach`: the state carried onto the
/// section, then solved with the Mach number fixed (`with_mach`: with ∂P/∂M, to start a
/// branch).
pub fn solve_from(
    params_at: ParamsAt,
    y: &[f64; 16],
    tau_v: Option<f64>,
    mach: f64,
    solver: &Solver,
    with_mach: bool,
) -> Result<Solution, OrbitError> {
    let start = onto_section(&params_at(mach)?, y, tau_v, solver.section, &solver.flow)?;
    correct(params_at, &start, mach, solver, Constraint::Mach, with_mach)
}

/// Two returns of one orbit are the same point when no state differs by more than this
/// many times the shooting tolerance (`Solver::tol`): a converged orbit closes to that
/// tolerance, while the points of a true period-k orbit stand apart by far more, except
/// within ~1e-12 in Mach of the period doubling it is born at (distance ∝ √ΔM).
pub const SAME_POINT: f64 = 100.0;

/// The least period of the orbit `sol` in returns to the section: the smallest divisor j
/// of its k returns after which the flow is back at its start (state, and clock when the
/// orbit sheds), k if none is. An orbit of period j solved with k = m·j returns is the
/// period-j orbit traversed m times, never a period-k orbit.
pub fn least_returns(p: &Params, sol: &Solution, solver: &Solver) -> Result<usize, OrbitError> {
    let k = sol.flow.returns;
    let tol = SAME_POINT * solver.tol;
    for j in (1..k).filter(|j| k % j == 0) {
        // α at each return is known without a flow: a cheap first test.
        if (sol.flow.section_alpha[j - 1] - sol.start.y[12]).abs() > tol {
            continue;
        }
        let f = return_map(p, &sol.start, solver.section, j, &solver.flow)?;
        let states = f.end.y.iter().zip(&sol.start.y).all(|(a, b)| (a - b).abs() <= tol);
        let clock = !sol.clock()
            || match (f.end.tau_v, sol.start.tau_v) {
                (Some(a), Some(b)) => (a - b).abs() <= tol * 1e3,
                (a, b) => a.is_none() && b.is_none(),
            };
        if states && clock {
            return Ok(j);
        }
    }
    Ok(k)
}

/// The state and vortex clock after `transient` s from rest at pitch α0 and plunge ξ0
/// (the aerodynamic states at rest [D9]), at the flows' tolerances: a guess on whatever
/// attractor that start reaches.
pub fn after_transient(
    p: &Params,
    alpha0: f64,
    xi0: f64,
    transient: f64,
    opts: &FlowOptions,
) -> Result<([f64; 16], Option<f64>), OrbitError> {
    use crate::model::{AeroStart, Aeroelastic, InitialCondition, Motion, Switching};
    let ic = InitialCondition { alpha: alpha0, alpha_dot: 0.0, xi: xi0, xi_dot: 0.0, aero: AeroStart::Rest };
    let y0 = ic.state(p, &Motion::Free, 0.0)?;
    let mut sys = Aeroelastic::new(p.clone(), Motion::Free, Switching::Events, 0.0, &y0, None);
    let out = crate::ode::integrate(&mut sys, 0.0, &y0, transient, &crate::ode::Options::with_tolerances(opts.tol), &mut ())?;
    let tau = sys.tau_v(out.s);
    Ok((out.y, tau.is_finite().then_some(tau)))
}

/// The first orbit of the period-doubled branch (returns 2k) born at a period doubling
/// of a period-k orbit at `mach`, from `point` near it: the flip eigenvector v of DP
/// (the multiplier nearest −1) gives the doubled orbit x_PD + ε v to first order, solved
/// with its component along v fixed to ε and the Mach number free. Checked to be a true
/// 2k orbit (its k-th return is not its start): the k-orbit solves the 2k equation too.
pub fn doubled(params_at: ParamsAt, point: &Point, mach: f64, solver: &Solver) -> Result<Solution, OrbitError> {
    let pd = correct(params_at, point, mach, solver, Constraint::Mach, false)?;
    let n = pd.free.len();
    let shift = -1.0 + 1e-7;
    let a = &pd.dp - DMatrix::identity(n, n) * shift;
    let lu = a.lu();
    let mut v = nalgebra::DVector::from_element(n, 1.0);
    for _ in 0..4 {
        let w = lu.solve(&v).ok_or(OrbitError::Singular)?;
        v = &w / w.amax();
    }
    let eps = 1e-3;
    let mut w: BranchVector = [0.0; LEN];
    let mut guess = pd.start;
    for (j, &i) in pd.free.iter().enumerate() {
        w[i] = v[j];
        if i == super::variational::CLOCK {
            guess.tau_v = guess.tau_v.map(|t| t + eps * v[j]);
        } else {
            guess.y[i] += eps * v[j];
        }
    }
    let z = super::shoot::vector(&pd.start, pd.mach);
    let c = w.iter().zip(&z).map(|(a, b)| a * b).sum::<f64>() + eps * v.dot(&v);
    let twice = Solver { returns: 2 * solver.returns, ..*solver };
    let sol = correct(params_at, &guess, pd.mach, &twice, Constraint::Linear { w, c }, true)?;
    let half = return_map(&params_at(sol.mach)?, &sol.start, solver.section, solver.returns, &solver.flow)?;
    let gap = half.end.y.iter().zip(&sol.start.y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    if gap < 100.0 * solver.tol {
        return Err(OrbitError::Seed(format!(
            "the doubled orbit at M = {} is the period-{} orbit itself",
            sol.mach, solver.returns
        )));
    }
    Ok(sol)
}
