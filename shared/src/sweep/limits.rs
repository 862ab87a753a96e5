//! The work one sweep file may ask for, in memory terms, checked before anything is
//! planned: the number of runs (the plan is held in memory) and the samples a run keeps
//! (section points, α extrema and events grow with the record span; a kept trajectory
//! with the steps). The rates are upper bounds measured on this model (see each).

/// The most runs one sweep plans. A planned run costs at most [`PLAN_BYTES_PER_RUN`] at
/// the peak of planning (measured by the test `plan_memory_per_run_is_bounded`), so the
/// largest plan stays under 0.45 GB; a 1000 × 1000 basin grid fits.
pub const MAX_RUNS: usize = 1_500_000;

/// Peak heap bytes per run while a plan is built and fingerprinted: measured 226 on a
/// basin grid, 271 on a fresh bifurcation, 283 on one continued both ways (its direction
/// strings; each run's parameter overrides, empty for a Mach sweep, add 16 bytes); the
/// fingerprint is hashed as the plan is encoded, not from a copy.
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

/// The longest transient a run may integrate, in s: it keeps nothing, so the bound is
/// one of time, not memory (10^7 s is about 4·10^7 steps at rtol 1e-8, half a minute of
/// one core per run; the shipped sweeps use 2000).
pub const MAX_TRANSIENT: f64 = 1e7;

/// Threads per core a process may run: tasks are CPU-bound, so past one per core threads
/// only share the cores (and thousands of them spend the sweep switching).
pub const THREADS_PER_CORE: usize = 8;

/// The thread count of `--threads` (`flag`): all cores by default, at most
/// [`THREADS_PER_CORE`] per core. The one place both binaries decide it.
pub fn thread_count(requested: Option<usize>, flag: &str) -> Result<usize, String> {
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let max = THREADS_PER_CORE * cores;
    match requested {
        None => Ok(cores),
        Some(n) if (1..=max).contains(&n) => Ok(n),
        Some(n) => {
            Err(format!("{flag} must be between 1 and {max} ({THREADS_PER_CORE} per core on this machine's {cores}; got {n})"))
        }
    }
}

/// Why a Lyapunov span (s) is refused, if it is: it integrates two trajectories and keeps
/// nothing, so, like a transient, it is bounded in time by [`MAX_TRANSIENT`].
pub fn span_problem(span: f64) -> Option<String> {
    (!(span.is_finite() && span > 0.0 && span <= MAX_TRANSIENT))
        .then(|| format!("must be in (0, {MAX_TRANSIENT:e}] s (got {span:?})"))
}

/// Why `transient` is refused, if it is.
pub fn transient_problem(transient: f64) -> Option<String> {
    (!(transient.is_finite() && (0.0..=MAX_TRANSIENT).contains(&transient)))
        .then(|| format!("must be between 0 and {MAX_TRANSIENT:e} s (got {transient})"))
}

/// The most rows one `simulate` keeps (steps, events and uniform samples; each row about
/// 200 bytes, copied once more into the Parquet writer): about 1 GB at the peak.
pub const MAX_SIMULATE_ROWS: f64 = 2e6;

/// Accepted steps per unit s at relative tolerance `rtol`, an upper bound for `simulate`:
/// a fifth-order method's step grows as rtol^(-1/5), 0.15·rtol^(-1/5) bounds what was
/// measured (4 at 1e-8, 78 at 1e-15), and at loose tolerances the x6 pole's stability
/// limit (h ≈ 0.3) still asks for about 3.3 per s, so never fewer than 8; never fewer
/// than `1/h_max` either.
pub fn steps_per_s_at(rtol: f64, h_max: f64) -> f64 {
    (0.15 * crate::math::powf(rtol, -0.2)).max(8.0).max(1.0 / h_max)
}

/// Why a `simulate` of `span` s keeps too much, if it does: its steps (and events, one
/// per step at most) and its samples every `sample_every`.
pub fn simulate_problem(span: f64, rtol: f64, h_max: f64, sample_every: Option<f64>) -> Option<String> {
    let steps = span * steps_per_s_at(rtol, h_max) * 2.0;
    let samples = sample_every.map_or(0.0, |ds| span / ds);
    let rows = steps + samples;
    (rows > MAX_SIMULATE_ROWS).then(|| {
        format!(
            "--span {span} would keep about {rows:.3e} rows in memory (at most {MAX_SIMULATE_ROWS:.0}: at rtol {rtol:e} the span              can be up to {:.0}{}); shorten the span, or run it as a sweep, which keeps only section points",
            MAX_SIMULATE_ROWS / (steps_per_s_at(rtol, h_max) * 2.0 + sample_every.map_or(0.0, |ds| 1.0 / ds)),
            if sample_every.is_some() { " with these samples" } else { "" }
        )
    })
}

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

/// The shortest record, in s: the model's slowest attached-flow pole acts over about 1 s
/// and its cycles take 26 s or more, so a shorter record holds nothing to classify.
pub const MIN_RECORD: f64 = 1.0;

/// Why a run recording `record` (s) is refused, if it is: too short to hold anything, or
/// keeping too much.
pub fn record_problem(record: f64, events: bool) -> Option<String> {
    if !(record.is_finite() && record >= MIN_RECORD) {
        return Some(format!("must be finite and >= {MIN_RECORD} s (got {record:?})"));
    }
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
        assert!(record_problem(1e-300, false).is_some_and(|w| w.contains(">= 1")));
        assert!(span_problem(1e12).is_some() && span_problem(20000.0).is_none());
        assert_eq!(simulate_problem(2000.0, 1e-8, f64::INFINITY, Some(1.0)), None);
        assert_eq!(simulate_problem(30_000.0, 1e-8, f64::INFINITY, None), None);
        assert!(simulate_problem(1e12, 1e-8, f64::INFINITY, None).is_some());
        assert!(simulate_problem(100.0, 1e-8, f64::INFINITY, Some(1e-300)).is_some());
        assert!(steps_per_s_at(1e-8, f64::INFINITY) >= 4.0 && steps_per_s_at(1e-15, f64::INFINITY) >= 78.0);
        assert!(steps_per_s(f64::INFINITY) == STEPS_PER_S && steps_per_s(1e-3) == 1000.0);
        const { assert!(MAX_RUNS * PLAN_BYTES_PER_RUN < 1 << 29, "a full plan stays well under 1 GB") };
        const { assert!(MAX_RUNS >= 1000 * 1000, "a 1000 x 1000 basin grid is accepted") };
    }
}
