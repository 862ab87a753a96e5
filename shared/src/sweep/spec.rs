//! A checked sweep: [`SweepSpec::parse`] reads the TOML ([`super::file`]), fills the
//! defaults of docs/model.md and of the integrator, and checks every value ([`super::check`]).
//! A bad file is one [`SpecError`] naming the file, the line and the key (located by the
//! parser's spans, [`super::locate`]); nothing downstream sees it.

use serde::{Deserialize, Serialize};

pub use super::base_ref::{BaseResolver, RunFinal, RunKey, RunRef, no_outputs};
pub use super::component::Component;
pub use super::limits::MAX_RUNS;
use super::sequence::Sequence;
use super::start::BaseState;
pub use super::start::Seed;
pub use crate::analysis::attractors::Coordinates;
use crate::analysis::section::Section;
use crate::model::{AeroStart, ModelOptions, Parameter};
use crate::run::Settings;

/// A sweep file that cannot be used: where and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{file}:{}{}{message}",
    line.map(|l| format!("{l}: ")).unwrap_or_else(|| " ".into()),
    if key.is_empty() { String::new() } else { format!("{key}: ") }
)]
pub struct SpecError {
    pub file: String,
    pub line: Option<usize>,
    /// The key (dotted path) at fault; empty for syntax errors.
    pub key: String,
    pub message: String,
}

/// How a bifurcation sweep starts each Mach value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Continuation {
    /// Every Mach value from every seed.
    Fresh,
    /// Increasing Mach, each value starting from the previous one's final state.
    Up,
    /// Decreasing Mach, likewise.
    Down,
    /// Both Up and Down (reveals hysteresis).
    Both,
}

/// One basin axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub component: Component,
    pub values: Vec<f64>,
}

/// A parameter axis of a bifurcation sweep or a map: the parameter and its values (each
/// checked at every point of the sweep, [`crate::model::Params::at_mach`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamAxis {
    pub parameter: Parameter,
    pub values: Vec<f64>,
}

/// Where the points of a map start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum MapStart {
    /// Every point from the seed (with `[run] aero`).
    Seed(Seed),
    /// Every point from one full 16-state base (explicit, or another sweep's run).
    Base(BaseState),
    /// Chains along the `x` axis (true) or the `y` axis (false): each line of the map
    /// starts from the seed at its first point, and every other point from its
    /// neighbour's final state (the attractor followed, as a bifurcation sweep's `up`).
    Continue { seed: Seed, along_x: bool },
}

/// One run of a list sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ListRun {
    pub label: String,
    pub mach: f64,
    pub seed: Seed,
    pub settings: Settings,
    pub transient: f64,
    pub record: f64,
    pub trajectory: bool,
}

/// The state a basin grid sets its two axes on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum GridBase {
    /// A seed (x13 … x16, the aerodynamic states as `[run] aero` says [D9]): the grid's
    /// points are seeds, as basin grids have always been.
    Seed(Seed),
    /// A full 16-state base for each Mach value of the sweep (in `mach` order).
    States(Vec<BaseState>),
}

/// What the sweep varies. A basin grid's `block` is the file's (None: the plan sizes the
/// blocks from the grid, [`super::plan::basin_block`]); so is a sampled sweep's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Kind {
    /// Over Mach (`axis` None: `mach` is the axis) or over another parameter (`axis`, at
    /// the one Mach number `mach[0]`).
    Bifurcation {
        mach: Vec<f64>,
        axis: Option<ParamAxis>,
        seeds: Vec<Seed>,
        continuation: Continuation,
        chunk: Option<usize>,
    },
    /// A grid of `x` × `y` per Mach value.
    Basins {
        mach: Vec<f64>,
        x: Axis,
        y: Axis,
        base: GridBase,
        block: Option<usize>,
    },
    /// `n` samples × `replicates` randomizations per Mach value, drawn from `sequence`
    /// over `ranges` (x1 first), each set on the base of its Mach value.
    Samples {
        mach: Vec<f64>,
        n: u32,
        replicates: u32,
        sequence: Sequence,
        seed: u64,
        ranges: Vec<(Component, f64, f64)>,
        bases: Vec<BaseState>,
        block: Option<usize>,
    },
    List {
        runs: Vec<ListRun>,
        reference: Option<String>,
        cost_base: Option<String>,
    },
    /// A two-parameter map: one run per point of `x` × `y` (row-major, y outer), at the
    /// Mach number of the axis that is Mach, or at `mach` when neither is (then only is
    /// `mach` given): [`map_point`].
    Map {
        x: ParamAxis,
        y: ParamAxis,
        mach: Option<f64>,
        start: MapStart,
        block: Option<usize>,
    },
}

/// The Mach number and the parameter overrides (x's first) of the point (`xv`, `yv`) of a
/// map over `x` × `y`: the Mach number from the axis that is Mach, else `mach`.
pub fn map_point(x: &ParamAxis, y: &ParamAxis, mach: Option<f64>, xv: f64, yv: f64) -> (f64, Box<[(Parameter, f64)]>) {
    let mut m = mach;
    let mut overrides = Vec::with_capacity(2);
    for (a, v) in [(x, xv), (y, yv)] {
        if a.parameter == Parameter::Mach { m = Some(v) } else { overrides.push((a.parameter, v)) }
    }
    (m.expect("a checked map has a Mach number"), overrides.into_boxed_slice())
}

/// What every run integrates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// Span discarded before recording (s).
    pub transient: f64,
    /// Recording span after the transient (s); with `crossings`, the cap.
    pub record: f64,
    /// Stop recording after this many section crossings.
    pub crossings: Option<u64>,
    pub aero: AeroStart,
    /// |α| beyond this (rad) means diverged.
    pub alpha_bound: f64,
}

/// The tables written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Tables {
    pub runs: bool,
    pub maxima: bool,
    pub poincare: bool,
    pub basins: bool,
    pub events: bool,
}

/// Output choices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputConfig {
    pub tables: Tables,
    pub section: Section,
    pub plots: bool,
    /// Side of the boxes of the basin entropy (`boundary.parquet`), in grid cells.
    pub entropy_box: usize,
}

/// Largest Lyapunov exponent by two-trajectory renormalisation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LyapunovConfig {
    pub span: f64,
    pub interval: f64,
    pub d0: f64,
}

/// Attractor classification settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassifyConfig {
    pub max_period: u32,
    /// Section points closer than this (max-norm over the 16 states) are the same point.
    pub tolerance: f64,
    /// α range (rad) below which the run has reached a fixed point.
    pub fixed_point_amplitude: f64,
    /// Distance under which two runs' attractors are the same (attractor ids).
    pub attractor_tolerance: f64,
    pub lyapunov: Option<LyapunovConfig>,
    /// Stop runs on attractors a discovery pass found (None: every run in full).
    pub early_exit: Option<EarlyExitConfig>,
    /// Largest distance between the section points of an attractor and its continuation
    /// at the neighbouring Mach value ([`crate::analysis::continuation`]).
    pub continuation_tolerance: f64,
    /// How much longer (s) than its record an undecided run goes on, a record at a time
    /// (whole records: rounded down), until it is decided (None: [`DEFAULT_EXTEND_RECORDS`]
    /// times the run's record; 0: never).
    pub extend_max: Option<f64>,
}

/// An undecided run is extended by up to this many of its records by default: the orbit
/// growing out of the fixed point at M = 0.318 (1000 s records after a 1000 s transient,
/// `tests/tests/labels.rs`) is decided after three; a bounded cost, paid only by the runs
/// still undecided (none of fig4-ours's 10,000 cells, sweeps/README.md "Labels").
pub const DEFAULT_EXTEND_RECORDS: f64 = 3.0;

/// The early exit of [`crate::analysis::library`]: `discovery` runs (a coarse subgrid, or
/// the first seed of a bifurcation sweep at each Mach) are integrated in full first and
/// build the library; every other run stops after `matches` consecutive section points
/// within `tolerance` of one of its attractors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EarlyExitConfig {
    pub matches: u32,
    pub tolerance: f64,
    /// Target number of discovery cells of a basin grid (per Mach number).
    pub discovery: usize,
    /// Also stop runs on nonperiodic attractors (by recurrence to their recorded points).
    pub nonperiodic: bool,
}

/// A checked sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    pub name: String,
    pub description: String,
    /// The file's text (kept in the output metadata).
    pub source: String,
    pub model: ModelOptions,
    pub settings: Settings,
    pub run: RunConfig,
    pub output: OutputConfig,
    pub classify: ClassifyConfig,
    pub kind: Kind,
}

impl SweepSpec {
    /// Number of runs the sweep makes.
    pub fn run_count(&self) -> usize {
        kind_run_count(&self.kind)
    }
}

pub(super) fn kind_run_count(kind: &Kind) -> usize {
    match kind {
        Kind::Bifurcation { mach, axis, seeds, continuation, .. } => {
            let points = axis.as_ref().map_or(mach.len(), |a| a.values.len());
            points * seeds.len() * if *continuation == Continuation::Both { 2 } else { 1 }
        }
        Kind::Basins { mach, x, y, .. } => mach.len() * x.values.len() * y.values.len(),
        Kind::Samples { mach, n, replicates, .. } => mach.len() * *n as usize * *replicates as usize,
        Kind::List { runs, .. } => runs.len(),
        Kind::Map { x, y, .. } => x.values.len() * y.values.len(),
    }
}

impl Kind {
    pub fn mach_values(&self) -> Vec<f64> {
        match self {
            Kind::Bifurcation { mach, .. } => mach.clone(),
            Kind::Basins { mach, .. } | Kind::Samples { mach, .. } => mach.clone(),
            Kind::List { runs, .. } => runs.iter().map(|r| r.mach).collect(),
            Kind::Map { x, y, mach, .. } => match (x.parameter, y.parameter, mach) {
                (Parameter::Mach, _, _) => x.values.clone(),
                (_, Parameter::Mach, _) => y.values.clone(),
                (_, _, m) => m.iter().copied().collect(),
            },
        }
    }

    /// The parameter along the sweep's axis: Mach, or the parameter a bifurcation sweep
    /// or a map's `x` varies.
    pub fn axis_parameter(&self) -> Parameter {
        match self {
            Kind::Bifurcation { axis: Some(a), .. } => a.parameter,
            Kind::Map { x, .. } => x.parameter,
            _ => Parameter::Mach,
        }
    }

    /// The parameter along a map's `y` (its lines); None for every other kind.
    pub fn line_parameter(&self) -> Option<Parameter> {
        match self {
            Kind::Map { y, .. } => Some(y.parameter),
            _ => None,
        }
    }

    /// The one Mach number of a sweep whose axes are other parameters.
    pub fn fixed_mach(&self) -> Option<f64> {
        match self {
            Kind::Bifurcation { mach, axis: Some(_), .. } => Some(mach[0]),
            Kind::Map { mach, .. } => *mach,
            _ => None,
        }
    }

    /// The parameters other than Mach that the runs of the sweep vary (each a column of
    /// the tables, named by its key), in axis order.
    pub fn varied_parameters(&self) -> Vec<Parameter> {
        match self {
            Kind::Bifurcation { axis: Some(a), .. } => vec![a.parameter],
            Kind::Map { x, y, .. } => [x.parameter, y.parameter].into_iter().filter(|p| *p != Parameter::Mach).collect(),
            _ => Vec::new(),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Kind::Bifurcation { .. } => "bifurcation",
            Kind::Basins { .. } => "basins",
            Kind::Samples { .. } => "samples",
            Kind::List { .. } => "list",
            Kind::Map { .. } => "map",
        }
    }

    /// The table of the sweep file that says the kind (`[[runs]]` for a list).
    pub fn table(&self) -> &'static str {
        match self {
            Kind::List { .. } => "runs",
            k => k.name(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_fill_a_minimal_bifurcation() {
        let s = SweepSpec::parse("[bifurcation]\nmach = { from = 0.31, to = 0.32, points = 11 }\n", "t.toml").unwrap();
        assert_eq!(s.name, "t");
        assert_eq!(s.run_count(), 11);
        assert_eq!(s.settings.tol.rtol, 1e-8);
        assert_eq!(s.output.section, Section::ALPHA_MAXIMA);
        match s.kind {
            Kind::Bifurcation { mach, continuation, .. } => {
                assert_eq!(continuation, Continuation::Fresh);
                assert!((mach[10] - 0.32).abs() < 1e-15 && (mach[1] - 0.311).abs() < 1e-12);
            }
            k => panic!("{k:?}"),
        }
    }

    #[test]
    fn errors_name_line_and_key() {
        let e = SweepSpec::parse("[bifurcation]\nmach = { from = 0.31, to = 0.9, points = 3 }\n", "f.toml").unwrap_err();
        assert_eq!(e.line, Some(2));
        assert_eq!(e.key, "bifurcation.mach");
        assert!(e.to_string().starts_with("f.toml:2: bifurcation.mach: Mach number 0.9"), "{e}");
        let e = SweepSpec::parse("[run]\ntransient = 10\nbogus = 1\n[bifurcation]\nmach_values=[0.31]\n", "f.toml").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert!(e.message.contains("bogus"), "{e}");
        let e = SweepSpec::parse("[run]\ntransient = \"long\"\n[bifurcation]\nmach_values=[0.31]\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.key.as_str()), (Some(2), "run.transient"), "{e}");
        let e = SweepSpec::parse("[bifurcation]\nmach = { from = 0.31, to = \"x\", points = 3 }\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.key.as_str()), (Some(2), "bifurcation.mach.to"), "{e}");
        let e = SweepSpec::parse("[[runs]]\nmach = 0.31\n[[runs]]\nmach = 0.2\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.key.as_str()), (Some(4), "runs[1].mach"), "{e}");
    }

    fn err(text: &str) -> SpecError {
        SweepSpec::parse(text, "f.toml").unwrap_err()
    }

    #[test]
    fn errors_name_the_item_that_is_wrong() {
        // A missing key names the entry of the array of tables, not the last header word.
        let e = err("[[runs]]\nlabel = \"a\"\n");
        assert_eq!((e.line, e.key.as_str()), (Some(1), "runs[0]"), "{e}");
        assert!(e.message.contains("missing field `mach`"), "{e}");
        let e = err("[[runs]]\nmach = 0.31\n[[runs]]\nlabel = \"b\"\n");
        assert_eq!((e.line, e.key.as_str()), (Some(3), "runs[1]"), "{e}");
        // A broken header names its own table, not the one before it.
        let e = err("[run]\ntransient = 10.0\n[bifurcation\nmach_values = [0.31]\n");
        assert_eq!((e.line, e.key.as_str()), (Some(3), "bifurcation"), "{e}");
        let e = err("[run]\nrecord = 3 3\n[bifurcation]\nmach_values = [0.31]\n");
        assert_eq!((e.line, e.key.as_str()), (Some(2), "run.record"), "{e}");
        let e = err("[bifurcation]\nmach_values = [0.31]\n[output.section]\ncomponent = \"x1\"\nlevel = \"a\"\n");
        assert_eq!((e.line, e.key.as_str()), (Some(5), "output.section.level"), "{e}");
        let e = err("[bifurcation]\nmach_values = [0.31]\nseeds = [{ alpha0 = 0.1 }, { xi0 = \"a\" }]\n");
        assert_eq!((e.line, e.key.as_str()), (Some(3), "bifurcation.seeds[1].xi0"), "{e}");
    }

    #[test]
    fn a_zero_absolute_tolerance_is_refused() {
        let e = err("[integrator]\natol = 0.0\n[bifurcation]\nmach_values = [0.31]\n");
        assert_eq!((e.line, e.key.as_str()), (Some(2), "integrator.atol"), "{e}");
        let runs = "[[runs]]\nmach = 0.31\n[[runs]]\nmach = 0.31\n[[runs]]\nmach = 0.31\natol = 0.0\n";
        let e = err(runs);
        assert_eq!((e.line, e.key.as_str()), (Some(7), "runs[2].atol"), "{e}");
    }

    #[test]
    fn work_beyond_memory_is_refused() {
        let e = err("[run]\nrecord = 1e15\n[bifurcation]\nmach_values = [0.31]\n");
        assert_eq!((e.line, e.key.as_str()), (Some(2), "run.record"), "{e}");
        for record in ["1e12", "1e5"] {
            let e = err(&format!("[[runs]]\nmach = 0.31\n[[runs]]\nmach = 0.31\nrecord = {record}\ntrajectory = true\n"));
            assert_eq!((e.line, e.key.as_str()), (Some(5), "runs[1].record"), "{e}");
            assert!(e.message.contains("trajectory"), "{e}");
        }
        // A trajectory at max_step 1e-3 keeps 1000 steps per unit s.
        let e = err("[integrator]\nmax_step = 1e-3\n[[runs]]\nmach = 0.31\nrecord = 2000.0\ntrajectory = true\n");
        assert_eq!(e.key, "runs[0].record", "{e}");
        let big =
            "[basins]\nmach = 0.32\nx = { from = 0.1, to = 0.4, points = 2000 }\ny = { from = 0.0, to = 0.1, points = 1001 }\n";
        let e = err(big);
        assert_eq!((e.line, e.key.as_str()), (Some(1), "basins"), "{e}");
        let grid =
            "[basins]\nmach = 0.32\nx = { from = 0.1, to = 0.4, points = 1000 }\ny = { from = 0.0, to = 0.1, points = 1000 }\n";
        assert_eq!(SweepSpec::parse(grid, "f.toml").unwrap().run_count(), 1_000_000, "a 1000 x 1000 grid is accepted");
    }

    #[test]
    fn the_entropy_box_is_a_basin_grids_and_fits_it() {
        let grid =
            "[basins]\nmach = 0.32\nx = { from = 0.1, to = 0.4, points = 30 }\ny = { from = 0.0, to = 0.1, points = 12 }\n";
        assert_eq!(SweepSpec::parse(grid, "f.toml").unwrap().output.entropy_box, 5, "Daza et al.'s 5 x 5 by default");
        let with = |v: &str| format!("{grid}[output]\nentropy_box = {v}\n");
        assert_eq!(SweepSpec::parse(&with("12"), "f.toml").unwrap().output.entropy_box, 12);
        for (v, why) in [("1", "must be >= 2"), ("0", "must be >= 2"), ("13", "wider than the grid (30 x 12 points)"), ("-3", "")]
        {
            let e = err(&with(v));
            assert_eq!((e.line, e.key.as_str()), (Some(6), "output.entropy_box"), "{v}: {e}");
            assert!(e.message.contains(why), "{v}: {e}");
        }
        let e = err("[bifurcation]\nmach_values = [0.31]\n[output]\nentropy_box = 5\n");
        assert_eq!((e.line, e.key.as_str()), (Some(4), "output.entropy_box"), "{e}");
        assert!(e.message.contains("basin grids"), "{e}");
    }

    #[test]
    fn labels_must_make_file_names() {
        for (label, why) in [("", "empty"), ("..", "cannot name a file"), ("a\\nb", "control character")] {
            let e = err(&format!("[[runs]]\nmach = 0.31\nlabel = \"ok\"\n[[runs]]\nmach = 0.31\nlabel = \"{label}\"\n"));
            assert_eq!((e.line, e.key.as_str()), (Some(6), "runs[1].label"), "{e}");
            assert!(e.message.contains(why), "{e}");
        }
    }
}
