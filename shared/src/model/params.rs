//! Every constant the right-hand side needs, built once per (Mach, options) by
//! [`Params::at_mach`]: Table 1 (interpolated, [D2]), the LB constants, compressibility
//! factors, the structure and the airspeed coupling κ [D3].
//!
//! All reciprocals and products the hot path uses are precomputed here, so the RHS does
//! arithmetic only; the names say which equation each factor belongs to.

use super::table1::Table1Row;
use crate::error::ModelError;

/// LB indicial-response constants (docs/model.md §2).
pub mod lb {
    pub const A1: f64 = 0.30;
    pub const A2: f64 = 0.70;
    pub const A3: f64 = 1.50;
    pub const A4: f64 = -0.50;
    pub const B1: f64 = 0.24;
    pub const B2: f64 = 0.53;
    pub const B3: f64 = 0.25;
    pub const B4: f64 = 0.10;
    pub const B5: f64 = 0.50;
    /// Chord-force recovery factor η (eq. 13, 21).
    pub const ETA: f64 = 0.97;
    /// Exponent m = m* of the moment's sine term (eq. 12, 20); 2, so x̂^m is a square.
    pub const M_EXP: i32 = 2;
    /// x10 = 0.7 switches T_f in the reattachment phase (eq. 28).
    pub const F_SWITCH: f64 = 0.7;
}

/// The calibrated default of κ = U*/M [D3]: the value at which the linearised system
/// loses stability at M_H = 0.3107. `lbsweep calibrate` recomputes it, and the test
/// `calibrated_kappa_matches_the_default` checks that it still does.
pub const KAPPA_DEFAULT: f64 = 11.557_898_950_839_242;

/// The Mach number of the paper's Hopf bifurcation, the target of the κ calibration [D3].
pub const MACH_HOPF: f64 = 0.3107;

/// Sign convention of the chord force in eqs. 5–6 [D10].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum ChordForce {
    /// As printed: C_L = C_N cos α − C_C sin α, C_D = C_N sin α + C_C cos α (default).
    #[default]
    Printed,
    /// The usual LB convention, suction forward: C_L = C_N cos α + C_C sin α,
    /// C_D = C_N sin α − C_C cos α. Makes the Hopf subcritical ([D10]).
    Forward,
}

/// Structural parameters (paper §5), nondimensional.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Structure {
    pub mu: f64,
    pub x_alpha: f64,
    pub a_h: f64,
    pub r_alpha: f64,
    pub omega_bar: f64,
    pub zeta_alpha: f64,
    pub zeta_xi: f64,
}

impl Default for Structure {
    fn default() -> Self {
        Structure { mu: 100.0, x_alpha: 0.25, a_h: -0.5, r_alpha: 0.5, omega_bar: 0.8, zeta_alpha: 0.0, zeta_xi: 0.0 }
    }
}

/// How the reduced speed U* = κ·M is fixed [D3].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Airspeed {
    /// κ given directly.
    Kappa(f64),
    /// κ = a / (b ω_α): speed of sound a (m/s), semichord b (m), pitch frequency ω_α (rad/s).
    Dimensional { sound_speed: f64, semichord: f64, omega_alpha: f64 },
}

impl Airspeed {
    pub fn kappa(&self) -> f64 {
        match *self {
            Airspeed::Kappa(k) => k,
            Airspeed::Dimensional { sound_speed, semichord, omega_alpha } => sound_speed / (semichord * omega_alpha),
        }
    }
}

/// Everything about the model that is not the Mach number.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModelOptions {
    pub airspeed: Airspeed,
    pub structure: Structure,
    /// C_M0, moment at zero incidence (paper: −0.004, to break the symmetry).
    pub c_m0: f64,
    /// [D4] keep the circulatory pitch-rate moment C_M^q = −(π/8) b5 β x7 (default on).
    pub pitch_rate_moment: bool,
    /// [D10] sign of the chord force in eqs. 5–6.
    pub chord_force: ChordForce,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            airspeed: Airspeed::Kappa(KAPPA_DEFAULT),
            structure: Structure::default(),
            c_m0: -0.004,
            pitch_rate_moment: true,
            chord_force: ChordForce::Printed,
        }
    }
}

impl ModelOptions {
    pub fn with_kappa(mut self, kappa: f64) -> Self {
        self.airspeed = Airspeed::Kappa(kappa);
        self
    }
}

/// The model's constants at one Mach number, with every factor of the RHS precomputed.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    pub mach: f64,
    pub table: Table1Row,
    pub options: ModelOptions,
    /// β = sqrt(1 − M²).
    pub beta: f64,
    pub k_alpha: f64,
    pub k_q: f64,
    pub k_alpha_m: f64,
    pub k_q_m: f64,
    /// U* = κ M, reduced speed V/(b ω_α) [D3].
    pub u_star: f64,
    pub(crate) c: Coefficients,
}

/// Precomputed factors of the RHS (names: the equation term they multiply).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Coefficients {
    /// Attached-flow poles of eq. 18 in s-units [D1]: x_i' = −pole_i x_i + input.
    pub pole: [f64; 8],
    /// C_N^C = cnc1 x1 + cnc2 x2 (eq. 15).
    pub cnc1: f64,
    pub cnc2: f64,
    pub four_over_m: f64,
    pub one_over_m: f64,
    /// C_M^I factors (eq. 16): −A3/M, −A4/M, −7/(12M).
    pub cmi5: f64,
    pub cmi6: f64,
    pub cmi8: f64,
    /// C_M^q = cmq x7 ([D4]; 0 when switched off).
    pub cmq: f64,
    pub inv_t_p: f64,
    pub inv_c_n_alpha: f64,
    pub inv_s1: f64,
    pub inv_s2: f64,
    pub inv_x12_time: f64,
    /// η / C_Nα (eq. 21).
    pub cc_factor: f64,
    /// ±1: sign of C_C in C_L [D10].
    pub chord_sign: f64,
    pub pi_over_t_vl: f64,
    /// Structure (docs/model.md §6): inverse mass matrix and the right-hand side factors.
    pub minv: [[f64; 2]; 2],
    pub lift_factor: f64,
    pub plunge_damp: f64,
    pub plunge_stiff: f64,
    pub normal_factor: f64,
    pub moment_factor: f64,
    pub pitch_damp: f64,
    pub pitch_stiff: f64,
    pub pitch_arm: f64,
}

fn finite(name: &'static str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() { Ok(value) } else { Err(ModelError::NonFinite { name, value }) }
}

/// The largest κ accepted (see [`Params::at_mach`]).
pub const MAX_KAPPA: f64 = 1000.0;

fn positive(name: &'static str, value: f64) -> Result<f64, ModelError> {
    finite(name, value)?;
    if value > 0.0 { Ok(value) } else { Err(ModelError::OutOfDomain { name, value, requirement: "> 0" }) }
}

fn non_negative(name: &'static str, value: f64) -> Result<f64, ModelError> {
    finite(name, value)?;
    if value >= 0.0 { Ok(value) } else { Err(ModelError::OutOfDomain { name, value, requirement: ">= 0" }) }
}

/// The physical range of each structural parameter and of C_M0, beyond the signs that
/// [`Params::at_mach`] checks first: (name, value, largest |value|, the rule as told).
/// Wide enough for any aerofoil section (the paper's μ = 100, r_α = 0.5, a_h = −0.5,
/// ω̄ = 0.8, ζ = 0, C_M0 = −0.004) and for the vacuum limit μ → ∞ that the structure's
/// analytic tests take (μ = 1e12), tight enough that no value integrates to nonsense
/// (μ = 1e300 or a_h = 1e10 would, rather than fail).
fn physical_bounds(o: &ModelOptions) -> [(&'static str, f64, f64, &'static str); 7] {
    let s = &o.structure;
    [
        ("mu", s.mu, 1e12, "in (0, 1e12] (the mass ratio m / (pi rho b^2); 1e12 is the section in vacuum)"),
        ("r_alpha", s.r_alpha, 5.0, "in (0, 5] (the radius of gyration, semichords)"),
        ("a_h", s.a_h, 1.0, "in [-1, 1] (the elastic axis on the chord, semichords from mid-chord)"),
        ("omega_bar", s.omega_bar, 10.0, "in [0, 10] (the frequency ratio omega_xi / omega_alpha)"),
        ("zeta_alpha", s.zeta_alpha, 1.0, "in [0, 1] (a damping ratio, at most critical)"),
        ("zeta_xi", s.zeta_xi, 1.0, "in [0, 1] (a damping ratio, at most critical)"),
        ("c_m0", o.c_m0, 0.5, "in [-0.5, 0.5] (the moment coefficient at zero incidence)"),
    ]
}

impl Params {
    /// Builds the constants at Mach `mach`. Errors (never panics, never extrapolates):
    /// Mach outside Table 1 [D2], non-finite inputs, κ outside (0, 1000], μ ≤ 0, r_α ≤ 0,
    /// negative damping or frequency ratio, a value outside its physical range
    /// ([`physical_bounds`]), and a mass matrix with det = 1 − x_α²/r_α² ≤ 0 (§6).
    pub fn at_mach(mach: f64, options: &ModelOptions) -> Result<Params, ModelError> {
        use lb::*;
        let table = Table1Row::at_mach(mach)?;
        let st = &options.structure;
        let kappa = positive("kappa", options.airspeed.kappa())?;
        // U* = κ M is the reduced speed (a few units here): κ past 1000 is no aerofoil in
        // air, and U* that large overflows the structure's forcing into NaN.
        if kappa > MAX_KAPPA {
            return Err(ModelError::OutOfDomain {
                name: "kappa",
                value: kappa,
                requirement: "<= 1000 (U* = kappa M, the reduced speed)",
            });
        }
        if let Airspeed::Dimensional { sound_speed, semichord, omega_alpha } = options.airspeed {
            positive("sound_speed", sound_speed)?;
            positive("semichord", semichord)?;
            positive("omega_alpha", omega_alpha)?;
        }
        positive("mu", st.mu)?;
        positive("r_alpha", st.r_alpha)?;
        finite("x_alpha", st.x_alpha)?;
        finite("a_h", st.a_h)?;
        non_negative("omega_bar", st.omega_bar)?;
        non_negative("zeta_alpha", st.zeta_alpha)?;
        non_negative("zeta_xi", st.zeta_xi)?;
        finite("c_m0", options.c_m0)?;
        for (name, value, hi, requirement) in physical_bounds(options) {
            if !(value.abs() <= hi) {
                return Err(ModelError::OutOfDomain { name, value, requirement });
            }
        }
        let det = 1.0 - st.x_alpha * st.x_alpha / (st.r_alpha * st.r_alpha);
        if !(det > 0.0) {
            return Err(ModelError::SingularMassMatrix { det, x_alpha: st.x_alpha, r_alpha: st.r_alpha });
        }

        let m = mach;
        let beta2 = 1.0 - m * m;
        let beta = beta2.sqrt();
        let pi = std::f64::consts::PI;
        let ab = A1 * B1 + A2 * B2;
        let k_alpha = 0.75 / ((1.0 - m) + pi * beta2 * m * m * ab);
        let k_q = 0.75 / ((1.0 - m) + 2.0 * pi * beta2 * m * m * ab);
        let k_alpha_m = (A3 * B4 + A4 * B3) / (B3 * B4 * (1.0 - m));
        let k_q_m = 7.0 / (15.0 * (1.0 - m) + 3.0 * pi * beta * m * m * B5);
        let u_star = kappa * m;

        // [D1] eq. 18 in s: T_I = 2M, and the 2V/c factors of a11, a22, a77 drop out.
        let pole = [
            B1 * beta2,
            B2 * beta2,
            1.0 / (2.0 * m * k_alpha),
            1.0 / (2.0 * m * k_q),
            1.0 / (2.0 * m * B3 * k_alpha_m),
            1.0 / (2.0 * m * B4 * k_alpha_m),
            B5 * beta2,
            1.0 / (2.0 * m * k_q_m),
        ];
        let r2 = st.r_alpha * st.r_alpha;
        let pmu = pi * st.mu;
        let c = Coefficients {
            pole,
            cnc1: table.c_n_alpha * beta2 * A1 * B1,
            cnc2: table.c_n_alpha * beta2 * A2 * B2,
            four_over_m: 4.0 / m,
            one_over_m: 1.0 / m,
            cmi5: -A3 / m,
            cmi6: -A4 / m,
            cmi8: -7.0 / (12.0 * m),
            cmq: if options.pitch_rate_moment { -(pi / 8.0) * B5 * beta } else { 0.0 },
            inv_t_p: 1.0 / table.t_p,
            inv_c_n_alpha: 1.0 / table.c_n_alpha,
            inv_s1: 1.0 / table.s1,
            inv_s2: 1.0 / table.s2,
            inv_x12_time: 1.0 / (0.63 * table.t_f0),
            cc_factor: ETA / table.c_n_alpha,
            chord_sign: match options.chord_force {
                ChordForce::Printed => -1.0,
                ChordForce::Forward => 1.0,
            },
            pi_over_t_vl: pi / table.t_vl,
            minv: [[1.0 / det, -st.x_alpha / det], [-st.x_alpha / (r2 * det), 1.0 / det]],
            lift_factor: -1.0 / pmu,
            plunge_damp: -2.0 * st.zeta_xi * st.omega_bar / u_star,
            plunge_stiff: -(st.omega_bar / u_star).powi(2),
            normal_factor: (0.5 + st.a_h) / (pmu * r2),
            moment_factor: 2.0 / (pmu * r2),
            pitch_damp: -2.0 * st.zeta_alpha / u_star,
            pitch_stiff: -1.0 / (u_star * u_star),
            pitch_arm: 0.5 + st.a_h,
        };
        Ok(Params { mach, table, options: *options, beta, k_alpha, k_q, k_alpha_m, k_q_m, u_star, c })
    }

    /// A short fingerprint of the parameters (Table 1 and every option; not the Mach
    /// number): results of different parameters never share one. The tables carry it as
    /// `model_fingerprint`; the code that computed them is the build fingerprint
    /// (`protocol::build_fingerprint`).
    pub fn parameters_fingerprint(&self) -> String {
        parameters_fingerprint(&self.options)
    }

    /// κ = U*/M in force [D3].
    pub fn kappa(&self) -> f64 {
        self.u_star / self.mach
    }
}

/// The fingerprint of the parameters (Table 1 and `options`), FNV-1a over their debug form.
pub fn parameters_fingerprint(options: &ModelOptions) -> String {
    crate::codec::fingerprint(format!("{:?}|{:?}", super::table1::TABLE1, options).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn singular_structure_is_an_error() {
        let mut o = ModelOptions::default();
        o.structure.x_alpha = 0.5; // = r_alpha: det = 0
        let e = Params::at_mach(0.31, &o).unwrap_err();
        assert!(matches!(e, ModelError::SingularMassMatrix { .. }), "{e}");
        o.structure.x_alpha = -0.7;
        assert!(Params::at_mach(0.31, &o).is_err());
    }

    #[test]
    fn bad_values_are_errors_naming_the_parameter() {
        let o = ModelOptions::default().with_kappa(f64::NAN);
        assert!(Params::at_mach(0.31, &o).unwrap_err().to_string().contains("kappa"));
        let o = ModelOptions::default().with_kappa(-1.0);
        assert!(Params::at_mach(0.31, &o).unwrap_err().to_string().contains("kappa"));
        let o = ModelOptions::default().with_kappa(1e300);
        assert!(Params::at_mach(0.31, &o).unwrap_err().to_string().contains("<= 1000"));
        let mut o = ModelOptions::default();
        o.structure.mu = 0.0;
        assert!(Params::at_mach(0.31, &o).unwrap_err().to_string().contains("mu"));
        assert!(Params::at_mach(0.81, &ModelOptions::default()).is_err());
    }

    #[test]
    fn compressibility_factors_match_their_formulas_at_m_03() {
        let p = Params::at_mach(0.3, &ModelOptions::default()).unwrap();
        let b2 = 1.0 - 0.09;
        let ab = 0.3 * 0.24 + 0.7 * 0.53;
        let pi = std::f64::consts::PI;
        assert!((p.k_alpha - 0.75 / (0.7 + pi * b2 * 0.09 * ab)).abs() < 1e-15);
        assert!((p.k_alpha_m - (1.5 * 0.1 - 0.5 * 0.25) / (0.25 * 0.1 * 0.7)).abs() < 1e-12);
        assert!((p.u_star - 0.3 * KAPPA_DEFAULT).abs() < 1e-12);
        // Dimensional airspeed gives κ = a/(b ω_α).
        let o = ModelOptions {
            airspeed: Airspeed::Dimensional { sound_speed: 340.0, semichord: 0.5, omega_alpha: 100.0 },
            ..ModelOptions::default()
        };
        assert!((Params::at_mach(0.3, &o).unwrap().kappa() - 6.8).abs() < 1e-12);
    }
}
