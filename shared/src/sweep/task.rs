//! Executing a task: each run is integrated (continuing from the previous run's final
//! state where the plan says so), watched by [`RunObserver`] after its transient, and
//! classified. Pure: the same task gives bit-identical results on any host and thread
//! count (only `wall_s` measures the machine).

use std::time::Instant;

pub use crate::analysis::classify::Class;
use crate::analysis::classify::{classify, envelope_shrinking};
use crate::analysis::library::Matcher;
use crate::analysis::lyapunov::{LYAPUNOV_TOLERANCES, largest_lyapunov};
use crate::analysis::margins::Extremes;
use crate::analysis::orbit::Orbit;
use crate::analysis::orbit::approach::approach;
pub use crate::analysis::outcome::{EarlyStop, RunResult, RunStatus, TaskResult};
use crate::analysis::section::{Section, SectionRecorder};
use crate::analysis::stability::linearise;
use crate::model::{Aeroelastic, Guard, Motion, Switching};
use crate::ode::{Control, Crossing, Dense, IntegrationError, Observer, Outcome, Stats, StopReason};
use crate::run::{RunError, Trajectory, TrajectorySpec};

use super::limits;
use super::plan::{PlannedRun, Task};
use super::spec::{ClassifyConfig, DEFAULT_EXTEND_RECORDS};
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
    /// Extremes of the surfaces' states over the record (the grazing margins).
    extremes: Extremes,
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

    /// The α range over the record: step ends and the located extrema (between step ends).
    fn alpha_extent(&self) -> (f64, f64) {
        let a_max = self.maxima().iter().map(|p| p.1[12]).fold(self.a_max, f64::max);
        let a_min = after(&self.minima.points, self.s_from).iter().map(|p| p.1[12]).fold(self.a_min, f64::min);
        (a_min, a_max)
    }

    /// An extension: what was recorded so far becomes transient, and the record starts
    /// again at `s` (the recorders keep their points; [`after`] leaves those before out).
    fn restart_record(&mut self, s: f64) {
        self.s_from = s;
        (self.x9, self.x10) = (0, 0);
        (self.a_min, self.a_max) = (f64::INFINITY, f64::NEG_INFINITY);
        if let Some(e) = &mut self.events {
            e.clear();
        }
        if let Some(t) = &mut self.trajectory {
            t.clear();
        }
        self.extremes = Extremes::default();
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
        if s > self.s_from {
            self.extremes.step(dense, s, y);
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

/// What a run's record says so far: its class and period, and whether a longer record
/// can still decide it.
struct Verdict {
    class: Class,
    period_s: Option<f64>,
    /// Undecided, and more record can decide it: the run is extended.
    extend: bool,
    /// The section point of the orbit the record is established to approach.
    orbit_point: Option<[f64; 16]>,
}

/// A verdict of period k ≥ 2, nonperiodic, or unconverged with no extension left, whose
/// record (its second half) is established to close in on a stable period-1 orbit
/// ([`approach`]): that orbit's, with its period, and no extension. A slow spiral
/// turning 120° a return is never a 3-cycle. (Only period 1 is tried: an approach to an
/// orbit of another divisor of k keeps the classifier's verdict.)
fn approached(v: Verdict, obs: &RunObserver, task: &Task, r: &PlannedRun, end: (&[f64; 16], Option<f64>)) -> Verdict {
    if !matches!(v.class, Class::Periodic(2..) | Class::Nonperiodic | Class::Unconverged) {
        return v;
    }
    let record = obs.recorded();
    let tail = &record[record.len() / 2..];
    match approach(&r.model(&task.model), r.mach, task.section, tail, end) {
        Some(a) => Verdict { class: Class::Periodic(1), period_s: Some(a.period_s), extend: false, orbit_point: Some(a.point) },
        None => v,
    }
}

/// Classifies the record of `obs` (from its start, `obs.s_from`, to `s_end`).
///
/// - [`classify`] decides from the section points and the α range; its `unconverged`
///   (too few returns, or an approach still under way) is extended;
/// - a fixed point must be an attractor: an unstable one that the run has not left yet
///   (the growth time 1/σ can exceed the span near the Hopf point) is unconverged, and
///   extended (the run leaves it, or the linear margin is wrong);
/// - a run still shrinking toward a stable fixed point (linear margin < 0) has not reached
///   its attractor: unconverged, not nonperiodic (see [`envelope_shrinking`]), and
///   extended (its α range over a later record falls below the fixed-point amplitude).
fn judge(obs: &RunObserver, cfg: &ClassifyConfig, linear_margin: Option<f64>, s_end: f64) -> Verdict {
    let (a_min, a_max) = obs.alpha_extent();
    let range = if a_max >= a_min { a_max - a_min } else { 0.0 };
    let c = classify(obs.recorded(), range, cfg.max_period, cfg.tolerance, cfg.fixed_point_amplitude);
    let alpha_of = |p: &[(f64, [f64; 16])]| p.iter().map(|(s, y)| (*s, y[12])).collect::<Vec<_>>();
    let minima = after(&obs.minima.points, obs.s_from);
    let decaying = || envelope_shrinking(&alpha_of(obs.maxima()), &alpha_of(minima), 0.5 * (obs.s_from + s_end));
    let undecided = |extend: bool| Verdict { class: Class::Unconverged, period_s: c.period_s, extend, orbit_point: None };
    match (c.class, linear_margin) {
        (Class::Unconverged, _) => undecided(true),
        (Class::FixedPoint, Some(m)) if m > 0.0 => undecided(true),
        (Class::Nonperiodic, Some(m)) if m < 0.0 && decaying() => undecided(true),
        (class, _) => Verdict { class, period_s: c.period_s, extend: false, orbit_point: None },
    }
}

/// How many records an undecided run may add to its own: `extend_max` in whole records
/// (rounded down), by default [`DEFAULT_EXTEND_RECORDS`], within what a run may keep in
/// memory ([`limits::record_problem`]: its recorders keep every point from the first
/// transient's end on).
fn extensions(cfg: &ClassifyConfig, record: f64, events: bool) -> u32 {
    let room = (limits::MAX_SAMPLES_PER_RUN / limits::samples_per_s(events) - record).max(0.0);
    let span = cfg.extend_max.unwrap_or(DEFAULT_EXTEND_RECORDS * record).min(room);
    // (A tolerance for the rounding of an extend_max given as a multiple of the record.)
    (span / record * (1.0 + 1e-12)).floor() as u32
}

/// Executes `task`: every run in order, or its unit of orbits.
pub fn execute(task: &Task) -> TaskResult {
    execute_with(task, &|_| {})
}

/// [`execute`], telling `on_orbit` of every periodic orbit computed (local mode's
/// progress; a task of runs computes none).
pub fn execute_with(task: &Task, on_orbit: &(dyn Fn(&Orbit) + Sync)) -> TaskResult {
    if let Some(unit) = &task.orbits {
        return TaskResult { id: task.id, runs: Vec::new(), branches: unit.run(on_orbit) };
    }
    let mut runs: Vec<RunResult> = Vec::with_capacity(task.runs.len());
    for r in &task.runs {
        let prev = runs.last().filter(|p| p.status == RunStatus::Ok).map(|p| (p.final_state, p.final_tau_v));
        runs.push(execute_run(task, r, prev));
    }
    TaskResult { id: task.id, runs, branches: Vec::new() }
}

/// Integrates a run: its transient and record, then, while it is undecided, a record more
/// at a time on the same stepper (what it recorded so far becomes part of its transient,
/// and it is judged on its new record) until it is decided or out of extensions (see
/// `judge`). Returns the end or the failure, the system at a successful end, and the last
/// verdict: a run that is not extended is judged once.
fn integrate_run(
    task: &Task,
    r: &PlannedRun,
    spec: &TrajectorySpec,
    obs: &mut RunObserver,
    linear_margin: Option<f64>,
) -> (Result<Outcome<16>, RunError>, Option<Aeroelastic>, Option<Verdict>) {
    let mut traj = match Trajectory::start(spec) {
        Ok(t) => t,
        Err(e) => return (Err(e), None, None),
    };
    let cfg = &task.classify;
    let mut extensions = extensions(cfg, r.record, task.record_events);
    let mut verdict = None;
    let mut end = traj.advance(spec.span, obs);
    while let Ok(out) = &end {
        if out.stop != StopReason::SpanEnd || obs.diverged.is_some() || obs.stopped.is_some() {
            break;
        }
        let v = judge(obs, cfg, linear_margin, out.s);
        // An undecided run is extended first; what is still undecided at the end may be an
        // approach too slow for its records.
        let at = (&out.y, Some(traj.sys.tau_v(out.s)).filter(|t| t.is_finite()));
        let v = if v.extend && extensions > 0 { v } else { approached(v, obs, task, r, at) };
        if !v.extend || extensions == 0 {
            verdict = Some(v);
            break;
        }
        extensions -= 1;
        let s = out.s;
        obs.restart_record(s);
        end = traj.advance(s + r.record, obs);
    }
    let sys = end.is_ok().then_some(traj.sys);
    (end, sys, verdict)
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
        .map(|(lib, e)| {
            Matcher::new(lib, r.mach, e.tolerance, e.matches, e.nonperiodic)
                .with_floor(task.classify.tolerance, task.classify.attractor_tolerance)
        })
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
        extremes: Extremes::default(),
    };
    let linear_margin = linearise(r.mach, &model).ok().map(|l| l.max_real_part);
    let (result, sys, verdict) = integrate_run(task, r, &spec, &mut obs, linear_margin);
    let cfg = &task.classify;
    let (status, stats, s_end, y_end) = match result {
        Ok(out) => (RunStatus::Ok, out.stats, out.s, out.y),
        Err(RunError::Integration(IntegrationError::StepSizeTooSmall { s, h })) => {
            (collapse_status(obs.last.as_ref(), h, s), Stats::default(), s, [f64::NAN; 16])
        }
        Err(e) => (RunStatus::Failed(e.to_string()), Stats::default(), 0.0, [f64::NAN; 16]),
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
    let (a_min, a_max) = obs.alpha_extent();
    let known = obs.stopped.and_then(|e| task.library.as_ref()?.attractors.iter().find(|k| k.id == e.attractor));
    // (A run stopped early has the library attractor's class, which passed every check of
    // `judge` in its discovery run; its own short record says nothing more.)
    let (class, period_s, orbit_point) = match &status {
        RunStatus::Ok => match known {
            Some(k) => (k.class, k.period_s, None),
            None => {
                let v = verdict.unwrap_or_else(|| judge(&obs, cfg, linear_margin, s_end));
                (v.class, v.period_s, v.orbit_point)
            }
        },
        RunStatus::Diverged(_) => (Class::Diverged, None, None),
        RunStatus::Failed(_) => (Class::Failed, None, None),
    };
    let mut lyapunov = None;
    let mut lyapunov_stats = Stats::default();
    if let (Some(ly), RunStatus::Ok, Some(sys), None) = (cfg.lyapunov, &status, &sys, known) {
        let mut ls = r.settings.clone();
        ls.tol = ls.tol.at_most(LYAPUNOV_TOLERANCES);
        let opts = ls.options();
        lyapunov = largest_lyapunov(sys, s_end, &y_end, ly.span, ly.interval, ly.d0, &opts, &mut lyapunov_stats).ok();
    }
    let final_tau_v = sys.as_ref().map(|s| s.tau_v(s_end)).filter(|t| t.is_finite());
    let (alpha_min, alpha_max) = match known {
        Some(k) => (k.alpha_min, k.alpha_max),
        None if a_max > a_min => (a_min, a_max),
        None => (y_end[12], y_end[12]),
    };
    let margins = obs.extremes.margins(cn1).filter(|_| status == RunStatus::Ok && known.is_none());
    RunResult {
        run_id: r.run_id,
        continued,
        record_from: obs.s_from,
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
        margins,
        stats,
        wall_s: t0.elapsed().as_secs_f64(),
        s_end,
        final_state: y_end,
        final_tau_v,
        events: obs.events.unwrap_or_default(),
        trajectory: obs.trajectory.unwrap_or_default(),
        early: obs.stopped.filter(|_| known.is_some()),
        orbit_point,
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
        // Undecided, it is extended by default: still decaying, or at the fixed point.
        for record in [200.0, 250.0, 300.0, 400.0, 1000.0] {
            for extend in [Some(0.0), None] {
                let toml = format!(
                    "[run]\ntransient = 0.0\nrecord = {record}\n[bifurcation]\nmach_values = [0.30]\n{}",
                    extend.map_or(String::new(), |e| format!("[classify]\nextend_max = {e:?}\n"))
                );
                let r = run_with(&toml, f64::INFINITY);
                assert!(r.linear_margin.unwrap() < 0.0);
                assert!(matches!(r.class, Class::Unconverged | Class::FixedPoint), "record {record}: {:?}", r.class);
                let extended = (r.record_from / record).round();
                assert_eq!(r.record_from, extended * record, "extended by whole records");
                assert_eq!(r.s_end, r.record_from + record);
                let most = if extend.is_some() { 0.0 } else { DEFAULT_EXTEND_RECORDS };
                assert!(extended <= most);
                assert!(r.class == Class::FixedPoint || extended == most, "an undecided run uses every extension");
            }
        }
        // The nonperiodic attractor at M = 0.3245 (fig5-ours) stays nonperiodic.
        let toml = "[run]\ntransient = 1000.0\nrecord = 3000.0\n[bifurcation]\nmach_values = [0.3245]\nseeds = [{ alpha0 = 0.3, xi0 = 0.1 }]\n";
        assert_eq!(run_with(toml, f64::INFINITY).class, Class::Nonperiodic);
    }

    #[test]
    fn the_grazing_margins_of_a_fixed_point_are_its_distances_to_the_surfaces() {
        // A run started exactly on the fixed point of M = 0.30 stays there: its margins
        // are the distances of x9, x10 and α at the fixed point to ±C_N1, 0.7 and 0.
        use crate::analysis::margins::margin;
        use crate::analysis::stability::equilibrium;
        use crate::model::{ModelOptions, Params};
        use crate::sweep::start::BaseState;
        let mut plan = Plan::new(
            &SweepSpec::parse("[run]\ntransient = 0.0\nrecord = 300.0\n[bifurcation]\nmach_values = [0.30]\n", "t.toml").unwrap(),
        );
        let p = Params::at_mach(0.30, &ModelOptions::default()).unwrap();
        let (_, y) = equilibrium(&p).unwrap();
        let base = BaseState { source: "explicit".into(), state: y, tau_v0: None, aero: None };
        plan.tasks[0].runs[0].start = crate::sweep::PlannedStart::Point {
            base: std::sync::Arc::new(base),
            axes: [crate::sweep::component::Component::ALPHA, crate::sweep::component::Component::XI],
            values: [y[12], y[14]],
        };
        let r = execute(&plan.tasks[0]).runs.remove(0);
        assert_eq!(r.class, Class::FixedPoint);
        let m = r.margins.expect("an ok run has margins");
        let cn1 = crate::model::table1::Table1Row::at_mach(0.30).unwrap().c_n1;
        let want = [margin(y[8], y[8], cn1), margin(y[8], y[8], -cn1), margin(y[9], y[9], 0.7), margin(y[12], y[12], 0.0)];
        for (k, (got, want)) in m.iter().zip(want).enumerate() {
            assert!(want > 0.0, "the fixed point crosses no surface");
            assert!((got - want).abs() < 1e-9, "surface {k}: {got} vs {want}");
        }
    }

    #[test]
    fn grazing_margins_find_the_extremes_between_step_ends() {
        // The upper cycle of M = 0.3228: its x9, x10 and α extremes from the dense output of
        // steps of ~0.3 agree with the step ends of a run held to steps of 0.005.
        let toml = "[run]\ntransient = 2000.0\nrecord = 200.0\n[bifurcation]\nmach_values = [0.3228]\nseeds = [{ alpha0 = 0.3, xi0 = 0.1 }]\n[classify]\nextend_max = 0.0\n";
        let coarse = run_with(toml, f64::INFINITY);
        let mut plan = Plan::new(&SweepSpec::parse(toml, "t.toml").unwrap());
        plan.tasks[0].runs[0].settings.h_max = 0.005;
        plan.tasks[0].runs[0].trajectory = true;
        let fine = execute(&plan.tasks[0]).runs.remove(0);
        assert_eq!((coarse.class, fine.class), (Class::Periodic(1), Class::Periodic(1)));
        let cn1 = crate::model::table1::Table1Row::at_mach(0.3228).unwrap().c_n1;
        let ext = |i: usize| {
            let v = fine.trajectory.iter().map(|p| p.1[i]);
            (v.clone().fold(f64::INFINITY, f64::min), v.fold(f64::NEG_INFINITY, f64::max))
        };
        let ((x9l, x9h), (x10l, x10h), (al, ah)) = (ext(8), ext(9), ext(12));
        use crate::analysis::margins::margin;
        let want = [margin(x9l, x9h, cn1), margin(x9l, x9h, -cn1), margin(x10l, x10h, 0.7), margin(al, ah, 0.0)];
        let got = coarse.margins.unwrap();
        for k in 0..4 {
            assert!((got[k] - want[k]).abs() < 2e-6, "surface {k}: {} vs {}", got[k], want[k]);
        }
        assert!(got[0] < 0.0 && got[3] < 0.0, "the cycle crosses x9 = C_N1 and alpha = 0: {got:?}");
    }
}
