//! The discrete (hybrid) state of the LB model: which side of every switching surface the
//! right-hand side assumes, the vortex-clock window, and the schedule of §5 that turns
//! them into T_f, T_v, α1 and the vortex-feed gate.
//!
//! One [`Mode`] serves both formulations (docs/model.md §7): with events it is frozen over a
//! step and changed only at located crossings; without events [`Mode::from_state`] is
//! recomputed at every RHS evaluation.

use super::params::{Params, lb};

/// The guard surfaces of docs/model.md §7, in monitor order. The first six record a side in
/// the mode; `Clock` is the τ_v window; the kinks (optional) only cut steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Guard {
    /// x9 − C_N1: phase; upward crossing sheds a vortex (τ_v reset) [D8].
    X9Upper = 0,
    /// x9 + C_N1: phase; downward crossing sheds a vortex [D8].
    X9Lower = 1,
    /// x10 − 0.7: T_f in the reattachment phase (eq. 28).
    X10 = 2,
    /// α (x13): sign of αα' and of α·c_v' [D7].
    Alpha = 3,
    /// α' (x14): sign of αα' [D7].
    AlphaDot = 4,
    /// c_v': vortex feed gate of eq. 32.
    CvDot = 5,
    /// τ_v − T_vl or τ_v − 2T_vl, whichever window edge is ahead (time events).
    Clock = 6,
    /// Kink x10 − x12 (x̂ of eq. 22).
    KinkXhat = 7,
    /// Kink |α_f| − α1 (branch of eq. 10).
    KinkBreak = 8,
    /// Kink α_f = 0 (|z| in eq. 10).
    KinkZero = 9,
}

impl Guard {
    pub const ALL: [Guard; 10] = [
        Guard::X9Upper,
        Guard::X9Lower,
        Guard::X10,
        Guard::Alpha,
        Guard::AlphaDot,
        Guard::CvDot,
        Guard::Clock,
        Guard::KinkXhat,
        Guard::KinkBreak,
        Guard::KinkZero,
    ];
    /// Guards that switch the RHS (the kinks follow them).
    pub const SWITCHING: usize = 7;

    pub fn from_index(k: usize) -> Guard {
        Guard::ALL[k]
    }

    /// Stable name used in tables and messages.
    pub fn name(self) -> &'static str {
        match self {
            Guard::X9Upper => "x9-CN1",
            Guard::X9Lower => "x9+CN1",
            Guard::X10 => "x10-0.7",
            Guard::Alpha => "alpha",
            Guard::AlphaDot => "alpha_dot",
            Guard::CvDot => "cv_dot",
            Guard::Clock => "tau_v_window",
            Guard::KinkXhat => "kink_x10-x12",
            Guard::KinkBreak => "kink_|alpha_f|-alpha1",
            Guard::KinkZero => "kink_alpha_f",
        }
    }
}

/// Where the vortex clock τ_v stands (docs/model.md §5 columns, [D8], [D11]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Window {
    /// No vortex shed yet: τ_v = +∞; the "τ_v > 2T_vl" column applies [D11].
    Never,
    /// 0 ≤ τ_v ≤ T_vl.
    First,
    /// T_vl < τ_v ≤ 2T_vl.
    Second,
    /// τ_v > 2T_vl.
    Past,
}

impl Window {
    /// The window of τ_v (`f64::INFINITY` for never shed).
    pub fn of(tau_v: f64, t_vl: f64) -> Window {
        if tau_v == f64::INFINITY {
            Window::Never
        } else if tau_v <= t_vl {
            Window::First
        } else if tau_v <= 2.0 * t_vl {
            Window::Second
        } else {
            Window::Past
        }
    }

    /// The window a (re)start at τ_v enters: like [`Window::of`], but an edge τ_v = T_vl
    /// or 2T_vl belongs to the window after it, as a tiny step along the flow (τ_v' = 1)
    /// shows [D11]. Otherwise a start exactly on an edge would arm a guard that sits at
    /// zero and never leaves its side.
    pub fn entered(tau_v: f64, t_vl: f64) -> Window {
        if tau_v == f64::INFINITY {
            Window::Never
        } else if tau_v < t_vl {
            Window::First
        } else if tau_v < 2.0 * t_vl {
            Window::Second
        } else {
            Window::Past
        }
    }

    /// 0 < τ_v < 2T_vl: the vortex is over the chord (feed of eq. 32, C_M^v of eq. 31).
    pub fn vortex_on_chord(self) -> bool {
        matches!(self, Window::First | Window::Second)
    }
}

/// The frozen discrete state: one side per surface (bit k set ⇔ guard k ≥ 0) and the
/// vortex-clock window [D11].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Mode {
    sides: u16,
    pub window: Window,
}

/// T_f, T_v and α1 as the schedule gives them, plus the gates (docs/model.md §5 table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    pub inv_t_f: f64,
    pub inv_t_v: f64,
    /// α1 = α10 − (1 − x10)^0.25 δα1 (eq. 27) instead of α10.
    pub reduced_alpha1: bool,
    pub vortex_phase: bool,
    pub aa_nonneg: bool,
}

impl Mode {
    pub fn new(sides: [bool; Guard::SWITCHING - 1], kinks: [bool; 3], window: Window) -> Mode {
        let mut m = Mode { sides: 0, window };
        for (k, &b) in sides.iter().chain(kinks.iter()).enumerate() {
            let idx = if k < 6 { k } else { k + 1 };
            m.set_side_index(idx, b);
        }
        m
    }

    /// Is guard `g` on its non-negative side?
    #[inline]
    pub fn side(&self, g: Guard) -> bool {
        self.sides & (1 << g as u16) != 0
    }

    #[inline]
    pub fn set_side(&mut self, g: Guard, nonneg: bool) {
        self.set_side_index(g as usize, nonneg);
    }

    fn set_side_index(&mut self, k: usize, nonneg: bool) {
        if nonneg { self.sides |= 1 << k } else { self.sides &= !(1 << k) }
    }

    /// Vortex-shedding phase |x9| ≥ C_N1.
    #[inline]
    pub fn vortex_phase(&self) -> bool {
        self.side(Guard::X9Upper) || !self.side(Guard::X9Lower)
    }

    /// αα' ≥ 0 [D7].
    #[inline]
    pub fn aa_nonneg(&self) -> bool {
        self.side(Guard::Alpha) == self.side(Guard::AlphaDot)
    }

    /// Vortex feed of eq. 32 on: α·c_v' ≥ 0 and 0 < τ_v < 2T_vl.
    #[inline]
    pub fn feed(&self) -> bool {
        self.side(Guard::Alpha) == self.side(Guard::CvDot) && self.window.vortex_on_chord()
    }

    /// The schedule of docs/model.md §5 (eqs. 26–29, 34).
    #[inline]
    pub fn schedule(&self, p: &Params) -> Schedule {
        schedule(p, self.vortex_phase(), self.aa_nonneg(), self.window, self.side(Guard::X10))
    }

    /// A compact label for tables: phase, αα' sign, x10 side, feed gate, window,
    /// e.g. `V aa+ f>.7 feed W1`.
    pub fn label(&self) -> String {
        format!(
            "{} aa{} f{}.7 {} {}",
            if self.vortex_phase() { "V" } else { "R" },
            if self.aa_nonneg() { "+" } else { "-" },
            if self.side(Guard::X10) { ">" } else { "<" },
            if self.feed() { "feed" } else { "nofeed" },
            match self.window {
                Window::Never => "W-",
                Window::First => "W1",
                Window::Second => "W2",
                Window::Past => "W3",
            }
        )
    }
}

/// The schedule table of docs/model.md §5 as a pure function of the discrete state.
#[inline]
pub fn schedule(p: &Params, vortex: bool, aa_nonneg: bool, window: Window, x10_high: bool) -> Schedule {
    let t = &p.table;
    let (t_f, t_v, reduced) = if vortex {
        match (window, aa_nonneg) {
            (Window::First, true) => (3.0 * t.t_f0, t.t_v0, false),
            (Window::Second, true) => (t.t_f0 / 3.0, 0.25 * t.t_v0, false),
            (Window::First | Window::Second, false) => (0.5 * t.t_f0, 0.5 * t.t_v0, true),
            (Window::Past | Window::Never, aa) => (4.0 * t.t_f0, 0.9 * t.t_v0, !aa),
        }
    } else {
        (if x10_high { t.t_f0 } else { 2.0 * t.t_f0 }, t.t_v0, false)
    };
    Schedule { inv_t_f: 1.0 / t_f, inv_t_v: 1.0 / t_v, reduced_alpha1: reduced, vortex_phase: vortex, aa_nonneg }
}

/// α1 of eqs. 27 and 29.
#[inline]
pub fn alpha1(p: &Params, reduced: bool, x10: f64) -> f64 {
    if reduced { p.table.alpha10 - (1.0 - x10).max(0.0).sqrt().sqrt() * p.table.d_alpha1 } else { p.table.alpha10 }
}

/// x10 ≥ 0.7 (eq. 28).
#[inline]
pub fn x10_high(x10: f64) -> bool {
    x10 >= lb::F_SWITCH
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::ModelOptions;

    #[test]
    fn schedule_matches_the_table_of_section_5() {
        let p = Params::at_mach(0.3, &ModelOptions::default()).unwrap();
        let (tf0, tv0) = (p.table.t_f0, p.table.t_v0);
        let tf = |v, aa, w, hi| 1.0 / schedule(&p, v, aa, w, hi).inv_t_f;
        let tv = |v, aa, w, hi| 1.0 / schedule(&p, v, aa, w, hi).inv_t_v;
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(tf(true, true, Window::First, true), 3.0 * tf0));
        assert!(close(tf(true, true, Window::Second, true), tf0 / 3.0));
        assert!(close(tf(true, false, Window::First, true), tf0 / 2.0));
        assert!(close(tf(true, false, Window::Second, false), tf0 / 2.0));
        assert!(close(tf(true, true, Window::Past, true), 4.0 * tf0));
        assert!(close(tf(true, false, Window::Never, true), 4.0 * tf0)); // [D11]
        assert!(close(tf(false, false, Window::First, true), tf0));
        assert!(close(tf(false, true, Window::First, false), 2.0 * tf0));
        assert!(close(tv(true, true, Window::First, true), tv0));
        assert!(close(tv(true, true, Window::Second, true), 0.25 * tv0));
        assert!(close(tv(true, false, Window::Second, true), 0.5 * tv0));
        assert!(close(tv(true, true, Window::Past, true), 0.9 * tv0));
        assert!(close(tv(false, false, Window::Second, true), tv0));
        assert!(schedule(&p, true, false, Window::First, true).reduced_alpha1);
        assert!(!schedule(&p, false, false, Window::First, true).reduced_alpha1);
        assert!(!schedule(&p, true, true, Window::First, true).reduced_alpha1);
    }

    #[test]
    fn mode_bits_and_derived_gates() {
        let mut m = Mode::new([false, true, true, true, true, true], [false; 3], Window::First);
        assert!(!m.vortex_phase() && m.aa_nonneg() && m.feed());
        m.set_side(Guard::X9Upper, true);
        assert!(m.vortex_phase());
        m.set_side(Guard::AlphaDot, false);
        assert!(!m.aa_nonneg());
        m.set_side(Guard::CvDot, false);
        assert!(!m.feed());
        m.window = Window::Past;
        m.set_side(Guard::CvDot, true);
        assert!(!m.feed(), "no feed once the vortex has left the chord");
        assert_eq!(Window::of(f64::INFINITY, 5.0), Window::Never);
        assert_eq!(Window::of(5.0, 5.0), Window::First);
        assert_eq!(Window::of(10.0, 5.0), Window::Second);
        assert_eq!(Window::of(10.1, 5.0), Window::Past);
    }
}
