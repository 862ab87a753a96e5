//! Event location converges, and the plain formulation needs a much tighter tolerance for
//! the same accuracy (the paper's §5.1 claim), on a periodic orbit that crosses
//! x9 = ±C_N1 (our model's upper periodic branch at M = 0.323, cf. docs/model.md §8).
//!
//! The run starts on the attractor, so errors are not amplified by a chaotic transient.

use lbsweep::model::{Aeroelastic, Guard, Switching};
use lbsweep::ode::{Control, Crossing, Observer};
use lbsweep::run::{Settings, TrajectorySpec, TrajectoryStart, trajectory};
use lbsweep_tests::{max_diff, settle};

const MACH: f64 = 0.323;
const SPAN: f64 = 300.0;

fn on_attractor() -> TrajectoryStart {
    settle(&TrajectorySpec::free(MACH, 0.05, 0.0, 3000.0, Settings::with(Switching::Events, 1e-12)))
}

#[derive(Default)]
struct X9Crossings(usize);
impl Observer<Aeroelastic, 16> for X9Crossings {
    fn event(&mut self, _: &Aeroelastic, _: f64, _: &[f64; 16], c: &[Crossing]) -> Control {
        self.0 += c.iter().filter(|c| c.guard == Guard::X9Upper as usize || c.guard == Guard::X9Lower as usize).count();
        Control::Continue
    }
}

fn end(start: &TrajectoryStart, sw: Switching, rtol: f64) -> ([f64; 16], usize) {
    let mut spec = TrajectorySpec::free(MACH, 0.0, 0.0, SPAN, Settings::with(sw, rtol));
    spec.start = start.clone();
    let mut x9 = X9Crossings::default();
    let (out, _) = trajectory(&spec, &mut x9).unwrap();
    (out.y, x9.0)
}

#[test]
fn event_location_converges_and_plain_needs_tighter_tolerance() {
    let start = on_attractor();
    let (reference, crossings) = end(&start, Switching::Events, 1e-13);
    assert!(crossings >= 20, "the orbit crosses x9 = ±C_N1 ({crossings} crossings in {SPAN})");
    let tols = [1e-6, 1e-8, 1e-10, 1e-12];
    let ev: Vec<[f64; 16]> = tols.iter().map(|t| end(&start, Switching::Events, *t).0).collect();
    let plain: Vec<[f64; 16]> = tols.iter().map(|t| end(&start, Switching::FromState, *t).0).collect();
    let err = |y: &[f64; 16]| max_diff(y, &reference);
    let ev_err: Vec<f64> = ev.iter().map(err).collect();
    let plain_err: Vec<f64> = plain.iter().map(err).collect();
    let successive: Vec<f64> = ev.windows(2).map(|w| max_diff(&w[0], &w[1])).collect();
    let sci = |v: &[f64]| v.iter().map(|x| format!("{x:.2e}")).collect::<Vec<_>>().join(", ");
    let msg = format!(
        "rtol 1e-6/1e-8/1e-10/1e-12: events error [{}], successive differences [{}]; plain error [{}]",
        sci(&ev_err),
        sci(&successive),
        sci(&plain_err)
    );
    println!("{msg}");
    // Successive differences shrink as rtol falls.
    assert!(successive.windows(2).all(|w| w[1] < w[0]), "{msg}");
    // At rtol ≥ 1e-8 the step is held by the stability limit of the stiff x6 pole
    // (docs/model.md §7), so those runs are more accurate than their tolerance and the gain
    // from 1e-8 to 1e-10 is small; from 1e-10 to 1e-12 it is tolerance-driven again.
    assert!(ev_err[3] < 1e-2 * ev_err[0] && ev_err[3] < 1e-7, "{msg}");
    // The plain run at the same tolerance is much less accurate, and needs a tolerance at
    // least two orders tighter to match the event-located run at 1e-8.
    assert!(plain_err[1] > 10.0 * ev_err[1], "{msg}");
    let needed = tols.iter().zip(&plain_err).find(|(_, e)| **e <= ev_err[1]).map(|(t, _)| *t);
    assert!(needed.is_none_or(|t| t <= 1e-10), "plain matches events@1e-8 at rtol {needed:?}: {msg}");
}
