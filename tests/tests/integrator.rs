//! The integrator against analytic facts on y'' = −y: tolerance proportionality of the
//! global error, the order of the dense output, exact event times, and the monitor's
//! interior samples finding a pair of roots inside one step.

use lbsweep::ode::{Control, Crossing, Dense, Hybrid, Observer, Options, System, integrate};

use lbsweep_tests::Oscillator;

/// A smooth oscillator with no guards.
struct Smooth;
impl System<2> for Smooth {
    fn rhs(&self, _s: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }
}
impl Hybrid<2> for Smooth {}

#[derive(Default)]
struct Events(Vec<Crossing>);
impl<S> Observer<S, 2> for Events {
    fn event(&mut self, _: &S, _: f64, _: &[f64; 2], c: &[Crossing]) -> Control {
        self.0.extend_from_slice(c);
        Control::Continue
    }
}

#[test]
fn global_error_is_proportional_to_tolerance() {
    let span = 20.0;
    let mut pts = Vec::new();
    for k in 4..=11 {
        let tol = 10f64.powi(-k);
        let out = integrate(&mut Smooth, 0.0, &[0.0, 1.0], span, &Options::new(tol, tol), &mut ()).unwrap();
        let err = (out.y[0] - span.sin()).abs().max((out.y[1] - span.cos()).abs());
        pts.push((tol.log10(), err.log10(), out.stats));
    }
    // Least-squares slope of log(error) against log(tol).
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    assert!((0.75..=1.2).contains(&slope), "error ∝ tol^{slope:.3}; expected ≈ 1 ({pts:?})");
    // Cost grows like tol^(-1/5) for a 5th-order method: 7 decades → ×(10^1.4 ≈ 25) ± slack.
    let ratio = pts.last().unwrap().2.rhs_evals as f64 / pts[0].2.rhs_evals as f64;
    assert!((8.0..=60.0).contains(&ratio), "RHS evals grew ×{ratio:.1} over 7 decades of tolerance");
}

/// The dense output of one step of size h at mid-step, against sin.
fn midpoint_error(h: f64) -> f64 {
    struct Grab(Option<Dense<2>>);
    impl<S> Observer<S, 2> for Grab {
        fn step(&mut self, _: &S, d: &Dense<2>, _: f64, _: &[f64; 2], _: bool) -> Control {
            self.0.get_or_insert_with(|| d.clone());
            Control::Stop
        }
    }
    let mut o = Options::new(0.1, 0.1);
    o.h_initial = Some(h);
    o.h_max = h;
    let mut g = Grab(None);
    integrate(&mut Smooth, 0.0, &[0.0, 1.0], 10.0, &o, &mut g).unwrap();
    let d = g.0.expect("one step");
    assert_eq!(d.h, h, "the first step was accepted at the requested size");
    (d.component(0, 0.5 * h) - (0.5 * h).sin()).abs()
}

#[test]
fn dense_output_is_fourth_order() {
    // Local interpolation error of a 4th-order continuous extension is O(h^5): halving h
    // divides it by about 32.
    let (e1, e2, e3) = (midpoint_error(0.4), midpoint_error(0.2), midpoint_error(0.1));
    let (r1, r2) = (e1 / e2, e2 / e3);
    assert!(
        (20.0..=45.0).contains(&r1) && (20.0..=45.0).contains(&r2),
        "ratios {r1:.1}, {r2:.1} (errors {e1:e}, {e2:e}, {e3:e})"
    );
}

#[test]
fn event_times_of_sin_equals_half_are_exact() {
    let mut sys = Oscillator { level: 0.5 };
    let mut ev = Events::default();
    let out = integrate(&mut sys, 0.0, &[0.0, 1.0], 20.0, &Options::new(1e-12, 1e-12), &mut ev).unwrap();
    let pi = std::f64::consts::PI;
    let exact: Vec<f64> = (0..4)
        .flat_map(|k| [pi / 6.0 + 2.0 * pi * k as f64, 5.0 * pi / 6.0 + 2.0 * pi * k as f64])
        .filter(|s| *s < 20.0)
        .collect();
    assert_eq!(ev.0.len(), exact.len(), "{:?}", ev.0);
    for (c, s) in ev.0.iter().zip(&exact) {
        assert!((c.s - s).abs() < 1e-10, "event at {} vs exact {s}: {:e}", c.s, c.s - s);
    }
    assert!(ev.0[0].rising && !ev.0[1].rising);
    assert_eq!(out.stats.events as usize, exact.len());
}

/// One step of 1.5 from s = 1: [1, 2.5] holds both roots of sin s = 0.9 (1.1198 and
/// 2.0218); sin − 0.9 is negative at both ends, so a sign check at the step ends alone
/// sees no change. (Loose tolerance and a long step: the roots are only as accurate as
/// the solution, ~1e-2.)
fn pair_in_one_step(samples: usize) -> Vec<Crossing> {
    let mut sys = Oscillator { level: 0.9 };
    let mut o = Options::new(0.1, 0.1);
    o.h_initial = Some(1.5);
    o.h_max = 1.5;
    o.event_samples = samples;
    let mut ev = Events::default();
    let y0 = [1f64.sin(), 1f64.cos()];
    integrate(&mut sys, 1.0, &y0, 2.5, &o, &mut ev).unwrap();
    ev.0
}

#[test]
fn two_roots_inside_one_step_are_both_found() {
    let found = pair_in_one_step(3);
    let roots = [0.9f64.asin(), std::f64::consts::PI - 0.9f64.asin()];
    assert_eq!(found.len(), 2, "{found:?}");
    for (c, r) in found.iter().zip(roots) {
        assert!((c.s - r).abs() < 1e-2, "{} vs {r}", c.s);
    }
    assert!(found[0].rising && !found[1].rising);
    // The step-end check alone misses both: the interior samples are what finds them.
    assert!(pair_in_one_step(1).is_empty());
}

#[test]
fn bad_options_are_errors() {
    for (rtol, atol) in [(0.0, 1e-8), (f64::NAN, 1e-8), (1e-8, -1.0), (1e-8, 0.0), (1e-18, 1e-8)] {
        let e = integrate(&mut Smooth, 0.0, &[0.0, 1.0], 1.0, &Options::new(rtol, atol), &mut ()).unwrap_err();
        assert!(e.to_string().contains("tol"), "{e}");
    }
    let e = integrate(&mut Smooth, 0.0, &[f64::NAN, 1.0], 1.0, &Options::new(1e-8, 1e-8), &mut ()).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
}

/// y0' = −0.01 y0 (a slowly decaying component, like x11 once the vortex feed stops),
/// y1' = 0.
struct Decay;
impl System<2> for Decay {
    fn rhs(&self, _s: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = -0.01 * y[0];
        dy[1] = 0.0;
    }
}
impl Hybrid<2> for Decay {}

#[test]
fn a_decaying_component_reaches_zero_not_a_stuck_subnormal() {
    // e^−1000 underflows. Steps of 1 move a subnormal y0 by 1 % of itself, below half its
    // ulp once y0 is a few dozen ulps: without the flush it stays there for ever, and every
    // operation on it is a slow floating-point assist.
    let opts = Options::new(1e-8, 1e-8).with_h_max(1.0);
    let out = integrate(&mut Decay, 0.0, &[1.0, 1.0], 100_000.0, &opts, &mut ()).unwrap();
    assert_eq!(out.y[0], 0.0, "{:e}", out.y[0]);
    assert_eq!(out.y[1], 1.0);
}
