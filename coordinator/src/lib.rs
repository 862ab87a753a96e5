//! The lbsweep coordinator as a library: the CLI ([`cli`]), Parquet tables
//! ([`output`]), figures ([`plot`]) and progress reporting ([`progress`]). Only this crate
//! links arrow, parquet and plotters; the physics lives in the `lbsweep` crate.

pub mod cli;
pub mod output;
pub mod plot;
pub mod progress;
pub mod sweep;
