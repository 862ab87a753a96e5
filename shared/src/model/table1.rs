//! Table 1 of the paper (NACA0012 Leishman–Beddoes constants against Mach number) and
//! its linear interpolation, docs/model.md §2 [D2].
//!
//! The table is data, kept verbatim; [`Table1Row::at_mach`] is the only way to read it.

use crate::error::ModelError;

/// The Mach numbers of Table 1's columns.
pub const MACH_COLUMNS: [f64; 7] = [0.30, 0.40, 0.50, 0.60, 0.70, 0.75, 0.80];

/// One column of Table 1 (or an interpolated one). Angles in radians, times in semichords.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table1Row {
    /// C_Nα, normal-force slope (per rad).
    pub c_n_alpha: f64,
    /// α10, static break angle (rad).
    pub alpha10: f64,
    /// δα1, break-angle shift in the vortex phase when αα' < 0 (rad).
    pub d_alpha1: f64,
    /// S1, separation-curve constant below α1 (rad).
    pub s1: f64,
    /// S2, separation-curve constant above α1 (rad).
    pub s2: f64,
    /// K0, K1, K2: moment constants of eqs. 12 and 20.
    pub k0: f64,
    pub k1: f64,
    pub k2: f64,
    /// D_f. Carried for completeness; no equation of the paper uses it [D2].
    pub d_f: f64,
    /// T_f0, separation-point time constant.
    pub t_f0: f64,
    /// T_P, leading-edge pressure lag.
    pub t_p: f64,
    /// T_v0, vortex decay time constant (printed "T_i0" by the OCR).
    pub t_v0: f64,
    /// T_vl, vortex passage time over the chord.
    pub t_vl: f64,
    /// C_N1, critical normal force for leading-edge separation.
    pub c_n1: f64,
}

/// Table 1 column by column, in the order of [`MACH_COLUMNS`].
#[rustfmt::skip]
pub const TABLE1: [Table1Row; 7] = [
    row(6.6211, 0.2529, 0.0367, 0.0262, 0.0201, 0.0125, -0.108, 0.04, 8.0, 3.0, 1.7, 6.0, 5.25, 1.45),
    row(7.0502, 0.2073, 0.0349, 0.0284, 0.0140, 0.0300, -0.108, 0.05, 7.75, 2.5, 1.8, 6.0, 6.75, 1.20),
    row(7.5100, 0.1741, 0.0253, 0.0305, 0.0105, 0.1000, -0.100, 0.04, 6.2, 2.2, 2.0, 6.0, 6.75, 1.05),
    row(8.2457, 0.1409, 0.0175, 0.0349, 0.0061, 0.1900, -0.096, 0.04, 6.0, 2.0, 2.5, 6.0, 6.75, 0.92),
    row(9.6864, 0.0929, 0.0140, 0.0393, 0.0044, 0.1500, -0.072, 0.15, 5.9, 2.0, 3.0, 6.0, 6.75, 0.68),
    row(10.9432, 0.0580, 0.0035, 0.0305, 0.0070, 0.0050, -0.104, -0.02, 5.5, 2.0, 3.3, 6.0, 6.75, 0.50),
    row(13.6407, 0.0116, 0.0017, 0.0061, 0.0016, -0.0500, 0.016, -0.01, 4.0, 2.0, 4.3, 4.0, 6.75, 0.18),
];

#[allow(clippy::too_many_arguments)]
const fn row(
    c_n_alpha: f64,
    alpha10: f64,
    d_alpha1: f64,
    s1: f64,
    s2: f64,
    k0: f64,
    k1: f64,
    k2: f64,
    d_f: f64,
    t_f0: f64,
    t_p: f64,
    t_v0: f64,
    t_vl: f64,
    c_n1: f64,
) -> Table1Row {
    Table1Row { c_n_alpha, alpha10, d_alpha1, s1, s2, k0, k1, k2, d_f, t_f0, t_p, t_v0, t_vl, c_n1 }
}

impl Table1Row {
    /// The row at Mach `m`, linearly interpolated between the bracketing columns
    /// [D2]. A Mach number outside [0.30, 0.80], or not finite, is an error: the table is
    /// never extrapolated.
    pub fn at_mach(m: f64) -> Result<Table1Row, ModelError> {
        let (lo, hi) = (MACH_COLUMNS[0], MACH_COLUMNS[MACH_COLUMNS.len() - 1]);
        if !m.is_finite() || !(lo..=hi).contains(&m) {
            return Err(ModelError::MachOutOfRange { mach: m, lo, hi });
        }
        let j = MACH_COLUMNS.windows(2).position(|w| m <= w[1]).unwrap_or(MACH_COLUMNS.len() - 2);
        let (m0, m1) = (MACH_COLUMNS[j], MACH_COLUMNS[j + 1]);
        let t = (m - m0) / (m1 - m0);
        Ok(TABLE1[j].lerp(&TABLE1[j + 1], t))
    }

    fn lerp(&self, o: &Table1Row, t: f64) -> Table1Row {
        // (1 − t)·a + t·b reproduces the columns exactly at t = 0 and t = 1.
        let l = |a: f64, b: f64| (1.0 - t) * a + t * b;
        Table1Row {
            c_n_alpha: l(self.c_n_alpha, o.c_n_alpha),
            alpha10: l(self.alpha10, o.alpha10),
            d_alpha1: l(self.d_alpha1, o.d_alpha1),
            s1: l(self.s1, o.s1),
            s2: l(self.s2, o.s2),
            k0: l(self.k0, o.k0),
            k1: l(self.k1, o.k1),
            k2: l(self.k2, o.k2),
            d_f: l(self.d_f, o.d_f),
            t_f0: l(self.t_f0, o.t_f0),
            t_p: l(self.t_p, o.t_p),
            t_v0: l(self.t_v0, o.t_v0),
            t_vl: l(self.t_vl, o.t_vl),
            c_n1: l(self.c_n1, o.c_n1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_reproduced_exactly() {
        for (m, col) in MACH_COLUMNS.iter().zip(TABLE1.iter()) {
            assert_eq!(Table1Row::at_mach(*m).unwrap(), *col, "column M = {m}");
        }
        // Spot values copied from the paper's printed table.
        let r = Table1Row::at_mach(0.30).unwrap();
        assert_eq!((r.c_n_alpha, r.alpha10, r.c_n1, r.t_vl), (6.6211, 0.2529, 1.45, 5.25));
        let r = Table1Row::at_mach(0.80).unwrap();
        assert_eq!((r.c_n_alpha, r.k0, r.t_v0, r.c_n1), (13.6407, -0.0500, 4.0, 0.18));
    }

    #[test]
    fn midpoints_are_averages() {
        for j in 0..6 {
            let m = 0.5 * (MACH_COLUMNS[j] + MACH_COLUMNS[j + 1]);
            let r = Table1Row::at_mach(m).unwrap();
            let (a, b) = (TABLE1[j], TABLE1[j + 1]);
            let close = |x: f64, y: f64| (x - 0.5 * y).abs() < 1e-12;
            assert!(close(r.c_n_alpha, a.c_n_alpha + b.c_n_alpha), "C_Nα at M = {m}");
            assert!(close(r.c_n1, a.c_n1 + b.c_n1), "C_N1 at M = {m}");
            assert!(close(r.t_vl, a.t_vl + b.t_vl), "T_vl at M = {m}");
            assert!(close(r.s2, a.s2 + b.s2), "S2 at M = {m}");
        }
        // M = 0.35: halfway between the first two columns.
        let r = Table1Row::at_mach(0.35).unwrap();
        assert!((r.c_n_alpha - 6.83565).abs() < 1e-12);
        assert!((r.t_vl - 6.0).abs() < 1e-12);
    }

    #[test]
    fn outside_the_table_is_an_error() {
        for m in [0.2999, 0.8001, -1.0, f64::NAN, f64::INFINITY] {
            let e = Table1Row::at_mach(m).unwrap_err();
            assert!(e.to_string().contains("Mach"), "{e}");
        }
    }
}
