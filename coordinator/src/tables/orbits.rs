//! The tables of an `[orbits]` sweep: `orbits.parquet`, one row per continuation point
//! (the orbit, its Floquet multipliers, crossings, grazing margins, the Newton solve and
//! its point on the section), and `bifurcations.parquet`, one row per located point.
//! Branch ids are numbered from 0 in seed order, then in the order each seed's branches
//! were followed (lbsweep::sweep::orbits_run): the same on any number of threads.

use lbsweep::analysis::margins::Surface;
use lbsweep::analysis::orbit::Orbit;
use lbsweep::sweep::Plan;
use lbsweep::sweep::orbits::OrbitsSpec;
use lbsweep::sweep::orbits_run::BranchRecord;

use crate::output::table::{Column, Table};

/// The key–value metadata of both tables.
pub fn metadata(spec: &OrbitsSpec, plan: &Plan) -> Vec<(String, String)> {
    [
        ("lbsweep_version", env!("CARGO_PKG_VERSION").to_string()),
        ("model_fingerprint", lbsweep::model::params::parameters_fingerprint(&spec.model)),
        ("plan_fingerprint", plan.fingerprint()),
        ("sweep_name", spec.name.clone()),
        ("sweep_kind", "orbits".to_string()),
        ("sweep_toml", spec.source.clone()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// One row per orbit of every branch, `branches[b]` having branch id `b`.
pub fn orbits_table(spec: &OrbitsSpec, branches: &[BranchRecord]) -> Table {
    let rows: Vec<(usize, usize, &BranchRecord, &Orbit)> =
        branches.iter().enumerate().flat_map(|(b, r)| r.orbits.iter().enumerate().map(move |(i, o)| (b, i, r, o))).collect();
    let f = |g: &dyn Fn(&Orbit) -> f64| Column::F64(rows.iter().map(|r| g(r.3)).collect());
    let of = |g: &dyn Fn(&Orbit) -> Option<f64>| Column::OptF64(rows.iter().map(|r| g(r.3)).collect());
    let u = |g: &dyn Fn(&Orbit) -> u64| Column::U64(rows.iter().map(|r| g(r.3)).collect());
    let mut t = Table::new()
        .column("branch_id", Column::U64(rows.iter().map(|r| r.0 as u64).collect()))
        .column("point", Column::U64(rows.iter().map(|r| r.1 as u64).collect()))
        .column("seed", Column::U64(rows.iter().map(|r| r.2.seed as u64).collect()))
        .column("seed_source", Column::Str(rows.iter().map(|r| spec.seeds[r.2.seed].source.clone()).collect()))
        .column("direction", Column::Str(rows.iter().map(|r| direction(r.2.direction).into()).collect()))
        .column("parent_branch", Column::OptU64(rows.iter().map(|r| r.2.parent.map(|p| parent_id(branches, r.0, p))).collect()))
        .column("returns", u(&|o| o.returns as u64))
        .column("mach", f(&|o| o.mach))
        .column("period_s", f(&|o| o.period_s))
        .column("alpha_max_deg", f(&|o| o.alpha_max_deg))
        .column("alpha_min_deg", f(&|o| o.alpha_min_deg))
        .column("section_alpha_deg", Column::ListF64(rows.iter().map(|r| r.3.section_alpha_deg.clone()).collect()))
        .column("stable", Column::Bool(rows.iter().map(|r| r.3.stable).collect()))
        .column("multipliers_re", Column::ListF64(rows.iter().map(|r| r.3.multipliers.iter().map(|z| z.re).collect()).collect()))
        .column("multipliers_im", Column::ListF64(rows.iter().map(|r| r.3.multipliers.iter().map(|z| z.im).collect()).collect()))
        .column("trivial_multiplier_error", f(&|o| (o.multipliers[0] - 1.0).norm()))
        .column("max_abs_multiplier", f(&|o| o.max_abs_multiplier))
        .column("x9_crossings", u(&|o| o.x9_crossings as u64))
        .column("x10_crossings", u(&|o| o.x10_crossings as u64))
        .column("sheddings", u(&|o| o.sheddings as u64))
        .column("grazing_margin_x9", of(&|o| o.grazing_margin_x9()))
        .column("grazing_margin_x10", of(&|o| o.grazing_margin_x10()));
    for s in Surface::ALL {
        t.push(s.column(), f(&|o| o.margin(s)));
    }
    let mut t = t
        .column("newton_iterations", u(&|o| o.newton_iterations as u64))
        .column("residual", f(&|o| o.residual))
        .column("branch_end", Column::Str(rows.iter().map(|r| r.2.end.clone()).collect()));
    for i in 0..16 {
        t.push(format!("x{}", i + 1), f(&|o| o.point.y[i]));
    }
    t.push("tau_v", of(&|o| o.point.tau_v));
    t
}

/// One row per located bifurcation.
pub fn bifurcations_table(branches: &[BranchRecord]) -> Table {
    let rows: Vec<(usize, &lbsweep::analysis::orbit::locate::Bifurcation)> =
        branches.iter().enumerate().flat_map(|(b, r)| r.bifurcations.iter().map(move |x| (b, x))).collect();
    let mut t = Table::new()
        .column("branch_id", Column::U64(rows.iter().map(|r| r.0 as u64).collect()))
        .column("returns", Column::U64(rows.iter().map(|r| branches[r.0].returns as u64).collect()))
        .column("kind", Column::Str(rows.iter().map(|r| r.1.kind.name().to_string()).collect()))
        .column("detail", Column::Str(rows.iter().map(|r| r.1.detail.clone()).collect()))
        .column("mach", Column::F64(rows.iter().map(|r| r.1.mach).collect()))
        .column("mach_error", Column::F64(rows.iter().map(|r| r.1.mach_error).collect()))
        .column("period_s", Column::F64(rows.iter().map(|r| r.1.period_s).collect()))
        .column("multiplier_re", Column::OptF64(rows.iter().map(|r| r.1.multiplier.map(|z| z.re)).collect()))
        .column("multiplier_im", Column::OptF64(rows.iter().map(|r| r.1.multiplier.map(|z| z.im)).collect()))
        .column("location_steps", Column::U64(rows.iter().map(|r| r.1.iterations as u64).collect()))
        .column("test_value", Column::F64(rows.iter().map(|r| r.1.test_value).collect()))
        .column("margin_extrapolated", Column::Bool(rows.iter().map(|r| r.1.extrapolated).collect()));
    for i in 0..16 {
        t.push(format!("x{}", i + 1), Column::F64(rows.iter().map(|r| r.1.point.y[i]).collect()));
    }
    t.push("tau_v", Column::OptF64(rows.iter().map(|r| r.1.point.tau_v).collect()));
    t
}

fn direction(d: f64) -> &'static str {
    if d > 0.0 { "up" } else { "down" }
}

/// The branch id of the parent of branch `b`: the `p`-th branch of its unit (seed and
/// direction).
pub fn parent_id(branches: &[BranchRecord], b: usize, p: usize) -> u64 {
    let (seed, dir) = (branches[b].seed, branches[b].direction);
    let first = branches
        .iter()
        .position(|r| r.seed == seed && r.direction == dir && r.parent.is_none())
        .expect("the unit's first branch");
    (first + p) as u64
}
