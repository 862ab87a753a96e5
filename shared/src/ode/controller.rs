//! The step-size rule: Hairer's PI ("Lund-stabilised") controller of DOPRI5.
//! fac = err^(1/5 − 0.75β) / err_prev^β, clamped so that h grows by at most `fac_max`
//! and shrinks by at most `fac_min`; after a rejection the step may not grow.

/// Controller state carried between steps.
#[derive(Clone, Copy, Debug)]
pub struct Controller {
    err_prev: f64,
    rejected_last: bool,
}

/// PI gain β (Hairer's default 0.04) and the safety factor.
const BETA: f64 = 0.04;
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// The controller's verdict on one attempt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    Accept { h_next: f64 },
    Reject { h_next: f64 },
}

impl Default for Controller {
    fn default() -> Self {
        Controller { err_prev: 1e-4, rejected_last: false }
    }
}

impl Controller {
    /// Judges a step of size `h` with scaled error norm `err` (accept iff err ≤ 1).
    /// A non-finite error (the RHS overflowed) is a rejection with the largest cut.
    pub fn judge(&mut self, h: f64, err: f64) -> Verdict {
        if !err.is_finite() {
            self.rejected_last = true;
            return Verdict::Reject { h_next: h * FAC_MIN };
        }
        let expo = 0.2 - BETA * 0.75;
        let fac11 = crate::math::powf(err, expo);
        if err <= 1.0 {
            let fac = (fac11 / crate::math::powf(self.err_prev, BETA) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_next = h / fac;
            if self.rejected_last {
                h_next = h_next.min(h);
            }
            self.err_prev = err.max(1e-4);
            self.rejected_last = false;
            Verdict::Accept { h_next }
        } else {
            self.rejected_last = true;
            Verdict::Reject { h_next: h / (fac11 / SAFETY).min(1.0 / FAC_MIN) }
        }
    }

    /// Forgets the PI history (after an event restart the error history no longer applies).
    pub fn reset(&mut self) {
        *self = Controller::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_error_grows_large_error_shrinks_bounded() {
        let mut c = Controller::default();
        match c.judge(1.0, 1e-12) {
            Verdict::Accept { h_next } => assert!(h_next > 1.0 && h_next <= FAC_MAX + 1e-12),
            v => panic!("{v:?}"),
        }
        match c.judge(1.0, 1e6) {
            Verdict::Reject { h_next } => assert!((h_next - FAC_MIN).abs() < 1e-12),
            v => panic!("{v:?}"),
        }
        // After a rejection the accepted step does not grow.
        match c.judge(1.0, 1e-12) {
            Verdict::Accept { h_next } => assert!(h_next <= 1.0),
            v => panic!("{v:?}"),
        }
        assert!(matches!(c.judge(1.0, f64::NAN), Verdict::Reject { .. }));
    }
}
