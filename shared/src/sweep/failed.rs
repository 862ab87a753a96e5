//! The result of a task that could not be computed (it failed on three workers): every
//! run of it as a `failed` row carrying the error, so the sweep completes and the tables
//! say what is missing and why.

use super::plan::Task;
use crate::analysis::classify::Class;
use crate::analysis::outcome::{RunResult, RunStatus, TaskResult};

/// A failed result for every run of `task`.
pub fn failed_result(task: &Task, error: &str) -> TaskResult {
    let runs =
        task.runs.iter().map(|r| RunResult::empty(r.run_id, RunStatus::Failed(error.to_string()), Class::Failed)).collect();
    TaskResult { id: task.id, runs }
}
