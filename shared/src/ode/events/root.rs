//! Illinois (modified regula falsi) root location inside a bracket, to a tolerance in s.
//!
//! The bracket is directional: `a` is before the crossing and `b` after it (in the sense
//! of [`crate::ode::Direction::crossed`]), and the result is the *after* end, so the
//! state handed to the system at an event is on the surface or just past it.
//!
//! Cost: on the model's guards (smooth over a sample interval) a root takes about five
//! evaluations: secant steps until one lands on the root, then one clamped tol/2 past it
//! that closes the bracket. Bisection is the fallback only where the secant point is
//! unusable or the bracket stalls, so a pathological guard (a multiple root, a kink at
//! the root) still converges, at worst four evaluations per halving.

/// Iteration cap: far more than any guard needs (see the tests), a bound on pathological ones.
const MAX_ITERATIONS: usize = 300;

/// Consecutive evaluations that did not halve the bracket before a bisection is forced.
/// Secant steps that move one end a little at a time (a flat or multiple root) stall;
/// on smooth guards the Illinois weighting crosses the root before this triggers.
const STALL_LIMIT: u32 = 3;

/// Locates the crossing of `f` in [a, b], where `before(fa)` and `!before(fb)`.
/// Returns the after-side end of the final bracket, whose width is ≤ `tol` (or the
/// bracket collapsed to adjacent floating-point numbers). `evals` counts calls to `f`.
#[allow(clippy::too_many_arguments)]
pub fn illinois(
    mut f: impl FnMut(f64) -> f64,
    before: impl Fn(f64) -> bool,
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
    tol: f64,
    evals: &mut u64,
) -> f64 {
    debug_assert!(before(fa) && !before(fb));
    // side: +1 if the last update moved b, −1 if it moved a.
    let mut side = 0i8;
    // The end (−1 a, +1 b) the previous point was clamped next to, 0 if none.
    let mut nudged = 0i8;
    let mut stalled = 0u32;
    let h = 0.5 * tol;
    for _ in 0..MAX_ITERATIONS {
        let w = b - a;
        if w <= tol {
            break;
        }
        // The (Illinois-weighted) secant point. Where it rounds onto an end or past it (the
        // guard is ~0 there, often exactly 0 at the end) it is still the best estimate:
        // clamped tol/2 inside that end, it closes the bracket if the root is that close.
        // (Bisecting there instead, as this finder once did, bisects on every later
        // iteration too: a zero end value keeps the secant point on that end.)
        let mut c = b - fb * (b - a) / (fb - fa);
        let (lo, hi) = (a + h, b - h);
        let near = if c < lo {
            -1
        } else if c > hi {
            1
        } else {
            0
        };
        // The midpoint only where the secant point is unusable: not a number, clamped next
        // to the same end twice running (a guard exactly zero along a stretch, where the
        // weighting cannot move it), or a stalled bracket ([`STALL_LIMIT`]).
        if stalled >= STALL_LIMIT || c.is_nan() || (near != 0 && near == nudged) {
            c = 0.5 * (a + b);
            nudged = 0;
        } else {
            c = c.clamp(lo, hi);
            nudged = near;
        }
        if c <= a || c >= b {
            break; // adjacent doubles
        }
        let fc = f(c);
        *evals += 1;
        if before(fc) {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        stalled = if b - a > 0.5 * w { stalled + 1 } else { 0 };
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::events::monitor::root_tol;

    /// Locates the root of `f` on [a, b] (rising or falling, read from f(a)), checks the
    /// result is the after end of a bracket within `tol` of `root`, returns the evaluations.
    fn located(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64, root: f64) -> u64 {
        let rising = f(a) < 0.0;
        let before = |v: f64| if rising { v < 0.0 } else { v > 0.0 };
        let mut n = 0;
        let r = illinois(&f, before, a, f(a), b, f(b), tol, &mut n);
        assert!(!before(f(r)), "the result {r} is on the after side");
        assert!(r >= root - 2.0 * f64::EPSILON * root.abs() && r - root <= tol, "root {root}, located {r}, tol {tol:e}");
        n
    }

    #[test]
    fn finds_roots_to_tolerance() {
        let mut n = 0;
        let r = illinois(|x| x * x - 2.0, |v| v < 0.0, 0.0, -2.0, 2.0, 2.0, 1e-13, &mut n);
        assert!((r - 2f64.sqrt()).abs() < 1e-13, "{r}");
        assert!(r >= 2f64.sqrt() - 1e-15, "after side");
        assert!(n < 40, "{n} evaluations");
        // A falling crossing with a flat tail (slow for plain regula falsi).
        let mut n = 0;
        let f = |x: f64| (1.0 - x).powi(9);
        let r = illinois(f, |v| v > 0.0, 0.0, 1.0, 3.0, f(3.0), 1e-12, &mut n);
        assert!((r - 1.0).abs() < 1e-3, "{r}");
    }

    #[test]
    fn linear_guard_is_exact_at_once() {
        let mut n = 0;
        let r = illinois(|x| x - 0.3, |v| v < 0.0, 0.0, -0.3, 1.0, 0.7, 1e-12, &mut n);
        assert!((r - 0.3).abs() <= 1e-12, "{r}");
        assert!(n <= 3, "{n}");
    }

    /// Guard evaluations per located root on guards shaped like the model's, over a sample
    /// interval of a step at s = 100–2000 with the monitor's tolerance (≈ 1e-12): a few,
    /// not a bisection down to the tolerance (40). The finder once bisected on every
    /// iteration after a secant point rounded onto an end: 21–23 on the smooth guard here,
    /// about 25 per event on the bench reference trajectory (now about 5).
    #[test]
    fn guard_evaluations_per_root_are_few() {
        let mut counts = Vec::new();
        for s0 in [100.0, 1000.0, 1999.0] {
            let tol = root_tol(s0 + 1.0);
            let root = s0 + 0.37;
            // Smooth, simple root (α through zero: α ≈ A sin(ω s)).
            let smooth = |s: f64| 0.2 * (0.25 * (s - root)).sin();
            counts.push(("smooth", located(smooth, s0, s0 + 1.0, tol, root)));
            // Falling and curved (c_v' through zero near a turning point).
            let curved = |s: f64| -((s - root) + (s - root).powi(2));
            counts.push(("curved", located(curved, s0, s0 + 1.0, tol, root)));
            // Very flat: a guard of size 1e-9 over the interval (x9 grazing C_N1).
            let flat = |s: f64| 1e-9 * ((s - root) + 0.5 * (s - root).powi(2));
            counts.push(("flat", located(flat, s0, s0 + 1.0, tol, root)));
            // A kink inside the interval (|α_f| = α1 in c_v'): slope 20 before s0 + 0.17, 1 after.
            let k = root - 0.2;
            let kink = |s: f64| if s > k { s - root } else { (k - root) + 20.0 * (s - k) };
            counts.push(("kink", located(kink, s0, s0 + 1.0, tol, root)));
        }
        for (name, n) in &counts {
            assert!(*n <= 12, "{name}: {n} evaluations per root ({counts:?})");
        }
        let mean = counts.iter().map(|c| c.1).sum::<u64>() as f64 / counts.len() as f64;
        assert!(mean <= 8.0, "mean {mean} evaluations per root ({counts:?})");
    }

    /// Guards the secant steps cannot handle still converge to the tolerance, bracketed,
    /// at worst [`STALL_LIMIT`] + 1 evaluations per halving of the bracket.
    #[test]
    fn pathological_guards_still_converge() {
        let tol: f64 = 1e-12;
        let halvings = (1.0 / tol).log2().ceil() as u64;
        let worst = (STALL_LIMIT as u64 + 1) * halvings;
        let root = 100.37;
        // A kink at the root: slope 1 before, 50 after.
        let kink = |s: f64| if s < root { s - root } else { 50.0 * (s - root) };
        let n = located(kink, 100.0, 101.0, tol, root);
        assert!(n <= worst, "kink at the root: {n} > {worst}");
        // A root of multiplicity 9 (flat on both sides).
        let f = |s: f64| -(s - root).powi(9);
        let mut n = 0;
        let r = illinois(f, |v| v > 0.0, 100.0, f(100.0), 101.0, f(101.0), tol, &mut n);
        assert!((r - root).abs() < 1e-3 && n <= worst, "multiple root: {r} after {n}");
        // A guard exactly zero on a stretch after the root, and one whose secant point
        // rounds onto an end.
        let n = located(|s| (s - 0.3).max(0.0) - (0.2 - s).max(0.0), 0.0, 1.0, tol, 0.2);
        assert!(n <= worst, "{n}");
        let n = located(|s| s - 1e-13, 0.0, 4e-12, tol, 1e-13);
        assert!(n <= 3, "{n}");
    }
}
