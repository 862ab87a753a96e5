//! One integration from start to end: a [`Stepper`] started and advanced once.

use super::options::Options;
use super::outcome::{IntegrationError, Outcome};
use super::stepper::Stepper;
use super::system::{Hybrid, Observer};

/// Integrates `sys` from (s0, y0) to `s_end`, reporting to `obs`. Events of a [`Hybrid`]
/// system are located on the dense output and applied in time order.
pub fn integrate<S, O, const N: usize>(
    sys: &mut S,
    s0: f64,
    y0: &[f64; N],
    s_end: f64,
    opts: &Options<N>,
    obs: &mut O,
) -> Result<Outcome<N>, IntegrationError>
where
    S: Hybrid<N>,
    O: Observer<S, N>,
{
    Stepper::new(sys, s0, y0, opts.clone())?.advance(sys, s_end, obs)
}
