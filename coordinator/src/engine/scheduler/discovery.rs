//! The discovery pass's attractor library (early exit): read back from the journal once
//! the pass is done, then the part of it each leased task needs, by the task's Mach
//! numbers, and those parts by digest for the workers that fetch them. The tasks after
//! the pass are held by the lease state machine ([`super::leases`]) until the library is
//! installed here; it is read with the journal's lock alone, never under the lease lock.

use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use lbsweep::analysis::library::Library;
use lbsweep::sweep::{Plan, Task};

use super::super::journal::Journal;
use crate::error::Error;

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

/// The library, once installed, and its parts.
#[derive(Default)]
struct Store {
    library: Option<Arc<Library>>,
    /// The digest of each set of Mach numbers (their bits) a leased task named, and
    /// each part by its digest.
    by_machs: HashMap<Vec<u64>, u64>,
    by_digest: HashMap<u64, Arc<Library>>,
}

/// The discovery pass's library of a sweep.
pub struct Discovery {
    plan: Arc<Plan>,
    store: Mutex<Store>,
}

impl Discovery {
    /// For `plan`, with the library if the pass is done already.
    pub fn new(plan: Arc<Plan>, library: Option<Library>) -> Discovery {
        Discovery { plan, store: Mutex::new(Store { library: library.map(Arc::new), ..Store::default() }) }
    }

    /// Installs the library of the finished pass (before its held tasks are leased).
    pub fn install(&self, library: Library) {
        self.store.lock().expect("library").library = Some(Arc::new(library));
    }

    /// Task `i` as it is handed out: after the discovery pass, with the library's
    /// attractors at the task's Mach numbers.
    pub fn leased_task(&self, i: usize) -> Cow<'_, Task> {
        let task = &self.plan.tasks[i];
        match self.part(i) {
            Some((_, part)) => {
                let mut t = task.clone();
                t.library = Some((*part).clone());
                Cow::Owned(t)
            }
            None => Cow::Borrowed(task),
        }
    }

    /// The part of the library task `i` needs (its Mach numbers' attractors) and its
    /// digest; None before the library is installed and for the pass's own tasks. Each
    /// part is made and hashed once per set of Mach numbers.
    pub fn part(&self, i: usize) -> Option<(u64, Arc<Library>)> {
        if i < self.plan.discovery_tasks {
            return None;
        }
        let mut s = self.store.lock().expect("library");
        let lib = s.library.clone()?;
        let machs: Vec<f64> = self.plan.tasks[i].runs.iter().map(|r| r.mach).collect();
        let key: Vec<u64> = machs.iter().map(|m| m.to_bits()).collect();
        if let Some(d) = s.by_machs.get(&key).copied() {
            return Some((d, s.by_digest[&d].clone()));
        }
        let part = Arc::new(lib.only_at(&machs));
        let d = part.digest();
        s.by_machs.insert(key, d);
        s.by_digest.insert(d, part.clone());
        Some((d, part))
    }

    /// The part of `digest` that a leased task named.
    pub fn by_digest(&self, digest: u64) -> Option<Arc<Library>> {
        self.store.lock().expect("library").by_digest.get(&digest).cloned()
    }
}
