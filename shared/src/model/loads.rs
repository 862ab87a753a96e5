//! The aerodynamic loads and the 16-state right-hand side of the coupled system, in one
//! pass (docs/model.md §3–6): inputs → attached flow (eqs. 14–18) → separation (eqs. 19–25) →
//! vortex (eqs. 30–34) → totals [D6] → structure (eqs. 1–2).
//!
//! This is the hot path. It is written once and used by both switching formulations:
//! the discrete state comes either from a frozen [`Mode`] (events) or from the state
//! itself ([`ModeSource::FromState`]). Transcendentals per call: sin_cos α, atan ξ' for α̂
//! (at the default a_h = −0.5; atan2 for any other a_h, see [`lb_inputs`]), one exp (f is
//! shared by x10' and x12'), two or three sqrt, one sin (x̂^m term), and a cos only while
//! the vortex is on the chord.

use super::kinematics::{Kinematics, Motion, lb_inputs};
use super::mode::{Mode, Schedule, Window, alpha1, x10_high};
use super::params::{Params, lb};
use super::separation::kirchhoff_f;

/// Every load coefficient and its parts at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Loads {
    pub c_n: f64,
    pub c_m: f64,
    pub c_c: f64,
    pub c_l: f64,
    pub c_d: f64,
    /// C_N^I, C_N^C, C_N^f, C_N^v.
    pub c_n_i: f64,
    pub c_n_c: f64,
    pub c_n_f: f64,
    pub c_n_v: f64,
    /// C_M^I, C_M^q [D4], C_M^f, C_M^v.
    pub c_m_i: f64,
    pub c_m_q: f64,
    pub c_m_f: f64,
    pub c_m_v: f64,
    /// LB inputs α̂ (eq. 37) and q (eq. 38).
    pub alpha_hat: f64,
    pub q: f64,
    /// Vortex feed rate c_v' (eq. 33) and the break angle α1 in force.
    pub cv_dot: f64,
    pub alpha1: f64,
}

/// Where the discrete state comes from.
#[derive(Clone, Copy, Debug)]
pub enum ModeSource<'a> {
    /// Frozen mode and its cached schedule (event-located formulation).
    Frozen(&'a Mode, &'a Schedule),
    /// Decided from the state at this evaluation (plain formulation, docs/model.md §7).
    FromState,
}

/// The part shared by the RHS and the c_v' guard: kinematics, inputs, x1', x2', C_N^C.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Front {
    pub kin: Kinematics,
    pub alpha_hat: f64,
    pub q: f64,
    pub dx1: f64,
    pub dx2: f64,
    pub c_n_c: f64,
}

#[inline(always)]
pub(crate) fn front(p: &Params, motion: &Motion, s: f64, y: &[f64; 16]) -> Front {
    let kin = motion.at(s, y);
    let (alpha_hat, q) = lb_inputs(&kin, p.options.structure.a_h);
    let c = &p.c;
    let drive = alpha_hat + 0.5 * q;
    Front {
        kin,
        alpha_hat,
        q,
        dx1: -c.pole[0] * y[0] + drive,
        dx2: -c.pole[1] * y[1] + drive,
        c_n_c: c.cnc1 * y[0] + c.cnc2 * y[1],
    }
}

/// f target, x10' and c_v' (eqs. 24, 33) under a schedule.
#[inline(always)]
pub(crate) fn separation_rates(p: &Params, fr: &Front, y: &[f64; 16], sched: &Schedule) -> (f64, f64, f64, f64) {
    let c = &p.c;
    let x10 = y[9];
    let a1 = alpha1(p, sched.reduced_alpha1, x10);
    let alpha_f = y[8] * c.inv_c_n_alpha; // [D5]
    let f = kirchhoff_f(alpha_f, a1, c.inv_s1, c.inv_s2);
    let dx10 = (f - x10) * sched.inv_t_f;
    let sq = x10.sqrt();
    let half = 0.5 * (1.0 + sq);
    let cv_dot = -fr.c_n_c * (0.25 * dx10) * (1.0 + 1.0 / sq) + (c.cnc1 * fr.dx1 + c.cnc2 * fr.dx2) * (1.0 - half * half);
    (f, dx10, cv_dot, a1)
}

/// Sides of two factors such that "sides equal" ⇔ product ≥ 0, exactly also when a
/// factor is zero (αα' ≥ 0 of eqs. 26, 27, 34 and α c_v' ≥ 0 of eq. 32 hold at a zero
/// factor): a zero factor takes the side of the other one.
#[inline(always)]
pub(crate) fn product_sides(a: f64, b: f64) -> (bool, bool) {
    match (a == 0.0, b == 0.0) {
        (false, false) => (a >= 0.0, b >= 0.0),
        (true, false) => (b >= 0.0, b >= 0.0),
        (false, true) => (a >= 0.0, a >= 0.0),
        (true, true) => (true, true),
    }
}

/// Sides of the state-readable guards (x9 ± C_N1, x10 − 0.7, α, α') with the window of τ_v;
/// the c_v' side is set by the caller once c_v' is known.
#[inline(always)]
pub(crate) fn sides_from_state(p: &Params, kin: &Kinematics, y: &[f64; 16], tau_v: f64) -> Mode {
    let cn1 = p.table.c_n1;
    let (a, ad) = product_sides(kin.alpha, kin.alpha_dot);
    Mode::new(
        [
            y[8] - cn1 >= 0.0,
            y[8] + cn1 > 0.0, // x9 = −C_N1 exactly is the vortex phase (|x9| ≥ C_N1)
            x10_high(y[9]),
            a,
            ad,
            true,
        ],
        [true; 3],
        Window::of(tau_v, p.table.t_vl),
    )
}

/// Evaluates the right-hand side into `dy` and returns the loads. `tau_v` is s − s_shed
/// (+∞ before the first shedding, [D8]).
#[inline(always)]
pub fn evaluate(p: &Params, motion: &Motion, s: f64, y: &[f64; 16], tau_v: f64, src: ModeSource, dy: &mut [f64; 16]) -> Loads {
    let c = &p.c;
    let fr = front(p, motion, s, y);
    let (ah, q) = (fr.alpha_hat, fr.q);

    // Attached flow, eq. 18 in s [D1].
    let dx3 = -c.pole[2] * y[2] + ah;
    let dx4 = -c.pole[3] * y[3] + q;
    let dx5 = -c.pole[4] * y[4] + ah;
    let dx6 = -c.pole[5] * y[5] + ah;
    let dx7 = -c.pole[6] * y[6] + q;
    let dx8 = -c.pole[7] * y[7] + q;
    let c_n_i = c.four_over_m * dx3 + c.one_over_m * dx4;
    let c_m_i = c.cmi5 * dx5 + c.cmi6 * dx6 + c.cmi8 * dx8;
    let c_m_q = c.cmq * y[6]; // [D4]
    let dx9 = (fr.c_n_c + c_n_i - y[8]) * c.inv_t_p;

    // Discrete state: frozen, or read from the state (docs/model.md §7).
    let (sched, window, feed_sides) = match src {
        ModeSource::Frozen(m, sch) => (*sch, m.window, Some(m.feed())),
        ModeSource::FromState => {
            let m = sides_from_state(p, &fr.kin, y, tau_v);
            (m.schedule(p), m.window, None)
        }
    };
    let (f, dx10, cv_dot, a1) = separation_rates(p, &fr, y, &sched);
    let dx12 = (f - y[11]) * c.inv_x12_time;
    let feed = match feed_sides {
        Some(g) => g,
        // Eq. 32 literally: 0 < τ_v < 2T_vl (the frozen mode uses the right-hand limit).
        None => fr.kin.alpha * cv_dot >= 0.0 && tau_v > 0.0 && tau_v < 2.0 * p.table.t_vl,
    };
    let dx11 = if feed { cv_dot - y[10] * sched.inv_t_v } else { -y[10] * sched.inv_t_v };

    // Loads (eqs. 19–22, 30–31) and totals [D6].
    let sq10 = y[9].sqrt();
    let h10 = 0.5 * (1.0 + sq10);
    let c_n_f = fr.c_n_c * h10 * h10;
    let xh = y[9].max(y[11]);
    let hh = 0.5 * (1.0 + xh.sqrt());
    let t = &p.table;
    let c_m_f =
        (t.k0 + t.k1 * (1.0 - xh) + t.k2 * crate::math::sin(std::f64::consts::PI * xh.powi(lb::M_EXP))) * fr.c_n_c * hh * hh;
    let c_c = c.cc_factor * fr.c_n_c * fr.c_n_c * sq10;
    let c_n_v = y[10];
    let c_m_v = if window.vortex_on_chord() { -0.25 * (1.0 - crate::math::cos(c.pi_over_t_vl * tau_v)) * y[10] } else { 0.0 };
    let c_n = c_n_i + c_n_f + c_n_v;
    let c_m = p.options.c_m0 + c_m_i + c_m_q + c_m_f + c_m_v;
    let k = &fr.kin;
    let cs = c.chord_sign * c_c; // [D10]: printed sign gives C_L = C_N cos α − C_C sin α
    let c_l = c_n * k.cos_a + cs * k.sin_a;
    let c_d = c_n * k.sin_a - cs * k.cos_a;

    dy[0] = fr.dx1;
    dy[1] = fr.dx2;
    dy[2] = dx3;
    dy[3] = dx4;
    dy[4] = dx5;
    dy[5] = dx6;
    dy[6] = dx7;
    dy[7] = dx8;
    dy[8] = dx9;
    dy[9] = dx10;
    dy[10] = dx11;
    dy[11] = dx12;
    dy[12] = k.alpha_dot;
    dy[14] = k.xi_dot;
    match k.prescribed_accel {
        Some((aa, xa)) => {
            dy[13] = aa;
            dy[15] = xa;
        }
        None => {
            // Structure, docs/model.md §6: (C_L cos α + C_D sin α) of eq. 2 is C_N.
            let r1 = c.lift_factor * c_l + c.plunge_damp * k.xi_dot + c.plunge_stiff * k.xi;
            let r2 = c.normal_factor * c_n + c.moment_factor * c_m + c.pitch_damp * k.alpha_dot + c.pitch_stiff * k.alpha;
            dy[15] = c.minv[0][0] * r1 + c.minv[0][1] * r2;
            dy[13] = c.minv[1][0] * r1 + c.minv[1][1] * r2;
        }
    }
    Loads {
        c_n,
        c_m,
        c_c,
        c_l,
        c_d,
        c_n_i,
        c_n_c: fr.c_n_c,
        c_n_f,
        c_n_v,
        c_m_i,
        c_m_q,
        c_m_f,
        c_m_v,
        alpha_hat: ah,
        q,
        cv_dot,
        alpha1: a1,
    }
}
