//! The two switching formulations of docs/model.md §7 agree where no switch changes the
//! right-hand side (small amplitude at M = 0.309: reattachment phase, x10 ≥ 0.7, no
//! vortex, so the α, α' and c_v' crossings switch nothing); and, through switches, the
//! frozen mode after each event agrees with the mode read from the state (the [D11]
//! rules are consistent with the from-state definition).

use lbsweep::model::{Aeroelastic, Guard, Switching};
use lbsweep::ode::{Control, Crossing, Observer};
use lbsweep::run::{Settings, TrajectorySpec, trajectory};
use lbsweep_tests::max_diff;

#[test]
fn frozen_and_from_state_agree_away_from_switching_surfaces() {
    let run = |sw| {
        let spec = TrajectorySpec::free(0.309, 0.03, 0.01, 400.0, Settings::with(sw, 1e-11));
        trajectory(&spec, &mut ()).unwrap().0
    };
    let (a, b) = (run(Switching::Events), run(Switching::FromState));
    let d = max_diff(&a.y, &b.y);
    assert!(d < 1e-8, "end states differ by {d:e}");
    assert!(a.stats.events > 10, "the α/α'/c_v' crossings are still located ({} events)", a.stats.events);
}

/// After each event, compares the frozen mode with the from-state mode on every guard
/// that did not fire (a fired guard sits on its surface, where reading is ambiguous).
struct ModeCheck {
    checked: usize,
    mismatches: Vec<String>,
}

impl Observer<Aeroelastic, 16> for ModeCheck {
    fn event(&mut self, sys: &Aeroelastic, s: f64, y: &[f64; 16], c: &[Crossing]) -> Control {
        let frozen = sys.mode_at(s, y);
        // The probe shares the frozen system's vortex clock; it reads its mode from the state.
        let mut probe = sys.clone();
        probe.switching = Switching::FromState;
        let read = probe.mode_at(s, y);
        for g in [Guard::X9Upper, Guard::X9Lower, Guard::X10, Guard::Alpha, Guard::AlphaDot] {
            if c.iter().any(|c| c.guard == g as usize) {
                continue;
            }
            self.checked += 1;
            if frozen.side(g) != read.side(g) {
                self.mismatches.push(format!("s = {s}: {} frozen {} read {}", g.name(), frozen.side(g), read.side(g)));
            }
        }
        // The feed gate, unless c_v' or the window edge fired (on a window edge τ_v sits
        // exactly at T_vl or 2T_vl, where reading the window from τ_v is the boundary case).
        let on_gate_surface = c.iter().any(|c| c.guard == Guard::CvDot as usize || c.guard == Guard::Clock as usize);
        if frozen.vortex_phase() == read.vortex_phase() && !on_gate_surface {
            self.checked += 1;
            if frozen.feed() != read.feed() && y[10].abs() > 0.0 {
                let fired: Vec<&str> = c.iter().map(|c| Guard::from_index(c.guard).name()).collect();
                self.mismatches.push(format!("s = {s}: feed frozen {} read {} after {fired:?}", frozen.feed(), read.feed()));
            }
        }
        Control::Continue
    }
}

#[test]
fn frozen_mode_after_events_matches_the_state() {
    let spec = TrajectorySpec::free(0.325, 0.3, 0.1, 600.0, Settings::with(Switching::Events, 1e-10));
    let mut chk = ModeCheck { checked: 0, mismatches: Vec::new() };
    let (out, _) = trajectory(&spec, &mut chk).unwrap();
    assert!(out.stats.events > 100);
    assert!(chk.checked > 500, "{} checks", chk.checked);
    assert!(
        chk.mismatches.is_empty(),
        "{} of {} checks: {:?}",
        chk.mismatches.len(),
        chk.checked,
        &chk.mismatches[..chk.mismatches.len().min(8)]
    );
}
