//! Local mode: the pending tasks of a plan on a rayon pool of `threads` threads, each
//! result journaled the moment its task finishes, with a progress bar (runs done, rate,
//! ETA). Tasks are pure, so the thread count changes the wall time and nothing else.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lbsweep::sweep::{Task, TaskResult, execute};
use rayon::prelude::*;

use super::journal::Journal;
use crate::cli::CliError;

/// Runs `pending` and returns their results (in any order), or stops early after
/// `stop_after` tasks (a test hook that simulates a kill: the journal keeps what finished).
pub fn run(
    pending: &[&Task],
    threads: usize,
    journal: &Journal,
    done_runs: usize,
    total_runs: usize,
    stop_after: Option<usize>,
) -> Result<Vec<TaskResult>, CliError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(CliError::internal)?;
    let bar = ProgressBar::with_draw_target(Some(total_runs as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} runs {per_sec} eta {eta}")
            .expect("static template")
            .progress_chars("=> "),
    );
    bar.set_message("sweep");
    bar.set_position(done_runs as u64);
    bar.reset_eta();
    let finished = AtomicUsize::new(0);
    let failure: Mutex<Option<CliError>> = Mutex::new(None);
    let results: Vec<TaskResult> = pool.install(|| {
        pending
            .par_iter()
            .filter_map(|t| {
                if stop_after.is_some_and(|n| finished.load(Ordering::SeqCst) >= n) || failure.lock().is_ok_and(|f| f.is_some()) {
                    return None;
                }
                let r = execute(t);
                if let Err(e) = journal.write(&r) {
                    *failure.lock().expect("lock") = Some(e);
                    return None;
                }
                finished.fetch_add(1, Ordering::SeqCst);
                bar.inc(t.runs.len() as u64);
                Some(r)
            })
            .collect()
    });
    bar.finish_and_clear();
    if let Some(e) = failure.into_inner().expect("lock") {
        return Err(e);
    }
    if let Some(n) = stop_after
        && results.len() < pending.len()
    {
        return Err(CliError::Internal(format!("stopped after {n} tasks (--stop-after); run the same command again to resume")));
    }
    Ok(results)
}
