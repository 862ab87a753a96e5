//! What bounds an explicit step: DOPRI5's linear stability bound at a state, from the
//! eigenvalues of the frozen-mode Jacobian (`lbsweep bench --steps` compares the steps
//! taken with it). The bound of one eigenvalue λ is the largest h with |R(hλ)| ≤ 1, R the
//! method's stability polynomial, found by bisection along λ's ray; the state's bound is
//! the smallest over its eigenvalues, and the state the binding eigenvector weighs most
//! names the mode.

use nalgebra::{Complex, DMatrix, DVector};

use super::orbit::variational::derivatives;
use crate::model::Aeroelastic;

/// |R(z)| of DOPRI5 (Dormand–Prince 5(4), the 5th-order solution): the degree-5 Taylor
/// polynomial of e^z plus z⁶/600.
pub fn dopri5_amplification(z: Complex<f64>) -> f64 {
    let mut term = Complex::new(1.0, 0.0);
    let mut sum = term;
    for k in 1..=5 {
        term *= z / k as f64;
        sum += term;
    }
    (sum + z.powi(6) / 600.0).norm()
}

/// The largest h with |R(hλ)| ≤ 1 along λ's ray; ∞ for a mode that does not decay (its
/// step is accuracy's business). The stable region reaches |z| = 3.31 on the negative
/// real axis and lies within |z| ≤ 6.
pub fn eigenvalue_bound(l: Complex<f64>) -> f64 {
    if l.re >= 0.0 || l.norm() < 1e-12 {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0.0, 6.0 / l.norm());
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if dopri5_amplification(l * mid) <= 1.0 { lo = mid } else { hi = mid }
    }
    lo
}

/// DOPRI5's stability bound at (s, y) of `model`'s current mode, and the state (0-based)
/// its binding eigenvector weighs most; None when no mode decays.
pub fn step_bound(model: &Aeroelastic, s: f64, y: &[f64; 16]) -> Option<(f64, usize)> {
    let (j, _) = derivatives(model, s, y);
    let m = DMatrix::from_fn(16, 16, |r, c| j[r][c]);
    let (h, lam) = m
        .complex_eigenvalues()
        .iter()
        .map(|l| (eigenvalue_bound(*l), *l))
        .fold((f64::INFINITY, Complex::new(0.0, 0.0)), |a, b| if b.0 < a.0 { b } else { a });
    if !h.is_finite() {
        return None;
    }
    // The binding mode's state: inverse iteration near its eigenvalue's real part (the
    // fast attached-flow poles are real).
    let shifted = &m - DMatrix::identity(16, 16) * (lam.re * (1.0 + 1e-9));
    let inv = shifted.try_inverse()?;
    let mut v = DVector::from_element(16, 1.0);
    for _ in 0..3 {
        v = &inv * &v;
        v /= v.amax().max(1e-300);
    }
    Some((h, v.iamax()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_real_axis_bound_is_dopri5_s() {
        // The stable interval of DOPRI5 on the negative real axis ends at z ≈ −3.3066.
        let h = eigenvalue_bound(Complex::new(-1.0, 0.0));
        assert!((h - 3.3066).abs() < 1e-3, "{h}");
        assert!((eigenvalue_bound(Complex::new(-10.0, 0.0)) - h / 10.0).abs() < 1e-9);
        assert_eq!(eigenvalue_bound(Complex::new(0.1, 1.0)), f64::INFINITY);
        // Inside |R| < 1, on the boundary 1.
        assert!(dopri5_amplification(Complex::new(-1.0, 0.0)) < 1.0);
        assert!((dopri5_amplification(Complex::new(-h, 0.0)) - 1.0).abs() < 1e-9);
    }
}
