//! Where a run of a sweep starts: from a seed (α0, α'0, ξ0, ξ'0 with the aerodynamic states
//! as `[run] aero` says, docs/model.md §9 [D9]), from the previous run's final state
//! (continuation), or from a point of the 16-dimensional state space: a base state
//! ([`BaseState`]: at rest, the fixed point, another run's final state, explicit values)
//! with some components set, on a basin grid (two axes) or drawn from a quasi-random
//! sequence ([`SampleDesign`]).
//!
//! A plan holds a base once per Mach number (an [`Arc`] shared by its runs) and only the
//! varied values per run (a sample keeps only its index), so a million-point grid through a
//! full-state base costs what a grid of seeds costs. The encoding (the plan's fingerprint,
//! the task a worker receives) carries the base with each run, so a run stays
//! self-contained and a change of the base, or of where it came from, changes the plan.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::component::Component;
use super::sequence::{Scrambled, Sequence};
use crate::error::ModelError;
use crate::model::{AeroStart, InitialCondition, ModelOptions, Motion, Params};
use crate::run::TrajectoryStart;

/// An initial condition of the structure; the aero states start as `[run] aero` says.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Seed {
    pub alpha0: f64,
    pub alpha_dot0: f64,
    pub xi0: f64,
    pub xi_dot0: f64,
}

impl Seed {
    /// Sets structural component `c` (x13 … x16; the others are not part of a seed).
    pub fn set(&mut self, c: Component, v: f64) {
        match c {
            Component::ALPHA => self.alpha0 = v,
            Component::ALPHA_DOT => self.alpha_dot0 = v,
            Component::XI => self.xi0 = v,
            Component::XI_DOT => self.xi_dot0 = v,
            other => panic!("{} is not part of a seed", other.state_name()),
        }
    }
}

/// Where a run starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum PlannedStart {
    /// From an initial condition.
    Seed(Seed),
    /// From the final state of the previous run of the same task (continuation); the seed
    /// is used if there is none.
    Continue(Seed),
    /// A basin-grid point through a full-state base: `base` with the axes' components set
    /// to `values` ([`run_start`]).
    Point {
        #[serde(with = "arc")]
        base: Arc<BaseState>,
        axes: [Component; 2],
        values: [f64; 2],
    },
    /// Sample `index` of a replicate of a sampled sweep: the design's point `index`.
    Sample {
        #[serde(with = "arc")]
        design: Arc<SampleDesign>,
        index: u32,
    },
}

/// A full initial state that points are set on, and where it comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaseState {
    /// Where the base comes from (the `base` column of `runs.parquet`): `rest`, `steady`,
    /// `explicit`, or the run of another sweep's output it is the final state of.
    pub source: String,
    /// The 16 states, x1 first, that a point's components are written over.
    pub state: [f64; 16],
    /// τ_v at the start (None: no vortex shed yet [D8]).
    pub tau_v0: Option<f64>,
    /// Some: a seed-like base (only x13 … x16 are given; x1 … x12 are at rest in `state`),
    /// whose aerodynamic states follow `[run] aero` at each point [D9]. None: `state` gives
    /// every component.
    pub aero: Option<AeroStart>,
}

/// The rest state of docs/model.md §9: x1 … x9 = 0, x11 = 0, x10 = x12 = 1 (attached flow).
pub fn rest_state() -> [f64; 16] {
    let mut y = [0.0; 16];
    y[9] = 1.0;
    y[11] = 1.0;
    y
}

impl BaseState {
    /// The base with `set` written over it, as the run layer starts it, and τ_v0.
    pub fn start(&self, set: &[(Component, f64)]) -> (TrajectoryStart, Option<f64>) {
        let mut y = self.state;
        for (c, v) in set {
            y[c.index()] = *v;
        }
        let start = match self.aero {
            Some(aero) => {
                TrajectoryStart::Condition(InitialCondition { alpha: y[12], alpha_dot: y[13], xi: y[14], xi_dot: y[15], aero })
            }
            None => TrajectoryStart::State(y),
        };
        (start, self.tau_v0)
    }
}

/// One replicate of a sampled sweep at one Mach number: its base, its randomized sequence
/// and the ranges it maps the sequence's unit box onto.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleDesign {
    pub base: BaseState,
    pub sequence: Sequence,
    pub seed: u64,
    /// Which independent randomization of the sequence (0 …).
    pub replicate: u32,
    /// The sampled components with their ranges [lo, hi], x1 first: dimension k of the
    /// sequence maps onto the k-th (lo + (hi − lo) u, u in [0, 1)).
    pub ranges: Vec<(Component, f64, f64)>,
}

impl SampleDesign {
    /// The randomized sequence (its scrambles drawn): build once, use for many indices.
    pub fn generator(&self) -> Scrambled {
        Scrambled::new(self.sequence, self.ranges.len(), self.seed, self.replicate)
    }

    /// The sampled components' values of sample `index`.
    pub fn values(&self, g: &Scrambled, index: u32) -> Vec<(Component, f64)> {
        let mut u = [0.0; 16];
        g.point(u64::from(index), &mut u);
        self.ranges.iter().zip(u).map(|((c, lo, hi), u)| (*c, lo + (hi - lo) * u)).collect()
    }
}

/// Where a run starts ([`Start`]), its τ_v0, and whether it continues the previous run:
/// `prev` is that run's final state and τ_v when it ended well. `aero` is `[run] aero`.
pub fn run_start(
    start: &PlannedStart,
    aero: AeroStart,
    prev: Option<([f64; 16], Option<f64>)>,
) -> (TrajectoryStart, Option<f64>, bool) {
    match (start, prev) {
        (PlannedStart::Continue(_), Some((y, tau))) => (TrajectoryStart::State(y), tau, true),
        (PlannedStart::Seed(s) | PlannedStart::Continue(s), _) => {
            let ic = InitialCondition { alpha: s.alpha0, alpha_dot: s.alpha_dot0, xi: s.xi0, xi_dot: s.xi_dot0, aero };
            (TrajectoryStart::Condition(ic), None, false)
        }
        (PlannedStart::Point { base, axes, values }, _) => {
            let (s, tau) = base.start(&[(axes[0], values[0]), (axes[1], values[1])]);
            (s, tau, false)
        }
        (PlannedStart::Sample { design, index }, _) => {
            let (s, tau) = design.base.start(&design.values(&design.generator(), *index));
            (s, tau, false)
        }
    }
}

/// The 16-state vector a (non-continued) run starts from at `mach`: what [`run_start`]
/// gives, with the aerodynamic states of a seed computed as the run computes them.
pub fn initial_state(start: &TrajectoryStart, mach: f64, model: &ModelOptions) -> Result<[f64; 16], ModelError> {
    match start {
        TrajectoryStart::State(y) => Ok(*y),
        TrajectoryStart::Condition(ic) => ic.state(&Params::at_mach(mach, model)?, &Motion::Free, 0.0),
    }
}

/// Serde for an [`Arc`]: the value itself (a plan's runs share one base in memory; each
/// encoded run carries it, and decoding gives each run its own).
pub(crate) mod arc {
    use super::*;

    pub fn serialize<T: Serialize, S: serde::Serializer>(v: &Arc<T>, s: S) -> Result<S::Ok, S::Error> {
        T::serialize(v, s)
    }

    pub fn deserialize<'de, T: Deserialize<'de>, D: serde::Deserializer<'de>>(d: D) -> Result<Arc<T>, D::Error> {
        T::deserialize(d).map(Arc::new)
    }
}
