//! The largest Lyapunov exponent by two-trajectory renormalisation (Benettin et al. 1980):
//! a reference and a perturbed copy, both integrated with event location (each with its own
//! mode and vortex clock), the separation measured every `interval` and rescaled to `d0`.
//! Valid across switching events because both copies switch at their own located
//! crossings; after each rescaling the copy re-reads its mode from its new state [D11].
//! The reference goes on with one stepper; the copy's stepper restarts at each rescaled
//! state (its stages and guards belong to the state it left), keeping its step size.

use crate::model::Aeroelastic;
use crate::ode::{IntegrationError, Options, Stats, Stepper, Tolerances};

/// The pair is integrated at least this tightly, whatever the run's tolerance
/// (documented with `[classify] lyapunov`): well below its separation d0, so that
/// integration error does not pass for divergence of nearby trajectories.
pub const LYAPUNOV_TOLERANCES: Tolerances = Tolerances::uniform(1e-10);

fn norm(a: &[f64; 16], b: &[f64; 16]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

/// λ (per unit s) over `span` from (s0, y0) with the system `sys` in its current mode.
#[allow(clippy::too_many_arguments)]
pub fn largest_lyapunov(
    sys: &Aeroelastic,
    s0: f64,
    y0: &[f64; 16],
    span: f64,
    interval: f64,
    d0: f64,
    opts: &Options<16>,
    stats: &mut Stats,
) -> Result<f64, IntegrationError> {
    let mut reference = sys.clone();
    let mut perturbed = sys.clone();
    let mut y = *y0;
    let mut yp = *y0;
    let u = 1.0 / 4.0; // unit vector (1, …, 1)/4 in the 2-norm
    for v in yp.iter_mut() {
        *v += d0 * u;
    }
    perturbed.resync(s0, &yp);
    let mut a = Stepper::new(&reference, s0, &y, opts.clone())?;
    let mut b = Stepper::new(&perturbed, s0, &yp, opts.clone())?;
    let mut s = s0;
    let mut sum = 0.0;
    while s < s0 + span - 1e-9 {
        let s1 = (s + interval).min(s0 + span);
        y = a.advance(&mut reference, s1, &mut ())?.y;
        let end = b.advance(&mut perturbed, s1, &mut ())?.y;
        let d = norm(&end, &y).max(1e-300);
        sum += crate::math::ln(d / d0);
        for i in 0..16 {
            yp[i] = y[i] + (end[i] - y[i]) * (d0 / d);
        }
        perturbed.resync(s1, &yp);
        b.restart(&perturbed, s1, &yp, None)?;
        s = s1;
    }
    *stats += a.stats();
    *stats += b.stats();
    Ok(sum / (s - s0))
}
