//! The lease state machine: which task is held back, pending, leased (to whom, until
//! when), being written, or done, and who may take, renew, fail or finish it. Pure: no
//! I/O, no journal, no clock (every time is passed in), no lock; the facade
//! ([`super::Scheduler`]) holds it under the lease lock and does the writing.
//!
//! A task is held (after the discovery pass, until the pass is done: the early exit) →
//! pending → leased (worker, deadline) → in flight (its result, or its failed rows, being
//! written) → done. A result for a task done or in flight is a duplicate (at-least-once
//! delivery: a slow worker finishing a re-leased task). A lease returns to pending when
//! its worker vanishes or its deadline passes without a renewal. A task that fails on
//! [`MAX_FAILURES`] workers, or that many times in all (a deterministic failure cannot
//! loop), or whose workers vanish [`MAX_VANISHED`] times, is to be written as failed rows.

use std::collections::{BTreeSet, HashMap, HashSet, VecDeque};
use std::time::{Duration, Instant};

use lbsweep::protocol::{self, Ack};

use super::super::status::Snapshot;
use super::sizing::Cost;
use super::tags::Tags;
use super::workers::{Workers, is_local};

/// Attempts after which a failing task is written as failed rows.
pub const MAX_FAILURES: usize = 3;

/// Distinct workers vanishing with a task after which it is written as failed rows (more
/// than [`MAX_FAILURES`]: a worker killed for reasons of its own is not the task's fault).
pub const MAX_VANISHED: usize = 5;

/// The lease of a local thread: a year (it ends with the process).
pub const LOCAL_LEASE: Duration = Duration::from_secs(365 * 24 * 3600);

/// What a lease request gets.
#[derive(Debug, Clone, PartialEq)]
pub enum Leased {
    /// Compute the tasks with these indices in the plan, in turn: one from a plain lease,
    /// a lease group from a grouped one.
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

/// The discovery gate: the tasks after the discovery pass are held until it is done, and
/// released only once its library is installed (the caller builds it in between).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Gate {
    Closed,
    /// The pass is done; the library is being built.
    Opening,
    Open,
}

/// What a failure report leads to.
#[derive(Debug, PartialEq)]
pub enum Failing {
    /// The answer, nothing to write.
    Answer(Ack),
    /// The task failed for good: write its failed rows carrying this error (it is in
    /// flight until [`Leases::failed_written`]).
    Write(String),
}

/// What finishing tasks did, for the caller to report.
#[derive(Debug, Default, PartialEq)]
pub struct Settled {
    /// Tasks newly done and their runs.
    pub tasks: usize,
    pub runs: u64,
    /// The discovery pass is now done: build its library, then [`Leases::open_gate`].
    pub discovered: bool,
}

/// The state of every task of a sweep, and of its workers.
pub struct Leases {
    /// Runs per task (its weight: the cost a group is sized by, the progress it makes).
    weights: Vec<usize>,
    discovery_tasks: usize,
    pending: VecDeque<usize>,
    /// Tasks after the discovery pass, held back until it is done (early exit).
    held: Vec<usize>,
    gate: Gate,
    leased: HashMap<usize, Lease>,
    /// Tasks whose result or failed rows are being written.
    in_flight: HashSet<usize>,
    done: Vec<bool>,
    done_tasks: usize,
    done_runs: usize,
    runs_at_start: usize,
    /// Failed attempts per task: (worker, error).
    failures: HashMap<usize, Vec<(String, String)>>,
    /// Workers that vanished while holding a task.
    vanished: HashMap<usize, Vec<String>>,
    workers: Workers,
    released: u64,
    duplicates: u64,
    rejected: u64,
    failed_tasks: u64,
    /// Tasks finished by this process (for the `--stop-after` test hook).
    finished_here: usize,
    stop_after: Option<usize>,
    /// A write failed: the sweep cannot go on.
    fatal: Option<String>,
    /// When this session's first and last results were written.
    first_result: Option<Instant>,
    last_result: Option<Instant>,
    cost: Cost,
    /// The id of the next lease group.
    next_group: u64,
    /// Lease groups handed out, and the tasks in them.
    lease_groups: u64,
    grouped_tasks: u64,
    /// Something a waiter may be waiting for changed (a task pending, the sweep ended).
    wake: bool,
}

impl Leases {
    /// The tasks of a sweep with `weights[i]` runs in task `i`, those in `journaled` done
    /// already; with a discovery pass (tasks `0..discovery_tasks`) not done yet, the
    /// others are held until it is.
    pub fn new(
        weights: Vec<usize>,
        journaled: impl IntoIterator<Item = u64>,
        discovery_tasks: usize,
        stop_after: Option<usize>,
    ) -> Leases {
        let n = weights.len();
        let mut done = vec![false; n];
        let (mut done_tasks, mut done_runs) = (0, 0);
        for id in journaled {
            let i = id as usize;
            if i < n && !done[i] {
                done[i] = true;
                done_tasks += 1;
                done_runs += weights[i];
            }
        }
        let d = discovery_tasks;
        let discovered = (0..d).all(|i| done[i]);
        let pending = (0..n).filter(|i| !done[*i] && (discovered || *i < d)).collect();
        let held = if discovered { Vec::new() } else { (d..n).filter(|i| !done[*i]).collect() };
        Leases {
            weights,
            discovery_tasks: d,
            pending,
            held,
            gate: if discovered { Gate::Open } else { Gate::Closed },
            leased: HashMap::new(),
            in_flight: HashSet::new(),
            done,
            done_tasks,
            done_runs,
            runs_at_start: done_runs,
            failures: HashMap::new(),
            vanished: HashMap::new(),
            workers: Workers::default(),
            released: 0,
            duplicates: 0,
            rejected: 0,
            failed_tasks: 0,
            finished_here: 0,
            stop_after,
            fatal: None,
            first_result: None,
            last_result: None,
            cost: Cost::default(),
            next_group: 0,
            lease_groups: 0,
            grouped_tasks: 0,
            wake: false,
        }
    }

    /// Whether waiters should be woken since the last call (and clears it).
    pub fn woke(&mut self) -> bool {
        std::mem::take(&mut self.wake)
    }

    /// The discovery pass is done (or there is none) and its library may be used.
    pub fn discovered(&self) -> bool {
        self.gate == Gate::Open
    }

    /// Every task is done, a write failed, or the test hook's count was reached.
    pub fn finished(&self) -> bool {
        self.complete() || self.fatal.is_some() || self.stop_after.is_some_and(|n| self.finished_here >= n)
    }

    /// Every task is done.
    pub fn complete(&self) -> bool {
        self.done_tasks == self.done.len()
    }

    /// Why the sweep cannot go on, if it cannot.
    pub fn fatal(&self) -> Option<&str> {
        self.fatal.as_deref()
    }

    pub fn finished_here(&self) -> usize {
        self.finished_here
    }

    pub fn done_runs(&self) -> usize {
        self.done_runs
    }

    /// Leases pending tasks to `worker` at `now`: one, or (`grouped`) a lease group sized
    /// by the cost measured so far ([`Cost::group_size`]). A remote worker gets work only
    /// while its liveliness token is present (so its leases return the moment it
    /// vanishes), and no more groups than its threads; its leases last `lease_time`, a
    /// local thread's [`LOCAL_LEASE`] (it cannot freeze apart from this process).
    pub fn take(&mut self, worker: &str, grouped: bool, now: Instant, lease_time: Duration) -> Leased {
        self.expire(now);
        // A coordinator that cannot journal stops. Its own threads end with it (they
        // must, or the process would wait on them forever); remote workers are not told
        // the sweep is done (they wait for a restarted coordinator instead of exiting).
        if self.fatal.is_some() {
            return if is_local(worker) { Leased::Done } else { Leased::Wait };
        }
        if self.finished() {
            return Leased::Done;
        }
        let want = if grouped { self.group_size() } else { 1 };
        if !is_local(worker) {
            let Some(cap) = self.workers.cap(worker) else { return Leased::Wait };
            let groups: HashSet<u64> = self.leased.values().filter(|l| l.worker == worker).map(|l| l.group).collect();
            if groups.len() >= cap {
                return Leased::Wait;
            }
        }
        // A task done while it was pending (a result from a lease that had expired) is
        // not leased again.
        let mut ids = Vec::with_capacity(want);
        while ids.len() < want {
            match self.pending.pop_front() {
                Some(i) if self.done[i] => {}
                Some(i) => ids.push(i),
                None => break,
            }
        }
        if ids.is_empty() {
            return Leased::Wait;
        }
        let deadline = now + if is_local(worker) { LOCAL_LEASE } else { lease_time };
        let group_runs = ids.iter().map(|&i| self.weights[i]).sum();
        let group = self.next_group;
        self.next_group += 1;
        for &i in &ids {
            self.leased.insert(i, Lease { worker: worker.to_string(), deadline, group, start: now, group_runs });
        }
        if is_local(worker) {
            self.workers.local_alive(worker);
        }
        if grouped {
            self.lease_groups += 1;
            self.grouped_tasks += ids.len() as u64;
        }
        Leased::Tasks(ids)
    }

    /// The size of the next lease group.
    fn group_size(&self) -> usize {
        self.cost.group_size(self.pending.len(), self.pending.iter().map(|&i| self.weights[i]), self.workers.remote_threads())
    }

    /// The earliest lease deadline (an expiry frees a task then).
    pub fn next_deadline(&self) -> Option<Instant> {
        self.leased.values().map(|l| l.deadline).min()
    }

    /// Leases past their deadline at `now` return to pending, first in the queue.
    pub fn expire(&mut self, now: Instant) {
        let mut late: Vec<usize> = self.leased.iter().filter(|(_, l)| l.deadline <= now).map(|(i, _)| *i).collect();
        if late.is_empty() {
            return;
        }
        late.sort_unstable();
        for i in late.into_iter().rev() {
            self.leased.remove(&i);
            self.pending.push_front(i);
            self.released += 1;
        }
        self.wake = true;
    }

    /// Extends `worker`'s leases on `tasks` (task, tag) to `now + lease_time`; returns
    /// those that are no longer its own. A task that is pending again (its lease expired,
    /// or the coordinator restarted since) is leased back to the worker still computing
    /// it rather than computed twice, if its tag (`tags`) shows it was leased to that
    /// worker, and only to a live worker within its lease cap.
    pub fn renew(&mut self, worker: &str, tasks: &[(u64, u64)], now: Instant, lease_time: Duration, tags: &Tags) -> Vec<u64> {
        // A lease past its deadline is gone, even if nobody has asked for it yet.
        self.expire(now);
        let deadline = now + lease_time;
        let mut lost = Vec::new();
        let mut held = self.leased.values().filter(|l| l.worker == worker).count();
        let cap = self.workers.cap(worker).map_or(0, |c| c * protocol::MAX_LEASE_GROUP);
        for &(t, tag) in tasks {
            let i = t as usize;
            if let Some(l) = self.leased.get_mut(&i) {
                if l.worker == worker {
                    l.deadline = deadline;
                } else {
                    lost.push(t);
                }
                continue;
            }
            if i < self.done.len() && !self.done[i] && tag == tags.tag(i, worker) && held < cap && self.pending.contains(&i) {
                self.pending.retain(|p| *p != i);
                // Taken back, not leased: its time is not the task's cost. It counts as a
                // group of its own against the worker's threads.
                let group = self.next_group;
                self.next_group += 1;
                self.leased.insert(i, Lease { worker: worker.to_string(), deadline, group, start: now, group_runs: 0 });
                held += 1;
            } else {
                lost.push(t);
            }
        }
        lost
    }

    /// A result arrived for task `checked` (or failed its checks): its answer now
    /// (rejected, duplicate, retry), or None: it is in flight, to be written, and a second
    /// copy meanwhile is a duplicate.
    pub fn admit(&mut self, checked: Result<usize, String>) -> Option<Ack> {
        match checked {
            Err(e) => {
                self.rejected += 1;
                Some(Ack::Rejected(e))
            }
            Ok(i) if self.done[i] || self.in_flight.contains(&i) => {
                self.duplicates += 1;
                Some(Ack::Duplicate)
            }
            Ok(_) if self.fatal.is_some() => Some(Ack::Retry("the coordinator cannot journal results".into())),
            Ok(i) => {
                self.in_flight.insert(i);
                None
            }
        }
    }

    /// The results admitted for `writes` (task, worker), which arrived at `arrived`, were
    /// written (`written` Ok) at `now`, or could not be: each one's answer. A lease group
    /// whose results are written is one sample of the cost per run.
    pub fn results_written(
        &mut self,
        writes: &[(usize, &str)],
        written: &Result<(), String>,
        arrived: Instant,
        now: Instant,
    ) -> (Vec<Ack>, Settled) {
        let mut settled = Settled::default();
        let mut measured = HashSet::new();
        let mut acks = Vec::with_capacity(writes.len());
        for &(i, worker) in writes {
            self.in_flight.remove(&i);
            acks.push(match written {
                Ok(()) => {
                    if let Some(l) = self.leased.get(&i).filter(|l| l.worker == worker)
                        && measured.insert(l.group)
                    {
                        self.cost.measure(l.start, arrived, l.group_runs);
                    }
                    self.mark_done(i, worker, now, &mut settled);
                    Ack::Accepted
                }
                Err(e) => {
                    self.fatal.get_or_insert(e.clone());
                    Ack::Retry(format!("the coordinator cannot journal results: {e}"))
                }
            });
        }
        self.wake = true;
        (acks, settled)
    }

    fn mark_done(&mut self, i: usize, worker: &str, now: Instant, settled: &mut Settled) {
        // Done once: a task is in flight once at a time, but a result of it may be
        // journaled from a lease that had expired.
        if self.done[i] {
            self.leased.remove(&i);
            return;
        }
        self.first_result.get_or_insert(now);
        self.last_result = Some(now);
        let runs = self.weights[i];
        self.done[i] = true;
        self.done_tasks += 1;
        self.done_runs += runs;
        self.finished_here += 1;
        // A task is leased or pending, not both: the queue is searched only for a task
        // done while pending (its lease had expired).
        if self.leased.remove(&i).is_none() {
            self.pending.retain(|p| *p != i);
        }
        self.workers.credit(worker, runs);
        settled.tasks += 1;
        settled.runs += runs as u64;
        if self.gate == Gate::Closed && !self.held.is_empty() && (0..self.discovery_tasks).all(|t| self.done[t]) {
            self.gate = Gate::Opening;
            settled.discovered = true;
        }
        self.wake = true;
    }

    /// The discovery pass's library is installed: the held tasks are pending now.
    pub fn open_gate(&mut self) {
        let held = std::mem::take(&mut self.held);
        let done = &self.done;
        self.pending.extend(held.into_iter().filter(|i| !done[*i]));
        self.gate = Gate::Open;
        self.wake = true;
    }

    /// The discovery pass's library cannot be built: the sweep stops.
    pub fn gate_failed(&mut self, why: &str) {
        self.fatal = Some(format!("the discovery pass cannot be read back: {why}"));
        self.wake = true;
    }

    /// Task `task` failed on `worker`, with `error`. Counted only from the worker holding
    /// its lease (three reports of anyone else's would turn any task into failed rows);
    /// after [`MAX_FAILURES`] (different workers, or in all) its failed rows are to be
    /// written; before, it is pending again, first in the queue.
    pub fn fail(&mut self, worker: &str, task: u64, error: &str) -> Failing {
        let i = task as usize;
        if i >= self.done.len() {
            self.rejected += 1;
            return Failing::Answer(Ack::Rejected(format!("task {task} is not in the plan")));
        }
        // A result of it is being written: it is not failing.
        if self.done[i] || self.in_flight.contains(&i) {
            return Failing::Answer(Ack::Duplicate);
        }
        if self.fatal.is_some() {
            return Failing::Answer(Ack::Retry("the coordinator cannot journal results".into()));
        }
        if !self.leased.get(&i).is_some_and(|l| l.worker == worker) {
            return Failing::Answer(Ack::Rejected(format!("task {task} is not leased to {worker}")));
        }
        self.leased.remove(&i);
        let attempts = self.failures.entry(i).or_default();
        attempts.push((worker.to_string(), error.to_string()));
        let mut distinct: Vec<&str> = attempts.iter().map(|a| a.0.as_str()).collect();
        distinct.sort();
        distinct.dedup();
        if distinct.len() >= MAX_FAILURES || attempts.len() >= MAX_FAILURES {
            let why = format!("failed on {} workers: {}", distinct.len(), attempts.last().map(|a| a.1.as_str()).unwrap_or(""));
            self.in_flight.insert(i);
            return Failing::Write(why);
        }
        if !self.pending.contains(&i) {
            self.pending.push_front(i);
            self.wake = true;
        }
        Failing::Answer(Ack::Accepted)
    }

    /// Task `i`'s failed rows (for `worker`) were written (`written` Ok) at `now`, or
    /// could not be (the sweep stops).
    pub fn failed_written(&mut self, i: usize, worker: &str, written: &Result<(), String>, now: Instant) -> Settled {
        self.in_flight.remove(&i);
        let mut settled = Settled::default();
        match written {
            Ok(()) => {
                self.failed_tasks += 1;
                self.mark_done(i, worker, now, &mut settled);
            }
            Err(e) => {
                self.fatal = Some(e.clone());
                self.wake = true;
            }
        }
        settled
    }

    /// A worker vanished (its liveliness token is gone): its leases return to pending now.
    /// Returns the tasks whose workers vanished [`MAX_VANISHED`] different times (taken
    /// to kill them: an abort, a stack overflow, memory), to be written as failed rows
    /// with the error given (in flight until [`Leases::failed_written`]).
    pub fn worker_gone(&mut self, worker: &str) -> Vec<(usize, String)> {
        let mut mine: Vec<usize> = self.leased.iter().filter(|(_, l)| l.worker == worker).map(|(i, _)| *i).collect();
        mine.sort_unstable();
        let mut failing = Vec::new();
        for i in mine.into_iter().rev() {
            self.leased.remove(&i);
            // Its result arrived and is being written: nothing to take back.
            if self.in_flight.contains(&i) {
                continue;
            }
            self.released += 1;
            let lost = self.vanished.entry(i).or_default();
            if !lost.iter().any(|w| w == worker) {
                lost.push(worker.to_string());
            }
            let n = lost.len();
            if n >= MAX_VANISHED {
                self.in_flight.insert(i);
                failing.push((i, format!("{n} workers vanished while computing it (a crash or out of memory?)")));
            } else {
                self.pending.push_front(i);
            }
        }
        self.workers.gone(worker);
        self.wake = true;
        failing
    }

    /// A worker's liveliness token appeared (see [`Workers::alive`]).
    pub fn worker_alive(&mut self, worker: &str) {
        let leased = &self.leased;
        if self.workers.alive(worker, || leased.values().map(|l| l.worker.as_str()).collect::<BTreeSet<_>>()) {
            self.wake = true;
        }
    }

    /// The worker table, to read and to count in.
    pub fn workers(&mut self) -> &mut Workers {
        &mut self.workers
    }

    pub fn is_alive(&self, worker: &str) -> bool {
        self.workers.is_alive(worker)
    }

    /// Counts a message refused before it reached the state machine, or a worker's.
    pub fn count_rejected(&mut self) {
        self.rejected += 1;
    }

    /// The figures of the summary and the status (those of the clock and the journal
    /// are the caller's: `elapsed_s`, `journal_writes`, and the `total_runs`).
    pub fn snapshot(&self, total_runs: usize, elapsed_s: f64, journal_writes: u64) -> Snapshot {
        Snapshot {
            done_runs: self.done_runs,
            total_runs,
            done_tasks: self.done_tasks,
            total_tasks: self.done.len(),
            leased: self.leased.len(),
            released: self.released,
            duplicates: self.duplicates,
            rejected: self.rejected,
            failed_tasks: self.failed_tasks,
            arithmetic_refused: self.workers.arithmetic_refused(),
            refused_workers: self.workers.refused_workers(),
            workers: self.workers.table().clone(),
            elapsed_s,
            session_runs: self.done_runs - self.runs_at_start,
            journal_writes,
            results_span_s: self.first_result.zip(self.last_result).map_or(0.0, |(a, b)| (b - a).as_secs_f64()),
            lease_groups: self.lease_groups,
            grouped_tasks: self.grouped_tasks,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LEASE: Duration = Duration::from_secs(30);

    /// `n` tasks of one run each, none done, with these workers alive (8 threads each).
    fn leases(n: usize, workers: &[&str]) -> Leases {
        let mut l = Leases::new(vec![1; n], [], 0, None);
        for w in workers {
            l.worker_alive(w);
            l.workers().hello(w, "host", 8);
        }
        l
    }

    /// Admits and writes the result of task `i` from `worker` at `now`.
    fn finish(l: &mut Leases, i: usize, worker: &str, now: Instant) -> Ack {
        if let Some(a) = l.admit(Ok(i)) {
            return a;
        }
        l.results_written(&[(i, worker)], &Ok(()), now, now).0.pop().unwrap()
    }

    #[test]
    fn tasks_are_leased_in_plan_order_and_the_sweep_ends_when_all_are_done() {
        let t0 = Instant::now();
        let mut l = leases(3, &["a"]);
        for i in 0..3 {
            assert_eq!(l.take("a", false, t0, LEASE), Leased::Tasks(vec![i]));
        }
        assert_eq!(l.take("a", false, t0, LEASE), Leased::Wait, "every task is leased");
        for i in [2, 0, 1] {
            assert!(!l.finished());
            assert_eq!(finish(&mut l, i, "a", t0), Ack::Accepted);
        }
        assert!(l.finished() && l.complete());
        assert_eq!(l.take("a", false, t0, LEASE), Leased::Done);
        let s = l.snapshot(3, 0.0, 0);
        assert_eq!((s.done_tasks, s.done_runs, s.session_runs, s.leased, s.workers["a"].tasks), (3, 3, 3, 0, 3));
    }

    #[test]
    fn an_expired_lease_is_pending_again_first_and_goes_to_the_next_asker() {
        let t0 = Instant::now();
        let mut l = leases(3, &["slow", "fast"]);
        assert_eq!(l.take("slow", false, t0, LEASE), Leased::Tasks(vec![0]));
        assert_eq!(l.take("fast", false, t0, LEASE), Leased::Tasks(vec![1]));
        assert_eq!(l.next_deadline(), Some(t0 + LEASE));
        let late = t0 + LEASE;
        assert_eq!(l.take("fast", false, late - Duration::from_millis(1), LEASE), Leased::Tasks(vec![2]), "not yet expired");
        l.woke();
        assert_eq!(l.take("fast", false, late, LEASE), Leased::Tasks(vec![0]), "expired leases go first, lowest first");
        assert!(l.woke(), "an expiry wakes waiters");
        assert_eq!(l.take("fast", false, late, LEASE), Leased::Tasks(vec![1]));
        assert_eq!(l.snapshot(3, 0.0, 0).released, 2, "tasks 0 and 1 expired, not 2");
    }

    #[test]
    fn a_renewal_keeps_its_own_leases_and_takes_back_a_pending_task_only_with_its_tag() {
        let t0 = Instant::now();
        let tags = Tags::new([1, 2], 3);
        let mut l = leases(3, &["w", "x"]);
        assert_eq!(l.take("w", false, t0, LEASE), Leased::Tasks(vec![0]));
        let half = t0 + LEASE / 2;
        assert_eq!(l.renew("w", &[(0, 0)], half, LEASE, &tags), Vec::<u64>::new(), "its own lease, whatever the tag");
        assert_eq!(l.take("x", false, t0 + LEASE, LEASE), Leased::Tasks(vec![1]), "task 0's deadline moved on");
        assert_eq!(l.renew("x", &[(0, tags.tag(0, "x"))], half, LEASE, &tags), vec![0], "another's lease is not renewed");
        // Task 2 is pending: taken back only with w's own tag.
        assert_eq!(l.renew("w", &[(2, tags.tag(2, "x")), (9, 0)], half, LEASE, &tags), vec![2, 9]);
        assert_eq!(l.renew("w", &[(2, tags.tag(2, "w"))], half, LEASE, &tags), Vec::<u64>::new());
        assert_eq!(l.take("x", false, half, LEASE), Leased::Wait, "task 2 is w's again");
        // A worker without a token takes nothing back.
        let mut l = leases(1, &[]);
        assert_eq!(l.renew("w", &[(0, tags.tag(0, "w"))], t0, LEASE, &tags), vec![0]);
    }

    #[test]
    fn a_vanished_worker_s_leases_are_pending_at_once_and_five_vanishings_fail_the_task() {
        let t0 = Instant::now();
        let names = ["v0", "v1", "v2", "v3", "v4", "after"];
        let mut l = leases(2, &names);
        for (k, w) in names[..MAX_VANISHED].iter().enumerate() {
            assert_eq!(l.take(w, false, t0, LEASE), Leased::Tasks(vec![0]), "pending again, first");
            let failing = l.worker_gone(w);
            assert_eq!(failing.is_empty(), k + 1 < MAX_VANISHED, "{failing:?}");
            assert!(!l.is_alive(w));
            assert_eq!(l.take(w, false, t0, LEASE), Leased::Wait, "a vanished worker gets no work");
        }
        assert_eq!(l.take("after", false, t0, LEASE), Leased::Tasks(vec![1]), "task 0 is in flight as failed rows");
        assert_eq!(l.admit(Ok(0)), Some(Ack::Duplicate), "its result meanwhile is a duplicate");
        let s = l.failed_written(0, "v4", &Ok(()), t0);
        assert_eq!((s.tasks, l.snapshot(2, 0.0, 0).failed_tasks), (1, 1));
    }

    #[test]
    fn duplicates_are_dropped_and_bad_results_rejected() {
        let t0 = Instant::now();
        let mut l = leases(2, &["a", "b"]);
        assert_eq!(l.take("a", false, t0, LEASE), Leased::Tasks(vec![0]));
        assert_eq!(l.admit(Ok(0)), None, "in flight");
        assert_eq!(l.admit(Ok(0)), Some(Ack::Duplicate), "a second copy while the first is written");
        assert_eq!(l.fail("a", 0, "boom"), Failing::Answer(Ack::Duplicate), "a task being written is not failing");
        let (acks, s) = l.results_written(&[(0, "a")], &Ok(()), t0, t0);
        assert_eq!((acks, s.tasks), (vec![Ack::Accepted], 1));
        assert_eq!(finish(&mut l, 0, "b", t0), Ack::Duplicate, "done already");
        assert!(matches!(l.admit(Err("garbage".into())), Some(Ack::Rejected(_))));
        let s = l.snapshot(2, 0.0, 0);
        assert_eq!((s.duplicates, s.rejected, s.done_tasks), (2, 1, 1));
    }

    #[test]
    fn a_task_done_while_pending_is_not_leased_again() {
        let t0 = Instant::now();
        let mut l = leases(2, &["a", "b"]);
        assert_eq!(l.take("a", false, t0, LEASE), Leased::Tasks(vec![0]));
        // The lease expires, then its late result arrives and is written.
        assert_eq!(l.take("b", false, t0 + LEASE, LEASE), Leased::Tasks(vec![0]), "the expired lease is pending again");
        assert_eq!(finish(&mut l, 0, "b", t0), Ack::Accepted);
        l.pending.push_front(0);
        assert_eq!(l.take("a", false, t0, LEASE), Leased::Tasks(vec![1]), "done, so skipped");
    }

    #[test]
    fn a_failed_write_stops_the_sweep_local_threads_end_and_remote_workers_wait() {
        let t0 = Instant::now();
        let mut l = leases(3, &["r"]);
        assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Tasks(vec![0]));
        assert_eq!(l.admit(Ok(0)), None);
        let (acks, _) = l.results_written(&[(0, "local-0")], &Err("disk full".into()), t0, t0);
        assert!(matches!(&acks[0], Ack::Retry(e) if e.contains("disk full")), "{acks:?}");
        assert_eq!((l.finished(), l.fatal()), (true, Some("disk full")));
        assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Done);
        assert_eq!(l.take("r", false, t0, LEASE), Leased::Wait, "a remote worker waits for a restarted coordinator");
        assert!(matches!(l.admit(Ok(1)), Some(Ack::Retry(_))));
        assert!(matches!(l.fail("r", 1, "x"), Failing::Answer(Ack::Retry(_))));
    }

    #[test]
    fn a_task_failing_three_times_is_to_be_written_as_failed_rows_reported_by_its_holder_only() {
        let t0 = Instant::now();
        let mut l = leases(2, &["a", "b", "x"]);
        assert_eq!(l.take("a", false, t0, LEASE), Leased::Tasks(vec![0]));
        assert!(matches!(l.fail("x", 0, "forged"), Failing::Answer(Ack::Rejected(_))), "not leased to x");
        assert!(matches!(l.fail("x", 1, "forged"), Failing::Answer(Ack::Rejected(_))), "not leased at all");
        assert!(matches!(l.fail("x", 9, "forged"), Failing::Answer(Ack::Rejected(_))), "not in the plan");
        assert_eq!(l.fail("a", 0, "boom"), Failing::Answer(Ack::Accepted));
        assert_eq!(l.take("b", false, t0, LEASE), Leased::Tasks(vec![0]), "a failed task is leased again first");
        assert_eq!(l.fail("b", 0, "boom"), Failing::Answer(Ack::Accepted));
        // Three times in all, on two workers: a deterministic failure cannot loop.
        assert_eq!(l.take("a", false, t0, LEASE), Leased::Tasks(vec![0]));
        assert_eq!(l.fail("a", 0, "boom"), Failing::Write("failed on 2 workers: boom".into()));
        assert_eq!(l.take("a", false, t0, LEASE), Leased::Tasks(vec![1]), "in flight, not pending");
        let s = l.failed_written(0, "a", &Ok(()), t0);
        assert_eq!((s.tasks, s.runs), (1, 1));
        assert_eq!(finish(&mut l, 1, "a", t0), Ack::Accepted);
        assert!(l.complete());
        assert_eq!(l.snapshot(2, 0.0, 0).failed_tasks, 1);
    }

    #[test]
    fn remote_workers_need_a_token_and_hold_no_more_groups_than_threads() {
        let t0 = Instant::now();
        let mut l = leases(4, &[]);
        assert_eq!(l.take("stranger", false, t0, LEASE), Leased::Wait, "a worker without a token gets no work");
        l.workers().hello("stranger", "h", 64);
        assert_eq!(l.take("stranger", false, t0, LEASE), Leased::Wait, "declaring itself is not enough");
        l.worker_alive("two");
        l.workers().hello("two", "h", 2);
        assert_eq!(l.take("two", false, t0, LEASE), Leased::Tasks(vec![0]));
        assert_eq!(l.take("two", false, t0, LEASE), Leased::Tasks(vec![1]));
        assert_eq!(l.take("two", false, t0, LEASE), Leased::Wait, "two threads, two leases");
        assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Tasks(vec![2]), "local threads need no token");
        l.worker_gone("two");
        assert_eq!(l.take("two", false, t0, LEASE), Leased::Wait);
        assert_eq!(l.next_deadline(), Some(t0 + LOCAL_LEASE), "a local thread's lease lasts the process");
        assert_eq!(l.snapshot(4, 0.0, 0).leased, 1);
    }

    #[test]
    fn lease_groups_hold_about_two_seconds_of_measured_work_and_keep_the_tail_balanced() {
        let t0 = Instant::now();
        let mut l = leases(200, &[]);
        l.worker_alive("g");
        l.workers().hello("g", "h", 1);
        assert_eq!(l.take("g", true, t0, LEASE), Leased::Tasks(vec![0]), "one task until a cost is measured");
        assert_eq!(l.take("g", true, t0, LEASE), Leased::Wait, "one thread, one group");
        assert_eq!(l.admit(Ok(0)), None);
        l.results_written(&[(0, "g")], &Ok(()), t0 + Duration::from_millis(250), t0);
        assert_eq!(l.cost.0, Some(0.25), "the group's time per run");
        // 0.25 s per run, one run per task: 8 tasks make the group's 2 s.
        assert_eq!(l.take("g", true, t0, LEASE), Leased::Tasks((1..9).collect()), "the next tasks in plan order");
        // The cap counts groups, whatever their size.
        l.cost = Cost(Some(1.0));
        assert_eq!(l.take("g", true, t0, LEASE), Leased::Wait, "one thread, one group");
        // Cheap tasks: the group is capped, and takes no more than half of what is pending
        // per thread. 199 pending (g's group back in the queue), one thread: 64.
        l.cost = Cost(Some(1e-6));
        l.worker_gone("g");
        l.worker_alive("g2");
        l.workers().hello("g2", "h", 1);
        assert!(matches!(l.take("g2", true, t0, LEASE), Leased::Tasks(v) if v.len() == protocol::MAX_LEASE_GROUP));
        // 135 pending over 1 + 63 threads: one task each, so every thread gets work.
        l.worker_alive("many");
        l.workers().hello("many", "h", 63);
        assert!(matches!(l.take("many", true, t0, LEASE), Leased::Tasks(v) if v.len() == 1));
        let s = l.snapshot(200, 0.0, 0);
        assert_eq!((s.lease_groups, s.grouped_tasks), (4, 1 + 8 + 64 + 1));
    }

    #[test]
    fn the_tasks_after_the_discovery_pass_wait_for_it_and_for_its_library() {
        let t0 = Instant::now();
        // Tasks 0 and 1 are the discovery pass; task 3 is in the journal already.
        let mut l = Leases::new(vec![2; 5], [3], 2, None);
        assert!(!l.discovered());
        assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Tasks(vec![0]));
        assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Tasks(vec![1]));
        assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Wait, "the others are held");
        assert_eq!(finish(&mut l, 0, "local-0", t0), Ack::Accepted);
        assert_eq!(l.admit(Ok(1)), None);
        let (_, s) = l.results_written(&[(1, "local-0")], &Ok(()), t0, t0);
        assert_eq!(s, Settled { tasks: 1, runs: 2, discovered: true }, "the pass is done once");
        assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Wait, "held until the library is installed");
        l.open_gate();
        assert!(l.discovered());
        assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Tasks(vec![2]));
        assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Tasks(vec![4]), "task 3 was done");
        // A journal holding the whole pass opens the gate at once.
        assert!(Leases::new(vec![1; 4], [0, 1], 2, None).discovered());
        let mut failed = Leases::new(vec![1; 4], [], 2, None);
        failed.gate_failed("unreadable");
        assert!(failed.finished() && failed.fatal().is_some_and(|e| e.contains("discovery")));
    }

    #[test]
    fn the_test_hook_stops_after_its_count_of_tasks_done_here() {
        let t0 = Instant::now();
        let mut l = Leases::new(vec![1; 4], [0], 0, Some(2));
        assert_eq!(l.done_runs(), 1);
        for i in [1, 2] {
            assert_eq!(l.take("local-0", false, t0, LEASE), Leased::Tasks(vec![i]));
            assert_eq!(finish(&mut l, i, "local-0", t0), Ack::Accepted);
        }
        assert!(l.finished() && !l.complete());
        assert_eq!((l.finished_here(), l.take("local-0", false, t0, LEASE)), (2, Leased::Done));
    }
}
