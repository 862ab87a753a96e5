//! Sweeps: the sweep file ([`file`], raw TOML keys), the checked spec ([`spec`]), the
//! plan that splits it into deterministic tasks ([`plan`]), and the pure execution of a
//! task ([`task`]). Data flows one way: file → spec → plan → tasks → results.

pub mod failed;
pub mod file;
pub mod plan;
pub mod spec;
pub mod task;

pub use failed::failed_result;
pub use plan::{Plan, RunMeta, RunSpec, StartSpec, Task};
pub use spec::{Continuation, Kind, SpecError, SweepSpec};
pub use task::{Class, RunResult, RunStatus, TaskResult, execute};
