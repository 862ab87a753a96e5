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
/// and section point recorded (≈ 12,000 RHS evaluations: a few ms).
const CANARY: &str = "[run]\ntransient = 0.0\nrecord = 400.0\n[bifurcation]\nmach_values = [0.3245]\nseeds = [{ alpha0 = 0.3, xi0 = 0.1 }]\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"events\"]\n";

/// The canary task.
pub fn task() -> Task {
    let spec = SweepSpec::parse(CANARY, "canary.toml").expect("the canary sweep parses");
    Plan::new(&spec).tasks.swap_remove(0)
}

/// The digest of this host's canary result: a hash of its encoding, wall time left out
/// (the only field that measures the machine).
pub fn digest() -> u64 {
    let mut r = execute(&task());
    for run in &mut r.runs {
        run.wall_s = 0.0;
    }
    crate::codec::hash_encoded(&r, b"canary").expect("results encode")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_digest_is_the_same_on_any_thread_and_moves_with_one_ulp_of_exp() {
        let here = digest();
        let others: Vec<u64> = std::thread::scope(|s| {
            let hs: Vec<_> = (0..4).map(|_| s.spawn(digest)).collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert!(others.iter().all(|d| *d == here), "{here:x} vs {others:x?}");
        let r = execute(&task());
        assert!(
            r.runs[0].x10_crossings > 5 && r.runs[0].stats.rhs_evals > 5_000,
            "the canary runs on the chaotic attractor: {:?}",
            r.runs[0].class
        );
        crate::math::set_perturbed(true);
        let moved = digest();
        crate::math::set_perturbed(false);
        assert_ne!(moved, here, "one ulp of exp changes the digest");
    }
}
