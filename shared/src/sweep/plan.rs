//! SweepSpec → Plan → tasks. The split is deterministic (it depends on the spec only) and
//! every task carries everything it needs (model, settings, analysis choices), so any
//! executor — the local rayon pool or a remote worker — produces the same results.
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

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::component::Component;
use super::orbits::OrbitsSpec;
use super::orbits_run::{OrbitUnit, units};
use super::spec::{ClassifyConfig, Continuation, Coordinates, GridBase, Kind, MapStart, RunConfig, Seed, SweepSpec, map_point};
use super::start::{BaseState, PlannedStart, SampleDesign};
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
    pub fn new(spec: &SweepSpec) -> Plan {
        let mut b = Builder { spec, section_keep: None, tasks: Vec::new(), count: 0 };
        let early = spec.classify.early_exit.is_some();
        let mut discovery_tasks = 0;
        match &spec.kind {
            Kind::Bifurcation { mach, axis, seeds, continuation, chunk } => {
                // The axis's values (Mach, or the parameter's at the one Mach number), and
                // the point in parameter space of value k, made as each run is planned.
                let keys: &[f64] = axis.as_ref().map_or(mach, |a| &a.values);
                let at = |k: usize| -> At {
                    match axis {
                        None => (mach[k], Box::default()),
                        Some(a) => (mach[0], Box::new([(a.parameter, a.values[k])])),
                    }
                };
                if *continuation == Continuation::Fresh {
                    // With the early exit, seed 0 at every Mach is the discovery pass.
                    let passes: Vec<Vec<(usize, Seed)>> = match (early, seeds.split_first()) {
                        (true, Some((first, rest))) if !rest.is_empty() => {
                            vec![vec![(0, *first)], rest.iter().enumerate().map(|(k, s)| (k + 1, *s)).collect()]
                        }
                        _ => vec![seeds.iter().copied().enumerate().collect()],
                    };
                    let (n, per_value) = (keys.len(), seeds.len() as u64);
                    for (pass, seeds) in passes.iter().enumerate() {
                        let c = chunk.unwrap_or(8);
                        for start in (0..n).step_by(c) {
                            let runs: Vec<_> = (start..(start + c).min(n))
                                .flat_map(|i| seeds.iter().map(move |(k, s)| (i, *k, *s)))
                                .map(|(i, k, s)| {
                                    (i as u64 * per_value + k as u64, at(i), PlannedStart::Seed(s), bif_meta(k, "fresh"))
                                })
                                .collect();
                            b.task(runs);
                        }
                        if pass == 0 && early {
                            discovery_tasks = b.tasks.len();
                        }
                    }
                } else {
                    // The values in increasing order (indices: no copy of the axis).
                    let mut asc: Vec<usize> = (0..keys.len()).collect();
                    asc.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
                    let dirs: Vec<(&str, bool)> = match continuation {
                        Continuation::Up => vec![("up", false)],
                        Continuation::Down => vec![("down", true)],
                        _ => vec![("up", false), ("down", true)],
                    };
                    let n = asc.len();
                    let mut id = 0u64;
                    for (dir, down) in dirs {
                        let nth = |i: usize| if down { asc[n - 1 - i] } else { asc[i] };
                        for (k, s) in seeds.iter().enumerate() {
                            let c = chunk.unwrap_or(n);
                            for start in (0..n).step_by(c) {
                                b.task(
                                    (start..(start + c).min(n))
                                        .map(|i| {
                                            id += 1;
                                            (id - 1, at(nth(i)), PlannedStart::Continue(*s), bif_meta(k, dir))
                                        })
                                        .collect(),
                                );
                            }
                        }
                    }
                }
            }
            Kind::Map { x, y, mach, start, block } => {
                // Row-major (y outer, x inner); a chain along one axis is one task per line.
                let (nx, ny) = (x.values.len(), y.values.len());
                b.keep_last_periods();
                let at = |i: usize, j: usize| map_point(x, y, *mach, x.values[i], y.values[j]);
                let id = |i: usize, j: usize| (j * nx + i) as u64;
                let meta = |i: usize, j: usize, dir: &str| RunMeta {
                    grid: Some((i as u32, j as u32)),
                    direction: Some(dir.to_string()),
                    ..RunMeta::default()
                };
                match start {
                    MapStart::Continue { seed, along_x } => {
                        let (lines, len) = if *along_x { (ny, nx) } else { (nx, ny) };
                        let dir = if *along_x { "along_x" } else { "along_y" };
                        for l in 0..lines {
                            let cell = |k: usize| if *along_x { (k, l) } else { (l, k) };
                            b.task(
                                (0..len)
                                    .map(cell)
                                    .map(|(i, j)| (id(i, j), at(i, j), PlannedStart::Continue(*seed), meta(i, j, dir)))
                                    .collect(),
                            );
                        }
                    }
                    MapStart::Seed(_) | MapStart::Base(_) => {
                        let fresh = match start {
                            MapStart::Seed(s) => PlannedStart::Seed(*s),
                            // The base itself (its own α and ξ set on it), shared by every run.
                            MapStart::Base(b) => PlannedStart::Point {
                                base: Arc::new(b.clone()),
                                axes: [Component::ALPHA, Component::XI],
                                values: [b.state[12], b.state[14]],
                            },
                            MapStart::Continue { .. } => unreachable!("a continued map is planned above"),
                        };
                        let cells: Vec<(usize, usize)> = (0..ny).flat_map(|j| (0..nx).map(move |i| (i, j))).collect();
                        for part in cells.chunks(block.unwrap_or_else(|| basin_block(cells.len()))) {
                            b.task(part.iter().map(|&(i, j)| (id(i, j), at(i, j), fresh.clone(), meta(i, j, "fresh"))).collect());
                        }
                    }
                }
            }
            Kind::Basins { mach, x, y, base, block } => {
                // Per Mach value, row-major (y outer, x inner), cut into blocks as the points
                // are made, so the grid is never held twice (a 1000 × 1000 grid is a million
                // runs). A full-state base is held once per Mach value, shared by its points.
                let nx = x.values.len();
                let ny = y.values.len();
                let total = nx * ny;
                let shared: Vec<Option<Arc<BaseState>>> = (0..mach.len())
                    .map(|k| match base {
                        GridBase::States(v) => Some(Arc::new(v[k].clone())),
                        GridBase::Seed(_) => None,
                    })
                    .collect();
                let point = |k: usize, n: usize| {
                    let (i, j) = (n % nx, n / nx);
                    let start = match (&shared[k], base) {
                        (Some(b), _) => PlannedStart::Point {
                            base: b.clone(),
                            axes: [x.component, y.component],
                            values: [x.values[i], y.values[j]],
                        },
                        (None, GridBase::Seed(seed)) => {
                            let mut s = *seed;
                            s.set(x.component, x.values[i]);
                            s.set(y.component, y.values[j]);
                            PlannedStart::Seed(s)
                        }
                        (None, GridBase::States(_)) => unreachable!("a full-state base is shared above"),
                    };
                    let id = (k * total + n) as u64;
                    (id, (mach[k], Box::default()), start, RunMeta { grid: Some((i as u32, j as u32)), ..RunMeta::default() })
                };
                // The discovery subgrid of every Mach value first (unless it would be the
                // whole grid), in blocks sized for it; then the rest of every grid.
                let strides = spec.classify.early_exit.and_then(|e| discovery_strides(nx, ny, e.discovery));
                let (first, rest): (Vec<usize>, Vec<usize>) =
                    (0..total).partition(|n| strides.is_some_and(|st| is_discovery(n % nx, n / nx, st)));
                for k in 0..mach.len() {
                    for part in first.chunks(basin_block(first.len())) {
                        b.task(part.iter().map(|n| point(k, *n)).collect());
                    }
                }
                discovery_tasks = b.tasks.len();
                b.keep_last_periods();
                let block = block.unwrap_or_else(|| basin_block(rest.len()));
                for k in 0..mach.len() {
                    for part in rest.chunks(block) {
                        b.task(part.iter().map(|n| point(k, *n)).collect());
                    }
                }
            }
            Kind::Samples { mach, n, replicates, sequence, seed, ranges, bases, block } => {
                // Per Mach value and replicate, the samples in index order, cut into blocks.
                // With the early exit, the first `discovery` samples of replicate 0 at every
                // Mach value are the discovery pass (a low-discrepancy sequence's first
                // points are spread over the whole box).
                let n = *n as usize;
                let block = block.unwrap_or_else(|| basin_block(n * *replicates as usize));
                let designs: Vec<Vec<Arc<SampleDesign>>> = (0..mach.len())
                    .map(|k| {
                        (0..*replicates)
                            .map(|replicate| {
                                Arc::new(SampleDesign {
                                    base: bases[k].clone(),
                                    sequence: *sequence,
                                    seed: *seed,
                                    replicate,
                                    ranges: ranges.clone(),
                                })
                            })
                            .collect()
                    })
                    .collect();
                let d = spec.classify.early_exit.map_or(0, |e| e.discovery).min(n);
                let d = if d == n && *replicates == 1 { 0 } else { d };
                let sample = |k: usize, r: usize, i: usize| {
                    (
                        ((k * *replicates as usize + r) * n + i) as u64,
                        (mach[k], Box::default()),
                        PlannedStart::Sample { design: designs[k][r].clone(), index: i as u32 },
                        RunMeta::default(),
                    )
                };
                let first: Vec<usize> = (0..d).collect();
                for k in 0..mach.len() {
                    for part in first.chunks(basin_block(d)) {
                        b.task(part.iter().map(|i| sample(k, 0, *i)).collect());
                    }
                }
                discovery_tasks = b.tasks.len();
                b.keep_last_periods();
                for k in 0..mach.len() {
                    for r in 0..*replicates as usize {
                        let from = if r == 0 { d } else { 0 };
                        let rest: Vec<usize> = (from..n).collect();
                        for part in rest.chunks(block) {
                            b.task(part.iter().map(|i| sample(k, r, *i)).collect());
                        }
                    }
                }
            }
            Kind::List { runs, .. } => {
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
        }
        let runs = b.count as usize;
        Plan { tasks: b.tasks, runs, discovery_tasks, fingerprint: std::sync::OnceLock::new() }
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

/// Fewest tasks a basin grid is cut into when the file gives no `block`: enough for the
/// scheduler to balance runs of unequal cost over the cores of a host or several workers.
pub const BASIN_MIN_TASKS: usize = 16;
/// Most grid points per task when the file gives no `block` (the former fixed block).
pub const BASIN_MAX_BLOCK: usize = 50;

/// The default block of a basin grid of `total` points: total / 16 (rounded down), between
/// 1 and 50. A grid of 16 points or more then makes at least 16 tasks (a 10 × 10 grid 17
/// tasks of 6), one of 800 or more tasks of 50; fewer than 16 points run one per task.
pub fn basin_block(total: usize) -> usize {
    (total / BASIN_MIN_TASKS).clamp(1, BASIN_MAX_BLOCK)
}

/// The strides (along x, along y) of the discovery subgrid of an `nx` × `ny` grid when
/// about `cells` discovery cells are wanted: ⌈√(nx·ny / cells)⌉ on both axes, or, on a
/// grid that is thinner than that stride along one axis, one line (the middle one) along
/// that axis and ⌈n / cells⌉ along the other. None when the subgrid would be the whole
/// grid (no separate pass).
pub fn discovery_strides(nx: usize, ny: usize, cells: usize) -> Option<(usize, usize)> {
    let cells = cells.max(1);
    let s = ((nx as f64 * ny as f64 / cells as f64).sqrt().ceil() as usize).max(1);
    let (sx, sy) = if ny <= s {
        (nx.div_ceil(cells).max(1), ny.max(1))
    } else if nx <= s {
        (nx.max(1), ny.div_ceil(cells).max(1))
    } else {
        (s, s)
    };
    (sx * sy > 1).then_some((sx, sy))
}

/// Is grid point (i, j) on the discovery subgrid of strides (sx, sy)? Centred: i is sx/2
/// modulo sx, j is sy/2 modulo sy (a stride never exceeds its axis, so every axis has a
/// line of the subgrid).
pub fn is_discovery(i: usize, j: usize, (sx, sy): (usize, usize)) -> bool {
    i % sx == sx / 2 && j % sy == sy / 2
}

/// Where a run sits in parameter space: its Mach number and the overrides of the model.
type At = (f64, Box<[(Parameter, f64)]>);

fn bif_meta(seed: usize, dir: &str) -> RunMeta {
    RunMeta { seed: Some(seed as u32), direction: Some(dir.to_string()), ..RunMeta::default() }
}

struct Builder<'a> {
    spec: &'a SweepSpec,
    section_keep: Option<usize>,
    tasks: Vec<Task>,
    /// Runs planned so far.
    count: u64,
}

impl Builder<'_> {
    /// Without the `poincare` table, the results of a grid (basins, samples, maps) keep
    /// only their last 2 × `max_period` section points: what their attractor ids need (a
    /// million cells' sections would fill the journal, and a fixed point's record holds
    /// thousands of noise-level α maxima, each a full state).
    fn keep_last_periods(&mut self) {
        if !self.spec.output.tables.poincare {
            self.section_keep = Some(2 * self.spec.classify.max_period as usize);
        }
    }

    /// A task of `runs`, each with its run id (the module doc says how ids are made).
    fn task(&mut self, runs: Vec<(u64, At, PlannedStart, RunMeta)>) {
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

    fn push(&mut self, runs: Vec<PlannedRun>) {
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
}
