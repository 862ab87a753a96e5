//! The integration loop (Hairer's DOPCOR): attempt, judge, accept; on acceptance build
//! the dense output, let the event monitor look for crossings, cut the step at the first
//! one, let the system switch, and restart from the event point with a fresh FSAL stage —
//! unless the switch left the right-hand side unchanged ([`Hybrid::apply`] false): then
//! the step is kept and the monitor scans the rest of it in the new mode.

use super::controller::{Controller, Verdict};
use super::dense::Dense;
use super::options::{Options, OptionsError};
use super::stats::Stats;
use super::system::{Control, Hybrid, Observer};
use super::tableau::*;
use crate::ode::events::monitor::Monitor;

/// Why an integration stopped early. Each carries where it happened (the state is that of
/// the last accepted point, reported in the error).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    #[error(transparent)]
    Options(#[from] OptionsError),
    #[error("the initial state is not finite (component {index} = {value})")]
    NonFiniteInitialState { index: usize, value: f64 },
    #[error("step size {h:e} too small at s = {s} (the solution is probably diverging or not finite)")]
    StepSizeTooSmall { s: f64, h: f64 },
    #[error("more than {max_steps} step attempts before s = {s}")]
    TooManySteps { s: f64, max_steps: u64 },
    #[error("span end {s_end} is not after the start {s0}")]
    EmptySpan { s0: f64, s_end: f64 },
}

/// Why an integration ended normally.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// Reached the end of the span.
    SpanEnd,
    /// An observer asked to stop.
    Observer,
}

/// The end of an integration.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome<const N: usize> {
    pub s: f64,
    pub y: [f64; N],
    pub stats: Stats,
    pub stop: StopReason,
}

/// Integrates `sys` from (s0, y0) to `s_end`, reporting to `obs`. Events of a [`Hybrid`]
/// system are located on the dense output and applied in time order.
pub fn integrate<S, O, const N: usize>(
    sys: &mut S,
    s0: f64,
    y0: &[f64; N],
    s_end: f64,
    opts: &Options<N>,
    obs: &mut O,
) -> Result<Outcome<N>, IntegrationError>
where
    S: Hybrid<N>,
    O: Observer<S, N>,
{
    opts.validate()?;
    if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
        return Err(IntegrationError::NonFiniteInitialState { index: i, value: y0[i] });
    }
    if !(s_end > s0) || !s0.is_finite() || !s_end.is_finite() {
        return Err(IntegrationError::EmptySpan { s0, s_end });
    }
    let mut st = Stats::default();
    let mut s = s0;
    let mut y = *y0;
    let mut k = [[0.0; N]; 7];
    let mut dense = Dense::new();
    let mut ctl = Controller::default();
    let mut monitor = Monitor::new(sys, s, &y, opts.event_samples, &mut st);

    sys.rhs(s, &y, &mut k[0]);
    st.rhs_evals += 1;
    let mut h = match opts.h_initial {
        Some(h) => h,
        None => initial_step(sys, s, &y, &k[0], opts, &mut st),
    }
    .min(opts.h_max);
    let mut y1 = [0.0; N];
    let mut yt = [0.0; N];
    let mut attempts = 0u64;

    loop {
        attempts += 1;
        if attempts > opts.max_steps {
            return Err(IntegrationError::TooManySteps { s, max_steps: opts.max_steps });
        }
        let last = s + 1.01 * h >= s_end;
        if last {
            h = s_end - s;
        }
        if h.abs() <= 10.0 * f64::EPSILON * s.abs().max(1.0) {
            return Err(IntegrationError::StepSizeTooSmall { s, h });
        }
        let err = attempt(sys, s, &y, h, &mut k, &mut y1, &mut yt, opts);
        st.rhs_evals += 6;
        match ctl.judge(h, err) {
            Verdict::Reject { h_next } => {
                st.rejected += 1;
                h = h_next;
                continue;
            }
            Verdict::Accept { h_next } => {
                st.accepted += 1;
                dense.build(s, h, &y, &y1, &k);
                let s1 = if last { s_end } else { s + h };
                let mut found = monitor.scan(sys, &dense, s1, &y1, &mut st);
                let mut restarted = false;
                while let Some(ev) = found {
                    let se = ev.s;
                    dense.eval(se, &mut yt);
                    let c1 = obs.step(sys, &dense, se, &yt, true);
                    let restart = sys.apply(se, &yt, ev.crossings());
                    st.events += 1;
                    let c2 = obs.event(sys, se, &yt, ev.crossings());
                    monitor.restart(sys, se, &yt, &mut st);
                    let stop = c1 == Control::Stop || c2 == Control::Stop;
                    if restart {
                        s = se;
                        y = yt;
                        flush_subnormals(&mut y);
                        sys.rhs(s, &y, &mut k[0]);
                        st.rhs_evals += 1;
                        ctl.reset();
                        h = h_next.min(opts.h_max);
                        restarted = true;
                    }
                    if stop {
                        return Ok(Outcome { s: se, y: yt, stats: st, stop: StopReason::Observer });
                    }
                    if restarted {
                        break;
                    }
                    // The RHS is the same function on both sides of the event: the step (its
                    // end state, its FSAL stage) is the new mode's step too. Scan the rest.
                    st.steps_kept += 1;
                    found = monitor.scan(sys, &dense, s1, &y1, &mut st);
                }
                if restarted {
                    if s >= s_end {
                        return Ok(Outcome { s, y, stats: st, stop: StopReason::SpanEnd });
                    }
                    continue;
                }
                let c = obs.step(sys, &dense, s1, &y1, false);
                let prev = y;
                y = y1;
                flush_subnormals(&mut y);
                let s_prev = s;
                s = s1;
                k[0] = k[6];
                if sys.after_step(s_prev, &prev, s, &y) {
                    sys.rhs(s, &y, &mut k[0]);
                    st.rhs_evals += 1;
                    monitor.restart(sys, s, &y, &mut st);
                }
                if c == Control::Stop {
                    return Ok(Outcome { s, y, stats: st, stop: StopReason::Observer });
                }
                if last || s >= s_end {
                    return Ok(Outcome { s, y, stats: st, stop: StopReason::SpanEnd });
                }
                h = h_next.min(opts.h_max);
            }
        }
    }
}

/// Sets subnormal components of an accepted state to zero. A decaying component (x11 once
/// the vortex feed stops for good) otherwise ends on a subnormal value that the steps no
/// longer move (h·y' is below half its ulp), and every later operation on it is a slow
/// floating-point assist: measured 2× on the down chain of fig2a. The change is below
/// 2.3e-308, far under any absolute tolerance (atol > 0 is required).
#[inline]
fn flush_subnormals<const N: usize>(y: &mut [f64; N]) {
    for v in y.iter_mut() {
        if v.is_subnormal() {
            *v = 0.0;
        }
    }
}

/// One Dormand–Prince attempt of size h from (s, y) with k[0] = f(s, y). Fills k[1..7]
/// (k[6] = f(s + h, y1), the FSAL stage), the 5th-order solution `y1`, and returns the
/// scaled RMS error norm of Hairer's DOPRI5.
#[allow(clippy::too_many_arguments)]
#[inline]
fn attempt<S: Hybrid<N>, const N: usize>(
    sys: &S,
    s: f64,
    y: &[f64; N],
    h: f64,
    k: &mut [[f64; N]; 7],
    y1: &mut [f64; N],
    yt: &mut [f64; N],
    opts: &Options<N>,
) -> f64 {
    for i in 0..N {
        yt[i] = y[i] + h * A21 * k[0][i];
    }
    sys.rhs(s + C2 * h, yt, &mut k[1]);
    for i in 0..N {
        yt[i] = y[i] + h * (A31 * k[0][i] + A32 * k[1][i]);
    }
    sys.rhs(s + C3 * h, yt, &mut k[2]);
    for i in 0..N {
        yt[i] = y[i] + h * (A41 * k[0][i] + A42 * k[1][i] + A43 * k[2][i]);
    }
    sys.rhs(s + C4 * h, yt, &mut k[3]);
    for i in 0..N {
        yt[i] = y[i] + h * (A51 * k[0][i] + A52 * k[1][i] + A53 * k[2][i] + A54 * k[3][i]);
    }
    sys.rhs(s + C5 * h, yt, &mut k[4]);
    for i in 0..N {
        yt[i] = y[i] + h * (A61 * k[0][i] + A62 * k[1][i] + A63 * k[2][i] + A64 * k[3][i] + A65 * k[4][i]);
    }
    sys.rhs(s + h, yt, &mut k[5]);
    for i in 0..N {
        y1[i] = y[i] + h * (A71 * k[0][i] + A73 * k[2][i] + A74 * k[3][i] + A75 * k[4][i] + A76 * k[5][i]);
    }
    sys.rhs(s + h, y1, &mut k[6]);
    let mut sum = 0.0;
    for i in 0..N {
        let e = h * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] + E6 * k[5][i] + E7 * k[6][i]);
        let sk = opts.atol[i] + opts.rtol[i] * y[i].abs().max(y1[i].abs());
        sum += (e / sk) * (e / sk);
    }
    (sum / N as f64).sqrt()
}

/// Hairer's HINIT: a first step from the sizes of y, f and an Euler-step estimate of y''.
fn initial_step<S: Hybrid<N>, const N: usize>(
    sys: &S,
    s: f64,
    y: &[f64; N],
    f0: &[f64; N],
    opts: &Options<N>,
    st: &mut Stats,
) -> f64 {
    let sk = |i: usize| opts.atol[i] + opts.rtol[i] * y[i].abs();
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..N {
        dnf += (f0[i] / sk(i)).powi(2);
        dny += (y[i] / sk(i)).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(opts.h_max);
    let mut y1 = [0.0; N];
    for i in 0..N {
        y1[i] = y[i] + h * f0[i];
    }
    let mut f1 = [0.0; N];
    sys.rhs(s + h, &y1, &mut f1);
    st.rhs_evals += 1;
    let mut der2 = 0.0;
    for i in 0..N {
        der2 += ((f1[i] - f0[i]) / sk(i)).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { crate::math::powf(0.01 / der12, 0.2) };
    let h = (100.0 * h).min(h1).min(opts.h_max);
    if h.is_finite() && h > 0.0 { h } else { 1e-6 }
}
