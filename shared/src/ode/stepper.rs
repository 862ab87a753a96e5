//! A resumable integration: Hairer's DOPCOR as an object, in the manner of diffsol's
//! solvers. The stepper owns the state, the stages, the dense output, the step-size
//! controller and the event monitor; the system and the observer are lent to each
//! [`Stepper::advance`], so a caller can go on integrating (a run's extension, the
//! reference copy of a Lyapunov pair) with the step size and PI history it has, instead
//! of starting again with a first-step estimate.
//!
//! One step: attempt, judge, accept; on acceptance build the dense output, let the event
//! monitor look for crossings, cut the step at the first one, let the system switch, and
//! restart from the event point with a fresh FSAL stage, unless the switch left the
//! right-hand side unchanged ([`Hybrid::apply`] false): then the step is kept and the
//! monitor scans the rest of it in the new mode.

use super::controller::{Controller, Verdict};
use super::dense::Dense;
use super::dopri::{attempt, flush_subnormals, initial_step};
use super::options::Options;
use super::outcome::{IntegrationError, Outcome, StopReason};
use super::stats::Stats;
use super::system::{Control, Hybrid, Observer};
use crate::ode::events::monitor::Monitor;

/// What the events of an accepted step left.
enum AfterEvents<const N: usize> {
    /// An observer stopped, or a restart reached the span end.
    Stop(Outcome<N>),
    /// An event changed the right-hand side: the stepper stands at its point.
    Restarted,
    /// No event, or only events the step went on through: the step stands.
    Kept,
}

/// An integration under way at (s, y), ready to go on.
pub struct Stepper<const N: usize> {
    opts: Options<N>,
    s: f64,
    y: [f64; N],
    /// The next step to attempt.
    h: f64,
    /// The stages of the last attempt; k[0] = f(s, y), the FSAL stage.
    k: [[f64; N]; 7],
    dense: Dense<N>,
    ctl: Controller,
    monitor: Monitor,
    stats: Stats,
    /// An observer stopped inside a step, at an event that left the right-hand side
    /// unchanged: the integration goes on from that point, with a fresh FSAL stage, when
    /// next advanced (unless the caller restarts it elsewhere first).
    pending: Option<(f64, [f64; N])>,
}

fn check_finite<const N: usize>(y: &[f64; N]) -> Result<(), IntegrationError> {
    match y.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(IntegrationError::NonFiniteInitialState { index: i, value: y[i] }),
        None => Ok(()),
    }
}

impl<const N: usize> Stepper<N> {
    /// Starts at (s0, y0): validates the options, reads the guards, evaluates the first
    /// stage and chooses the first step (`opts.h_initial`, or Hairer's HINIT).
    pub fn new<S: Hybrid<N>>(sys: &S, s0: f64, y0: &[f64; N], opts: Options<N>) -> Result<Self, IntegrationError> {
        opts.validate()?;
        check_finite(y0)?;
        if !s0.is_finite() {
            return Err(IntegrationError::EmptySpan { s0, s_end: s0 });
        }
        let mut stats = Stats::default();
        let monitor = Monitor::new(sys, s0, y0, opts.event_samples, &mut stats);
        let mut k = [[0.0; N]; 7];
        sys.rhs(s0, y0, &mut k[0]);
        stats.rhs_evals += 1;
        let h = match opts.h_initial {
            Some(h) => h,
            None => initial_step(sys, s0, y0, &k[0], &opts, &mut stats),
        }
        .min(opts.h_max);
        Ok(Stepper { opts, s: s0, y: *y0, h, k, dense: Dense::new(), ctl: Controller::default(), monitor, stats, pending: None })
    }

    /// Goes on from (s, y), a state the caller changed (a saltation applied to the
    /// variational part, a renormalised copy): the FSAL stage, the guards and the PI
    /// history no longer apply and are read afresh. The next step is `h`, or the one the
    /// stepper would have taken.
    pub fn restart<S: Hybrid<N>>(&mut self, sys: &S, s: f64, y: &[f64; N], h: Option<f64>) -> Result<(), IntegrationError> {
        check_finite(y)?;
        self.pending = None;
        self.s = s;
        self.y = *y;
        self.monitor = Monitor::new(sys, s, y, self.opts.event_samples, &mut self.stats);
        sys.rhs(s, y, &mut self.k[0]);
        self.stats.rhs_evals += 1;
        self.ctl.reset();
        if let Some(h) = h {
            self.h = h.min(self.opts.h_max);
        }
        Ok(())
    }

    pub fn s(&self) -> f64 {
        self.s
    }

    pub fn y(&self) -> &[f64; N] {
        &self.y
    }

    /// The work done since [`Stepper::new`].
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Integrates to `s_end` (the last step is cut to end there), reporting to `obs`;
    /// events of a [`Hybrid`] system are located on the dense output and applied in time
    /// order. `opts.max_steps` bounds the attempts of each call. The outcome's stats are
    /// the stepper's since it started.
    pub fn advance<S, O>(&mut self, sys: &mut S, s_end: f64, obs: &mut O) -> Result<Outcome<N>, IntegrationError>
    where
        S: Hybrid<N>,
        O: Observer<S, N>,
    {
        if let Some((s, y)) = self.pending.take() {
            self.restart(sys, s, &y, None)?;
        }
        if !(s_end > self.s) || !s_end.is_finite() {
            return Err(IntegrationError::EmptySpan { s0: self.s, s_end });
        }
        let mut y1 = [0.0; N];
        let mut yt = [0.0; N];
        let mut attempts = 0u64;
        loop {
            attempts += 1;
            if attempts > self.opts.max_steps {
                return Err(IntegrationError::TooManySteps { s: self.s, max_steps: self.opts.max_steps });
            }
            let last = self.s + 1.01 * self.h >= s_end;
            if last {
                self.h = s_end - self.s;
            }
            let (s, h) = (self.s, self.h);
            if h.abs() <= 10.0 * f64::EPSILON * s.abs().max(1.0) {
                return Err(IntegrationError::StepSizeTooSmall { s, h });
            }
            let err = attempt(sys, s, &self.y, h, &mut self.k, &mut y1, &mut yt, &self.opts);
            self.stats.rhs_evals += 6;
            let h_next = match self.ctl.judge(h, err) {
                Verdict::Reject { h_next } => {
                    self.stats.rejected += 1;
                    self.h = h_next;
                    continue;
                }
                Verdict::Accept { h_next } => h_next.min(self.opts.h_max),
            };
            self.stats.accepted += 1;
            self.dense.build(s, h, &self.y, &y1, &self.k);
            let s1 = if last { s_end } else { s + h };
            match self.events(sys, obs, s1, &y1, h_next, s_end) {
                AfterEvents::Stop(out) => return Ok(out),
                AfterEvents::Restarted => continue,
                AfterEvents::Kept => {}
            }
            if let Some(stop) = self.accept(sys, obs, s1, &y1, h_next, last || s1 >= s_end) {
                return Ok(stop);
            }
        }
    }

    /// Handles the events of the accepted step ending at (s1, y1), in time order. An event
    /// that changes the right-hand side restarts the integration at its point (the stepper
    /// then stands there); one that does not leaves the step as it is and the rest of it is
    /// scanned.
    fn events<S, O>(&mut self, sys: &mut S, obs: &mut O, s1: f64, y1: &[f64; N], h_next: f64, s_end: f64) -> AfterEvents<N>
    where
        S: Hybrid<N>,
        O: Observer<S, N>,
    {
        let mut yt = [0.0; N];
        let mut found = self.monitor.scan(sys, &self.dense, s1, y1, &mut self.stats);
        while let Some(ev) = found {
            let se = ev.s;
            self.dense.eval(se, &mut yt);
            let c1 = obs.step(sys, &self.dense, se, &yt, true);
            let restart = sys.apply(se, &yt, ev.crossings());
            self.stats.events += 1;
            let c2 = obs.event(sys, se, &yt, ev.crossings());
            self.monitor.restart(sys, se, &yt, &mut self.stats);
            let stop = c1 == Control::Stop || c2 == Control::Stop;
            if restart {
                self.s = se;
                self.y = yt;
                flush_subnormals(&mut self.y);
                sys.rhs(self.s, &self.y, &mut self.k[0]);
                self.stats.rhs_evals += 1;
                self.ctl.reset();
                self.h = h_next;
            }
            if stop {
                if !restart {
                    let mut at = yt;
                    flush_subnormals(&mut at);
                    self.pending = Some((se, at));
                    self.h = h_next;
                }
                return AfterEvents::Stop(Outcome { s: se, y: yt, stats: self.stats, stop: StopReason::Observer });
            }
            if restart {
                if self.s >= s_end {
                    return AfterEvents::Stop(Outcome { s: self.s, y: self.y, stats: self.stats, stop: StopReason::SpanEnd });
                }
                return AfterEvents::Restarted;
            }
            // The RHS is the same function on both sides of the event: the step (its end
            // state, its FSAL stage) is the new mode's step too. Scan the rest.
            self.stats.steps_kept += 1;
            found = self.monitor.scan(sys, &self.dense, s1, y1, &mut self.stats);
        }
        AfterEvents::Kept
    }

    /// Moves to the end (s1, y1) of an accepted step that no event cut. Returns the
    /// outcome if the observer stopped or the span ended (`end`).
    fn accept<S, O>(&mut self, sys: &mut S, obs: &mut O, s1: f64, y1: &[f64; N], h_next: f64, end: bool) -> Option<Outcome<N>>
    where
        S: Hybrid<N>,
        O: Observer<S, N>,
    {
        let c = obs.step(sys, &self.dense, s1, y1, false);
        let prev = self.y;
        self.y = *y1;
        flush_subnormals(&mut self.y);
        let s_prev = self.s;
        self.s = s1;
        self.k[0] = self.k[6];
        if sys.after_step(s_prev, &prev, self.s, &self.y) {
            sys.rhs(self.s, &self.y, &mut self.k[0]);
            self.stats.rhs_evals += 1;
            self.monitor.restart(sys, self.s, &self.y, &mut self.stats);
        }
        self.h = h_next;
        let stop = match (c, end) {
            (Control::Stop, _) => StopReason::Observer,
            (_, true) => StopReason::SpanEnd,
            _ => return None,
        };
        Some(Outcome { s: self.s, y: self.y, stats: self.stats, stop })
    }
}
