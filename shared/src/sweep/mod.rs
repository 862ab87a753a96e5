//! Sweeps: the sweep file ([`read`] from disk, [`file`] its raw TOML keys), the checked
//! spec ([`spec`], checked table by table in [`check`], errors located by [`locate`],
//! bounded by [`limits`]), the plan that splits it into deterministic tasks ([`plan`]),
//! and the pure execution of a task ([`task`]). Data flows one way: file → spec → plan →
//! tasks → results. [`filename`] turns run labels into file names.

mod check;
pub mod failed;
pub mod file;
pub mod filename;
pub mod limits;
mod locate;
pub mod plan;
pub mod read;
pub mod spec;
pub mod task;

pub use failed::failed_result;
pub use plan::{Plan, RunMeta, RunSpec, StartSpec, Task};
pub use read::read_sweep_file;
pub use spec::{Continuation, Kind, SpecError, SweepSpec};
pub use task::{Class, RunResult, RunStatus, TaskResult, execute};
