//! The lbsweep coordinator as a library. By job, each layer using only those below it:
//!
//! - [`cli`]: one module per subcommand, and the single exit path;
//! - [`engine`]: running a sweep (session, scheduler, local and Zenoh executors, journal,
//!   status);
//! - [`tables`]: the sweep's Parquet tables, its attractor branches and basin measures;
//! - [`figures`]: every figure, drawn from the tables (the drawing primitives in
//!   [`figures::plot`]);
//! - [`output`]: files — the output folder and its manifest, durable writes, the Parquet
//!   writer and reader, the trajectory recorder of `simulate`;
//! - [`progress`]: the progress bars; [`error`]: whose fault a failure is.
//!
//! Only this crate links arrow, parquet and plotters; the physics lives in the `lbsweep`
//! crate.

// `!(x > 0.0)` is written on purpose throughout: it is true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cli;
pub mod engine;
pub mod error;
pub mod figures;
pub mod output;
pub mod progress;
pub mod tables;
