//! What an integration ends with: its outcome, or why it stopped early.

use super::stats::Stats;
use super::tolerances::OptionsError;

/// Why an integration stopped early. Each carries where it happened (the state is that of
/// the last accepted point, reported in the error).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    #[error(transparent)]
    Options(#[from] OptionsError),
    #[error("the initial state is not finite (component {index} = {value})")]
    NonFiniteInitialState { index: usize, value: f64 },
    #[error("step size {h:e} too small at s = {s} (the solution is probably diverging or not finite)")]
    StepSizeTooSmall { s: f64, h: f64 },
    #[error("more than {max_steps} step attempts before s = {s}")]
    TooManySteps { s: f64, max_steps: u64 },
    #[error("span end {s_end} is not after the start {s0}")]
    EmptySpan { s0: f64, s_end: f64 },
}

/// Why an integration ended normally.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// Reached the end of the span.
    SpanEnd,
    /// An observer asked to stop.
    Observer,
}

/// The end of an integration.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome<const N: usize> {
    pub s: f64,
    pub y: [f64; N],
    pub stats: Stats,
    pub stop: StopReason,
}
