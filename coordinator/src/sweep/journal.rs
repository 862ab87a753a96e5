//! The journal: `OUT/journal/task-NNNNNN.bin`, one file per finished task (its
//! [`TaskResult`], encoded by `lbsweep::codec`), written atomically as each task
//! completes, plus `OUT/journal/plan` holding the plan's fingerprint.
//!
//! Re-running the same sweep into the same folder loads the finished tasks and computes
//! only the missing ones; a journal of a different plan is refused (unless `--force`), so
//! results of two sweeps never mix. A journal file that does not decode, or that holds
//! another task, is reported and recomputed.

use std::fs;
use std::path::{Path, PathBuf};

use lbsweep::codec;
use lbsweep::sweep::{Plan, TaskResult};

use crate::cli::CliError;

pub struct Journal {
    dir: PathBuf,
}

fn io(what: &str, path: &Path, e: std::io::Error) -> CliError {
    CliError::Internal(format!("{what} {}: {e}", path.display()))
}

/// Removes a replaced sweep's journal, tables and figures (nothing of it may mix with the
/// new sweep's output, even if the new run is interrupted).
fn clear(out: &Path, dir: &Path) -> Result<(), CliError> {
    if dir.exists() {
        fs::remove_dir_all(dir).map_err(|e| io("clearing", dir, e))?;
    }
    let rd = fs::read_dir(out).map_err(|e| io("reading", out, e))?;
    for e in rd.filter_map(|e| e.ok()) {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "parquet" || x == "png" || x == "svg") {
            fs::remove_file(&p).map_err(|e| io("removing", &p, e))?;
        }
    }
    Ok(())
}

impl Journal {
    /// Opens (creating) the journal of `out` for `plan`. A journal of another plan is an
    /// input error unless `force`, which clears it.
    pub fn open(out: &Path, plan: &Plan, force: bool) -> Result<Journal, CliError> {
        let dir = out.join("journal");
        let stamp = dir.join("plan");
        let fp = plan.fingerprint();
        let old = fs::read_to_string(&stamp).ok().map(|s| s.trim().to_string());
        let has_tasks = fs::read_dir(&dir)
            .map(|rd| rd.filter_map(|e| e.ok()).any(|e| e.file_name().to_string_lossy().ends_with(".bin")))
            .unwrap_or(false);
        let foreign = match &old {
            Some(o) => o != &fp,
            // Task files without a stamp: their plan is unknown, so they are not trusted.
            None => has_tasks,
        };
        if foreign {
            if !force {
                let what = old.map(|o| format!("plan {o} vs {fp}")).unwrap_or_else(|| "an unstamped journal".into());
                return Err(CliError::Input(format!(
                    "{} holds results of a different sweep ({what}); use --force to replace them, or choose another --out",
                    out.display()
                )));
            }
            clear(out, &dir)?;
        }
        fs::create_dir_all(&dir).map_err(|e| io("creating", &dir, e))?;
        fs::write(&stamp, format!("{fp}\n")).map_err(|e| io("writing", &stamp, e))?;
        Ok(Journal { dir })
    }

    fn path(&self, id: u64) -> PathBuf {
        self.dir.join(format!("task-{id:06}.bin"))
    }

    /// Finished tasks of `plan` found in the journal (in task order), with warnings for
    /// files that were unreadable and will be recomputed.
    pub fn load(&self, plan: &Plan) -> (Vec<TaskResult>, Vec<String>) {
        let mut done = Vec::new();
        let mut warnings = Vec::new();
        for t in &plan.tasks {
            let p = self.path(t.id);
            let Ok(bytes) = fs::read(&p) else { continue };
            match codec::decode::<TaskResult>(&bytes) {
                Ok(r)
                    if r.id == t.id
                        && r.runs.len() == t.runs.len()
                        && r.runs.iter().zip(&t.runs).all(|(a, b)| a.run_id == b.run_id) =>
                {
                    done.push(r)
                }
                Ok(_) => warnings.push(format!("{} holds another task; recomputing it", p.display())),
                Err(e) => warnings.push(format!("{} is unreadable ({e}); recomputing it", p.display())),
            }
        }
        (done, warnings)
    }

    /// Records a finished task (temp file + rename: a kill never leaves half a file).
    pub fn write(&self, r: &TaskResult) -> Result<(), CliError> {
        let bytes = codec::encode(r).map_err(CliError::internal)?;
        let p = self.path(r.id);
        let tmp = p.with_extension("tmp");
        fs::write(&tmp, &bytes).map_err(|e| io("writing", &tmp, e))?;
        fs::rename(&tmp, &p).map_err(|e| io("renaming", &p, e))
    }
}
