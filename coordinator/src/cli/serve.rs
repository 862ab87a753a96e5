//! `lbsweep serve SWEEP.toml`: the coordinator of a distributed sweep. It plans the sweep
//! exactly as `run` does, opens a Zenoh router, serves the tasks to `lbsweep-worker`s (and
//! to `--threads` threads of its own), journals each result as it arrives — a coordinator
//! killed and started again with the same command resumes — and writes the same tables
//! and figures as `run`. An `[orbits]` sweep is served the same way: each seed and
//! direction is a task.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::Args;

use super::Error;
use super::args::SweepTarget;
use super::sweep::Sweep;
use crate::engine::scheduler::{Scheduler, is_local};
use crate::engine::status::Snapshot;
use crate::engine::{local, orbits, serve, session};

#[derive(Debug, Args)]
#[command(after_help = "Start workers on any host with `lbsweep-worker --connect ENDPOINT` (the coordinator prints the \
                  address). Serve other hosts with --listen tcp/0.0.0.0:7447 and open that TCP port; secure the \
                  network with a Zenoh config (--zenoh-config) for TLS and user/password authentication (docs/guide.md: \
                  \"Running on several machines\"). Watch progress with `lbsweep status --connect ENDPOINT`.")]
pub struct ServeArgs {
    #[command(flatten)]
    pub target: SweepTarget,
    /// Endpoint to listen on, repeatable (default tcp/127.0.0.1:7447, or the config file's).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Also compute tasks on N threads of this process.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// A Zenoh JSON5 config (TLS, user/password authentication); lbsweep sets the mode,
    /// the endpoints given here and turns scouting off unless the file turns multicast on.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// A task's lease: a worker that neither renews nor returns it in this time (frozen,
    /// cut off) loses it to another worker.
    #[arg(long, value_name = "S", default_value_t = 30.0)]
    pub lease_secs: f64,
}

/// Workers named one by one in the summary.
const SUMMARY_WORKERS: usize = 32;

pub fn run(a: ServeArgs) -> Result<(), Error> {
    lbsweep::net::init_logging();
    if !(a.lease_secs.is_finite() && (0.3..=86_400.0).contains(&a.lease_secs)) {
        return Err(Error::Input(format!("--lease-secs must be between 0.3 and 86400 (got {})", a.lease_secs)));
    }
    if a.threads > 0 {
        lbsweep::sweep::limits::thread_count(Some(a.threads), "--threads").map_err(Error::Input)?;
    }
    match session::read_sweep(&a.target.sweep)? {
        session::AnySweep::Runs(s) => serve_sweep(&a, s),
        session::AnySweep::Orbits(s) => serve_sweep(&a, s),
    }
}

/// What failed in a finished sweep, in its own unit (runs, or branches of orbits): the
/// served summary counts the failures the command fails for, whatever computed them.
trait Failures {
    fn failures(&self) -> (usize, &'static str);
}

impl Failures for session::Finished {
    fn failures(&self) -> (usize, &'static str) {
        (self.failed_runs, "runs")
    }
}

impl Failures for orbits::OrbitsDone {
    fn failures(&self) -> (usize, &'static str) {
        (self.branches.iter().filter(|b| b.failed.is_some()).count(), "branches")
    }
}

/// Plans `spec`, serves it (and computes on `--threads` here) until done, writes its
/// tables and figures, then lets the workers go.
fn serve_sweep<K: Sweep>(a: &ServeArgs, spec: K) -> Result<(), Error>
where
    K::Done: Failures,
{
    let t = &a.target;
    let out = t.out.clone().unwrap_or_else(|| session::default_out(spec.name()));
    // The port first: a coordinator refused on a busy port leaves no folder behind.
    let (zsession, endpoints) = serve::open_router(&a.listen, a.zenoh_config.as_deref())?;
    let p = spec.prepare(&out, t.force, Duration::from_secs_f64(a.lease_secs), None)?;
    K::announce(&p, &format!("{} threads here", a.threads));
    let (server, wall, cpu) = serve_until_done(a, zsession, &endpoints, &p.scheduler, p.spec.name())?;
    let finished = K::finish(&p, !t.no_plots);
    server.shutdown(linger(a));
    let done = finished?;
    K::summary(&p, &done, wall, &served_on(&p.scheduler.snapshot(), a.threads));
    workers_summary(&p.scheduler, cpu, done.failures());
    K::written(&out, &done)
}

/// Serves `sched` as sweep `name` (and computes on `--threads` of this process) until
/// every task is done; the server is still up, for the tables to be written before the
/// workers are let go. Returns it, the wall time and this process's CPU time by then.
fn serve_until_done(
    a: &ServeArgs,
    zsession: zenoh::Session,
    endpoints: &[String],
    sched: &Arc<Scheduler>,
    name: &str,
) -> Result<(serve::Server, f64, Option<f64>), Error> {
    let t0 = Instant::now();
    let server = serve::Server::start(zsession, sched.clone(), name)?;
    // Printed once the sweep is served: a worker started on this line finds its keys.
    for e in endpoints {
        let hint = if e.contains("0.0.0.0") || e.contains("[::]") { " (with this host's address)" } else { "" };
        crate::outln!("serving on {e}: start workers with `lbsweep-worker --connect {e}`{hint}");
    }
    let local = if a.threads > 0 { Some(local::spawn(sched.clone(), a.threads)?) } else { None };
    let waited = sched.wait();
    if let Some(h) = local {
        let _ = h.join();
    }
    if let Err(e) = waited {
        server.shutdown(Duration::ZERO);
        return Err(e);
    }
    Ok((server, t0.elapsed().as_secs_f64(), process_cpu_s()))
}

/// What computed the sweep, for the summary: the workers that took part (a worker only
/// ever refused is named apart, never counted as one: issue 32) and the threads here.
fn served_on(snap: &Snapshot, threads: usize) -> String {
    let accepted = snap.workers.iter().filter(|(id, w)| w.accepted && !is_local(id)).count();
    let mut on = format!("{accepted} worker{}", if accepted == 1 { "" } else { "s" });
    if threads > 0 {
        on.push_str(&format!(" and {threads} threads here"));
    }
    if snap.refused_workers > 0 {
        on.push_str(&format!(" ({} more refused)", snap.refused_workers));
    }
    on
}

/// This process's CPU time (user + system, all threads) in seconds, from /proc (Linux;
/// None elsewhere). The clock ticks are Linux's USER_HZ, 100 per second.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// How long the server stays up after the tables are written: workers are told the sweep
/// is done meanwhile; give the rest one renewal period (a worker computing a duplicate
/// learns it then).
fn linger(a: &ServeArgs) -> Duration {
    Duration::from_secs_f64((a.lease_secs / 3.0 + 1.0).clamp(3.0, 15.0))
}

/// The busiest workers by name, the rest summed (a sweep may have thousands), what the
/// scheduler re-leased, dropped and refused, what failed (`failed`: the sweep's failures
/// in its unit, those of tasks given up after failing on workers among them), and the
/// coordinator's own cost: results per journal write, results per second, lease service
/// times and CPU (`cpu` s while serving).
fn workers_summary(sched: &Scheduler, cpu: Option<f64>, failed: (usize, &str)) {
    let snap = sched.snapshot();
    let results: u64 = snap.workers.values().map(|w| w.tasks).sum();
    if results > 0 {
        let per_write = results as f64 / snap.journal_writes.max(1) as f64;
        let rate = if snap.results_span_s > 0.0 { results as f64 / snap.results_span_s } else { f64::NAN };
        let lease =
            sched.lease_latency().map_or(String::new(), |(p50, p99)| format!("; lease service p50 {p50} us, p99 {p99} us"));
        let cpu = cpu.map_or(String::new(), |c| format!("; CPU {c:.2} s, {:.0} us per result", c / results as f64 * 1e6));
        let groups = if snap.lease_groups > 0 {
            format!(
                "; {} lease groups of {:.1} tasks on average",
                snap.lease_groups,
                snap.grouped_tasks as f64 / snap.lease_groups as f64
            )
        } else {
            String::new()
        };
        crate::outln!(
            "coordinator: {results} results journaled in {} writes ({per_write:.1} per fsync), {rate:.0} results/s between the first and the last{lease}{cpu}{groups}",
            snap.journal_writes
        );
    }
    let mut busy: Vec<_> = snap.workers.iter().filter(|(_, w)| w.tasks > 0).collect();
    busy.sort_by(|a, b| b.1.tasks.cmp(&a.1.tasks).then(a.0.cmp(b.0)));
    for (id, w) in busy.iter().take(SUMMARY_WORKERS) {
        crate::outln!(
            "worker {id}{}: {} tasks, {} runs",
            if w.host.is_empty() { String::new() } else { format!(" ({})", w.host) },
            w.tasks,
            w.runs
        );
    }
    if busy.len() > SUMMARY_WORKERS {
        let rest = &busy[SUMMARY_WORKERS..];
        crate::outln!(
            "and {} more workers: {} tasks, {} runs",
            rest.len(),
            rest.iter().map(|(_, w)| w.tasks).sum::<u64>(),
            rest.iter().map(|(_, w)| w.runs).sum::<u64>()
        );
    }
    crate::outln!(
        "re-leased {} tasks; dropped {} duplicate results; rejected {} messages; {} {} failed ({} tasks given up after failing on workers)",
        snap.released,
        snap.duplicates,
        snap.rejected,
        failed.0,
        failed.1,
        snap.failed_tasks
    );
    let sent: u64 = snap.workers.values().map(|w| w.libraries_sent).sum();
    let named: u64 = snap.workers.values().map(|w| w.libraries_by_reference).sum();
    if sent + named > 0 {
        let to = snap.workers.values().filter(|w| w.libraries_sent > 0).count();
        crate::outln!("attractor libraries: {sent} sent, to {to} workers; named by digest in {named} leased tasks");
    }
    if snap.arithmetic_refused > 0 {
        crate::outln!(
            "refused {} workers whose floating-point results differ from this host's (canary)",
            snap.arithmetic_refused
        );
    }
}
