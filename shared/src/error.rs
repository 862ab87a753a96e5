//! Errors of the model layer: bad parameters and bad states, each naming its cause.

/// Why a model could not be built or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("Mach number {mach} is outside Table 1 ([{lo}, {hi}]); the table is never extrapolated (docs/model.md [D2])")]
    MachOutOfRange { mach: f64, lo: f64, hi: f64 },
    #[error("parameter {name} = {value} is not finite")]
    NonFinite { name: &'static str, value: f64 },
    #[error("parameter {name} = {value:?} must be {requirement}")]
    OutOfDomain { name: &'static str, value: f64, requirement: &'static str },
    #[error(
        "structural mass matrix is singular or indefinite: det = 1 - x_alpha^2/r_alpha^2 = {det} (x_alpha = {x_alpha}, r_alpha = {r_alpha}); need |x_alpha| < r_alpha"
    )]
    SingularMassMatrix { det: f64, x_alpha: f64, r_alpha: f64 },
    #[error("state component x{index} = {value} is not finite")]
    NonFiniteState { index: usize, value: f64 },
    #[error("give kappa either directly or as (a, b, omega_alpha), not both")]
    KappaTwice,
}
