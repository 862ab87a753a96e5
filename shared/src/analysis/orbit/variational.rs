//! The variational equations of the switching flow, and the saltation matrices that carry
//! them across its events.
//!
//! **The extended state.** The frozen-mode right-hand side depends on s only through the
//! vortex clock τ_v = s − s_shed (C_M^v, eq. 31, and the window guards; the motion is
//! free), so with τ_v as a 17th coordinate (τ_v' = 1, reset to 0 at a shedding [D8]) the
//! flow is autonomous and a periodic orbit is a closed curve in 17 dimensions.
//!
//! **Between events** the perturbation Φ (17 × 17) obeys Φ' = A Φ with
//! A = [[∂f/∂y, ∂f/∂τ_v], [0, 0]]: the clock row of Φ is constant, and only the 16 × 17
//! upper block is integrated, alongside the states and with the same steps (its
//! components share the error control, so the steps resolve Φ too). ∂f/∂y and ∂f/∂τ_v
//! are central differences of the frozen-mode RHS, whose formulas are fixed within a mode;
//! the kinks inside a mode (x̂ = max(x10, x12), the branch and the zero of |α_f| in
//! eq. 10) are located as events by the flow, so no step straddles one.
//!
//! **At an event** on the guard g(y, τ_v) = 0, hit with field f⁻ and left with f⁺, after the
//! reset R (a shedding sets τ_v = 0), Φ⁺ = S Φ⁻ with the saltation matrix
//!
//!   S = DR + (f⁺ − DR f⁻) ∇gᵀ / (∇g · f⁻),
//!
//! the first-order effect of the perturbed trajectory reaching the surface δt = −∇g·δz/∇g·f⁻
//! earlier or later (for the window edges, guards in time, ∇g is the clock's unit vector).
//! When f⁺ = f⁻ and R = I, S = I.

use nalgebra::{DMatrix, DVector};

use crate::model::Aeroelastic;
use crate::ode::{Crossing, System};

/// The extended state: 16 model states and τ_v.
pub const DIM: usize = 17;
/// The clock's place in the extended state.
pub const CLOCK: usize = 16;
/// The integrated state: the 16 states and the upper 16 × 17 block of Φ (row-major).
pub const N: usize = 16 + 16 * DIM;

/// Central-difference step for state component `c` at value `v`: ~ε^(1/3) relative, so
/// that truncation (h²) and rounding (ε/h) errors are both ~1e-10 of the entry.
#[inline]
fn fd_step(v: f64) -> f64 {
    6e-6 * v.abs().max(0.1)
}

/// The frozen-mode derivatives at (s, y): ∂f/∂y (row-major 16 × 16) and ∂f/∂τ_v.
pub fn derivatives(model: &Aeroelastic, s: f64, y: &[f64; 16]) -> ([[f64; 16]; 16], [f64; 16]) {
    let mut j = [[0.0; 16]; 16];
    let (mut fp, mut fm) = ([0.0; 16], [0.0; 16]);
    for c in 0..16 {
        let h = fd_step(y[c]);
        let (mut yp, mut ym) = (*y, *y);
        yp[c] += h;
        ym[c] -= h;
        let h2 = yp[c] - ym[c];
        model.rhs(s, &yp, &mut fp);
        model.rhs(s, &ym, &mut fm);
        for r in 0..16 {
            j[r][c] = (fp[r] - fm[r]) / h2;
        }
    }
    let mut ju = [0.0; 16];
    if model.tau_v(s).is_finite() {
        // s enters only through τ_v (free motion): ∂f/∂τ_v = ∂f/∂s at a frozen mode.
        let h = fd_step(model.tau_v(s)).max(1e-5);
        model.rhs(s + h, y, &mut fp);
        model.rhs(s - h, y, &mut fm);
        for r in 0..16 {
            ju[r] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    (j, ju)
}

/// The augmented right-hand side: f(y) and Φ' = A Φ (module doc).
pub fn rhs(model: &Aeroelastic, clock_row: &[f64; DIM], s: f64, z: &[f64; N], dz: &mut [f64; N]) {
    let y = head(z);
    let mut f = [0.0; 16];
    model.rhs(s, y, &mut f);
    dz[..16].copy_from_slice(&f);
    let (j, ju) = derivatives(model, s, y);
    let phi = &z[16..];
    for r in 0..16 {
        let jr = &j[r];
        for c in 0..DIM {
            let mut acc = ju[r] * clock_row[c];
            for k in 0..16 {
                acc += jr[k] * phi[k * DIM + c];
            }
            dz[16 + r * DIM + c] = acc;
        }
    }
}

/// The full Φ (17 × 17) from an augmented state and the clock row.
pub fn phi(z: &[f64; N], clock_row: &[f64; DIM]) -> DMatrix<f64> {
    DMatrix::from_fn(DIM, DIM, |r, c| if r == CLOCK { clock_row[c] } else { z[16 + r * DIM + c] })
}

/// Writes Φ back into an augmented state and the clock row.
pub fn set_phi(m: &DMatrix<f64>, z: &mut [f64; N], clock_row: &mut [f64; DIM]) {
    for r in 0..DIM {
        for c in 0..DIM {
            if r == CLOCK {
                clock_row[c] = m[(r, c)];
            } else {
                z[16 + r * DIM + c] = m[(r, c)];
            }
        }
    }
}

/// The extended field (f, τ_v' = 1) of a mode at (s, y).
pub fn field(model: &Aeroelastic, s: f64, y: &[f64; 16]) -> DVector<f64> {
    let mut f = [0.0; 16];
    model.rhs(s, y, &mut f);
    DVector::from_fn(DIM, |i, _| if i == CLOCK { 1.0 } else { f[i] })
}

/// Why a saltation matrix does not exist.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "guard {guard} is met tangentially at s = {s} (grad g . f = {rate:e}): a grazing point, where the flow is not differentiable"
)]
pub struct Tangency {
    pub guard: &'static str,
    pub s: f64,
    pub rate: f64,
}

/// The gradient of guard `k` in the mode of `pre` at (s, y), in the extended state.
fn guard_gradient(pre: &Aeroelastic, k: usize, s: f64, y: &[f64; 16]) -> DVector<f64> {
    use crate::ode::Hybrid;
    let mut g = DVector::zeros(DIM);
    for c in 0..16 {
        let h = fd_step(y[c]);
        let (mut yp, mut ym) = (*y, *y);
        yp[c] += h;
        ym[c] -= h;
        g[c] = (pre.guard(k, s, &yp) - pre.guard(k, s, &ym)) / (yp[c] - ym[c]);
    }
    if pre.tau_v(s).is_finite() {
        let h = 1e-5;
        g[CLOCK] = (pre.guard(k, s + h, y) - pre.guard(k, s - h, y)) / (2.0 * h);
    }
    g
}

/// The saltation matrix of the event `c` at (s, y), from the system before (`pre`) and
/// after (`post`) it (module doc). A shedding (τ_v reset, detected as τ_v = 0 after and
/// not before) has DR = I with the clock row zero.
pub fn saltation(pre: &Aeroelastic, post: &Aeroelastic, s: f64, y: &[f64; 16], c: &Crossing) -> Result<DMatrix<f64>, Tangency> {
    let fm = field(pre, s, y);
    let fp = field(post, s, y);
    let mut dr = DMatrix::identity(DIM, DIM);
    if post.tau_v(s) == 0.0 && pre.tau_v(s) != 0.0 {
        dr[(CLOCK, CLOCK)] = 0.0;
    }
    let jump = &fp - &dr * &fm;
    if jump.iter().all(|v| *v == 0.0) {
        // The field is the same function on both sides (only a gate of no effect moved):
        // the surface's normal does not matter, and it may be met at any angle.
        return Ok(dr);
    }
    let grad = guard_gradient(pre, c.guard, s, y);
    saltation_matrix(&fm, &fp, &dr, &grad).map_err(|rate| Tangency {
        guard: crate::model::Guard::from_index(c.guard).name(),
        s,
        rate,
    })
}

/// S = DR + (f⁺ − DR f⁻) ∇gᵀ / (∇g · f⁻) for a surface with normal `grad` met with field
/// `fm` and left with `fp` after a reset with Jacobian `dr`, in any dimension; Err(∇g·f⁻)
/// when the surface is met tangentially (|∇g·f⁻| ≤ 1e-12 |∇g| |f⁻|).
pub fn saltation_matrix(
    fm: &DVector<f64>,
    fp: &DVector<f64>,
    dr: &DMatrix<f64>,
    grad: &DVector<f64>,
) -> Result<DMatrix<f64>, f64> {
    let rate = grad.dot(fm);
    if !(rate.abs() > 1e-12 * grad.norm() * fm.norm()) {
        return Err(rate);
    }
    Ok(dr + (fp - dr * fm) * grad.transpose() / rate)
}

/// The model's states, the first 16 components of an augmented state.
#[inline]
pub fn head<const N: usize>(z: &[f64; N]) -> &[f64; 16] {
    z[..16].try_into().expect("an augmented state starts with the 16 model states")
}
