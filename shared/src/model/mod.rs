//! The Leishman–Beddoes-loaded typical aerofoil section, exactly as docs/model.md states it.
//!
//! - [`table1`], [`params`]: constants (§2, [D2], [D3], [D4], [D10]); [`parameter`]: the
//!   scalar ones by name, for sweeps over any of them.
//! - [`kinematics`]: α, ξ (free or prescribed) and the LB inputs α̂, q (§3).
//! - [`separation`]: Kirchhoff f (eq. 10).
//! - [`mode`]: the discrete state and the schedule of §5 ([D7], [D8], [D11]).
//! - [`loads`]: loads and the 16-state RHS (§4–6, [D1], [D5], [D6]).
//! - [`system`]: the hybrid system for the integrator (§7, [D11]).
//! - [`initial`]: initial conditions (§9, [D9]).

pub mod initial;
pub mod kinematics;
pub mod loads;
pub mod mode;
pub mod parameter;
pub mod params;
pub mod separation;
pub mod system;
pub mod table1;

pub use initial::{AeroStart, InitialCondition};
pub use kinematics::{Harmonic, Motion};
pub use loads::Loads;
pub use mode::{Guard, Mode, Window};
pub use parameter::{Parameter, with_overrides};
pub use params::{Airspeed, ChordForce, KAPPA_DEFAULT, MACH_HOPF, ModelOptions, Params, Structure};
pub use system::{Aeroelastic, Switching};
