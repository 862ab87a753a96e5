//! Analysis on top of trajectories: section crossings and local maxima ([`section`]),
//! attractor classification ([`classify`]), the attractor library and early exit
//! ([`library`]), attractors followed across Mach ([`continuation`]), the largest
//! Lyapunov exponent ([`lyapunov`]), linear stability, the Hopf point and the κ
//! calibration ([`stability`]), basin fractions of sampled sweeps and their standard
//! errors ([`sampling`]), basin fractions and boundary measures of grids
//! ([`basin_measures`]) and grazing margins of a record to the switching surfaces
//! ([`margins`]); periodic orbits by shooting, their Floquet multipliers, their branches
//! in Mach and the bifurcations on them ([`orbit`]); [`outcome`] is what a finished run is (its class, record and
//! cost), read by the library and the attractor ids. Nothing here imports the sweep
//! layer above.

pub mod attractors;
pub mod basin_measures;
pub mod classify;
pub mod continuation;
pub mod library;
pub mod lyapunov;
pub mod margins;
pub mod orbit;
pub mod outcome;
pub mod sampling;
pub mod section;
pub mod stability;
pub mod stiffness;
