//! Sweeps: the sweep file ([`read`] from disk, [`file`] its raw TOML keys), the checked
//! spec ([`spec`]: types only; `parse` reads a file into it, checking table by table in
//! [`check`] and, for the initial-condition points of basin grids and sampled sweeps,
//! [`check_points`], for two-parameter maps [`check_map`]; errors located by [`locate`], bounded by [`limits`]; a base from
//! another sweep's output named by [`base_ref`]), the plan that splits it into
//! deterministic tasks ([`plan`]) with their starts ([`start`]: states named by
//! [`component`], samples drawn from [`sequence`]), and the pure execution of a task
//! ([`task`]; what a finished run is lives below, in `analysis::outcome`). Data flows one
//! way: file → spec → plan → tasks → results. [`filename`] turns run labels into file
//! names.

pub mod base_ref;
pub mod canary;
mod check;
mod check_map;
mod check_points;
pub mod component;
pub mod failed;
pub mod file;
pub mod filename;
pub mod limits;
mod locate;
pub mod orbits;
pub mod orbits_run;
mod parse;
pub mod plan;
pub mod read;
pub mod sequence;
pub mod spec;
pub mod start;
pub mod task;

pub use failed::failed_result;
pub use plan::{Plan, PlannedRun, RunMeta, Task};
pub use read::read_sweep_file;
pub use spec::{Continuation, Kind, SpecError, SweepSpec};
pub use start::PlannedStart;
pub use task::{Class, RunResult, RunStatus, TaskResult, execute, execute_with};
