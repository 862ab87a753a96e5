//! `lbsweep run SWEEP.toml`: a sweep in local mode — parse and check the file (nothing is
//! written if it is bad), plan it, resume from the journal, compute the missing tasks on
//! local threads through the scheduler, write the Parquet tables and draw the figures.

use std::time::Instant;

use clap::Args;

use super::Error;
use super::args::SweepTarget;
use super::sweep::Sweep;
use crate::engine::scheduler::{LOCAL_LEASE, Scheduler};
use crate::engine::{local, session};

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
    let threads = lbsweep::sweep::limits::thread_count(a.threads, "--threads").map_err(Error::Input)?;
    match session::read_sweep(&a.target.sweep)? {
        session::AnySweep::Runs(s) => run_here(&a, s, threads),
        session::AnySweep::Orbits(s) => run_here(&a, s, threads),
    }
}

/// Plans `spec`, computes its missing tasks on `threads` local threads (whose leases
/// never expire) and writes its tables and figures.
fn run_here<K: Sweep>(a: &RunArgs, spec: K, threads: usize) -> Result<(), Error> {
    let t = &a.target;
    let out = t.out.clone().unwrap_or_else(|| session::default_out(spec.name()));
    let p = spec.prepare(&out, t.force, LOCAL_LEASE, a.stop_after)?;
    let on = format!("{threads} threads");
    K::announce(&p, &on);
    let wall = compute_here(&p.scheduler, threads)?;
    let done = K::finish(&p, !t.no_plots)?;
    K::summary(&p, &done, wall, &on);
    K::written(&out, &done)
}

/// Computes the pending tasks of `sched` on `threads` threads of this process; the wall
/// time.
fn compute_here(sched: &std::sync::Arc<Scheduler>, threads: usize) -> Result<f64, Error> {
    let t0 = Instant::now();
    let handle = local::spawn(sched.clone(), threads)?;
    let waited = sched.wait();
    let _ = handle.join();
    waited?;
    Ok(t0.elapsed().as_secs_f64())
}
