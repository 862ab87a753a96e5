//! What a finished run is: how it ended, its class and everything it recorded, and a
//! task's results. Below the library of attractors and the attractor ids that read it,
//! and above the integrator, so that analysis never reaches up into the sweep layer that
//! produces these values (`sweep::task` executes runs and fills them in).

use serde::{Deserialize, Serialize};

use super::classify::Class;
use super::margins::Margins;
use super::orbit::BranchRecord;
use crate::ode::stats::Stats;

/// Where a run stopped early ([`super::library`]'s early exit), and on what.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EarlyStop {
    /// The s at which the run stopped.
    pub s: f64,
    /// The library attractor's id, and its crossing signature (x9, x10).
    pub attractor: u64,
    pub x9: bool,
    pub x10: bool,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RunStatus {
    Ok,
    /// Stopped as diverged (the reason).
    Diverged(String),
    /// Failed (the error); what was recorded before is kept.
    Failed(String),
}

impl RunStatus {
    pub fn text(&self) -> String {
        match self {
            RunStatus::Ok => "ok".into(),
            RunStatus::Diverged(m) => format!("diverged: {m}"),
            RunStatus::Failed(m) => format!("failed: {m}"),
        }
    }
}

/// Everything a run reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub run_id: u64,
    /// Started from the previous run's final state (continuation).
    pub continued: bool,
    /// The s at which the record began: the end of the transient, later by a record per
    /// extension of an undecided run (`[classify] extend_max`). The record (maxima,
    /// section, crossings, α range, events, trajectory) is what came after.
    pub record_from: f64,
    pub status: RunStatus,
    pub class: Class,
    pub period_s: Option<f64>,
    /// Range of α over the record (rad).
    pub alpha_min: f64,
    pub alpha_max: f64,
    /// Local maxima of α after the transient: (s, α rad).
    pub maxima: Vec<(f64, f64)>,
    /// Poincaré points of the configured section after the transient.
    pub section: Vec<(f64, [f64; 16])>,
    /// Crossings of x9 = ±C_N1 and of x10 = 0.7 during the record.
    pub x9_crossings: u64,
    pub x10_crossings: u64,
    pub lyapunov: Option<f64>,
    /// RHS evaluations spent on the Lyapunov pair (kept out of `stats`, the run's own cost).
    pub lyapunov_rhs_evals: u64,
    /// Largest real part of the linearisation at the fixed point of this Mach number.
    pub linear_margin: Option<f64>,
    /// Grazing margins of the record to the switching surfaces ([`super::margins`], in
    /// the order of [`super::margins::Surface::ALL`]); None for a run stopped early (its
    /// short record is not its attractor: the attractor's are in its discovery run) and
    /// for runs that did not end `ok`.
    pub margins: Option<Margins>,
    pub stats: Stats,
    pub wall_s: f64,
    pub s_end: f64,
    pub final_state: [f64; 16],
    pub final_tau_v: Option<f64>,
    /// Located events during the record: (s, guard index, rising).
    pub events: Vec<(f64, u8, bool)>,
    /// The recorded trajectory at step ends, when asked for.
    pub trajectory: Vec<(f64, [f64; 16])>,
    /// The run stopped early on a known attractor ([`crate::analysis::library`]): its
    /// class, period and α range are the attractor's, its record what it saw until then.
    pub early: Option<EarlyStop>,
    /// The section point of the periodic orbit the record was established to approach
    /// without reaching it ([`crate::analysis::orbit::approach`]): what stands for the
    /// run's attractor, rather than its own last point.
    pub orbit_point: Option<[f64; 16]>,
}

impl RunResult {
    /// A run that recorded nothing: `status` and `class`, no record, NaN α range and final
    /// state, no cost. The rows of a task that could not be computed, and the start of
    /// hand-made results in tests.
    pub fn empty(run_id: u64, status: RunStatus, class: Class) -> RunResult {
        RunResult {
            run_id,
            continued: false,
            record_from: 0.0,
            status,
            class,
            period_s: None,
            alpha_min: f64::NAN,
            alpha_max: f64::NAN,
            maxima: Vec::new(),
            section: Vec::new(),
            x9_crossings: 0,
            x10_crossings: 0,
            lyapunov: None,
            lyapunov_rhs_evals: 0,
            linear_margin: None,
            margins: None,
            stats: Stats::default(),
            wall_s: 0.0,
            s_end: 0.0,
            final_state: [f64::NAN; 16],
            final_tau_v: None,
            events: Vec::new(),
            trajectory: Vec::new(),
            early: None,
            orbit_point: None,
        }
    }

    /// The span recorded: the record, shorter if the run stopped early or failed (0 if that
    /// was before the record began).
    pub fn record_s(&self) -> f64 {
        (self.s_end - self.record_from).max(0.0)
    }

    /// The transient integrated before the record: the sweep's, plus a record per
    /// extension; the whole run if it stopped before its record began.
    pub fn transient_s(&self) -> f64 {
        self.record_from.min(self.s_end)
    }

    /// Cycles in the record: local maxima of α.
    pub fn cycles(&self) -> usize {
        self.maxima.len()
    }

    /// `count` (crossings of a surface in the record) per cycle; None without a cycle.
    pub fn per_cycle(&self, count: u64) -> Option<f64> {
        (self.cycles() > 0).then(|| count as f64 / self.cycles() as f64)
    }
}

/// The results of a task, in run order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskResult {
    pub id: u64,
    pub runs: Vec<RunResult>,
    /// The branches of a task of an `[orbits]` sweep (which has no runs), in the order
    /// they were followed.
    pub branches: Vec<BranchRecord>,
}
