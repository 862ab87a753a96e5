//! The canary: a short run on the nonperiodic attractor (M = 0.3245, where one ulp grows
//! to everything within a few hundred s), whose result digest tells whether a host
//! computes the same floating-point results as another. The coordinator computes it once;
//! every worker computes it before its first lease and sends the digest with each lease
//! request; a worker whose digest differs is refused (its build or platform differs), so
//! results of different arithmetic never mix in one sweep's tables ([`crate::math`]).

use super::plan::{Plan, Task};
use super::spec::SweepSpec;
use super::task::execute;

/// The canary sweep: one run, no transient, 400 s on the chaotic attractor, every event
/// and section point recorded (about 9,900 RHS evaluations, 5 ms).
const CANARY: &str = "[run]\ntransient = 0.0\nrecord = 400.0\n[bifurcation]\nmach_values = [0.3245]\nseeds = [{ alpha0 = 0.3, xi0 = 0.1 }]\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"events\"]\n";

/// The canary task.
pub fn task() -> Task {
    let spec = SweepSpec::parse(CANARY, "canary.toml").expect("the canary sweep parses");
    Plan::new(&spec).tasks.swap_remove(0)
}

/// The digest of this host's canary result: a hash of its encoding, wall time left out (the
/// only field that measures the machine). Tested in `tests/tests/canary.rs`, alone in its
/// process (the test moves `exp` for the whole process).
pub fn digest() -> u64 {
    let mut r = execute(&task());
    for run in &mut r.runs {
        run.wall_s = 0.0;
    }
    crate::codec::hash_encoded(&r, b"canary").expect("results encode")
}
