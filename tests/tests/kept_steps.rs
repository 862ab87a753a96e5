//! Events that leave the right-hand side unchanged keep the step (no restart, no FSAL
//! refresh): the physics is that of restarting at every event — the same event sequence,
//! the same Poincaré/maxima points and end state to the integration tolerance — at fewer
//! RHS evaluations. The comparison system restarts at every event, as the driver did
//! before (a wrapper whose `apply` always reports a change).

use lbsweep::analysis::section::{Section, SectionRecorder};
use lbsweep::model::Aeroelastic;
use lbsweep::ode::{Control, Crossing, Dense, Direction, Hybrid, Observer, Outcome, System, integrate};
use lbsweep::run::{Settings, TrajectorySpec};
use lbsweep_tests::max_diff;

/// The model, restarting at every event.
struct AlwaysRestart(Aeroelastic);

impl System<16> for AlwaysRestart {
    fn rhs(&self, s: f64, y: &[f64; 16], dy: &mut [f64; 16]) {
        self.0.rhs(s, y, dy);
    }
}

impl Hybrid<16> for AlwaysRestart {
    fn guard_count(&self) -> usize {
        self.0.guard_count()
    }
    fn guards(&self, s: f64, y: &[f64; 16], out: &mut [f64]) {
        self.0.guards(s, y, out);
    }
    fn guard(&self, k: usize, s: f64, y: &[f64; 16]) -> f64 {
        self.0.guard(k, s, y)
    }
    fn armed(&self, k: usize) -> Direction {
        self.0.armed(k)
    }
    fn apply(&mut self, s: f64, y: &[f64; 16], crossings: &[Crossing]) -> bool {
        self.0.apply(s, y, crossings);
        true
    }
}

/// Events (s, guard, rising) and the maxima of α.
struct Log {
    events: Vec<(f64, usize, bool)>,
    maxima: SectionRecorder<16>,
}

impl<S> Observer<S, 16> for Log {
    fn step(&mut self, sys: &S, dense: &Dense<16>, s: f64, y: &[f64; 16], cut: bool) -> Control {
        self.maxima.step(sys, dense, s, y, cut)
    }
    fn event(&mut self, sys: &S, s: f64, y: &[f64; 16], c: &[Crossing]) -> Control {
        self.events.extend(c.iter().map(|c| (c.s, c.guard, c.rising)));
        Observer::<S, 16>::event(&mut self.maxima, sys, s, y, c)
    }
}

fn run<S: Hybrid<16>>(mut sys: S, y0: &[f64; 16], spec: &TrajectorySpec) -> (Outcome<16>, Log) {
    let mut log = Log { events: Vec::new(), maxima: SectionRecorder::new(Section::ALPHA_MAXIMA, 0.0) };
    let out = integrate(&mut sys, 0.0, y0, spec.span, &spec.settings.options(), &mut log).unwrap();
    (out, log)
}

/// Largest difference of event times (same guards, same directions, asserted) and of
/// the α maxima between two logs.
fn log_diff(a: &Log, b: &Log, what: &str) -> f64 {
    assert_eq!(a.events.len(), b.events.len(), "{what}: crossings");
    let mut worst = 0.0f64;
    for (x, y) in a.events.iter().zip(&b.events) {
        assert_eq!((x.1, x.2), (y.1, y.2), "{what}: the same guard in the same direction at s = {}", x.0);
        worst = worst.max((x.0 - y.0).abs());
    }
    assert_eq!(a.maxima.points.len(), b.maxima.points.len(), "{what}: maxima of α");
    for (p, q) in a.maxima.points.iter().zip(&b.maxima.points) {
        worst = worst.max((p.0 - q.0).abs()).max((p.1[12] - q.1[12]).abs());
    }
    worst
}

#[test]
fn kept_steps_change_the_cost_not_the_physics() {
    // Stall cycles at M = 0.325 cross every surface (phase, x10 = 0.7, α, α', c_v', windows).
    let spec = |rtol| TrajectorySpec::free(0.325, 0.3, 0.1, 600.0, Settings::with(lbsweep::model::Switching::Events, rtol));
    let reference = spec(1e-13);
    let (sys, y0) = reference.build().unwrap();
    let (exact, r) = run(AlwaysRestart(sys), &y0, &reference);
    for rtol in [1e-8, 1e-10] {
        let spec = spec(rtol);
        let (sys, y0) = spec.build().unwrap();
        let (kept, a) = run(sys.clone(), &y0, &spec);
        let (always, b) = run(AlwaysRestart(sys), &y0, &spec);

        // The same event sequence; event times, maxima and end state differ by no more than
        // the integration error itself (measured against rtol 1e-13): the two integrations
        // take different steps, so they agree to the tolerance, not to rounding.
        assert_eq!(kept.stats.events, always.stats.events, "rtol {rtol:e}: event batches");
        let between = log_diff(&a, &b, "kept vs always");
        let error = log_diff(&b, &r, "always vs reference").max(log_diff(&a, &r, "kept vs reference"));
        assert!(between <= 2.0 * error, "rtol {rtol:e}: events/maxima differ by {between:e}, integration error {error:e}");
        let d = max_diff(&kept.y, &always.y);
        let e = max_diff(&always.y, &exact.y).max(max_diff(&kept.y, &exact.y));
        assert!(d <= 2.0 * e, "rtol {rtol:e}: end states differ by {d:e}, integration error {e:e}");

        // A third or more of the events switch nothing the RHS reads; each saved a restart.
        assert_eq!(always.stats.steps_kept, 0);
        assert!(kept.stats.steps_kept * 4 > kept.stats.events, "{:?}", kept.stats);
        assert!(kept.stats.rhs_evals < always.stats.rhs_evals, "{:?} vs {:?}", kept.stats, always.stats);
        assert!(kept.stats.accepted < always.stats.accepted, "{:?} vs {:?}", kept.stats, always.stats);
    }
}

#[test]
fn located_kinks_still_cut_the_step() {
    // A kink crossing changes no mode bit the RHS reads, but the step across it is of low
    // order: kinks are located to cut the step there, so they always restart.
    let mut spec = TrajectorySpec::free(0.325, 0.3, 0.1, 300.0, Settings::with(lbsweep::model::Switching::Events, 1e-8));
    spec.settings.locate_kinks = true;
    let (sys, y0) = spec.build().unwrap();
    let (kept, a) = run(sys.clone(), &y0, &spec);
    let (always, b) = run(AlwaysRestart(sys), &y0, &spec);
    let kinks = |l: &Log| l.events.iter().filter(|e| e.1 >= lbsweep::model::Guard::SWITCHING).count();
    assert!(kinks(&a) > 10, "{} kinks", kinks(&a));
    assert_eq!(a.events.len(), b.events.len());
    assert_eq!(kinks(&a), kinks(&b));
    // Kept steps never skip a kink: every kept batch is a switching-guard batch.
    assert!(kept.stats.steps_kept + kinks(&a) as u64 <= kept.stats.events);
    assert!(kept.stats.steps_kept > 0);
    assert_eq!(always.stats.steps_kept, 0);
    assert!(kept.stats.rhs_evals < always.stats.rhs_evals);
    assert!(log_diff(&a, &b, "kinks") < 1e-3);
}
