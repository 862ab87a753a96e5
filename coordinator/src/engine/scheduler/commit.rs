//! The one writer of the journal: group commit. Results and failed rows alike are
//! queued; the first caller to find no write under way writes every record queued so far
//! with one fsync, while the others wait for the group that holds theirs. One fsync
//! serves all the records that arrived during the previous one. Nothing else appends to
//! the journal: readers get it read-only ([`Commit::journal`]).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};

use super::super::journal::Journal;

/// The queue: records waiting, sequence numbers (every record below `settled` is written
/// or failed), whether a write is under way, and the first failure (from its sequence
/// number on, every record fails).
#[derive(Default)]
struct Queue {
    records: Vec<(u64, Vec<u8>)>,
    next: u64,
    settled: u64,
    writing: bool,
    failed: Option<(u64, String)>,
}

/// The journal and its group commit.
pub struct Commit {
    journal: Mutex<Journal>,
    queue: Mutex<Queue>,
    settled: Condvar,
    /// Writes (fsyncs) made.
    writes: AtomicU64,
}

/// The journal, read-only (its index covers every record written).
pub struct Reader<'a>(MutexGuard<'a, Journal>);

impl std::ops::Deref for Reader<'_> {
    type Target = Journal;
    fn deref(&self) -> &Journal {
        &self.0
    }
}

impl Commit {
    pub fn new(journal: Journal) -> Commit {
        Commit {
            journal: Mutex::new(journal),
            queue: Mutex::new(Queue::default()),
            settled: Condvar::new(),
            writes: AtomicU64::new(0),
        }
    }

    /// Writes `recs` (task id, record) durably, in a group (see the module's doc); Ok once
    /// they are on disk and indexed. After a failed write every later one fails too.
    pub fn write(&self, recs: Vec<(u64, Vec<u8>)>) -> Result<(), String> {
        let mut g = self.queue.lock().expect("commit queue");
        let last = g.next + recs.len() as u64;
        g.next = last;
        g.records.extend(recs);
        loop {
            if g.settled >= last {
                return match &g.failed {
                    Some((from, e)) if last > *from => Err(e.clone()),
                    _ => Ok(()),
                };
            }
            if !g.writing {
                g.writing = true;
                let (batch, from, upto) = (std::mem::take(&mut g.records), g.settled, g.next);
                let already = g.failed.is_some();
                drop(g);
                // A panic while writing must not leave `writing` set: every record would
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
                g = self.queue.lock().expect("commit queue");
                g.writing = false;
                g.settled = upto;
                self.writes.fetch_add(1, Ordering::Relaxed);
                if let Err(e) = written {
                    g.failed.get_or_insert((from, e));
                }
                self.settled.notify_all();
                continue;
            }
            g = self.settled.wait(g).expect("commit queue");
        }
    }

    /// Group commits (writes with one fsync each) made.
    pub fn writes(&self) -> u64 {
        self.writes.load(Ordering::Relaxed)
    }

    /// The journal, to read (a write waits meanwhile).
    pub fn journal(&self) -> Reader<'_> {
        Reader(self.journal.lock().expect("journal"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::journal::tests::plan;
    use crate::engine::journal::{Writer, load};
    use lbsweep::protocol;
    use lbsweep::record::RecordKind;
    use lbsweep::sweep::failed_result;

    #[test]
    fn records_written_together_share_a_write_and_are_indexed_and_on_disk() {
        let p = plan();
        let d = std::env::temp_dir().join(format!("lbsweep-commit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let c = Commit::new(Journal { writer: Writer::new(&d), index: load(&d, &p) });
        let rec =
            |i: usize| protocol::frame(RecordKind::TaskResult, p.fingerprint_u64(), &failed_result(&p.tasks[i], "x")).unwrap();
        // Writers on three threads: every record lands, each in one of at most three writes.
        std::thread::scope(|s| {
            for i in 0..3 {
                let (c, r) = (&c, rec(i));
                s.spawn(move || c.write(vec![(i as u64, r)]).unwrap());
            }
        });
        assert!((1..=3).contains(&c.writes()), "{}", c.writes());
        assert_eq!(c.journal().index.tasks.len(), 3, "indexed as written");
        assert_eq!(load(&d, &p).tasks.len(), 3, "on disk");
        let before = c.writes();
        c.write(vec![(0, rec(0)), (1, rec(1))]).unwrap();
        assert_eq!(c.writes(), before + 1, "one group, one write");
        let _ = std::fs::remove_dir_all(&d);
    }
}
