//! Labels a researcher can defend (issue 14): chaotic motion is told from a slow
//! transient on a short record, and a run still undecided at the end of its record is
//! extended from where it stopped until it is decided.

use lbsweep::sweep::{Class, Plan, RunResult, SweepSpec, execute};

/// The one run of a sweep file.
fn one_run(toml: &str) -> RunResult {
    let plan = Plan::new(&SweepSpec::parse(toml, "t.toml").unwrap_or_else(|e| panic!("{e}\n{toml}")));
    execute(&plan.tasks[0]).runs.remove(0)
}

/// fig4-ours's cell (97, 44) at M = 0.3228 (its initial α and ξ as the grid makes them):
/// on the nonperiodic attractor. Its 1500 s record after a 3000 s transient passes near an
/// unstable period-3 cycle at the end, so that α at the section moves one way in each
/// phase of 3 returns over the last 15: the drift test of the former classifier called it
/// `unconverged`. Rerun over 30,000 s it is nonperiodic, crossing x10 = 0.7 hundreds of
/// times.
const CHAOTIC: &str = "[bifurcation]\nmach_values = [0.3228]\nseeds = [{ alpha0 = 0.393939393939, xi0 = 0.094444444444 }]\n";

#[test]
fn a_chaotic_record_of_1500_s_is_nonperiodic() {
    let r = one_run(&format!("[run]\ntransient = 3000.0\nrecord = 1500.0\n[classify]\nextend_max = 0.0\n{CHAOTIC}"));
    assert_eq!(r.class, Class::Nonperiodic, "{:?}", r.status);
    assert!(r.x10_crossings > 10, "on the attractor that crosses x10 = 0.7: {}", r.x10_crossings);
    // Not extended: the record it was given decided it.
    assert_eq!(r.s_end, 4500.0);
    let long = one_run(&format!("[run]\ntransient = 3000.0\nrecord = 27000.0\n[classify]\nextend_max = 0.0\n{CHAOTIC}"));
    assert_eq!(long.class, Class::Nonperiodic);
    assert!(long.x10_crossings > 200, "{}", long.x10_crossings);
}

/// Above the Hopf point (M = 0.318, margin +1.8e-3/s) a small disturbance of the unstable
/// fixed point grows into the period-1 cycle over thousands of s: after a 1000 s transient
/// the α maxima of a 1000 s record still rise at a steady rate.
const GROWING: &str =
    "[run]\ntransient = 1000.0\nrecord = 1000.0\n[bifurcation]\nmach_values = [0.318]\nseeds = [{ alpha0 = 0.02, xi0 = 0.0 }]\n";

#[test]
fn a_slow_approach_to_a_cycle_is_extended_from_where_it_stopped_until_it_is_period_1() {
    let cut = one_run(&format!("{GROWING}[classify]\nextend_max = 0.0\n"));
    assert_eq!(cut.class, Class::Unconverged, "the record alone leaves it undecided");
    assert_eq!((cut.record_from, cut.s_end), (1000.0, 2000.0));
    let r = one_run(GROWING);
    assert_eq!(r.class, Class::Periodic(1));
    // Extended by whole records (three at most, the default), judged on the last one.
    assert!([2000.0, 3000.0, 4000.0].contains(&r.record_from), "{}", r.record_from);
    assert_eq!(r.record_s(), 1000.0);
    assert_eq!(r.transient_s(), r.record_from);
    assert!(r.maxima.iter().all(|m| m.0 > r.record_from), "the record is the last span only");
    // It went on from where it stopped: as costly as one run over the same span, and at
    // the same place (the two differ only in where the steps restart).
    let once = one_run(&format!(
        "[run]\ntransient = {}\nrecord = 1000.0\n[bifurcation]\nmach_values = [0.318]\nseeds = [{{ alpha0 = 0.02, xi0 = 0.0 }}]\n[classify]\nextend_max = 0.0\n",
        r.record_from
    ));
    assert_eq!(once.class, Class::Periodic(1));
    let ratio = r.stats.rhs_evals as f64 / once.stats.rhs_evals as f64;
    assert!((0.97..1.03).contains(&ratio), "RHS evaluations {} extended, {} in one run", r.stats.rhs_evals, once.stats.rhs_evals);
    let gap = r.final_state.iter().zip(&once.final_state).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(gap < 1e-4, "final states {gap:e} apart");
}

/// Cells of fig4-ours's window at M = 0.32305, next to the upper orbit's Neimark–Sacker
/// point (multipliers 0.99 at 120.7°), that converge onto the upper orbit over 30,000 s:
/// (α0, ξ0, the label their 4500 s record had before its approach was recognised).
const SPIRALS: [(f64, f64, &str); 2] =
    [(0.210526315789, 0.055263157895, "period_3"), (0.242105263158, 0.065789473684, "nonperiodic")];

#[test]
fn a_slow_spiral_onto_the_upper_orbit_is_its_approach_not_a_3_cycle() {
    for (alpha0, xi0, was) in SPIRALS {
        let r = one_run(&format!(
            "[run]\ntransient = 3000.0\nrecord = 1500.0\n[bifurcation]\nmach_values = [0.32305]\nseeds = [{{ alpha0 = {alpha0}, xi0 = {xi0} }}]\n"
        ));
        assert_eq!(r.class, Class::Periodic(1), "({alpha0}, {xi0}), labelled {was} before");
        // The upper orbit's period, and the orbit's point stands for the attractor, near
        // the record's last point.
        assert!((r.period_s.unwrap() - 27.3848).abs() < 1e-3, "{:?}", r.period_s);
        let p = r.orbit_point.expect("the orbit approached");
        let d = |y: &[f64; 16]| lbsweep::analysis::classify::distance(y, &p);
        let last = d(&r.section.last().unwrap().1);
        assert!(last < 1e-3, "{last:e}");
        // A 30,000 s run of the same cell is on the orbit, as the label says.
        if was == "period_3" {
            let long = one_run(&format!(
                "[run]\ntransient = 28500.0\nrecord = 1500.0\n[bifurcation]\nmach_values = [0.32305]\nseeds = [{{ alpha0 = {alpha0}, xi0 = {xi0} }}]\n"
            ));
            assert_eq!(long.class, Class::Periodic(1));
            // (To the accuracy of the sweep's rtol 1e-8 against the orbit's 1e-10.)
            let end = d(&long.section.last().unwrap().1);
            assert!(end <= last.max(1e-5), "the long run is on the orbit: {end:e} against {last:e}");
        }
    }
}

#[test]
fn the_true_period_7_orbit_stays_period_7() {
    // The window that [orbits] closes by a fold at M = 0.3273903.
    let r = one_run(
        "[run]\ntransient = 3000.0\nrecord = 1500.0\n[bifurcation]\nmach_values = [0.3265]\nseeds = [{ alpha0 = 0.3, xi0 = 0.1 }]\n",
    );
    assert_eq!(r.class, Class::Periodic(7), "{:?}", r.class);
    assert_eq!(r.orbit_point, None);
}
