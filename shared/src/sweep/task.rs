//! Executing a task: each run is integrated (continuing from the previous run's final
//! state where the plan says so), watched by [`RunObserver`] after its transient, and
//! classified. Pure: the same task gives bit-identical results on any host and thread
//! count (only `wall_s` measures the machine).

use std::time::Instant;

pub use crate::analysis::classify::Class;
use crate::analysis::classify::{classify, envelope_shrinking};
use crate::analysis::library::Matcher;
use crate::analysis::lyapunov::largest_lyapunov;
pub use crate::analysis::outcome::{EarlyStop, RunResult, RunStatus, TaskResult};
use crate::analysis::section::{Section, SectionRecorder};
use crate::analysis::stability::linearise;
use crate::model::{Aeroelastic, Guard, Motion, Switching};
use crate::ode::{Control, Crossing, Dense, IntegrationError, Observer, Stats};
use crate::run::{RunError, TrajectorySpec, trajectory};

use super::plan::{PlannedRun, Task};
use super::start::run_start;

/// Watches one run after its transient (and, with the early exit, from its start).
struct RunObserver<'a> {
    s_from: f64,
    /// Crossings come from the located events (exact) when the run locates them; the plain
    /// formulation counts sign changes between step ends.
    located: bool,
    maxima: SectionRecorder<16>,
    minima: SectionRecorder<16>,
    section: Option<SectionRecorder<16>>,
    stop_after: Option<u64>,
    alpha_bound: f64,
    diverged: Option<String>,
    cn1: f64,
    last: Option<[f64; 16]>,
    x9: u64,
    x10: u64,
    a_min: f64,
    a_max: f64,
    events: Option<Vec<(f64, u8, bool)>>,
    trajectory: Option<Vec<(f64, [f64; 16])>>,
    /// The early exit: the known attractors, and how many points of the classification
    /// section (recorded from s = 0 while the early exit watches) it has seen.
    early: Option<(usize, Matcher<'a>)>,
    stopped: Option<EarlyStop>,
}

/// The points recorded after `s_from` (a recorder watching for the early exit keeps those
/// before too; points come in s order).
fn after(points: &[(f64, [f64; 16])], s_from: f64) -> &[(f64, [f64; 16])] {
    &points[points.partition_point(|p| p.0 <= s_from)..]
}

impl RunObserver<'_> {
    /// The recorder of the classification section: the configured section, or the α
    /// maxima.
    fn classified(&self) -> &SectionRecorder<16> {
        self.section.as_ref().unwrap_or(&self.maxima)
    }

    /// Section points after the transient.
    fn recorded(&self) -> &[(f64, [f64; 16])] {
        after(&self.classified().points, self.s_from)
    }

    /// α maxima after the transient.
    fn maxima(&self) -> &[(f64, [f64; 16])] {
        after(&self.maxima.points, self.s_from)
    }

    fn section_points(&self) -> u64 {
        self.recorded().len() as u64
    }

    /// Feeds the crossings and the new section points to the matcher: true when the run
    /// is now known to be on an attractor of the library.
    fn early_exit(&mut self, x9: bool, x10: bool) -> bool {
        let Some((seen, m)) = &mut self.early else { return false };
        m.crossed(x9, x10);
        // (`classified()` by field: `self.early` is borrowed.)
        let points = &self.section.as_ref().unwrap_or(&self.maxima).points;
        for (s, p) in &points[*seen..] {
            *seen += 1;
            if let Some(stop) = m.point(*s, p) {
                self.stopped = Some(stop);
                return true;
            }
        }
        false
    }

    fn watch(&mut self, s: f64, y: &[f64; 16]) -> Control {
        if !y[12].is_finite() || y[12].abs() > self.alpha_bound {
            self.diverged =
                Some(format!("|alpha| = {:.3} rad exceeds the bound {} at s = {s:.3}", y[12].abs(), self.alpha_bound));
            return Control::Stop;
        }
        // Crossings of the plain formulation: sign changes between step ends.
        let (mut x9, mut x10) = (0, 0);
        if let (Some(l), false) = (&self.last, self.located) {
            let c = self.cn1;
            let flip = |a: f64, b: f64| (a >= 0.0) != (b >= 0.0);
            x9 = flip(l[8] - c, y[8] - c) as u64 + flip(l[8] + c, y[8] + c) as u64;
            x10 = flip(l[9] - 0.7, y[9] - 0.7) as u64;
        }
        self.last = Some(*y);
        if self.early_exit(x9 > 0, x10 > 0) {
            return Control::Stop;
        }
        if s <= self.s_from {
            return Control::Continue;
        }
        self.x9 += x9;
        self.x10 += x10;
        self.a_min = self.a_min.min(y[12]);
        self.a_max = self.a_max.max(y[12]);
        if let Some(t) = &mut self.trajectory {
            t.push((s, *y));
        }
        match self.stop_after {
            Some(n) if self.section_points() >= n => Control::Stop,
            _ => Control::Continue,
        }
    }
}

impl Observer<Aeroelastic, 16> for RunObserver<'_> {
    fn step(&mut self, sys: &Aeroelastic, dense: &Dense<16>, s: f64, y: &[f64; 16], cut: bool) -> Control {
        self.maxima.step(sys, dense, s, y, cut);
        self.minima.step(sys, dense, s, y, cut);
        if let Some(sec) = &mut self.section {
            sec.step(sys, dense, s, y, cut);
        }
        self.watch(s, y)
    }

    fn event(&mut self, sys: &Aeroelastic, s: f64, y: &[f64; 16], crossings: &[Crossing]) -> Control {
        Observer::<Aeroelastic, 16>::event(&mut self.maxima, sys, s, y, crossings);
        Observer::<Aeroelastic, 16>::event(&mut self.minima, sys, s, y, crossings);
        if let Some(sec) = &mut self.section {
            Observer::<Aeroelastic, 16>::event(sec, sys, s, y, crossings);
        }
        if let Some((_, m)) = &mut self.early {
            let on = |g: &[Guard]| crossings.iter().any(|c| g.contains(&Guard::from_index(c.guard)));
            m.crossed(on(&[Guard::X9Upper, Guard::X9Lower]), on(&[Guard::X10]));
        }
        if s > self.s_from {
            for c in crossings {
                match Guard::from_index(c.guard) {
                    Guard::X9Upper | Guard::X9Lower => self.x9 += 1,
                    Guard::X10 => self.x10 += 1,
                    _ => {}
                }
            }
            if let Some(ev) = &mut self.events {
                ev.extend(crossings.iter().map(|c| (c.s, c.guard as u8, c.rising)));
            }
        }
        Control::Continue
    }
}

/// The status of a run whose step size collapsed at `s`, from the last accepted state.
///
/// The dynamics diverge when the state leaves every bound: the observer stops such a run
/// itself as soon as |α| passes `alpha_bound` or α is not finite. A step collapse reached
/// with a finite state (|α| within the bound, since the run was not stopped) is a failure
/// of the integration — a tolerance it cannot meet, a stiff spot — and is reported as
/// `failed`; only a collapse at a non-finite state is `diverged`.
fn collapse_status(last: Option<&[f64; 16]>, h: f64, s: f64) -> RunStatus {
    let why = format!("step size {h:e} too small at s = {s}");
    match last {
        Some(y) if y.iter().any(|v| !v.is_finite()) => RunStatus::Diverged(why),
        _ => RunStatus::Failed(why),
    }
}

/// The text of a caught panic of [`execute`] (a bug in the model code: results are never
/// partial), for the failure report of a local thread or a worker.
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}

/// Executes every run of `task` in order.
pub fn execute(task: &Task) -> TaskResult {
    let mut runs: Vec<RunResult> = Vec::with_capacity(task.runs.len());
    for r in &task.runs {
        let prev = runs.last().filter(|p| p.status == RunStatus::Ok).map(|p| (p.final_state, p.final_tau_v));
        runs.push(execute_run(task, r, prev));
    }
    TaskResult { id: task.id, runs }
}

fn execute_run(task: &Task, r: &PlannedRun, prev: Option<([f64; 16], Option<f64>)>) -> RunResult {
    let t0 = Instant::now();
    let (start, tau_v0, continued) = run_start(&r.start, task.run.aero, prev);
    let model = r.model(&task.model);
    let spec = TrajectorySpec {
        mach: r.mach,
        model,
        motion: Motion::Free,
        start,
        tau_v0,
        span: r.transient + r.record,
        settings: r.settings.clone(),
    };
    let cn1 = crate::model::table1::Table1Row::at_mach(r.mach).map(|t| t.c_n1).unwrap_or(f64::NAN);
    let matcher = task
        .library
        .as_ref()
        .zip(task.classify.early_exit)
        .map(|(lib, e)| Matcher::new(lib, r.mach, e.tolerance, e.matches, e.nonperiodic))
        .filter(|m| !m.is_empty());
    // The early exit watches the classification section from s = 0: its recorder keeps the
    // points before the transient too (they are left out of the record below).
    let from = |classifies: bool| if classifies && matcher.is_some() { f64::NEG_INFINITY } else { r.transient };
    let custom = task.section != Section::ALPHA_MAXIMA;
    let mut obs = RunObserver {
        s_from: r.transient,
        located: r.settings.switching == Switching::Events,
        maxima: SectionRecorder::new(Section::ALPHA_MAXIMA, from(!custom)),
        minima: SectionRecorder::new(Section { rising: true, ..Section::ALPHA_MAXIMA }, r.transient),
        section: custom.then(|| SectionRecorder::new(task.section, from(true))),
        stop_after: task.run.crossings,
        alpha_bound: task.run.alpha_bound,
        diverged: None,
        cn1,
        last: None,
        x9: 0,
        x10: 0,
        a_min: f64::INFINITY,
        a_max: f64::NEG_INFINITY,
        events: task.record_events.then(Vec::new),
        trajectory: r.trajectory.then(Vec::new),
        early: matcher.map(|m| (0, m)),
        stopped: None,
    };
    let result = trajectory(&spec, &mut obs);
    let (status, stats, s_end, y_end, sys) = match result {
        Ok((out, sys)) => (RunStatus::Ok, out.stats, out.s, out.y, Some(sys)),
        Err(RunError::Integration(IntegrationError::StepSizeTooSmall { s, h })) => {
            (collapse_status(obs.last.as_ref(), h, s), Stats::default(), s, [f64::NAN; 16], None)
        }
        Err(e) => (RunStatus::Failed(e.to_string()), Stats::default(), 0.0, [f64::NAN; 16], None),
    };
    let status = match (status, &obs.diverged) {
        (RunStatus::Ok, Some(why)) => RunStatus::Diverged(why.clone()),
        (s, _) => s,
    };
    let section: Vec<(f64, [f64; 16])> = obs.recorded().to_vec();
    let kept = |mut v: Vec<(f64, [f64; 16])>| {
        if let Some(n) = task.section_keep {
            v.drain(..v.len().saturating_sub(n));
        }
        v
    };
    // The α range over the record: step ends and the located extrema (between step ends).
    let a_max = obs.maxima().iter().map(|p| p.1[12]).fold(obs.a_max, f64::max);
    let a_min = obs.minima.points.iter().map(|p| p.1[12]).fold(obs.a_min, f64::min);
    let range = if a_max >= a_min { a_max - a_min } else { 0.0 };
    let cfg = &task.classify;
    let known = obs.stopped.and_then(|e| task.library.as_ref()?.attractors.iter().find(|k| k.id == e.attractor));
    let (class, period_s) = match &status {
        RunStatus::Ok if known.is_some() => known.map(|k| (k.class, k.period_s)).expect("known"),
        RunStatus::Ok => {
            let c = classify(&section, range, cfg.max_period, cfg.tolerance, cfg.fixed_point_amplitude);
            (c.class, c.period_s)
        }
        RunStatus::Diverged(_) => (Class::Diverged, None),
        RunStatus::Failed(_) => (Class::Failed, None),
    };
    // A fixed point must be an attractor: an unstable one that the run has not left yet
    // (the growth time 1/σ can exceed the span near the Hopf point) is unconverged.
    let linear_margin = linearise(r.mach, &model).ok().map(|l| l.max_real_part);
    // A run still shrinking toward a stable fixed point has not reached its attractor:
    // it is unconverged, not nonperiodic (see `envelope_shrinking`).
    let alpha_of = |p: &[(f64, [f64; 16])]| p.iter().map(|(s, y)| (*s, y[12])).collect::<Vec<_>>();
    let decaying = || envelope_shrinking(&alpha_of(obs.maxima()), &alpha_of(&obs.minima.points), 0.5 * (r.transient + s_end));
    // (A run stopped early has the library attractor's class, which passed these checks
    // in its discovery run; its own short record says nothing more.)
    let class = match (class, linear_margin) {
        _ if known.is_some() => class,
        (Class::FixedPoint, Some(m)) if m > 0.0 => Class::Unconverged,
        (Class::Nonperiodic, Some(m)) if m < 0.0 && decaying() => Class::Unconverged,
        (c, _) => c,
    };
    let mut lyapunov = None;
    let mut lyapunov_stats = Stats::default();
    if let (Some(ly), RunStatus::Ok, Some(sys), None) = (cfg.lyapunov, &status, &sys, known) {
        // The pair is integrated well below its separation d0, so that integration error
        // does not pass for divergence of nearby trajectories.
        let mut ls = r.settings.clone();
        ls.rtol = ls.rtol.min(1e-10);
        ls.atol = ls.atol.min(1e-10);
        let opts = ls.options();
        lyapunov = largest_lyapunov(sys, s_end, &y_end, ly.span, ly.interval, ly.d0, &opts, &mut lyapunov_stats).ok();
    }
    let final_tau_v = sys.as_ref().map(|s| s.tau_v(s_end)).filter(|t| t.is_finite());
    let (alpha_min, alpha_max) = match known {
        Some(k) => (k.alpha_min, k.alpha_max),
        None if range > 0.0 => (a_min, a_max),
        None => (y_end[12], y_end[12]),
    };
    RunResult {
        run_id: r.run_id,
        continued,
        status,
        class,
        period_s,
        alpha_min,
        alpha_max,
        maxima: obs.maxima().iter().map(|(s, y)| (*s, y[12])).collect(),
        section: kept(section),
        x9_crossings: obs.x9,
        x10_crossings: obs.x10,
        lyapunov,
        lyapunov_rhs_evals: lyapunov_stats.rhs_evals,
        linear_margin,
        stats,
        wall_s: t0.elapsed().as_secs_f64(),
        s_end,
        final_state: y_end,
        final_tau_v,
        events: obs.events.unwrap_or_default(),
        trajectory: obs.trajectory.unwrap_or_default(),
        early: obs.stopped.filter(|_| known.is_some()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::{Plan, SweepSpec};

    fn run_with(toml: &str, h_max: f64) -> RunResult {
        let mut plan = Plan::new(&SweepSpec::parse(toml, "t.toml").unwrap());
        plan.tasks[0].runs[0].settings.h_max = h_max;
        execute(&plan.tasks[0]).runs.remove(0)
    }

    #[test]
    fn a_step_collapse_at_a_bounded_state_is_a_failure_not_a_divergence() {
        // A step limit below what the time s = 0 can resolve: the integration cannot
        // advance, while the state stays finite and bounded.
        let r = run_with("[run]\ntransient = 10.0\nrecord = 10.0\n[bifurcation]\nmach_values = [0.31]\n", 1e-18);
        assert!(matches!(&r.status, RunStatus::Failed(m) if m.contains("too small")), "{:?}", r.status);
        assert_eq!(r.class, Class::Failed);
        assert!(r.final_state.iter().all(|v| v.is_nan()), "no final state");
        // A state that leaves the α bound is a divergence, found by the observer.
        let r = run_with(
            "[run]\ntransient = 10.0\nrecord = 200.0\nalpha_bound = 0.02\n[bifurcation]\nmach_values = [0.32]\nseeds = [{ alpha0 = 0.3 }]\n",
            f64::INFINITY,
        );
        assert!(matches!(&r.status, RunStatus::Diverged(m) if m.contains("exceeds the bound")), "{:?}", r.status);
        assert_eq!(r.class, Class::Diverged);
        assert_eq!(
            collapse_status(Some(&[f64::INFINITY; 16]), 1e-300, 3.0),
            RunStatus::Diverged("step size 1e-300 too small at s = 3".into())
        );
    }

    #[test]
    fn a_decaying_oscillation_below_the_hopf_point_is_never_nonperiodic() {
        // M = 0.30: the fixed point is stable (linear margin < 0) and the motion decays to
        // it slowly; short records see only a few irregular-looking returns of the decay.
        for record in [200.0, 250.0, 300.0, 400.0, 1000.0] {
            let toml = format!("[run]\ntransient = 0.0\nrecord = {record}\n[bifurcation]\nmach_values = [0.30]\n");
            let r = run_with(&toml, f64::INFINITY);
            assert!(r.linear_margin.unwrap() < 0.0);
            assert!(matches!(r.class, Class::Unconverged | Class::FixedPoint), "record {record}: {:?}", r.class);
        }
        // The nonperiodic attractor at M = 0.3245 (fig5-ours) stays nonperiodic.
        let toml = "[run]\ntransient = 1000.0\nrecord = 3000.0\n[bifurcation]\nmach_values = [0.3245]\nseeds = [{ alpha0 = 0.3, xi0 = 0.1 }]\n";
        assert_eq!(run_with(toml, f64::INFINITY).class, Class::Nonperiodic);
    }
}
