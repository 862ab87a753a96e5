//! Periodic orbits of the switching system as solutions of their own equation, stable or
//! not: shooting on the Poincaré map with the monodromy matrix from the variational
//! equations and the saltation matrices of every event ([`variational`], [`flow`]),
//! Newton's method with the Mach number fixed or free ([`shoot`]), Floquet multipliers
//! ([`floquet`]), the first orbit of a branch ([`seed`]), pseudo-arclength continuation in
//! Mach with the bifurcations on the branch located ([`branch`], [`locate`]), and the
//! report of one orbit ([`summary`]).
//!
//! Layers inside: `variational` (the augmented right-hand side, saltations) ← `watched`
//! (the model and its section as one hybrid system) ← `flow` ← `shoot` ← `seed`, `arc`
//! (one arclength step) ← `locate` ← `branch`; `floquet` and `summary` read a solution;
//! `record` is a branch as a sweep reports it.

pub mod approach;
pub mod arc;
pub mod branch;
pub mod floquet;
pub mod flow;
pub mod locate;
pub mod record;
pub mod seed;
pub mod shoot;
pub mod summary;
pub mod variational;
pub mod watched;

pub use floquet::Multipliers;
pub use flow::{FLOW_TOLERANCES, FlowOptions, OrbitError, Point, flow_tolerances_problem};
pub use record::BranchRecord;
pub use shoot::{Constraint, Solution, Solver, correct};
pub use summary::Orbit;
