//! The coordinator ⇄ worker protocol: message bodies, key expressions and the identity of
//! the code. Every message is a [`crate::record`] (header with format version, plan and
//! build fingerprints, length and CRC-32C), so a message from other code, of another
//! sweep, truncated or damaged is told apart and refused with its reason; no transport
//! type appears here (the Zenoh session lives in `net`, behind the `net` feature).
//!
//! Work is pulled:
//!
//! 1. `lbsweep/<sweep>/lease`: a worker's query carries a [`LeaseRequest`]; the reply is a
//!    [`LeaseReply`]: a lease group (one or more tasks, each with its lease's tag, for one
//!    thread to compute in turn), `Wait` (held briefly by the coordinator first, so idle
//!    workers do not spin), or `Done`. The coordinator sizes the groups so that one takes
//!    about [`LEASE_GROUP_SECS`] on a thread, from the cost per run it measures: tasks of
//!    milliseconds do not cost a round trip each, and the plan (so the tables, the
//!    journal and its resumption) does not depend on any timing. A refusal (other
//!    code, another protocol or sweep) is an error reply in plain text, readable by a
//!    worker of any version. A worker gets work only while its liveliness token (6.) is
//!    present, and at most as many lease groups as it declares threads. The attractor library
//!    of the early exit (up to ~130 kB per nonperiodic attractor) travels by reference:
//!    a task names its library by digest ([`crate::analysis::library::Library::digest`]), and a worker that does
//!    not hold it asks for it at `lbsweep/<sweep>/library` ([`LibraryRequest`]; reply
//!    kind `Library`), one thread at a time, so each worker is sent each library once.
//!    (Attached to the first lease instead, it would go to every thread of a worker
//!    whose lease queries were held while the discovery pass ran.)
//! 2. `lbsweep/<sweep>/renew`: while it computes, a worker renews its leases ([`Renew`])
//!    every third of the lease; a frozen worker stops renewing and its task is re-leased.
//!    Only the caller's own leases are renewed: a task that is pending again is leased
//!    back only to a worker showing that lease's tag.
//! 3. `lbsweep/<sweep>/result`: the query's payload is the result records of a lease
//!    group laid end to end (kind `TaskResult`, the journal's own record; see
//!    [`crate::record::split`]); the reply is a record of kind `Acks`, one [`Ack`] per
//!    result in order, sent once they are on disk. At least once: a duplicate (a slow
//!    worker finishing a re-leased task) is acknowledged and dropped.
//! 4. `lbsweep/<sweep>/fail`: a [`Failure`] (the task panicked on this worker).
//! 5. `lbsweep/<sweep>/status`: JSON progress, for `lbsweep status` and any Zenoh client.
//! 6. `lbsweep/workers/<id>`: each worker's liveliness token; its disappearance (a killed
//!    worker) returns the worker's leases to pending at once.
//!
//! The worker's id travels in the selector (`?worker=ID`): Zenoh's stable API does not
//! say who sent a query.

use serde::{Deserialize, Serialize};

use crate::record::{Expect, RecordKind};
use crate::sweep::Task;

/// Protocol version: the record format's version (one number for bytes on disk and on
/// the wire).
pub const PROTOCOL_VERSION: u16 = crate::record::FORMAT_VERSION;

/// Fingerprint of the code that computes results: a hash of the tokens of the library's
/// source, comments left out, without the network and command-line modules (`net.rs`,
/// `cli.rs`), which compute nothing (shared/build.rs; what counts and why:
/// shared/fingerprint.rs). Two builds agree on it exactly when they integrate, classify,
/// plan and encode the same way, so results of different builds never mix, while a
/// comment fixed anywhere or a change of the transport keeps every journal valid. The
/// record codec, the framing and this module count although the record layout has a
/// version of its own ([`PROTOCOL_VERSION`]): that number is bumped by hand, and bincode
/// decodes a reordered message into the new layout without an error, so this is what
/// refuses a worker whose messages mean something else.
pub fn build_fingerprint() -> u64 {
    u64::from_str_radix(env!("LBSWEEP_SOURCE_HASH"), 16).expect("build.rs writes 16 hex digits")
}

/// `value` as a record of `kind` for `plan`, computed by this build: the framing of every
/// journal record and every message the coordinator sends.
pub fn frame<T: Serialize>(kind: RecordKind, plan: u64, value: &T) -> Result<Vec<u8>, crate::codec::CodecError> {
    crate::record::encode(kind, plan, build_fingerprint(), value)
}

/// The prefix of every key.
pub const ROOT: &str = "lbsweep";

/// A sweep name as one key-expression chunk: characters Zenoh gives meaning to
/// (`/ * $ ? #`), and anything outside `[A-Za-z0-9_.-]`, become `_`.
pub fn key_chunk(name: &str) -> String {
    let s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || "_.-".contains(c) { c } else { '_' }).collect();
    if s.is_empty() { "_".into() } else { s }
}

/// The key expressions of one sweep (`sweep` = "*" for a worker that takes any sweep).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    pub lease: String,
    pub renew: String,
    pub result: String,
    pub fail: String,
    pub status: String,
    pub library: String,
}

impl Keys {
    pub fn for_sweep(sweep: &str) -> Keys {
        let s = if sweep == "*" { "*".to_string() } else { key_chunk(sweep) };
        let k = |leaf: &str| format!("{ROOT}/{s}/{leaf}");
        Keys {
            lease: k("lease"),
            renew: k("renew"),
            result: k("result"),
            fail: k("fail"),
            status: k("status"),
            library: k("library"),
        }
    }
}

/// Liveliness token key of a worker, and the expression matching all of them.
pub fn worker_token(worker: &str) -> String {
    format!("{ROOT}/workers/{}", key_chunk(worker))
}
pub const WORKER_TOKENS: &str = "lbsweep/workers/*";

/// A worker asks for work.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LeaseRequest {
    pub worker: String,
    /// Threads of the worker (for the status, and its lease cap).
    pub threads: u32,
    pub host: String,
    /// The digest of the worker's canary ([`crate::sweep::canary`]): its arithmetic.
    pub canary: u64,
}

/// About how long a lease group keeps a worker thread busy (the coordinator's target).
pub const LEASE_GROUP_SECS: f64 = 2.0;

/// The most tasks in one lease group, and the most results in one message (a message
/// with more is rejected whole).
pub const MAX_LEASE_GROUP: usize = 64;

/// One task of a lease group: the task, the tag of its lease (the coordinator's
/// signature, which a renewal must show) and the digest of its attractor library (early
/// exit), which the task does not carry: the worker fills it in from the libraries it
/// holds, fetching it once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LeasedTask {
    pub tag: u64,
    pub task: Box<Task>,
    pub library: Option<u64>,
}

/// The most libraries a worker keeps (a sweep's tasks need one per set of Mach numbers a
/// task spans: one for a basin grid, one per Mach number of a basin sweep across Mach);
/// beyond it the oldest is dropped (and fetched again if named again).
pub const MAX_HELD_LIBRARIES: usize = 64;

/// A worker asks for the attractor library of this digest (a leased task named it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LibraryRequest {
    pub worker: String,
    pub digest: u64,
}

/// The coordinator's answer to a lease request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum LeaseReply {
    /// Compute these tasks, one after the other, and return their results in one
    /// message; renew every lease every `lease_ms / 3` until then.
    Tasks { sweep: String, lease_ms: u64, tasks: Vec<LeasedTask> },
    /// Nothing to lease now (every pending task is leased); ask again.
    Wait { retry_ms: u64 },
    /// The sweep is complete: exit.
    Done,
    /// The coordinator does not see this worker's liveliness token: open a new session
    /// (declaring the token again) and ask again.
    NoToken,
}

/// A worker renews the leases of the tasks it is computing: (task, the lease's tag).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Renew {
    pub worker: String,
    pub tasks: Vec<(u64, u64)>,
}

/// The tasks among a [`Renew`]'s that are no longer this worker's (re-leased or done):
/// the worker may finish them, but its results will likely be duplicates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RenewReply {
    pub lost: Vec<u64>,
}

/// A task failed on a worker (a panic in the model code: results are never partial).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    pub worker: String,
    pub task: u64,
    pub error: String,
}

/// The coordinator's answer to a result or a failure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Ack {
    /// Journaled.
    Accepted,
    /// Already done; dropped.
    Duplicate,
    /// Not accepted (the reason); the worker logs it and goes on.
    Rejected(String),
    /// Not journaled, through no fault of the result (the coordinator cannot write its
    /// journal): the worker keeps it and sends it to a restarted coordinator.
    Retry(String),
}

/// What a coordinator expects of a worker's message of `kind`: this code, and this plan
/// once the worker has one (lease requests come before the worker knows the plan).
pub fn expect_from_worker(kind: RecordKind, plan: Option<u64>) -> Expect {
    Expect { kind, plan, model: Some(build_fingerprint()) }
}

/// What a worker expects of the coordinator's replies: any model (a refusal from other
/// code must still be readable, to be shown).
pub fn expect_from_coordinator(kind: RecordKind) -> Expect {
    Expect { kind, plan: None, model: None }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_chunks_carry_no_wildcards_or_separators() {
        assert_eq!(key_chunk("fig4-ours"), "fig4-ours");
        assert_eq!(key_chunk("a/b*c$d?e#f g"), "a_b_c_d_e_f_g");
        assert_eq!(Keys::for_sweep("quick").lease, "lbsweep/quick/lease");
        assert_eq!(Keys::for_sweep("*").status, "lbsweep/*/status");
    }

    #[test]
    fn the_build_fingerprint_is_the_source_hash() {
        assert_ne!(build_fingerprint(), 0);
        assert_eq!(format!("{:016x}", build_fingerprint()), env!("LBSWEEP_SOURCE_HASH"));
    }
}
