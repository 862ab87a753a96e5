//! The structure equations (docs/model.md §6) against analytic facts: with μ → ∞ the loads
//! vanish and the section is an undamped linear 2-DOF oscillator — its energy is conserved
//! and the linearisation's structural frequencies are the roots of
//! det(K − ω² M) = 0 with M = [[1, x_α], [x_α, r_α²]], K = diag((ω̄/U*)², r_α²/U*²).

use lbsweep::analysis::stability::linearise;
use lbsweep::model::{ModelOptions, Switching};
use lbsweep::ode::{Control, Dense, Observer};
use lbsweep::run::{Settings, TrajectorySpec, trajectory};

fn vacuum() -> ModelOptions {
    let mut o = ModelOptions::default();
    o.structure.mu = 1e12;
    o
}

struct Energy {
    k1: f64,
    k2: f64,
    xa: f64,
    r2: f64,
    values: Vec<f64>,
}

impl Energy {
    fn of(&self, y: &[f64; 16]) -> f64 {
        let (a, ad, x, xd) = (y[12], y[13], y[14], y[15]);
        0.5 * (xd * xd + 2.0 * self.xa * xd * ad + self.r2 * ad * ad) + 0.5 * (self.k1 * x * x + self.k2 * a * a)
    }
}

impl<S> Observer<S, 16> for Energy {
    fn step(&mut self, _: &S, _: &Dense<16>, _: f64, y: &[f64; 16], _: bool) -> Control {
        let e = self.of(y);
        self.values.push(e);
        Control::Continue
    }
}

#[test]
fn energy_is_conserved_without_aerodynamic_loads() {
    let mut spec = TrajectorySpec::free(0.32, 0.05, 0.02, 500.0, Settings::with(Switching::Events, 1e-11));
    spec.model = vacuum();
    let (sys, y0) = spec.build().unwrap();
    let p = &sys.params;
    let st = &p.options.structure;
    let u = p.u_star;
    let mut en = Energy {
        k1: (st.omega_bar / u).powi(2),
        k2: st.r_alpha.powi(2) / (u * u),
        xa: st.x_alpha,
        r2: st.r_alpha.powi(2),
        values: vec![],
    };
    let e0 = en.of(&y0);
    trajectory(&spec, &mut en).unwrap();
    let drift = en.values.iter().map(|e| (e - e0).abs() / e0).fold(0.0, f64::max);
    assert!(drift < 1e-8, "relative energy drift {drift:e} over {} steps", en.values.len());
}

#[test]
fn structural_frequencies_are_analytic() {
    let o = vacuum();
    let lin = linearise(0.32, &o).unwrap();
    let st = o.structure;
    let u = 0.32 * o.airspeed.kappa();
    let (k1, k2) = ((st.omega_bar / u).powi(2), st.r_alpha.powi(2) / (u * u));
    let (r2, xa2) = (st.r_alpha.powi(2), st.x_alpha.powi(2));
    // (r² − x_α²) ω⁴ − (k1 r² + k2) ω² + k1 k2 = 0
    let (a, b, c) = (r2 - xa2, -(k1 * r2 + k2), k1 * k2);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let w = [((-b - disc) / (2.0 * a)).sqrt(), ((-b + disc) / (2.0 * a)).sqrt()];
    let mut found: Vec<f64> = lin.eigenvalues.iter().filter(|e| e.1 > 0.0).map(|e| e.1).collect();
    found.sort_by(f64::total_cmp);
    assert_eq!(found.len(), 2, "two oscillatory modes: {:?}", lin.eigenvalues);
    for (f, w) in found.iter().zip(w) {
        assert!((f - w).abs() < 1e-6 * w, "frequency {f} vs analytic {w}");
    }
    assert!(lin.max_real_part.abs() < 1e-6, "undamped: {}", lin.max_real_part);
}
