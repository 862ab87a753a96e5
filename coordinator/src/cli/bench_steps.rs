//! `lbsweep bench --steps`: what limits the integrator's step, on the reference
//! trajectory (M = 0.325, α0 = 0.3, ξ0 = 0.1, span 2000) and on a fig4-ours basin cell
//! (M = 0.3228, α0 = 0.2, ξ0 = 0.1, 4500 s), at rtol 1e-6, 1e-8 and 1e-10: accepted and
//! rejected steps, the step sizes, and the steps against DOPRI5's linear stability bound.
//!
//! The bound of a step is DOPRI5's linear stability bound at its start
//! (`lbsweep::analysis::stiffness`), taken on every `SAMPLE`-th step. A step near
//! its bound (h/h_stab ≈ 0.5–1 whatever the tolerance) is limited by stability, not by
//! accuracy; a step far below it, by accuracy. The eigenvalue that binds is named by the
//! state its eigenvector weighs most.

use std::time::Instant;

use lbsweep::analysis::classify::distance;
use lbsweep::analysis::stiffness::step_bound;
use lbsweep::model::{Aeroelastic, Switching};
use lbsweep::ode::{Control, Dense, Observer};
use lbsweep::run::{Settings, TrajectorySpec, trajectory};

use super::Error;
use super::simulate::run_error;

/// Every this many accepted steps the stability bound is computed.
const SAMPLE: usize = 5;

/// Step sizes, and every `SAMPLE`-th step's bound and binding state.
struct Steps {
    h: Vec<f64>,
    ratio: Vec<f64>,
    binding: [usize; 16],
    k: usize,
}

impl Observer<Aeroelastic, 16> for Steps {
    fn step(&mut self, sys: &Aeroelastic, dense: &Dense<16>, _: f64, _: &[f64; 16], cut: bool) -> Control {
        if cut || dense.h <= 0.0 {
            return Control::Continue;
        }
        self.h.push(dense.h);
        self.k += 1;
        if self.k % SAMPLE == 0 {
            let mut y0 = [0.0; 16];
            dense.eval(dense.s0, &mut y0);
            if let Some((hb, state)) = step_bound(sys, dense.s0, &y0) {
                self.ratio.push(dense.h / hb);
                self.binding[state] += 1;
            }
        }
        Control::Continue
    }
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run() -> Result<(), Error> {
    crate::outln!(
        "trajectory                 rtol   accepted rejected  median_h   mean_h  median_h/h_stab  steps_over_0.5_h_stab  binding_state  us_per_step"
    );
    for (name, mach, alpha0, xi0, span) in
        [("reference, M = 0.325", 0.325, 0.3, 0.1, 2000.0), ("fig4-ours cell, M = 0.3228", 0.3228, 0.2, 0.1, 4500.0)]
    {
        for rtol in [1e-6, 1e-8, 1e-10] {
            let spec = TrajectorySpec::free(mach, alpha0, xi0, span, Settings::with(Switching::Events, rtol));
            // The cost per step without the bound's analysis, then the steps with it.
            let t0 = Instant::now();
            let (out, _) = trajectory(&spec, &mut ()).map_err(run_error)?;
            let wall = t0.elapsed().as_secs_f64();
            let mut obs = Steps { h: Vec::new(), ratio: Vec::new(), binding: [0; 16], k: 0 };
            trajectory(&spec, &mut obs).map_err(run_error)?;
            let mean = obs.h.iter().sum::<f64>() / obs.h.len().max(1) as f64;
            let over = obs.ratio.iter().filter(|r| **r > 0.5).count() as f64 / obs.ratio.len().max(1) as f64;
            let (state, _) = obs.binding.iter().enumerate().max_by_key(|(_, n)| **n).unwrap_or((0, &0));
            crate::outln!(
                "{name:26} {rtol:6.0e} {:9} {:8} {:9.4} {:8.4} {:16.3} {:22.1}% {:>13} {:18.3}",
                out.stats.accepted,
                out.stats.rejected,
                median(&mut obs.h),
                mean,
                median(&mut obs.ratio),
                100.0 * over,
                format!("x{}", state + 1),
                wall / out.stats.accepted.max(1) as f64 * 1e6
            );
        }
    }
    crate::outln!(
        "(h_stab: DOPRI5's linear stability bound at the step's start, every {SAMPLE}th step; binding_state: the state the binding eigenvector weighs most)"
    );
    work_precision()
}

/// The tolerances of the work–precision table; the last three are those where accuracy,
/// not stability, sets the step (the table above: h ≈ ½ h_stab and less).
const WORK_RTOLS: [f64; 7] = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12];
const ACCURACY_BOUND: usize = 3;

/// The state every `every` s, from the dense output.
struct Samples {
    every: f64,
    next: f64,
    y: Vec<[f64; 16]>,
}

impl Observer<Aeroelastic, 16> for Samples {
    fn step(&mut self, _: &Aeroelastic, dense: &Dense<16>, s: f64, _: &[f64; 16], _: bool) -> Control {
        while self.next <= s {
            let mut y = [0.0; 16];
            dense.eval(self.next, &mut y);
            self.y.push(y);
            self.next += self.every;
        }
        Control::Continue
    }
}

/// Sampling interval of the work–precision error (s).
const SAMPLE_EVERY: f64 = 1.0;

/// Work against error, and what a method free of the stability bound could save at the
/// error the run at rtol 1e-8 reaches. The error is the largest |x_i − x_i,ref| over the
/// states every second of the run (the dense output's), against an event-located run at
/// rtol 1e-13. On the accuracy-bound runs the step
/// attempts follow N ∝ E^(−1/p): a power law fitted through them and evaluated at the
/// error of rtol 1e-8 is the number of steps an integrator of DOPRI5's accuracy per step
/// would need for that error if stability did not bound its step.
fn work_precision() -> Result<(), Error> {
    crate::outln!(
        "work against error (error: max |x_i - x_i,ref| over the states every {SAMPLE_EVERY} s; ref: events at rtol 1e-13)"
    );
    crate::outln!("trajectory                 rtol   attempts  rhs_evals    wall_ms      error");
    for (name, mach, alpha0, xi0, span) in
        [("reference, M = 0.325", 0.325, 0.3, 0.1, 2000.0), ("fig4-ours cell, M = 0.3228", 0.3228, 0.2, 0.1, 4500.0)]
    {
        let spec = |rtol| TrajectorySpec::free(mach, alpha0, xi0, span, Settings::with(Switching::Events, rtol));
        let sampled = |rtol| -> Result<Vec<[f64; 16]>, Error> {
            let mut obs = Samples { every: SAMPLE_EVERY, next: 0.0, y: Vec::new() };
            trajectory(&spec(rtol), &mut obs).map_err(run_error)?;
            Ok(obs.y)
        };
        let reference = sampled(1e-13)?;
        let mut points = Vec::new();
        for rtol in WORK_RTOLS {
            let mut best = f64::INFINITY;
            let mut out = None;
            for _ in 0..3 {
                let t0 = Instant::now();
                let (o, _) = trajectory(&spec(rtol), &mut ()).map_err(run_error)?;
                best = best.min(t0.elapsed().as_secs_f64());
                out = Some(o);
            }
            let out = out.expect("three runs");
            let attempts = (out.stats.accepted + out.stats.rejected) as f64;
            let error = sampled(rtol)?.iter().zip(&reference).map(|(a, b)| distance(a, b)).fold(0.0, f64::max);
            crate::outln!("{name:26} {rtol:6.0e} {attempts:10} {:10} {:10.3} {error:10.3e}", out.stats.rhs_evals, best * 1e3);
            points.push((rtol, attempts, error));
        }
        let acc = &points[WORK_RTOLS.len() - ACCURACY_BOUND..];
        let (b, a) = fit_log_log(acc.iter().map(|p| (p.2, p.1)));
        let (_, n8, e8) = points[2];
        let n_free = (a + b * e8.ln()).exp();
        crate::outln!(
            "{name}: accuracy-bound runs give attempts ~ error^{b:.3} (order {:.1}); at the error of rtol 1e-8 ({e8:.2e}) a step free of the stability bound needs {n_free:.0} attempts, {:.2}x the {n8:.0} taken",
            -1.0 / b,
            n_free / n8
        );
    }
    Ok(())
}

/// Least-squares line through (ln x, ln y): (slope, intercept).
fn fit_log_log(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64) {
    let p: Vec<(f64, f64)> = points.map(|(x, y)| (x.ln(), y.ln())).collect();
    let n = p.len() as f64;
    let (mx, my) = (p.iter().map(|q| q.0).sum::<f64>() / n, p.iter().map(|q| q.1).sum::<f64>() / n);
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let b = sxy / sxx;
    (b, my - b * mx)
}
