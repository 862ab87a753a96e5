//! The arithmetic of one Dormand–Prince 5(4) step (Hairer's DOPRI5): the attempt with its
//! error norm, the first-step estimate (HINIT), and the clean-up of an accepted state.

use super::options::Options;
use super::stats::Stats;
use super::system::Hybrid;
use super::tableau::*;

/// Sets subnormal components of an accepted state to zero. A decaying component (x11 once
/// the vortex feed stops for good) otherwise ends on a subnormal value that the steps no
/// longer move (h·y' is below half its ulp), and every later operation on it is a slow
/// floating-point assist: measured 2× on the down chain of fig2a. The change is below
/// 2.3e-308, far under any absolute tolerance (atol > 0 is required).
#[inline]
pub(super) fn flush_subnormals<const N: usize>(y: &mut [f64; N]) {
    for v in y.iter_mut() {
        if v.is_subnormal() {
            *v = 0.0;
        }
    }
}

/// One Dormand–Prince attempt of size h from (s, y) with k[0] = f(s, y). Fills k[1..7]
/// (k[6] = f(s + h, y1), the FSAL stage), the 5th-order solution `y1`, and returns the
/// scaled RMS error norm of Hairer's DOPRI5.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn attempt<S: Hybrid<N>, const N: usize>(
    sys: &S,
    s: f64,
    y: &[f64; N],
    h: f64,
    k: &mut [[f64; N]; 7],
    y1: &mut [f64; N],
    yt: &mut [f64; N],
    opts: &Options<N>,
) -> f64 {
    for i in 0..N {
        yt[i] = y[i] + h * A21 * k[0][i];
    }
    sys.rhs(s + C2 * h, yt, &mut k[1]);
    for i in 0..N {
        yt[i] = y[i] + h * (A31 * k[0][i] + A32 * k[1][i]);
    }
    sys.rhs(s + C3 * h, yt, &mut k[2]);
    for i in 0..N {
        yt[i] = y[i] + h * (A41 * k[0][i] + A42 * k[1][i] + A43 * k[2][i]);
    }
    sys.rhs(s + C4 * h, yt, &mut k[3]);
    for i in 0..N {
        yt[i] = y[i] + h * (A51 * k[0][i] + A52 * k[1][i] + A53 * k[2][i] + A54 * k[3][i]);
    }
    sys.rhs(s + C5 * h, yt, &mut k[4]);
    for i in 0..N {
        yt[i] = y[i] + h * (A61 * k[0][i] + A62 * k[1][i] + A63 * k[2][i] + A64 * k[3][i] + A65 * k[4][i]);
    }
    sys.rhs(s + h, yt, &mut k[5]);
    for i in 0..N {
        y1[i] = y[i] + h * (A71 * k[0][i] + A73 * k[2][i] + A74 * k[3][i] + A75 * k[4][i] + A76 * k[5][i]);
    }
    sys.rhs(s + h, y1, &mut k[6]);
    let mut sum = 0.0;
    for i in 0..N {
        let e = h * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] + E6 * k[5][i] + E7 * k[6][i]);
        let sk = opts.atol[i] + opts.rtol[i] * y[i].abs().max(y1[i].abs());
        sum += (e / sk) * (e / sk);
    }
    (sum / N as f64).sqrt()
}

/// Hairer's HINIT: a first step from the sizes of y, f and an Euler-step estimate of y''.
pub(super) fn initial_step<S: Hybrid<N>, const N: usize>(
    sys: &S,
    s: f64,
    y: &[f64; N],
    f0: &[f64; N],
    opts: &Options<N>,
    st: &mut Stats,
) -> f64 {
    let sk = |i: usize| opts.atol[i] + opts.rtol[i] * y[i].abs();
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..N {
        dnf += (f0[i] / sk(i)).powi(2);
        dny += (y[i] / sk(i)).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(opts.h_max);
    let mut y1 = [0.0; N];
    for i in 0..N {
        y1[i] = y[i] + h * f0[i];
    }
    let mut f1 = [0.0; N];
    sys.rhs(s + h, &y1, &mut f1);
    st.rhs_evals += 1;
    let mut der2 = 0.0;
    for i in 0..N {
        der2 += ((f1[i] - f0[i]) / sk(i)).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { crate::math::powf(0.01 / der12, 0.2) };
    let h = (100.0 * h).min(h1).min(opts.h_max);
    if h.is_finite() && h > 0.0 { h } else { 1e-6 }
}
