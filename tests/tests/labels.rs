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
