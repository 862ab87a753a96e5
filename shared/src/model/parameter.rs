//! The model's scalar parameters by name, so that a sweep can vary any of them: the Mach
//! number (through Table 1, [D2]) and every quantity `[model]` can set once — the
//! airspeed coupling κ [D3], C_M0, and the structure of docs/model.md §6 (μ, x_α, a_h,
//! r_α, ω̄, ζ_α, ζ_ξ).
//!
//! A run's model is the sweep's [`ModelOptions`] with its point's values written over it
//! ([`Parameter::set`]); the Mach number stays the run's own (`PlannedRun::mach`), so
//! [`Parameter::Mach`] is never an override. Whether a value makes physical sense is
//! [`Params::at_mach`]'s decision (μ > 0, r_α > 0, ζ ≥ 0, |x_α| < r_α, 0 < κ ≤ 1000, each in its physical range, …):
//! one rule, whichever way the value arrived.

use serde::{Deserialize, Serialize};

use super::params::{Airspeed, ModelOptions};

/// A parameter a sweep can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Parameter {
    Mach,
    Kappa,
    CM0,
    Mu,
    XAlpha,
    AH,
    RAlpha,
    OmegaBar,
    ZetaAlpha,
    ZetaXi,
}

impl Parameter {
    /// Every parameter, in the order of `[model]`'s keys (Mach first).
    pub const ALL: [Parameter; 10] = [
        Parameter::Mach,
        Parameter::Kappa,
        Parameter::CM0,
        Parameter::Mu,
        Parameter::XAlpha,
        Parameter::AH,
        Parameter::RAlpha,
        Parameter::OmegaBar,
        Parameter::ZetaAlpha,
        Parameter::ZetaXi,
    ];

    /// The key: the sweep file's `[model]` key (and column name of the tables).
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Mach => "mach",
            Parameter::Kappa => "kappa",
            Parameter::CM0 => "c_m0",
            Parameter::Mu => "mu",
            Parameter::XAlpha => "x_alpha",
            Parameter::AH => "a_h",
            Parameter::RAlpha => "r_alpha",
            Parameter::OmegaBar => "omega_bar",
            Parameter::ZetaAlpha => "zeta_alpha",
            Parameter::ZetaXi => "zeta_xi",
        }
    }

    /// The parameter of key `name`.
    pub fn parse(name: &str) -> Option<Parameter> {
        Parameter::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The keys, for error messages.
    pub fn names() -> String {
        Parameter::ALL.map(|p| format!("\"{}\"", p.name())).join(", ")
    }

    /// Writes `value` into `options` (κ replaces a dimensional airspeed). The Mach number
    /// is not part of the options: a no-op.
    pub fn set(self, options: &mut ModelOptions, value: f64) {
        let s = &mut options.structure;
        match self {
            Parameter::Mach => {}
            Parameter::Kappa => options.airspeed = Airspeed::Kappa(value),
            Parameter::CM0 => options.c_m0 = value,
            Parameter::Mu => s.mu = value,
            Parameter::XAlpha => s.x_alpha = value,
            Parameter::AH => s.a_h = value,
            Parameter::RAlpha => s.r_alpha = value,
            Parameter::OmegaBar => s.omega_bar = value,
            Parameter::ZetaAlpha => s.zeta_alpha = value,
            Parameter::ZetaXi => s.zeta_xi = value,
        }
    }
}

/// `base` with every value of `overrides` written over it.
pub fn with_overrides(base: &ModelOptions, overrides: &[(Parameter, f64)]) -> ModelOptions {
    let mut o = *base;
    for (p, v) in overrides {
        p.set(&mut o, *v);
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;

    /// The value `options` hold for `p` (NaN for the Mach number, which they do not).
    fn get(p: Parameter, options: &ModelOptions) -> f64 {
        let s = &options.structure;
        match p {
            Parameter::Mach => f64::NAN,
            Parameter::Kappa => options.airspeed.kappa(),
            Parameter::CM0 => options.c_m0,
            Parameter::Mu => s.mu,
            Parameter::XAlpha => s.x_alpha,
            Parameter::AH => s.a_h,
            Parameter::RAlpha => s.r_alpha,
            Parameter::OmegaBar => s.omega_bar,
            Parameter::ZetaAlpha => s.zeta_alpha,
            Parameter::ZetaXi => s.zeta_xi,
        }
    }

    #[test]
    fn names_round_trip_and_set_what_get_reads() {
        for p in Parameter::ALL {
            assert_eq!(Parameter::parse(p.name()), Some(p));
            if p != Parameter::Mach {
                let o = with_overrides(&ModelOptions::default(), &[(p, 0.123)]);
                assert_eq!(get(p, &o), 0.123, "{}", p.name());
                // Only that parameter moved.
                for q in Parameter::ALL.into_iter().filter(|q| *q != p && *q != Parameter::Mach) {
                    assert_eq!(get(q, &o), get(q, &ModelOptions::default()), "{} moved {}", p.name(), q.name());
                }
            }
        }
        assert_eq!(Parameter::parse("omega"), None);
    }

    #[test]
    fn values_without_physical_sense_are_refused_naming_the_parameter() {
        for (p, v, why) in [
            (Parameter::Mu, 0.0, "mu"),
            (Parameter::ZetaAlpha, -0.01, "zeta_alpha"),
            (Parameter::ZetaXi, -0.01, "zeta_xi"),
            (Parameter::RAlpha, -0.5, "r_alpha"),
            (Parameter::XAlpha, 0.5, "x_alpha"),
            (Parameter::XAlpha, -0.6, "x_alpha"),
            (Parameter::OmegaBar, -1.0, "omega_bar"),
            (Parameter::Kappa, 2000.0, "kappa"),
            // Past their physical ranges (docs/model.md §6).
            (Parameter::OmegaBar, 1e308, "omega_bar"),
            (Parameter::CM0, 1e300, "c_m0"),
            (Parameter::AH, 1e10, "a_h"),
            (Parameter::AH, -1e10, "a_h"),
            (Parameter::Mu, 1e300, "mu"),
            (Parameter::ZetaXi, 2.0, "zeta_xi"),
            (Parameter::RAlpha, 1e9, "r_alpha"),
        ] {
            let e = Params::at_mach(0.31, &with_overrides(&ModelOptions::default(), &[(p, v)])).unwrap_err();
            assert!(e.to_string().contains(why), "{} = {v}: {e}", p.name());
        }
    }
}
