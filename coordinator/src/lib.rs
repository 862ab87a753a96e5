//! The lbsweep coordinator as a library: the CLI ([`cli`]), Parquet tables
//! ([`output`]), figures ([`plot`]) and progress reporting ([`progress`]). Only this crate
//! links arrow, parquet and plotters; the physics lives in the `lbsweep` crate.

// `!(x > 0.0)` is written on purpose throughout: it is true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cli;
pub mod output;
pub mod plot;
pub mod progress;
pub mod sweep;
