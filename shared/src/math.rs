//! The one home of the elementary functions a task's computation uses (the model, the
//! integrator, the analysis): pure Rust from the `libm` crate (a port of musl's libm),
//! which gives the same bits on every platform and build, instead of std's `f64` methods,
//! which call the host's maths library (glibc versions differ in the last bit of `exp`,
//! `pow`, `atan2`…, and macOS and aarch64 use other implementations entirely). On a
//! chaotic attractor one ulp grows to everything, so this is what makes a result depend on
//! the task alone, not on the host that computed it. `sqrt` and the arithmetic operators
//! are correctly rounded by IEEE 754 on every platform and stay as they are; `powi` is
//! repeated multiplication (compiler-builtins), the same everywhere.
//!
//! The coordinator checks every worker's arithmetic with a canary task
//! ([`crate::sweep::canary`]) before it hands out work; [`set_perturbed`] is the test hook
//! that moves [`exp`] by one ulp, so that check can be seen to refuse a host that differs.

use std::sync::atomic::{AtomicBool, Ordering};

static PERTURBED: AtomicBool = AtomicBool::new(false);

/// Test hook: every [`exp`] after this returns the next float up (one ulp off), as a host
/// with another maths library would. Never set in a real run.
pub fn set_perturbed(on: bool) {
    PERTURBED.store(on, Ordering::Relaxed);
}

#[inline]
pub fn exp(x: f64) -> f64 {
    let y = libm::exp(x);
    if PERTURBED.load(Ordering::Relaxed) { y.next_up() } else { y }
}

#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

#[inline]
pub fn log2(x: f64) -> f64 {
    libm::log2(x)
}

#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_functions_are_faithful() {
        // Against std (the host's library) to a few ulp: both are faithful.
        for x in [-3.7, -0.5, 0.0, 0.3, 1.0, 2.5, 10.0] {
            let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1.0);
            assert!(close(exp(x), x.exp()) && close(sin(x), x.sin()) && close(cos(x), x.cos()), "{x}");
            assert!(close(atan(x), x.atan()) && close(atan2(x, 0.7), x.atan2(0.7)), "{x}");
            assert_eq!(sin_cos(x), (sin(x), cos(x)), "{x}");
        }
        assert!((powf(2.0, 0.5) - std::f64::consts::SQRT_2).abs() < 1e-15 && ln(1.0) == 0.0 && log2(8.0) == 3.0);
        // (The hook is process-wide: it is tested alone, in tests/tests/canary.rs.)
    }
}
