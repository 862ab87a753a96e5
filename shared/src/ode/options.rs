//! Integrator options, validated once before any step (DOPRI5's input checks): a bad value
//! is an error naming the option, never a silent default.

pub use super::tolerances::OptionsError;
use super::tolerances::{Tolerances, check_atol, check_rtol};

/// Tolerances and limits of one integration.
#[derive(Clone, Debug, PartialEq)]
pub struct Options<const N: usize> {
    /// Relative tolerance per component.
    pub rtol: [f64; N],
    /// Absolute tolerance per component.
    pub atol: [f64; N],
    /// Largest step (s-units); `f64::INFINITY` for none.
    pub h_max: f64,
    /// First step; `None` lets the integrator choose (Hairer's HINIT).
    pub h_initial: Option<f64>,
    /// Abort after this many step attempts.
    pub max_steps: u64,
    /// Guard samples per step for the event monitor: the guards are evaluated at
    /// `event_samples` equally spaced points of each step (the last at the step end), so
    /// a pair of roots closer than one step is still seen when a sample falls between.
    pub event_samples: usize,
}

/// The most guard samples per step: past a few the monitor only costs (3 is the default,
/// and a root pair closer than a 64th of a step is below what any tolerance resolves).
pub const MAX_EVENT_SAMPLES: usize = 64;

impl<const N: usize> Options<N> {
    /// Options with these tolerances for every component.
    pub fn with_tolerances(t: Tolerances) -> Self {
        Self::new(t.rtol, t.atol)
    }

    /// Options with the same rtol and atol for every component.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Options {
            rtol: [rtol; N],
            atol: [atol; N],
            h_max: f64::INFINITY,
            h_initial: None,
            max_steps: 50_000_000,
            event_samples: 3,
        }
    }

    pub fn with_h_max(mut self, h_max: f64) -> Self {
        self.h_max = h_max;
        self
    }

    /// Checks every option (called by the driver before the first step).
    pub fn validate(&self) -> Result<(), OptionsError> {
        let bad = |name, value, why| Err(OptionsError { name, value, why });
        for (&r, &a) in self.rtol.iter().zip(&self.atol) {
            check_rtol(r)?;
            check_atol(a)?;
        }
        if !(self.h_max > 0.0) {
            return bad("h_max", self.h_max, "must be > 0");
        }
        if let Some(h) = self.h_initial
            && !(h.is_finite() && h > 0.0)
        {
            return bad("h_initial", h, "must be finite and > 0");
        }
        if !(1..=MAX_EVENT_SAMPLES).contains(&self.event_samples) {
            return bad("event_samples", self.event_samples as f64, "must be between 1 and 64");
        }
        Ok(())
    }
}
