//! A sweep's tables, written from the journal once it is complete: each piece of finished
//! results ([`assembled`]) goes to the per-run tables ([`runs`]: runs, maxima, poincare,
//! basins, map, events, trajectories; the initial states of runs from points of the state space
//! in [`points`], the rows of a two-parameter map in [`map`]); then the attractors and their branches across Mach ([`branches`]) and
//! the basin fractions and boundary measures computed from the basins table
//! ([`measures`]); the grazing-margin columns of both and the summary's words on them
//! are [`margins`]'s. [`base`] reads a base state from another sweep's `runs.parquet` (its
//! checksum verified first); a map's Hopf curve is [`map`]'s too. Layers: `assembled` ←
//! `points`, `map`, `margins` ← `runs`; `margins` ← `branches` ←
//! `measures`; none of them reads the engine or the figures.

pub mod assembled;
pub mod base;
pub mod branches;
pub mod map;
pub mod margins;
pub mod measures;
pub mod orbits;
pub mod points;
pub mod runs;
