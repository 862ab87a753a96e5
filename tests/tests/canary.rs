//! The canary digest ([`lbsweep::sweep::canary`]) is a property of the arithmetic alone:
//! the same on every thread, and moved by one ulp of one function (the test hook of
//! [`lbsweep::math`], which acts on the whole process: this file holds one test, so no
//! other test runs while it is set).

use lbsweep::sweep::canary;
use lbsweep::sweep::execute;

#[test]
fn the_canary_is_the_same_on_every_thread_and_moved_by_one_ulp_of_exp() {
    let here = canary::digest();
    let others: Vec<u64> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..4).map(|_| s.spawn(canary::digest)).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(others.iter().all(|d| *d == here), "{here:x} vs {others:x?}");
    let r = execute(&canary::task());
    let run = &r.runs[0];
    assert!(run.x10_crossings > 5 && run.stats.rhs_evals > 5_000, "the canary runs on the chaotic attractor: {:?}", run.class);
    let e = lbsweep::math::exp(1.0);
    lbsweep::math::set_perturbed(true);
    let moved_exp = lbsweep::math::exp(1.0);
    let moved = canary::digest();
    lbsweep::math::set_perturbed(false);
    assert_eq!(moved_exp, e.next_up(), "the hook moves exp by one ulp");
    assert_ne!(moved, here, "one ulp of exp changes the digest");
    assert_eq!(canary::digest(), here, "and the hook undone gives it back");
}
