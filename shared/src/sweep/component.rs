//! A component of the 16-state vector an initial condition can set (docs/model.md §1 numbering:
//! x1 … x16, x13 = α, x14 = α', x15 = ξ, x16 = ξ'), named as sweep files and tables name
//! it, and the values that are physically meaningful for it.
//!
//! The four initial-condition names that sweep files have always used (`alpha0`,
//! `alpha_dot0`, `xi0`, `xi_dot0`, docs/model.md §9) are aliases of x13 … x16 and remain their
//! names in the tables, so a basin grid over `alpha0` and one over `x13` are the same sweep
//! (same plan, same columns). "The four initial rates" of the issue are read as these four
//! initial values; the two rates among them, α'0 and ξ'0, are the states x14 and x16. The
//! accelerations α''0, ξ''0 are not free (eqs. 1–2 give them from the state) and the vortex
//! clock τ_v is hybrid state, not a component: an explicit base may set it (`tau_v0`).

use serde::{Deserialize, Serialize};

/// State x(index + 1); `index` in 0..16.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Component(u8);

/// The structural initial values of docs/model.md §9, aliases of x13 … x16.
const ALIASES: [&str; 4] = ["alpha0", "alpha_dot0", "xi0", "xi_dot0"];

impl Component {
    pub const ALPHA: Component = Component(12);
    pub const ALPHA_DOT: Component = Component(13);
    pub const XI: Component = Component(14);
    pub const XI_DOT: Component = Component(15);

    /// x`n` for n in 1..=16.
    pub fn x(n: usize) -> Option<Component> {
        (1..=16).contains(&n).then(|| Component(n as u8 - 1))
    }

    /// Index into the state vector (x1 is 0).
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// A structural state (x13 … x16): one of the four values a seed gives (docs/model.md §9).
    pub fn is_structural(self) -> bool {
        self.0 >= 12
    }

    /// `x1` … `x16`, or an alias (`alpha0` is x13, `alpha_dot0` x14, `xi0` x15,
    /// `xi_dot0` x16).
    pub fn parse(s: &str) -> Option<Component> {
        if let Some(k) = ALIASES.iter().position(|a| *a == s) {
            return Some(Component(12 + k as u8));
        }
        let n = s.strip_prefix('x')?;
        // `x01` or `x+1` are not names of states.
        if n.starts_with(['0', '+']) {
            return None;
        }
        Component::x(n.parse().ok()?)
    }

    /// `x1` … `x16`.
    pub fn state_name(self) -> String {
        format!("x{}", self.0 + 1)
    }

    /// The column holding the initial value of this component: the docs/model.md §9 names for
    /// x13 … x16 (`alpha0`, …, as the tables have always had), `x1_0` … `x12_0` for the
    /// aerodynamic states (the final state has the columns `x1` … `x16`).
    pub fn column(self) -> String {
        if self.is_structural() { ALIASES[self.0 as usize - 12].to_string() } else { format!("x{}_0", self.0 + 1) }
    }

    /// Every component, x1 first.
    pub fn all() -> impl Iterator<Item = Component> {
        (0..16u8).map(Component)
    }

    /// Why `v` is no initial value of this component, if it is not one: not finite, or a
    /// separation point x10 = f' or x12 = f'' outside [0, 1] (docs/model.md §5: f is a chord
    /// fraction, and √x10, √x̂ enter the loads).
    pub fn value_problem(self, v: f64) -> Option<String> {
        if !v.is_finite() {
            return Some(format!("{v} is not a finite number"));
        }
        if (self.0 == 9 || self.0 == 11) && !(0.0..=1.0).contains(&v) {
            let what = if self.0 == 9 { "x10 = f'" } else { "x12 = f''" };
            return Some(format!("{what} is a separation point, a chord fraction in [0, 1] (got {v})"));
        }
        let (bound, what) = self.bound();
        if v.abs() > bound {
            return Some(format!("|{}| must be <= {bound} ({what}; got {v:?})", self.state_name()));
        }
        None
    }

    /// The largest magnitude an initial value of this state may have, and why: far past
    /// anything the section does, so that a start is never refused for being unusual, only
    /// for being absurd (a run from |α| = 1e300 fails with "step size too small", which
    /// names no cause). x1 … x9 and x11 are lift and lag states in units of the normal
    /// force coefficient (|C_N| < 3 on this aerofoil); α is an angle; α' and ξ' are rates
    /// per unit s (a cycle lasts about 26 s); ξ is the plunge in semichords.
    pub fn bound(self) -> (f64, &'static str) {
        match self.0 {
            9 | 11 => (1.0, "a chord fraction"),
            12 => (std::f64::consts::PI, "a pitch angle in radians"),
            13 => (10.0, "a pitch rate in radians per unit s"),
            14 => (100.0, "a plunge in semichords"),
            15 => (10.0, "a plunge rate in semichords per unit s"),
            _ => (100.0, "an aerodynamic state in units of the normal force coefficient"),
        }
    }
}

/// What a sweep file may name as a component, for error messages.
pub const COMPONENT_NAMES: &str = "x1 … x16, or alpha0 (x13), alpha_dot0 (x14), xi0 (x15), xi_dot0 (x16)";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_aliases() {
        assert_eq!(Component::parse("x13"), Some(Component::ALPHA));
        assert_eq!(Component::parse("alpha0"), Some(Component::ALPHA));
        assert_eq!(Component::parse("xi_dot0"), Component::parse("x16"));
        assert_eq!(Component::parse("x1").map(Component::index), Some(0));
        for bad in ["x0", "x17", "x01", "x+1", "alpha", "X1", ""] {
            assert_eq!(Component::parse(bad), None, "{bad}");
        }
        assert_eq!(Component::ALPHA.column(), "alpha0");
        assert_eq!(Component::x(9).unwrap().column(), "x9_0");
        assert_eq!(Component::x(10).unwrap().state_name(), "x10");
        assert_eq!(Component::all().filter(|c| c.is_structural()).count(), 4);
    }

    #[test]
    fn separation_points_are_chord_fractions() {
        let (x10, x12, x9) = (Component::x(10).unwrap(), Component::x(12).unwrap(), Component::x(9).unwrap());
        assert!(x10.value_problem(1.2).unwrap().contains("[0, 1]"));
        assert!(x12.value_problem(-0.1).is_some());
        assert_eq!(x10.value_problem(0.0), None);
        assert_eq!(x12.value_problem(1.0), None);
        assert_eq!(x9.value_problem(-3.0), None, "x9 = C'_N may be any finite value");
        assert!(Component::ALPHA.value_problem(f64::NAN).is_some());
        assert!(Component::x(2).unwrap().value_problem(1e300).unwrap().contains("|x2| must be <= 100"));
        assert!(Component::ALPHA.value_problem(4.0).is_some() && Component::ALPHA.value_problem(-3.0).is_none());
    }
}
