//! The work one sweep file may ask for, in memory terms, checked before anything is
//! planned: the number of runs (the plan is held in memory) and the samples a run keeps
//! (section points, α extrema and events grow with the record span; a kept trajectory
//! with the steps). The rates are upper bounds measured on this model (see each).

/// The most runs one sweep plans. A planned run costs at most [`PLAN_BYTES_PER_RUN`] at
/// the peak of planning (measured by the test `plan_memory_per_run_is_bounded`), so the
/// largest plan stays under 0.45 GB; a 1000 × 1000 basin grid fits.
pub const MAX_RUNS: usize = 1_500_000;

/// Peak heap bytes per run while a plan is built and fingerprinted: measured 198 on a
/// basin grid, 243 on a fresh bifurcation, 263 on one continued both ways (its direction
/// strings); the fingerprint is hashed as the plan is encoded, not from a copy.
pub const PLAN_BYTES_PER_RUN: usize = 300;

/// Section points (and α maxima, and α minima) per unit s: at most one per unit s. The
/// α maxima come once per cycle, every 26 s or more (0.0375 per s at most in
/// `quick.toml`); the bound leaves room for other sections and small nonperiodic wiggles.
pub const POINTS_PER_S: f64 = 1.0;

/// Located events per unit s (0.5 per s measured at rtol 1e-8, 0.9 at rtol 0.1).
pub const EVENTS_PER_S: f64 = 2.0;

/// Accepted steps per unit s, unless `max_step` asks for more: 78 measured at rtol 1e-15
/// (the tightest allowed; M = 0.3245 and 0.80, events or plain), 4 at rtol 1e-8.
pub const STEPS_PER_S: f64 = 100.0;

/// The most samples one run may keep in memory (each about 140 bytes, held until the
/// tables are written): 10^6 ≈ 0.14 GB per run.
pub const MAX_SAMPLES_PER_RUN: f64 = 1e6;

/// The most trajectory samples one sweep may keep, over all its `trajectory = true` runs
/// (each sample is copied into the table and its Arrow and Parquet buffers: ~0.6 GB).
pub const MAX_TRAJECTORY_SAMPLES: f64 = 1e6;

/// Samples a run keeps per unit s of record: section points, α maxima and minima, and
/// events if the events table is written.
pub fn samples_per_s(events: bool) -> f64 {
    3.0 * POINTS_PER_S + if events { EVENTS_PER_S } else { 0.0 }
}

/// Trajectory samples per unit s of record: one per step, the steps bounded by
/// [`STEPS_PER_S`] or `max_step`.
pub fn steps_per_s(h_max: f64) -> f64 {
    STEPS_PER_S.max(1.0 / h_max)
}

/// Why a run recording `record` (s) keeps too much, if it does.
pub fn record_problem(record: f64, events: bool) -> Option<String> {
    let n = record * samples_per_s(events);
    (n > MAX_SAMPLES_PER_RUN).then(|| {
        format!(
            "a record of {record} s would keep about {n:.0} samples in memory (at most {MAX_SAMPLES_PER_RUN:.0}: record <= {:.0}); \
             use `crossings`, or split the run",
            MAX_SAMPLES_PER_RUN / samples_per_s(events)
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_records_fit_and_huge_ones_do_not() {
        assert_eq!(record_problem(3000.0, true), None);
        assert!(record_problem(1e15, false).is_some());
        assert!(steps_per_s(f64::INFINITY) == STEPS_PER_S && steps_per_s(1e-3) == 1000.0);
        const { assert!(MAX_RUNS * PLAN_BYTES_PER_RUN < 1 << 29, "a full plan stays well under 1 GB") };
        const { assert!(MAX_RUNS >= 1000 * 1000, "a 1000 x 1000 basin grid is accepted") };
    }
}
