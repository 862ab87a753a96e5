//! Linear stability of the fixed point: the equilibrium at (M, κ), the Jacobian of the
//! frozen-mode right-hand side there, its eigenvalues, and the calibration of κ so that
//! the critical pair crosses the imaginary axis at M_H = 0.3107 ([D3]).
//!
//! At the equilibrium α' = ξ' = 0, the aerodynamic states sit at their steady values
//! (x9 = C_Nα α, x10 = x12 = f(α), x11 = 0), the flow is in the reattachment phase with
//! x10 ≥ 0.7 and no vortex, so the RHS is smooth there except for the kink of |α_f| at
//! α_f = 0; C_M0 ≠ 0 moves the equilibrium off it (α_eq ≈ −1e-3), and the central
//! differences below use steps far smaller than that.

use nalgebra::DMatrix;

use crate::error::ModelError;
use crate::model::{AeroStart, Aeroelastic, InitialCondition, MACH_HOPF, ModelOptions, Motion, Params, Switching};
use crate::ode::System;

/// Why a stability analysis failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StabilityError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("no equilibrium found near alpha = 0 (residual {residual:e}); with omega_bar = 0 the plunge has no spring")]
    NoEquilibrium { residual: f64 },
    #[error("no loss of stability found for kappa in [{lo}, {hi}] at M = {mach}")]
    NoCrossing { mach: f64, lo: f64, hi: f64 },
}

/// The linearisation at one Mach number.
#[derive(Clone, Debug)]
pub struct Linearisation {
    pub mach: f64,
    pub kappa: f64,
    pub equilibrium: [f64; 16],
    /// Eigenvalues (re, im), sorted by decreasing real part.
    pub eigenvalues: Vec<(f64, f64)>,
    /// Largest real part: < 0 stable, > 0 unstable.
    pub max_real_part: f64,
}

/// The frozen-mode system at the steady state for α (α' = ξ' = 0), with ξ solving the
/// plunge equation, and the pitch acceleration there.
fn steady(p: &Params, alpha: f64) -> Result<(Aeroelastic, [f64; 16], f64), ModelError> {
    let ic = InitialCondition { alpha, alpha_dot: 0.0, xi: 0.0, xi_dot: 0.0, aero: AeroStart::Steady };
    let mut y = ic.state(p, &Motion::Free, 0.0)?;
    let sys = Aeroelastic::new(p.clone(), Motion::Free, Switching::Events, 0.0, &y, None);
    // Plunge equation at rest: −C_L/(πμ) − (ω̄/U*)² ξ = 0; C_L does not depend on ξ.
    let c_l = sys.loads(0.0, &y).c_l;
    let st = &p.options.structure;
    y[14] = -c_l * p.u_star * p.u_star / (std::f64::consts::PI * st.mu * st.omega_bar * st.omega_bar);
    let mut dy = [0.0; 16];
    sys.rhs(0.0, &y, &mut dy);
    Ok((sys, y, dy[13]))
}

/// The fixed point at the parameters `p` (secant iteration on the pitch equation).
pub fn equilibrium(p: &Params) -> Result<(Aeroelastic, [f64; 16]), StabilityError> {
    if p.options.structure.omega_bar <= 0.0 {
        return Err(StabilityError::NoEquilibrium { residual: f64::NAN });
    }
    let (mut a0, mut a1) = (0.0, -1e-3);
    let mut g0 = steady(p, a0)?.2;
    let mut g1 = steady(p, a1)?.2;
    for _ in 0..60 {
        if g1 == g0 || (a1 - a0).abs() < 1e-17 {
            break;
        }
        let a2 = a1 - g1 * (a1 - a0) / (g1 - g0);
        a0 = a1;
        g0 = g1;
        a1 = a2;
        g1 = steady(p, a1)?.2;
    }
    let (sys, y, _) = steady(p, a1)?;
    let mut dy = [0.0; 16];
    sys.rhs(0.0, &y, &mut dy);
    let residual = dy.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !(residual < 1e-10) {
        return Err(StabilityError::NoEquilibrium { residual });
    }
    Ok((sys, y))
}

/// Central-difference Jacobian of the frozen-mode RHS at y.
pub fn jacobian(sys: &Aeroelastic, y: &[f64; 16]) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(16, 16);
    let (mut fp, mut fm) = ([0.0; 16], [0.0; 16]);
    for c in 0..16 {
        let h = 1e-7 * y[c].abs().max(1e-2);
        let (mut yp, mut ym) = (*y, *y);
        yp[c] += h;
        ym[c] -= h;
        sys.rhs(0.0, &yp, &mut fp);
        sys.rhs(0.0, &ym, &mut fm);
        for r in 0..16 {
            j[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    j
}

/// Eigenvalues of the linearisation at Mach `mach` with model options `opts`.
pub fn linearise(mach: f64, opts: &ModelOptions) -> Result<Linearisation, StabilityError> {
    let p = Params::at_mach(mach, opts)?;
    let kappa = p.kappa();
    let (sys, y) = equilibrium(&p)?;
    let ev = jacobian(&sys, &y).complex_eigenvalues();
    let mut eigenvalues: Vec<(f64, f64)> = ev.iter().map(|z| (z.re, z.im)).collect();
    eigenvalues.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
    let max_real_part = eigenvalues[0].0;
    Ok(Linearisation { mach, kappa, equilibrium: y, eigenvalues, max_real_part })
}

/// The stability margin (largest real part) at (M, κ).
pub fn margin(mach: f64, kappa: f64, base: &ModelOptions) -> Result<f64, StabilityError> {
    Ok(linearise(mach, &base.with_kappa(kappa))?.max_real_part)
}

/// κ for which the fixed point loses stability at M = 0.3107 [D3]: the smallest κ in
/// [0.5, 50] at which the margin turns positive, scanned on a log grid and then bisected
/// to full precision.
pub fn calibrate_kappa(base: &ModelOptions) -> Result<f64, StabilityError> {
    calibrate_kappa_at(MACH_HOPF, base)
}

/// As [`calibrate_kappa`], at any Mach number.
pub fn calibrate_kappa_at(mach: f64, base: &ModelOptions) -> Result<f64, StabilityError> {
    let (lo, hi) = (0.5, 50.0);
    let n = 200;
    let mut prev = (lo, margin(mach, lo, base)?);
    for i in 1..=n {
        let k = lo * crate::math::powf(hi / lo, i as f64 / n as f64);
        let m = margin(mach, k, base)?;
        if prev.1 < 0.0 && m >= 0.0 {
            let (mut a, mut b) = (prev.0, k);
            while b - a > 4.0 * f64::EPSILON * b {
                let c = 0.5 * (a + b);
                if c <= a || c >= b {
                    break;
                }
                if margin(mach, c, base)? < 0.0 { a = c } else { b = c }
            }
            return Ok(0.5 * (a + b));
        }
        prev = (k, m);
    }
    Err(StabilityError::NoCrossing { mach, lo, hi })
}

/// The Mach number at which the margin changes sign for the options' κ, bisected in
/// [m_lo, m_hi] (the Hopf point of the linearisation).
pub fn hopf_mach(base: &ModelOptions, m_lo: f64, m_hi: f64) -> Result<Option<f64>, StabilityError> {
    let (mut a, mut b) = (m_lo, m_hi);
    let (fa, fb) = (linearise(a, base)?.max_real_part, linearise(b, base)?.max_real_part);
    if fa.signum() == fb.signum() {
        return Ok(None);
    }
    let rising = fa < 0.0;
    for _ in 0..60 {
        let c = 0.5 * (a + b);
        let fc = linearise(c, base)?.max_real_part;
        if (fc < 0.0) == rising { a = c } else { b = c }
    }
    Ok(Some(0.5 * (a + b)))
}

/// Mach steps of the scan of [`first_hopf`]: 0.0025 across Table 1 (200 linearisations).
pub const HOPF_SCAN_STEPS: usize = 200;

/// The first loss of stability of the fixed point along Mach ([`first_hopf`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstHopf {
    /// The largest real part at Table 1's lowest Mach number (M = 0.30): < 0 stable there,
    /// so no crossing means stable throughout; > 0 unstable from the start; None: no
    /// equilibrium there.
    pub margin_at_lowest: Option<f64>,
    /// The Mach number of the crossing and the frequency |Im λ| of the critical pair there.
    pub crossing: Option<(f64, f64)>,
}

/// The first loss of stability of the fixed point along Mach, from M = 0.30 up through
/// Table 1's range: the largest real part is scanned in [`HOPF_SCAN_STEPS`] steps, and the
/// first step where it turns from negative to non-negative is bisected by [`hopf_mach`]
/// (the κ calibration's bisection, in Mach instead of κ). No crossing when the fixed point
/// is stable across the whole range, unstable from its start, or has no equilibrium at a
/// Mach number of the scan before a crossing. This is the Hopf curve of a two-parameter
/// map: one call per value of the other parameter.
pub fn first_hopf(opts: &ModelOptions) -> Result<FirstHopf, StabilityError> {
    use crate::model::table1::MACH_COLUMNS;
    let (lo, hi) = (MACH_COLUMNS[0], MACH_COLUMNS[MACH_COLUMNS.len() - 1]);
    let at = |i: usize| lo + (hi - lo) * i as f64 / HOPF_SCAN_STEPS as f64;
    let margin_at = |m: f64| match linearise(m, opts) {
        Ok(l) => Ok(Some(l.max_real_part)),
        Err(StabilityError::NoEquilibrium { .. }) => Ok(None),
        Err(e) => Err(e),
    };
    let first = margin_at(lo)?;
    let none = FirstHopf { margin_at_lowest: first, crossing: None };
    if !first.is_some_and(|g| g < 0.0) {
        return Ok(none);
    }
    for i in 1..=HOPF_SCAN_STEPS {
        let Some(g) = margin_at(at(i))? else { return Ok(none) };
        if g >= 0.0 {
            let m = match hopf_mach(opts, at(i - 1), at(i)) {
                Err(StabilityError::NoEquilibrium { .. }) => None,
                other => other?,
            };
            let crossing = m.map(|m| linearise(m, opts).map(|l| (m, l.eigenvalues[0].1.abs()))).transpose()?;
            return Ok(FirstHopf { margin_at_lowest: first, crossing });
        }
    }
    Ok(none)
}
