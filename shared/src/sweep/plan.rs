//! SweepSpec → Plan → tasks. The split is deterministic (it depends on the spec only) and
//! every task carries everything it needs (model, settings, analysis choices), so any
//! executor — the local rayon pool or a remote worker — produces the same results. Each
//! kind of sweep has its planner, a module of its own (`bifurcation`, `map`, `basins`,
//! `samples`, `list`); `builder` makes their runs into tasks, `blocks` sizes grid blocks.
//!
//! - bifurcation, fresh: blocks of `chunk` Mach values (default 8) × every seed;
//! - bifurcation, up/down/both: one chain per seed and direction over contiguous Mach
//!   values, each run starting from the previous run's final state; `chunk` splits a
//!   chain into contiguous pieces that each restart from the seed (more parallelism,
//!   less continuation);
//! - basins: per Mach value, blocks of `block` grid points in row-major order (y outer, x
//!   inner); without `block`, [`basin_block`] sizes them from the grid;
//! - samples: per Mach value and replicate, blocks of `block` samples in index order
//!   (without `block`, [`basin_block`] of the samples per Mach value);
//! - list: one task per run;
//! - map: blocks of `block` points in row-major order (y outer, x inner; without `block`,
//!   [`basin_block`]), or, continued along an axis, one chain per line of the map.
//!
//! With the early exit ([`crate::analysis::library`]) the plan begins with a discovery
//! pass: tasks `0..discovery_tasks` hold the discovery runs (a centred subgrid of the basin
//! grid with the strides of [`discovery_strides`], the first samples of a sampled sweep,
//! or seed 0 of a fresh bifurcation sweep at every
//! Mach), planned first, so the tables (written in plan order) hand out the library's
//! attractor ids first. The scheduler leases the remaining tasks only once the discovery
//! pass is done, each carrying the library built from it.
//!
//! Run ids are a function of the sweep's points alone, never of settings that only
//! schedule (the early exit's discovery pass, `chunk`, `block`, a map's continuation), so
//! tables of the same points computed with other settings join on `run_id`:
//! - basins: `k · nx·ny + j · nx + i` (Mach index k, grid point (i, j): row-major);
//! - samples: `(k · replicates + r) · n + i` (Mach index k, replicate r, sample i);
//! - bifurcation, fresh: `m · seeds + s` (index m of the axis value as the file lists it,
//!   seed s); continued: numbered along the chains (direction, seed, then the values in
//!   the chain's order);
//! - map: `j · nx + i`, whatever the start or continuation;
//! - list: the run's place in the list.
//!
//! Tasks, and so the rows of the tables, come in plan order: with the early exit the
//! discovery runs first, their ids spread over the grid.

mod basins;
mod bifurcation;
mod blocks;
mod builder;
mod list;
mod map;
mod samples;

use serde::{Deserialize, Serialize};

pub use blocks::{BASIN_MAX_BLOCK, BASIN_MIN_TASKS, basin_block, discovery_strides, is_discovery};
use builder::Builder;

use super::orbits::OrbitsSpec;
use super::orbits_run::{OrbitUnit, units};
use super::spec::{ClassifyConfig, Coordinates, Kind, RunConfig, SweepSpec};
use super::start::PlannedStart;
use crate::analysis::library::Library;
use crate::analysis::section::Section;
use crate::model::{ModelOptions, Parameter, with_overrides};
use crate::run::Settings;

/// Where a run sits in its sweep (for the tables).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RunMeta {
    pub seed: Option<u32>,
    /// "fresh", "up" or "down" for bifurcation runs.
    pub direction: Option<String>,
    /// (i, j) on a basin grid.
    pub grid: Option<(u32, u32)>,
    pub label: Option<String>,
}

/// One run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedRun {
    pub run_id: u64,
    pub mach: f64,
    /// Parameters of this run that differ from the task's model (a sweep over a
    /// parameter, a map): written over it by [`PlannedRun::model`]. Empty for Mach sweeps.
    pub overrides: Box<[(Parameter, f64)]>,
    pub start: PlannedStart,
    pub settings: Settings,
    pub transient: f64,
    pub record: f64,
    /// Keep the recorded trajectory (phase plots).
    pub trajectory: bool,
    pub meta: RunMeta,
}

impl PlannedRun {
    /// The model of this run: the task's `base` with the run's overrides.
    pub fn model(&self, base: &ModelOptions) -> ModelOptions {
        with_overrides(base, &self.overrides)
    }

    /// Where this run (a run of a plan of `kind`) sits on the sweep's axes.
    pub fn coordinates(&self, kind: &Kind) -> Coordinates {
        let value = |p: Parameter| if p == Parameter::Mach { self.mach } else { self.value(p).unwrap_or(f64::NAN) };
        match kind {
            Kind::Bifurcation { axis: Some(a), .. } => Coordinates { axis: value(a.parameter), line: 0.0 },
            Kind::Map { x, y, .. } => Coordinates { axis: value(x.parameter), line: value(y.parameter) },
            _ => Coordinates { axis: self.mach, line: 0.0 },
        }
    }

    /// The value of parameter `p` this run overrides, if it does.
    pub fn value(&self, p: Parameter) -> Option<f64> {
        self.overrides.iter().find(|o| o.0 == p).map(|o| o.1)
    }
}

/// A unit of work: runs executed in order by one thread.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Task {
    pub id: u64,
    pub model: ModelOptions,
    pub run: RunConfig,
    pub classify: ClassifyConfig,
    pub section: Section,
    pub record_events: bool,
    pub runs: Vec<PlannedRun>,
    /// The attractors of the discovery pass, given to the other tasks of a sweep with the
    /// early exit when they are leased (None in the plan, and for discovery tasks: their
    /// runs are integrated in full).
    pub library: Option<Library>,
    /// Keep only the last this many section points of each run in its result (None:
    /// all). Basin grids and maps without the `poincare` table keep 2 × `max_period`: the attractor
    /// ids need the last period's points, and a million cells' sections would fill the
    /// journal. The discovery pass keeps all (its points describe nonperiodic attractors).
    pub section_keep: Option<usize>,
    /// The work of a task of an `[orbits]` sweep, whose `runs` are empty: one seed in one
    /// direction ([`super::orbits_run::run_seed`]). Its `run` and `classify` are an empty
    /// file's and unused.
    pub orbits: Option<Box<OrbitUnit>>,
}

impl Task {
    /// What the task counts for in progress and status: its runs, or one unit of orbits.
    pub fn weight(&self) -> usize {
        if self.orbits.is_some() { 1 } else { self.runs.len() }
    }
}

/// The tasks of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub tasks: Vec<Task>,
    pub runs: usize,
    /// Tasks `0..discovery_tasks` are the discovery pass (0 without the early exit).
    pub discovery_tasks: usize,
    /// The fingerprint, hashed once: every journal record read back is checked against
    /// it, and a million-run plan takes a while to hash.
    fingerprint: std::sync::OnceLock<u64>,
}

impl Plan {
    /// The plan of `spec`: one planner per kind of sweep, in the child modules.
    pub fn new(spec: &SweepSpec) -> Plan {
        let mut b = Builder::new(spec);
        match &spec.kind {
            Kind::Bifurcation { mach, axis, seeds, continuation, chunk } => {
                bifurcation::plan(&mut b, mach, axis.as_ref(), seeds, *continuation, *chunk)
            }
            Kind::Map { x, y, mach, start, block } => map::plan(&mut b, x, y, *mach, start, *block),
            Kind::Basins { mach, x, y, base, block } => basins::plan(&mut b, mach, x, y, base, *block),
            Kind::Samples { mach, n, replicates, sequence, seed, ranges, bases, block } => {
                samples::plan(&mut b, mach, *n, *replicates, *sequence, *seed, ranges, bases, *block)
            }
            Kind::List { runs, .. } => list::plan(&mut b, runs),
        }
        b.finish()
    }

    /// The plan of an `[orbits]` sweep: a task per unit (seed, direction) of
    /// [`super::orbits_run::units`], in table order. Its fingerprint is of what the tasks
    /// compute (the spec without its name, description and text: a comment added to the
    /// file keeps the folder's results).
    pub fn orbits(spec: &OrbitsSpec) -> Plan {
        let (run, classify) = super::check::defaults();
        let computed = spec.computed();
        let tasks: Vec<Task> = units(spec)
            .into_iter()
            .enumerate()
            .map(|(id, (seed, direction))| Task {
                id: id as u64,
                model: spec.model,
                run: run.clone(),
                classify: classify.clone(),
                section: spec.section,
                record_events: false,
                runs: Vec::new(),
                library: None,
                section_keep: None,
                orbits: Some(Box::new(OrbitUnit { spec: computed.clone(), seed, direction })),
            })
            .collect();
        Plan { runs: tasks.len(), tasks, discovery_tasks: 0, fingerprint: std::sync::OnceLock::new() }
    }

    /// A fingerprint of the plan (tasks and this build's version): a different sweep in
    /// the same output folder has a different one.
    pub fn fingerprint(&self) -> String {
        format!("{:016x}", self.fingerprint_u64())
    }

    /// The fingerprint as the number journal records and messages carry. Hashed as it is
    /// encoded: the same value as hashing the encoding followed by the version, without
    /// holding a large plan's bytes.
    pub fn fingerprint_u64(&self) -> u64 {
        *self
            .fingerprint
            .get_or_init(|| crate::codec::hash_encoded(&self.tasks, env!("CARGO_PKG_VERSION").as_bytes()).expect("plans encode"))
    }
}
