//! Table columns of runs that start from a point of the 16-dimensional state space (a
//! basin grid through a full-state base, a sampled sweep): the initial state each run
//! started from, recomputed from the plan by the library function the run used
//! (`lbsweep::sweep::start`), so a row says exactly where its run began. Also the
//! `basins.parquet` rows of a sampled sweep. Schemas in `sweeps/README.md`.

use lbsweep::analysis::attractors::attractor_type;
use lbsweep::model::AeroStart;
use lbsweep::sweep::component::Component;
use lbsweep::sweep::sequence::Scrambled;
use lbsweep::sweep::spec::{GridBase, Kind};
use lbsweep::sweep::start::{SampleDesign, initial_state};
use lbsweep::sweep::{PlannedRun, PlannedStart, SweepSpec};

use super::assembled::Assembled;
use crate::output::table::{Column, Table};

/// Where a point run started.
pub struct Initial {
    /// x1 … x16 at s = 0 (None where the model could not build it; never for a checked sweep).
    pub state: Option<[f64; 16]>,
    pub tau_v0: Option<f64>,
    /// The base's source.
    pub base: String,
    /// The `aero` column: `rest`/`steady` for a seed-like base ([run] aero), else `base`.
    pub aero: &'static str,
    /// (sample index, replicate) of a sampled run.
    pub sample: Option<(u32, u32)>,
}

/// Does the sweep start its runs from points (and write the columns of [`point_columns`])?
pub fn has_points(spec: &SweepSpec) -> bool {
    matches!(spec.kind, Kind::Samples { .. } | Kind::Basins { base: GridBase::States(_), .. })
}

/// The start of each run of `specs` that starts from a point (None for seeds and
/// continuations). A sample's sequence is scrambled once per design, not once per run.
pub fn initial_states(spec: &SweepSpec, specs: &[&PlannedRun]) -> Vec<Option<Initial>> {
    let mut generator: Option<(*const SampleDesign, Scrambled)> = None;
    specs
        .iter()
        .map(|r| {
            let (start, tau_v0, _) = lbsweep::sweep::start::run_start(&r.start, spec.run.aero, None);
            let (base, sample) = match &r.start {
                PlannedStart::Point { base, .. } => (base.as_ref(), None),
                PlannedStart::Sample { design, index } => {
                    let ptr = std::sync::Arc::as_ptr(design);
                    if generator.as_ref().is_none_or(|(p, _)| *p != ptr) {
                        generator = Some((ptr, design.generator()));
                    }
                    (&design.base, Some((*index, design.replicate)))
                }
                PlannedStart::Seed(_) | PlannedStart::Continue(_) => return None,
            };
            let aero = match base.aero {
                Some(AeroStart::Rest) => "rest",
                Some(AeroStart::Steady) => "steady",
                None => "base",
            };
            Some(Initial {
                state: initial_state(&start, r.mach, &r.model(&spec.model)).ok(),
                tau_v0,
                base: base.source.clone(),
                aero,
                sample,
            })
        })
        .collect()
}

/// Appends to the runs table: `base`, `sample`, `replicate`, the initial aerodynamic
/// states `x1_0` … `x12_0` (x13 … x16 are the `alpha0` … `xi_dot0` columns), `tau_v0`,
/// and the final vortex clock `tau_v`.
pub fn point_columns(t: &mut Table, a: &Assembled, init: &[Option<Initial>]) {
    let n = a.specs.len();
    let at = |i: usize| init[i].as_ref();
    t.push("base", Column::Str((0..n).map(|i| at(i).map(|p| p.base.clone()).unwrap_or_default()).collect()));
    t.push("sample", Column::OptU64((0..n).map(|i| at(i).and_then(|p| p.sample).map(|s| s.0 as u64)).collect()));
    t.push("replicate", Column::OptU64((0..n).map(|i| at(i).and_then(|p| p.sample).map(|s| s.1 as u64)).collect()));
    for k in 0..12 {
        let v = (0..n).map(|i| at(i).and_then(|p| p.state).map(|y| y[k]).filter(|v| v.is_finite())).collect();
        t.push(format!("x{}_0", k + 1), Column::OptF64(v));
    }
    t.push("tau_v0", Column::OptF64((0..n).map(|i| at(i).and_then(|p| p.tau_v0)).collect()));
    t.push("tau_v", Column::OptF64(a.results.iter().map(|r| r.final_tau_v).collect()));
}

/// The initial value of component `c` of each run (seeds included: x13 … x16 are theirs).
fn initial_of(c: Component, a: &Assembled, init: &[Option<Initial>]) -> Vec<Option<f64>> {
    (0..a.specs.len())
        .map(|i| match (&init[i], &a.specs[i].start) {
            (Some(p), _) => p.state.map(|y| y[c.index()]),
            (None, PlannedStart::Seed(s) | PlannedStart::Continue(s)) if c.is_structural() => {
                Some([s.alpha0, s.alpha_dot0, s.xi0, s.xi_dot0][c.index() - 12])
            }
            _ => None,
        })
        .collect()
}

/// `basins.parquet` of a sampled sweep: `i`, `j` (null: no grid), `sample`, `replicate`,
/// `run_id`, `class`, `attractor_id`, `attractor_type`, then the initial values of α and ξ
/// (the projection of the `samples` figure) and of every sampled component, x1 first.
pub fn samples_basins_table(a: &Assembled, ranges: &[(Component, f64, f64)], init: &[Option<Initial>]) -> Table {
    let n = a.specs.len();
    let sample = |i: usize| init[i].as_ref().and_then(|p| p.sample).expect("sampled runs carry their index");
    let mut t = Table::new()
        .column("i", Column::OptU64(vec![None; n]))
        .column("j", Column::OptU64(vec![None; n]))
        .column("sample", Column::U64((0..n).map(|i| sample(i).0 as u64).collect()))
        .column("replicate", Column::U64((0..n).map(|i| sample(i).1 as u64).collect()))
        .column("run_id", Column::U64(a.specs.iter().map(|s| s.run_id).collect()))
        .column("mach", Column::F64(a.specs.iter().map(|s| s.mach).collect()))
        .column("class", Column::Str(a.results.iter().map(|r| r.class.name()).collect()))
        .column("attractor_id", Column::OptU64(a.ids.clone()))
        .column("attractor_type", Column::Str(a.results.iter().map(|r| attractor_type(r)).collect()));
    let mut shown: Vec<Component> = ranges.iter().map(|r| r.0).chain([Component::ALPHA, Component::XI]).collect();
    shown.sort();
    shown.dedup();
    for c in shown {
        t.push(c.column(), Column::OptF64(initial_of(c, a, init)));
    }
    t
}
