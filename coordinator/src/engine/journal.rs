//! The journal: what makes a sweep resumable and its results trustworthy.
//!
//! `OUT/journal/seg-NNNNNN.lbj` are append-only segment files of checksummed records
//! (`lbsweep::record`: header with format version, plan and build fingerprints, length,
//! CRC-32C; body the task's `TaskResult`). One record per finished task, appended and
//! fsynced before the task counts as done; a coordinator appends the bytes a remote worker
//! sent, unchanged, once they passed the same checks. Each process writes its own new
//! segment (never appending after a tail that may be torn), rolling over at
//! [`SEGMENT_BYTES`]; a million runs make a few hundred MB in a few dozen files, not a
//! million files.
//!
//! Reading back, every record is checked: a torn last record (a kill or power cut during
//! the append) is dropped, a damaged record (checksum, header) is reported and skipped by
//! scanning to the next record's magic, a record of another plan or of a different build
//! of the model is reported, and so is one of this sweep whose checksum holds but whose
//! body cannot be read as its result (another version's encoding); the tasks concerned
//! are recomputed. A segment found damaged,
//! holding records that are not this sweep's (a segment copied in from another sweep), or
//! repeating records of tasks already indexed (a segment duplicated) is compacted: its
//! first records of this sweep's tasks are copied into the current segment (fsynced), the
//! records of other sweeps are moved, byte for byte, into `journal/foreign-<segment>`
//! (which is never read as a segment), and the segment is removed. So each problem is
//! reported once, and nothing that was in the journal is lost.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use lbsweep::model::Guard;
use lbsweep::protocol::build_fingerprint;
use lbsweep::record::{self, Expect, RecordKind};
use lbsweep::sweep::orbits::MAX_RETURNS;
use lbsweep::sweep::{Plan, Task, TaskResult};

use crate::error::Error;
use crate::output::durable::sync_dir;

/// A segment rolls over past this size.
pub const SEGMENT_BYTES: u64 = 64 << 20;

fn segment_name(n: u64) -> String {
    format!("seg-{n:06}.lbj")
}

fn segment_number(p: &Path) -> Option<u64> {
    p.file_name()?.to_str()?.strip_prefix("seg-")?.strip_suffix(".lbj")?.parse().ok()
}

/// The journal's segment files, in order.
pub fn segments(dir: &Path) -> Vec<(u64, PathBuf)> {
    let mut s: Vec<(u64, PathBuf)> = fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .filter_map(|e| segment_number(&e.path()).map(|n| (n, e.path())))
        .collect();
    s.sort();
    s
}

/// Where a task's record is: segment (index into [`Index::segments`]), offset, length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    pub segment: usize,
    pub offset: u64,
    pub len: usize,
}

/// The journal's index: where each finished task's sound record is, not the results
/// themselves (a million-run journal is read back one task at a time).
pub struct Index {
    pub segments: Vec<PathBuf>,
    /// Finished tasks by id: the first sound record of each.
    pub tasks: BTreeMap<u64, Location>,
    /// Damage and foreign records, one line each.
    pub warnings: Vec<String>,
    /// Segments to compact: where their records of this sweep (the first of each task)
    /// and of other sweeps are in them.
    damaged: Vec<Compact>,
}

/// A segment to compact.
struct Compact {
    path: PathBuf,
    keep: Vec<Location>,
    foreign: Vec<Location>,
}

/// The file a compacted segment's foreign records are kept in.
fn foreign_name(segment: &Path) -> PathBuf {
    let name = segment.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    segment.with_file_name(format!("foreign-{name}"))
}

/// Checks a record's bytes as a finished task of `plan`: the framing, this plan and this
/// build, a body that decodes, and a task of the plan whose runs it holds. The one check
/// for journal records and for results from the network.
pub fn check_result(bytes: &[u8], plan: &Plan, plan_fp: u64) -> Result<TaskResult, String> {
    check_record(bytes, plan, plan_fp).map_err(|e| e.to_string())
}

/// Why a sound record is not a result of this sweep.
#[derive(Debug, thiserror::Error)]
enum NotOurs {
    /// Its header names another plan or another build, or its result is of no task of the
    /// plan: another sweep's record.
    #[error("{0}")]
    Foreign(String),
    /// Its header is this sweep's and its checksum sound, but its body does not decode as
    /// a result (another version's encoding under the same format number).
    #[error("{0}")]
    Unreadable(String),
}

/// [`check_result`], telling another sweep's record from one that cannot be read.
fn check_record(bytes: &[u8], plan: &Plan, plan_fp: u64) -> Result<TaskResult, NotOurs> {
    let expect = Expect { kind: RecordKind::TaskResult, plan: Some(plan_fp), model: Some(build_fingerprint()) };
    let (_, r): (_, TaskResult) = record::decode_one(bytes, &expect).map_err(|e| match e {
        record::RecordError::Plan { .. } | record::RecordError::Model { .. } => NotOurs::Foreign(e.to_string()),
        e => NotOurs::Unreadable(e.to_string()),
    })?;
    check_content(&r, plan).map_err(NotOurs::Foreign)?;
    Ok(r)
}

/// A decoded result holds what its task of `plan` asks for.
fn check_content(r: &TaskResult, plan: &Plan) -> Result<(), String> {
    let task =
        plan.tasks.get(r.id as usize).filter(|t| t.id == r.id).ok_or_else(|| format!("task {} is not in the plan", r.id))?;
    if r.runs.len() != task.runs.len() || r.runs.iter().zip(&task.runs).any(|(a, b)| a.run_id != b.run_id) {
        return Err(format!("the result of task {} does not hold that task's runs", r.id));
    }
    // Indices the tables look up (an event's guard) must exist: a result from the network
    // must not be able to crash the coordinator when the tables are written.
    if r.runs.iter().flat_map(|x| &x.events).any(|e| Guard::ALL.get(e.1 as usize).is_none()) {
        return Err(format!("the result of task {} names a guard that does not exist", r.id));
    }
    check_branches(r, task)
}

/// The branches of a result are those its task asks for: none for a task of runs; for a
/// task of orbits at least one, all of the task's seed and direction, the first without
/// a parent and every parent an earlier branch, every orbit with its multipliers (what
/// the tables index).
fn check_branches(r: &TaskResult, task: &Task) -> Result<(), String> {
    let bad = |why: &str| Err(format!("the result of task {} {why}", r.id));
    let Some(unit) = &task.orbits else {
        return if r.branches.is_empty() { Ok(()) } else { bad("holds branches of orbits, for a task of runs") };
    };
    if r.branches.is_empty() {
        return bad("holds no branch");
    }
    for (k, b) in r.branches.iter().enumerate() {
        if b.seed != unit.seed || b.direction != unit.direction {
            return bad("holds a branch of another seed or direction");
        }
        if !(1..=MAX_RETURNS).contains(&b.returns) {
            return bad("holds a branch with an impossible number of returns");
        }
        if b.parent.is_some_and(|p| p >= k) || (k == 0) != b.parent.is_none() {
            return bad("holds a branch whose parent is not an earlier branch");
        }
        if b.orbits.iter().any(|o| o.multipliers.is_empty()) {
            return bad("holds an orbit without multipliers");
        }
    }
    Ok(())
}

/// What a scan of a segment finds, in order.
pub enum Piece {
    /// A record whose framing and checksum are sound, at byte `at`.
    Record { at: usize, len: usize },
    /// Bytes at `at` that are not a record; the scan resumes at the next magic, if any
    /// (None: the rest of the segment is a torn tail).
    Damage { at: usize, error: record::RecordError, resumes: Option<usize> },
}

/// The records and the damage of a segment's bytes: the one scan of the journal format.
pub fn scan(bytes: &[u8]) -> Vec<Piece> {
    let mut out = Vec::new();
    let mut pos = 0;
    while pos < bytes.len() {
        match record::parse(&bytes[pos..]) {
            Ok((_, _, len)) => {
                out.push(Piece::Record { at: pos, len });
                pos += len;
            }
            Err(error) => {
                let resumes = record::next_magic(bytes, pos + 1);
                out.push(Piece::Damage { at: pos, error, resumes });
                match resumes {
                    Some(next) => pos = next,
                    None => break,
                }
            }
        }
    }
    out
}

/// Reads every segment of `dir` for `plan`, checking every record; keeps their places.
pub fn load(dir: &Path, plan: &Plan) -> Index {
    let fp = plan.fingerprint_u64();
    let mut out = Index { segments: Vec::new(), tasks: BTreeMap::new(), warnings: Vec::new(), damaged: Vec::new() };
    for (_, path) in segments(dir) {
        let name = path.display().to_string();
        let bytes = match fs::read(&path) {
            Ok(b) => b,
            Err(e) => {
                out.warnings.push(format!("{name}: unreadable ({e}); its tasks will be recomputed"));
                continue;
            }
        };
        let segment = out.segments.len();
        out.segments.push(path.clone());
        let (mut keep, mut foreign, mut repeated) = (Vec::new(), Vec::new(), 0usize);
        // Records of another sweep, and records of this one that cannot be read: counted
        // and named apart (both are moved aside, byte for byte).
        let (mut first_foreign, mut first_unreadable) = (None, None);
        let (mut n_foreign, mut n_unreadable) = (0usize, 0usize);
        let mut damage = false;
        for piece in scan(&bytes) {
            match piece {
                Piece::Record { at, len } => {
                    let loc = Location { segment, offset: at as u64, len };
                    match check_record(&bytes[at..at + len], plan, fp) {
                        Ok(r) if out.tasks.contains_key(&r.id) => repeated += 1,
                        Ok(r) => {
                            keep.push(loc);
                            out.tasks.insert(r.id, loc);
                        }
                        // A sound record that is not this sweep's (another plan, other code):
                        // kept, byte for byte, in a file of its own by compaction.
                        Err(NotOurs::Foreign(e)) => {
                            first_foreign.get_or_insert(format!("at byte {at}: {e}"));
                            n_foreign += 1;
                            foreign.push(loc);
                        }
                        // This sweep's header and a sound checksum, but a body that does not
                        // decode: kept aside the same way, and named for what it is.
                        Err(NotOurs::Unreadable(e)) => {
                            first_unreadable.get_or_insert(format!("at byte {at}: {e}"));
                            n_unreadable += 1;
                            foreign.push(loc);
                        }
                    }
                }
                Piece::Damage { at, error, resumes: Some(next) } => {
                    damage = true;
                    out.warnings.push(format!(
                        "{name}: damaged record at byte {at} ({error}); skipped {} bytes, its task will be recomputed",
                        next - at
                    ));
                }
                Piece::Damage { at, error, resumes: None } => {
                    damage = true;
                    out.warnings.push(format!(
                        "{name}: {} bytes at the end are not a whole record ({error}), dropped (an interrupted write)",
                        bytes.len() - at
                    ));
                }
            }
        }
        if let Some(first) = first_foreign {
            out.warnings.push(format!(
                "{name}: {n_foreign} records are not this sweep's (first {first}); they are moved to {}",
                foreign_name(&path).display()
            ));
        }
        if let Some(first) = first_unreadable {
            out.warnings.push(format!(
                "{name}: {n_unreadable} records of this sweep's plan and build, with sound checksums, cannot be decoded \
                 as its results (first {first}; written by another version of lbsweep?); they are moved to {}, and \
                 any task they held is computed again",
                foreign_name(&path).display()
            ));
        }
        if repeated > 0 {
            out.warnings.push(format!("{name}: {repeated} records repeat tasks already in the journal; dropped"));
        }
        if damage || !foreign.is_empty() || repeated > 0 {
            out.damaged.push(Compact { path, keep, foreign });
        }
    }
    out
}

fn read_at(path: &Path, at: Location) -> std::io::Result<Vec<u8>> {
    use std::os::unix::fs::FileExt;
    let mut buf = vec![0u8; at.len];
    File::open(path)?.read_exact_at(&mut buf, at.offset)?;
    Ok(buf)
}

impl Index {
    /// Records that task `id`'s record is at `offset` in `segment` (the first one counts).
    fn locate(&mut self, id: u64, segment: PathBuf, offset: u64, len: usize) {
        let k = match self.segments.iter().position(|p| *p == segment) {
            Some(k) => k,
            None => {
                self.segments.push(segment);
                self.segments.len() - 1
            }
        };
        self.tasks.entry(id).or_insert(Location { segment: k, offset, len });
    }

    /// The result of finished task `id`, read from its record and checked again (the
    /// file may have changed since it was indexed).
    pub fn read(&self, id: u64, plan: &Plan) -> Result<TaskResult, Error> {
        let at = *self.tasks.get(&id).ok_or_else(|| Error::Internal(format!("task {id} is not in the journal")))?;
        let path = &self.segments[at.segment];
        let bytes = read_at(path, at).map_err(|e| Error::io("reading", path, e))?;
        check_result(&bytes, plan, plan.fingerprint_u64())
            .map_err(|e| Error::Internal(format!("{}: the record of task {id} changed since it was read: {e}", path.display())))
    }
}

/// The journal of a running sweep: the writer and the index of every finished task, kept
/// up to date as records are appended, so the tables are read back without a rescan.
pub struct Journal {
    pub writer: Writer,
    pub index: Index,
}

impl Journal {
    /// Appends the record of task `id` durably and indexes it.
    pub fn append(&mut self, id: u64, rec: &[u8]) -> Result<(), Error> {
        self.append_all(&[(id, rec.to_vec())])
    }

    /// Appends the records of a group of tasks (task id, record) with one fsync, and
    /// indexes them once they are durable (group commit).
    pub fn append_all(&mut self, recs: &[(u64, Vec<u8>)]) -> Result<(), Error> {
        let (segment, offsets) = self.writer.append_all(recs.iter().map(|r| r.1.as_slice()))?;
        for ((id, rec), offset) in recs.iter().zip(offsets) {
            self.index.locate(*id, segment.clone(), offset, rec.len());
        }
        Ok(())
    }
}

/// Appends records to this process's segment.
pub struct Writer {
    dir: PathBuf,
    next: u64,
    current: Option<(File, PathBuf, u64)>,
}

impl Writer {
    /// A writer for `dir`; its first segment is created on the first append (a resume that
    /// computes nothing leaves no empty file).
    pub fn new(dir: &Path) -> Writer {
        let next = segments(dir).last().map_or(1, |(n, _)| n + 1);
        Writer { dir: dir.to_path_buf(), next, current: None }
    }

    fn segment(&mut self) -> Result<&mut (File, PathBuf, u64), Error> {
        if self.current.as_ref().is_some_and(|c| c.2 >= SEGMENT_BYTES) {
            self.current = None;
        }
        if self.current.is_none() {
            let p = self.dir.join(segment_name(self.next));
            self.next += 1;
            let f = OpenOptions::new().write(true).create_new(true).open(&p).map_err(|e| Error::io("creating", &p, e))?;
            sync_dir(&self.dir).map_err(|e| Error::io("syncing", &self.dir, e))?;
            self.current = Some((f, p, 0));
        }
        Ok(self.current.as_mut().expect("just set"))
    }

    /// Appends one record durably: when this returns Ok, the record survives a power cut.
    /// Returns the segment and offset it went to.
    pub fn append(&mut self, rec: &[u8]) -> Result<(PathBuf, u64), Error> {
        let (p, at) = self.append_all(std::iter::once(rec))?;
        Ok((p, at[0]))
    }

    /// Appends records to one segment with one fsync: when this returns Ok, all of them
    /// survive a power cut. Returns the segment and each record's offset.
    pub fn append_all<'a>(&mut self, recs: impl Iterator<Item = &'a [u8]>) -> Result<(PathBuf, Vec<u64>), Error> {
        let (f, p, len) = self.segment()?;
        // One write for the group, then the one fsync.
        let mut offsets = Vec::new();
        let mut buf = Vec::new();
        for rec in recs {
            offsets.push(*len + buf.len() as u64);
            buf.extend_from_slice(rec);
        }
        if let Err(e) = f.write_all(&buf) {
            // Part of it may be on disk (a damaged tail the next load skips): later
            // offsets count from the file's real end.
            *len = f.metadata().map_or(*len, |m| m.len());
            return Err(Error::io("writing", p, e));
        }
        *len += buf.len() as u64;
        f.sync_data().map_err(|e| Error::io("writing", p, e))?;
        Ok((p.clone(), offsets))
    }

    /// Moves the records of this sweep in segments to compact into the current segment and
    /// the others into their `foreign-` file, then removes the segments (in that order: a
    /// crash in between leaves duplicates, which the next load compacts, never a loss).
    /// Returns whether anything was compacted (the index is stale then: load again).
    pub fn compact(&mut self, loaded: &mut Index) -> Result<bool, Error> {
        let damaged = std::mem::take(&mut loaded.damaged);
        for Compact { path, keep, foreign } in &damaged {
            for at in keep {
                let rec = read_at(path, *at).map_err(|e| Error::io("reading", path, e))?;
                self.append(&rec)?;
            }
            if !foreign.is_empty() {
                let to = foreign_name(path);
                let mut f = OpenOptions::new().create(true).append(true).open(&to).map_err(|e| Error::io("opening", &to, e))?;
                for at in foreign {
                    let rec = read_at(path, *at).map_err(|e| Error::io("reading", path, e))?;
                    f.write_all(&rec).map_err(|e| Error::io("writing", &to, e))?;
                }
                f.sync_all().map_err(|e| Error::io("syncing", &to, e))?;
                // Its folder entry too, before the segment goes.
                sync_dir(&self.dir).map_err(|e| Error::io("syncing", &self.dir, e))?;
            }
            fs::remove_file(path).map_err(|e| Error::io("removing", path, e))?;
        }
        sync_dir(&self.dir).map_err(|e| Error::io("syncing", &self.dir, e))?;
        Ok(!damaged.is_empty())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use lbsweep::protocol;
    use lbsweep::sweep::{Plan, SweepSpec, execute};

    /// A three-run plan, one run per task: the journal's and the commit queue's tests.
    pub(crate) fn plan() -> Plan {
        let spec = SweepSpec::parse(
            "[run]\ntransient = 10.0\nrecord = 20.0\n[bifurcation]\nmach_values = [0.31, 0.315, 0.32]\nchunk = 1\n",
            "t.toml",
        )
        .unwrap();
        Plan::new(&spec)
    }

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("lbsweep-journal-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn records(plan: &Plan) -> Vec<Vec<u8>> {
        let fp = plan.fingerprint_u64();
        plan.tasks.iter().map(|t| protocol::frame(RecordKind::TaskResult, fp, &execute(t)).unwrap()).collect()
    }

    #[test]
    fn a_torn_tail_and_a_flipped_byte_lose_only_their_own_task() {
        let (p, d) = (plan(), dir("damage"));
        let recs = records(&p);
        let mut w = Writer::new(&d);
        for r in &recs {
            w.append(r).unwrap();
        }
        let seg = segments(&d)[0].1.clone();
        let mut bytes = fs::read(&seg).unwrap();
        // A byte flipped inside the middle record's body, and the last record torn.
        let mid = recs[0].len() + record::HEADER_BYTES + 10;
        bytes[mid] ^= 0x40;
        bytes.truncate(bytes.len() - 5);
        fs::write(&seg, &bytes).unwrap();
        let mut l = load(&d, &p);
        assert_eq!(l.tasks.keys().copied().collect::<Vec<_>>(), vec![0], "{:?}", l.warnings);
        let first = l.read(0, &p).unwrap();
        assert_eq!(l.warnings.len(), 2, "{:?}", l.warnings);
        assert!(l.warnings[0].contains("checksum"), "{:?}", l.warnings);
        assert!(l.warnings[1].contains("not a whole record"), "{:?}", l.warnings);
        // Compaction keeps the sound record and drops the damage: read again, no warnings.
        let mut w = Writer::new(&d);
        assert!(w.compact(&mut l).unwrap());
        let again = load(&d, &p);
        assert!(again.warnings.is_empty(), "{:?}", again.warnings);
        assert_eq!(again.tasks.len(), 1);
        assert_eq!(again.read(0, &p).unwrap(), first);
        assert_eq!(first.id, 0);
    }

    #[test]
    fn records_of_another_plan_or_task_are_refused() {
        let (p, d) = (plan(), dir("foreign"));
        let recs = records(&p);
        let mut w = Writer::new(&d);
        // Another plan's fingerprint on a sound record.
        let other = protocol::frame(RecordKind::TaskResult, 42, &execute(&p.tasks[0])).unwrap();
        w.append(&other).unwrap();
        // A result claiming a task id the plan does not have.
        let mut bogus = execute(&p.tasks[1]);
        bogus.id = 99;
        w.append(&protocol::frame(RecordKind::TaskResult, p.fingerprint_u64(), &bogus).unwrap()).unwrap();
        w.append(&recs[2]).unwrap();
        // And a record repeating task 2.
        w.append(&recs[2]).unwrap();
        let mut l = load(&d, &p);
        assert_eq!(l.tasks.keys().copied().collect::<Vec<_>>(), vec![2]);
        assert_eq!(l.warnings.len(), 2, "one line per cause and segment: {:?}", l.warnings);
        assert!(
            l.warnings[0].contains("2 records are not this sweep's") && l.warnings[0].contains("another sweep"),
            "{:?}",
            l.warnings
        );
        assert!(l.warnings[1].contains("1 records repeat"), "{:?}", l.warnings);
        // Compaction keeps this sweep's record and the foreign bytes, each once.
        let seg = segments(&d)[0].1.clone();
        let mut w = Writer::new(&d);
        assert!(w.compact(&mut l).unwrap());
        let again = load(&d, &p);
        assert!(again.warnings.is_empty(), "reported once: {:?}", again.warnings);
        assert_eq!(again.tasks.keys().copied().collect::<Vec<_>>(), vec![2]);
        let kept = fs::read(foreign_name(&seg)).unwrap();
        assert_eq!(scan(&kept).len(), 2, "both foreign records are kept");
        assert!(!seg.exists());
    }

    #[test]
    fn segments_roll_over_and_each_process_writes_its_own() {
        let (p, d) = (plan(), dir("segments"));
        let recs = records(&p);
        Writer::new(&d).append(&recs[0]).unwrap();
        Writer::new(&d).append(&recs[1]).unwrap();
        assert_eq!(segments(&d).iter().map(|s| s.0).collect::<Vec<_>>(), vec![1, 2]);
        assert_eq!(load(&d, &p).tasks.len(), 2);
    }

    #[test]
    fn an_orbits_result_must_hold_its_own_seed_s_branches() {
        let text = "[orbits]\nmach = { from = 0.31, to = 0.3115 }\nmax_points = 2\nseed = \"hopf\"\n";
        let spec = lbsweep::sweep::orbits::OrbitsSpec::parse(text, "o.toml", &|_| Err("no folders".into())).unwrap();
        let plan = Plan::orbits(&spec);
        let fp = plan.fingerprint_u64();
        let good = execute(&plan.tasks[0]);
        assert!(!good.branches.is_empty() && !good.branches[0].orbits.is_empty(), "the Hopf branch has orbits");
        assert!(check_result(&protocol::frame(RecordKind::TaskResult, fp, &good).unwrap(), &plan, fp).is_ok());
        let spoil: [(&str, &dyn Fn(&mut TaskResult)); 5] = [
            ("no branch", &|r| r.branches.clear()),
            ("another seed", &|r| r.branches[0].seed = 7),
            ("parent", &|r| r.branches[0].parent = Some(0)),
            ("without multipliers", &|r| r.branches[0].orbits[0].multipliers.clear()),
            ("runs", &|r| r.runs = execute(&super::tests::plan().tasks[0]).runs),
        ];
        for (want, f) in spoil {
            let mut bad = good.clone();
            f(&mut bad);
            let e = check_result(&protocol::frame(RecordKind::TaskResult, fp, &bad).unwrap(), &plan, fp).unwrap_err();
            assert!(e.contains(want), "{want}: {e}");
        }
    }
}
