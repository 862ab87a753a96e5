//! The plan of a list of runs: one task per run, in the file's order, each with its own
//! settings; a run's id is its place in the list.

use super::PlannedRun;
use super::RunMeta;
use super::builder::Builder;
use crate::sweep::spec::ListRun;
use crate::sweep::start::PlannedStart;

pub(super) fn plan(b: &mut Builder, runs: &[ListRun]) {
    for r in runs {
        let meta = RunMeta { label: Some(r.label.clone()), ..RunMeta::default() };
        let id = b.count;
        b.count += 1;
        let run = PlannedRun {
            run_id: id,
            mach: r.mach,
            overrides: Box::default(),
            start: PlannedStart::Seed(r.seed),
            settings: r.settings.clone(),
            transient: r.transient,
            record: r.record,
            trajectory: r.trajectory,
            meta,
        };
        b.push(vec![run]);
    }
}
