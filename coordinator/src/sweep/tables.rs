//! The sweep's Parquet tables, assembled from the plan and its task results (in run-id
//! order, so the files do not depend on which thread finished first): `runs`, `maxima`,
//! `poincare`, `basins`, `events`, `trajectories`. Schemas are documented in
//! `sweeps/README.md`. Every file carries the sweep TOML, the model fingerprint and the
//! lbsweep version in its key–value metadata.

use lbsweep::analysis::attractors::{assign_ids, attractor_type};
use lbsweep::model::params::model_fingerprint;
use lbsweep::model::{Guard, Switching};
use lbsweep::sweep::spec::Kind;
use lbsweep::sweep::{Plan, RunResult, RunSpec, StartSpec, SweepSpec, TaskResult};

use super::error::SweepError;
use crate::output::folder::OutputFolder;
use crate::output::table::{Column, Table};

/// The runs of a sweep joined with their specs, in run-id order, and their attractor ids.
pub struct Assembled<'a> {
    pub specs: Vec<&'a RunSpec>,
    pub results: Vec<&'a RunResult>,
    pub ids: Vec<Option<u64>>,
}

pub fn assemble<'a>(plan: &'a Plan, results: &'a [TaskResult], tol: f64) -> Assembled<'a> {
    let mut pairs: Vec<(&RunSpec, &RunResult)> = Vec::with_capacity(plan.runs);
    for t in &plan.tasks {
        let r = results.iter().find(|r| r.id == t.id).expect("every task has a result");
        pairs.extend(t.runs.iter().zip(&r.runs));
    }
    pairs.sort_by_key(|(s, _)| s.run_id);
    let specs: Vec<&RunSpec> = pairs.iter().map(|p| p.0).collect();
    let results: Vec<&RunResult> = pairs.iter().map(|p| p.1).collect();
    let mach: Vec<f64> = specs.iter().map(|s| s.mach).collect();
    let ids = assign_ids(&results, &mach, tol);
    Assembled { specs, results, ids }
}

fn with_meta(t: Table, spec: &SweepSpec, plan: &Plan) -> Table {
    t.meta("lbsweep_version", env!("CARGO_PKG_VERSION"))
        .meta("model_fingerprint", model_fingerprint(&spec.model))
        .meta("plan_fingerprint", plan.fingerprint())
        .meta("sweep_name", spec.name.clone())
        .meta("sweep_kind", spec.kind.name())
        .meta("sweep_toml", spec.source.clone())
}

fn states(t: &mut Table, rows: &[[f64; 16]]) {
    for i in 0..16 {
        t.push(format!("x{}", i + 1), Column::F64(rows.iter().map(|r| r[i]).collect()));
    }
}

/// Writes every table the spec asks for into `out` (each recorded in the folder's manifest
/// first), then removes tables an earlier run of lbsweep left there that this sweep does
/// not write. Returns the table names written.
pub fn write(out: &OutputFolder, spec: &SweepSpec, plan: &Plan, a: &Assembled) -> Result<Vec<String>, SweepError> {
    let mut written = Vec::new();
    let mut put = |name: &str, t: Table| -> Result<(), SweepError> {
        let path = out.claim(&format!("{name}.parquet"))?;
        with_meta(t, spec, plan).write(&path).map_err(SweepError::internal)?;
        written.push(name.to_string());
        Ok(())
    };
    put("runs", runs_table(spec, a))?;
    let tabs = spec.output.tables;
    if tabs.maxima {
        put("maxima", maxima_table(a))?;
    }
    if tabs.poincare {
        put("poincare", poincare_table(a))?;
    }
    if tabs.basins
        && let Kind::Basins { x, y, .. } = &spec.kind
    {
        put("basins", basins_table(a, x.component.name(), y.component.name(), &x.values, &y.values))?;
    }
    if tabs.events {
        put("events", events_table(a))?;
    }
    if a.results.iter().any(|r| !r.trajectory.is_empty()) {
        put("trajectories", trajectories_table(a))?;
    }
    out.retire_tables(&written.iter().map(|n| format!("{n}.parquet")).collect::<Vec<_>>())?;
    Ok(written)
}

fn runs_table(spec: &SweepSpec, a: &Assembled) -> Table {
    let (s, r) = (&a.specs, &a.results);
    let seed = |x: &RunSpec| match &x.start {
        StartSpec::Seed(s) | StartSpec::Continue(s) => *s,
    };
    let f = |g: &dyn Fn(usize) -> f64| Column::F64((0..s.len()).map(g).collect());
    let of = |g: &dyn Fn(usize) -> Option<f64>| Column::OptF64((0..s.len()).map(g).collect());
    let u = |g: &dyn Fn(usize) -> u64| Column::U64((0..s.len()).map(g).collect());
    let ou = |g: &dyn Fn(usize) -> Option<u64>| Column::OptU64((0..s.len()).map(g).collect());
    let st = |g: &dyn Fn(usize) -> String| Column::Str((0..s.len()).map(g).collect());
    let per_cycle = |n: u64, i: usize| if r[i].cycles() > 0 { Some(n as f64 / r[i].cycles() as f64) } else { None };
    let mut t = Table::new()
        .column("run_id", u(&|i| s[i].run_id))
        .column("mach", f(&|i| s[i].mach))
        .column("label", st(&|i| s[i].meta.label.clone().unwrap_or_default()))
        .column("seed", ou(&|i| s[i].meta.seed.map(u64::from)))
        .column("direction", st(&|i| s[i].meta.direction.clone().unwrap_or_default()))
        .column("grid_i", ou(&|i| s[i].meta.grid.map(|g| g.0 as u64)))
        .column("grid_j", ou(&|i| s[i].meta.grid.map(|g| g.1 as u64)))
        .column("start", st(&|i| if r[i].continued { "continued".into() } else { "seed".into() }))
        .column("alpha0", f(&|i| seed(s[i]).alpha0))
        .column("alpha_dot0", f(&|i| seed(s[i]).alpha_dot0))
        .column("xi0", f(&|i| seed(s[i]).xi0))
        .column("xi_dot0", f(&|i| seed(s[i]).xi_dot0))
        .column("aero", st(&|_| format!("{:?}", spec.run.aero).to_lowercase()))
        .column(
            "formulation",
            st(&|i| match s[i].settings.switching {
                Switching::Events => "events".into(),
                Switching::FromState => "plain".into(),
            }),
        )
        .column("rtol", f(&|i| s[i].settings.rtol))
        .column("atol", f(&|i| s[i].settings.atol))
        .column("transient", f(&|i| s[i].transient))
        .column("record", f(&|i| s[i].record))
        .column("class", st(&|i| r[i].class.name()))
        .column("attractor_id", ou(&|i| a.ids[i]))
        .column("attractor_type", st(&|i| attractor_type(r[i])))
        .column(
            "period_k",
            ou(&|i| match r[i].class {
                lbsweep::sweep::Class::Periodic(k) => Some(k as u64),
                _ => None,
            }),
        )
        .column("period_s", of(&|i| r[i].period_s))
        .column("amplitude_deg", of(&|i| finite(0.5 * (r[i].alpha_max - r[i].alpha_min).to_degrees())))
        .column("alpha_max_deg", of(&|i| finite(r[i].alpha_max.to_degrees())))
        .column("alpha_min_deg", of(&|i| finite(r[i].alpha_min.to_degrees())))
        .column("cycles", u(&|i| r[i].cycles() as u64))
        .column("x9_crossings", u(&|i| r[i].x9_crossings))
        .column("x10_crossings", u(&|i| r[i].x10_crossings))
        .column("x9_crossings_per_cycle", of(&|i| per_cycle(r[i].x9_crossings, i)))
        .column("x10_crossings_per_cycle", of(&|i| per_cycle(r[i].x10_crossings, i)))
        .column("lyapunov", of(&|i| r[i].lyapunov))
        .column("lyapunov_rhs_evals", u(&|i| r[i].lyapunov_rhs_evals))
        .column("linear_margin", of(&|i| r[i].linear_margin))
        .column("steps", u(&|i| r[i].stats.accepted))
        .column("rejected", u(&|i| r[i].stats.rejected))
        .column("rhs_evals", u(&|i| r[i].stats.rhs_evals))
        .column("events", u(&|i| r[i].stats.events))
        .column("s_end", f(&|i| r[i].s_end))
        .column("wall_time_s", f(&|i| r[i].wall_s))
        .column("status", st(&|i| r[i].status.text()));
    if let Kind::List { reference, cost_base, .. } = &spec.kind {
        let find = |l: &Option<String>| l.as_ref().and_then(|l| s.iter().position(|x| x.meta.label.as_deref() == Some(l)));
        let (rf, cb) = (find(reference), find(cost_base));
        // A run without a final state (failed) has no error; `distance` would skip NaNs.
        let error = |i: usize, j: usize| {
            let known = |y: &[f64; 16]| y.iter().all(|v| v.is_finite());
            (known(&r[i].final_state) && known(&r[j].final_state))
                .then(|| lbsweep::analysis::classify::distance(&r[i].final_state, &r[j].final_state))
        };
        t.push("error_vs_reference", of(&|i| rf.and_then(|j| error(i, j))));
        t.push("cost_ratio", of(&|i| cb.and_then(|j| finite(r[i].wall_s / r[j].wall_s))));
        t.push("rhs_ratio", of(&|i| cb.and_then(|j| finite(r[i].stats.rhs_evals as f64 / r[j].stats.rhs_evals as f64))));
    }
    // The final state: null for runs that have none (failed at a step collapse).
    for k in 0..16 {
        t.push(format!("x{}", k + 1), of(&|i| finite(r[i].final_state[k])));
    }
    t
}

/// A float column value, or null where the run has none: NaN (and ±∞) never reach the
/// runs table, so `IS NULL` finds every missing value.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn maxima_table(a: &Assembled) -> Table {
    let (mut id, mut m, mut s, mut al, mut att) = (vec![], vec![], vec![], vec![], vec![]);
    for (i, r) in a.results.iter().enumerate() {
        for (sv, av) in &r.maxima {
            id.push(r.run_id);
            m.push(a.specs[i].mach);
            s.push(*sv);
            al.push(av.to_degrees());
            att.push(a.ids[i]);
        }
    }
    Table::new()
        .column("run_id", Column::U64(id))
        .column("mach", Column::F64(m))
        .column("s", Column::F64(s))
        .column("alpha_deg", Column::F64(al))
        .column("attractor_id", Column::OptU64(att))
}

fn poincare_table(a: &Assembled) -> Table {
    let (mut id, mut m, mut s, mut x) = (vec![], vec![], vec![], vec![]);
    for (i, r) in a.results.iter().enumerate() {
        for (sv, y) in &r.section {
            id.push(r.run_id);
            m.push(a.specs[i].mach);
            s.push(*sv);
            x.push(*y);
        }
    }
    let mut t = Table::new().column("run_id", Column::U64(id)).column("mach", Column::F64(m)).column("s", Column::F64(s));
    states(&mut t, &x);
    t
}

fn basins_table(a: &Assembled, xn: &str, yn: &str, xv: &[f64], yv: &[f64]) -> Table {
    let g: Vec<(u32, u32)> = a.specs.iter().map(|s| s.meta.grid.expect("basin runs have grid indices")).collect();
    Table::new()
        .column("i", Column::U64(g.iter().map(|p| p.0 as u64).collect()))
        .column("j", Column::U64(g.iter().map(|p| p.1 as u64).collect()))
        .column(xn, Column::F64(g.iter().map(|p| xv[p.0 as usize]).collect()))
        .column(yn, Column::F64(g.iter().map(|p| yv[p.1 as usize]).collect()))
        .column("run_id", Column::U64(a.specs.iter().map(|s| s.run_id).collect()))
        .column("class", Column::Str(a.results.iter().map(|r| r.class.name()).collect()))
        .column("attractor_id", Column::OptU64(a.ids.clone()))
        .column("attractor_type", Column::Str(a.results.iter().map(|r| attractor_type(r)).collect()))
}

fn events_table(a: &Assembled) -> Table {
    let (mut id, mut s, mut g, mut d) = (vec![], vec![], vec![], vec![]);
    for r in &a.results {
        for (sv, k, up) in &r.events {
            id.push(r.run_id);
            s.push(*sv);
            g.push(Guard::from_index(*k as usize).name().to_string());
            d.push(if *up { "up" } else { "down" }.to_string());
        }
    }
    Table::new()
        .column("run_id", Column::U64(id))
        .column("s", Column::F64(s))
        .column("guard", Column::Str(g))
        .column("direction", Column::Str(d))
}

fn trajectories_table(a: &Assembled) -> Table {
    let (mut id, mut s, mut x) = (vec![], vec![], vec![]);
    for r in &a.results {
        for (sv, y) in &r.trajectory {
            id.push(r.run_id);
            s.push(*sv);
            x.push(*y);
        }
    }
    let mut t = Table::new().column("run_id", Column::U64(id)).column("s", Column::F64(s));
    states(&mut t, &x);
    t
}
