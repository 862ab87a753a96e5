//! The Kirchhoff separation point f(z, α1) of eq. 10, and the break angle α1 (eqs. 27, 29).

/// f(z, α1) = 1 − 0.3 exp((|z| − α1)/S1) for |z| ≤ α1, else 0.04 + 0.66 exp((α1 − |z|)/S2)
/// (eq. 10; continuous at |z| = α1 where f = 0.7). `inv_s1`, `inv_s2` are 1/S1, 1/S2.
#[inline]
pub fn kirchhoff_f(z: f64, alpha1: f64, inv_s1: f64, inv_s2: f64) -> f64 {
    let d = z.abs() - alpha1;
    if d <= 0.0 { 1.0 - 0.3 * crate::math::exp(d * inv_s1) } else { 0.04 + 0.66 * crate::math::exp(-d * inv_s2) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuous_at_the_break_and_limits() {
        let (a1, s1, s2) = (0.25, 0.0262, 0.0201);
        let lo = kirchhoff_f(a1 - 1e-12, a1, 1.0 / s1, 1.0 / s2);
        let hi = kirchhoff_f(a1 + 1e-12, a1, 1.0 / s1, 1.0 / s2);
        assert!((lo - 0.7).abs() < 1e-9 && (hi - 0.7).abs() < 1e-9);
        assert!((kirchhoff_f(0.0, a1, 1.0 / s1, 1.0 / s2) - (1.0 - 0.3 * (-a1 / s1).exp())).abs() < 1e-15);
        assert!((kirchhoff_f(10.0, a1, 1.0 / s1, 1.0 / s2) - 0.04).abs() < 1e-12);
        // Even in z.
        assert_eq!(kirchhoff_f(-0.3, a1, 1.0 / s1, 1.0 / s2), kirchhoff_f(0.3, a1, 1.0 / s1, 1.0 / s2));
    }
}
