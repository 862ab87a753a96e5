//! Floquet multipliers: the eigenvalues of the monodromy matrix, the trivial one (the flow
//! direction, exactly 1 for an exact orbit) told apart from the others, which decide
//! stability.
//!
//! The monodromy lives in the extended state (16 states and τ_v). An orbit that sheds a
//! vortex every period keeps the clock: its reset at the shedding makes one multiplier 0
//! when the clock's value at the section does not act (the window is past), and a small
//! one otherwise. An orbit that never sheds has no clock (τ_v = +∞ throughout): its row
//! and column are dropped, leaving 16 multipliers.

use nalgebra::{Complex, DMatrix};

use super::variational::CLOCK;

/// Complex numbers in records as (re, im) pairs (nalgebra's own serde support is a
/// feature this crate leaves off: it would build serde for all of nalgebra's types).
pub mod complex_pairs {
    use nalgebra::Complex;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[Complex<f64>], s: S) -> Result<S::Ok, S::Error> {
        v.iter().map(|z| (z.re, z.im)).collect::<Vec<_>>().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Complex<f64>>, D::Error> {
        Ok(Vec::<(f64, f64)>::deserialize(d)?.into_iter().map(|(re, im)| Complex::new(re, im)).collect())
    }

    /// The same for one optional number.
    pub mod option {
        use nalgebra::Complex;
        use serde::{Deserialize, Deserializer, Serialize, Serializer};

        pub fn serialize<S: Serializer>(v: &Option<Complex<f64>>, s: S) -> Result<S::Ok, S::Error> {
            v.map(|z| (z.re, z.im)).serialize(s)
        }

        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Complex<f64>>, D::Error> {
            Ok(Option::<(f64, f64)>::deserialize(d)?.map(|(re, im)| Complex::new(re, im)))
        }
    }
}

/// The multipliers of one orbit.
#[derive(Clone, Debug, PartialEq)]
pub struct Multipliers {
    /// The one nearest 1.
    pub trivial: Complex<f64>,
    /// The others, by decreasing modulus (then by decreasing imaginary part).
    pub others: Vec<Complex<f64>>,
}

impl Multipliers {
    /// The monodromy's multipliers; `clock` keeps τ_v's row and column.
    pub fn of(monodromy: &DMatrix<f64>, clock: bool) -> Multipliers {
        let m = if clock { monodromy.clone() } else { monodromy.clone().remove_row(CLOCK).remove_column(CLOCK) };
        let mut all: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
        let near =
            (0..all.len()).min_by(|&a, &b| (all[a] - 1.0).norm().total_cmp(&(all[b] - 1.0).norm())).expect("a non-empty matrix");
        let trivial = all.remove(near);
        all.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
        Multipliers { trivial, others: all }
    }

    /// The largest modulus of the nontrivial multipliers.
    pub fn max_abs(&self) -> f64 {
        self.others.first().map_or(0.0, |z| z.norm())
    }

    /// Asymptotically stable: every nontrivial multiplier inside the unit circle.
    pub fn stable(&self) -> bool {
        self.max_abs() < 1.0
    }

    /// All multipliers, the trivial one first (the table's order).
    pub fn listed(&self) -> Vec<Complex<f64>> {
        std::iter::once(self.trivial).chain(self.others.iter().copied()).collect()
    }

    /// Test function of a period doubling: Π(μ + 1), changing sign when a real multiplier
    /// passes −1.
    pub fn flip_test(&self) -> f64 {
        self.others.iter().fold(Complex::new(1.0, 0.0), |p, z| p * (z + 1.0)).re
    }

    /// Test function of a Neimark–Sacker point: Π(|μ|² − 1) over the complex pairs (one
    /// factor per pair), changing sign when a pair passes the unit circle.
    pub fn torus_test(&self) -> f64 {
        self.others.iter().filter(|z| z.im > COMPLEX).fold(1.0, |p, z| p * (z.norm_sqr() - 1.0))
    }

    /// The number of complex pairs (the torus test changes meaning when it changes).
    pub fn complex_pairs(&self) -> usize {
        self.others.iter().filter(|z| z.im > COMPLEX).count()
    }
}

/// |Im μ| above which a multiplier counts as complex.
const COMPLEX: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;

    /// A monodromy with the trivial multiplier 1, a real multiplier `r` and a complex pair
    /// ρ e^{±iθ} (a rotation block), in a basis that is not the eigenbasis.
    fn monodromy(r: f64, rho: f64, theta: f64) -> DMatrix<f64> {
        let mut d = DMatrix::identity(4, 4);
        d[(1, 1)] = r;
        let (c, s) = (rho * theta.cos(), rho * theta.sin());
        (d[(2, 2)], d[(2, 3)], d[(3, 2)], d[(3, 3)]) = (c, -s, s, c);
        let b = DMatrix::from_fn(4, 4, |i, j| if i == j { 2.0 } else { 0.1 * (i + 2 * j) as f64 });
        &b * d * b.try_inverse().unwrap()
    }

    #[test]
    fn the_trivial_multiplier_and_the_test_functions_of_flip_and_torus() {
        let m = Multipliers::of(&monodromy(-0.9, 0.8, 2.0), true);
        assert!((m.trivial - 1.0).norm() < 1e-12, "{m:?}");
        assert!((m.max_abs() - 0.9).abs() < 1e-12 && m.stable(), "{m:?}");
        assert_eq!(m.complex_pairs(), 1);
        // A real multiplier through −1 flips the sign of the flip test only; a pair
        // through the unit circle the sign of the torus test only.
        let past_flip = Multipliers::of(&monodromy(-1.1, 0.8, 2.0), true);
        assert!(m.flip_test() > 0.0 && past_flip.flip_test() < 0.0);
        assert!(m.torus_test() * past_flip.torus_test() > 0.0);
        let past_torus = Multipliers::of(&monodromy(-0.9, 1.2, 2.0), true);
        assert!(m.torus_test() < 0.0 && past_torus.torus_test() > 0.0);
        assert!(m.flip_test() * past_torus.flip_test() > 0.0);
        assert!(!past_flip.stable() && !past_torus.stable());
    }
}
