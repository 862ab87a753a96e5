//! `lbsweep run SWEEP.toml`: a sweep in local mode — parse and check the file (nothing is
//! written if it is bad), plan it, resume from the journal, compute the missing tasks on
//! local threads through the scheduler, write the Parquet tables and draw the figures.

use std::time::Instant;

use clap::Args;

use super::Error;
use super::args::SweepTarget;
use crate::engine::scheduler::LOCAL_LEASE;
use crate::engine::{local, orbits, session};
use lbsweep::sweep::orbits::OrbitsSpec;

#[derive(Debug, Args)]
#[command(after_help = "Sweep files are documented in sweeps/README.md. Example: lbsweep run sweeps/quick.toml. \
                  The output folder is locked while a sweep writes it; a folder holding another sweep's results \
                  is refused unless --force, which removes only what lbsweep wrote there.")]
pub struct RunArgs {
    #[command(flatten)]
    pub target: SweepTarget,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Test hook: stop after N tasks, as if killed (the journal keeps them).
    #[arg(long, hide = true, value_name = "N")]
    pub stop_after: Option<usize>,
}

pub fn run(a: RunArgs) -> Result<(), Error> {
    let t = &a.target;
    let threads = lbsweep::sweep::limits::thread_count(a.threads, "--threads").map_err(Error::Input)?;
    if let Some(spec) = session::read_orbits_spec(&t.sweep)? {
        return run_orbits(&a, spec, threads);
    }
    let spec = session::read_spec(&t.sweep)?;
    let out = t.out.clone().unwrap_or_else(|| session::default_out(&spec.name));
    // Only local threads compute here, and their leases never expire.
    let p = session::prepare(spec, &out, t.force, LOCAL_LEASE, a.stop_after)?;
    announce(&p, &format!("{threads} threads"));
    let wall = compute_here(&p.scheduler, threads)?;
    let f = session::finish(&p, !t.no_plots)?;
    summary(&f, p.pending_runs, wall, &format!("{threads} threads"));
    written(&out, &f)
}

/// Computes the pending tasks of `sched` on `threads` threads of this process; the wall
/// time.
fn compute_here(sched: &std::sync::Arc<crate::engine::scheduler::Scheduler>, threads: usize) -> Result<f64, Error> {
    let t0 = Instant::now();
    let handle = local::spawn(sched.clone(), threads)?;
    let waited = sched.wait();
    let _ = handle.join();
    waited?;
    Ok(t0.elapsed().as_secs_f64())
}

/// An `[orbits]` sweep (periodic orbits continued in Mach): a task per seed and
/// direction, through the scheduler and its journal as any sweep.
fn run_orbits(a: &RunArgs, spec: OrbitsSpec, threads: usize) -> Result<(), Error> {
    let t = &a.target;
    let out = t.out.clone().unwrap_or_else(|| session::default_out(&spec.name));
    let p = orbits::prepare(spec, &out, t.force, LOCAL_LEASE, a.stop_after)?;
    announce_orbits(&p, &format!("{threads} threads"));
    let wall = compute_here(&p.scheduler, threads)?;
    let done = orbits::finish(&p, !t.no_plots)?;
    orbits_summary(&p, &done, wall, &format!("{threads} threads"));
    orbits_written(&out, &done)
}

/// The journal's warnings, then what the `[orbits]` sweep is and what is left of it.
pub fn announce_orbits(p: &session::Prepared<OrbitsSpec>, on: &str) {
    for w in &p.warnings {
        eprintln!("warning: {w}");
    }
    crate::outln!(
        "sweep {}: orbits, {} seeds ({} branches before period doublings, one task each; {} from the journal), {on}",
        p.spec.name,
        p.spec.seeds.len(),
        p.scheduler.plan.tasks.len(),
        p.from_journal,
    );
}

/// The branches and located points, and the cost.
pub fn orbits_summary(p: &session::Prepared<OrbitsSpec>, done: &orbits::OrbitsDone, wall: f64, on: &str) {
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

/// The line naming what was written; a failed seed or branch makes the command fail
/// (after the tables are written).
pub fn orbits_written(out: &std::path::Path, done: &orbits::OrbitsDone) -> Result<(), Error> {
    wrote(out, &done.tables, &done.figures);
    let failed = done.branches.iter().filter(|b| b.failed.is_some()).count();
    if failed > 0 {
        return Err(Error::Internal(format!("{failed} seeds or branches failed (see above)")));
    }
    Ok(())
}

/// The line naming what was written; failed runs make the command fail (after the tables
/// that show them are written).
pub fn written(out: &std::path::Path, f: &session::Finished) -> Result<(), Error> {
    wrote(out, &f.tables, &f.figures);
    if f.failed_runs > 0 {
        return Err(Error::Internal(format!("{} runs failed (see the status column of runs.parquet)", f.failed_runs)));
    }
    Ok(())
}

fn wrote(out: &std::path::Path, tables: &[String], figures: &[String]) {
    crate::outln!(
        "wrote {}: {}.parquet{}",
        out.display(),
        tables.join(".parquet, "),
        if figures.is_empty() { String::new() } else { format!("; figures {}", figures.join(", ")) }
    );
}

/// The journal's warnings, then the line saying what the sweep is and what is left of it.
pub fn announce(p: &session::Prepared, on: &str) {
    for w in &p.warnings {
        eprintln!("warning: {w}");
    }
    crate::outln!(
        "sweep {}: {}, {} runs in {} tasks ({} tasks from the journal), {on}",
        p.spec.name,
        p.spec.kind.name(),
        p.scheduler.plan.runs,
        p.scheduler.plan.tasks.len(),
        p.from_journal,
    );
}

/// The summary lines (classes, attractors, cost) scripts read.
pub fn summary(f: &session::Finished, ran: usize, wall: f64, on: &str) {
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
