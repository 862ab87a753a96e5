//! Poincaré sections and local maxima: an [`Observer`] that records where one state
//! component crosses a level in a given direction, located on the dense output.
//! The local maxima of α are the section x14 = 0 crossed downward (the paper's
//! bifurcation diagrams plot them).

use crate::ode::events::monitor::root_tol;
use crate::ode::events::root::illinois;
use crate::ode::{Control, Crossing, Dense, Observer};

/// A section: component `index` (0-based) crossing `level`, rising or falling.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Section {
    pub index: usize,
    pub level: f64,
    pub rising: bool,
}

impl Section {
    /// Local maxima of α: α' = x14 (index 13) falling through 0.
    pub const ALPHA_MAXIMA: Section = Section { index: 13, level: 0.0, rising: false };
}

/// Records section points (s, full state) after `s_from`.
#[derive(Clone, Debug)]
pub struct SectionRecorder<const N: usize> {
    pub section: Section,
    pub s_from: f64,
    pub points: Vec<(f64, [f64; N])>,
    /// Sample points per step for the sign scan (the step ends included).
    samples: usize,
    last: Option<(f64, f64)>,
}

impl<const N: usize> SectionRecorder<N> {
    pub fn new(section: Section, s_from: f64) -> Self {
        SectionRecorder { section, s_from, points: Vec::new(), samples: 2, last: None }
    }

    fn value(&self, y: &[f64; N]) -> f64 {
        y[self.section.index] - self.section.level
    }

    fn crossed(&self, a: f64, b: f64) -> bool {
        if self.section.rising { a < 0.0 && b >= 0.0 } else { a > 0.0 && b <= 0.0 }
    }

    fn scan(&mut self, dense: &Dense<N>, s: f64, y: &[f64; N]) {
        let (i, lvl) = (self.section.index, self.section.level);
        // Scan from the last reported point: the step start (the previous step's end, to
        // rounding), or an event inside this step after which the integration went on.
        let (s0, (mut sa, mut ga)) = match self.last {
            Some((sl, gl)) if (sl - dense.s0).abs() <= 4.0 * f64::EPSILON * dense.s0.abs().max(1.0) => (dense.s0, (sl, gl)),
            Some((sl, gl)) if sl > dense.s0 && sl < s => (sl, (sl, gl)),
            _ => (dense.s0, (dense.s0, dense.component(i, dense.s0) - lvl)),
        };
        for j in 1..=self.samples {
            let (sb, gb) = if j == self.samples {
                (s, self.value(y))
            } else {
                let sb = s0 + (s - s0) * j as f64 / self.samples as f64;
                (sb, dense.component(i, sb) - lvl)
            };
            if self.crossed(ga, gb) && sb > self.s_from {
                let rising = self.section.rising;
                let mut n = 0;
                let r = illinois(
                    |t| dense.component(i, t) - lvl,
                    |v| if rising { v < 0.0 } else { v > 0.0 },
                    sa,
                    ga,
                    sb,
                    gb,
                    root_tol(sb),
                    &mut n,
                );
                if r > self.s_from {
                    let mut yr = [0.0; N];
                    dense.eval(r, &mut yr);
                    self.points.push((r, yr));
                }
            }
            sa = sb;
            ga = gb;
        }
        self.last = Some((s, self.value(y)));
    }
}

impl<S, const N: usize> Observer<S, N> for SectionRecorder<N> {
    fn step(&mut self, _sys: &S, dense: &Dense<N>, s: f64, y: &[f64; N], _cut: bool) -> Control {
        self.scan(dense, s, y);
        Control::Continue
    }

    fn event(&mut self, _sys: &S, s: f64, y: &[f64; N], _c: &[Crossing]) -> Control {
        self.last = Some((s, self.value(y)));
        Control::Continue
    }
}
