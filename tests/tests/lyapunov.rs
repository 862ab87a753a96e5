//! The largest Lyapunov exponent (two-trajectory renormalisation across switching events)
//! as a second opinion on the classification: ≈ 0 on periodic orbits (the neutral
//! direction along the flow), positive on the nonperiodic attractor, and at a stable fixed
//! point equal to the largest real part of the linearisation — an independent check.

use lbsweep::sweep::{Class, Plan, SweepSpec, execute};

const SWEEP: &str = r#"
[run]
transient = 3000.0
record = 1000.0
[classify]
lyapunov = true
[[runs]]
label = "fixed"
mach = 0.305
alpha0 = 0.001
[[runs]]
label = "upper-branch"
mach = 0.322
alpha0 = 0.3
xi0 = 0.1
[[runs]]
label = "nonperiodic"
mach = 0.3245
alpha0 = 0.05
"#;

#[test]
fn lyapunov_exponent_separates_the_attractors() {
    let spec = SweepSpec::parse(SWEEP, "lyapunov.toml").unwrap();
    let plan = Plan::new(&spec);
    let r: Vec<_> = plan.tasks.iter().map(execute).flat_map(|t| t.runs).collect();
    let (fixed, periodic, chaotic) = (&r[0], &r[1], &r[2]);
    assert_eq!(fixed.class, Class::FixedPoint);
    assert_eq!(periodic.class, Class::Periodic(1));
    assert_eq!(chaotic.class, Class::Nonperiodic);
    let l = |x: &lbsweep::sweep::RunResult| x.lyapunov.expect("computed");
    let margin = fixed.linear_margin.unwrap();
    assert!(
        margin < 0.0 && (l(fixed) - margin).abs() < 0.15 * margin.abs(),
        "fixed point: λ = {} vs linear margin {margin}",
        l(fixed)
    );
    assert!(l(periodic).abs() < 3e-4, "periodic: λ = {}", l(periodic));
    assert!(
        l(chaotic) > 5e-4 && l(chaotic) > 3.0 * l(periodic).abs(),
        "nonperiodic: λ = {} (periodic {})",
        l(chaotic),
        l(periodic)
    );
}
