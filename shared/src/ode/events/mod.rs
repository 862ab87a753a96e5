//! Event location for hybrid systems: the monitor that watches guards on each step's
//! dense output ([`monitor`]) and the bracketing root finder it uses ([`root`]).
//!
//! Like diffsol's root finder, this module sees only an interpolant (a [`crate::ode::Dense`])
//! and guard functions, never the stepper.

pub mod monitor;
pub mod root;
