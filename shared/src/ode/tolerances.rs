//! The error tolerances of an integration, the same for every component (DOPRI5 with
//! scalar RTOL and ATOL): one type that every setting that integrates carries, one
//! default, one validator.

/// A rejected option.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("integrator option {name} = {value} is invalid: {why}")]
pub struct OptionsError {
    pub name: &'static str,
    pub value: f64,
    pub why: &'static str,
}

/// Relative and absolute tolerance of the error control.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerances {
    pub rtol: f64,
    pub atol: f64,
}

impl Default for Tolerances {
    /// rtol = atol = 1e-8: a run's default, where the located switches give converged
    /// results at the cost of 1.3 plain integrations (docs/model.md, [D4]). The orbit solver
    /// has its own, tighter one ([`crate::analysis::orbit::FLOW_TOLERANCES`]): the monodromy
    /// needs it.
    fn default() -> Self {
        Tolerances::uniform(1e-8)
    }
}

impl Tolerances {
    pub const fn new(rtol: f64, atol: f64) -> Self {
        Tolerances { rtol, atol }
    }

    /// rtol = atol = `tol`.
    pub const fn uniform(tol: f64) -> Self {
        Tolerances { rtol: tol, atol: tol }
    }

    /// Each tolerance at most the cap's: an analysis that needs a tighter integration than
    /// the one it starts from (documented where it is applied, and in its key's table).
    pub fn at_most(self, cap: Tolerances) -> Tolerances {
        Tolerances { rtol: self.rtol.min(cap.rtol), atol: self.atol.min(cap.atol) }
    }

    /// Checks both tolerances; the error names the one that is wrong.
    pub fn validate(&self) -> Result<(), OptionsError> {
        check_rtol(self.rtol)?;
        check_atol(self.atol)
    }
}

/// The relative tolerance a double-precision DOPRI5 can honour.
pub fn check_rtol(r: f64) -> Result<(), OptionsError> {
    let bad = |why| Err(OptionsError { name: "rtol", value: r, why });
    if !(r.is_finite() && r > 0.0) {
        return bad("must be finite and > 0");
    }
    if r < 1e-15 {
        return bad("is below what double precision can deliver (>= 1e-15)");
    }
    if r > 0.1 {
        return bad("is too loose to mean anything (<= 0.1)");
    }
    Ok(())
}

/// atol = 0 leaves a component that is exactly zero (the aero states at rest, an unforced
/// plunge) with a zero error scale: its first step is rejected for ever and the run
/// collapses at s = 0. So an absolute floor is required.
pub fn check_atol(a: f64) -> Result<(), OptionsError> {
    if a.is_finite() && a > 0.0 {
        return Ok(());
    }
    Err(OptionsError { name: "atol", value: a, why: "must be finite and > 0 (a zero absolute tolerance stalls at a zero state)" })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_validator_names_the_tolerance_that_is_wrong() {
        assert!(Tolerances::default().validate().is_ok());
        assert_eq!(Tolerances::new(0.0, 1e-8).validate().unwrap_err().name, "rtol");
        assert_eq!(Tolerances::new(1e-16, 1e-8).validate().unwrap_err().name, "rtol");
        assert_eq!(Tolerances::new(0.5, 1e-8).validate().unwrap_err().name, "rtol");
        assert_eq!(Tolerances::new(1e-8, 0.0).validate().unwrap_err().name, "atol");
        assert_eq!(Tolerances::new(1e-8, f64::NAN).validate().unwrap_err().name, "atol");
    }

    #[test]
    fn a_cap_tightens_only() {
        let t = Tolerances::new(1e-8, 1e-12).at_most(Tolerances::uniform(1e-10));
        assert_eq!(t, Tolerances::new(1e-10, 1e-12));
    }
}
