//! The resumable stepper against the one-shot integration and analytic facts on y'' = −y:
//! going on from where it stopped keeps its accuracy and spends no first-step estimate, a
//! restart is a fresh integration from the same point, and a stop at an event the step
//! went on through resumes from the event.

use lbsweep::ode::{Control, Crossing, Direction, Hybrid, Observer, Options, Stepper, System, integrate};

use lbsweep_tests::Oscillator;

/// The oscillator with a guard whose crossing leaves the right-hand side as it is (`apply`
/// false, as a Poincaré section's): the step goes on through it.
struct Section(Oscillator);

impl System<2> for Section {
    fn rhs(&self, s: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        self.0.rhs(s, y, dy)
    }
}

impl Hybrid<2> for Section {
    fn guard_count(&self) -> usize {
        1
    }
    fn guards(&self, s: f64, y: &[f64; 2], out: &mut [f64]) {
        self.0.guards(s, y, out)
    }
    fn armed(&self, _k: usize) -> Direction {
        Direction::Either
    }
    fn apply(&mut self, _s: f64, _y: &[f64; 2], _c: &[Crossing]) -> bool {
        false
    }
}

fn error_at(s: f64, y: &[f64; 2]) -> f64 {
    (y[0] - s.sin()).abs().max((y[1] - s.cos()).abs())
}

const TOL: f64 = 1e-9;

/// Stops at the first crossing of the guard after it is armed.
struct StopAtEvent(Vec<f64>);
impl<S> Observer<S, 2> for StopAtEvent {
    fn event(&mut self, _: &S, s: f64, _: &[f64; 2], _: &[Crossing]) -> Control {
        self.0.push(s);
        Control::Stop
    }
}

#[test]
fn advancing_in_legs_is_as_accurate_as_one_integration_and_estimates_the_first_step_once() {
    let mut sys = Oscillator { level: 10.0 }; // never crossed
    let whole = integrate(&mut sys, 0.0, &[0.0, 1.0], 40.0, &Options::new(TOL, TOL), &mut ()).unwrap();
    let mut st = Stepper::new(&sys, 0.0, &[0.0, 1.0], Options::new(TOL, TOL)).unwrap();
    let mut legs = Vec::new();
    for k in 1..=8 {
        let out = st.advance(&mut sys, 5.0 * k as f64, &mut ()).unwrap();
        assert_eq!(out.s, 5.0 * k as f64, "each leg ends exactly at its end");
        assert!(error_at(out.s, &out.y) < 100.0 * TOL, "leg {k}: error {:e}", error_at(out.s, &out.y));
        legs.push(out);
    }
    let end = legs.last().unwrap();
    assert!(
        error_at(40.0, &end.y) < 3.0 * error_at(40.0, &whole.y).max(TOL),
        "legs {:e}, whole {:e}",
        error_at(40.0, &end.y),
        error_at(40.0, &whole.y)
    );
    // Eight one-shot integrations would each pay HINIT (one RHS) and a first stage (one
    // RHS); the stepper pays them once and cuts at most one step per leg.
    let mut fresh = 0;
    let mut y = [0.0, 1.0];
    for k in 0..8 {
        let o = integrate(&mut sys, 5.0 * k as f64, &y, 5.0 * (k + 1) as f64, &Options::new(TOL, TOL), &mut ()).unwrap();
        fresh += o.stats.rhs_evals;
        y = o.y;
    }
    assert!(end.stats.rhs_evals < fresh, "stepper {} RHS, fresh legs {fresh}", end.stats.rhs_evals);
    assert!(
        end.stats.rhs_evals <= whole.stats.rhs_evals + 8 * 6,
        "stepper {} RHS, one integration {}",
        end.stats.rhs_evals,
        whole.stats.rhs_evals
    );
}

#[test]
fn a_restart_is_a_fresh_integration_from_the_same_point() {
    let mut sys = Oscillator { level: 10.0 };
    let mut st = Stepper::new(&sys, 0.0, &[0.0, 1.0], Options::new(TOL, TOL)).unwrap();
    st.advance(&mut sys, 3.0, &mut ()).unwrap();
    // A changed state (as a renormalisation or a saltation leaves it), first step 0.05.
    let z = [0.4, -0.7];
    st.restart(&sys, 3.0, &z, Some(0.05)).unwrap();
    let before = st.stats();
    let resumed = st.advance(&mut sys, 9.0, &mut ()).unwrap();
    let mut o = Options::new(TOL, TOL);
    o.h_initial = Some(0.05);
    let fresh = integrate(&mut sys, 3.0, &z, 9.0, &o, &mut ()).unwrap();
    assert_eq!(resumed.y, fresh.y, "the same steps from the same point give the same bits");
    assert_eq!(resumed.stats.accepted - before.accepted, fresh.stats.accepted);
    assert_eq!(resumed.stats.rejected - before.rejected, fresh.stats.rejected);
    // restart() evaluated the first stage (counted in `before`), as integrate does.
    assert_eq!(resumed.stats.rhs_evals - before.rhs_evals + 1, fresh.stats.rhs_evals);
}

#[test]
fn a_stop_at_an_event_resumes_from_the_event_and_finds_the_next_one() {
    stops_at_every_crossing(&mut Oscillator { level: 0.5 });
}

#[test]
fn a_stop_inside_a_step_that_goes_on_resumes_from_the_event() {
    stops_at_every_crossing(&mut Section(Oscillator { level: 0.5 }));
}

/// sin s = 0.5 at s = π/6, 5π/6, 13π/6, 17π/6: four stops at the crossings, then the end.
fn stops_at_every_crossing<S: Hybrid<2>>(sys: &mut S) {
    let mut st = Stepper::new(sys, 0.0, &[0.0, 1.0], Options::new(TOL, TOL)).unwrap();
    let mut obs = StopAtEvent(Vec::new());
    let mut stops = Vec::new();
    for _ in 0..4 {
        let out = st.advance(sys, 20.0, &mut obs).unwrap();
        assert!(error_at(out.s, &out.y) < 100.0 * TOL);
        stops.push(out.s);
    }
    let pi = std::f64::consts::PI;
    let expected = [pi / 6.0, 5.0 * pi / 6.0, 13.0 * pi / 6.0, 17.0 * pi / 6.0];
    for (s, e) in stops.iter().zip(expected) {
        assert!((s - e).abs() < 1e-8, "stopped at {s}, the crossing is at {e} ({stops:?})");
    }
    let end = st.advance(sys, 20.0, &mut ()).unwrap();
    assert_eq!(end.s, 20.0);
    assert!(error_at(20.0, &end.y) < 100.0 * TOL, "error {:e} at the end", error_at(20.0, &end.y));
}

#[test]
fn advancing_to_where_it_stands_is_refused() {
    let mut sys = Oscillator { level: 10.0 };
    let mut st = Stepper::new(&sys, 0.0, &[0.0, 1.0], Options::new(TOL, TOL)).unwrap();
    st.advance(&mut sys, 2.0, &mut ()).unwrap();
    assert!(st.advance(&mut sys, 2.0, &mut ()).is_err());
    assert!(st.restart(&sys, 2.0, &[f64::NAN, 0.0], None).is_err(), "a non-finite state is refused");
}
