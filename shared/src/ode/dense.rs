//! The continuous extension of one accepted step: a 4th-order polynomial on
//! [s0, s0 + h] built from that step's stages (Hairer's CONTD5). Event and section roots
//! are located on it; it is exact (to rounding) at both ends of the step.

/// Dense output of one step. `s0` and `h` live here, not in global state.
#[derive(Clone, Debug)]
pub struct Dense<const N: usize> {
    pub s0: f64,
    pub h: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> Dense<N> {
    pub(crate) fn new() -> Self {
        Dense { s0: 0.0, h: 0.0, r: [[0.0; N]; 5] }
    }

    /// Builds the interpolant from y0, y1, the step h, and the stages k1..k7 (k2 unused).
    pub(crate) fn build(&mut self, s0: f64, h: f64, y0: &[f64; N], y1: &[f64; N], k: &[[f64; N]; 7]) {
        use super::tableau::*;
        self.s0 = s0;
        self.h = h;
        for i in 0..N {
            let ydiff = y1[i] - y0[i];
            let bspl = h * k[0][i] - ydiff;
            self.r[0][i] = y0[i];
            self.r[1][i] = ydiff;
            self.r[2][i] = bspl;
            self.r[3][i] = ydiff - h * k[6][i] - bspl;
            self.r[4][i] = h * (D1 * k[0][i] + D3 * k[2][i] + D4 * k[3][i] + D5 * k[4][i] + D6 * k[5][i] + D7 * k[6][i]);
        }
    }

    /// End of the step.
    pub fn s1(&self) -> f64 {
        self.s0 + self.h
    }

    /// The whole state at `s` (meant for s in [s0, s0 + h]).
    pub fn eval(&self, s: f64, out: &mut [f64; N]) {
        let th = (s - self.s0) / self.h;
        let th1 = 1.0 - th;
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.poly(i, th, th1);
        }
    }

    /// One component at `s`.
    pub fn component(&self, i: usize, s: f64) -> f64 {
        let th = (s - self.s0) / self.h;
        self.poly(i, th, 1.0 - th)
    }

    #[inline]
    fn poly(&self, i: usize, th: f64, th1: f64) -> f64 {
        let r = &self.r;
        r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])))
    }
}
