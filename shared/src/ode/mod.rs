//! Dormand–Prince 5(4) with FSAL, PI step control and 4th-order dense output, generic
//! over a [`System`]; with the event monitor of [`events`] it integrates hybrid
//! (piecewise) systems.
//!
//! Layout follows Hairer's DOPRI5 (see docs/conventions.md): [`tolerances`] are what every
//! setting that integrates carries, [`options`] validates once,
//! [`tableau`] holds the constants, [`controller`] is the step-size rule, [`dense`] the
//! continuous extension of one step, `dopri` the arithmetic of one step, [`stepper`] the
//! resumable integration, [`driver`] one integration from start to end, [`events`] the
//! location of the switches on a step's dense output. Inside, dependencies run one way:
//! `driver` → `stepper` → `events` → `system`, `dense`; `outcome`, `tolerances` at the bottom. The module knows nothing of
//! aerodynamics, output formats or networks.

pub mod controller;
pub mod dense;
mod dopri;
pub mod driver;
pub mod events;
pub mod options;
pub mod outcome;
pub mod stats;
pub mod stepper;
pub mod system;
pub mod tableau;
pub mod tolerances;

pub use dense::Dense;
pub use driver::integrate;
pub use options::{Options, OptionsError};
pub use outcome::{IntegrationError, Outcome, StopReason};
pub use stats::Stats;
pub use stepper::Stepper;
pub use system::{Control, Crossing, Direction, Hybrid, Observer, System};
pub use tolerances::Tolerances;
