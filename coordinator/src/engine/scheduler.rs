//! The seam between a sweep and whatever computes it: the scheduler hands out tasks on
//! leases and receives results, from the local rayon executor ([`super::local`]) and from
//! Zenoh workers ([`super::serve`]) alike, so the journal, the tables and the figures have
//! one path whatever computed them.
//!
//! A task is pending → leased (worker, deadline) → done. A result is journaled (fsynced)
//! before its task counts as done; a result for a task already done is acknowledged and
//! dropped (at-least-once delivery: a slow worker finishing a re-leased task). A lease
//! returns to pending when its worker vanishes ([`Scheduler::worker_gone`]) or its deadline
//! passes without a renewal (checked on every lease, renewal and wait). A task that fails on three different
//! workers — or three times in all, so that a deterministic failure cannot loop — is
//! journaled as failed rows carrying the error, and the sweep still finishes.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use lbsweep::analysis::library::Library;
use lbsweep::protocol::{self, Ack};
use lbsweep::record::RecordKind;
use lbsweep::sweep::{Plan, Task, TaskResult, failed_result};

use super::journal::{Journal, check_result};
use super::status::{Snapshot, WorkerStats};
use crate::error::Error;
use crate::progress::Report;

/// The library of the discovery pass (tasks `0..plan.discovery_tasks`), read back from
/// the journal: its runs in plan order, so the attractor ids are those the tables give.
pub fn discovery_library(plan: &Plan, journal: &Journal) -> Result<Library, Error> {
    let d = plan.discovery_tasks;
    let results = plan.tasks[..d].iter().map(|t| journal.index.read(t.id, plan)).collect::<Result<Vec<_>, _>>()?;
    let Some(first) = plan.tasks.first() else { return Ok(Library::default()) };
    let early = first.classify.early_exit.map_or(first.classify.attractor_tolerance, |e| e.tolerance);
    let runs = plan.tasks[..d].iter().zip(&results).flat_map(|(t, r)| t.runs.iter().map(|s| s.mach).zip(&r.runs));
    Ok(Library::build(runs, first.classify.attractor_tolerance, first.section.index, early))
}

/// Attempts after which a failing task is written as failed rows.
pub const MAX_FAILURES: usize = 3;

/// Distinct workers vanishing with a task after which it is written as failed rows (more
/// than [`MAX_FAILURES`]: a worker killed for reasons of its own is not the task's fault).
pub const MAX_VANISHED: usize = 5;

/// Workers of this process are named `local-K`.
pub fn is_local(worker: &str) -> bool {
    worker.starts_with("local-")
}

/// The lease of a local thread: a year (it ends with the process).
pub const LOCAL_LEASE: Duration = Duration::from_secs(365 * 24 * 3600);

/// Lease service times kept for the summary's percentiles.
const MAX_LATENCIES: usize = 1 << 20;

/// Longest worker id or host name kept from the network.
const MAX_NAME: usize = 128;

/// The most lease groups one remote worker holds at once: its declared threads, at most
/// this (a worker asks for what its threads can run; a client that declares more, or
/// lies, cannot take a sweep's tasks hostage). Tasks taken back by a renewal count a
/// group each.
pub const MAX_LEASES_PER_WORKER: u32 = 256;

/// The most remote workers a coordinator keeps track of; tokens beyond it get no work.
pub const MAX_WORKERS: usize = 4096;

fn clip(s: &str) -> String {
    s.chars().take(MAX_NAME).collect()
}

/// What a lease request gets.
#[derive(Debug, Clone, PartialEq)]
pub enum Leased {
    /// Compute the tasks with these indices in the plan, in turn: one from
    /// [`Scheduler::lease`], a lease group from [`Scheduler::lease_group`].
    Tasks(Vec<usize>),
    /// Every pending task is leased; ask again.
    Wait,
    /// Nothing left to compute (or the sweep stopped): exit.
    Done,
}

#[derive(Debug, Clone)]
struct Lease {
    worker: String,
    deadline: Instant,
    /// The lease group it went out in (a worker holds at most one per thread), when it
    /// was leased, and the runs of that group (the cost per run is measured from the time
    /// the group took; 0: not measured, a task taken back by a renewal).
    group: u64,
    start: Instant,
    group_runs: usize,
}

/// Weight of the latest measurement in the cost per run (an exponential average: the
/// cost drifts, e.g. from the discovery pass's full runs to the early exit's short ones).
const COST_WEIGHT: f64 = 0.05;

#[derive(Default)]
struct State {
    pending: VecDeque<usize>,
    /// Tasks after the discovery pass, held back until it is done (early exit).
    gated: Vec<usize>,
    leased: HashMap<usize, Lease>,
    done: Vec<bool>,
    done_tasks: usize,
    done_runs: usize,
    /// Failed attempts per task: (worker, error).
    failures: HashMap<usize, Vec<(String, String)>>,
    /// Workers that vanished while holding a task.
    vanished: HashMap<usize, Vec<String>>,
    workers: BTreeMap<String, WorkerStats>,
    released: u64,
    duplicates: u64,
    rejected: u64,
    failed_tasks: u64,
    /// Workers refused because their canary digest differs (other arithmetic).
    arithmetic_refused: std::collections::BTreeSet<String>,
    /// Workers refused for any cause (bounded, as the worker table).
    refused: std::collections::BTreeSet<String>,
    /// Tasks finished by this process (for the `--stop-after` test hook).
    finished_here: usize,
    stop_after: Option<usize>,
    /// A journal write failed: the sweep cannot go on.
    fatal: Option<String>,
    /// Tasks whose result is being journaled (group commit).
    committing: std::collections::HashSet<usize>,
    /// When this session's first and last results were journaled.
    first_result: Option<Instant>,
    last_result: Option<Instant>,
    /// Seconds per run, lease to result, as measured (None before a result).
    cost_per_run: Option<f64>,
    /// The id of the next lease group.
    next_group: u64,
    /// Lease groups handed out, and the tasks in them.
    lease_groups: u64,
    grouped_tasks: u64,
}

/// The group commit's queue ([`Scheduler::commit`]): records waiting, sequence numbers
/// (every record below `settled` is written or failed), whether a write is under way, and
/// the first failure (from its sequence number on, every record fails).
#[derive(Default)]
struct Commits {
    queue: Vec<(u64, Vec<u8>)>,
    next: u64,
    settled: u64,
    writing: bool,
    failed: Option<(u64, String)>,
    /// Writes (fsyncs) made.
    batches: u64,
}

impl State {
    fn finished(&self) -> bool {
        self.done_tasks == self.done.len() || self.fatal.is_some() || self.stop_after.is_some_and(|n| self.finished_here >= n)
    }
}

/// The scheduler of one sweep.
pub struct Scheduler {
    pub plan: Arc<Plan>,
    pub plan_fp: u64,
    pub lease_time: Duration,
    /// The secret that signs leases ([`Scheduler::lease_tag`]), kept in the journal folder
    /// so a restarted coordinator recognises the leases of the one before.
    lease_key: [u64; 2],
    state: Mutex<State>,
    changed: Condvar,
    journal: Mutex<Journal>,
    commits: Mutex<Commits>,
    committed: Condvar,
    /// Lease service times (µs), the first [`MAX_LATENCIES`].
    lease_micros: Mutex<Vec<u32>>,
    /// The attractors of the discovery pass, once it is done (early exit).
    library: Mutex<Option<Arc<Library>>>,
    /// The parts of `library` leased tasks named: the digest of each set of Mach numbers
    /// (their bits), and each part by its digest.
    by_digest: Mutex<(HashMap<Vec<u64>, u64>, HashMap<u64, Arc<Library>>)>,
    /// Where progress and lines for the user go (the terminal's bar, or nowhere).
    report: Box<dyn Report>,
    started: Instant,
    runs_at_start: usize,
}

impl Scheduler {
    /// A scheduler for `plan`; the tasks in `journal`'s index are done already. With a
    /// discovery pass, the other tasks wait for it (its library is read back from the
    /// journal if it is done already).
    pub fn new(
        plan: Arc<Plan>,
        journal: Journal,
        lease_time: Duration,
        lease_key: [u64; 2],
        stop_after: Option<usize>,
        report: Box<dyn Report>,
    ) -> Result<Scheduler, Error> {
        let n = plan.tasks.len();
        let mut st = State { done: vec![false; n], stop_after, ..State::default() };
        for &id in journal.index.tasks.keys() {
            let i = id as usize;
            if i < n && !st.done[i] {
                st.done[i] = true;
                st.done_tasks += 1;
                st.done_runs += plan.tasks[i].weight();
            }
        }
        let d = plan.discovery_tasks;
        let discovered = (0..d).all(|i| st.done[i]);
        st.pending = (0..n).filter(|i| !st.done[*i] && (discovered || *i < d)).collect();
        st.gated = if discovered { Vec::new() } else { (d..n).filter(|i| !st.done[*i]).collect() };
        let library = if d > 0 && discovered { Some(Arc::new(discovery_library(&plan, &journal)?)) } else { None };
        report.start(plan.runs as u64, st.done_runs as u64);
        let runs_at_start = st.done_runs;
        Ok(Scheduler {
            plan_fp: plan.fingerprint_u64(),
            plan,
            lease_time,
            lease_key,
            state: Mutex::new(st),
            changed: Condvar::new(),
            journal: Mutex::new(journal),
            commits: Mutex::new(Commits::default()),
            committed: Condvar::new(),
            lease_micros: Mutex::new(Vec::new()),
            library: Mutex::new(library),
            by_digest: Mutex::new((HashMap::new(), HashMap::new())),
            report,
            started: Instant::now(),
            runs_at_start,
        })
    }

    /// A thread of this process computed a periodic orbit at `mach` (the progress of an
    /// `[orbits]` sweep between its tasks' ends).
    pub fn orbit_computed(&self, mach: f64) {
        self.report.orbit(mach);
    }

    /// A lease query was answered with a task `d` after it arrived (not held).
    pub fn lease_served(&self, d: Duration) {
        let mut l = self.lease_micros.lock().expect("latencies");
        if l.len() < MAX_LATENCIES {
            l.push(d.as_micros().min(u32::MAX as u128) as u32);
        }
    }

    /// The median and 99th percentile of the lease service times (µs), if any.
    pub fn lease_latency(&self) -> Option<(u32, u32)> {
        let mut l = self.lease_micros.lock().expect("latencies").clone();
        if l.is_empty() {
            return None;
        }
        l.sort_unstable();
        let at = |q: f64| l[((l.len() - 1) as f64 * q).round() as usize];
        Some((at(0.5), at(0.99)))
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().expect("scheduler state")
    }

    /// Leases the next pending task to `worker`.
    pub fn lease(&self, worker: &str) -> Leased {
        self.take(worker, false)
    }

    /// Leases a group of pending tasks to a remote `worker`'s thread: tasks from the
    /// front of the queue until their cost, as measured so far, reaches
    /// [`protocol::LEASE_GROUP_SECS`]; at most [`protocol::MAX_LEASE_GROUP`], and no more
    /// than a share of what is pending that leaves work for every thread (the sweep's
    /// tail stays balanced); one task until a cost is measured. The group depends on
    /// timing; the tasks and their results do not.
    pub fn lease_group(&self, worker: &str) -> Leased {
        self.take(worker, true)
    }

    /// The size of the next lease group (see [`Scheduler::lease_group`]).
    fn group_size(&self, st: &State) -> usize {
        let Some(cost) = st.cost_per_run else { return 1 };
        let threads: usize = st
            .workers
            .iter()
            .filter(|(id, w)| w.alive && !is_local(id))
            .map(|(_, w)| w.threads.clamp(1, MAX_LEASES_PER_WORKER) as usize)
            .sum();
        let share = st.pending.len() / (2 * threads.max(1));
        let mut secs = 0.0;
        let mut n = 0;
        for &i in st.pending.iter().take(share.clamp(1, protocol::MAX_LEASE_GROUP)) {
            n += 1;
            secs += cost * self.plan.tasks[i].weight() as f64;
            if secs >= protocol::LEASE_GROUP_SECS {
                break;
            }
        }
        n.max(1)
    }

    /// The results of lease group `l` arrived (`at`, before they were written): the time
    /// the group took, per run, goes into the cost per run (one sample per group).
    fn measure_cost(st: &mut State, l: &Lease, at: Instant) {
        if l.group_runs == 0 {
            return;
        }
        let sample = at.saturating_duration_since(l.start).as_secs_f64() / l.group_runs as f64;
        st.cost_per_run = Some(match st.cost_per_run {
            Some(c) => c + COST_WEIGHT * (sample - c),
            None => sample,
        });
    }

    fn take(&self, worker: &str, grouped: bool) -> Leased {
        let mut st = self.lock();
        self.expire_locked(&mut st);
        // A coordinator that cannot journal stops. Its own threads end with it (they
        // must, or the process would wait on them forever); remote workers are not told
        // the sweep is done (they wait for a restarted coordinator instead of exiting).
        if st.fatal.is_some() {
            return if is_local(worker) { Leased::Done } else { Leased::Wait };
        }
        if st.finished() {
            return Leased::Done;
        }
        let want = if grouped { self.group_size(&st) } else { 1 };
        if !is_local(worker) {
            // A remote worker gets work only while its liveliness token is present (so its
            // leases return the moment it vanishes), and no more than its threads can run
            // (a group per thread).
            let Some(w) = st.workers.get(worker).filter(|w| w.alive) else { return Leased::Wait };
            let cap = w.threads.clamp(1, MAX_LEASES_PER_WORKER) as usize;
            let groups: std::collections::HashSet<u64> =
                st.leased.values().filter(|l| l.worker == worker).map(|l| l.group).collect();
            if groups.len() >= cap {
                return Leased::Wait;
            }
        }
        // A task done while it was pending (a result from a lease that had expired) is
        // not leased again.
        let mut ids = Vec::with_capacity(want);
        while ids.len() < want {
            match st.pending.pop_front() {
                Some(i) if st.done[i] => {}
                Some(i) => ids.push(i),
                None => break,
            }
        }
        if ids.is_empty() {
            return Leased::Wait;
        }
        // This process's own threads cannot freeze apart from it: their leases never
        // expire (and are never renewed).
        let now = Instant::now();
        let deadline = now + if is_local(worker) { LOCAL_LEASE } else { self.lease_time };
        let group_runs = ids.iter().map(|&i| self.plan.tasks[i].weight()).sum();
        let group = st.next_group;
        st.next_group += 1;
        for &i in &ids {
            st.leased.insert(i, Lease { worker: worker.to_string(), deadline, group, start: now, group_runs });
        }
        if is_local(worker) {
            st.workers.entry(worker.to_string()).or_default().alive = true;
        }
        if grouped {
            st.lease_groups += 1;
            st.grouped_tasks += ids.len() as u64;
        }
        Leased::Tasks(ids)
    }

    /// The tag of task `i`'s lease to `worker`: a keyed hash (SipHash-2-4 under the
    /// journal's secret) that only this coordinator, or one restarted on the same folder,
    /// can make. A renewal must show it to take back a task that is pending again, so a
    /// client cannot take tasks it was never leased by naming them.
    pub fn lease_tag(&self, i: usize, worker: &str) -> u64 {
        use std::hash::{Hash, Hasher};
        #[allow(deprecated)] // std's SipHasher is the keyed PRF needed here; only deprecated as a HashMap hasher.
        let mut h = std::hash::SipHasher::new_with_keys(self.lease_key[0], self.lease_key[1]);
        (self.plan_fp, i as u64, worker).hash(&mut h);
        h.finish()
    }

    /// Like [`Scheduler::lease`], but waits up to `wait` for a task to become free.
    pub fn lease_wait(&self, worker: &str, wait: Duration) -> Leased {
        let until = Instant::now() + wait;
        loop {
            match self.lease(worker) {
                Leased::Wait => {}
                other => return other,
            }
            let now = Instant::now();
            if now >= until {
                return Leased::Wait;
            }
            let st = self.lock();
            // Wake at the earliest lease deadline too: an expired lease frees a task.
            let next_deadline = st.leased.values().map(|l| l.deadline).min().unwrap_or(until).min(until);
            let dt = next_deadline.saturating_duration_since(now).max(Duration::from_millis(1));
            let _ = self.changed.wait_timeout(st, dt).expect("scheduler state");
        }
    }

    /// Registers the details a worker declares (for the status and its lease cap); only a
    /// worker whose token is known is registered.
    pub fn hello(&self, worker: &str, host: &str, threads: u32) {
        let mut st = self.lock();
        if let Some(w) = st.workers.get_mut(worker) {
            w.host = clip(host);
            w.threads = threads;
            w.accepted = true;
        }
    }

    /// Extends `worker`'s leases on `tasks` (task, tag); returns those that are no longer
    /// its own. A task that is pending again (its lease expired, or this coordinator
    /// restarted since) is leased back to the worker still computing it rather than
    /// computed twice, if the tag shows it was leased to that worker.
    pub fn renew(&self, worker: &str, tasks: &[(u64, u64)]) -> Vec<u64> {
        let mut st = self.lock();
        // A lease past its deadline is gone, even if nobody has asked for it yet.
        self.expire_locked(&mut st);
        let deadline = Instant::now() + self.lease_time;
        let mut lost = Vec::new();
        let st = &mut *st;
        // A task pending again is taken back only by a live worker, within its lease cap.
        let mut held = st.leased.values().filter(|l| l.worker == worker).count();
        let cap = st
            .workers
            .get(worker)
            .filter(|w| w.alive)
            .map_or(0, |w| w.threads.clamp(1, MAX_LEASES_PER_WORKER) as usize * protocol::MAX_LEASE_GROUP);
        for &(t, tag) in tasks {
            let i = t as usize;
            if let Some(l) = st.leased.get_mut(&i) {
                if l.worker == worker {
                    l.deadline = deadline;
                } else {
                    lost.push(t);
                }
                continue;
            }
            if i < st.done.len() && !st.done[i] && tag == self.lease_tag(i, worker) && held < cap && st.pending.contains(&i) {
                st.pending.retain(|p| *p != i);
                // Taken back, not leased: its time is not the task's cost. It counts as a
                // group of its own against the worker's threads.
                let group = st.next_group;
                st.next_group += 1;
                st.leased.insert(i, Lease { worker: worker.to_string(), deadline, group, start: Instant::now(), group_runs: 0 });
                held += 1;
            } else {
                lost.push(t);
            }
        }
        lost
    }

    /// Accepts a result record from `worker`: checked (framing, plan, model, task), then
    /// journaled. The record's bytes are appended unchanged. See [`Scheduler::complete_all`].
    pub fn complete(&self, worker: &str, rec: &[u8]) -> Ack {
        self.complete_all(&[(worker, rec)]).pop().expect("one answer")
    }

    /// Accepts result records (worker, record), answering each: decoded and checked off
    /// the lock; journaled together by group commit ([`Scheduler::commit`]) with the
    /// state lock released (leases and renewals go on meanwhile); `Accepted` only once
    /// on disk. A second copy of a result, in the same group or arriving while the first
    /// is being written, is a duplicate.
    pub fn complete_all(&self, items: &[(&str, &[u8])]) -> Vec<Ack> {
        let arrived = Instant::now();
        let checked: Vec<Result<TaskResult, String>> =
            items.iter().map(|(_, rec)| check_result(rec, &self.plan, self.plan_fp)).collect();
        let mut acks: Vec<Option<Ack>> = (0..items.len()).map(|_| None).collect();
        let mut writes: Vec<(usize, usize)> = Vec::new();
        {
            let mut st = self.lock();
            for (k, c) in checked.into_iter().enumerate() {
                acks[k] = match c {
                    Err(e) => {
                        st.rejected += 1;
                        Some(Ack::Rejected(e))
                    }
                    Ok(r) if st.done[r.id as usize] || st.committing.contains(&(r.id as usize)) => {
                        st.duplicates += 1;
                        Some(Ack::Duplicate)
                    }
                    Ok(_) if st.fatal.is_some() => Some(Ack::Retry("the coordinator cannot journal results".into())),
                    Ok(r) => {
                        st.committing.insert(r.id as usize);
                        writes.push((k, r.id as usize));
                        None
                    }
                };
            }
        }
        if !writes.is_empty() {
            let written = self.commit(writes.iter().map(|&(k, i)| (i as u64, items[k].1.to_vec())).collect());
            let mut st = self.lock();
            let mut measured = std::collections::HashSet::new();
            for &(k, i) in &writes {
                st.committing.remove(&i);
                acks[k] = Some(match &written {
                    Ok(()) => {
                        if let Some(l) = st.leased.get(&i).filter(|l| l.worker == items[k].0).cloned()
                            && measured.insert(l.group)
                        {
                            Self::measure_cost(&mut st, &l, arrived);
                        }
                        self.mark_done(&mut st, i, items[k].0);
                        Ack::Accepted
                    }
                    Err(e) => {
                        st.fatal.get_or_insert(e.clone());
                        Ack::Retry(format!("the coordinator cannot journal results: {e}"))
                    }
                });
            }
            self.changed.notify_all();
        }
        acks.into_iter().map(|a| a.expect("every result is answered")).collect()
    }

    /// Journals `recs` (task id, record) durably, in a group: the first caller to find no
    /// write under way writes every record queued so far with one fsync, while the
    /// others queue theirs and wait for the group that holds them. One fsync serves all
    /// the results that arrived during the previous one.
    fn commit(&self, recs: Vec<(u64, Vec<u8>)>) -> Result<(), String> {
        let mut g = self.commits.lock().expect("commits");
        let last = g.next + recs.len() as u64;
        g.next = last;
        g.queue.extend(recs);
        loop {
            if g.settled >= last {
                return match &g.failed {
                    Some((from, e)) if last > *from => Err(e.clone()),
                    _ => Ok(()),
                };
            }
            if !g.writing {
                g.writing = true;
                let (batch, from, upto) = (std::mem::take(&mut g.queue), g.settled, g.next);
                let already = g.failed.is_some();
                drop(g);
                // A panic while writing must not leave `writing` set: every result would
                // wait for a group that never settles.
                let written = if already {
                    Err("an earlier write failed".to_string())
                } else {
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        self.journal.lock().expect("journal").append_all(&batch).map_err(|e| e.to_string())
                    }))
                    .unwrap_or_else(|p| {
                        Err(format!("writing the journal panicked: {}", lbsweep::sweep::task::panic_text(p.as_ref())))
                    })
                };
                g = self.commits.lock().expect("commits");
                g.writing = false;
                g.settled = upto;
                g.batches += 1;
                if let Err(e) = written {
                    g.failed.get_or_insert((from, e));
                }
                self.committed.notify_all();
                continue;
            }
            g = self.committed.wait(g).expect("commits");
        }
    }

    fn mark_done(&self, st: &mut State, i: usize, worker: &str) {
        // Done once: a failure journaled while the task's result was being written (or
        // the other way round) must not count it twice.
        if st.done[i] {
            st.leased.remove(&i);
            return;
        }
        let now = Instant::now();
        st.first_result.get_or_insert(now);
        st.last_result = Some(now);
        let runs = self.plan.tasks[i].weight();
        st.done[i] = true;
        st.done_tasks += 1;
        st.done_runs += runs;
        st.finished_here += 1;
        // A task is leased or pending, not both: the queue is searched only for a task
        // done while pending (its lease had expired).
        if st.leased.remove(&i).is_none() {
            st.pending.retain(|p| *p != i);
        }
        let w = st.workers.entry(worker.to_string()).or_default();
        w.tasks += 1;
        w.runs += runs as u64;
        self.report.advance(runs as u64, st.workers.values().filter(|w| w.alive).count());
        if !st.gated.is_empty() && (0..self.plan.discovery_tasks).all(|t| st.done[t]) {
            self.release_gated(st);
        }
        self.changed.notify_all();
    }

    /// The discovery pass is done: builds its library and hands out the other tasks.
    fn release_gated(&self, st: &mut State) {
        let built = discovery_library(&self.plan, &self.journal.lock().expect("journal"));
        match built {
            Ok(lib) => {
                let n = lib.attractors.len();
                self.println(&format!(
                    "discovery pass done: {n} attractor{} known, the other {} runs stop once they reach one",
                    if n == 1 { "" } else { "s" },
                    self.plan.runs - st.done_runs
                ));
                *self.library.lock().expect("library") = Some(Arc::new(lib));
                let gated = std::mem::take(&mut st.gated);
                let done = &st.done;
                let waiting: Vec<usize> = gated.into_iter().filter(|i| !done[*i]).collect();
                st.pending.extend(waiting);
            }
            Err(e) => st.fatal = Some(format!("the discovery pass cannot be read back: {e}")),
        }
    }

    /// Task `i` as it is handed out: after the discovery pass, with the library's
    /// attractors at the task's Mach numbers.
    pub fn leased_task(&self, i: usize) -> Cow<'_, Task> {
        let task = &self.plan.tasks[i];
        match self.library_part(i) {
            Some((_, part)) => {
                let mut t = task.clone();
                t.library = Some((*part).clone());
                Cow::Owned(t)
            }
            None => Cow::Borrowed(task),
        }
    }

    /// Task `i` for the remote `worker`: the task without its attractor library, and the
    /// library's digest (the worker fetches a library it lacks: [`Scheduler::library`]).
    pub fn leased_task_for(&self, i: usize, worker: &str) -> (Task, Option<u64>) {
        let digest = self.library_part(i).map(|(d, _)| d);
        if digest.is_some() {
            self.lock().workers.entry(clip(worker)).or_default().libraries_by_reference += 1;
        }
        (self.plan.tasks[i].clone(), digest)
    }

    /// The part of the library task `i` needs (its Mach numbers' attractors) and its
    /// digest; None before the discovery pass is done and for its own tasks. Each part is
    /// made and hashed once per set of Mach numbers.
    fn library_part(&self, i: usize) -> Option<(u64, Arc<Library>)> {
        if i < self.plan.discovery_tasks {
            return None;
        }
        let lib = self.library.lock().expect("library").clone()?;
        let machs: Vec<f64> = self.plan.tasks[i].runs.iter().map(|r| r.mach).collect();
        let key: Vec<u64> = machs.iter().map(|m| m.to_bits()).collect();
        let mut parts = self.by_digest.lock().expect("libraries");
        if let Some(d) = parts.0.get(&key).copied() {
            return Some((d, parts.1[&d].clone()));
        }
        let part = Arc::new(lib.only_at(&machs));
        let d = part.digest();
        parts.0.insert(key, d);
        parts.1.insert(d, part.clone());
        Some((d, part))
    }

    /// The library of `digest` that a leased task named, for `worker` (counted: each
    /// worker fetches each library once).
    pub fn library(&self, worker: &str, digest: u64) -> Option<Arc<Library>> {
        let lib = self.by_digest.lock().expect("libraries").1.get(&digest).cloned()?;
        self.lock().workers.entry(clip(worker)).or_default().libraries_sent += 1;
        Some(lib)
    }

    /// Records that task `task` failed on `worker`. After [`MAX_FAILURES`] (different
    /// workers, or in all) it is journaled as failed rows; before, it is leased again.
    pub fn fail(&self, worker: &str, task: u64, error: &str) -> Ack {
        let i = task as usize;
        let mut st = self.lock();
        if i >= st.done.len() {
            st.rejected += 1;
            return Ack::Rejected(format!("task {task} is not in the plan"));
        }
        // A result of it is being written: it is not failing.
        if st.done[i] || st.committing.contains(&i) {
            return Ack::Duplicate;
        }
        if st.fatal.is_some() {
            return Ack::Retry("the coordinator cannot journal results".into());
        }
        // Only the worker holding the lease can report that the task failed on it (three
        // reports of anyone else's would turn any task into failed rows).
        if !st.leased.get(&i).is_some_and(|l| l.worker == worker) {
            return Ack::Rejected(format!("task {task} is not leased to {worker}"));
        }
        st.leased.remove(&i);
        let attempts = st.failures.entry(i).or_default();
        attempts.push((worker.to_string(), error.to_string()));
        let mut distinct: Vec<&str> = attempts.iter().map(|a| a.0.as_str()).collect();
        distinct.sort();
        distinct.dedup();
        if distinct.len() >= MAX_FAILURES || attempts.len() >= MAX_FAILURES {
            let why = format!("failed on {} workers: {}", distinct.len(), attempts.last().map(|a| a.1.as_str()).unwrap_or(""));
            if let Err(e) = self.fail_now(&mut st, i, worker, &why) {
                return Ack::Rejected(e);
            }
        } else if !st.leased.contains_key(&i) && !st.pending.contains(&i) {
            st.pending.push_front(i);
            self.changed.notify_all();
        }
        Ack::Accepted
    }

    /// Journals task `i` as failed rows carrying `why` and marks it done.
    fn fail_now(&self, st: &mut State, i: usize, worker: &str, why: &str) -> Result<(), String> {
        let rec = protocol::frame(RecordKind::TaskResult, self.plan_fp, &failed_result(&self.plan.tasks[i], why))
            .expect("failed rows encode");
        if let Err(e) = self.journal.lock().expect("journal").append(i as u64, &rec) {
            st.fatal = Some(e.to_string());
            self.changed.notify_all();
            return Err(e.to_string());
        }
        st.failed_tasks += 1;
        self.mark_done(st, i, worker);
        Ok(())
    }

    /// A worker vanished (its liveliness token is gone): its leases return to pending now.
    /// A task whose workers vanish while computing it, [`MAX_VANISHED`] different ones, is
    /// taken to kill them (an abort, a stack overflow, memory) and written as failed rows.
    pub fn worker_gone(&self, worker: &str) {
        let mut st = self.lock();
        let mut mine: Vec<usize> = st.leased.iter().filter(|(_, l)| l.worker == worker).map(|(i, _)| *i).collect();
        mine.sort_unstable();
        for i in mine.into_iter().rev() {
            st.leased.remove(&i);
            // Its result arrived and is being written: nothing to take back.
            if st.committing.contains(&i) {
                continue;
            }
            st.released += 1;
            let lost = st.vanished.entry(i).or_default();
            if !lost.iter().any(|w| w == worker) {
                lost.push(worker.to_string());
            }
            let n = lost.len();
            if n >= MAX_VANISHED {
                let why = format!("{n} workers vanished while computing it (a crash or out of memory?)");
                // A journal failure here is recorded as fatal and stops the sweep.
                let _ = self.fail_now(&mut st, i, worker, &why);
            } else {
                st.pending.push_front(i);
            }
        }
        if let Some(w) = st.workers.get_mut(worker) {
            w.alive = false;
        }
        self.changed.notify_all();
    }

    fn expire_locked(&self, st: &mut State) {
        let now = Instant::now();
        let mut late: Vec<usize> = st.leased.iter().filter(|(_, l)| l.deadline <= now).map(|(i, _)| *i).collect();
        late.sort_unstable();
        if late.is_empty() {
            return;
        }
        for i in late.into_iter().rev() {
            st.leased.remove(&i);
            st.pending.push_front(i);
            st.released += 1;
        }
        self.changed.notify_all();
    }

    /// A worker's liveliness token appeared. At most [`MAX_WORKERS`] are tracked: when the
    /// table is full, a vanished worker holding no lease makes room (one that computed
    /// nothing first), so churn over days or a flood of tokens never locks new workers out.
    pub fn worker_alive(&self, worker: &str) {
        let mut st = self.lock();
        let id = clip(worker);
        if st.workers.len() >= MAX_WORKERS && !st.workers.contains_key(&id) {
            let holding: std::collections::BTreeSet<&String> = st.leased.values().map(|l| &l.worker).collect();
            let victim = st
                .workers
                .iter()
                .filter(|(k, w)| !w.alive && !holding.contains(k))
                .min_by_key(|(_, w)| w.tasks)
                .map(|(k, _)| k.clone());
            match victim {
                Some(k) => {
                    st.workers.remove(&k);
                }
                None => return,
            }
        }
        st.workers.entry(id).or_default().alive = true;
        self.changed.notify_all();
    }

    /// Is `worker`'s liveliness token present?
    pub fn is_alive(&self, worker: &str) -> bool {
        self.lock().workers.get(worker).is_some_and(|w| w.alive)
    }

    /// Remote workers whose token is alive.
    pub fn remote_alive(&self) -> Vec<String> {
        self.lock().workers.iter().filter(|(id, w)| w.alive && !id.starts_with("local-")).map(|(id, _)| id.clone()).collect()
    }

    /// Prints a line for the user (above the progress bar).
    pub fn println(&self, line: &str) {
        self.report.line(line);
    }

    /// Counts a worker refused for its arithmetic (each worker once; the set is bounded).
    pub fn count_arithmetic_refusal(&self, worker: &str) {
        let mut st = self.lock();
        st.rejected += 1;
        if st.arithmetic_refused.len() < MAX_WORKERS {
            st.arithmetic_refused.insert(clip(worker));
        }
        Self::note_refused(&mut st, worker);
    }

    /// Counts a worker whose message was refused (another build, protocol or plan), so
    /// the summary tells refused workers from those that took part.
    pub fn count_refused_worker(&self, worker: &str) {
        Self::note_refused(&mut self.lock(), worker);
    }

    fn note_refused(st: &mut State, worker: &str) {
        if st.refused.len() < MAX_WORKERS {
            st.refused.insert(clip(worker));
        }
    }

    /// Counts a message that was refused before it reached the scheduler (malformed,
    /// another sweep, other code).
    pub fn count_rejected(&self) {
        self.lock().rejected += 1;
    }

    /// Blocks until every task is done, the journal failed, or the test hook's count was
    /// reached. Err if the sweep cannot complete.
    pub fn wait(&self) -> Result<(), Error> {
        let mut st = self.lock();
        while !st.finished() {
            st = self.changed.wait_timeout(st, Duration::from_millis(200)).expect("scheduler state").0;
            self.expire_locked(&mut st);
        }
        self.report.finish();
        if let Some(e) = &st.fatal {
            return Err(Error::Internal(format!(
                "the journal cannot be written, the sweep stops: {e}; every result journaled before is kept: \
                 free space (or fix the folder) and run the same command again to resume"
            )));
        }
        if st.done_tasks < st.done.len() {
            return Err(Error::Internal(format!(
                "stopped after {} tasks (--stop-after); run the same command again to resume",
                st.finished_here
            )));
        }
        Ok(())
    }

    /// The journal, to read the finished sweep back (its index covers every task then).
    pub fn journal(&self) -> std::sync::MutexGuard<'_, Journal> {
        self.journal.lock().expect("journal")
    }

    pub fn snapshot(&self) -> Snapshot {
        let st = self.lock();
        Snapshot {
            done_runs: st.done_runs,
            total_runs: self.plan.runs,
            done_tasks: st.done_tasks,
            total_tasks: st.done.len(),
            leased: st.leased.len(),
            released: st.released,
            duplicates: st.duplicates,
            rejected: st.rejected,
            failed_tasks: st.failed_tasks,
            arithmetic_refused: st.arithmetic_refused.len(),
            refused_workers: st.refused.iter().filter(|id| !st.workers.get(*id).is_some_and(|w| w.accepted)).count(),
            workers: st.workers.clone(),
            elapsed_s: self.started.elapsed().as_secs_f64(),
            session_runs: st.done_runs - self.runs_at_start,
            journal_writes: self.commits.lock().expect("commits").batches,
            results_span_s: st.first_result.zip(st.last_result).map_or(0.0, |(a, b)| (b - a).as_secs_f64()),
            lease_groups: st.lease_groups,
            grouped_tasks: st.grouped_tasks,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::status::STATUS_WORKERS;
    use super::*;
    use lbsweep::sweep::{RunStatus, SweepSpec, execute};

    fn scheduler(name: &str, lease: Duration) -> (Scheduler, std::path::PathBuf) {
        let (s, d) = scheduler_of(name, lease, "mach_values = [0.31, 0.315, 0.32]");
        // The workers of these tests, as their liveliness tokens and lease requests make them.
        for w in ["a", "b", "c", "slow", "gone", "fast", "x", "w", "other"] {
            s.worker_alive(w);
            s.hello(w, "host", 8);
        }
        (s, d)
    }

    /// A scheduler of one task per Mach value of `mach` (a line of `[bifurcation]`), no workers.
    fn scheduler_of(name: &str, lease: Duration, mach: &str) -> (Scheduler, std::path::PathBuf) {
        let spec =
            SweepSpec::parse(&format!("[run]\ntransient = 10.0\nrecord = 20.0\n[bifurcation]\n{mach}\nchunk = 1\n"), "t.toml")
                .unwrap();
        let d = std::env::temp_dir().join(format!("lbsweep-sched-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let plan = Arc::new(Plan::new(&spec));
        let journal = Journal { writer: crate::engine::journal::Writer::new(&d), index: crate::engine::journal::load(&d, &plan) };
        (Scheduler::new(plan, journal, lease, [1, 2], None, Box::new(crate::progress::Quiet)).unwrap(), d)
    }

    fn record_of(s: &Scheduler, i: usize) -> Vec<u8> {
        protocol::frame(RecordKind::TaskResult, s.plan_fp, &execute(&s.leased_task(i))).unwrap()
    }

    #[test]
    fn a_task_failing_on_three_workers_becomes_failed_rows_and_the_sweep_ends() {
        let (s, d) = scheduler("fail", Duration::from_secs(60));
        for w in ["a", "b", "c"] {
            let Leased::Tasks(v) = s.lease(w) else { panic!("a task for {w}") };
            let i = v[0];
            assert_eq!(i, 0, "a failed task is leased again first");
            assert_eq!(s.fail(w, 0, "boom"), Ack::Accepted);
        }
        for i in [1, 2] {
            assert_eq!(s.lease("a"), Leased::Tasks(vec![i]));
            assert_eq!(s.complete("a", &record_of(&s, i)), Ack::Accepted);
        }
        assert_eq!(s.lease("a"), Leased::Done);
        s.wait().unwrap();
        let loaded = crate::engine::journal::load(&d, &s.plan);
        let failed = loaded.read(0, &s.plan).unwrap();
        // (Compared as text: the failed rows hold NaN, which equals nothing.)
        let indexed = s.journal().index.read(0, &s.plan).unwrap();
        assert_eq!(format!("{indexed:?}"), format!("{failed:?}"), "the running index knows the appended record");
        let r = &failed.runs[0];
        assert!(matches!(&r.status, RunStatus::Failed(m) if m.contains("failed on 3 workers: boom")), "{:?}", r.status);
        assert_eq!(s.snapshot().failed_tasks, 1);
    }

    #[test]
    fn leases_return_on_expiry_or_when_the_worker_vanishes_and_duplicates_are_dropped() {
        let (s, _d) = scheduler("lease", Duration::from_millis(600));
        assert_eq!(s.lease("slow"), Leased::Tasks(vec![0]));
        assert_eq!(s.lease("gone"), Leased::Tasks(vec![1]));
        s.worker_gone("gone");
        assert_eq!(s.lease("fast"), Leased::Tasks(vec![1]), "the vanished worker's task is pending again at once");
        assert_eq!(s.lease("fast"), Leased::Tasks(vec![2]));
        assert_eq!(s.lease("fast"), Leased::Wait, "task 0 is still leased to the slow worker");
        for i in [1, 2] {
            assert_eq!(s.complete("fast", &record_of(&s, i)), Ack::Accepted);
        }
        std::thread::sleep(Duration::from_millis(800));
        assert_eq!(s.lease("fast"), Leased::Tasks(vec![0]), "the expired lease went back to pending");
        assert_eq!(
            s.renew("slow", &[(0, s.lease_tag(0, "slow")), (99, 0)]),
            vec![0, 99],
            "a lease another worker holds now is not renewed"
        );
        let rec = record_of(&s, 0);
        assert_eq!(s.complete("fast", &rec), Ack::Accepted);
        assert_eq!(s.complete("slow", &rec), Ack::Duplicate, "the slow worker's late result is dropped");
        assert!(matches!(s.complete("x", b"garbage"), Ack::Rejected(_)));
        let snap = s.snapshot();
        assert_eq!((snap.released, snap.duplicates, snap.rejected), (2, 1, 1));
        assert_eq!(s.lease("fast"), Leased::Done);
    }

    #[test]
    fn a_renewal_of_a_pending_task_leases_it_back_to_the_worker_computing_it() {
        // As after a coordinator restart: every unfinished task is pending, and a worker
        // renews the one it was computing.
        let (s, _d) = scheduler("adopt", Duration::from_secs(60));
        assert_eq!(s.renew("x", &[(1, 12345), (2, s.lease_tag(2, "w"))]), vec![1, 2], "no tag of its own, no task");
        assert_eq!(s.renew("w", &[(1, s.lease_tag(1, "w"))]), Vec::<u64>::new(), "adopted, not lost");
        assert_eq!(s.lease("other"), Leased::Tasks(vec![0]));
        assert_eq!(s.lease("other"), Leased::Tasks(vec![2]), "task 1 is the renewing worker's");
        assert_eq!(s.lease("other"), Leased::Wait);
        assert_eq!(s.renew("other", &[(1, s.lease_tag(1, "other"))]), vec![1], "and no one else's");
    }

    #[test]
    fn the_status_lists_a_bounded_number_of_workers() {
        let (s, _d) = scheduler("status", Duration::from_secs(60));
        for k in 0..(STATUS_WORKERS + 50) {
            s.worker_alive(&format!("fake-{k}"));
        }
        let json = s.snapshot().to_json("t");
        assert_eq!(json.matches("\"id\":").count(), STATUS_WORKERS, "{json}");
        assert!(json.contains(&format!("\"workers_alive\":{}", STATUS_WORKERS + 50 + 9)), "{json}");
        for k in 0..MAX_WORKERS {
            s.worker_alive(&format!("flood-{k}"));
        }
        assert!(s.snapshot().workers.len() <= MAX_WORKERS, "the worker table is bounded");
        // Once they vanish, a new worker still finds room.
        for k in 0..MAX_WORKERS {
            s.worker_gone(&format!("flood-{k}"));
        }
        s.worker_alive("late");
        assert!(s.is_alive("late"), "vanished workers make room");
        assert!(s.snapshot().workers.len() <= MAX_WORKERS);
    }

    #[test]
    fn only_the_lease_holder_can_report_a_failure() {
        let (s, _d) = scheduler("fail-holder", Duration::from_secs(60));
        assert_eq!(s.lease("a"), Leased::Tasks(vec![0]));
        for _ in 0..5 {
            assert!(matches!(s.fail("x", 0, "forged"), Ack::Rejected(_)), "not leased to x");
            assert!(matches!(s.fail("x", 1, "forged"), Ack::Rejected(_)), "not leased at all");
        }
        assert_eq!(s.snapshot().failed_tasks, 0);
        assert_eq!(s.fail("a", 0, "real"), Ack::Accepted);
    }

    #[test]
    fn remote_workers_need_a_token_and_hold_no_more_leases_than_threads() {
        let (s, _d) = scheduler("caps", Duration::from_secs(60));
        assert_eq!(s.lease("stranger"), Leased::Wait, "a worker without a token gets no work");
        s.hello("stranger", "h", 64);
        assert_eq!(s.lease("stranger"), Leased::Wait, "declaring itself is not enough");
        s.worker_alive("two");
        s.hello("two", "h", 2);
        assert_eq!(s.lease("two"), Leased::Tasks(vec![0]));
        assert_eq!(s.lease("two"), Leased::Tasks(vec![1]));
        assert_eq!(s.lease("two"), Leased::Wait, "two threads, two leases");
        assert_eq!(s.lease("local-0"), Leased::Tasks(vec![2]), "local threads need no token");
        s.worker_gone("two");
        assert_eq!(s.lease("two"), Leased::Wait, "a vanished worker gets no work");
        assert_eq!(s.snapshot().leased, 1);
    }

    #[test]
    fn lease_groups_hold_about_two_seconds_of_measured_work_and_keep_the_tail_balanced() {
        let (s, _d) = scheduler_of("groups", Duration::from_secs(60), "mach = { from = 0.31, to = 0.33, points = 200 }");
        s.worker_alive("g");
        s.hello("g", "h", 1);
        let group = |w: &str| match s.lease_group(w) {
            Leased::Tasks(v) => v,
            other => panic!("{other:?}"),
        };
        assert_eq!(group("g"), vec![0], "one task until a cost is measured");
        assert_eq!(s.lease_group("g"), Leased::Wait, "one thread, one group");
        let cost = |s: &Scheduler| s.lock().cost_per_run;
        assert_eq!(s.complete("g", &record_of(&s, 0)), Ack::Accepted);
        assert!(cost(&s).is_some_and(|c| c > 0.0), "the result's time is measured");
        // 0.1 s per run, one run per task: 20 tasks make the group's 2 s.
        s.lock().cost_per_run = Some(0.1);
        assert_eq!(group("g"), (1..21).collect::<Vec<_>>(), "the next tasks in plan order");
        // The cap counts groups, whatever their size: a cheaper cost now does not let the
        // one thread take a second group.
        s.lock().cost_per_run = Some(1.0);
        assert_eq!(s.lease_group("g"), Leased::Wait, "one thread, one group");
        // Cheap tasks: the group is capped, and takes no more than half of what is pending
        // per thread. 199 pending (g's group back in the queue), one thread: 64.
        s.lock().cost_per_run = Some(1e-6);
        s.worker_gone("g");
        s.worker_alive("g2");
        s.hello("g2", "h", 1);
        assert_eq!(group("g2").len(), protocol::MAX_LEASE_GROUP);
        // 135 pending over 1 + 63 threads: one task each, so every thread gets work.
        s.worker_alive("many");
        s.hello("many", "h", 63);
        assert_eq!(group("many").len(), 1);
    }

    #[test]
    fn a_task_done_while_pending_is_not_leased_again() {
        let (s, _d) = scheduler("done-pending", Duration::from_millis(1));
        assert_eq!(s.lease("a"), Leased::Tasks(vec![0]));
        std::thread::sleep(Duration::from_millis(5));
        // The lease expired (task 0 pending again) and then its result arrived.
        assert_eq!(s.lease("b"), Leased::Tasks(vec![0]), "the expired lease is pending again");
        assert_eq!(s.complete("b", &record_of(&s, 0)), Ack::Accepted);
        s.lock().pending.push_front(0);
        assert_eq!(s.lease("c"), Leased::Tasks(vec![1]), "done, so skipped");
    }
}
