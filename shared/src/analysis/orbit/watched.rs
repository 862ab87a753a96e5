//! The model with its Poincaré section as one more guard, in two forms the integrator can
//! drive: [`Watched`] (the 16 states) and [`Tangent`] (the 16 states and their 16 × 17
//! variational matrix, [`super::variational`]).
//!
//! The section is a guard of its own so that its crossings are located exactly like the
//! model's switches, and every event stops the integration ([`super::flow`]): there the
//! monodromy takes the event's saltation matrix, which needs the state, the field on
//! both sides and the surface's normal, and the driver cannot change a state in place.
//! The default section, α' = 0 falling (α maxima), coincides with the model's guard α'
//! (`Guard::AlphaDot`): both are reported as one event.

use super::variational::{N as NT, head};
use crate::analysis::section::Section;
use crate::model::Aeroelastic;
use crate::ode::{Crossing, Direction, Hybrid, System};

/// The section as a guard with a side, armed in the direction that leaves it (like the
/// model's side guards, [D11]); a crossing in the section's direction is a return.
#[derive(Clone, Copy, Debug)]
pub struct SectionGuard {
    pub section: Section,
    /// On the non-negative side of `y[index] − level`.
    side: bool,
}

impl SectionGuard {
    /// A start on the section itself (the value zero) is taken to have just crossed it,
    /// so the first return is a full turn later.
    pub fn new(section: Section, y: &[f64]) -> Self {
        let v = y[section.index] - section.level;
        let side = if v == 0.0 { section.rising } else { v > 0.0 };
        SectionGuard { section, side }
    }

    fn value(&self, y: &[f64]) -> f64 {
        y[self.section.index] - self.section.level
    }

    fn armed(&self) -> Direction {
        if self.side { Direction::Falling } else { Direction::Rising }
    }

    /// Records a crossing; true when it is a return to the section.
    fn cross(&mut self, rising: bool) -> bool {
        self.side = rising;
        rising == self.section.rising
    }
}

/// What the flow's events were: model switches (the crossings of the model's guards,
/// section excluded) and whether the section was reached.
pub fn split(crossings: &[Crossing], section_guard: usize) -> (Vec<Crossing>, Option<bool>) {
    let model = crossings.iter().filter(|c| c.guard < section_guard).copied().collect();
    let section = crossings.iter().find(|c| c.guard == section_guard).map(|c| c.rising);
    (model, section)
}

/// Delegates the model's guards and adds the section after them.
macro_rules! sectioned_hybrid {
    ($ty:ty, $n:expr) => {
        impl Hybrid<$n> for $ty {
            fn guard_count(&self) -> usize {
                self.model.guard_count() + 1
            }

            fn guards(&self, s: f64, y: &[f64; $n], out: &mut [f64]) {
                let n = self.model.guard_count();
                self.model.guards(s, head(y), &mut out[..n]);
                out[n] = self.section.value(y);
            }

            fn guard(&self, k: usize, s: f64, y: &[f64; $n]) -> f64 {
                if k == self.model.guard_count() { self.section.value(y) } else { self.model.guard(k, s, head(y)) }
            }

            fn armed(&self, k: usize) -> Direction {
                if k == self.model.guard_count() { self.section.armed() } else { self.model.armed(k) }
            }

            fn apply(&mut self, s: f64, y: &[f64; $n], crossings: &[Crossing]) -> bool {
                let n = self.model.guard_count();
                let (model, section) = split(crossings, n);
                if let Some(rising) = section {
                    self.returned = self.section.cross(rising);
                }
                !model.is_empty() && self.model.apply(s, head(y), &model)
            }
        }
    };
}

/// The model's 16 states, watched by the section.
#[derive(Clone, Debug)]
pub struct Watched {
    pub model: Aeroelastic,
    pub section: SectionGuard,
    /// The last event was a return to the section.
    pub returned: bool,
}

impl System<16> for Watched {
    #[inline]
    fn rhs(&self, s: f64, y: &[f64; 16], dy: &mut [f64; 16]) {
        self.model.rhs(s, y, dy);
    }
}

sectioned_hybrid!(Watched, 16);

/// The model's states followed by the variational matrix (row-major 16 × 17, the 17th
/// column the vortex clock τ_v); see [`super::variational`].
#[derive(Clone, Debug)]
pub struct Tangent {
    pub model: Aeroelastic,
    pub section: SectionGuard,
    pub returned: bool,
    /// The clock row of the variational matrix: δτ_v as a function of the initial
    /// perturbation. τ_v' = 1, so it changes only at events (a shedding resets it).
    pub clock_row: [f64; super::variational::DIM],
}

impl System<{ super::variational::N }> for Tangent {
    #[inline]
    fn rhs(&self, s: f64, z: &[f64; super::variational::N], dz: &mut [f64; super::variational::N]) {
        super::variational::rhs(&self.model, &self.clock_row, s, z, dz);
    }
}

sectioned_hybrid!(Tangent, NT);
