//! A piece of a finished sweep as the tables read it: runs of consecutive tasks joined
//! with their specs, in plan order (the discovery pass of the early exit first, whose
//! attractor ids the library carries), with their attractor ids. Every table writer
//! ([`super::runs`], [`super::points`]) takes one; none depends on another.

use lbsweep::analysis::attractors::AttractorIds;
use lbsweep::sweep::spec::Kind;
use lbsweep::sweep::{PlannedRun, RunResult, SweepSpec, Task, TaskResult};

/// A piece of a sweep: runs of consecutive tasks joined with their specs, in plan order,
/// and their attractor ids.
pub struct Assembled<'a> {
    pub specs: Vec<&'a PlannedRun>,
    pub results: Vec<&'a RunResult>,
    pub ids: Vec<Option<u64>>,
}

/// Joins `tasks` with their `results` (the same tasks, in the same order) and assigns the
/// runs' attractor ids at their points of `kind`'s axes, continuing `ids` from the pieces
/// before.
pub fn assemble<'a>(kind: &Kind, tasks: &'a [Task], results: &'a [TaskResult], ids: &mut AttractorIds) -> Assembled<'a> {
    let mut pairs: Vec<(&PlannedRun, &RunResult)> = Vec::new();
    for (t, r) in tasks.iter().zip(results) {
        assert_eq!(t.id, r.id, "results are read in task order");
        pairs.extend(t.runs.iter().zip(&r.runs));
    }
    let specs: Vec<&PlannedRun> = pairs.iter().map(|p| p.0).collect();
    let results: Vec<&RunResult> = pairs.iter().map(|p| p.1).collect();
    let ids = specs.iter().zip(&results).map(|(s, r)| ids.assign_at(r, s.coordinates(kind))).collect();
    Assembled { specs, results, ids }
}

/// Tasks of `plan` per piece: consecutive tasks holding at least this many runs (a list
/// sweep is one piece: its cost and error columns compare runs across the list).
pub fn piece_runs(spec: &SweepSpec) -> usize {
    match spec.kind {
        Kind::List { .. } => usize::MAX,
        _ => 4096,
    }
}
