//! A sweep as `run` and `serve` handle it, whatever its kind (`session::read_sweep`
//! reads the file as the kind it declares): planned into its folder and scheduler, announced, read back
//! from the journal into tables and figures, and reported. One implementation per kind
//! — [`SweepSpec`] (runs) and [`OrbitsSpec`] (periodic orbits) — so that each command has
//! one path for both.

use std::path::Path;
use std::time::Duration;

use lbsweep::sweep::SweepSpec;
use lbsweep::sweep::orbits::OrbitsSpec;

use super::Error;
use crate::engine::orbits;
use crate::engine::session::{self, Prepared};

/// What `run` and `serve` need of a kind of sweep.
pub trait Sweep: Sized {
    /// What finishing it wrote and found.
    type Done;
    fn name(&self) -> &str;
    /// Plans it and opens `out` (see [`session::open`]).
    fn prepare(self, out: &Path, force: bool, lease: Duration, stop_after: Option<usize>) -> Result<Prepared<Self>, Error>;
    /// The journal's warnings, then the line saying what the sweep is and what is left of it.
    fn announce(p: &Prepared<Self>, on: &str);
    /// Reads the results back from the journal and writes the tables and (if `plots`) figures.
    fn finish(p: &Prepared<Self>, plots: bool) -> Result<Self::Done, Error>;
    /// The summary lines scripts read, with the cost (`wall` s on `on`).
    fn summary(p: &Prepared<Self>, done: &Self::Done, wall: f64, on: &str);
    /// The line naming what was written; what failed makes the command fail, after the
    /// tables that show it are written.
    fn written(out: &Path, done: &Self::Done) -> Result<(), Error>;
}

impl Sweep for SweepSpec {
    type Done = session::Finished;

    fn name(&self) -> &str {
        &self.name
    }

    fn prepare(self, out: &Path, force: bool, lease: Duration, stop_after: Option<usize>) -> Result<Prepared<Self>, Error> {
        session::prepare(self, out, force, lease, stop_after)
    }

    fn announce(p: &Prepared<Self>, on: &str) {
        warnings(&p.warnings);
        crate::outln!(
            "sweep {}: {}, {} runs in {} tasks ({} tasks from the journal), {on}",
            p.spec.name,
            p.spec.kind.name(),
            p.scheduler.plan.runs,
            p.scheduler.plan.tasks.len(),
            p.from_journal,
        );
    }

    fn finish(p: &Prepared<Self>, plots: bool) -> Result<Self::Done, Error> {
        session::finish(p, plots)
    }

    fn summary(p: &Prepared<Self>, f: &Self::Done, wall: f64, on: &str) {
        let ran = p.pending_runs;
        crate::outln!("classes: {}", f.classes.iter().map(|(k, v)| format!("{k} {v}")).collect::<Vec<_>>().join(", "));
        crate::outln!("attractors: {} distinct ids; rhs_evals {}", f.attractors, f.rhs_evals);
        if let Some((n, mean_s)) = f.stopped_early {
            crate::outln!("early exit: {n} runs stopped on a known attractor, at s = {mean_s:.0} on average");
        }
        for line in f.basin_summary.iter().chain(&f.hopf_summary).chain(&f.grazing_summary) {
            crate::outln!("{line}");
        }
        let rate = if wall > 0.0 { ran as f64 / wall } else { f64::NAN };
        crate::outln!("computed {ran} runs in {wall:.2} s on {on}");
        crate::outln!("wall_s = {wall:.3}");
        crate::outln!("runs_per_s = {rate:.1}");
    }

    fn written(out: &Path, f: &Self::Done) -> Result<(), Error> {
        wrote(out, &f.tables, &f.figures);
        if f.failed_runs > 0 {
            return Err(Error::Internal(format!("{} runs failed (see the status column of runs.parquet)", f.failed_runs)));
        }
        Ok(())
    }
}

impl Sweep for OrbitsSpec {
    type Done = orbits::OrbitsDone;

    fn name(&self) -> &str {
        &self.name
    }

    fn prepare(self, out: &Path, force: bool, lease: Duration, stop_after: Option<usize>) -> Result<Prepared<Self>, Error> {
        orbits::prepare(self, out, force, lease, stop_after)
    }

    fn announce(p: &Prepared<Self>, on: &str) {
        warnings(&p.warnings);
        crate::outln!(
            "sweep {}: orbits, {} seeds ({} branches before period doublings, one task each; {} from the journal), {on}",
            p.spec.name,
            p.spec.seeds.len(),
            p.scheduler.plan.tasks.len(),
            p.from_journal,
        );
    }

    fn finish(p: &Prepared<Self>, plots: bool) -> Result<Self::Done, Error> {
        orbits::finish(p, plots)
    }

    fn summary(p: &Prepared<Self>, done: &Self::Done, wall: f64, on: &str) {
        for line in orbits::summary(&p.spec, done) {
            crate::outln!("{line}");
        }
        let n: usize = done.branches.iter().map(|b| b.orbits.len()).sum();
        crate::outln!(
            "computed {} of {} units ({n} orbits in all) in {wall:.2} s on {on}",
            p.pending_runs,
            p.scheduler.plan.tasks.len()
        );
        crate::outln!("wall_s = {wall:.3}");
    }

    fn written(out: &Path, done: &Self::Done) -> Result<(), Error> {
        wrote(out, &done.tables, &done.figures);
        let failed = done.branches.iter().filter(|b| b.failed.is_some()).count();
        if failed > 0 {
            return Err(Error::Internal(format!("{failed} seeds or branches failed (see above)")));
        }
        Ok(())
    }
}

fn warnings(w: &[String]) {
    for w in w {
        eprintln!("warning: {w}");
    }
}

fn wrote(out: &Path, tables: &[String], figures: &[String]) {
    crate::outln!(
        "wrote {}: {}.parquet{}",
        out.display(),
        tables.join(".parquet, "),
        if figures.is_empty() { String::new() } else { format!("; figures {}", figures.join(", ")) }
    );
}
