//! What the integrator asks of a problem ([`System`], [`Hybrid`]) and of whoever watches
//! the solution ([`Observer`], the typed SOLOUT of DOPRI5).

use super::dense::Dense;

/// A smooth right-hand side y' = f(s, y) of dimension N.
pub trait System<const N: usize> {
    fn rhs(&self, s: f64, y: &[f64; N], dy: &mut [f64; N]);
}

/// Which sign change of a guard counts as a crossing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
    Either,
    /// Not monitored in the current mode.
    Disarmed,
}

impl Direction {
    /// Does the guard change from `a` to `b` in this direction? Strict on the side it
    /// leaves: a guard sitting exactly at zero at the start of an interval does not count
    /// as leaving it, so a restart on a surface does not fire again ([D11]).
    #[inline]
    pub fn crossed(self, a: f64, b: f64) -> bool {
        match self {
            Direction::Rising => a < 0.0 && b >= 0.0,
            Direction::Falling => a > 0.0 && b <= 0.0,
            Direction::Either => (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0),
            Direction::Disarmed => false,
        }
    }
}

/// One located crossing: guard `guard` went `rising` (or not) at `s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub s: f64,
    pub guard: usize,
    pub rising: bool,
}

/// A system whose right-hand side switches on guard surfaces. The integrator freezes the
/// system's discrete mode during a step, watches the guards on the step's dense output,
/// cuts the step at the first crossing and hands the crossing(s) to [`Hybrid::apply`].
///
/// A smooth system implements this with the defaults (no guards).
pub trait Hybrid<const N: usize>: System<N> {
    /// Number of guard functions (fixed for the problem, at most [`MAX_GUARDS`]).
    fn guard_count(&self) -> usize {
        0
    }
    /// Values of all guards at (s, y), with the formulas of the current mode.
    fn guards(&self, _s: f64, _y: &[f64; N], _out: &mut [f64]) {}
    /// Value of guard `k` alone (root iterations call this; override when cheaper).
    fn guard(&self, k: usize, s: f64, y: &[f64; N]) -> f64 {
        let mut g = [0.0; MAX_GUARDS];
        self.guards(s, y, &mut g[..self.guard_count()]);
        g[k]
    }
    /// Direction in which guard `k` is armed in the current mode.
    fn armed(&self, _k: usize) -> Direction {
        Direction::Disarmed
    }
    /// Applies simultaneous crossings (in the order they occurred) at state (s, y).
    /// Returns true if the right-hand side changed, or the step must be cut there for
    /// another reason (a kink): the integration then restarts from the event point with a
    /// fresh FSAL stage. False means the RHS computes exactly the same function after the
    /// event as before it (only guard sides changed), so the step already taken is the
    /// step of the new mode too and goes on past the event. The default restarts.
    fn apply(&mut self, _s: f64, _y: &[f64; N], _crossings: &[Crossing]) -> bool {
        true
    }
    /// Called after every accepted step that ended without an event. Returns true if the
    /// right-hand side at (s, y) changed (the stored FSAL stage is then re-evaluated,
    /// DOPRI5's IRTRN = 2).
    fn after_step(&mut self, _s_prev: f64, _y_prev: &[f64; N], _s: f64, _y: &[f64; N]) -> bool {
        false
    }
}

/// Upper bound on [`Hybrid::guard_count`] (stack buffers in the monitor).
pub const MAX_GUARDS: usize = 16;

/// Continue or stop, returned by observers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// Receives the solution as it is made.
pub trait Observer<S, const N: usize> {
    /// An accepted step (or the part of it before an event): `dense` covers
    /// [dense.s0, s]; `y` is the state at `s`; `sys` is still in the mode of the step.
    /// After an event that did not restart the step ([`Hybrid::apply`] false), the next
    /// call covers the same step again: the part not yet reported starts at that event
    /// (the `s` of the last [`Observer::event`]), not at dense.s0.
    fn step(&mut self, _sys: &S, _dense: &Dense<N>, _s: f64, _y: &[f64; N], _cut_by_event: bool) -> Control {
        Control::Continue
    }
    /// Crossings handled at (s, y); `sys` is already in the new mode.
    fn event(&mut self, _sys: &S, _s: f64, _y: &[f64; N], _crossings: &[Crossing]) -> Control {
        Control::Continue
    }
}

/// An observer that watches nothing.
impl<S, const N: usize> Observer<S, N> for () {}
