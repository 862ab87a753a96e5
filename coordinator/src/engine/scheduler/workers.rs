//! The table of workers a sweep knows: whose liveliness token is present, the threads
//! each declares (its lease cap), what each computed and was sent, and the workers
//! refused. Bounded, so a flood of tokens or ids cannot grow it without end. Pure.

use std::collections::{BTreeMap, BTreeSet};

use super::super::status::WorkerStats;

/// Longest worker id or host name kept from the network.
const MAX_NAME: usize = 128;

/// The most lease groups one remote worker holds at once: its declared threads, at most
/// this (a worker asks for what its threads can run; a client that declares more, or
/// lies, cannot take a sweep's tasks hostage). Tasks taken back by a renewal count a
/// group each.
pub const MAX_LEASES_PER_WORKER: u32 = 256;

/// The most remote workers a coordinator keeps track of; tokens beyond it get no work.
pub const MAX_WORKERS: usize = 4096;

/// Workers of this process are named `local-K`.
pub fn is_local(worker: &str) -> bool {
    worker.starts_with("local-")
}

/// A name from the network, as it is kept.
pub fn clip(s: &str) -> String {
    s.chars().take(MAX_NAME).collect()
}

/// The workers, by id.
#[derive(Debug, Default)]
pub struct Workers {
    table: BTreeMap<String, WorkerStats>,
    /// Workers refused because their canary digest differs (other arithmetic).
    arithmetic_refused: BTreeSet<String>,
    /// Workers refused for any cause (bounded, as the table).
    refused: BTreeSet<String>,
}

impl Workers {
    /// A worker's liveliness token appeared. At most [`MAX_WORKERS`] are tracked: when the
    /// table is full, a vanished worker holding no lease (`holding`: the workers that
    /// hold one, asked for only then) makes room, one that computed nothing first, so
    /// churn over days or a flood of tokens never locks new workers out. False: no room.
    pub fn alive<'a>(&mut self, worker: &str, holding: impl FnOnce() -> BTreeSet<&'a str>) -> bool {
        let id = clip(worker);
        if self.table.len() >= MAX_WORKERS && !self.table.contains_key(&id) {
            let holding = holding();
            let victim = self
                .table
                .iter()
                .filter(|(k, w)| !w.alive && !holding.contains(k.as_str()))
                .min_by_key(|(_, w)| w.tasks)
                .map(|(k, _)| k.clone());
            match victim {
                Some(k) => {
                    self.table.remove(&k);
                }
                None => return false,
            }
        }
        self.table.entry(id).or_default().alive = true;
        true
    }

    /// A thread of this process leased a task (it needs no token).
    pub fn local_alive(&mut self, worker: &str) {
        self.table.entry(worker.to_string()).or_default().alive = true;
    }

    /// A worker's token disappeared.
    pub fn gone(&mut self, worker: &str) {
        if let Some(w) = self.table.get_mut(worker) {
            w.alive = false;
        }
    }

    /// The details a worker declares (for the status and its lease cap); only a worker
    /// whose token is known is registered.
    pub fn hello(&mut self, worker: &str, host: &str, threads: u32) {
        if let Some(w) = self.table.get_mut(worker) {
            w.host = clip(host);
            w.threads = threads;
            w.accepted = true;
        }
    }

    pub fn is_alive(&self, worker: &str) -> bool {
        self.table.get(worker).is_some_and(|w| w.alive)
    }

    /// The lease groups a remote worker may hold at once: its threads, within
    /// [`MAX_LEASES_PER_WORKER`]; None without a live token.
    pub fn cap(&self, worker: &str) -> Option<usize> {
        self.table.get(worker).filter(|w| w.alive).map(|w| w.threads.clamp(1, MAX_LEASES_PER_WORKER) as usize)
    }

    /// The threads of the live remote workers, each within its cap.
    pub fn remote_threads(&self) -> usize {
        self.table
            .iter()
            .filter(|(id, w)| w.alive && !is_local(id))
            .map(|(_, w)| w.threads.clamp(1, MAX_LEASES_PER_WORKER) as usize)
            .sum()
    }

    /// Remote workers whose token is alive.
    pub fn remote_alive(&self) -> Vec<String> {
        self.table.iter().filter(|(id, w)| w.alive && !is_local(id)).map(|(id, _)| id.clone()).collect()
    }

    pub fn alive_count(&self) -> usize {
        self.table.values().filter(|w| w.alive).count()
    }

    /// `worker` finished a task of `runs` runs.
    pub fn credit(&mut self, worker: &str, runs: usize) {
        let w = self.table.entry(worker.to_string()).or_default();
        w.tasks += 1;
        w.runs += runs as u64;
    }

    /// An attractor library was sent to `worker`.
    pub fn library_sent(&mut self, worker: &str) {
        self.table.entry(clip(worker)).or_default().libraries_sent += 1;
    }

    /// A task leased to `worker` named its library by digest.
    pub fn library_by_reference(&mut self, worker: &str) {
        self.table.entry(clip(worker)).or_default().libraries_by_reference += 1;
    }

    /// A worker refused for its arithmetic (each worker once; the set is bounded).
    pub fn refused_arithmetic(&mut self, worker: &str) {
        if self.arithmetic_refused.len() < MAX_WORKERS {
            self.arithmetic_refused.insert(clip(worker));
        }
        self.refused(worker);
    }

    /// A worker whose message was refused (another build, protocol or plan), so the
    /// summary tells refused workers from those that took part.
    pub fn refused(&mut self, worker: &str) {
        if self.refused.len() < MAX_WORKERS {
            self.refused.insert(clip(worker));
        }
    }

    pub fn table(&self) -> &BTreeMap<String, WorkerStats> {
        &self.table
    }

    pub fn arithmetic_refused(&self) -> usize {
        self.arithmetic_refused.len()
    }

    /// Workers refused and never accepted.
    pub fn refused_workers(&self) -> usize {
        self.refused.iter().filter(|id| !self.table.get(*id).is_some_and(|w| w.accepted)).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_bounded_and_vanished_idle_workers_make_room() {
        let mut w = Workers::default();
        for k in 0..MAX_WORKERS {
            assert!(w.alive(&format!("flood-{k}"), BTreeSet::new));
        }
        assert!(!w.alive("late", BTreeSet::new), "full of live workers: no room");
        w.gone("flood-1");
        w.gone("flood-2");
        assert!(!w.alive("late", || BTreeSet::from(["flood-1", "flood-2"])), "those holding leases stay");
        assert!(w.alive("late", || BTreeSet::from(["flood-1"])));
        assert!(w.is_alive("late") && !w.table().contains_key("flood-2") && w.table().contains_key("flood-1"));
        assert_eq!(w.table().len(), MAX_WORKERS);
    }

    #[test]
    fn only_a_worker_with_a_token_registers_and_its_cap_is_its_threads() {
        let mut w = Workers::default();
        w.hello("x", "h", 8);
        assert_eq!(w.cap("x"), None, "declaring itself is not enough");
        w.alive("x", BTreeSet::new);
        w.hello("x", "h", 100_000);
        assert_eq!(w.cap("x"), Some(MAX_LEASES_PER_WORKER as usize));
        w.local_alive("local-0");
        assert_eq!(w.remote_alive(), vec!["x".to_string()]);
        assert_eq!(w.remote_threads(), MAX_LEASES_PER_WORKER as usize, "local threads are not remote ones");
        w.gone("x");
        assert_eq!((w.cap("x"), w.alive_count()), (None, 1));
        w.refused("x");
        w.refused("y");
        assert_eq!(w.refused_workers(), 1, "x took part");
    }
}
