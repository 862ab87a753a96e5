//! The Zenoh executor: the [`Scheduler`] served to remote workers over a Zenoh session in
//! router mode (protocol in `lbsweep::protocol`). What waits — a result, fsynced to the
//! journal before it is acknowledged; a lease query held for a task to free up — waits on
//! threads of ours, never on Zenoh's runtime threads; what answers at once from memory is
//! answered on Zenoh's callback (a thread hand-off costs a context switch, which on a
//! busy host is most of a query's cost: `lbsweep bench --distributed`):
//!
//! - lease: answered on Zenoh's callback when a task is free; a query that finds none is
//!   handed to a thread of ours, held up to [`HOLD`] and answered as soon as a task frees
//!   up (a lease expires, a worker vanishes), else with `Wait`; idle workers do not spin.
//!   Once the sweep is complete every lease query gets `Done`.
//! - lease groups: a lease query gets as many tasks as make about two seconds of the
//!   cost measured so far (`Scheduler::lease_group`), and their results come back in one
//!   message.
//! - result: a message of a lease group's records, end to end; each checked as a journal
//!   record (framing, plan, model, task) and journaled unchanged; the messages queued
//!   while one group is written make the next group, with one fsync (group commit,
//!   [`RESULT_GROUP`] messages at most; `Scheduler::complete_all`); the reply holds an
//!   acknowledgement per record, sent once they are on disk.
//! - renew and status: answered on Zenoh's callback (no disk, no wait); fail: on a
//!   thread of ours (a failure may be journaled, which fsyncs); library (a task's
//!   attractor library, fetched by digest once per worker): on a thread of ours.
//! - worker tokens: a worker whose liveliness token disappears (killed, or frozen past
//!   its transport lease) has its leases returned to pending at once.
//!
//! Refusals (another protocol version, other code, another sweep, other arithmetic: a
//! worker's canary digest, sent with each lease request, must equal the coordinator's) and rejections
//! (malformed, truncated, oversize) are error replies whose payload is plain text
//! starting `refused:` or `rejected:`, readable by a worker of any version; each is counted
//! and logged once per cause, and none disturbs the sweep.

use std::collections::{BTreeSet, VecDeque};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use lbsweep::net::NetError;
use lbsweep::protocol::{self, Keys, LeaseReply, LeaseRequest, LeasedTask, Renew, RenewReply};
use lbsweep::record::{self, RecordError, RecordKind};
use zenoh::query::Query;
use zenoh::sample::SampleKind;
use zenoh::{Session, Wait};

use super::scheduler::{Leased, Scheduler, is_local};
use crate::error::Error;

/// Most result messages journaled in one group, and queued waiting for it (senders wait
/// rather than memory grow); a group also closes at [`GROUP_BYTES`].
pub const RESULT_GROUP: usize = 64;
const GROUP_BYTES: usize = 64 << 20;

/// How long a lease query is held when no task is free.
pub const HOLD: Duration = Duration::from_millis(1000);

/// A running Zenoh executor.
pub struct Server {
    session: Session,
    stop: Arc<AtomicBool>,
    threads: Vec<std::thread::JoinHandle<()>>,
    /// Workers that have been told the sweep is done.
    told_done: Arc<Mutex<BTreeSet<String>>>,
    sched: Arc<Scheduler>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
    _queryables: Vec<zenoh::query::Queryable<()>>,
}

/// Rejection messages, each cause printed once (a flood of garbage must not flood stderr).
#[derive(Default)]
pub struct Log {
    seen: Mutex<BTreeSet<String>>,
    failures: std::sync::atomic::AtomicUsize,
}

impl Log {
    /// Logs a rejection unless one of the same cause was logged (the cause without its
    /// numbers: random garbage differs in every checksum); at most [`Log::CAUSES`] lines.
    fn note(&self, sched: &Scheduler, what: &str, worker: &str, why: &str) {
        let cause: String = why.chars().filter(|c| !c.is_ascii_digit()).take(80).collect();
        let key = format!("{what}: {cause}");
        let mut seen = self.seen.lock().expect("log");
        if seen.len() < Log::CAUSES && seen.insert(key) {
            let worker: String = worker.chars().take(64).collect();
            sched.println(&format!("warning: {what} from {worker} {why}"));
        }
    }

    const CAUSES: usize = 64;

    /// Prints a failure report, the first [`Log::FAILURES`] of them; then says once that
    /// the rest are counted only (the failed rows carry every error).
    fn failure(&self, sched: &Scheduler, line: &str) {
        let n = self.failures.fetch_add(1, Ordering::SeqCst);
        if n < Log::FAILURES {
            sched.println(line);
        } else if n == Log::FAILURES {
            sched.println("warning: further failure reports are counted, not printed (runs.parquet keeps each error)");
        }
    }

    const FAILURES: usize = 20;
}

/// The worker id of a query, as the scheduler keeps it (a key chunk of at most 128
/// characters, as every lookup sees it).
fn worker_of(q: &Query) -> Option<String> {
    q.parameters().get("worker").map(|w| protocol::key_chunk(w).chars().take(128).collect())
}

fn reply_bytes(q: &Query, bytes: Vec<u8>) {
    let _ = q.reply(q.key_expr().clone(), bytes).wait();
}

fn reply_text(q: &Query, text: &str) {
    let _ = q.reply_err(text.to_string()).wait();
}

/// A refusal's text for a record error: who may not take part, and why.
fn refusal(e: &RecordError) -> String {
    match e {
        RecordError::Version { found } => format!(
            "refused: protocol version {found}, this coordinator speaks version {}; run workers built from the same lbsweep",
            protocol::PROTOCOL_VERSION
        ),
        RecordError::Model { expected, found } => format!(
            "refused: worker built from different code (build fingerprint {found:016x}, coordinator {expected:016x}); build the worker from the same lbsweep sources"
        ),
        RecordError::Plan { expected, found } => {
            format!("refused: message for plan {found:016x}, this coordinator serves plan {expected:016x} (another sweep)")
        }
        other => format!("rejected: {other}"),
    }
}

impl Server {
    /// Serves `sched` as sweep `sweep` on `session` (opened in router mode).
    pub fn start(session: Session, sched: Arc<Scheduler>, sweep: &str) -> Result<Server, Error> {
        let keys = Keys::for_sweep(sweep);
        let stop = Arc::new(AtomicBool::new(false));
        let told_done = Arc::new(Mutex::new(BTreeSet::new()));
        let log = Arc::new(Log::default());
        let z = |e: zenoh::Error| Error::Internal(format!("zenoh: {e}"));
        let mut threads = Vec::new();

        // This host's arithmetic, which every worker's must match (a few ms, once).
        let canary = lbsweep::sweep::canary::digest();
        // Lease queries are answered on Zenoh's callback when a task is free (no disk, no
        // wait: one thread hand-off less per task); those that must wait go to a thread
        // of ours that holds them.
        let leases = Arc::new(Leases {
            sched: sched.clone(),
            told: told_done.clone(),
            log: log.clone(),
            sweep: sweep.to_string(),
            lease_ms: sched.lease_time.as_millis() as u64,
            canary,
        });
        let (to_hold, held) = std::sync::mpsc::channel::<Held>();
        let lease_q = {
            let leases = leases.clone();
            session
                .declare_queryable(&keys.lease)
                .complete(true)
                .callback(move |q| {
                    if let Some(h) = leases.arrived(q) {
                        let _ = to_hold.send(h);
                    }
                })
                .wait()
                .map_err(z)?
        };
        {
            let (leases, stop) = (leases.clone(), stop.clone());
            threads.push(std::thread::spawn(move || leases.hold(&held, &stop)));
        }
        // Results queue while a group is written, and are taken as the next group: one
        // fsync for all that came during the last one (group commit), one thread.
        let result_q = session
            .declare_queryable(&keys.result)
            .complete(true)
            .with(zenoh::handlers::FifoChannel::new(RESULT_GROUP))
            .wait()
            .map_err(z)?;
        {
            let (sched, stop, log) = (sched.clone(), stop.clone(), log.clone());
            threads.push(std::thread::spawn(move || result_loop(&result_q, &sched, &stop, &log)));
        }
        let mut queryables = vec![lease_q];
        {
            let (sched, log) = (sched.clone(), log.clone());
            queryables.push(
                session
                    .declare_queryable(&keys.renew)
                    .complete(true)
                    .callback(move |q| renew(&q, &sched, &log))
                    .wait()
                    .map_err(z)?,
            );
        }
        // Libraries (encoding one may take a while for large clouds) and failure reports
        // (journaled: fsync): each on a thread of ours, not on a zenoh runtime thread.
        for (key, answer) in [(&keys.library, library as Answer), (&keys.fail, fail as Answer)] {
            let q = session.declare_queryable(key).complete(true).wait().map_err(z)?;
            let (sched, stop, log) = (sched.clone(), stop.clone(), log.clone());
            threads.push(std::thread::spawn(move || {
                while !stop.load(Ordering::SeqCst) {
                    match q.recv_timeout(Duration::from_millis(200)) {
                        Ok(Some(query)) => answer(&query, &sched, &log),
                        Ok(None) => {}
                        Err(_) => break,
                    }
                }
            }));
        }
        {
            let (sched, sweep) = (sched.clone(), sweep.to_string());
            queryables.push(
                session
                    .declare_queryable(&keys.status)
                    .complete(true)
                    .callback(move |q| reply_bytes(&q, sched.snapshot().to_json(&sweep).into_bytes()))
                    .wait()
                    .map_err(z)?,
            );
        }
        let gone = sched.clone();
        let subscriber = session
            .liveliness()
            .declare_subscriber(protocol::WORKER_TOKENS)
            .history(true)
            .callback(move |s| {
                let id = s.key_expr().as_str().rsplit('/').next().unwrap_or("").to_string();
                match s.kind() {
                    SampleKind::Delete => gone.worker_gone(&id),
                    SampleKind::Put => gone.worker_alive(&id),
                }
            })
            .wait()
            .map_err(z)?;
        Ok(Server { session, stop, threads, told_done, sched, _subscriber: subscriber, _queryables: queryables })
    }

    /// After the sweep is done: waits up to `linger` for every live remote worker to be told
    /// (so workers exit 0 rather than find the coordinator gone), then stops serving.
    pub fn shutdown(mut self, linger: Duration) {
        let until = Instant::now() + linger;
        while Instant::now() < until {
            let alive = self.sched.remote_alive();
            let told = self.told_done.lock().expect("told").clone();
            if alive.iter().all(|w| told.contains(w)) {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        self.stop.store(true, Ordering::SeqCst);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        let _ = self.session.close().wait();
    }
}

/// The worker id and payload of a worker's query; without them the query is rejected
/// (replied to, counted, logged once per cause) and None returned.
fn sender_and_payload(q: &Query, sched: &Scheduler, log: &Log, what: &str) -> Option<(String, Vec<u8>)> {
    let reject = |worker: &str, why: &str, reply: &str| {
        sched.count_rejected();
        log.note(sched, what, worker, why);
        reply_text(q, reply);
    };
    let Some(worker) = worker_of(q) else {
        reject("a client", "without ?worker=ID was rejected", "rejected: the selector needs ?worker=ID");
        return None;
    };
    // This process's own threads are `local-K`: a client may not pass for one (they need no
    // token, have no cap and their leases never expire).
    if is_local(&worker) {
        reject(&worker, "with a reserved worker id was rejected", "rejected: worker ids starting with local- are reserved");
        return None;
    }
    let Some(payload) = q.payload() else {
        reject(&worker, "without a payload was rejected", "rejected: no payload");
        return None;
    };
    Some((worker, payload.to_bytes().into_owned()))
}

/// Checks a worker's message and decodes its body; on failure the error reply is sent,
/// the message counted and the cause logged.
fn accept<T: serde::de::DeserializeOwned>(
    q: &Query,
    kind: RecordKind,
    plan: Option<u64>,
    sched: &Scheduler,
    log: &Log,
    what: &str,
) -> Option<(String, T)> {
    let (worker, bytes) = sender_and_payload(q, sched, log, what)?;
    match record::decode_one::<T>(&bytes, &protocol::expect_from_worker(kind, plan)) {
        Ok((_, v)) => Some((worker, v)),
        Err(e) => {
            sched.count_rejected();
            let text = refusal(&e);
            if text.starts_with("refused:") {
                sched.count_refused_worker(&worker);
            }
            log.note(sched, what, &worker, &text);
            reply_text(q, &text);
            None
        }
    }
}

/// A query's answer, given on a thread of ours.
type Answer = fn(&Query, &Scheduler, &Log);

/// A lease query held for a task to free up: the query, its worker, when it arrived.
type Held = (Query, String, Instant);

/// What answers lease queries.
struct Leases {
    sched: Arc<Scheduler>,
    told: Arc<Mutex<BTreeSet<String>>>,
    log: Arc<Log>,
    sweep: String,
    lease_ms: u64,
    /// This host's canary digest, which every worker's must equal.
    canary: u64,
}

impl Leases {
    /// A lease query has arrived (on Zenoh's callback): refused, answered, or returned
    /// to be held.
    fn arrived(&self, query: Query) -> Option<Held> {
        let arrived = Instant::now();
        let sched = &*self.sched;
        let (worker, req) = accept::<LeaseRequest>(&query, RecordKind::LeaseRequest, None, sched, &self.log, "lease request")?;
        if req.canary != self.canary {
            let text = format!(
                "refused: this host computes different floating-point results (canary digest {:016x}, coordinator {:016x}): its build or platform differs; build the worker with the same toolchain and lbsweep sources, on a platform whose results match",
                req.canary, self.canary
            );
            sched.count_arithmetic_refusal(&worker);
            self.log.note(sched, "lease request", &worker, &text);
            reply_text(&query, &text);
            return None;
        }
        sched.hello(&worker, &req.host, req.threads);
        self.answer(query, &worker, arrived, true).map(|q| (q, worker, arrived))
    }

    /// Answers a lease query if it can be answered now; gives the query back if not. A
    /// task handed to a `fresh` query (not held) is timed from its arrival `since`.
    fn answer(&self, query: Query, worker: &str, since: Instant, fresh: bool) -> Option<Query> {
        let sched = &*self.sched;
        // (A worker without its liveliness token, or at its lease cap, is told to wait:
        // the scheduler decides.)
        let reply = match sched.lease_group(worker) {
            Leased::Tasks(ids) => LeaseReply::Tasks {
                sweep: self.sweep.clone(),
                lease_ms: self.lease_ms,
                tasks: ids
                    .into_iter()
                    .map(|i| {
                        let (task, library) = sched.leased_task_for(i, worker);
                        LeasedTask { tag: sched.lease_tag(i, worker), task: Box::new(task), library }
                    })
                    .collect(),
            },
            Leased::Done => {
                self.told.lock().expect("told").insert(worker.to_string());
                LeaseReply::Done
            }
            Leased::Wait if since.elapsed() < HOLD => return Some(query),
            // Held a whole HOLD without a token: tell the worker, which opens a new session
            // (its token failed, or a stale disappearance of its last session's arrived late).
            Leased::Wait if !sched.is_alive(worker) => LeaseReply::NoToken,
            Leased::Wait => LeaseReply::Wait { retry_ms: 100 },
        };
        let bytes = protocol::frame(RecordKind::LeaseReply, sched.plan_fp, &reply).expect("replies encode");
        reply_bytes(&query, bytes);
        if fresh && matches!(reply, LeaseReply::Tasks { .. }) {
            sched.lease_served(since.elapsed());
        }
        None
    }

    /// Holds the queries that found no task free, answering each as soon as one frees up
    /// (a lease expires, a worker vanishes, the sweep ends) or after [`HOLD`].
    fn hold(&self, arrive: &std::sync::mpsc::Receiver<Held>, stop: &AtomicBool) {
        let mut held: VecDeque<Held> = VecDeque::new();
        while !stop.load(Ordering::SeqCst) {
            // Held queries are looked at every 20 ms; with none held, wake rarely (the stop flag).
            let wait = if held.is_empty() { Duration::from_millis(200) } else { Duration::from_millis(20) };
            match arrive.recv_timeout(wait) {
                Ok(h) => held.push_back(h),
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
            }
            while let Ok(h) = arrive.try_recv() {
                held.push_back(h);
            }
            for _ in 0..held.len() {
                let (query, worker, since) = held.pop_front().expect("counted");
                if let Some(back) = self.answer(query, &worker, since, false) {
                    held.push_back((back, worker, since));
                }
            }
        }
    }
}

fn result_loop(
    q: &zenoh::query::Queryable<zenoh::handlers::FifoChannelHandler<Query>>,
    sched: &Scheduler,
    stop: &AtomicBool,
    log: &Log,
) {
    while !stop.load(Ordering::SeqCst) {
        let first = match q.recv_timeout(Duration::from_millis(200)) {
            Ok(Some(query)) => query,
            Ok(None) => continue,
            Err(_) => break,
        };
        // Every result queued by now goes into this group (one fsync, then the acks).
        let mut bytes = first.payload().map_or(0, |p| p.len());
        let mut group = vec![first];
        while group.len() < RESULT_GROUP && bytes < GROUP_BYTES {
            match q.try_recv() {
                Ok(Some(query)) => {
                    bytes += query.payload().map_or(0, |p| p.len());
                    group.push(query);
                }
                _ => break,
            }
        }
        let group: Vec<(Query, String, Vec<u8>)> = group
            .into_iter()
            .filter_map(|query| sender_and_payload(&query, sched, log, "result").map(|(w, b)| (query, w, b)))
            .collect();
        // Each message holds the results of a lease group, end to end; one cut badly is
        // rejected whole (nothing in it is read).
        let mut messages: Vec<(&Query, &str, Vec<&[u8]>)> = Vec::new();
        for (query, worker, bytes) in &group {
            let text = match record::split(bytes) {
                Ok(recs) if recs.len() <= protocol::MAX_LEASE_GROUP => {
                    messages.push((query, worker, recs));
                    continue;
                }
                Ok(recs) => {
                    format!("rejected: {} results in one message, at most {}", recs.len(), protocol::MAX_LEASE_GROUP)
                }
                Err(e) => refusal(&e),
            };
            sched.count_rejected();
            log.note(sched, "result", worker, &text);
            reply_text(query, &text);
        }
        let items: Vec<(&str, &[u8])> = messages.iter().flat_map(|(_, w, recs)| recs.iter().map(move |r| (*w, *r))).collect();
        let mut acks = sched.complete_all(&items).into_iter();
        for (query, worker, recs) in &messages {
            let mine: Vec<protocol::Ack> = acks.by_ref().take(recs.len()).collect();
            answer_results(query, worker, recs, mine, sched, log);
        }
    }
}

/// Replies to a message of results: the acknowledgements, one per result, or, for a
/// message that is not this sweep's or this code's, the refusal's text.
fn answer_results(query: &Query, worker: &str, recs: &[&[u8]], acks: Vec<protocol::Ack>, sched: &Scheduler, log: &Log) {
    let expect = protocol::expect_from_worker(RecordKind::TaskResult, Some(sched.plan_fp));
    for (rec, ack) in recs.iter().zip(&acks) {
        if let protocol::Ack::Rejected(why) = ack {
            let text = match record::parse(rec).and_then(|(h, _, _)| expect.check(&h)) {
                Err(e) => refusal(&e),
                Ok(()) => format!("rejected: {why}"),
            };
            log.note(sched, "result", worker, &text);
            // Another sweep's, another build's or another version's: the whole message is.
            if text.starts_with("refused:") {
                reply_text(query, &text);
                return;
            }
        }
    }
    match protocol::frame(RecordKind::Acks, sched.plan_fp, &acks) {
        Ok(bytes) => reply_bytes(query, bytes),
        // (At most MAX_LEASE_GROUP acks of bounded texts: not expected, but a reply is due.)
        Err(e) => reply_text(query, &format!("rejected: the acknowledgements cannot be encoded: {e}")),
    }
}

fn renew(q: &Query, sched: &Scheduler, log: &Log) {
    if let Some((worker, r)) = accept::<Renew>(q, RecordKind::Renew, Some(sched.plan_fp), sched, log, "renewal") {
        let lost = sched.renew(&worker, &r.tasks);
        let bytes = protocol::frame(RecordKind::RenewReply, sched.plan_fp, &RenewReply { lost }).expect("replies encode");
        reply_bytes(q, bytes);
    }
}

fn library(q: &Query, sched: &Scheduler, log: &Log) {
    if let Some((worker, r)) =
        accept::<protocol::LibraryRequest>(q, RecordKind::LibraryRequest, Some(sched.plan_fp), sched, log, "library request")
    {
        match sched.library(&worker, r.digest) {
            Some(lib) => {
                reply_bytes(q, protocol::frame(RecordKind::Library, sched.plan_fp, &*lib).expect("libraries encode"));
            }
            None => reply_text(q, &format!("rejected: no leased task named attractor library {:016x}", r.digest)),
        }
    }
}

fn fail(q: &Query, sched: &Scheduler, log: &Log) {
    if let Some((worker, f)) =
        accept::<protocol::Failure>(q, RecordKind::Failure, Some(sched.plan_fp), sched, log, "failure report")
    {
        let error: String = f.error.chars().take(300).collect();
        log.failure(sched, &format!("warning: task {} failed on {worker}: {error}", f.task));
        let ack = sched.fail(&worker, f.task, &f.error);
        let bytes = protocol::frame(RecordKind::Ack, sched.plan_fp, &ack).expect("acks encode");
        reply_bytes(q, bytes);
    }
}

/// Opens the coordinator's session; errors name the cause (a port in use, a bad config).
pub fn open_router(listen: &[String], config: Option<&std::path::Path>) -> Result<(Session, Vec<String>), Error> {
    let c = lbsweep::net::router_config(listen, config).map_err(|e| match e {
        NetError::Open(m) => Error::Internal(m),
        other => Error::Input(other.to_string()),
    })?;
    let endpoints = lbsweep::net::endpoints(&c, "listen/endpoints");
    let session = lbsweep::net::open(c)
        .map_err(|e| Error::Input(format!("cannot listen on {}: {e} (is the port in use?)", endpoints.join(", "))))?;
    Ok((session, endpoints))
}
