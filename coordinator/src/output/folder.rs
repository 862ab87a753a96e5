//! An output folder that lbsweep shares with its user without ever losing their files:
//!
//! - **One writer.** An OS lock on `OUT/.lbsweep.lock` (holding the writer's PID) is taken
//!   for the whole command; a second `run`, `serve` or `plot` into the same folder is
//!   refused, naming the holder. The OS drops the lock when the process dies, even by
//!   kill -9, so a stale lock never blocks a resume.
//! - **A manifest** (`OUT/journal/manifest`): every file name lbsweep writes into the folder
//!   is recorded (and fsynced) *before* the file is created. `--force` removes exactly
//!   these files and the journal; everything else is left alone and named in a warning.
//! - **Never a user's file replaced.** A file lbsweep did not write (not in the manifest)
//!   is never overwritten or removed: a sweep whose output names one of them
//!   ([`names::is_sweep_output`]) is refused before anything is computed or removed, naming
//!   the file, and [`OutputFolder::claim`] refuses at the last moment any name the check
//!   could not foresee (the per-run figures of a list sweep). Every name comes from the one
//!   list in [`names`]: a writer claiming a name not there is a bug, refused. In `journal/`
//!   only lbsweep's own files (segments, manifest, plan stamp, lease key) are ever removed.
//! - **A refusal leaves nothing behind.** What opening the folder created (the folder,
//!   `journal/`, the lock file) is taken back when the command is refused before it wrote
//!   anything, so "nothing was changed" is true.
//! - **No mixing.** A folder holding a journal of another plan, lbsweep tables of another
//!   plan, or lbsweep tables without a journal is refused unless `--force`.
//!
//! lbsweep tables are recognised by their Parquet key–value metadata (`lbsweep_version`),
//! so a user's own `my_analysis.parquet` is never taken for one.

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::Error;
use crate::output::durable::{file_crc32c, sync_dir, write_atomic};
use crate::output::names;

const LOCK: &str = ".lbsweep.lock";
pub const JOURNAL: &str = "journal";
const MANIFEST: &str = "manifest";
const STAMP: &str = "plan";
/// The secret that signs leases (`journal/lease-key`, [`OutputFolder::lease_key`]).
pub const LEASE_KEY: &str = "lease-key";
/// The checksums of the finished tables (`journal/checksums`: `NAME CRC32C BYTES` lines).
const CHECKSUMS: &str = "checksums";

/// A locked output folder.
pub struct OutputFolder {
    pub path: PathBuf,
    _lock: File,
    manifest: Mutex<BTreeSet<String>>,
    created: Created,
}

/// What opening a folder created, so that a command refused before it wrote anything
/// can take it back ([`OutputFolder::abandon`]).
#[derive(Debug, Clone, Copy, Default)]
struct Created {
    folder: bool,
    journal: bool,
    lock: bool,
}

impl Created {
    /// Removes what was created: the lock file, then `journal/` and the folder if they are
    /// still empty (a folder that holds anything now is left as it is).
    fn undo(self, out: &Path) {
        if self.lock {
            let _ = fs::remove_file(out.join(LOCK));
        }
        if self.journal {
            let _ = fs::remove_dir(out.join(JOURNAL));
        }
        if self.folder {
            let _ = fs::remove_dir(out);
        }
    }
}

/// The plan stamp of a folder's journal, if any: `PLAN MODEL TASKS` (the plan and model
/// fingerprints, and the plan's task count for `inspect`; older stamps lack the count).
pub fn journal_stamp(out: &Path) -> Option<String> {
    fs::read_to_string(out.join(JOURNAL).join(STAMP)).ok().map(|s| s.trim().to_string())
}

/// The stamp's parts: plan, model, task count.
pub fn stamp_parts(stamp: &str) -> (&str, &str, Option<usize>) {
    let mut it = stamp.split_whitespace();
    (it.next().unwrap_or(""), it.next().unwrap_or(""), it.next().and_then(|n| n.parse().ok()))
}

/// The (plan, build) fingerprints the journal's segments say they hold (each segment's
/// first record header), when its stamp is gone.
fn segment_plans(out: &Path) -> BTreeSet<(String, String)> {
    journal_files(out)
        .filter(|p| p.extension().is_some_and(|x| x == "lbj"))
        .filter_map(|p| {
            // Rare (a stamp deleted by hand): reading whole segments is fine here.
            let bytes = fs::read(&p).ok()?;
            let (h, _, _) = lbsweep::record::parse(&bytes).ok()?;
            Some((format!("{:016x}", h.plan), format!("{:016x}", h.model)))
        })
        .collect()
}

/// An lbsweep table found in a folder: its file name, the plan it belongs to and the
/// kind of its sweep.
struct FoundTable {
    name: String,
    plan: Option<String>,
    kind: Option<String>,
}

/// lbsweep tables in `out`: Parquet files with lbsweep's metadata that carry a table name
/// lbsweep writes or are in the manifest. A user's copy under another name
/// (`my_analysis.parquet`) is the user's file, never removed or taken for a result.
fn lbsweep_tables(out: &Path) -> Vec<FoundTable> {
    let Ok(rd) = fs::read_dir(out) else { return Vec::new() };
    let manifest = read_manifest(out);
    let ours = |name: &str| manifest.contains(name) || name.strip_suffix(".parquet").is_some_and(names::is_table);
    let mut found: Vec<FoundTable> = rd
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "parquet") && ours(&e.file_name().to_string_lossy()))
        .filter_map(|e| {
            let kv = crate::output::read::key_value_metadata(&e.path()).ok()?;
            let get = |k: &str| kv.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
            get("lbsweep_version")?;
            Some(FoundTable {
                name: e.file_name().to_string_lossy().into_owned(),
                plan: get("plan_fingerprint"),
                kind: get("sweep_kind"),
            })
        })
        .collect();
    found.sort_by(|a, b| a.name.cmp(&b.name));
    found
}

/// The files in `out` a sweep would write over that lbsweep did not write: named like a
/// sweep's output, not in the manifest, and (for tables) without lbsweep's metadata.
fn user_files_in_the_way(out: &Path) -> Vec<String> {
    let manifest = read_manifest(out);
    let ours: BTreeSet<String> = lbsweep_tables(out).into_iter().map(|t| t.name).collect();
    let mut found: Vec<String> = fs::read_dir(out)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| names::is_sweep_output(n) && !manifest.contains(n) && !ours.contains(n))
        .collect();
    found.sort();
    found
}

/// The refusal for a user's file where lbsweep would write.
fn in_the_way(out: &Path, names: &[String]) -> Error {
    Error::Input(format!(
        "{} holds {} that lbsweep did not write and would replace ({}); move {} away or choose another --out (nothing was changed)",
        out.display(),
        if names.len() == 1 { "a file" } else { "files" },
        names.join(", "),
        if names.len() == 1 { "it" } else { "them" },
    ))
}

/// The refusal for a user's file found where lbsweep would write only when it comes to
/// write it (a per-run figure): the sweep's results are kept, so it says so, not that
/// nothing was changed.
fn in_the_way_late(out: &Path, name: &str) -> Error {
    Error::Input(format!(
        "{} holds {name}, a file that lbsweep did not write and would replace; move it away and run the same command again \
         (the results computed so far are kept in {}; tables and figures written before this one are lbsweep's)",
        out.display(),
        out.join(JOURNAL).display()
    ))
}

/// Files of lbsweep's own in `journal/`: segments, the manifest, the plan stamp, the lease
/// key, and the temporary of an atomic write. Anything else there is the user's.
fn is_journal_file(name: &str) -> bool {
    let seg =
        name.strip_prefix("seg-").and_then(|r| r.strip_suffix(".lbj")).is_some_and(|n| n.bytes().all(|b| b.is_ascii_digit()));
    let own = [MANIFEST, STAMP, LEASE_KEY, CHECKSUMS];
    seg || own.contains(&name) || name.strip_suffix(".tmp").is_some_and(|n| own.contains(&n))
}

fn read_manifest(out: &Path) -> BTreeSet<String> {
    fs::read_to_string(out.join(JOURNAL).join(MANIFEST))
        .map(|s| s.lines().map(str::trim).filter(|l| is_plain_name(l)).map(String::from).collect())
        .unwrap_or_default()
}

/// A manifest entry is one file name in the folder, never a path (a damaged or hostile
/// manifest cannot make `--force` remove anything outside the folder).
fn is_plain_name(n: &str) -> bool {
    !n.is_empty() && n != "." && n != ".." && !n.contains(['/', '\\']) && n != LOCK && n != JOURNAL
}

/// Opens and locks `OUT/.lbsweep.lock`; whether this call created the file.
fn open_lock(out: &Path) -> Result<(File, bool), Error> {
    let p = out.join(LOCK);
    let created = !p.exists();
    let mut f = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&p)
        .map_err(|e| Error::Input(format!("cannot write to the output folder {}: {e}", out.display())))?;
    match f.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut pid = String::new();
            let _ = f.read_to_string(&mut pid);
            let pid = pid.trim();
            let who = if pid.is_empty() { "another lbsweep".to_string() } else { format!("another lbsweep (pid {pid})") };
            return Err(Error::Input(format!(
                "{} is in use by {who}; wait for it to finish or choose another --out",
                out.display()
            )));
        }
        Err(TryLockError::Error(e)) => return Err(Error::io("locking", &p, e)),
    }
    f.set_len(0)
        .and_then(|_| f.rewind())
        .and_then(|_| writeln!(f, "{}", std::process::id()))
        .map_err(|e| Error::io("writing", &p, e))?;
    Ok((f, created))
}

/// The process holding `out`'s lock, as "pid N" (or "another lbsweep" if it wrote no
/// pid), or None when nobody holds it. The probe takes a shared lock for an instant, so
/// it never blocks; a writer starting in that instant is refused, naming the folder in use.
pub fn lock_holder(out: &Path) -> Option<String> {
    let mut f = File::open(out.join(LOCK)).ok()?;
    match f.try_lock_shared() {
        Ok(()) => None,
        Err(TryLockError::WouldBlock) => {
            let mut pid = String::new();
            let _ = f.read_to_string(&mut pid);
            let pid = pid.trim();
            Some(if pid.is_empty() { "another lbsweep".to_string() } else { format!("lbsweep pid {pid}") })
        }
        Err(TryLockError::Error(_)) => None,
    }
}

/// Creates `out` (and its journal folder) if needed, then locks it; a path that is a
/// file, or a folder the user cannot write, is bad input named in one line. Returns the
/// lock and what was created.
fn create_and_lock(out: &Path) -> Result<(File, Created), Error> {
    if out.exists() && !out.is_dir() {
        return Err(Error::Input(format!("--out {} is a file; the output must be a folder", out.display())));
    }
    let j = out.join(JOURNAL);
    let mut created = Created { folder: !out.exists(), journal: !j.exists(), lock: false };
    fs::create_dir_all(&j).map_err(|e| Error::Input(format!("cannot write to the output folder {}: {e}", out.display())))?;
    match open_lock(out) {
        Ok((lock, made)) => {
            created.lock = made;
            Ok((lock, created))
        }
        Err(e) => {
            // Held by another process: only what this call made itself is taken back (a
            // folder it created is empty but for the journal folder; another holder's
            // folder existed before, so nothing of it is touched).
            if created.folder {
                created.undo(out);
            }
            Err(e)
        }
    }
}

impl OutputFolder {
    /// Opens `out` for a sweep of plan `fingerprint` computed by the build `model`: locks
    /// it, refuses results of another plan or build unless `force` (which removes exactly
    /// what lbsweep wrote there), and stamps the journal with both. Returns warnings.
    pub fn for_sweep(
        out: &Path,
        fingerprint: &str,
        model: &str,
        tasks: usize,
        force: bool,
    ) -> Result<(OutputFolder, Vec<String>), Error> {
        let (lock, created) = create_and_lock(out)?;
        let mut warnings = Vec::new();
        let stamp_text = format!("{fingerprint} {model} {tasks}");
        // Before anything is removed or computed: a user's file where a table or figure
        // would go stops the sweep here (and what opening the folder made is taken back).
        let theirs = user_files_in_the_way(out);
        if !theirs.is_empty() {
            created.undo(out);
            return Err(in_the_way(out, &theirs));
        }
        if let Some(why) = foreign(out, fingerprint, model) {
            if !force {
                created.undo(out);
                return Err(Error::Input(format!(
                    "{} holds results of a different sweep ({why}); use --force to replace them, or choose another --out (nothing was changed)",
                    out.display()
                )));
            }
            warnings.extend(clear(out)?);
        }
        let stamp = out.join(JOURNAL).join(STAMP);
        if journal_stamp(out).as_deref() != Some(stamp_text.as_str()) {
            write_atomic(&stamp, format!("{stamp_text}\n").as_bytes()).map_err(|e| Error::io("writing", &stamp, e))?;
        }
        let manifest = Mutex::new(read_manifest(out));
        Ok((OutputFolder { path: out.to_path_buf(), _lock: lock, manifest, created }, warnings))
    }

    /// Opens an existing sweep folder to redraw its figures (`lbsweep plot`).
    pub fn existing(out: &Path) -> Result<OutputFolder, Error> {
        if !out.is_dir() {
            return Err(Error::Input(format!("{} is not a folder", out.display())));
        }
        let (lock, created) = create_and_lock(out)?;
        Ok(OutputFolder { path: out.to_path_buf(), _lock: lock, manifest: Mutex::new(read_manifest(out)), created })
    }

    /// Takes back what opening the folder created (the lock file; `journal/` and the
    /// folder while empty), for a command refused before it wrote anything: a folder that
    /// had neither is left as it was found.
    pub fn abandon(self) {
        let OutputFolder { path, _lock, created, .. } = self;
        created.undo(&path);
        drop(_lock);
    }

    pub fn journal_dir(&self) -> PathBuf {
        self.path.join(JOURNAL)
    }

    /// The secret that signs this folder's leases (`journal/lease-key`, 16 random bytes),
    /// made on first use: a coordinator restarted on the folder recognises the leases its
    /// predecessor handed out, and nobody else can forge one.
    pub fn lease_key(&self) -> Result<[u64; 2], Error> {
        let p = self.journal_dir().join(LEASE_KEY);
        let bytes = match fs::read(&p) {
            Ok(b) if b.len() == 16 => b,
            _ => {
                let mut b = vec![0u8; 16];
                let urandom = File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut b));
                if urandom.is_err() {
                    use std::hash::{BuildHasher, Hasher};
                    for half in b.chunks_mut(8) {
                        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
                        h.write_u128(
                            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos()),
                        );
                        half.copy_from_slice(&h.finish().to_le_bytes());
                    }
                }
                write_atomic(&p, &b).map_err(|e| Error::io("writing", &p, e))?;
                b
            }
        };
        let word = |k: usize| u64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().expect("16 bytes"));
        Ok([word(0), word(1)])
    }

    /// The path of `name` in the folder, recorded in the manifest (durably) before the
    /// caller creates it, so `--force` knows it is lbsweep's even if the write is cut short.
    /// Only the names of [`names`] may be claimed: a writer writing any other is a bug,
    /// refused before it writes (its file would be unprotected, issue 32).
    pub fn claim(&self, name: &str) -> Result<PathBuf, Error> {
        if !is_plain_name(name) {
            return Err(Error::Internal(format!("{name:?} is not a file name")));
        }
        if !names::is_known(name) {
            return Err(Error::Internal(format!(
                "{name:?} is not in lbsweep's list of output names (coordinator/src/output/names.rs): a writer must register its name there"
            )));
        }
        let mut m = self.manifest.lock().expect("manifest lock");
        if !m.contains(name) {
            // A file lbsweep did not write is never replaced, whatever its name (a table with
            // lbsweep's metadata is lbsweep's: the checks before the sweep let it through).
            let p = self.path.join(name);
            let ours = name.ends_with(".parquet")
                && crate::output::read::key_value_metadata(&p).is_ok_and(|kv| kv.iter().any(|(k, _)| k == "lbsweep_version"));
            if fs::symlink_metadata(&p).is_ok() && !ours {
                return Err(in_the_way_late(&self.path, name));
            }
            let p = self.journal_dir().join(MANIFEST);
            let mut f = OpenOptions::new().create(true).append(true).open(&p).map_err(|e| Error::io("opening", &p, e))?;
            writeln!(f, "{name}").and_then(|_| f.sync_data()).map_err(|e| Error::io("writing", &p, e))?;
            m.insert(name.to_string());
        }
        Ok(self.path.join(name))
    }

    /// Forgets the recorded checksums before tables are rewritten: a table caught half
    /// way (a crash, an error) is then unchecked rather than falsely refused.
    pub fn forget_checksums(&self) -> Result<(), Error> {
        let p = self.journal_dir().join(CHECKSUMS);
        match fs::remove_file(&p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(Error::io("removing", &p, e)),
            _ => Ok(()),
        }
    }

    /// Records the checksum of each finished table `names` (file names) in
    /// `journal/checksums`, so a table read later as input (another sweep's base) is known
    /// to be the one lbsweep wrote ([`verify_table`]).
    pub fn record_checksums(&self, names: &[String]) -> Result<(), Error> {
        let mut text = String::new();
        for n in names {
            let p = self.path.join(n);
            let (crc, len) = file_crc32c(&p).map_err(|e| Error::io("reading", &p, e))?;
            text.push_str(&format!("{n} {crc:08x} {len}\n"));
        }
        let p = self.journal_dir().join(CHECKSUMS);
        write_atomic(&p, text.as_bytes()).map_err(|e| Error::io("writing", &p, e))
    }

    /// Removes the tables lbsweep wrote here earlier that this sweep did not write
    /// (`written`: file names), so no table of an earlier sweep survives beside new ones.
    pub fn retire_tables(&self, written: &[String]) -> Result<(), Error> {
        let m = self.manifest.lock().expect("manifest lock");
        for name in m.iter().filter(|n| n.ends_with(".parquet") && !written.contains(n)) {
            let p = self.path.join(name);
            if p.exists() {
                fs::remove_file(&p).map_err(|e| Error::io("removing", &p, e))?;
            }
        }
        Ok(())
    }
}

/// Why `out` holds results of another plan than `fingerprint`, or of another build than
/// `model`, if it does.
fn foreign(out: &Path, fingerprint: &str, model: &str) -> Option<String> {
    let stamp = journal_stamp(out);
    let tables = lbsweep_tables(out);
    if let Some(s) = &stamp {
        let (plan, theirs, _) = stamp_parts(s);
        if plan != fingerprint {
            return Some(format!("its journal is of plan {plan}, this sweep is plan {fingerprint}"));
        }
        if theirs != model {
            return Some(format!(
                "its journal was computed by another build of lbsweep (build fingerprint {theirs}, this build {model}); \
                 resume it with that build, or start over with --force"
            ));
        }
    }
    let other: Vec<&str> = tables.iter().filter(|t| t.plan.as_deref() != Some(fingerprint)).map(|t| t.name.as_str()).collect();
    if stamp.is_none() {
        let plans = segment_plans(out);
        if !plans.is_empty() {
            // The stamp was deleted: the records still say whose they are.
            if let Some((_, theirs)) = plans.iter().find(|(p, m)| p == fingerprint && m != model) {
                return Some(format!(
                    "its journal has lost its plan stamp (journal/{STAMP}) and was computed by another build of lbsweep \
                     (build fingerprint {theirs}, this build {model}); resume it with that build, or start over with --force"
                ));
            }
            if plans.iter().any(|(p, _)| p != fingerprint) {
                let list: Vec<&str> = plans.iter().map(|(p, _)| p.as_str()).collect();
                return Some(format!(
                    "its journal has lost its plan stamp (journal/{STAMP}) and holds records of plan {}, this sweep is plan {fingerprint}",
                    list.join(", ")
                ));
            }
        } else if !tables.is_empty() {
            let names: Vec<&str> = tables.iter().map(|t| t.name.as_str()).collect();
            return Some(format!("lbsweep tables without a journal: {}", names.join(", ")));
        }
    }
    if !other.is_empty() {
        return Some(format!("tables of another plan: {}", other.join(", ")));
    }
    None
}

/// How far the sweep of a folder's journal got, for a message naming what is missing
/// when its tables are not there (an interrupted sweep, a table removed).
pub struct Progress {
    /// Whether it is an `[orbits]` sweep: from a table's `sweep_kind`, else from the
    /// journal's first record of its plan (None: neither says).
    pub orbits: Option<bool>,
    /// Distinct tasks of the stamped plan in the journal, and the plan's task count.
    pub done: usize,
    pub total: Option<usize>,
}

/// The progress of the sweep whose journal `out` holds (None without a plan stamp).
pub fn progress(out: &Path) -> Option<Progress> {
    let stamp = journal_stamp(out)?;
    let (plan, model, total) = stamp_parts(&stamp);
    let mut orbits = lbsweep_tables(out).iter().find_map(|t| t.kind.as_deref().map(|k| k == "orbits"));
    let mut tasks = BTreeSet::new();
    for p in journal_files(out).filter(|p| p.extension().is_some_and(|x| x == "lbj")) {
        let Ok(b) = fs::read(&p) else { continue };
        let mut pos = 0;
        while pos < b.len() {
            let Ok((h, body, used)) = lbsweep::record::parse(&b[pos..]) else {
                match lbsweep::record::next_magic(&b, pos + 1) {
                    Some(next) => pos = next,
                    None => break,
                }
                continue;
            };
            pos += used;
            if format!("{:016x}", h.plan) != plan || format!("{:016x}", h.model) != model {
                continue;
            }
            if orbits.is_none() {
                orbits = lbsweep::codec::decode::<lbsweep::sweep::TaskResult>(body).ok().map(|r| !r.branches.is_empty());
            }
            if let Ok(id) = lbsweep::codec::decode_prefix::<u64>(body) {
                tasks.insert(id);
            }
        }
    }
    Some(Progress { orbits, done: tasks.len(), total })
}

/// lbsweep's own files in `out/journal` ([`is_journal_file`]).
fn journal_files(out: &Path) -> impl Iterator<Item = PathBuf> {
    fs::read_dir(out.join(JOURNAL))
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .filter(|e| is_journal_file(&e.file_name().to_string_lossy()))
        .map(|e| e.path())
        .filter(|p| p.is_file())
}

/// Everything else in `out/journal`, as `journal/NAME`.
fn user_journal_files(out: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(out.join(JOURNAL))
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !is_journal_file(n))
        .map(|n| format!("{JOURNAL}/{n}"))
        .collect();
    v.sort();
    v
}

/// Removes what lbsweep wrote in `out` (the manifest's files, lbsweep tables, the journal)
/// and returns a warning naming every other file, which is left alone.
fn clear(out: &Path) -> Result<Vec<String>, Error> {
    let mut ours = read_manifest(out);
    ours.extend(lbsweep_tables(out).into_iter().map(|t| t.name));
    for name in &ours {
        let p = out.join(name);
        match fs::remove_file(&p) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(Error::io("removing", &p, e)),
        }
    }
    for p in journal_files(out) {
        fs::remove_file(&p).map_err(|e| Error::io("removing", &p, e))?;
    }
    let _ = sync_dir(out);
    let mut left: Vec<String> = fs::read_dir(out)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != LOCK && n != JOURNAL)
        .collect();
    left.sort();
    left.extend(user_journal_files(out));
    Ok(if left.is_empty() {
        Vec::new()
    } else {
        vec![format!("--force left alone what lbsweep did not write in {}: {}", out.display(), left.join(", "))]
    })
}

/// Checks table `name` of the sweep folder `out` against the checksum recorded when it was
/// written. A folder without a record of it (written before checksums were kept, a
/// `journal/checksums` removed, or a table copied in by hand) cannot be checked: Ok(Some)
/// says why, for the caller to warn that the table was read unverified (issue 32: it
/// passed in silence). Requiring the record instead would refuse every seed folder made
/// before checksums were kept.
pub fn verify_table(out: &Path, name: &str) -> Result<Option<String>, String> {
    let sums = out.join(JOURNAL).join(CHECKSUMS);
    let Ok(text) = fs::read_to_string(&sums) else {
        return Ok(Some(format!("there is no {} to check it against", sums.display())));
    };
    let Some((want_crc, want_len)) = text.lines().find_map(|l| {
        let mut it = l.split_whitespace();
        (it.next() == Some(name)).then(|| (it.next().unwrap_or("").to_string(), it.next().unwrap_or("").to_string()))
    }) else {
        return Ok(Some(format!("{} records no checksum of {name}", sums.display())));
    };
    let p = out.join(name);
    let (crc, len) = file_crc32c(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    if format!("{crc:08x}") != want_crc || len.to_string() != want_len {
        return Err(format!(
            "{} is not the table lbsweep wrote (CRC-32C {crc:08x}, {len} bytes; recorded {want_crc}, {want_len} bytes in {}): \
             it was damaged or edited; run that sweep again to rewrite it",
            p.display(),
            out.join(JOURNAL).join(CHECKSUMS).display()
        ));
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression, issue 32: a writer claiming a name outside the one list of
    /// [`names`] is a bug refused before it writes (its file would go unprotected).
    #[test]
    fn only_listed_names_can_be_claimed() {
        let d = std::env::temp_dir().join(format!("lbsweep-claim-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        let (folder, _) = OutputFolder::for_sweep(&d, "plan", "model", 1, false).unwrap();
        for ok in ["runs.parquet", "map.parquet", "hopf_curve.parquet", "map.png", "basins_M0.32.svg", "phase_a.png"] {
            assert!(folder.claim(ok).is_ok(), "{ok}");
        }
        for bad in ["new_table.parquet", "trajectory.parquet", "figure.png"] {
            assert!(matches!(folder.claim(bad), Err(Error::Internal(_))), "{bad}");
        }
        assert!(!read_manifest(&d).contains("new_table.parquet"), "a refused name is not recorded");
        drop(folder);
        let _ = fs::remove_dir_all(&d);
    }
}
