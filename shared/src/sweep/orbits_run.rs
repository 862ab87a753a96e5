//! Computing an `[orbits]` sweep ([`super::orbits`]): each seed gives its first orbit and
//! the branches continued from it — up its amplitude from the Hopf point, or up and down
//! in Mach from a state — and, with `branch_switch`, the period-doubled branch born at
//! every period doubling located on them (to [`MAX_DOUBLINGS`] levels). A seed and one
//! direction is one independent unit of work ([`units`]): the coordinator runs units in
//! parallel; the branches of one unit follow each other, in a fixed order, so the tables
//! do not depend on threads.

use std::time::Instant;

use super::orbits::{OrbitSeed, OrbitsSpec, Start};
use crate::analysis::orbit::branch::{self, BranchOptions, BranchPoint};
use crate::analysis::orbit::flow::FlowOptions;
use crate::analysis::orbit::locate::Kind;
pub use crate::analysis::orbit::record::BranchRecord;
use crate::analysis::orbit::shoot::{BranchVector, LEN, MACH, ParamsAt, Solution};
use crate::analysis::orbit::{Orbit, OrbitError, Solver, seed};
use crate::model::Params;

/// Period-doubled branches are followed from a branch, from those, and so on, this deep.
pub const MAX_DOUBLINGS: usize = 3;

impl OrbitsSpec {
    /// The sweep as its tasks carry it: what computes, without the name, description and
    /// file text (which only describe).
    pub fn computed(&self) -> OrbitsSpec {
        OrbitsSpec { name: String::new(), description: String::new(), source: String::new(), plots: false, ..self.clone() }
    }

    pub fn solver(&self, returns: usize) -> Solver {
        let mut s = Solver::new(returns, self.section);
        s.flow = FlowOptions { tol: self.tol, ..FlowOptions::default() };
        s
    }

    fn branch_options(&self) -> BranchOptions {
        BranchOptions {
            mach: self.mach,
            ds: self.step,
            ds_max: self.max_step,
            max_points: self.max_points,
            ..BranchOptions::default()
        }
    }
}

/// The first orbit of a seed, solved at the seed's Mach number, with ∂P/∂M.
pub fn first_orbit(spec: &OrbitsSpec, params_at: ParamsAt, s: &OrbitSeed) -> Result<Solution, OrbitError> {
    let solver = spec.solver(s.returns);
    match &s.start {
        Start::Hopf => Ok(seed::hopf(&spec.model, params_at, &solver, seed::HOPF_AMPLITUDE)?.solution),
        Start::State { y, tau_v, mach } => seed::solve_from(params_at, y, *tau_v, *mach, &solver, true),
    }
}

/// The first orbit at its least period: a seed asked for k returns whose orbit closes
/// after j, a divisor of k, is followed as the period-j orbit it is (its branch record
/// says j returns, and the summary tells the difference), never reported as period k.
fn at_least_period(spec: &OrbitsSpec, params_at: ParamsAt, s: &OrbitSeed, first: Solution) -> Result<Solution, OrbitError> {
    let j = seed::least_returns(&params_at(first.mach)?, &first, &spec.solver(s.returns))?;
    if j == first.flow.returns {
        return Ok(first);
    }
    seed::solve_from(params_at, &first.start.y, first.start.tau_v, first.mach, &spec.solver(j), true)
}

/// The independent units of work of a sweep: (seed, direction), in table order.
pub fn units(spec: &OrbitsSpec) -> Vec<(usize, f64)> {
    spec.seeds.iter().enumerate().flat_map(|(i, s)| s.directions.iter().map(move |d| (i, *d))).collect()
}

/// The work of one task of an `[orbits]` sweep: seed `seed` of `spec`, continued in
/// `direction` ([`run_seed`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrbitUnit {
    /// The sweep as it computes ([`OrbitsSpec::computed`]).
    pub spec: OrbitsSpec,
    pub seed: usize,
    pub direction: f64,
}

impl OrbitUnit {
    /// Its branches; `progress` hears of every orbit.
    pub fn run(&self, progress: &(dyn Fn(&Orbit) + Sync)) -> Vec<BranchRecord> {
        run_seed(&self.spec, self.seed, self.direction, progress)
    }
}

/// A branch still to follow: its first orbit, the way to head, its returns per period,
/// the branch of the unit it was born on, and how many doublings deep it is.
struct Pending {
    first: Solution,
    towards: BranchVector,
    returns: usize,
    parent: Option<usize>,
    depth: usize,
}

/// The branch of seed `index` in `direction` and the period-doubled branches born on it;
/// `progress` hears of every orbit computed on them. (The seed's first orbit is solved
/// by each of its directions: one solve, against the parallelism of two branches.)
pub fn run_seed(spec: &OrbitsSpec, index: usize, direction: f64, progress: &(dyn Fn(&Orbit) + Sync)) -> Vec<BranchRecord> {
    let params_at = |m: f64| Params::at_mach(m, &spec.model);
    let s = &spec.seeds[index];
    let record = |returns, parent, t: Instant, orbits, bifurcations, end: String, failed| BranchRecord {
        seed: index,
        returns,
        direction,
        parent,
        orbits,
        bifurcations,
        end,
        failed,
        wall_s: t.elapsed().as_secs_f64(),
    };
    let t0 = Instant::now();
    let first = match first_orbit(spec, &params_at, s).and_then(|f| at_least_period(spec, &params_at, s, f)) {
        Ok(f) => f,
        Err(e) => {
            let why = Some(format!("{}: {e}", s.source));
            return vec![record(s.returns, None, t0, Vec::new(), Vec::new(), "no first orbit".into(), why)];
        }
    };
    let mut towards = [0.0; LEN];
    towards[if matches!(s.start, Start::Hopf) { 12 } else { MACH }] = direction;
    // First in, first out: branches in the order they were found (the tables' order).
    let returns = first.flow.returns;
    let mut todo = std::collections::VecDeque::from([Pending { first, towards, returns, parent: None, depth: 0 }]);
    let mut out = Vec::new();
    while let Some(p) = todo.pop_front() {
        let t = Instant::now();
        let solver = spec.solver(p.returns);
        let start = match branch::first(p.first, &p.towards) {
            Ok(b) => b,
            Err(e) => {
                out.push(record(
                    p.returns,
                    p.parent,
                    t,
                    Vec::new(),
                    Vec::new(),
                    "no tangent at the first orbit".into(),
                    Some(e.to_string()),
                ));
                continue;
            }
        };
        let b = branch::follow(&params_at, start, &solver, &spec.branch_options(), |q: &BranchPoint| progress(&q.orbit));
        let me = out.len();
        if spec.branch_switch && p.depth < MAX_DOUBLINGS && 2 * p.returns <= super::orbits::MAX_RETURNS {
            for bif in b.bifurcations.iter().filter(|b| b.kind == Kind::PeriodDoubling) {
                // A failed switch leaves the doubled branch out; the point stays reported.
                if let Ok(d) = seed::doubled(&params_at, &bif.point, bif.mach, &solver) {
                    // Head away from the flip point, along the doubled orbit's offset.
                    let towards = std::array::from_fn(|i| if i < 16 { d.start.y[i] - bif.point.y[i] } else { 0.0 });
                    todo.push_back(Pending { first: d, towards, returns: 2 * p.returns, parent: Some(me), depth: p.depth + 1 });
                }
            }
        }
        let orbits = b.points.iter().map(|q| q.orbit.clone()).collect();
        out.push(record(p.returns, p.parent, t, orbits, b.bifurcations, b.end.text(), None));
    }
    out
}
