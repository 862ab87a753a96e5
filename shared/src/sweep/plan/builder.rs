//! Tasks made from planned runs: every task of a sweep carries the spec's model, run and
//! classification settings, so any executor computes it alike. The planner of each kind
//! ([`super`]) hands runs here in plan order.

use super::{Plan, PlannedRun, RunMeta, Task};
use crate::model::Parameter;
use crate::sweep::spec::SweepSpec;
use crate::sweep::start::PlannedStart;

/// Where a run sits in parameter space: its Mach number and the overrides of the model.
pub(super) type At = (f64, Box<[(Parameter, f64)]>);

/// A run as a planner makes it: its id (the module doc of [`super`] says how ids are
/// made), where it sits, how it starts and its place in the sweep.
pub(super) type Run = (u64, At, PlannedStart, RunMeta);

/// The tasks of a sweep as they are planned.
pub(super) struct Builder<'a> {
    pub spec: &'a SweepSpec,
    section_keep: Option<usize>,
    pub tasks: Vec<Task>,
    /// Runs planned so far.
    pub count: u64,
    /// Tasks `0..discovery_tasks` are the discovery pass.
    discovery_tasks: usize,
}

impl<'a> Builder<'a> {
    pub fn new(spec: &'a SweepSpec) -> Builder<'a> {
        Builder { spec, section_keep: None, tasks: Vec::new(), count: 0, discovery_tasks: 0 }
    }

    /// The tasks planned so far are the discovery pass.
    pub fn end_discovery(&mut self) {
        self.discovery_tasks = self.tasks.len();
    }

    /// Without the `poincare` table, the results of a grid (basins, samples, maps) keep
    /// only their last 2 × `max_period` section points: what their attractor ids need (a
    /// million cells' sections would fill the journal, and a fixed point's record holds
    /// thousands of noise-level α maxima, each a full state).
    pub fn keep_last_periods(&mut self) {
        if !self.spec.output.tables.poincare {
            self.section_keep = Some(2 * self.spec.classify.max_period as usize);
        }
    }

    /// A task of `runs`, each with the spec's settings, transient and record.
    pub fn task(&mut self, runs: Vec<Run>) {
        let sp = self.spec;
        self.count += runs.len() as u64;
        let runs = runs
            .into_iter()
            .map(|(id, (mach, overrides), start, meta)| PlannedRun {
                run_id: id,
                mach,
                overrides,
                start,
                settings: sp.settings.clone(),
                transient: sp.run.transient,
                record: sp.run.record,
                trajectory: false,
                meta,
            })
            .collect();
        self.push(runs);
    }

    /// A task of runs made in full (a list's, which carry their own settings).
    pub fn push(&mut self, runs: Vec<PlannedRun>) {
        let sp = self.spec;
        self.tasks.push(Task {
            id: self.tasks.len() as u64,
            model: sp.model,
            run: sp.run.clone(),
            classify: sp.classify.clone(),
            section: sp.output.section,
            record_events: sp.output.tables.events,
            runs,
            library: None,
            section_keep: self.section_keep,
            orbits: None,
        });
    }

    /// The plan of the tasks made.
    pub fn finish(self) -> Plan {
        let runs = self.count as usize;
        Plan { tasks: self.tasks, runs, discovery_tasks: self.discovery_tasks, fingerprint: std::sync::OnceLock::new() }
    }
}
