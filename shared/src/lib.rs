//! lbsweep, as a library: the Leishman–Beddoes dynamic-stall aeroelastic model
//! (docs/model.md is the authority; decisions are cited as [D#], the paper's equations as
//! eq. N), an event-locating Dormand–Prince integrator generic over any system, and the
//! analysis built on them.
//!
//! Data flows one way: [`model`] (pure functions of parameters and state) →
//! [`ode`] (with its event location; knows nothing of aerodynamics) → [`run`] (one trajectory) →
//! [`analysis`] (sections, classification, attractor ids, Lyapunov, stability) →
//! [`sweep`] (sweep file → plan → pure tasks → results). [`codec`] is the one place where
//! values become bytes, [`math`] the one home of the elementary functions (pure Rust: the
//! same bits on every host), [`record`] the one framing of those bytes (journal records and
//! network messages alike), [`protocol`] the coordinator ⇄ worker messages, and `net`
//! (feature `net`) the Zenoh session both binaries open, `cli` the command-line pieces
//! they share.

// `!(x > 0.0)` is written on purpose throughout: it is true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
#[cfg(feature = "net")]
pub mod cli;
pub mod codec;
pub mod error;
pub mod math;
pub mod model;
#[cfg(feature = "net")]
pub mod net;
pub mod ode;
pub mod protocol;
pub mod record;
pub mod run;
pub mod sweep;

pub use error::ModelError;
