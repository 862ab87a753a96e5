//! Held at constant α̂ (prescribed motion, α' = ξ' = 0 so q = 0), every aerodynamic state
//! settles to its steady value and the loads become the static curves of eqs. 11–13
//! (plus C_M0 in the moment) — an independent check of the attached-flow chain, the
//! separation point, the phase logic and the vortex decay, below and above α1.

use lbsweep::model::separation::kirchhoff_f;
use lbsweep::model::{Aeroelastic, Harmonic, Motion, Switching};
use lbsweep::run::{Settings, TrajectorySpec, trajectory};

fn settled(mach: f64, alpha: f64, switching: Switching) -> (Aeroelastic, [f64; 16]) {
    let mut spec = TrajectorySpec::free(mach, alpha, 0.0, 600.0, Settings::with(switching, 1e-10));
    spec.motion = Motion::Prescribed { alpha: Harmonic::constant(alpha), xi: Harmonic::constant(0.0) };
    let (out, sys) = trajectory(&spec, &mut ()).expect("prescribed run");
    (sys, out.y)
}

fn check(mach: f64, alpha: f64, switching: Switching) {
    let (sys, y) = settled(mach, alpha, switching);
    let p = &sys.params;
    let t = &p.table;
    let f = kirchhoff_f(alpha, t.alpha10, 1.0 / t.s1, 1.0 / t.s2);
    let h = (0.5 * (1.0 + f.sqrt())).powi(2);
    let c_n_static = t.c_n_alpha * alpha * h; // eq. 11
    let c_m_static = (t.k0 + t.k1 * (1.0 - f) + t.k2 * (std::f64::consts::PI * f * f).sin()) * c_n_static; // eq. 12
    let c_c_static = 0.97 * t.c_n_alpha * alpha * alpha * f.sqrt(); // eq. 13
    let l = sys.loads(600.0, &y);
    let what = format!("M = {mach}, alpha = {alpha}, {switching:?}");
    assert!((l.c_n - c_n_static).abs() < 1e-8, "C_N {} vs static {c_n_static} ({what})", l.c_n);
    assert!(
        (l.c_m - (p.options.c_m0 + c_m_static)).abs() < 1e-8,
        "C_M {} vs static {} ({what})",
        l.c_m,
        c_m_static + p.options.c_m0
    );
    assert!((l.c_c - c_c_static).abs() < 1e-8, "C_C {} vs static {c_c_static} ({what})", l.c_c);
    assert!((y[9] - f).abs() < 1e-8 && (y[11] - f).abs() < 1e-8, "x10, x12 -> f ({what})");
    assert!(y[10].abs() < 1e-8, "vortex lift decayed ({what}): x11 = {}", y[10]);
    // x9 settles to the attached C_N^C = C_Nα α: past C_N1 the run ends in the vortex phase.
    assert!((y[8] - t.c_n_alpha * alpha).abs() < 1e-8, "x9 -> C_Nα α ({what})");
    let vortex = sys.mode_at(600.0, &y).vortex_phase();
    assert_eq!(vortex, (t.c_n_alpha * alpha).abs() >= t.c_n1, "phase at the end ({what})");
}

#[test]
fn static_curves_below_the_break_angle() {
    for (m, a) in [(0.3, 0.05), (0.3, 0.15), (0.3, -0.12), (0.45, 0.1)] {
        check(m, a, Switching::Events);
        check(m, a, Switching::FromState);
    }
}

#[test]
fn static_curves_above_the_break_angle() {
    // α10 = 0.2529 at M = 0.3, 0.19 at M = 0.45: these are deep in separated flow, with
    // x9 past C_N1, so a vortex is shed, convects and decays on the way.
    for (m, a) in [(0.3, 0.3), (0.3, -0.35), (0.3, 0.26), (0.45, 0.25)] {
        check(m, a, Switching::Events);
        check(m, a, Switching::FromState);
    }
}
