//! The motion that drives the aerodynamics: free (α, α', ξ, ξ' from the state, x13–x16)
//! or prescribed as functions of s, and the LB inputs α̂ and q built from it (eqs. 37–38).
//!
//! Prescribed motion bypasses the structure equations (docs/model.md §6); it is how the LB
//! model is validated on forced-pitch hysteresis loops.

/// `mean + amplitude · sin(k s + phase)`, with k the reduced frequency per semichord.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Harmonic {
    pub mean: f64,
    pub amplitude: f64,
    pub k: f64,
    pub phase: f64,
}

impl Harmonic {
    pub fn constant(value: f64) -> Self {
        Harmonic { mean: value, amplitude: 0.0, k: 0.0, phase: 0.0 }
    }

    /// (value, d/ds, d²/ds²) at s.
    #[inline]
    pub fn eval(&self, s: f64) -> (f64, f64, f64) {
        if self.amplitude == 0.0 {
            return (self.mean, 0.0, 0.0);
        }
        let (sn, cs) = crate::math::sin_cos(self.k * s + self.phase);
        (self.mean + self.amplitude * sn, self.amplitude * self.k * cs, -self.amplitude * self.k * self.k * sn)
    }
}

/// Where α, ξ and their rates come from.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum Motion {
    /// The aeroelastic system: structure equations of docs/model.md §6.
    #[default]
    Free,
    /// α(s), ξ(s) given; x13–x16 then integrate the prescribed rates.
    Prescribed { alpha: Harmonic, xi: Harmonic },
}

/// α, α', ξ, ξ' at one instant, with sin α and cos α (shared by eq. 37 and eqs. 5–6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    pub alpha: f64,
    pub alpha_dot: f64,
    pub xi: f64,
    pub xi_dot: f64,
    pub sin_a: f64,
    pub cos_a: f64,
    /// Prescribed accelerations (α'', ξ''), when the motion is prescribed.
    pub prescribed_accel: Option<(f64, f64)>,
}

impl Motion {
    #[inline]
    pub fn at(&self, s: f64, y: &[f64; 16]) -> Kinematics {
        let (alpha, alpha_dot, xi, xi_dot, acc) = match self {
            Motion::Free => (y[12], y[13], y[14], y[15], None),
            Motion::Prescribed { alpha, xi } => {
                let (a, ad, add) = alpha.eval(s);
                let (x, xd, xdd) = xi.eval(s);
                (a, ad, x, xd, Some((add, xdd)))
            }
        };
        let (sin_a, cos_a) = crate::math::sin_cos(alpha);
        Kinematics { alpha, alpha_dot, xi, xi_dot, sin_a, cos_a, prescribed_accel: acc }
    }
}

/// α̂ (eq. 37) and q (eq. 38, accelerations neglected as the paper does, docs/model.md §3).
///
/// With a_h = −0.5 (the default, the axis at
/// the quarter chord) the arm 0.5 + a_h is exactly 0 and docs/model.md §3 reduces to
/// α̂ = α + atan ξ', q = 2α', which [`lb_inputs_quarter_chord`] computes without the
/// atan2; any other a_h takes the general formula [`lb_inputs_general`].
#[inline]
pub fn lb_inputs(k: &Kinematics, a_h: f64) -> (f64, f64) {
    if 0.5 + a_h == 0.0 { lb_inputs_quarter_chord(k) } else { lb_inputs_general(k, a_h) }
}

/// Eqs. 37–38 as docs/model.md §3 prints them, for any a_h:
/// α̂ = atan2(sin α + ξ' cos α + α'(a_h + 0.5), cos α − ξ' sin α), q = 2α'N/D.
#[inline]
pub fn lb_inputs_general(k: &Kinematics, a_h: f64) -> (f64, f64) {
    let arm = 0.5 + a_h;
    let num = k.sin_a + k.xi_dot * k.cos_a;
    let alpha_hat = crate::math::atan2(num + k.alpha_dot * arm, k.cos_a - k.xi_dot * k.sin_a);
    let w = k.alpha_dot * arm;
    let base = 1.0 + k.xi_dot * k.xi_dot;
    let q = 2.0 * k.alpha_dot * (base + w * num) / (base + 2.0 * w * num + w * w);
    (alpha_hat, q)
}

/// Eqs. 37–38 for a_h = −0.5 (arm 0.5 + a_h = 0): α̂ = α + atan ξ' and q = 2α', exactly.
///
/// Proof, from docs/model.md §3 (eq. 37) with the arm term zero:
/// α̂ = atan2(sin α + ξ' cos α, cos α − ξ' sin α). Put φ = atan ξ' ∈ (−π/2, π/2), so
/// ξ' = sin φ / cos φ with cos φ > 0. Then
/// sin α + ξ' cos α = (sin α cos φ + cos α sin φ) / cos φ = sin(α + φ) / cos φ and
/// cos α − ξ' sin α = (cos α cos φ − sin α sin φ) / cos φ = cos(α + φ) / cos φ.
/// atan2 is unchanged when both arguments are scaled by the same positive factor
/// (1 / cos φ), so α̂ = atan2(sin(α + φ), cos(α + φ)) = α + φ, reduced to atan2's range
/// (−π, π] (the wrap below; it never acts for |α| < π/2). For q (eq. 38) w = α'·0 = 0, so
/// N = D = 1 + ξ'² and q = 2α'. The two paths agree to rounding (tested).
#[inline]
pub fn lb_inputs_quarter_chord(k: &Kinematics) -> (f64, f64) {
    use std::f64::consts::{PI, TAU};
    let mut alpha_hat = k.alpha + crate::math::atan(k.xi_dot);
    if alpha_hat > PI {
        alpha_hat -= TAU;
    } else if alpha_hat <= -PI {
        alpha_hat += TAU;
    }
    (alpha_hat, 2.0 * k.alpha_dot)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kin(alpha: f64, alpha_dot: f64, xi_dot: f64) -> Kinematics {
        let (sin_a, cos_a) = alpha.sin_cos();
        Kinematics { alpha, alpha_dot, xi: 0.0, xi_dot, sin_a, cos_a, prescribed_accel: None }
    }

    #[test]
    fn default_elastic_axis_reduces_to_alpha_plus_atan_xi_dot() {
        // docs/model.md §3: with a_h = −0.5, α̂ = α + atan ξ' and q = 2α'.
        for &(a, ad, xd) in &[(0.1, 0.02, 0.05), (-0.3, -0.1, 0.2), (0.0, 0.0, -0.4)] {
            let (ah, q) = lb_inputs(&kin(a, ad, xd), -0.5);
            assert!((ah - (a + f64::atan(xd))).abs() < 1e-14, "{ah}");
            assert!((q - 2.0 * ad).abs() < 1e-15);
        }
    }

    #[test]
    fn quarter_chord_path_agrees_with_the_general_formula() {
        // Where both apply (a_h = −0.5), the atan-free path and eq. 37 as printed agree to
        // rounding, over a wide range of α, α', ξ' (both signs, large rates, |α| near π).
        let mut worst = 0.0f64;
        for i in 0..=40 {
            let a = -3.1 + 6.2 * i as f64 / 40.0;
            for &ad in &[-2.0, -0.1, 0.0, 0.03, 1.5] {
                for &xd in &[-50.0, -1.0, -0.2, 0.0, 1e-9, 0.4, 3.0, 80.0] {
                    let k = kin(a, ad, xd);
                    let (fast, qf) = lb_inputs_quarter_chord(&k);
                    let (general, qg) = lb_inputs_general(&k, -0.5);
                    // Compare as angles (a sum just past ±π wraps in both).
                    let d = (fast - general + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
                    worst = worst.max(d.abs());
                    assert!(d.abs() < 1e-14, "α {a}, α' {ad}, ξ' {xd}: {fast} vs {general}");
                    assert!((-std::f64::consts::PI..=std::f64::consts::PI).contains(&fast));
                    assert!((qf - qg).abs() <= 1e-15 * qg.abs(), "{qf} vs {qg}");
                    assert_eq!(lb_inputs(&k, -0.5), (fast, qf), "a_h = −0.5 takes the quarter-chord path");
                }
            }
        }
        assert!(worst < 1e-14, "{worst}");
        // Any other a_h takes the general formula.
        let k = kin(0.2, 0.1, 0.3);
        assert_eq!(lb_inputs(&k, -0.4), lb_inputs_general(&k, -0.4));
        assert_ne!(lb_inputs(&k, -0.4).0, lb_inputs_quarter_chord(&k).0);
    }

    #[test]
    fn pure_pitch_rate_about_quarter_chord() {
        // a_h = −0.5 + 0.5 = 0 means the axis at mid-chord: α̂ adds α'·0.5 inside the atan.
        let (ah, _) = lb_inputs(&kin(0.0, 0.1, 0.0), 0.0);
        assert!((ah - 0.05f64.atan()).abs() < 1e-15);
    }

    #[test]
    fn harmonic_derivatives() {
        let h = Harmonic { mean: 0.1, amplitude: 0.2, k: 0.3, phase: 0.4 };
        let (v, d, dd) = h.eval(2.0);
        let e = 1e-5;
        let (vp, dp, _) = h.eval(2.0 + e);
        let (vm, dm, _) = h.eval(2.0 - e);
        assert!((d - (vp - vm) / (2.0 * e)).abs() < 1e-9);
        assert!((dd - (dp - dm) / (2.0 * e)).abs() < 1e-9);
        assert!((v - (0.1 + 0.2 * (1.0f64).sin())).abs() < 1e-15);
    }
}
