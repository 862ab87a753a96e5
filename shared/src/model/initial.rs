//! Initial conditions (docs/model.md §9, [D9]): the structural state (α0, α'0, ξ0, ξ'0) and
//! the aerodynamic states either at rest or at their quasi-steady values.

use super::kinematics::{Motion, lb_inputs};
use super::params::Params;
use super::separation::kirchhoff_f;
use crate::error::ModelError;

/// How the aerodynamic states x1–x12 start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum AeroStart {
    /// x1…x9 = 0, x11 = 0, x10 = x12 = 1 (attached), τ_v = +∞ (default).
    #[default]
    Rest,
    /// The attached-flow and separation states at the fixed point of their own equations
    /// for the initial α̂ and q (x9 = C_N^C, x10 = x12 = f(α_f, α10), x11 = 0).
    Steady,
}

/// An initial condition of the coupled system.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InitialCondition {
    pub alpha: f64,
    pub alpha_dot: f64,
    pub xi: f64,
    pub xi_dot: f64,
    pub aero: AeroStart,
}

impl InitialCondition {
    pub fn new(alpha: f64, xi: f64) -> Self {
        InitialCondition { alpha, alpha_dot: 0.0, xi, xi_dot: 0.0, aero: AeroStart::Rest }
    }

    /// The 16-state vector at s0 (for a prescribed motion, x13–x16 come from the motion).
    pub fn state(&self, p: &Params, motion: &Motion, s0: f64) -> Result<[f64; 16], ModelError> {
        for (i, v) in [self.alpha, self.alpha_dot, self.xi, self.xi_dot].into_iter().enumerate() {
            if !v.is_finite() {
                return Err(ModelError::NonFiniteState { index: 13 + i, value: v });
            }
        }
        let mut y = [0.0; 16];
        y[12] = self.alpha;
        y[13] = self.alpha_dot;
        y[14] = self.xi;
        y[15] = self.xi_dot;
        if let Motion::Prescribed { .. } = motion {
            let k = motion.at(s0, &y);
            y[12] = k.alpha;
            y[13] = k.alpha_dot;
            y[14] = k.xi;
            y[15] = k.xi_dot;
        }
        y[9] = 1.0;
        y[11] = 1.0;
        if self.aero == AeroStart::Steady {
            let k = motion.at(s0, &y);
            let (ah, q) = lb_inputs(&k, p.options.structure.a_h);
            let pole = &p.c.pole;
            let inputs = [ah + 0.5 * q, ah + 0.5 * q, ah, q, ah, ah, q, q];
            for i in 0..8 {
                y[i] = inputs[i] / pole[i];
            }
            y[8] = p.c.cnc1 * y[0] + p.c.cnc2 * y[1];
            let f = kirchhoff_f(y[8] * p.c.inv_c_n_alpha, p.table.alpha10, p.c.inv_s1, p.c.inv_s2);
            y[9] = f;
            y[11] = f;
        }
        Ok(y)
    }
}
