//! Basin fractions from a sampled sweep and their standard errors.
//!
//! A sampled sweep draws `replicates` independent randomizations of one quasi-random
//! sequence (`sweep::sequence`), `n` points each. Every randomized point is uniform on the
//! sampled box, so each replicate's fraction f_r of runs reaching an attractor is an
//! unbiased estimate of the basin fraction, and the replicates are independent. Then:
//!
//! - with R ≥ 2 replicates the estimate is the mean of the f_r and its standard error is
//!   their standard deviation over √R (randomized quasi-Monte Carlo). This measures the
//!   error the sequence actually makes, which for a basin with a regular boundary is well
//!   below the binomial value (the points are spread more evenly than independent draws:
//!   the error falls faster than 1/√N);
//! - with one replicate there is no spread to measure, and the binomial error
//!   √(f(1 − f)/N) of N independent draws is reported: for quasi-random points it is an
//!   upper bound in practice (conservative), never an underestimate of the usual kind.
//!
//! The `basins.parquet` rows of a sampled sweep carry their `replicate`: a fractions table
//! groups the rows by Mach number and attractor, counts hits and runs per replicate, and
//! calls [`basin_fraction`] with those counts.

/// How a standard error was estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorMethod {
    /// √(f(1 − f)/N): one replicate (or a grid), as if the points were independent draws.
    Binomial,
    /// The spread of R ≥ 2 independent replicates: sd(f_r)/√R.
    Replicates,
}

impl ErrorMethod {
    pub fn name(self) -> &'static str {
        match self {
            ErrorMethod::Binomial => "binomial",
            ErrorMethod::Replicates => "replicates",
        }
    }
}

/// A basin fraction and its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fraction {
    pub fraction: f64,
    pub std_error: f64,
    /// Runs counted, over all replicates.
    pub samples: u64,
    pub replicates: usize,
    pub method: ErrorMethod,
}

/// The fraction of an attractor's basin from `(hits, runs)` per replicate (runs > 0 each).
pub fn basin_fraction(counts: &[(u64, u64)]) -> Fraction {
    assert!(!counts.is_empty() && counts.iter().all(|(h, n)| *n > 0 && h <= n), "hits <= runs, runs > 0: {counts:?}");
    let r = counts.len();
    let samples: u64 = counts.iter().map(|c| c.1).sum();
    if r == 1 {
        let f = counts[0].0 as f64 / samples as f64;
        return Fraction {
            fraction: f,
            std_error: (f * (1.0 - f) / samples as f64).sqrt(),
            samples,
            replicates: 1,
            method: ErrorMethod::Binomial,
        };
    }
    let f: Vec<f64> = counts.iter().map(|(h, n)| *h as f64 / *n as f64).collect();
    let mean = f.iter().sum::<f64>() / r as f64;
    let var = f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (r - 1) as f64;
    Fraction { fraction: mean, std_error: (var / r as f64).sqrt(), samples, replicates: r, method: ErrorMethod::Replicates }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_replicate_is_binomial_and_several_use_their_spread() {
        let f = basin_fraction(&[(25, 100)]);
        assert_eq!((f.fraction, f.method, f.samples), (0.25, ErrorMethod::Binomial, 100));
        assert!((f.std_error - (0.25f64 * 0.75 / 100.0).sqrt()).abs() < 1e-15);
        let f = basin_fraction(&[(20, 100), (30, 100), (25, 100), (25, 100)]);
        assert_eq!((f.method, f.replicates, f.samples), (ErrorMethod::Replicates, 4, 400));
        assert!((f.fraction - 0.25).abs() < 1e-15);
        // sd = sqrt((0.05² + 0.05²) / 3), over sqrt(4).
        assert!((f.std_error - (0.005f64 / 3.0).sqrt() / 2.0).abs() < 1e-15, "{}", f.std_error);
        assert_eq!(basin_fraction(&[(0, 10), (0, 10)]).std_error, 0.0);
    }
}
