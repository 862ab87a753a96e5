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
