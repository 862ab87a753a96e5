//! The seam between a sweep and whatever computes it: the scheduler hands out tasks on
//! leases and receives results, from the local rayon executor ([`super::local`]) and from
//! Zenoh workers ([`super::serve`]) alike, so the journal, the tables and the figures have
//! one path whatever computed them. This module is the façade; each job has its own:
//!
//! - [`leases`]: the lease state machine (held → pending → leased → in flight → done,
//!   expiry, renewal, failures, the worker table), pure;
//! - [`sizing`]: the size of a lease group and the cost per run it is sized by, pure;
//! - [`tags`]: the keyed hash that signs a lease, pure;
//! - [`workers`]: the bounded table of workers, pure;
//! - [`commit`]: the one journal writer, group commit, for results and failed rows alike;
//! - [`discovery`]: the discovery pass's library, read back from the journal, and its parts;
//! - [`stats`]: the lease service times.
//!
//! # Locks
//!
//! | lock | guards | condvar |
//! |---|---|---|
//! | the lease lock (`Scheduler::leases`) | the [`Leases`] state machine | `changed`: a task pending, the sweep ended |
//! | commit's queue lock | records waiting, what is settled | `settled`: a group written |
//! | commit's journal lock | the journal (its writer and index) | |
//! | discovery's library lock | the library and its parts | |
//! | the latency lock | lease service times | |
//!
//! Lock order: none. Each lock is a leaf: no code holds one of them while taking
//! another, so no two threads can wait on each other. A method takes the lease lock,
//! decides, releases it, and only then writes, reads the journal or builds a library,
//! and takes the lease lock again to record the outcome. While it holds the lease lock it
//! calls only the state machine and the [`Report`] (the progress bar, which takes only
//! locks of its own, and must see the last task done before [`Scheduler::wait`] ends it).
//! So nothing fsyncs, and nothing reads the journal, under the lease lock: leases and
//! renewals go on while a group is written or the library is built.
//!
//! - A result is checked off the lock, marked in flight under it (a second copy meanwhile
//!   is a duplicate), written by [`commit`] with it released, then marked done under it.
//! - Failed rows (a task failing on [`MAX_FAILURES`] workers, or losing [`MAX_VANISHED`])
//!   take the same path.
//! - When the discovery pass is done, the library is read back with the journal lock
//!   alone, installed under the library lock, and only then are the held tasks released
//!   under the lease lock: no task is leased without its library.
//! - A journal write that fails is fatal: local threads are told the sweep is done,
//!   remote workers to wait.

mod commit;
mod discovery;
mod leases;
mod sizing;
mod stats;
mod tags;
mod workers;

use std::borrow::Cow;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use lbsweep::analysis::library::Library;
use lbsweep::protocol::{self, Ack};
use lbsweep::record::RecordKind;
use lbsweep::sweep::{Plan, Task, TaskResult, failed_result};

use super::journal::{Journal, check_result};
use super::status::Snapshot;
use crate::error::Error;
use crate::progress::Report;
use commit::Commit;
pub use commit::Reader;
use discovery::Discovery;
pub use discovery::discovery_library;
use leases::{Failing, Leases, Settled};
pub use leases::{LOCAL_LEASE, Leased, MAX_FAILURES, MAX_VANISHED};
use stats::Latencies;
use tags::Tags;
pub use workers::{MAX_LEASES_PER_WORKER, MAX_WORKERS, is_local};

/// The scheduler of one sweep.
pub struct Scheduler {
    pub plan: Arc<Plan>,
    pub plan_fp: u64,
    pub lease_time: Duration,
    /// Signs leases with the secret kept in the journal folder, so a restarted
    /// coordinator recognises the leases of the one before.
    tags: Tags,
    leases: Mutex<Leases>,
    changed: Condvar,
    commit: Commit,
    discovery: Discovery,
    latencies: Latencies,
    /// Where progress and lines for the user go (the terminal's bar, or nowhere).
    report: Box<dyn Report>,
    started: Instant,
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
        let weights = plan.tasks.iter().map(|t| t.weight()).collect();
        let leases = Leases::new(weights, journal.index.tasks.keys().copied(), plan.discovery_tasks, stop_after);
        let library =
            if plan.discovery_tasks > 0 && leases.discovered() { Some(discovery_library(&plan, &journal)?) } else { None };
        report.start(plan.runs as u64, leases.done_runs() as u64);
        let plan_fp = plan.fingerprint_u64();
        Ok(Scheduler {
            plan_fp,
            tags: Tags::new(lease_key, plan_fp),
            discovery: Discovery::new(plan.clone(), library),
            plan,
            lease_time,
            leases: Mutex::new(leases),
            changed: Condvar::new(),
            commit: Commit::new(journal),
            latencies: Latencies::default(),
            report,
            started: Instant::now(),
        })
    }

    /// The lease lock.
    fn lock(&self) -> MutexGuard<'_, Leases> {
        self.leases.lock().expect("scheduler state")
    }

    /// Wakes the waiters if the state machine says something they wait for changed.
    fn wake(&self, st: &mut Leases) {
        if st.woke() {
            self.changed.notify_all();
        }
    }

    /// A thread of this process computed a periodic orbit at `mach` (the progress of an
    /// `[orbits]` sweep between its tasks' ends).
    pub fn orbit_computed(&self, mach: f64) {
        self.report.orbit(mach);
    }

    /// A lease query was answered with a task `d` after it arrived (not held).
    pub fn lease_served(&self, d: Duration) {
        self.latencies.served(d);
    }

    /// The median and 99th percentile of the lease service times (µs), if any.
    pub fn lease_latency(&self) -> Option<(u32, u32)> {
        self.latencies.percentiles()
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

    fn take(&self, worker: &str, grouped: bool) -> Leased {
        let mut st = self.lock();
        let leased = st.take(worker, grouped, Instant::now(), self.lease_time);
        self.wake(&mut st);
        leased
    }

    /// The tag of task `i`'s lease to `worker` ([`tags`]): a renewal must show it to take
    /// back a task that is pending again.
    pub fn lease_tag(&self, i: usize, worker: &str) -> u64 {
        self.tags.tag(i, worker)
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
            let next_deadline = st.next_deadline().unwrap_or(until).min(until);
            let dt = next_deadline.saturating_duration_since(now).max(Duration::from_millis(1));
            let _ = self.changed.wait_timeout(st, dt).expect("scheduler state");
        }
    }

    /// Registers the details a worker declares (for the status and its lease cap); only a
    /// worker whose token is known is registered.
    pub fn hello(&self, worker: &str, host: &str, threads: u32) {
        self.lock().workers().hello(worker, host, threads);
    }

    /// Extends `worker`'s leases on `tasks` (task, tag); returns those that are no longer
    /// its own. A task that is pending again (its lease expired, or this coordinator
    /// restarted since) is leased back to the worker still computing it rather than
    /// computed twice, if the tag shows it was leased to that worker.
    pub fn renew(&self, worker: &str, tasks: &[(u64, u64)]) -> Vec<u64> {
        let mut st = self.lock();
        let lost = st.renew(worker, tasks, Instant::now(), self.lease_time, &self.tags);
        self.wake(&mut st);
        lost
    }

    /// Accepts a result record from `worker`: checked (framing, plan, model, task), then
    /// journaled. The record's bytes are appended unchanged. See [`Scheduler::complete_all`].
    pub fn complete(&self, worker: &str, rec: &[u8]) -> Ack {
        self.complete_all(&[(worker, rec)]).pop().expect("one answer")
    }

    /// Accepts result records (worker, record), answering each: decoded and checked off
    /// the lock; journaled together by group commit ([`commit`]) with the lease lock
    /// released (leases and renewals go on meanwhile); `Accepted` only once on disk. A
    /// second copy of a result, in the same group or arriving while the first is being
    /// written, is a duplicate.
    pub fn complete_all(&self, items: &[(&str, &[u8])]) -> Vec<Ack> {
        let arrived = Instant::now();
        let checked: Vec<Result<TaskResult, String>> =
            items.iter().map(|(_, rec)| check_result(rec, &self.plan, self.plan_fp)).collect();
        let mut acks: Vec<Option<Ack>> = Vec::with_capacity(items.len());
        // (item, task) of the results to write.
        let mut writes: Vec<(usize, usize)> = Vec::new();
        {
            let mut st = self.lock();
            for (k, c) in checked.into_iter().enumerate() {
                let id = c.as_ref().map(|r| r.id as usize).ok();
                let ack = st.admit(c.map(|r| r.id as usize));
                if ack.is_none() {
                    writes.push((k, id.expect("an admitted result is a result")));
                }
                acks.push(ack);
            }
        }
        if !writes.is_empty() {
            let written = self.commit.write(writes.iter().map(|&(k, i)| (i as u64, items[k].1.to_vec())).collect());
            let done: Vec<(usize, &str)> = writes.iter().map(|&(k, i)| (i, items[k].0)).collect();
            let mut st = self.lock();
            let (answers, settled) = st.results_written(&done, &written, arrived, Instant::now());
            for (&(k, _), a) in writes.iter().zip(answers) {
                acks[k] = Some(a);
            }
            self.settle(st, settled);
        }
        acks.into_iter().map(|a| a.expect("every result is answered")).collect()
    }

    /// After tasks were marked done (the lease lock held, `st`): reports their progress,
    /// wakes the waiters, releases the lease lock, and opens the discovery gate if the
    /// pass just ended.
    fn settle(&self, mut st: MutexGuard<'_, Leases>, settled: Settled) {
        if settled.tasks > 0 {
            self.report.advance(settled.runs, st.workers().alive_count());
        }
        self.wake(&mut st);
        drop(st);
        if settled.discovered {
            self.open_gate();
        }
    }

    /// The discovery pass is done: its library is read back from the journal (the journal
    /// lock alone) and installed, and only then are the other tasks released.
    fn open_gate(&self) {
        let built = discovery_library(&self.plan, &self.commit.journal());
        match built {
            Ok(lib) => {
                let n = lib.attractors.len();
                self.discovery.install(lib);
                let mut st = self.lock();
                let left = self.plan.runs - st.done_runs();
                st.open_gate();
                self.wake(&mut st);
                drop(st);
                self.println(&format!(
                    "discovery pass done: {n} attractor{} known, the other {left} runs stop once they reach one",
                    if n == 1 { "" } else { "s" },
                ));
            }
            Err(e) => {
                let mut st = self.lock();
                st.gate_failed(&e.to_string());
                self.wake(&mut st);
            }
        }
    }

    /// Task `i` as it is handed out: after the discovery pass, with the library's
    /// attractors at the task's Mach numbers.
    pub fn leased_task(&self, i: usize) -> Cow<'_, Task> {
        self.discovery.leased_task(i)
    }

    /// Task `i` for the remote `worker`: the task without its attractor library, and the
    /// library's digest (the worker fetches a library it lacks: [`Scheduler::library`]).
    pub fn leased_task_for(&self, i: usize, worker: &str) -> (Task, Option<u64>) {
        let digest = self.discovery.part(i).map(|(d, _)| d);
        if digest.is_some() {
            self.lock().workers().library_by_reference(worker);
        }
        (self.plan.tasks[i].clone(), digest)
    }

    /// The library of `digest` that a leased task named, for `worker` (counted: each
    /// worker fetches each library once).
    pub fn library(&self, worker: &str, digest: u64) -> Option<Arc<Library>> {
        let lib = self.discovery.by_digest(digest)?;
        self.lock().workers().library_sent(worker);
        Some(lib)
    }

    /// Records that task `task` failed on `worker`. After [`MAX_FAILURES`] (different
    /// workers, or in all) it is journaled as failed rows; before, it is leased again.
    pub fn fail(&self, worker: &str, task: u64, error: &str) -> Ack {
        let failing = {
            let mut st = self.lock();
            let f = st.fail(worker, task, error);
            self.wake(&mut st);
            f
        };
        match failing {
            Failing::Answer(a) => a,
            Failing::Write(why) => match self.write_failed(&[(task as usize, why)], worker) {
                Ok(()) => Ack::Accepted,
                Err(e) => Ack::Rejected(e),
            },
        }
    }

    /// Journals `tasks` (task, error) as failed rows credited to `worker`, through the
    /// group commit, and marks them done (the lease lock released while writing).
    fn write_failed(&self, tasks: &[(usize, String)], worker: &str) -> Result<(), String> {
        let recs = tasks
            .iter()
            .map(|(i, why)| {
                let rec = protocol::frame(RecordKind::TaskResult, self.plan_fp, &failed_result(&self.plan.tasks[*i], why))
                    .expect("failed rows encode");
                (*i as u64, rec)
            })
            .collect();
        let written = self.commit.write(recs);
        let mut st = self.lock();
        let now = Instant::now();
        let mut all = Settled::default();
        for (i, _) in tasks {
            let s = st.failed_written(*i, worker, &written, now);
            all.tasks += s.tasks;
            all.runs += s.runs;
            all.discovered |= s.discovered;
        }
        self.settle(st, all);
        written
    }

    /// A worker vanished (its liveliness token is gone): its leases return to pending now.
    /// A task whose workers vanish while computing it, [`MAX_VANISHED`] different ones, is
    /// taken to kill them (an abort, a stack overflow, memory) and written as failed rows.
    pub fn worker_gone(&self, worker: &str) {
        let failing = {
            let mut st = self.lock();
            let f = st.worker_gone(worker);
            self.wake(&mut st);
            f
        };
        if !failing.is_empty() {
            // A journal failure here is recorded as fatal and stops the sweep.
            let _ = self.write_failed(&failing, worker);
        }
    }

    /// A worker's liveliness token appeared (the table is bounded: [`MAX_WORKERS`]).
    pub fn worker_alive(&self, worker: &str) {
        let mut st = self.lock();
        st.worker_alive(worker);
        self.wake(&mut st);
    }

    /// Is `worker`'s liveliness token present?
    pub fn is_alive(&self, worker: &str) -> bool {
        self.lock().is_alive(worker)
    }

    /// Remote workers whose token is alive.
    pub fn remote_alive(&self) -> Vec<String> {
        self.lock().workers().remote_alive()
    }

    /// Prints a line for the user (above the progress bar).
    pub fn println(&self, line: &str) {
        self.report.line(line);
    }

    /// Counts a worker refused for its arithmetic (each worker once; the set is bounded).
    pub fn count_arithmetic_refusal(&self, worker: &str) {
        let mut st = self.lock();
        st.count_rejected();
        st.workers().refused_arithmetic(worker);
    }

    /// Counts a worker whose message was refused (another build, protocol or plan), so
    /// the summary tells refused workers from those that took part.
    pub fn count_refused_worker(&self, worker: &str) {
        self.lock().workers().refused(worker);
    }

    /// Counts a message that was refused before it reached the scheduler (malformed,
    /// another sweep, other code).
    pub fn count_rejected(&self) {
        self.lock().count_rejected();
    }

    /// Blocks until every task is done, the journal failed, or the test hook's count was
    /// reached. Err if the sweep cannot complete.
    pub fn wait(&self) -> Result<(), Error> {
        let mut st = self.lock();
        while !st.finished() {
            st = self.changed.wait_timeout(st, Duration::from_millis(200)).expect("scheduler state").0;
            st.expire(Instant::now());
            self.wake(&mut st);
        }
        self.report.finish();
        if let Some(e) = st.fatal() {
            return Err(Error::Internal(format!(
                "the journal cannot be written, the sweep stops: {e}; every result journaled before is kept: \
                 free space (or fix the folder) and run the same command again to resume"
            )));
        }
        if !st.complete() {
            return Err(Error::Internal(format!(
                "stopped after {} tasks (--stop-after); run the same command again to resume",
                st.finished_here()
            )));
        }
        Ok(())
    }

    /// The journal, to read the finished sweep back (its index covers every task then).
    pub fn journal(&self) -> Reader<'_> {
        self.commit.journal()
    }

    pub fn snapshot(&self) -> Snapshot {
        let writes = self.commit.writes();
        self.lock().snapshot(self.plan.runs, self.started.elapsed().as_secs_f64(), writes)
    }
}

#[cfg(test)]
mod tests {
    use super::super::journal::{Writer, load};
    use super::super::status::STATUS_WORKERS;
    use super::*;
    use lbsweep::sweep::{RunStatus, SweepSpec, execute};

    const LINE: &str = "[run]\ntransient = 10.0\nrecord = 20.0\n[bifurcation]\nmach_values = [0.31, 0.315, 0.32]\nchunk = 1\n";

    fn scheduler(name: &str, lease: Duration) -> (Scheduler, std::path::PathBuf) {
        let (s, d) = scheduler_of(name, lease, LINE);
        // The workers of these tests, as their liveliness tokens and lease requests make them.
        for w in ["a", "b", "c", "slow", "gone", "fast", "x", "w", "other", "v0", "v1", "v2", "v3", "v4"] {
            s.worker_alive(w);
            s.hello(w, "host", 8);
        }
        (s, d)
    }

    /// A scheduler of the sweep `text` in a fresh folder, no workers.
    fn scheduler_of(name: &str, lease: Duration, text: &str) -> (Scheduler, std::path::PathBuf) {
        let d = std::env::temp_dir().join(format!("lbsweep-sched-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        (reopen(&d, text, lease), d)
    }

    /// A scheduler of the sweep `text` on the journal in `d`.
    fn reopen(d: &std::path::Path, text: &str, lease: Duration) -> Scheduler {
        let plan = Arc::new(Plan::new(&SweepSpec::parse(text, "t.toml").unwrap()));
        let journal = Journal { writer: Writer::new(d), index: load(d, &plan) };
        Scheduler::new(plan, journal, lease, [1, 2], None, Box::new(crate::progress::Quiet)).unwrap()
    }

    fn record_of(s: &Scheduler, i: usize) -> Vec<u8> {
        protocol::frame(RecordKind::TaskResult, s.plan_fp, &execute(&s.leased_task(i))).unwrap()
    }

    #[test]
    fn a_task_failing_on_three_workers_becomes_failed_rows_through_the_group_commit() {
        let (s, d) = scheduler("fail", Duration::from_secs(60));
        for w in ["a", "b", "c"] {
            let Leased::Tasks(v) = s.lease(w) else { panic!("a task for {w}") };
            assert_eq!(v, vec![0], "a failed task is leased again first");
            assert_eq!(s.fail(w, 0, "boom"), Ack::Accepted);
        }
        assert_eq!(s.snapshot().journal_writes, 1, "the failed rows are one write of the group commit");
        for i in [1, 2] {
            assert_eq!(s.lease("a"), Leased::Tasks(vec![i]));
            assert_eq!(s.complete("a", &record_of(&s, i)), Ack::Accepted);
        }
        assert_eq!(s.lease("a"), Leased::Done);
        s.wait().unwrap();
        let loaded = load(&d, &s.plan);
        let failed = loaded.read(0, &s.plan).unwrap();
        // (Compared as text: the failed rows hold NaN, which equals nothing.)
        let indexed = s.journal().index.read(0, &s.plan).unwrap();
        assert_eq!(format!("{indexed:?}"), format!("{failed:?}"), "the running index knows the appended record");
        let r = &failed.runs[0];
        assert!(matches!(&r.status, RunStatus::Failed(m) if m.contains("failed on 3 workers: boom")), "{:?}", r.status);
        let snap = s.snapshot();
        assert_eq!((snap.failed_tasks, snap.journal_writes, snap.workers["c"].tasks), (1, 3, 1));
    }

    #[test]
    fn a_task_whose_workers_vanish_five_times_is_journaled_as_failed_rows() {
        let (s, d) = scheduler("vanish", Duration::from_secs(60));
        for w in ["v0", "v1", "v2", "v3", "v4"] {
            assert_eq!(s.lease(w), Leased::Tasks(vec![0]));
            s.worker_gone(w);
        }
        assert_eq!(s.lease("a"), Leased::Tasks(vec![1]), "task 0 is done");
        let r = load(&d, &s.plan).read(0, &s.plan).unwrap();
        assert!(matches!(&r.runs[0].status, RunStatus::Failed(m) if m.contains("5 workers vanished")), "{:?}", r.runs[0]);
        assert_eq!((s.snapshot().failed_tasks, s.snapshot().released), (1, 5));
    }

    #[test]
    fn leases_return_when_the_worker_vanishes_or_the_deadline_passes_and_duplicates_are_dropped() {
        let (s, _d) = scheduler("lease", Duration::from_secs(60));
        assert_eq!(s.lease("slow"), Leased::Tasks(vec![0]));
        assert_eq!(s.lease("gone"), Leased::Tasks(vec![1]));
        s.worker_gone("gone");
        assert_eq!(s.lease("fast"), Leased::Tasks(vec![1]), "the vanished worker's task is pending again at once");
        assert_eq!(s.lease("fast"), Leased::Tasks(vec![2]));
        assert_eq!(s.lease("fast"), Leased::Wait, "task 0 is still leased to the slow worker");
        for i in [1, 2] {
            assert_eq!(s.complete("fast", &record_of(&s, i)), Ack::Accepted);
        }
        let rec = record_of(&s, 0);
        assert_eq!(s.complete("fast", &rec), Ack::Accepted, "a result counts, whoever holds the lease");
        assert_eq!(s.complete("slow", &rec), Ack::Duplicate, "the slow worker's late result is dropped");
        assert_eq!(s.renew("slow", &[(0, s.lease_tag(0, "slow")), (99, 0)]), vec![0, 99], "a done task is no one's");
        assert!(matches!(s.complete("x", b"garbage"), Ack::Rejected(_)));
        let snap = s.snapshot();
        assert_eq!((snap.released, snap.duplicates, snap.rejected), (1, 1, 1));
        assert_eq!(s.lease("fast"), Leased::Done);
        // A lease past its deadline (a lease time of zero: at once) is pending again.
        let (z, _dz) = scheduler("expiry", Duration::ZERO);
        assert_eq!(z.lease("slow"), Leased::Tasks(vec![0]));
        assert_eq!(z.lease("fast"), Leased::Tasks(vec![0]), "the expired lease went back to pending, first");
        assert_eq!(z.snapshot().released, 1);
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
        assert!(json.contains(&format!("\"workers_alive\":{}", STATUS_WORKERS + 50 + 14)), "{json}");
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
    fn the_tasks_after_the_discovery_pass_are_leased_only_with_its_library() {
        let text = "[run]\ntransient = 10.0\nrecord = 20.0\n[basins]\nmach = 0.3228\n\
                    x = { from = 0.1, to = 0.4, points = 4 }\ny = { from = 0.05, to = 0.15, points = 4 }\nblock = 4\n\
                    [classify]\ndiscovery = 4\n";
        let (s, d) = scheduler_of("discovery", Duration::from_secs(60), text);
        let n = s.plan.discovery_tasks;
        assert!(n > 0 && n < s.plan.tasks.len(), "{n} of {}", s.plan.tasks.len());
        for i in 0..n {
            assert_eq!(s.lease("local-0"), Leased::Tasks(vec![i]));
        }
        assert_eq!(s.lease("local-0"), Leased::Wait, "the other tasks wait for the pass");
        assert!(s.leased_task(n).library.is_none());
        for i in 0..n {
            assert_eq!(s.complete("local-0", &record_of(&s, i)), Ack::Accepted);
        }
        assert_eq!(s.lease("local-0"), Leased::Tasks(vec![n]));
        let want = discovery_library(&s.plan, &s.journal()).unwrap();
        let machs: Vec<f64> = s.plan.tasks[n].runs.iter().map(|r| r.mach).collect();
        assert_eq!(s.leased_task(n).library.as_ref().map(|l| l.digest()), Some(want.only_at(&machs).digest()));
        let (task, digest) = s.leased_task_for(n, "r");
        assert!(task.library.is_none() && digest.is_some_and(|d| s.library("r", d).is_some()), "sent by digest");
        // A coordinator restarted on the journal finds the pass done.
        drop(s);
        let again = reopen(&d, text, Duration::from_secs(60));
        assert_eq!(again.lease("local-0"), Leased::Tasks(vec![n]));
        assert!(again.leased_task(n).library.is_some());
    }
}
