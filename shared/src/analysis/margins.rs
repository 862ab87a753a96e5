//! Grazing margins: how close a run's record comes to each switching surface of the
//! model that is a level of one state — x9 = +C_N1 and x9 = −C_N1 (vortex shedding
//! [D8]), x10 = 0.7 (the reattachment time constant, eq. 28) and α = 0 (the sign of αα'
//! and α·c_v' [D7]).
//!
//! The margin of a surface is signed. Positive: the record stays on one side of it, and
//! this is its smallest distance to it; negative: the record crosses it, and this is
//! (minus) the smaller of its excursions to either side. Near zero either way the
//! attractor grazes the surface: a grazing bifurcation is close, where brute-force
//! integration is least reliable (a small change of parameter or tolerance adds or
//! removes a crossing). The guards left out are not levels of a state on a cycle: α' = 0
//! and c_v' = 0 hold at every turning point of an oscillation and at every fixed point,
//! and the vortex clock's windows are times after a shedding, not places.
//!
//! The extremes are taken on the dense output (step ends and interior samples, refined by
//! the parabola through the samples around an interior extreme), so they do not depend
//! on where the steps happen to end.

use crate::ode::Dense;

/// The switching surfaces that are levels of one state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Surface {
    X9Upper,
    X9Lower,
    X10,
    Alpha,
}

impl Surface {
    pub const ALL: [Surface; 4] = [Surface::X9Upper, Surface::X9Lower, Surface::X10, Surface::Alpha];

    /// The table column of this surface's margin.
    pub fn column(&self) -> &'static str {
        match self {
            Surface::X9Upper => "margin_x9_upper",
            Surface::X9Lower => "margin_x9_lower",
            Surface::X10 => "margin_x10",
            Surface::Alpha => "margin_alpha",
        }
    }

    /// A readable name for summaries.
    pub fn name(&self) -> &'static str {
        match self {
            Surface::X9Upper => "x9 = +CN1",
            Surface::X9Lower => "x9 = -CN1",
            Surface::X10 => "x10 = 0.7",
            Surface::Alpha => "alpha = 0",
        }
    }

    /// The surface's state, as its place in [`TRACKED`], and its level at C_N1 = `cn1`.
    fn level(&self, cn1: f64) -> (usize, f64) {
        match self {
            Surface::X9Upper => (0, cn1),
            Surface::X9Lower => (0, -cn1),
            Surface::X10 => (1, 0.7),
            Surface::Alpha => (2, 0.0),
        }
    }
}

/// The margins of a record, one per [`Surface::ALL`].
pub type Margins = [f64; 4];

/// The signed margin of a range [lo, hi] of a state to `level` (see the module doc).
pub fn margin(lo: f64, hi: f64, level: f64) -> f64 {
    if lo > level {
        lo - level
    } else if hi < level {
        level - hi
    } else {
        -(hi - level).min(level - lo)
    }
}

/// The states whose extremes the margins need: x9, x10, α (0-based).
const TRACKED: [usize; 3] = [8, 9, 12];

/// Interior samples per step (besides the step ends).
const SAMPLES: usize = 4;

/// Running extremes of x9, x10 and α over a record, on the dense output.
#[derive(Debug, Clone)]
pub struct Extremes {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Default for Extremes {
    fn default() -> Self {
        Extremes { lo: [f64::INFINITY; 3], hi: [f64::NEG_INFINITY; 3] }
    }
}

impl Extremes {
    /// Takes in the step that ends at (s, y), its dense output `dense` (from `dense.s0`).
    /// The model's 16 states come first in `y` (an augmented state, as in the variational
    /// flow of [`crate::analysis::orbit`], carries more after them).
    pub fn step<const N: usize>(&mut self, dense: &Dense<N>, s: f64, y: &[f64; N]) {
        let s0 = dense.s0;
        let h = (s - s0) / (SAMPLES + 1) as f64;
        for (k, &i) in TRACKED.iter().enumerate() {
            let v: [f64; SAMPLES + 2] =
                std::array::from_fn(|j| if j == SAMPLES + 1 { y[i] } else { dense.component(i, s0 + h * j as f64) });
            for j in 0..v.len() {
                let (mut lo, mut hi) = (v[j], v[j]);
                // An interior extreme of the samples: the vertex of the parabola through it
                // and its neighbours (equally spaced), which lies between them.
                if j > 0 && j + 1 < v.len() {
                    let (a, b, c) = (v[j - 1], v[j], v[j + 1]);
                    let curv = a - 2.0 * b + c;
                    if curv != 0.0 && ((b >= a && b >= c) || (b <= a && b <= c)) {
                        let vertex = b - (c - a) * (c - a) / (8.0 * curv);
                        lo = lo.min(vertex);
                        hi = hi.max(vertex);
                    }
                }
                self.lo[k] = self.lo[k].min(lo);
                self.hi[k] = self.hi[k].max(hi);
            }
        }
    }

    /// The range [lo, hi] of α (x13) over the record so far (rad).
    pub fn alpha_range(&self) -> (f64, f64) {
        (self.lo[2], self.hi[2])
    }

    /// The margins of the record so far at C_N1 = `cn1` (None before any step).
    pub fn margins(&self, cn1: f64) -> Option<Margins> {
        (self.lo[0] <= self.hi[0]).then(|| {
            Surface::ALL.map(|sf| {
                let (k, level) = sf.level(cn1);
                margin(self.lo[k], self.hi[k], level)
            })
        })
    }
}

/// The |margin| under which a sweep's summary names an attractor as grazing a surface
/// (in the surface state's units: C_N for x9, x10 itself, rad for α).
pub const GRAZING_TOLERANCE: f64 = 1e-3;

/// The surfaces of `m` within `tolerance` of the record (|margin| < tolerance), with
/// their margins.
pub fn grazed(m: &Margins, tolerance: f64) -> Vec<(Surface, f64)> {
    Surface::ALL.iter().zip(m).filter(|(_, v)| v.abs() < tolerance).map(|(s, v)| (*s, *v)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn margins_are_signed_distances_to_the_level() {
        assert_eq!(margin(0.8, 0.9, 0.7), 0.8 - 0.7);
        assert_eq!(margin(0.1, 0.5, 0.7), 0.7 - 0.5);
        // Crossing: minus the smaller excursion.
        assert!((margin(0.6, 0.95, 0.7) + 0.1).abs() < 1e-15);
        assert!((margin(0.2, 0.75, 0.7) + 0.05).abs() < 1e-15);
        let m = [0.3, -0.2, 5e-4, -2e-4];
        assert_eq!(grazed(&m, 1e-3), vec![(Surface::X10, 5e-4), (Surface::Alpha, -2e-4)]);
    }
}
