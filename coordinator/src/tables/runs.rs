//! The sweep's Parquet tables, assembled from the plan and its task results in run-id
//! order (so the files do not depend on which thread or worker finished first): `runs`,
//! `maxima`, `poincare`, `basins`, `map`, `events`, `trajectories`. They are streamed: the
//! results are fed in pieces of consecutive tasks ([`Tables::append`]), each piece one
//! row group of every table, so memory holds one piece, never the sweep. Schemas are
//! documented in `sweeps/README.md`. Every file carries the sweep TOML, the model
//! fingerprint and the lbsweep version in its key–value metadata.

use lbsweep::analysis::attractors::attractor_type;
use lbsweep::model::Parameter;
use lbsweep::model::params::parameters_fingerprint;
use lbsweep::model::{Guard, Switching};
use lbsweep::sweep::spec::{Kind, Seed};
use lbsweep::sweep::{Plan, PlannedStart, SweepSpec};

use super::assembled::Assembled;
use super::map;
use super::margins::margin_columns;
use super::points;
use crate::error::Error;
use crate::output::folder::OutputFolder;
use crate::output::names;
use crate::output::table::{Column, Table, TableWriter, finite};

/// The key–value metadata every table of the sweep carries.
pub fn metadata(spec: &SweepSpec, plan: &Plan) -> Vec<(String, String)> {
    // A sweep whose axis is not Mach names it (the column the figures draw against).
    let axis = spec.kind.axis_parameter();
    let axis = (axis != Parameter::Mach).then(|| ("sweep_axis", axis.name().to_string()));
    [
        ("lbsweep_version", env!("CARGO_PKG_VERSION").to_string()),
        ("model_fingerprint", parameters_fingerprint(&spec.model)),
        ("plan_fingerprint", plan.fingerprint()),
        ("sweep_name", spec.name.clone()),
        ("sweep_kind", spec.kind.name().to_string()),
        ("sweep_toml", spec.source.clone()),
    ]
    .into_iter()
    .chain(axis)
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// The columns every per-run and per-point table begins with, for the run of each row
/// (`of`: indices into the piece's runs): `run_id`, `mach`, and one column per parameter
/// other than Mach that the sweep varies, named by its key.
fn run_columns(kind: &Kind, a: &Assembled, of: &[usize]) -> Table {
    let mut t = Table::new()
        .column("run_id", Column::U64(of.iter().map(|&i| a.specs[i].run_id).collect()))
        .column("mach", Column::F64(of.iter().map(|&i| a.specs[i].mach).collect()));
    for p in kind.varied_parameters() {
        t.push(p.name(), Column::F64(of.iter().map(|&i| a.specs[i].value(p).unwrap_or(f64::NAN)).collect()));
    }
    t
}

fn states(t: &mut Table, rows: &[[f64; 16]]) {
    for i in 0..16 {
        t.push(format!("x{}", i + 1), Column::F64(rows.iter().map(|r| r[i]).collect()));
    }
}

/// Which tables a sweep writes, and a writer for each.
pub struct Tables<'a> {
    spec: &'a SweepSpec,
    writers: Vec<(&'static str, TableWriter)>,
}

impl<'a> Tables<'a> {
    /// Opens a writer for every table the spec asks for (each recorded in the folder's
    /// manifest first). `trajectories` is written when some run of the plan keeps one.
    pub fn open(out: &OutputFolder, spec: &'a SweepSpec, plan: &Plan) -> Result<Tables<'a>, Error> {
        let tabs = spec.output.tables;
        let tables = [
            (names::RUNS, true),
            (names::MAXIMA, tabs.maxima),
            (names::POINCARE, tabs.poincare),
            (names::BASINS, tabs.basins && matches!(spec.kind, Kind::Basins { .. } | Kind::Samples { .. })),
            (names::MAP, matches!(spec.kind, Kind::Map { .. })),
            (names::EVENTS, tabs.events),
            (names::TRAJECTORIES, plan.tasks.iter().any(|t| t.runs.iter().any(|r| r.trajectory))),
        ];
        let meta = metadata(spec, plan);
        let mut writers = Vec::new();
        for (name, on) in tables {
            if on {
                let path = out.claim(&names::parquet(name))?;
                writers.push((name, TableWriter::create(&path, meta.clone())));
            }
        }
        Ok(Tables { spec, writers })
    }

    /// Appends a piece of the sweep to every table.
    pub fn append(&mut self, a: &Assembled) -> Result<(), Error> {
        let spec = self.spec;
        for (name, w) in &mut self.writers {
            let t = match *name {
                names::RUNS => runs_table(spec, a),
                names::MAXIMA => maxima_table(&spec.kind, a),
                names::POINCARE => poincare_table(&spec.kind, a),
                names::MAP => map::map_table(&spec.kind, a),
                names::BASINS => match &spec.kind {
                    Kind::Basins { x, y, .. } => {
                        basins_table(a, &x.component.column(), &y.component.column(), &x.values, &y.values)
                    }
                    Kind::Samples { ranges, .. } => {
                        points::samples_basins_table(a, ranges, &points::initial_states(spec, &a.specs))
                    }
                    _ => unreachable!("opened for basin sweeps only"),
                },
                names::EVENTS => events_table(a),
                _ => trajectories_table(a),
            };
            w.append(&t).map_err(Error::internal)?;
        }
        Ok(())
    }

    /// Puts every table in place; returns the table names written. The caller then
    /// retires the tables of an earlier run this sweep does not write
    /// ([`OutputFolder::retire_tables`]), once the tables derived from these are written too.
    pub fn finish(self) -> Result<Vec<String>, Error> {
        let mut written = Vec::new();
        for (name, w) in self.writers {
            w.finish().map_err(Error::internal)?;
            written.push(name.to_string());
        }
        Ok(written)
    }
}

fn runs_table(spec: &SweepSpec, a: &Assembled) -> Table {
    let (s, r) = (&a.specs, &a.results);
    // Runs from a point of the state space: their initial state (`super::points`).
    let points = points::has_points(spec).then(|| points::initial_states(spec, s));
    let point = |i: usize| points.as_ref().and_then(|p| p[i].as_ref());
    let seed = |i: usize| match (&s[i].start, point(i).and_then(|p| p.state)) {
        (PlannedStart::Seed(x) | PlannedStart::Continue(x), _) => *x,
        (_, Some(y)) => Seed { alpha0: y[12], alpha_dot0: y[13], xi0: y[14], xi_dot0: y[15] },
        (_, None) => Seed { alpha0: f64::NAN, alpha_dot0: f64::NAN, xi0: f64::NAN, xi_dot0: f64::NAN },
    };
    let f = |g: &dyn Fn(usize) -> f64| Column::F64((0..s.len()).map(g).collect());
    let of = |g: &dyn Fn(usize) -> Option<f64>| Column::OptF64((0..s.len()).map(g).collect());
    let u = |g: &dyn Fn(usize) -> u64| Column::U64((0..s.len()).map(g).collect());
    let ou = |g: &dyn Fn(usize) -> Option<u64>| Column::OptU64((0..s.len()).map(g).collect());
    let st = |g: &dyn Fn(usize) -> String| Column::Str((0..s.len()).map(g).collect());
    let mut t = run_columns(&spec.kind, a, &(0..s.len()).collect::<Vec<_>>());
    if let Kind::Bifurcation { axis: Some(axis), .. } = &spec.kind {
        t.push("parameter", st(&|_| axis.parameter.name().to_string()));
        t.push("value", f(&|i| s[i].value(axis.parameter).unwrap_or(f64::NAN)));
    }
    let mut t = t
        .column("label", st(&|i| s[i].meta.label.clone().unwrap_or_default()))
        .column("seed", ou(&|i| s[i].meta.seed.map(u64::from)))
        .column("direction", st(&|i| s[i].meta.direction.clone().unwrap_or_default()))
        .column("grid_i", ou(&|i| s[i].meta.grid.map(|g| g.0 as u64)))
        .column("grid_j", ou(&|i| s[i].meta.grid.map(|g| g.1 as u64)))
        .column("start", st(&|i| if r[i].continued { "continued".into() } else { "seed".into() }))
        .column("alpha0", f(&|i| seed(i).alpha0))
        .column("alpha_dot0", f(&|i| seed(i).alpha_dot0))
        .column("xi0", f(&|i| seed(i).xi0))
        .column("xi_dot0", f(&|i| seed(i).xi_dot0))
        .column("aero", st(&|i| point(i).map_or_else(|| format!("{:?}", spec.run.aero).to_lowercase(), |p| p.aero.into())))
        .column(
            "formulation",
            st(&|i| match s[i].settings.switching {
                Switching::Events => "events".into(),
                Switching::FromState => "plain".into(),
            }),
        )
        .column("rtol", f(&|i| s[i].settings.tol.rtol))
        .column("atol", f(&|i| s[i].settings.tol.atol))
        .column("transient", f(&|i| s[i].transient))
        .column("record", f(&|i| s[i].record))
        .column("transient_s", f(&|i| r[i].transient_s()))
        .column("record_s", f(&|i| r[i].record_s()))
        .column("class", st(&|i| r[i].class.name()))
        .column("attractor_id", ou(&|i| a.ids[i]))
        .column("attractor_type", st(&|i| attractor_type(r[i])))
        .column("period_k", ou(&|i| r[i].class.period()))
        .column("period_s", of(&|i| r[i].period_s))
        .column("amplitude_deg", of(&|i| finite(0.5 * (r[i].alpha_max - r[i].alpha_min).to_degrees())))
        .column("alpha_max_deg", of(&|i| finite(r[i].alpha_max.to_degrees())))
        .column("alpha_min_deg", of(&|i| finite(r[i].alpha_min.to_degrees())))
        .column("cycles", u(&|i| r[i].cycles() as u64))
        .column("x9_crossings", u(&|i| r[i].x9_crossings))
        .column("x10_crossings", u(&|i| r[i].x10_crossings))
        .column("x9_crossings_per_cycle", of(&|i| r[i].per_cycle(r[i].x9_crossings)))
        .column("x10_crossings_per_cycle", of(&|i| r[i].per_cycle(r[i].x10_crossings)))
        .column("lyapunov", of(&|i| r[i].lyapunov))
        .column("lyapunov_rhs_evals", u(&|i| r[i].lyapunov_rhs_evals))
        .column("linear_margin", of(&|i| r[i].linear_margin));
    margin_columns(&mut t, r);
    let mut t = t
        .column("steps", u(&|i| r[i].stats.accepted))
        .column("rejected", u(&|i| r[i].stats.rejected))
        .column("rhs_evals", u(&|i| r[i].stats.rhs_evals))
        .column("events", u(&|i| r[i].stats.events))
        .column("stopped_early", Column::Bool(r.iter().map(|x| x.early.is_some()).collect()))
        .column("stop_s", of(&|i| r[i].early.map(|e| e.s)))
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
    if let Some(p) = &points {
        points::point_columns(&mut t, a, p);
    }
    t
}

fn maxima_table(kind: &Kind, a: &Assembled) -> Table {
    let (mut of, mut s, mut al, mut att) = (vec![], vec![], vec![], vec![]);
    for (i, r) in a.results.iter().enumerate() {
        for (sv, av) in &r.maxima {
            of.push(i);
            s.push(*sv);
            al.push(av.to_degrees());
            att.push(a.ids[i]);
        }
    }
    run_columns(kind, a, &of)
        .column("s", Column::F64(s))
        .column("alpha_deg", Column::F64(al))
        .column("attractor_id", Column::OptU64(att))
}

fn poincare_table(kind: &Kind, a: &Assembled) -> Table {
    let (mut of, mut s, mut x) = (vec![], vec![], vec![]);
    for (i, r) in a.results.iter().enumerate() {
        for (sv, y) in &r.section {
            of.push(i);
            s.push(*sv);
            x.push(*y);
        }
    }
    let mut t = run_columns(kind, a, &of).column("s", Column::F64(s));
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
        .column("mach", Column::F64(a.specs.iter().map(|s| s.mach).collect()))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::assembled::assemble;
    use lbsweep::analysis::attractors::AttractorIds;
    use lbsweep::sweep::{TaskResult, execute};

    /// Reads every table of `dir` as (name, rows of every column but the wall time).
    fn contents(dir: &std::path::Path, names: &[String]) -> Vec<(String, Vec<String>)> {
        names
            .iter()
            .map(|n| {
                let t = crate::output::read::ReadTable::open(&dir.join(format!("{n}.parquet"))).unwrap();
                let cols: Vec<String> = t
                    .schema
                    .fields()
                    .iter()
                    .filter(|f| f.name() != "wall_time_s")
                    .map(|f| {
                        let name = f.name();
                        t.f64(name)
                            .map(|v| format!("{name}: {:?}", v.iter().map(|x| x.to_bits()).collect::<Vec<_>>()))
                            .or_else(|_| t.u64(name).map(|v| format!("{name}: {v:?}")))
                            .or_else(|_| t.str(name).map(|v| format!("{name}: {v:?}")))
                            .or_else(|_| t.bool(name).map(|v| format!("{name}: {v:?}")))
                            .unwrap()
                    })
                    .collect();
                (n.clone(), cols)
            })
            .collect()
    }

    #[test]
    fn tables_streamed_in_pieces_equal_tables_written_at_once() {
        let spec = SweepSpec::parse(
            "[run]\ntransient = 300.0\nrecord = 300.0\n[basins]\nmach = 0.3228\nx = { from = 0.05, to = 0.35, points = 4 }\ny = { from = 0.0, to = 0.2, points = 3 }\nblock = 2\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"basins\", \"events\"]\n",
            "t.toml",
        )
        .unwrap();
        let plan = Plan::new(&spec);
        let results: Vec<TaskResult> = plan.tasks.iter().map(execute).collect();
        let mut written = Vec::new();
        for (name, cuts) in [("whole", vec![plan.tasks.len()]), ("pieces", vec![1, 3, 4, plan.tasks.len()])] {
            let d = std::env::temp_dir().join(format!("lbsweep-tables-{}-{name}", std::process::id()));
            let _ = std::fs::remove_dir_all(&d);
            let (folder, _) = OutputFolder::for_sweep(&d, &plan.fingerprint(), "m", plan.tasks.len(), false).unwrap();
            let mut t = Tables::open(&folder, &spec, &plan).unwrap();
            let mut ids = AttractorIds::new(spec.classify.attractor_tolerance);
            let mut start = 0;
            for end in cuts {
                let a = assemble(&spec.kind, &plan.tasks[start..end], &results[start..end], &mut ids);
                t.append(&a).unwrap();
                start = end;
            }
            let names = t.finish().unwrap();
            written.push(contents(&d, &names));
        }
        assert_eq!(written[0].len(), 5);
        assert_eq!(written[0], written[1], "the pieces change nothing but the row groups");
    }
}
