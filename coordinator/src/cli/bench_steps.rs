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
    Ok(())
}
