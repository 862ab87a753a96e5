//! Analysis on top of trajectories: section crossings and local maxima ([`section`]),
//! linear stability, the Hopf point and the κ calibration ([`stability`]).

pub mod section;
pub mod stability;
