//! Work counters of one integration (Hairer's NFCN, NSTEP, NACCPT, NREJCT, plus events),
//! reported by every run and written to the output tables.

/// Counters of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Right-hand-side evaluations (stages, FSAL refreshes after events and the first step's estimate).
    pub rhs_evals: u64,
    /// Accepted steps (a step cut short by an event counts once).
    pub accepted: u64,
    /// Rejected step attempts.
    pub rejected: u64,
    /// Event batches handled (simultaneous crossings count once).
    pub events: u64,
    /// Guard-vector evaluations by the event monitor (samples and root iterations).
    pub guard_evals: u64,
    /// Event batches that left the right-hand side unchanged, so the step went on past
    /// them (no restart, no FSAL refresh); counted in `events` too.
    pub steps_kept: u64,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.rhs_evals += o.rhs_evals;
        self.accepted += o.accepted;
        self.rejected += o.rejected;
        self.events += o.events;
        self.guard_evals += o.guard_evals;
        self.steps_kept += o.steps_kept;
    }
}
