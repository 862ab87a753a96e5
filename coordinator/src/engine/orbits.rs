//! An `[orbits]` sweep from file to figure, whatever computes it: [`prepare`] plans a
//! task per seed and direction (`Plan::orbits`; each task's branches follow each other,
//! lbsweep::sweep::orbits_run) and opens the folder, journal and scheduler as every sweep
//! does ([`session::open`]); local threads and Zenoh workers compute the tasks; [`finish`]
//! reads the branches back from the journal in task order — the single path from
//! results to tables, so local and distributed runs write the same tables — writes
//! `orbits.parquet` and `bifurcations.parquet` and draws the `orbits` figure.
//!
//! Why the journal, for a sweep of seconds to minutes: `serve` needs it (a result is on
//! disk before it is acknowledged), and with it an interrupted sweep resumes from the
//! units done, locally too.

use std::path::Path;
use std::time::Duration;

use lbsweep::sweep::Plan;
use lbsweep::sweep::orbits::OrbitsSpec;
use lbsweep::sweep::orbits_run::BranchRecord;

use super::session::{self, Prepared};
use crate::error::Error;
use crate::figures;
use crate::output::names;
use crate::progress::OrbitBar;
use crate::tables::orbits::{bifurcations_table, metadata, orbits_table};

/// What an orbits sweep wrote and found.
pub struct OrbitsDone {
    pub tables: Vec<String>,
    pub figures: Vec<String>,
    pub branches: Vec<BranchRecord>,
}

/// Plans `spec` and opens `out` for it (see [`session::open`]).
pub fn prepare(
    spec: OrbitsSpec,
    out: &Path,
    force: bool,
    lease_time: Duration,
    stop_after: Option<usize>,
) -> Result<Prepared<OrbitsSpec>, Error> {
    let plan = Plan::orbits(&spec);
    session::open(spec, plan, out, force, lease_time, stop_after, Box::new(OrbitBar::new()))
}

/// Reads every unit's branches back from the journal, in task order (branch ids are
/// their places in it), writes the tables and (if `plots`) the figure.
pub fn finish(p: &Prepared<OrbitsSpec>, plots: bool) -> Result<OrbitsDone, Error> {
    let plan = &p.scheduler.plan;
    let journal = p.scheduler.journal();
    session::all_journaled(plan, &journal.index)?;
    let mut branches = Vec::new();
    for t in &plan.tasks {
        branches.extend(journal.index.read(t.id, plan)?.branches);
    }
    drop(journal);
    let (spec, folder) = (&p.spec, &p.folder);
    folder.forget_checksums()?;
    let mut meta = metadata(spec, plan);
    let seed_folders: Vec<&str> = spec.seeds.iter().filter_map(|s| s.folder.as_deref()).collect();
    meta.push((figures::orbits::SEED_FOLDERS.to_string(), seed_folders.join("\n")));
    let tables = [(names::ORBITS, orbits_table(spec, &branches)), (names::BIFURCATIONS, bifurcations_table(&branches))];
    let mut written = Vec::new();
    for (name, t) in tables {
        t.write_with(&folder.claim(&format!("{name}.parquet"))?, meta.clone()).map_err(Error::internal)?;
        written.push(name.to_string());
    }
    let files: Vec<String> = written.iter().map(|n| format!("{n}.parquet")).collect();
    folder.retire_tables(&files)?;
    folder.record_checksums(&files)?;
    let figures = if plots && spec.plots { figures::draw_all(folder)? } else { Vec::new() };
    Ok(OrbitsDone { tables: written, figures, branches })
}

/// The summary lines: one per branch, one per located point.
pub fn summary(spec: &OrbitsSpec, done: &OrbitsDone) -> Vec<String> {
    let mut lines = Vec::new();
    for (b, r) in done.branches.iter().enumerate() {
        let src = &spec.seeds[r.seed].source;
        if let Some(e) = &r.failed {
            lines.push(format!("branch {b} (seed {}, {src}): failed: {e}", r.seed));
            continue;
        }
        let (lo, hi) = r.orbits.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), o| (a.min(o.mach), c.max(o.mach)));
        let stable = r.orbits.iter().filter(|o| o.stable).count();
        let dir = if r.direction > 0.0 { "up" } else { "down" };
        let parent = r
            .parent
            .map(|p| format!(", doubled from branch {}", crate::tables::orbits::parent_id(&done.branches, b, p)))
            .unwrap_or_default();
        lines.push(format!(
            "branch {b} (seed {}, {src}, period {}, {dir}{parent}): {} orbits over M {lo:.6} .. {hi:.6}, {stable} stable; {}",
            r.seed,
            r.returns,
            r.orbits.len(),
            r.end
        ));
        let asked = spec.seeds[r.seed].returns;
        if r.parent.is_none() && r.returns != asked {
            lines.push(format!(
                "  seed {} asked for returns = {asked}, but its orbit closes after {} return{}: followed as the period-{} orbit it is",
                r.seed,
                r.returns,
                if r.returns == 1 { "" } else { "s" },
                r.returns
            ));
        }
        for x in &r.bifurcations {
            let on = x.kind.surface().map(|s| format!(" ({})", s.name())).unwrap_or_default();
            let mu = x.multiplier.map(|z| format!(", multiplier {:.4}{:+.4}i", z.re, z.im)).unwrap_or_default();
            lines.push(format!(
                "  {}{on} at M = {:.9} +- {:.1e}, period {:.4} s{mu}",
                x.kind.name(),
                x.mach,
                x.mach_error,
                x.period_s
            ));
        }
    }
    lines
}
