//! `lbsweep orbit`: one periodic orbit at one Mach number, solved by shooting
//! (lbsweep::analysis::orbit), printed: period, Floquet multipliers and stability,
//! crossings and grazing margins, the point on the section. The orbit comes from the
//! Hopf point (followed up its branch), a run of a sweep folder, a brute-force transient
//! from an initial condition, or a given state.

use std::path::PathBuf;

use clap::Args;
use lbsweep::analysis::margins::Surface;
use lbsweep::analysis::orbit::branch::{BranchOptions, to_mach};
use lbsweep::analysis::orbit::{
    Constraint, FLOW_TOLERANCES, FlowOptions, Orbit, Solution, Solver, correct, flow_tolerances_problem, seed,
};
use lbsweep::analysis::section::Section;
use lbsweep::model::Params;
use lbsweep::ode::Tolerances;
use lbsweep::sweep::orbits::{returns_problem, state_problem, tau_v_problem};
use lbsweep::sweep::spec::{RunKey, RunRef};

use super::Error;
use super::args::ModelArgs;

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  lbsweep orbit --mach 0.317 --seed hopf\n  lbsweep orbit --mach 0.322 --alpha0 0.3 --xi0 0.1\n  \
                  lbsweep orbit --mach 0.3265 --sweep out/fig2a-extended --run-id 1141\n\
                  The section is alpha' = 0 falling (alpha maxima). A period-k orbit needs --returns k (a run seed \
                  takes its period_k). Sweeps of orbits continued in Mach are [orbits] sweep files (sweeps/README.md)."
)]
pub struct OrbitArgs {
    /// Mach number of the orbit (0.30 to 0.80, Table 1) [D2].
    #[arg(long, allow_negative_numbers = true)]
    pub mach: f64,
    /// `hopf`: the orbit of the Hopf branch, followed from the Hopf point to --mach.
    #[arg(long, value_name = "hopf")]
    pub seed: Option<String>,
    /// A sweep output folder whose run (--run-id or --label) ended on the orbit; the
    /// branch is followed from the run's Mach number to --mach.
    #[arg(long, value_name = "DIR")]
    pub sweep: Option<PathBuf>,
    /// The run of --sweep, by its run_id.
    #[arg(long, value_name = "N", requires = "sweep")]
    pub run_id: Option<u64>,
    /// The run of --sweep, by its label.
    #[arg(long, value_name = "LABEL", requires = "sweep")]
    pub label: Option<String>,
    /// Start from rest at this pitch (rad) and integrate --transient before solving.
    #[arg(long, allow_negative_numbers = true, requires = "xi0")]
    pub alpha0: Option<f64>,
    /// Initial plunge ξ0 (with --alpha0).
    #[arg(long, allow_negative_numbers = true, requires = "alpha0")]
    pub xi0: Option<f64>,
    /// Transient before the first guess (s), for --alpha0 (at most 1e7).
    #[arg(long, default_value_t = 3000.0)]
    pub transient: f64,
    /// A state x1,...,x16 to start from (carried onto the section first).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub state: Option<Vec<f64>>,
    /// The vortex clock τ_v of --state, s >= 0 (default: none shed yet) [D8].
    #[arg(long, allow_negative_numbers = true)]
    pub tau_v: Option<f64>,
    /// Returns to the section per period (a period-k orbit), 1 to 64. An orbit that
    /// closes after fewer (a divisor) is reported at its least period.
    #[arg(long)]
    pub returns: Option<usize>,
    /// Relative tolerance of the flows (the monodromy needs a tight one).
    #[arg(long, default_value_t = FLOW_TOLERANCES.rtol)]
    pub rtol: f64,
    /// Absolute tolerance of the flows.
    #[arg(long, default_value_t = FLOW_TOLERANCES.atol)]
    pub atol: f64,
    #[command(flatten)]
    pub model: ModelArgs,
}

pub fn run(a: OrbitArgs) -> Result<(), Error> {
    let opts = a.model.options()?;
    Params::at_mach(a.mach, &opts).map_err(Error::input)?;
    let tol = Tolerances::new(a.rtol, a.atol);
    if let Some((_, why)) = flow_tolerances_problem(tol) {
        return Err(Error::Input(format!("--rtol {} --atol {}: {why}", a.rtol, a.atol)));
    }
    check_caps(&a)?;
    let params_at = |m: f64| Params::at_mach(m, &opts);
    let given = [a.seed.is_some(), a.sweep.is_some(), a.alpha0.is_some(), a.state.is_some()].iter().filter(|b| **b).count();
    if given != 1 {
        return Err(Error::Input(
            "give exactly one start: --seed hopf, --sweep DIR --run-id N, --alpha0 A --xi0 X, or --state".into(),
        ));
    }
    let solver_for = |k: usize| {
        let mut s = Solver::new(k, Section::ALPHA_MAXIMA);
        s.flow = FlowOptions { tol, ..FlowOptions::default() };
        s
    };
    let branch = BranchOptions::default();
    let input = |e: lbsweep::analysis::orbit::OrbitError| Error::Input(e.to_string());
    let (sol, from): (Solution, String) = if let Some(s) = &a.seed {
        if s != "hopf" {
            return Err(Error::Input(format!("--seed {s}: the only named seed is hopf")));
        }
        let solver = solver_for(a.returns.unwrap_or(1));
        let h = seed::hopf(&opts, &params_at, &solver, seed::HOPF_AMPLITUDE).map_err(input)?;
        let from = format!("the Hopf point M_H = {:.8} (frequency {:.6})", h.mach_hopf, h.frequency);
        (to_mach(&params_at, h.solution, a.mach, &solver, &branch).map_err(input)?, from)
    } else if let Some(dir) = &a.sweep {
        let run = match (&a.run_id, &a.label) {
            (Some(n), None) => RunKey::Id(*n),
            (None, Some(l)) => RunKey::Label(l.clone()),
            _ => return Err(Error::Input("--sweep needs exactly one of --run-id or --label".into())),
        };
        let found = crate::tables::base::resolve_seed(&RunRef { sweep: dir.display().to_string(), run }).map_err(Error::Input)?;
        let k = a.returns.or(found.period_k.map(|k| k as usize)).unwrap_or(1);
        let solver = solver_for(k);
        let first = seed::solve_from(&params_at, &found.run.state, found.run.tau_v, found.mach, &solver, true).map_err(input)?;
        (to_mach(&params_at, first, a.mach, &solver, &branch).map_err(input)?, found.run.source)
    } else {
        let solver = solver_for(a.returns.unwrap_or(1));
        let p = params_at(a.mach).map_err(Error::input)?;
        let (y, tau, from) = match (&a.state, a.alpha0, a.xi0) {
            (Some(v), _, _) => {
                let y: [f64; 16] = v.as_slice().try_into().map_err(|_| Error::Input("--state takes 16 numbers".into()))?;
                (y, a.tau_v, "the given state".to_string())
            }
            (None, Some(alpha), Some(xi)) => {
                let (y, tau) = seed::after_transient(&p, alpha, xi, a.transient, &solver.flow).map_err(input)?;
                (y, tau, format!("a transient of {} s from alpha0 = {alpha}, xi0 = {xi}", a.transient))
            }
            _ => unreachable!("one start is given"),
        };
        (seed::solve_from(&params_at, &y, tau, a.mach, &solver, false).map_err(input)?, from)
    };
    let asked = sol.flow.returns;
    let j = seed::least_returns(&params_at(sol.mach).map_err(Error::input)?, &sol, &solver_for(asked)).map_err(input)?;
    let sol = if j < asked {
        crate::outln!(
            "note: --returns {asked} was asked for, but this orbit closes after {j} return{}: it is the period-{j} orbit, solved as such",
            if j == 1 { "" } else { "s" }
        );
        correct(&params_at, &sol.start, sol.mach, &solver_for(j), Constraint::Mach, false).map_err(input)?
    } else {
        sol
    };
    print(&Orbit::of(&sol), &sol, &from);
    Ok(())
}

/// The caps an `[orbits]` sweep file has, for the options that mean the same.
fn check_caps(a: &OrbitArgs) -> Result<(), Error> {
    if let Some(why) = lbsweep::sweep::limits::transient_problem(a.transient) {
        return Err(Error::Input(format!("--transient {why}")));
    }
    if let Some(why) = a.returns.and_then(returns_problem) {
        return Err(Error::Input(format!("--returns: {why}")));
    }
    if let Some(why) = a.tau_v.and_then(tau_v_problem) {
        return Err(Error::Input(format!("--tau-v: {why}")));
    }
    if let Some(v) = &a.state {
        let y: [f64; 16] = v.as_slice().try_into().map_err(|_| Error::Input("--state takes 16 numbers".into()))?;
        if let Some(why) = state_problem(&y) {
            return Err(Error::Input(format!("--state {why}")));
        }
    }
    Ok(())
}

fn print(o: &Orbit, sol: &Solution, from: &str) {
    crate::outln!("orbit at M = {} from {from}", o.mach);
    crate::outln!(
        "period {:.10} s ({} return{} to the section alpha' = 0 falling); Newton {} iterations, residual {:.1e}",
        o.period_s,
        o.returns,
        if o.returns == 1 { "" } else { "s" },
        o.newton_iterations,
        o.residual
    );
    crate::outln!(
        "alpha max {:.6} deg, min {:.6} deg; per period: {} crossings of x9 = +-CN1, {} of x10 = 0.7, {} sheddings",
        o.alpha_max_deg,
        o.alpha_min_deg,
        o.x9_crossings,
        o.x10_crossings,
        o.sheddings
    );
    let at: Vec<String> = o.section_alpha_deg.iter().map(|a| format!("{a:.6}")).collect();
    crate::outln!("alpha at the returns to the section (deg): {}", at.join(", "));
    crate::outln!(
        "stable: {} (largest nontrivial |multiplier| {:.8})",
        if o.stable { "yes" } else { "no" },
        o.max_abs_multiplier
    );
    crate::outln!("Floquet multipliers, the trivial one first (|mu_trivial - 1| = {:.1e}):", (o.multipliers[0] - 1.0).norm());
    for z in &o.multipliers {
        crate::outln!("  {:+.10e} {:+.10e}i   |mu| = {:.8}", z.re, z.im, z.norm());
    }
    let margins: Vec<String> = Surface::ALL.iter().map(|s| format!("{} {:+.6e}", s.name(), o.margin(*s))).collect();
    crate::outln!("grazing margins (positive: not crossed): {}", margins.join(", "));
    let x: Vec<String> = o.point.y.iter().map(|v| format!("{v:.12e}")).collect();
    crate::outln!("section point x1..x16: {}", x.join(","));
    crate::outln!("tau_v at the section: {}", o.point.tau_v.map_or("none (no vortex shed)".into(), |t| format!("{t:.10}")));
    crate::outln!(
        "cost of the last Newton flow: {} augmented RHS evaluations (x35 model RHS), {} steps",
        sol.flow.stats.rhs_evals,
        sol.flow.stats.accepted
    );
}
