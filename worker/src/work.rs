//! The worker's loop (protocol in `lbsweep::protocol`): every pool thread leases a group
//! of tasks, computes them in turn with `lbsweep::sweep::execute` (the code local mode
//! runs), returns their result records together (one message, unless they are large) and
//! leases again; a renewal thread keeps the leases of running tasks
//! alive. When the coordinator stops answering, the session is dropped and opened again
//! (with a fresh liveliness token), and results computed meanwhile are sent first. A task
//! names its attractor library by digest; the worker fetches each library once and keeps
//! it.

use std::collections::{HashMap, VecDeque};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use lbsweep::analysis::library::Library;
use lbsweep::net::{self, NetError};
use lbsweep::protocol::{self, Ack, Failure, Keys, LeaseReply, LeaseRequest, LeasedTask, LibraryRequest, Renew, RenewReply};
use lbsweep::record::{self, RecordKind};
use lbsweep::sweep::{Task, execute};
use zenoh::{Session, Wait};

use crate::{Args, End, connect, secs};

/// What one pool thread saw last.
enum Outcome {
    Done,
    Refused(String),
    /// The coordinator stopped answering.
    Lost,
}

/// State shared by the pool threads and the renewal thread.
struct Shared {
    id: String,
    host: String,
    threads: u32,
    version: u16,
    model: u64,
    /// This host's canary digest (its arithmetic), sent with every lease request.
    canary: u64,
    /// Running tasks: id → (sweep, plan, the lease's tag).
    held: Mutex<HashMap<u64, (String, u64, u64)>>,
    /// Results that could not be delivered yet: (sweep, plan, task, record).
    unsent: Mutex<Vec<(String, u64, u64, Vec<u8>)>>,
    lease_ms: AtomicU64,
    done: AtomicBool,
    /// Some thread found the coordinator gone: every thread ends this session.
    lost: AtomicBool,
    /// The coordinator answered a result with `Retry`: results must wait for its restart.
    must_deliver: AtomicBool,
    /// The coordinator answered since this was last cleared (the unreachable clock restarts).
    answered: AtomicBool,
    tasks: AtomicU64,
    runs: AtomicU64,
    /// Warnings already printed (once each).
    said: Mutex<std::collections::BTreeSet<String>>,
    /// The attractor libraries this worker fetched, by digest, newest first (at most
    /// `protocol::MAX_HELD_LIBRARIES`), and the lock one fetch holds.
    libraries: Mutex<VecDeque<(u64, Arc<Library>)>>,
    fetching: Mutex<()>,
}

impl Shared {
    /// `task` with its attractor library of digest `library`, from those held, or
    /// fetched from the coordinator (and kept) if not held. One thread fetches at a time,
    /// so threads waiting for the same library get the one fetch.
    fn with_library(
        &self,
        session: &Session,
        sweep: &str,
        plan: u64,
        mut task: Box<Task>,
        library: Option<u64>,
    ) -> Result<Box<Task>, String> {
        let Some(digest) = library else { return Ok(task) };
        let _one_fetch = self.fetching.lock().expect("fetching");
        let held = self.libraries.lock().expect("libraries").iter().find(|l| l.0 == digest).map(|l| l.1.clone());
        let lib = match held {
            Some(lib) => lib,
            None => {
                let lib = Arc::new(self.fetch_library(session, sweep, plan, digest)?);
                let mut held = self.libraries.lock().expect("libraries");
                held.push_front((digest, lib.clone()));
                held.truncate(protocol::MAX_HELD_LIBRARIES);
                lib
            }
        };
        task.library = Some((*lib).clone());
        Ok(task)
    }

    /// The library of `digest`, from the coordinator; checked against its digest.
    fn fetch_library(&self, session: &Session, sweep: &str, plan: u64, digest: u64) -> Result<Library, String> {
        let selector = format!("{}?worker={}", Keys::for_sweep(sweep).library, self.id);
        let msg = self.frame(RecordKind::LibraryRequest, plan, &LibraryRequest { worker: self.id.clone(), digest });
        let expect = protocol::expect_from_coordinator(RecordKind::Library);
        let fetch = |_| {
            net::request(session, &selector, msg.clone(), Duration::from_secs(60), &expect)
                .and_then(|(_, body)| net::decode::<Library>(&selector, &body))
        };
        // A few tries: a lost reply must not cost the task.
        let lib = (0..3)
            .map(fetch)
            .find_map(Result::ok)
            .ok_or_else(|| format!("the attractor library {digest:016x} could not be fetched from the coordinator"))?;
        if lib.digest() != digest {
            return Err(format!("the attractor library fetched as {digest:016x} has digest {:016x}", lib.digest()));
        }
        Ok(lib)
    }

    fn frame<T: serde::Serialize>(&self, kind: RecordKind, plan: u64, v: &T) -> Vec<u8> {
        let body = lbsweep::codec::encode(v).expect("messages encode");
        record::frame_as_version(self.version, kind, plan, self.model, &body)
    }

    fn warn_once(&self, text: String) {
        if self.said.lock().expect("said").insert(text.clone()) {
            eprintln!("warning: {text}");
        }
    }
}

fn check_args(a: &Args) -> Result<(u32, u64), End> {
    a.net.check().map_err(End::BadInput)?;
    for (name, v, max) in [
        ("--wait-secs", a.wait_secs, 1e7),
        ("--restart-secs", a.restart_secs, 1e7),
        ("--transport-lease-secs", a.transport_lease_secs, 3600.0),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= max) {
            return Err(End::BadInput(format!("{name} must be > 0 and <= {max} (got {v})")));
        }
    }
    let threads = lbsweep::sweep::limits::thread_count(a.threads, "--threads").map_err(End::BadInput)?;
    let model = match &a.fake_build_fingerprint {
        Some(h) => u64::from_str_radix(h, 16).map_err(|_| End::BadInput(format!("--fake-build-fingerprint {h} is not hex")))?,
        None => protocol::build_fingerprint(),
    };
    Ok((threads as u32, model))
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "host".into())
}

/// Runs the worker until the sweep is done, it is refused, or the coordinator stays away.
pub fn run(a: &Args) -> End {
    let (threads, model) = match check_args(a) {
        Ok(v) => v,
        Err(e) => return e,
    };
    if a.perturb_exp {
        lbsweep::math::set_perturbed(true);
    }
    // The arithmetic check the coordinator makes before it hands out work (a few ms).
    let canary = lbsweep::sweep::canary::digest();
    let host = hostname();
    // Host and PID, and a nonce: containers share host names and PIDs.
    let nonce = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.subsec_nanos()).unwrap_or(0)
        ^ std::process::id().rotate_left(16);
    let sh = Arc::new(Shared {
        id: protocol::key_chunk(&format!("{host}-{}-{:06x}", std::process::id(), nonce & 0xff_ffff)),
        host,
        threads,
        version: a.fake_protocol_version.unwrap_or(protocol::PROTOCOL_VERSION),
        model,
        canary,
        held: Mutex::new(HashMap::new()),
        unsent: Mutex::new(Vec::new()),
        lease_ms: AtomicU64::new(30_000),
        done: AtomicBool::new(false),
        lost: AtomicBool::new(false),
        must_deliver: AtomicBool::new(false),
        answered: AtomicBool::new(false),
        tasks: AtomicU64::new(0),
        runs: AtomicU64::new(0),
        said: Mutex::new(Default::default()),
        libraries: Mutex::new(VecDeque::new()),
        fetching: Mutex::new(()),
    });
    let pool = match rayon::ThreadPoolBuilder::new()
        .num_threads(threads as usize)
        .thread_name(|k| format!("lbsweep-worker-{k}"))
        .build()
    {
        Ok(p) => p,
        Err(e) => return End::Unreachable(format!("cannot start {threads} threads: {e}")),
    };
    let mut unreachable_since: Option<Instant> = None;
    // Has a coordinator answered this worker yet (then its end can be told from a cut)?
    let mut served = false;
    let done = || {
        format!("worker {} computed {} tasks ({} runs)", sh.id, sh.tasks.load(Ordering::SeqCst), sh.runs.load(Ordering::SeqCst))
    };
    loop {
        // A worker holding a result the coordinator said it could not journal (a full disk)
        // never concludes that the coordinator has ended: it waits for a restart
        // (--wait-secs). Any other undelivered result belongs to a task that a coordinator
        // ending normally had completed elsewhere, and that a restarted one leases again.
        let session = match connect::open(a, served && !sh.must_deliver.load(Ordering::SeqCst), &done) {
            Ok(s) => s,
            Err(e) => return e,
        };
        let token = session.liveliness().declare_token(protocol::worker_token(&sh.id)).wait();
        if let Err(e) = &token {
            sh.warn_once(format!(
                "cannot declare this worker's liveliness token ({e}); the coordinator gives no work without it"
            ));
        }
        eprintln!("worker {} connected to {} ({threads} threads)", sh.id, a.net.connect.join(", "));
        flush_unsent(&session, &sh);
        let stop_renew = Arc::new(AtomicBool::new(false));
        let renewer = {
            let (session, sh, stop) = (session.clone(), sh.clone(), stop_renew.clone());
            std::thread::spawn(move || renew_loop(&session, &sh, &stop))
        };
        let lease_key = Keys::for_sweep(a.sweep.as_deref().unwrap_or("*")).lease;
        sh.lost.store(false, Ordering::SeqCst);
        let outcomes: Vec<Outcome> = pool.broadcast(|_| thread_loop(&session, &sh, &lease_key));
        stop_renew.store(true, Ordering::SeqCst);
        let _ = renewer.join();
        // A worker for one sweep that was never answered: is the coordinator serving another?
        if let Some(want) = &a.sweep
            && !served
            && !sh.answered.load(Ordering::SeqCst)
        {
            let there = served_sweeps(&session);
            if !there.is_empty() && !there.iter().any(|n| protocol::key_chunk(n) == protocol::key_chunk(want)) {
                let _ = session.close().wait();
                return End::BadInput(format!(
                    "the coordinator at {} serves sweep {}, not {want:?} (--sweep); leave --sweep out to work for it",
                    a.net.connect.join(", "),
                    there.iter().map(|s| format!("{s:?}")).collect::<Vec<_>>().join(", ")
                ));
            }
        }
        drop(token);
        let _ = session.close().wait();
        let (tasks, runs) = (sh.tasks.load(Ordering::SeqCst), sh.runs.load(Ordering::SeqCst));
        if let Some(why) = outcomes.iter().find_map(|o| if let Outcome::Refused(m) = o { Some(m.clone()) } else { None }) {
            return End::Refused(format!("worker {}: the coordinator {why}", sh.id));
        }
        if sh.done.load(Ordering::SeqCst) {
            println!("worker {}: the sweep is done; computed {tasks} tasks ({runs} runs)", sh.id);
            return End::Done;
        }
        // The clock of --wait-secs runs from the coordinator's last answer.
        if sh.answered.swap(false, Ordering::SeqCst) {
            unreachable_since = None;
            served = true;
        }
        let since = *unreachable_since.get_or_insert_with(Instant::now);
        if since.elapsed() >= secs(a.wait_secs) {
            return End::Unreachable(format!("the coordinator has not answered for {:.0} s", a.wait_secs));
        }
        eprintln!("worker {}: the coordinator stopped answering; reconnecting", sh.id);
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// The sweeps the coordinator serves, from their status replies (`"sweep":"NAME"`).
fn served_sweeps(session: &Session) -> Vec<String> {
    let Ok(replies) = session.get(Keys::for_sweep("*").status).timeout(Duration::from_secs(3)).wait() else { return Vec::new() };
    let mut names = Vec::new();
    while let Ok(r) = replies.recv() {
        if let Ok(sample) = r.result() {
            let text = String::from_utf8_lossy(&sample.payload().to_bytes()).into_owned();
            if let Some(name) = text.strip_prefix("{\"sweep\":\"").and_then(|t| t.split('"').next()) {
                names.push(name.to_string());
            }
        }
    }
    names
}

/// One pool thread: lease, compute, return, until done, refused or lost.
fn thread_loop(session: &Session, sh: &Shared, lease_key: &str) -> Outcome {
    let mut misses = 0u32;
    let request = LeaseRequest { worker: sh.id.clone(), threads: sh.threads, host: sh.host.clone(), canary: sh.canary };
    loop {
        if sh.done.load(Ordering::SeqCst) {
            return Outcome::Done;
        }
        if sh.lost.load(Ordering::SeqCst) {
            return Outcome::Lost;
        }
        let selector = format!("{lease_key}?worker={}", sh.id);
        let msg = sh.frame(RecordKind::LeaseRequest, 0, &request);
        let expect = protocol::expect_from_coordinator(RecordKind::LeaseReply);
        let reply = net::request(session, &selector, msg, Duration::from_secs(15), &expect)
            .and_then(|(h, body)| net::decode::<LeaseReply>(&selector, &body).map(|r| (h, r)));
        if reply.is_ok() {
            sh.answered.store(true, Ordering::SeqCst);
        }
        match reply {
            Ok((h, LeaseReply::Tasks { sweep, lease_ms, tasks })) => {
                misses = 0;
                sh.lease_ms.store(lease_ms.max(300), Ordering::SeqCst);
                if let Some(o) = compute_group(session, sh, &sweep, h.plan, tasks) {
                    return o;
                }
            }
            Ok((_, LeaseReply::Wait { retry_ms })) => {
                misses = 0;
                std::thread::sleep(Duration::from_millis(retry_ms.min(5_000)));
            }
            Ok((_, LeaseReply::Done)) => {
                sh.done.store(true, Ordering::SeqCst);
                return Outcome::Done;
            }
            Ok((_, LeaseReply::NoToken)) => {
                sh.warn_once("the coordinator does not see this worker's liveliness token; opening a new session".into());
                sh.lost.store(true, Ordering::SeqCst);
                return Outcome::Lost;
            }
            Err(NetError::Query { message, .. }) if message.starts_with("refused:") || message.starts_with("rejected:") => {
                return Outcome::Refused(message);
            }
            Err(e) => {
                misses += 1;
                if misses >= 4 {
                    sh.lost.store(true, Ordering::SeqCst);
                    return Outcome::Lost;
                }
                sh.warn_once(format!("lease: {e}; retrying"));
                std::thread::sleep(Duration::from_millis(250 << misses));
            }
        }
    }
}

/// Computes a lease group's tasks in turn and delivers their results in one message;
/// Some(outcome) if the thread must stop. Every task of the group is renewed from the
/// start (those waiting their turn too) until its result is delivered.
fn compute_group(session: &Session, sh: &Shared, sweep: &str, plan: u64, tasks: Vec<LeasedTask>) -> Option<Outcome> {
    let keys = Keys::for_sweep(sweep);
    sh.held.lock().expect("held").extend(tasks.iter().map(|t| (t.task.id, (sweep.to_string(), plan, t.tag))));
    let mut results: Vec<(u64, u64, Vec<u8>)> = Vec::new();
    for LeasedTask { task, library, .. } in tasks {
        let id = task.id;
        let outcome = sh.with_library(session, sweep, plan, task, library).and_then(|task| {
            let weight = task.weight() as u64;
            match catch_unwind(AssertUnwindSafe(|| execute(&task))) {
                Ok(r) => Ok((weight, sh.frame(RecordKind::TaskResult, plan, &r))),
                Err(p) => Err(lbsweep::sweep::task::panic_text(p.as_ref())),
            }
        });
        match outcome {
            Ok((_, rec)) if rec.len() > record::MAX_BODY_BYTES => {
                let error = format!("the result is {} bytes, over the {}-byte record limit", rec.len(), record::MAX_BODY_BYTES);
                sh.held.lock().expect("held").remove(&id);
                report_failure(session, sh, &keys.fail, plan, id, error);
            }
            Ok((weight, rec)) => results.push((id, weight, rec)),
            Err(error) => {
                sh.held.lock().expect("held").remove(&id);
                report_failure(session, sh, &keys.fail, plan, id, error);
            }
        }
    }
    let sent = deliver_all(session, sh, sweep, results.iter().map(|(id, _, rec)| (*id, rec.clone())).collect());
    let mut held = sh.held.lock().expect("held");
    for (id, _, _) in &results {
        held.remove(id);
    }
    drop(held);
    match sent {
        Delivery::Delivered => {
            sh.tasks.fetch_add(results.len() as u64, Ordering::SeqCst);
            sh.runs.fetch_add(results.iter().map(|r| r.1).sum::<u64>(), Ordering::SeqCst);
            None
        }
        Delivery::Refused(m) => Some(Outcome::Refused(m)),
        Delivery::Unreachable(kept) => {
            sh.unsent.lock().expect("unsent").extend(kept.into_iter().map(|(id, rec)| (sweep.to_string(), plan, id, rec)));
            sh.lost.store(true, Ordering::SeqCst);
            Some(Outcome::Lost)
        }
    }
}

/// Tells the coordinator that `task` failed here (it may lease it to another worker).
fn report_failure(session: &Session, sh: &Shared, key: &str, plan: u64, task: u64, error: String) {
    eprintln!("warning: task {task} failed on this worker: {error}");
    let msg = sh.frame(RecordKind::Failure, plan, &Failure { worker: sh.id.clone(), task, error });
    let selector = format!("{key}?worker={}", sh.id);
    let _ = net::request(session, &selector, msg, Duration::from_secs(15), &protocol::expect_from_coordinator(RecordKind::Ack));
}

enum Delivery {
    Delivered,
    Refused(String),
    /// Not delivered: these results (task, record) are kept for the coordinator's return.
    Unreachable(Vec<(u64, Vec<u8>)>),
}

/// The most bytes of results sent in one message (a group's results go in as few
/// messages as this and `protocol::MAX_LEASE_GROUP` results a message allow).
const MESSAGE_BYTES: usize = 16 << 20;

/// Sends result records (task, record) of one sweep and plan in messages of up to
/// [`MESSAGE_BYTES`] and `protocol::MAX_LEASE_GROUP` records; what is not delivered is
/// handed back.
fn deliver_all(session: &Session, sh: &Shared, sweep: &str, results: Vec<(u64, Vec<u8>)>) -> Delivery {
    let key = Keys::for_sweep(sweep).result;
    let mut kept = Vec::new();
    let mut batch: Vec<(u64, Vec<u8>)> = Vec::new();
    let mut bytes = 0;
    let mut results = results.into_iter().peekable();
    while let Some(r) = results.next() {
        bytes += r.1.len();
        batch.push(r);
        let full =
            batch.len() >= protocol::MAX_LEASE_GROUP || results.peek().is_none_or(|next| bytes + next.1.len() > MESSAGE_BYTES);
        if !full {
            continue;
        }
        let sending = std::mem::take(&mut batch);
        bytes = 0;
        match deliver(session, sh, &key, &sending) {
            Sent::Delivered => {}
            Sent::Refused(m) => return Delivery::Refused(m),
            Sent::Kept => kept.extend(sending),
        }
    }
    if kept.is_empty() { Delivery::Delivered } else { Delivery::Unreachable(kept) }
}

/// What became of one message of results.
enum Sent {
    Delivered,
    Refused(String),
    /// Not journaled (the coordinator is away, or cannot write): keep them.
    Kept,
}

/// Sends result records in one message, retrying a few times; the coordinator fsyncs
/// them before it acknowledges each.
fn deliver(session: &Session, sh: &Shared, key: &str, recs: &[(u64, Vec<u8>)]) -> Sent {
    let selector = format!("{key}?worker={}", sh.id);
    let expect = protocol::expect_from_coordinator(RecordKind::Acks);
    let payload: Vec<u8> = recs.iter().flat_map(|(_, r)| r.iter().copied()).collect();
    let tasks = || recs.iter().map(|(t, _)| t.to_string()).collect::<Vec<_>>().join(", ");
    for attempt in 0..4u32 {
        let reply = net::request(session, &selector, payload.clone(), Duration::from_secs(60), &expect)
            .and_then(|(_, body)| net::decode::<Vec<Ack>>(&selector, &body));
        match reply {
            Ok(acks) if acks.len() == recs.len() => {
                for ((task, _), ack) in recs.iter().zip(&acks) {
                    match ack {
                        Ack::Accepted | Ack::Duplicate => {}
                        Ack::Rejected(why) => sh.warn_once(format!("the result of task {task} was rejected: {why}")),
                        // The coordinator cannot journal it now (a full disk): kept for a
                        // restarted one (the accepted ones are duplicates then, dropped).
                        Ack::Retry(why) => {
                            sh.must_deliver.store(true, Ordering::SeqCst);
                            sh.warn_once(format!("the results of tasks {} are kept for a restarted coordinator: {why}", tasks()));
                            return Sent::Kept;
                        }
                    }
                }
                return Sent::Delivered;
            }
            Ok(acks) => {
                sh.warn_once(format!("{} acknowledgements for {} results; sending again", acks.len(), recs.len()));
                std::thread::sleep(Duration::from_millis(250 << attempt));
            }
            Err(NetError::Query { message, .. }) if message.starts_with("refused:") => {
                // Another sweep is served now (the coordinator was restarted with another
                // plan): these results are of no use to it, but the worker may serve the new one.
                if message.contains("another sweep") {
                    sh.warn_once(format!("the results of tasks {} were {message}; dropped", tasks()));
                    return Sent::Delivered;
                }
                return Sent::Refused(message);
            }
            Err(NetError::Query { message, .. }) if message.starts_with("rejected:") => {
                sh.warn_once(format!("the results of tasks {} were {message}", tasks()));
                return Sent::Delivered;
            }
            Err(_) => std::thread::sleep(Duration::from_millis(250 << attempt)),
        }
    }
    Sent::Kept
}

/// Sends the results kept while the coordinator was away.
fn flush_unsent(session: &Session, sh: &Shared) {
    let pending: Vec<(String, u64, u64, Vec<u8>)> = std::mem::take(&mut *sh.unsent.lock().expect("unsent"));
    // By sweep and plan: a message of another plan's results is refused whole.
    let mut by_plan: HashMap<(String, u64), Vec<(u64, Vec<u8>)>> = HashMap::new();
    for (sweep, plan, task, rec) in pending {
        by_plan.entry((sweep, plan)).or_default().push((task, rec));
    }
    for ((sweep, plan), recs) in by_plan {
        if let Delivery::Unreachable(kept) = deliver_all(session, sh, &sweep, recs) {
            sh.unsent.lock().expect("unsent").extend(kept.into_iter().map(|(t, r)| (sweep.clone(), plan, t, r)));
        }
    }
}

/// Renews the leases of running tasks every third of the lease.
fn renew_loop(session: &Session, sh: &Shared, stop: &AtomicBool) {
    let mut last = Instant::now();
    while !stop.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(50));
        let every = Duration::from_millis(sh.lease_ms.load(Ordering::SeqCst) / 3);
        if last.elapsed() < every {
            continue;
        }
        last = Instant::now();
        let held: Vec<(u64, (String, u64, u64))> = sh.held.lock().expect("held").iter().map(|(k, v)| (*k, v.clone())).collect();
        let mut by_sweep: HashMap<(String, u64), Vec<(u64, u64)>> = HashMap::new();
        for (t, (sweep, plan, tag)) in held {
            by_sweep.entry((sweep, plan)).or_default().push((t, tag));
        }
        for ((sweep, plan), tasks) in by_sweep {
            let selector = format!("{}?worker={}", Keys::for_sweep(&sweep).renew, sh.id);
            let msg = sh.frame(RecordKind::Renew, plan, &Renew { worker: sh.id.clone(), tasks });
            let expect = protocol::expect_from_coordinator(RecordKind::RenewReply);
            if let Ok((_, body)) = net::request(session, &selector, msg, Duration::from_secs(5), &expect)
                && let Ok(r) = net::decode::<RenewReply>(&selector, &body)
                && !r.lost.is_empty()
            {
                sh.warn_once(format!("tasks {:?} were leased to another worker meanwhile", r.lost));
            }
        }
    }
}
