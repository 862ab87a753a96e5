//! A continued branch as an `[orbits]` sweep reports it: its orbits, the bifurcations
//! located on it and why it ended, with where it sits in the sweep (seed, direction, the
//! branch it was switched from). It is what a task of such a sweep returns: a record of
//! the journal and of the wire ([`crate::analysis::outcome::TaskResult`]).

use super::locate::Bifurcation;
use super::summary::Orbit;

/// One continued branch.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BranchRecord {
    pub seed: usize,
    pub returns: usize,
    /// +1: continued towards higher Mach (or up the Hopf branch), −1: lower.
    pub direction: f64,
    /// The branch of the same unit (seed and direction) it was switched from at a period
    /// doubling, counted from the unit's first branch.
    pub parent: Option<usize>,
    pub orbits: Vec<Orbit>,
    pub bifurcations: Vec<Bifurcation>,
    /// Why it ended.
    pub end: String,
    /// The seed's first orbit could not be found (then there are no orbits).
    pub failed: Option<String>,
    pub wall_s: f64,
}
