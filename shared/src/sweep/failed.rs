//! The result of a task that could not be computed (it failed on three workers): every
//! run of it as a `failed` row carrying the error, so the sweep completes and the tables
//! say what is missing and why.

use super::plan::Task;
use crate::analysis::classify::Class;
use crate::analysis::orbit::BranchRecord;
use crate::analysis::outcome::{RunResult, RunStatus, TaskResult};

/// A failed result for every run of `task` (a task of orbits: one failed branch, with
/// the seed's returns and the unit's direction).
pub fn failed_result(task: &Task, error: &str) -> TaskResult {
    let runs =
        task.runs.iter().map(|r| RunResult::empty(r.run_id, RunStatus::Failed(error.to_string()), Class::Failed)).collect();
    let branches = task
        .orbits
        .iter()
        .map(|u| BranchRecord {
            seed: u.seed,
            returns: u.spec.seeds[u.seed].returns,
            direction: u.direction,
            parent: None,
            orbits: Vec::new(),
            bifurcations: Vec::new(),
            end: "failed".into(),
            failed: Some(error.to_string()),
            wall_s: 0.0,
        })
        .collect();
    TaskResult { id: task.id, runs, branches }
}
