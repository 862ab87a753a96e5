//! What a running sweep reports: the figures of the summary and of the `status` key, as
//! JSON (documented in docs/guide.md; serde writes it, so every string is escaped), with the
//! per-worker list bounded.

use std::collections::BTreeMap;

use serde::Serialize;

/// What the scheduler knows of one worker (for the progress line, the status and the
/// summary).
#[derive(Debug, Clone, Default)]
pub struct WorkerStats {
    pub tasks: u64,
    pub runs: u64,
    pub host: String,
    pub threads: u32,
    pub alive: bool,
    /// A lease request of it passed every check (build, protocol, arithmetic): it takes
    /// part. A worker only ever refused does not, and is not counted as a worker.
    pub accepted: bool,
    /// Attractor libraries sent to the worker, and leased tasks that named theirs.
    pub libraries_sent: u64,
    pub libraries_by_reference: u64,
}

/// Figures for the summary and the status key.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub done_runs: usize,
    pub total_runs: usize,
    pub done_tasks: usize,
    pub total_tasks: usize,
    pub leased: usize,
    pub released: u64,
    pub duplicates: u64,
    pub rejected: u64,
    pub failed_tasks: u64,
    /// Workers refused because their arithmetic differs (canary).
    pub arithmetic_refused: usize,
    /// Workers refused for any cause (arithmetic, build, protocol, plan) and never accepted.
    pub refused_workers: usize,
    pub workers: BTreeMap<String, WorkerStats>,
    pub elapsed_s: f64,
    /// Runs computed by this process's session (not from the journal).
    pub session_runs: usize,
    /// Group commits (writes with one fsync each) of results and failed rows in this session.
    pub journal_writes: u64,
    /// Seconds between this session's first and last results.
    pub results_span_s: f64,
    /// Lease groups handed to remote workers, and the tasks in them.
    pub lease_groups: u64,
    pub grouped_tasks: u64,
}

impl Snapshot {
    /// Runs per second computed in this session, and the seconds left at that rate.
    pub fn rate_and_eta(&self) -> (f64, Option<f64>) {
        let rate = if self.elapsed_s > 0.0 { self.session_runs as f64 / self.elapsed_s } else { 0.0 };
        let left = (self.total_runs - self.done_runs) as f64;
        (rate, (rate > 0.0).then(|| left / rate))
    }

    /// The status as JSON (the `status` key; documented in docs/guide.md): at most
    /// [`STATUS_WORKERS`] live workers listed, `workers_alive` counting them all.
    pub fn to_json(&self, sweep: &str) -> String {
        let (rate, eta) = self.rate_and_eta();
        let alive = self.workers.iter().filter(|(_, w)| w.alive);
        let status = Status {
            sweep,
            runs_done: self.done_runs,
            runs_total: self.total_runs,
            tasks_done: self.done_tasks,
            tasks_total: self.total_tasks,
            leased: self.leased,
            rate_runs_per_s: (rate * 1000.0).round() / 1000.0,
            eta_s: eta.map(|e| (e * 10.0).round() / 10.0),
            released: self.released,
            duplicates: self.duplicates,
            rejected: self.rejected,
            failed_tasks: self.failed_tasks,
            workers_alive: alive.clone().count(),
            workers: alive
                .take(STATUS_WORKERS)
                .map(|(id, w)| WorkerStatus { id, host: &w.host, threads: w.threads, tasks: w.tasks, runs: w.runs })
                .collect(),
        };
        serde_json::to_string(&status).expect("the status serialises")
    }
}

/// The most workers the status lists (`workers_alive` counts them all).
pub const STATUS_WORKERS: usize = 100;

/// The `status` reply.
#[derive(Serialize)]
struct Status<'a> {
    sweep: &'a str,
    runs_done: usize,
    runs_total: usize,
    tasks_done: usize,
    tasks_total: usize,
    leased: usize,
    rate_runs_per_s: f64,
    eta_s: Option<f64>,
    released: u64,
    duplicates: u64,
    rejected: u64,
    failed_tasks: u64,
    workers_alive: usize,
    workers: Vec<WorkerStatus<'a>>,
}

/// One live worker in the `status` reply.
#[derive(Serialize)]
struct WorkerStatus<'a> {
    id: &'a str,
    host: &'a str,
    threads: u32,
    tasks: u64,
    runs: u64,
}
