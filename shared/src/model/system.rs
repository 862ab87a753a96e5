//! The aeroelastic system as the integrator sees it: [`Aeroelastic`] implements
//! [`System`] (the RHS of [`super::loads::evaluate`]) and [`Hybrid`] (the guards of
//! docs/model.md §7 and the switching rules of [D11]).
//!
//! The vortex clock is kept as the shedding instant `s_shed` rather than as a 17th state:
//! τ_v = s − s_shed is then exact, τ_v = +∞ before the first shedding falls out of
//! s_shed = −∞, and the window edges τ_v = T_vl, 2T_vl are linear guards located
//! exactly [D8].

use super::kinematics::Motion;
use super::loads::{Loads, ModeSource, evaluate, front, product_sides, separation_rates, sides_from_state};
use super::mode::{Guard, Mode, Schedule, Window, alpha1};
use super::params::Params;
use crate::ode::{Crossing, Direction, Hybrid, System};

/// The two switching formulations of docs/model.md §7.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Switching {
    /// Frozen mode within a step; crossings located on the dense output (default).
    #[default]
    Events,
    /// Mode decided from the state at each evaluation; vortex clock reset at step ends.
    FromState,
}

/// The LB-loaded typical section with its hybrid state.
#[derive(Clone, Debug)]
pub struct Aeroelastic {
    pub params: Params,
    pub motion: Motion,
    pub switching: Switching,
    /// Also locate the kinks x10 = x12, |α_f| = α1, α_f = 0 (optional, docs/model.md §7).
    pub locate_kinks: bool,
    mode: Mode,
    sched: Schedule,
    s_shed: f64,
}

/// Fraction of the flow used to read the side of a guard that is exactly zero [D11].
const NUDGE: f64 = 1e-7;

impl Aeroelastic {
    /// A system at (s0, y0). `tau_v0` sets the vortex clock (None: no vortex shed yet,
    /// τ_v = +∞ [D8]). The mode is read from the state; a guard exactly at zero takes its
    /// side from a tiny step along the flow [D11].
    pub fn new(params: Params, motion: Motion, switching: Switching, s0: f64, y0: &[f64; 16], tau_v0: Option<f64>) -> Self {
        let s_shed = match tau_v0 {
            Some(t) => s0 - t,
            None => f64::NEG_INFINITY,
        };
        let kin = motion.at(s0, y0);
        let mode = sides_from_state(&params, &kin, y0, s0 - s_shed);
        let sched = mode.schedule(&params);
        let mut sys = Aeroelastic { params, motion, switching, locate_kinks: false, mode, sched, s_shed };
        sys.reread(s0, y0, &[]);
        sys
    }

    /// Re-reads the whole mode from the state (after the state was changed from outside,
    /// e.g. a Lyapunov renormalisation); the vortex clock is kept.
    pub fn resync(&mut self, s: f64, y: &[f64; 16]) {
        self.reread(s, y, &[]);
    }

    pub fn with_kinks(mut self, on: bool) -> Self {
        self.locate_kinks = on;
        self
    }

    /// τ_v at s (+∞ before the first shedding).
    pub fn tau_v(&self, s: f64) -> f64 {
        s - self.s_shed
    }

    /// The mode in force at (s, y): the frozen one, or the one read from the state.
    pub fn mode_at(&self, s: f64, y: &[f64; 16]) -> Mode {
        match self.switching {
            Switching::Events => self.mode,
            Switching::FromState => {
                let fr = front(&self.params, &self.motion, s, y);
                let mut m = sides_from_state(&self.params, &fr.kin, y, self.tau_v(s));
                let (_, _, cv, _) = separation_rates(&self.params, &fr, y, &m.schedule(&self.params));
                m.set_side(Guard::CvDot, product_sides(fr.kin.alpha, cv).1);
                m
            }
        }
    }

    /// Loads at (s, y) in the current mode.
    pub fn loads(&self, s: f64, y: &[f64; 16]) -> Loads {
        let mut dy = [0.0; 16];
        self.eval(s, y, &mut dy)
    }

    #[inline(always)]
    fn eval(&self, s: f64, y: &[f64; 16], dy: &mut [f64; 16]) -> Loads {
        let src = match self.switching {
            Switching::Events => ModeSource::Frozen(&self.mode, &self.sched),
            Switching::FromState => ModeSource::FromState,
        };
        evaluate(&self.params, &self.motion, s, y, self.tau_v(s), src, dy)
    }

    /// c_v' with the current (frozen) mode's formulas.
    fn cv_dot(&self, s: f64, y: &[f64; 16]) -> f64 {
        let fr = front(&self.params, &self.motion, s, y);
        separation_rates(&self.params, &fr, y, &self.sched).2
    }

    fn guard_value(&self, g: Guard, s: f64, y: &[f64; 16]) -> f64 {
        let p = &self.params;
        match g {
            Guard::X9Upper => y[8] - p.table.c_n1,
            Guard::X9Lower => y[8] + p.table.c_n1,
            Guard::X10 => y[9] - super::params::lb::F_SWITCH,
            Guard::Alpha => self.motion.at(s, y).alpha,
            Guard::AlphaDot => self.motion.at(s, y).alpha_dot,
            Guard::CvDot => self.cv_dot(s, y),
            Guard::Clock => match self.mode.window {
                Window::First => self.tau_v(s) - p.table.t_vl,
                Window::Second => self.tau_v(s) - 2.0 * p.table.t_vl,
                Window::Never | Window::Past => 1.0,
            },
            Guard::KinkXhat => y[9] - y[11],
            Guard::KinkBreak => (y[8] * p.c.inv_c_n_alpha).abs() - alpha1(p, self.sched.reduced_alpha1, y[9]),
            Guard::KinkZero => y[8] * p.c.inv_c_n_alpha,
        }
    }

    /// Reads the side of guard `g` from the state; exactly zero → sign a tiny step along
    /// the flow; still zero → keep the current side [D11].
    fn read_side(&self, g: Guard, s: f64, y: &[f64; 16]) -> bool {
        let v = self.guard_value(g, s, y);
        if v != 0.0 {
            return v > 0.0;
        }
        let mut dy = [0.0; 16];
        self.eval(s, y, &mut dy);
        let mut yn = *y;
        for i in 0..16 {
            yn[i] += NUDGE * dy[i];
        }
        let vn = self.guard_value(g, s + NUDGE, &yn);
        if vn != 0.0 {
            return vn > 0.0;
        }
        // Identically zero along the flow (e.g. α' under a constant prescribed α): a zero
        // factor of αα' or α c_v' takes its partner's side, so the product reads ≥ 0.
        match g {
            Guard::AlphaDot | Guard::CvDot => self.mode.side(Guard::Alpha),
            Guard::Alpha => self.mode.side(Guard::AlphaDot),
            _ => self.mode.side(g),
        }
    }

    /// [D11] after crossings: the fired components were flipped by the caller; every
    /// other side is re-read from the state; then c_v' is recomputed with the new mode's
    /// formulas and the feed gate set from it.
    fn reread(&mut self, s: f64, y: &[f64; 16], fired: &[Crossing]) {
        let fired_has = |g: Guard| fired.iter().any(|c| c.guard == g as usize);
        // α' before α: when both are zero, α takes α''s side from the flow (α ≈ α''δ²/2).
        let readable = [Guard::X9Upper, Guard::X9Lower, Guard::X10, Guard::AlphaDot, Guard::Alpha];
        let kinks = [Guard::KinkXhat, Guard::KinkBreak, Guard::KinkZero];
        for g in readable {
            if !fired_has(g) {
                let side = self.read_side(g, s, y);
                self.mode.set_side(g, side);
            }
        }
        if !fired_has(Guard::Clock) && !fired.iter().any(sheds) {
            self.mode.window = Window::entered(self.tau_v(s), self.params.table.t_vl);
        }
        let old = self.sched;
        self.sched = self.mode.schedule(&self.params);
        for g in kinks {
            if !fired_has(g) {
                let side = self.read_side(g, s, y);
                self.mode.set_side(g, side);
            }
        }
        if !(fired_has(Guard::CvDot) && old == self.sched) {
            let side = self.read_side(Guard::CvDot, s, y);
            self.mode.set_side(Guard::CvDot, side);
        }
    }
}

/// Everything of the discrete state the frozen-mode right-hand side reads
/// ([`super::loads::evaluate`] with [`ModeSource::Frozen`]): T_f and T_v (x10', x11',
/// c_v'), which α1 (eqs. 27, 29: f, hence x10', x12', c_v'), the feed gate (x11', eq. 32),
/// whether the vortex is on the chord (C_M^v, eq. 31) and the shedding instant (τ_v in
/// C_M^v). Nothing else of the mode is read: the sides of α, α', x10 − 0.7 and x9 ± C_N1
/// act only through the schedule and the gate, the window only through the schedule and
/// `vortex_on_chord`. An event that leaves these equal leaves the RHS the same function.
#[derive(Clone, Copy, Debug, PartialEq)]
struct RhsInputs {
    inv_t_f: f64,
    inv_t_v: f64,
    reduced_alpha1: bool,
    feed: bool,
    vortex_on_chord: bool,
    s_shed: f64,
}

impl Aeroelastic {
    fn rhs_inputs(&self) -> RhsInputs {
        RhsInputs {
            inv_t_f: self.sched.inv_t_f,
            inv_t_v: self.sched.inv_t_v,
            reduced_alpha1: self.sched.reduced_alpha1,
            feed: self.mode.feed(),
            vortex_on_chord: self.mode.window.vortex_on_chord(),
            s_shed: self.s_shed,
        }
    }
}

/// Does this crossing shed a vortex (|x9| rising through C_N1) [D8]?
fn sheds(c: &Crossing) -> bool {
    (c.guard == Guard::X9Upper as usize && c.rising) || (c.guard == Guard::X9Lower as usize && !c.rising)
}

impl System<16> for Aeroelastic {
    #[inline]
    fn rhs(&self, s: f64, y: &[f64; 16], dy: &mut [f64; 16]) {
        self.eval(s, y, dy);
    }
}

impl Hybrid<16> for Aeroelastic {
    fn guard_count(&self) -> usize {
        match (self.switching, self.locate_kinks) {
            (Switching::FromState, _) => 0,
            (Switching::Events, false) => Guard::SWITCHING,
            (Switching::Events, true) => Guard::ALL.len(),
        }
    }

    fn guards(&self, s: f64, y: &[f64; 16], out: &mut [f64]) {
        let p = &self.params;
        // One pass over the shared front end: α, α' and c_v' come from the same kinematics.
        let fr = front(p, &self.motion, s, y);
        out[0] = y[8] - p.table.c_n1;
        out[1] = y[8] + p.table.c_n1;
        out[2] = y[9] - super::params::lb::F_SWITCH;
        out[3] = fr.kin.alpha;
        out[4] = fr.kin.alpha_dot;
        out[5] = separation_rates(p, &fr, y, &self.sched).2;
        out[6] = self.guard_value(Guard::Clock, s, y);
        if out.len() > Guard::SWITCHING {
            for g in [Guard::KinkXhat, Guard::KinkBreak, Guard::KinkZero] {
                out[g as usize] = self.guard_value(g, s, y);
            }
        }
    }

    fn guard(&self, k: usize, s: f64, y: &[f64; 16]) -> f64 {
        self.guard_value(Guard::from_index(k), s, y)
    }

    /// Each side guard is armed only in the direction that leaves its side; the clock
    /// guard only while a window edge is ahead [D11].
    fn armed(&self, k: usize) -> Direction {
        match Guard::from_index(k) {
            Guard::Clock => match self.mode.window {
                Window::First | Window::Second => Direction::Rising,
                Window::Never | Window::Past => Direction::Disarmed,
            },
            g => {
                if self.mode.side(g) {
                    Direction::Falling
                } else {
                    Direction::Rising
                }
            }
        }
    }

    /// Switches the mode ([D8], [D11]) and reports whether the right-hand side changed
    /// (see [`RhsInputs`]); a kink always cuts the step (that is why it is located).
    fn apply(&mut self, s: f64, y: &[f64; 16], crossings: &[Crossing]) -> bool {
        let before = self.rhs_inputs();
        for c in crossings {
            match Guard::from_index(c.guard) {
                Guard::Clock => {
                    self.mode.window = match self.mode.window {
                        Window::First => Window::Second,
                        _ => Window::Past,
                    }
                }
                g => self.mode.set_side(g, c.rising),
            }
            if sheds(c) {
                self.s_shed = s;
                self.mode.window = Window::First;
            }
        }
        self.reread(s, y, crossings);
        let kink = crossings.iter().any(|c| c.guard >= Guard::SWITCHING);
        kink || self.rhs_inputs() != before
    }

    /// Plain formulation: the vortex clock is reset at the end of the accepted step in
    /// which |x9| rose through C_N1, and the FSAL stage is then refreshed (docs/model.md §7).
    fn after_step(&mut self, _s_prev: f64, y_prev: &[f64; 16], s: f64, y: &[f64; 16]) -> bool {
        if self.switching != Switching::FromState {
            return false;
        }
        let cn1 = self.params.table.c_n1;
        let rose = (y_prev[8] < cn1 && y[8] >= cn1) || (y_prev[8] > -cn1 && y[8] <= -cn1);
        if rose {
            self.s_shed = s;
        }
        rose
    }
}
