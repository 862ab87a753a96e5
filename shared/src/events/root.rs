//! Illinois (modified regula falsi) root location inside a bracket, to a tolerance in s.
//!
//! The bracket is directional: `a` is before the crossing and `b` after it (in the sense
//! of [`crate::ode::Direction::crossed`]), and the result is the *after* end, so the
//! state handed to the system at an event is on the surface or just past it.

/// Locates the crossing of `f` in [a, b], where `before(fa)` and `!before(fb)`.
/// Returns the after-side end of the final bracket, whose width is ≤ `tol` (or the
/// bracket collapsed to adjacent floating-point numbers). `evals` counts calls to `f`.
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
    for _ in 0..200 {
        if b - a <= tol {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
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
        // Illinois converges superlinearly; when it stalls on one side, bisect.
        if b - a > tol && (fa == 0.0 || fb == 0.0) {
            let m = 0.5 * (a + b);
            let fm = f(m);
            *evals += 1;
            if before(fm) {
                a = m;
                fa = fm;
            } else {
                b = m;
                fb = fm;
            }
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_to_tolerance() {
        let mut n = 0;
        let r = illinois(
            |x| x * x - 2.0,
            |v| v < 0.0,
            0.0,
            -2.0,
            2.0,
            2.0,
            1e-13,
            &mut n,
        );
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
}
