//! The Hopf bifurcation with the calibrated κ ([D3], docs/model.md §8): the calibration
//! reproduces the default, the linear margin changes sign at M_H = 0.3107, and the
//! nonlinear simulation agrees — oscillations decay below and grow above.

use lbsweep::analysis::stability::{calibrate_kappa, hopf_mach, linearise};
use lbsweep::model::{KAPPA_DEFAULT, MACH_HOPF, ModelOptions, Switching};
use lbsweep::run::{Settings, TrajectorySpec};
use lbsweep_tests::alpha_maxima;

#[test]
fn calibrated_kappa_matches_the_default() {
    let k = calibrate_kappa(&ModelOptions::default()).unwrap();
    assert!((k - KAPPA_DEFAULT).abs() < 1e-9 * KAPPA_DEFAULT, "calibrated kappa = {k:.17}, default {KAPPA_DEFAULT}");
}

#[test]
fn linear_margin_changes_sign_at_the_hopf_point() {
    let o = ModelOptions::default();
    let mh = hopf_mach(&o, 0.305, 0.315).unwrap().expect("a sign change in [0.305, 0.315]");
    assert!((mh - MACH_HOPF).abs() < 2e-4, "Hopf at M = {mh}");
    let below = linearise(MACH_HOPF - 2e-4, &o).unwrap();
    let above = linearise(MACH_HOPF + 2e-4, &o).unwrap();
    assert!(below.max_real_part < 0.0 && above.max_real_part > 0.0, "{} {}", below.max_real_part, above.max_real_part);
    // A Hopf: the critical eigenvalues are a complex pair.
    assert!(above.eigenvalues[0].1.abs() > 0.1, "critical pair {:?}", above.eigenvalues[0]);
    // The equilibrium sits slightly off zero because C_M0 ≠ 0, and nowhere near a surface.
    assert!(below.equilibrium[12] != 0.0 && below.equilibrium[12].abs() < 0.01);
}

/// Mean α maximum in the first and the last third of the record.
fn first_and_last(mach: f64) -> (f64, f64, usize) {
    let spec = TrajectorySpec::free(mach, 0.02, 0.0, 3000.0, Settings::with(Switching::Events, 1e-9));
    let (mx, _) = alpha_maxima(&spec, 200.0);
    let n = mx.len() / 3;
    let mean = |v: &[(f64, f64)]| v.iter().map(|p| p.1).sum::<f64>() / v.len() as f64;
    (mean(&mx[..n]), mean(&mx[mx.len() - n..]), mx.len())
}

#[test]
fn simulation_decays_below_and_grows_above_the_hopf_point() {
    let (a, b, n) = first_and_last(0.309);
    assert!(n > 30 && b < 0.8 * a, "M = 0.309: alpha maxima {a:.5} -> {b:.5} over {n} cycles should decay");
    let (a, b, n) = first_and_last(0.313);
    assert!(n > 30 && b > 1.5 * a, "M = 0.313: alpha maxima {a:.5} -> {b:.5} over {n} cycles should grow");
}
