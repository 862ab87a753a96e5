//! The bench modes run end to end and say what they measure (no timing is asserted):
//! `--steps` finds the step on DOPRI5's stability bound at loose tolerances, bound by
//! x6's attached-flow pole, and off it at rtol 1e-10, and its work against error
//! converges; `--distributed` serves a small
//! sweep to worker processes on loopback and reports the coordinator's figures.

mod common;
use common::{lbsweep, ok};

/// The row of `bench --steps` for `name` at `rtol`: its columns after the rtol.
fn row<'a>(text: &'a str, name: &str, rtol: &str) -> Vec<&'a str> {
    let line = text.lines().find(|l| l.starts_with(name) && l.split_whitespace().any(|w| w == rtol)).unwrap();
    let cols: Vec<&str> = line.split_whitespace().collect();
    let at = cols.iter().position(|w| *w == rtol).unwrap();
    cols[at + 1..].to_vec()
}

#[test]
fn the_step_sits_on_the_stability_bound_until_accuracy_binds() {
    let o = lbsweep(&["bench", "--steps"]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    for name in ["reference", "fig4-ours"] {
        // Columns: accepted, rejected, median h, mean h, median h/h_stab, over half, state.
        let loose = row(&text, name, "1e-6");
        let tight = row(&text, name, "1e-10");
        let ratio = |r: &[&str]| r[4].parse::<f64>().unwrap();
        assert!((0.9..=1.1).contains(&ratio(&loose)), "{name}: at 1e-6 the step is the bound's: {text}");
        assert!(ratio(&tight) < 0.7, "{name}: at 1e-10 accuracy binds: {text}");
        assert_eq!(loose[6], "x6", "{name}: the binding mode: {text}");
    }
    // The work–precision table: the error falls as the tolerance tightens, at the order
    // of a fifth-order pair with a fourth-order error estimate (the fit over the
    // accuracy-bound runs), and the saving a step free of the stability bound would give
    // is stated.
    let after = &text[text.find("work against error").unwrap_or_else(|| panic!("{text}"))..];
    for name in ["reference", "fig4-ours"] {
        let error = |rtol: &str| row(after, name, rtol)[3].parse::<f64>().unwrap();
        assert!(error("1e-12") < error("1e-10") && error("1e-10") < error("1e-8"), "{name}: {after}");
        let line = after.lines().find(|l| l.starts_with(name) && l.contains("accuracy-bound runs")).unwrap();
        let order: f64 = line.split("(order ").nth(1).and_then(|t| t.split(')').next()).unwrap().parse().unwrap();
        assert!((3.0..=6.0).contains(&order), "{name}: {line}");
        assert!(line.contains("a step free of the stability bound needs"), "{line}");
    }
}

#[test]
fn the_distributed_bench_serves_worker_processes_and_reports_the_coordinator() {
    let o = lbsweep(&["bench", "--distributed", "--workers", "2", "--tasks", "100"]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("coordinator: 100 results journaled in"), "{text}");
    for key in ["distributed_results_per_s = ", "results_per_fsync = ", "lease_p99_us = ", "coordinator_cpu_us_per_result = "] {
        assert!(text.contains(key), "{key}: {text}");
    }
    let o = lbsweep(&["bench", "--distributed", "--workers", "0"]);
    assert_eq!(o.status.code(), Some(2), "--workers 0 is refused");
}
