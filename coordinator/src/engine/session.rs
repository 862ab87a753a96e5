//! One sweep from file to figures, whatever computes it: [`prepare`] parses and plans the
//! sweep (nothing is written if the file is bad), opens and locks the output folder,
//! reads the journal and builds the [`Scheduler`]; the caller attaches executors (local
//! threads, Zenoh workers) and waits; [`finish`] reads the finished tasks back from the
//! journal — the single path from results to tables — and writes the tables and figures.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use lbsweep::analysis::attractors::AttractorIds;
use lbsweep::sweep::{Plan, RunStatus, SweepSpec};

use super::journal::{self, Journal, Writer};
use super::scheduler::Scheduler;
use crate::error::Error;
use crate::figures;
use crate::output::folder::OutputFolder;
use crate::output::names;
use crate::tables::assembled::{assemble, piece_runs};
use crate::tables::margins::grazing_summary;
use crate::tables::runs::{Tables, metadata};
use crate::tables::{branches, map, measures};

/// A sweep ready to compute: its spec (a [`SweepSpec`], or an `[orbits]` sweep's
/// `OrbitsSpec`), folder and scheduler.
pub struct Prepared<S = SweepSpec> {
    pub spec: S,
    pub folder: OutputFolder,
    pub scheduler: Arc<Scheduler>,
    /// Tasks found in the journal.
    pub from_journal: usize,
    /// Runs still to compute (units of an `[orbits]` sweep).
    pub pending_runs: usize,
    pub warnings: Vec<String>,
}

/// Where a sweep's output goes by default: out/NAME.
pub fn default_out(name: &str) -> PathBuf {
    PathBuf::from("out").join(name)
}

/// A sweep file, read and checked as the kind it declares (nothing is written if it is bad).
pub enum AnySweep {
    Runs(SweepSpec),
    Orbits(lbsweep::sweep::orbits::OrbitsSpec),
}

/// Reads and checks the sweep file at `path`: an `[orbits]` sweep, or one of runs.
pub fn read_sweep(path: &Path) -> Result<AnySweep, Error> {
    use lbsweep::sweep::orbits::{OrbitsSpec, declares_orbits};
    let file = path.display().to_string();
    let text = lbsweep::sweep::read_sweep_file(path).map_err(Error::input)?;
    Ok(if declares_orbits(&text) {
        AnySweep::Orbits(OrbitsSpec::parse(&text, &file, &crate::tables::base::resolve_seed).map_err(Error::input)?)
    } else {
        AnySweep::Runs(SweepSpec::parse_with(&text, &file, &crate::tables::base::resolve).map_err(Error::input)?)
    })
}

/// Plans `spec`, opens `out` (locked; another plan's results refused unless `force`) and
/// loads its journal.
pub fn prepare(
    spec: SweepSpec,
    out: &Path,
    force: bool,
    lease_time: Duration,
    stop_after: Option<usize>,
) -> Result<Prepared, Error> {
    let plan = Plan::new(&spec);
    open(spec, plan, out, force, lease_time, stop_after, Box::new(crate::progress::SweepBar::new()))
}

/// Opens `out` for `plan` (of `spec`), locked, another plan's or build's results refused
/// unless `force`; loads (and compacts) its journal and builds the scheduler reporting to
/// `report`.
pub fn open<S>(
    spec: S,
    plan: Plan,
    out: &Path,
    force: bool,
    lease_time: Duration,
    stop_after: Option<usize>,
    report: Box<dyn crate::progress::Report>,
) -> Result<Prepared<S>, Error> {
    let model = format!("{:016x}", lbsweep::protocol::build_fingerprint());
    let (folder, mut warnings) = OutputFolder::for_sweep(out, &plan.fingerprint(), &model, plan.tasks.len(), force)?;
    let dir = folder.journal_dir();
    let mut loaded = journal::load(&dir, &plan);
    warnings.append(&mut loaded.warnings);
    let mut writer = Writer::new(&dir);
    if writer.compact(&mut loaded)? {
        loaded = journal::load(&dir, &plan);
    }
    let from_journal = loaded.tasks.len();
    let pending_runs: usize = plan.tasks.iter().filter(|t| !loaded.tasks.contains_key(&t.id)).map(|t| t.weight()).sum();
    let journal = Journal { writer, index: loaded };
    let key = folder.lease_key()?;
    let scheduler = Arc::new(Scheduler::new(Arc::new(plan), journal, lease_time, key, stop_after, report)?);
    Ok(Prepared { spec, folder, scheduler, from_journal, pending_runs, warnings })
}

/// Every task of `plan` is in the journal (after the sweep: else the journal was lost
/// under it).
pub fn all_journaled(plan: &Plan, loaded: &journal::Index) -> Result<(), Error> {
    if loaded.tasks.len() != plan.tasks.len() {
        return Err(Error::Internal(format!(
            "the journal holds {} of {} tasks after the sweep: {}",
            loaded.tasks.len(),
            plan.tasks.len(),
            loaded.warnings.join("; ")
        )));
    }
    Ok(())
}

/// What a finished sweep wrote.
pub struct Finished {
    pub tables: Vec<String>,
    pub figures: Vec<String>,
    /// Class counts, attractor ids, RHS evaluations, failed runs.
    pub classes: Vec<(String, usize)>,
    pub attractors: usize,
    pub rhs_evals: u64,
    pub failed_runs: usize,
    /// Runs the early exit stopped and their mean stop s (None without the early exit).
    pub stopped_early: Option<(usize, f64)>,
    /// Basin fractions and boundary measures, as summary lines (basin sweeps).
    pub basin_summary: Vec<String>,
    /// The Hopf curve of a map, as summary lines (maps with a Mach axis).
    pub hopf_summary: Vec<String>,
    /// The attractors that graze a switching surface, as summary lines (none: no line).
    pub grazing_summary: Vec<String>,
}

/// Reads the sweep's results back from its journal, in task order and a piece at a time
/// (memory holds one piece), writes the tables, the basin measures computed from the
/// basins table, and (if `plots`) the figures. Each record is found through the index
/// kept while the journal was written, and checked as it is read.
pub fn finish(p: &Prepared, plots: bool) -> Result<Finished, Error> {
    let plan = &p.scheduler.plan;
    let journal = p.scheduler.journal();
    let loaded = &journal.index;
    all_journaled(plan, loaded)?;
    p.folder.forget_checksums()?;
    let mut out = Tables::open(&p.folder, &p.spec, plan)?;
    let mut ids = AttractorIds::new(p.spec.classify.attractor_tolerance);
    let mut classes: BTreeMap<String, usize> = BTreeMap::new();
    let (mut rhs_evals, mut failed_runs) = (0u64, 0usize);
    let (mut stopped, mut stop_s) = (0usize, 0.0f64);
    let mut runs_of: HashMap<u64, u64> = HashMap::new();
    let per_piece = piece_runs(&p.spec);
    let mut start = 0;
    while start < plan.tasks.len() {
        let mut end = start;
        let mut runs = 0;
        while end < plan.tasks.len() && (end == start || runs < per_piece) {
            runs += plan.tasks[end].runs.len();
            end += 1;
        }
        let tasks = &plan.tasks[start..end];
        let results = tasks.iter().map(|t| loaded.read(t.id, plan)).collect::<Result<Vec<_>, _>>()?;
        let a = assemble(&p.spec.kind, tasks, &results, &mut ids);
        for id in a.ids.iter().flatten() {
            *runs_of.entry(*id).or_default() += 1;
        }
        for r in &a.results {
            *classes.entry(r.class.name()).or_default() += 1;
            rhs_evals += r.stats.rhs_evals;
            failed_runs += matches!(r.status, RunStatus::Failed(_)) as usize;
            if let Some(e) = r.early {
                stopped += 1;
                stop_s += e.s;
            }
        }
        out.append(&a)?;
        start = end;
    }
    let mut written = out.finish()?;
    let meta = metadata(&p.spec, plan);
    let branch_of = branches::write(&p.folder, &meta, &p.spec.kind, &ids, &runs_of, p.spec.classify.continuation_tolerance)?;
    written.push(names::ATTRACTORS.into());
    // Measures describe the basins table this sweep wrote, never one left by an earlier run.
    let basins = if written.iter().any(|t| t == names::BASINS) {
        measures::write(&p.folder, &meta, p.spec.output.entropy_box, &branch_of)?
    } else {
        measures::Measures::default()
    };
    written.extend(basins.tables.iter().cloned());
    let grazing = grazing_summary(&p.spec.kind, &ids);
    let hopf_summary = map::write_hopf_curve(&p.folder, &meta, &p.spec)?;
    if hopf_summary.is_some() {
        written.push(names::HOPF_CURVE.into());
    }
    let files: Vec<String> = written.iter().map(|n| names::parquet(n)).collect();
    p.folder.retire_tables(&files)?;
    p.folder.record_checksums(&files)?;
    drop(journal);
    let figs = if plots && p.spec.output.plots { figures::draw_all(&p.folder)? } else { Vec::new() };
    Ok(Finished {
        tables: written,
        figures: figs,
        classes: classes.into_iter().collect(),
        attractors: ids.count(),
        rhs_evals,
        failed_runs,
        stopped_early: p.spec.classify.early_exit.map(|_| (stopped, stop_s / stopped.max(1) as f64)),
        basin_summary: measures::summary_lines(&basins),
        grazing_summary: grazing,
        hopf_summary: hopf_summary.unwrap_or_default(),
    })
}
