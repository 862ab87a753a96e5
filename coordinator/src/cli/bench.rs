//! `lbsweep bench`: the speed figures of the integrator on the model, printed as
//! `name = value` lines (machines here are shared and noisy: each timing is the best of
//! `--repeat` runs, and costs are compared as ratios measured in the same process).
//!
//! 1. RHS throughput on one core, over states taken from a real trajectory.
//! 2. Accepted steps per second on the reference trajectory.
//! 3. The paper's §5.1 comparison on the reference trajectory (M = 0.325, α0 = 0.3,
//!    ξ0 = 0.1, span 2000): wall time, RHS evaluations, events (and those that kept the
//!    step), guard evaluations and the error against an event-located run at rtol 1e-13,
//!    for events and for the plain formulation at rtol 1e-8, 1e-10, 1e-12.
//!
//! With `--orbits`, the figures of periodic orbits instead ([`super::bench_orbits`]);
//! with `--distributed`, the coordinator's capacity ([`super::bench_distributed`]); with
//! `--steps`, what limits the integrator's step ([`super::bench_steps`]).

use std::hint::black_box;
use std::time::Instant;

use clap::Args;
use lbsweep::analysis::classify::distance;
use lbsweep::model::{Aeroelastic, Switching};
use lbsweep::ode::{Control, Dense, Observer, Stats, System};
use lbsweep::run::{Settings, TrajectorySpec, trajectory};

use super::Error;
use super::simulate::run_error;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Timing repetitions per measurement (the best is reported).
    #[arg(long, default_value_t = 3, allow_negative_numbers = true)]
    pub repeat: usize,
    /// Span of the reference trajectory in s.
    #[arg(long, default_value_t = 2000.0, allow_negative_numbers = true)]
    pub span: f64,
    /// RHS evaluations timed for the throughput figure.
    #[arg(long, default_value_t = 4_000_000, allow_negative_numbers = true)]
    pub rhs_evals: u64,
    /// Instead: the cost of periodic orbits (a period with the monodromy against a plain
    /// one, a Newton solve, the Hopf branch); ends with `hopf_branch_s = …`.
    #[arg(long)]
    pub orbits: bool,
    /// Instead: the coordinator's capacity on loopback, serving tiny tasks to --workers
    /// worker processes (results per second, CPU per result, results per fsync, lease
    /// service time); ends with `wall_s = …`.
    #[arg(long)]
    pub distributed: bool,
    /// Instead: what limits the step (accepted and rejected steps, step sizes against
    /// DOPRI5's stability bound, the state that binds) on the reference trajectory and a
    /// fig4-ours cell at rtol 1e-6, 1e-8, 1e-10.
    #[arg(long)]
    pub steps: bool,
    /// Worker processes of --distributed (one thread each).
    #[arg(long, default_value_t = 64, value_name = "N")]
    pub workers: usize,
    /// Tasks of --distributed's synthetic sweep.
    #[arg(long, default_value_t = 20_000, value_name = "N")]
    pub tasks: usize,
    /// The `lbsweep` binary --distributed serves with (default: this one), to compare
    /// builds in one session.
    #[arg(long, value_name = "FILE")]
    pub serve_bin: Option<std::path::PathBuf>,
    /// The `lbsweep-worker` binary of --distributed (default: the one next to this).
    #[arg(long, value_name = "FILE")]
    pub worker_bin: Option<std::path::PathBuf>,
}

/// Collects the states at step ends (inputs of the RHS throughput loop).
struct States(Vec<[f64; 16]>);

impl Observer<Aeroelastic, 16> for States {
    fn step(&mut self, _: &Aeroelastic, _: &Dense<16>, _: f64, y: &[f64; 16], _: bool) -> Control {
        self.0.push(*y);
        Control::Continue
    }
}

fn reference(span: f64, switching: Switching, rtol: f64) -> TrajectorySpec {
    TrajectorySpec::free(0.325, 0.3, 0.1, span, Settings::with(switching, rtol))
}

/// Best wall time of `repeat` runs, with the stats and end state of the last.
fn timed(spec: &TrajectorySpec, repeat: usize) -> Result<(f64, Stats, [f64; 16]), Error> {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let (out, _) = trajectory(spec, &mut ()).map_err(run_error)?;
        best = best.min(t0.elapsed().as_secs_f64());
        last = Some((out.stats, out.y));
    }
    let (st, y) = last.expect("at least one run");
    Ok((best, st, y))
}

/// The longest reference span: the bench keeps every step's state of it (for the RHS
/// loop) and integrates it seven times per repetition, at rtol down to 1e-13.
const MAX_SPAN: f64 = 1e5;

/// Refuses options that would measure nothing or never finish.
fn check(a: &BenchArgs) -> Result<(), Error> {
    if !(a.span.is_finite() && a.span > 0.0 && a.span <= MAX_SPAN) {
        return Err(Error::Input(format!("--span must be > 0 and <= {MAX_SPAN:e} s (got {})", a.span)));
    }
    if !(1..=100).contains(&a.repeat) {
        return Err(Error::Input(format!("--repeat must be between 1 and 100 (got {})", a.repeat)));
    }
    if !(1_000..=10_000_000_000).contains(&a.rhs_evals) {
        return Err(Error::Input(format!("--rhs-evals must be between 1000 and 1e10 (got {})", a.rhs_evals)));
    }
    Ok(())
}

pub fn run(a: BenchArgs) -> Result<(), Error> {
    check(&a)?;
    if a.orbits {
        return super::bench_orbits::run(a.repeat);
    }
    if a.steps {
        return super::bench_steps::run();
    }
    if a.distributed {
        let o = super::bench_distributed::Options {
            workers: a.workers,
            tasks: a.tasks,
            serve_bin: a.serve_bin.clone(),
            worker_bin: a.worker_bin.clone(),
        };
        return super::bench_distributed::run(&o);
    }
    // 1. RHS throughput.
    let spec = reference(a.span, Switching::Events, 1e-8);
    let mut states = States(Vec::new());
    let (_, sys) = trajectory(&spec, &mut states).map_err(run_error)?;
    let xs = states.0;
    let mut dy = [0.0; 16];
    let mut best = f64::INFINITY;
    for _ in 0..a.repeat {
        let t0 = Instant::now();
        let mut acc = 0.0;
        for i in 0..a.rhs_evals {
            let y = &xs[(i as usize) % xs.len()];
            sys.rhs(black_box(i as f64 * 1e-6), black_box(y), &mut dy);
            black_box(&mut dy);
            acc += dy[13];
        }
        black_box(acc);
        best = best.min(t0.elapsed().as_secs_f64());
    }
    let rhs_rate = a.rhs_evals as f64 / best;
    crate::outln!("rhs: {} evaluations over {} trajectory states, best of {}: {:.3} s", a.rhs_evals, xs.len(), a.repeat, best);

    // 2–3. The reference trajectory, events vs plain.
    crate::outln!(
        "reference trajectory: M = 0.325, alpha0 = 0.3, xi0 = 0.1, span {} (error: max |x_i - x_i,ref| at the end)",
        a.span
    );
    let (_, _, y_ref) = timed(&reference(a.span, Switching::Events, 1e-13), 1)?;
    crate::outln!(
        "{:<10} {:>7} {:>10} {:>11} {:>9} {:>8} {:>6} {:>11} {:>8} {:>11}",
        "formulation",
        "rtol",
        "wall_s",
        "rhs_evals",
        "accepted",
        "events",
        "kept",
        "guard_evals",
        "cost",
        "error"
    );
    let mut base_wall = f64::NAN;
    let mut steps_rate = f64::NAN;
    for sw in [Switching::Events, Switching::FromState] {
        for rtol in [1e-8, 1e-10, 1e-12] {
            let (wall, st, y) = timed(&reference(a.span, sw, rtol), a.repeat)?;
            if sw == Switching::Events && rtol == 1e-8 {
                base_wall = wall;
                steps_rate = st.accepted as f64 / wall;
            }
            let name = if sw == Switching::Events { "events" } else { "plain" };
            crate::outln!(
                "{:<11} {:>7.0e} {:>10.4} {:>11} {:>9} {:>8} {:>6} {:>11} {:>7.2}x {:>11.3e}",
                name,
                rtol,
                wall,
                st.rhs_evals,
                st.accepted,
                st.events,
                st.steps_kept,
                st.guard_evals,
                wall / base_wall,
                distance(&y, &y_ref)
            );
        }
    }
    crate::outln!(
        "(cost: wall time over the event-located run at rtol 1e-8; the paper reports 1.3x/3.2x/14.4x for plain at 1e-8/1e-10/1e-12;"
    );
    crate::outln!("kept: events after which the right-hand side was unchanged, so the step went on without a restart)");
    crate::outln!("accepted_steps_per_s = {steps_rate:.0}");
    crate::outln!("rhs_evals_per_s = {rhs_rate:.0}");
    crate::outln!("reference_trajectory_s = {base_wall:.6}");
    Ok(())
}
