//! What one periodic orbit is, as the tables and the `orbit` command report it: period,
//! extremes of α, Floquet multipliers and stability, crossings per period and grazing
//! margins, the Newton solve's cost, and its point on the section.

use nalgebra::Complex;

use super::floquet::Multipliers;
use super::flow::Point;
use super::shoot::Solution;
use crate::analysis::margins::{Margins, Surface};

/// One orbit, reported.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Orbit {
    pub mach: f64,
    /// Returns to the section per period (period-k).
    pub returns: usize,
    pub period_s: f64,
    pub alpha_max_deg: f64,
    pub alpha_min_deg: f64,
    pub stable: bool,
    /// All multipliers, the trivial one first ([`super::floquet::Multipliers::listed`]).
    #[serde(with = "super::floquet::complex_pairs")]
    pub multipliers: Vec<Complex<f64>>,
    pub max_abs_multiplier: f64,
    pub x9_crossings: u32,
    pub x10_crossings: u32,
    pub sheddings: u32,
    /// Signed margins to the surfaces of [`Surface::ALL`] over one period.
    pub margins: Margins,
    /// The same over each turn (return to return).
    pub turn_margins: Vec<Margins>,
    pub newton_iterations: usize,
    pub residual: f64,
    pub point: Point,
    /// α at each of the period's returns to the section, degrees (with the default
    /// section: the orbit's k local maxima of α, as a bifurcation diagram draws them).
    pub section_alpha_deg: Vec<f64>,
}

impl Orbit {
    pub fn of(sol: &Solution) -> Orbit {
        Orbit::with(sol, &sol.multipliers())
    }

    /// The report of `sol` whose multipliers are `mult` (already computed).
    pub fn with(sol: &Solution, mult: &Multipliers) -> Orbit {
        let (lo, hi) = sol.flow.extremes.alpha_range();
        Orbit {
            mach: sol.mach,
            returns: sol.flow.returns,
            period_s: sol.flow.period,
            alpha_max_deg: hi.to_degrees(),
            alpha_min_deg: lo.to_degrees(),
            stable: mult.stable(),
            multipliers: mult.listed(),
            max_abs_multiplier: mult.max_abs(),
            x9_crossings: sol.flow.x9_crossings,
            x10_crossings: sol.flow.x10_crossings,
            sheddings: sol.flow.sheddings,
            margins: sol.flow.extremes.margins(sol.flow.c_n1).expect("a flow has steps"),
            turn_margins: sol.flow.turn_margins.clone(),
            newton_iterations: sol.iterations,
            residual: sol.residual,
            point: sol.start,
            section_alpha_deg: sol.flow.section_alpha.iter().map(|a| a.to_degrees()).collect(),
        }
    }

    /// The orbit's smallest distance to x9 = ±C_N1 over the surfaces it does not cross
    /// (None when it crosses both).
    pub fn grazing_margin_x9(&self) -> Option<f64> {
        let m = [self.margin(Surface::X9Upper), self.margin(Surface::X9Lower)];
        m.into_iter().filter(|v| *v > 0.0).reduce(f64::min)
    }

    /// Its distance to x10 = 0.7 (None when it crosses it).
    pub fn grazing_margin_x10(&self) -> Option<f64> {
        Some(self.margin(Surface::X10)).filter(|v| *v > 0.0)
    }

    /// The margins as test functions of a branch: the four over the period of a period-1
    /// orbit; the four of each turn of a period-k orbit. (A period margin changes sign
    /// only with some turn's, so with k > 1 the period's would find each grazing twice.)
    pub fn margin_tests(&self) -> Vec<f64> {
        if self.returns > 1 { self.turn_margins.iter().flatten().copied().collect() } else { self.margins.to_vec() }
    }

    pub fn margin(&self, s: Surface) -> f64 {
        self.margins[Surface::ALL.iter().position(|x| *x == s).expect("a surface of ALL")]
    }
}
