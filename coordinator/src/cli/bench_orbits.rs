//! `lbsweep bench --orbits`: the cost of periodic orbits (lbsweep::analysis::orbit)
//! against plain integration, measured in one process as ratios: one period of the
//! return map, the same period with the monodromy (the 16 × 17 variational matrix and
//! the saltations), one Newton solve from a perturbed start, and the Hopf branch from the
//! Hopf point to its grazing. Orbits: the Hopf orbit at M = 0.317 (no vortex) and the
//! upper stall orbit at M = 0.322 (two sheddings a period, more events).

use std::time::Instant;

use lbsweep::analysis::orbit::branch::{self, BranchOptions};
use lbsweep::analysis::orbit::flow::{monodromy, return_map};
use lbsweep::analysis::orbit::shoot::LEN;
use lbsweep::analysis::orbit::{Constraint, FlowOptions, Solution, Solver, correct, seed};
use lbsweep::analysis::section::Section;
use lbsweep::model::{ModelOptions, Params};

use super::Error;

fn internal(e: impl std::fmt::Display) -> Error {
    Error::Internal(e.to_string())
}

/// Best wall time of `repeat` calls of `f`, and its last value.
fn best<T>(repeat: usize, mut f: impl FnMut() -> Result<T, Error>) -> Result<(f64, T), Error> {
    let mut t = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let v = f()?;
        t = t.min(t0.elapsed().as_secs_f64());
        last = Some(v);
    }
    Ok((t, last.expect("repeat >= 1")))
}

/// The orbit at `mach` reached from rest at (α0, ξ0) after a transient.
fn orbit(opts: &ModelOptions, mach: f64, alpha0: f64, xi0: f64, solver: &Solver) -> Result<Solution, Error> {
    let params_at = |m: f64| Params::at_mach(m, opts);
    let p = params_at(mach).map_err(internal)?;
    let (y, tau) = seed::after_transient(&p, alpha0, xi0, 3000.0, &solver.flow).map_err(internal)?;
    seed::solve_from(&params_at, &y, tau, mach, solver, false).map_err(internal)
}

pub fn run(repeat: usize) -> Result<(), Error> {
    let opts = ModelOptions::default();
    let params_at = |m: f64| Params::at_mach(m, &opts);
    let solver = Solver::new(1, Section::ALPHA_MAXIMA);
    crate::outln!("periodic orbits at rtol {:e} (Phi in the error control at 10x), best of {repeat}:", solver.flow.tol.rtol);
    crate::outln!(
        "{:<26} {:>10} {:>10} {:>9} {:>10} {:>9} {:>12}",
        "orbit",
        "period_s",
        "plain_s",
        "steps",
        "tangent_s",
        "steps",
        "tangent/plain"
    );
    let mut ratios = Vec::new();
    for (name, mach, a0, x0) in [("Hopf orbit, M = 0.317", 0.317, 0.05, 0.0), ("upper stall orbit, M = 0.322", 0.322, 0.3, 0.1)] {
        let sol = orbit(&opts, mach, a0, x0, &solver)?;
        let p = params_at(mach).map_err(internal)?;
        let fo: FlowOptions = solver.flow;
        let (plain, pf) = best(repeat, || return_map(&p, &sol.start, solver.section, 1, &fo).map_err(internal))?;
        let (tangent, tf) = best(repeat, || monodromy(&p, &sol.start, solver.section, 1, &fo).map_err(internal))?;
        crate::outln!(
            "{:<26} {:>10.4} {:>10.6} {:>9} {:>10.6} {:>9} {:>11.1}x",
            name,
            sol.flow.period,
            plain,
            pf.stats.accepted,
            tangent,
            tf.stats.accepted,
            tangent / plain
        );
        ratios.push(tangent / plain);
        if mach == 0.322 {
            // One Newton solve from the orbit's point moved by 1e-3 in α.
            let mut guess = sol.start;
            guess.y[12] += 1e-3;
            let (newton, s) =
                best(repeat, || correct(&params_at, &guess, mach, &solver, Constraint::Mach, false).map_err(internal))?;
            crate::outln!(
                "newton solve from 1e-3 rad off: {} iterations in {:.4} s = {:.1} periods of plain integration",
                s.iterations,
                newton,
                newton / plain
            );
            crate::outln!("newton_solve_s = {newton:.6}");
        }
    }
    // The Hopf branch, from the Hopf point to its grazing of x9 = -CN1.
    let (branch_s, (points, end)) = best(repeat, || {
        let h = seed::hopf(&opts, &params_at, &solver, seed::HOPF_AMPLITUDE).map_err(internal)?;
        let mut towards = [0.0; LEN];
        towards[12] = 1.0;
        let first = branch::first(h.solution, &towards).map_err(internal)?;
        let b = branch::follow(
            &params_at,
            first,
            &solver,
            &BranchOptions { mach: (0.30, 0.324), ..BranchOptions::default() },
            |_| {},
        );
        Ok((b.points.len(), b.end.text()))
    })?;
    crate::outln!("hopf branch: {points} orbits in {branch_s:.3} s ({end})");
    crate::outln!("orbit_tangent_over_plain = {:.2}", ratios.iter().sum::<f64>() / ratios.len() as f64);
    crate::outln!("hopf_branch_s = {branch_s:.6}");
    Ok(())
}
