//! The event rules [D8] and [D11] of docs/model.md, checked on located events: the vortex clock
//! resets exactly at upward |x9| crossings of C_N1, the window edges follow at exactly
//! T_vl and 2T_vl, a restart on a surface does not fire again, and a guard at zero at the
//! start takes its side from the flow.

use lbsweep::model::{Aeroelastic, Guard, Switching, Window};
use lbsweep::ode::{Control, Crossing, Observer};
use lbsweep::run::{Settings, TrajectorySpec, trajectory};

#[derive(Default)]
struct Log(Vec<(f64, Guard, bool, f64, Window)>);

impl Observer<Aeroelastic, 16> for Log {
    fn event(&mut self, sys: &Aeroelastic, s: f64, y: &[f64; 16], c: &[Crossing]) -> Control {
        for c in c {
            self.0.push((s, Guard::from_index(c.guard), c.rising, sys.tau_v(s), sys.mode_at(s, y).window));
        }
        Control::Continue
    }
}

fn events(spec: &TrajectorySpec) -> (Vec<(f64, Guard, bool, f64, Window)>, u64) {
    let mut log = Log::default();
    let (out, _) = trajectory(spec, &mut log).unwrap();
    (log.0, out.stats.events)
}

#[test]
fn vortex_clock_resets_at_upward_crossings_and_windows_follow_exactly() {
    let spec = TrajectorySpec::free(0.325, 0.3, 0.1, 800.0, Settings::with(Switching::Events, 1e-10));
    let t_vl = spec.build().unwrap().0.params.table.t_vl;
    let (log, _) = events(&spec);
    let mut sheds = 0;
    let mut last_shed = f64::NAN;
    for &(s, g, rising, tau, window) in &log {
        let shed = (g == Guard::X9Upper && rising) || (g == Guard::X9Lower && !rising);
        if shed {
            sheds += 1;
            last_shed = s;
            assert_eq!(tau, 0.0, "τ_v resets to 0 at the shedding event s = {s}");
            assert_eq!(window, Window::First);
        }
        if g == Guard::Clock {
            let edge = s - last_shed;
            let at_t_vl = (edge - t_vl).abs() < 1e-9;
            let at_2t_vl = (edge - 2.0 * t_vl).abs() < 1e-9;
            assert!(at_t_vl || at_2t_vl, "window edge at τ_v = {edge}, T_vl = {t_vl}");
            assert_eq!(window, if at_t_vl { Window::Second } else { Window::Past });
        }
        // A downward |x9| crossing (entering reattachment) does not touch the clock.
        if (g == Guard::X9Upper && !rising) || (g == Guard::X9Lower && rising) {
            assert!(tau > 0.0);
        }
    }
    assert!(sheds > 20, "{sheds} sheddings");
    // No guard fires twice at the same instant (restart on a surface does not re-fire).
    for w in log.windows(2) {
        assert!(!(w[0].1 == w[1].1 && (w[1].0 - w[0].0).abs() < 1e-9), "{:?} fired twice at s = {}", w[0].1, w[0].0);
    }
}

#[test]
fn a_start_exactly_on_a_window_edge_enters_the_next_window() {
    // Held in the vortex phase (α = 0.3 > α10 prescribed-free: a fixed attached start with
    // τ_v0 = T_vl exactly) the clock guard reads 0 at s = 0; it must neither fire at once
    // nor stick: the next edge is 2T_vl, reached at s = T_vl.
    let mut spec = TrajectorySpec::free(0.31, 0.01, 0.0, 20.0, Settings::with(Switching::Events, 1e-10));
    let (sys, _) = spec.build().unwrap();
    let t_vl = sys.params.table.t_vl;
    spec.tau_v0 = Some(t_vl);
    let (sys, y0) = spec.build().unwrap();
    assert_eq!(sys.mode_at(0.0, &y0).window, Window::Second);
    let (log, _) = events(&spec);
    let clock: Vec<_> = log.iter().filter(|e| e.1 == Guard::Clock).collect();
    assert_eq!(clock.len(), 1, "{clock:?}");
    assert!((clock[0].0 - t_vl).abs() < 1e-9 && clock[0].4 == Window::Past, "{clock:?}");
}

#[test]
fn guards_at_zero_at_rest_take_their_side_from_the_flow() {
    // At rest α' = 0 and c_v' = 0 exactly. The first located events must be genuine
    // crossings, not artefacts at s = 0.
    let spec = TrajectorySpec::free(0.315, 0.1, 0.0, 50.0, Settings::with(Switching::Events, 1e-10));
    let (sys, y0) = spec.build().unwrap();
    // α0 > 0 released from rest: the spring pulls α down, so α' < 0 immediately.
    assert!(!sys.mode_at(0.0, &y0).side(Guard::AlphaDot), "α' side from the flow");
    let (log, _) = events(&spec);
    assert!(log.iter().all(|e| e.0 > 1e-6), "no event at the start: {:?}", &log[..log.len().min(3)]);
    let first_alpha_dot = log.iter().find(|e| e.1 == Guard::AlphaDot).expect("α' changes sign");
    assert!(first_alpha_dot.2, "α' first rises through zero (the first minimum of α)");
}

#[test]
fn a_start_at_zero_pitch_and_rate_reads_alpha_from_the_flow() {
    // α0 = α'0 = 0 with C_M0 < 0: α'' < 0, so both α and α' start on the negative side
    // and αα' ≥ 0 (regression: α once took a placeholder side before α' was read).
    let spec = TrajectorySpec::free(0.315, 0.0, 0.0, 10.0, Settings::with(Switching::Events, 1e-10));
    let (sys, y0) = spec.build().unwrap();
    let m = sys.mode_at(0.0, &y0);
    assert!(!m.side(Guard::AlphaDot) && !m.side(Guard::Alpha), "{}", m.label());
    assert!(m.aa_nonneg());
}
