//! Illinois (modified regula falsi) root location inside a bracket, to a tolerance in s.
//!
//! The bracket is directional: `a` is before the crossing and `b` after it (in the sense
//! of [`crate::ode::Direction::crossed`]), and the result is the *after* end, so the
//! state handed to the system at an event is on the surface or just past it.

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
    let mut bisect = false;
    for _ in 0..300 {
        let w = b - a;
        if w <= tol {
            break;
        }
        let mut c = if bisect { 0.5 * (a + b) } else { b - fb * (b - a) / (fb - fa) };
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        // Stay tol/2 inside the bracket: once the interpolation lands on the root, the
        // next point then brackets it from the other side within the tolerance.
        let h = 0.5 * tol;
        c = c.clamp(a + h, b - h);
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
        // Safeguard: a step that did not halve the bracket is followed by a bisection.
        bisect = b - a > 0.5 * w;
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
