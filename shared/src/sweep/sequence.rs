//! Randomized quasi-random sequences in [0, 1)^d, d ≤ 16, for sampled basin sweeps: a
//! seeded, reproducible point set that fills the box more evenly than independent draws, so
//! a basin fraction is estimated from fewer runs.
//!
//! - **Halton** (bases 2, 3, 5, …, 53, one prime per dimension) with random digit
//!   permutations: digit k of the radical inverse in base b goes through its own uniformly
//!   random permutation of 0 … b−1, for every digit down to 2^-53, leading zeros included
//!   (Matoušek's random digit scrambling, the unnested form of Owen's scramble). Each point
//!   is then uniform on [0, 1)^d, the first b^m points still put one point in each interval
//!   [k/b^m, (k+1)/b^m) of dimension base b, and the strong correlation of plain Halton
//!   between high dimensions (bases 47 and 53 lie on lines for the first thousand points) is
//!   broken.
//! - **Sobol** (Joe & Kuo's direction numbers `new-joe-kuo-6.21201`, dimensions 1–16, 52
//!   bits, natural index order) with a random linear matrix scramble and a random digital
//!   shift (Matoušek): the (t, m, s)-net structure is kept, each point is uniform.
//!
//! A point depends only on (sequence, seed, replicate, index), through integer arithmetic
//! and a fixed order of floating-point operations, so every host computes the same point.
//! Different replicates are independent randomizations of the same sequence: their
//! estimates are independent and unbiased, which is what a standard error from their
//! spread needs ([`crate::analysis::sampling`]).

use serde::{Deserialize, Serialize};

/// Which low-discrepancy sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sequence {
    Halton,
    Sobol,
}

impl Sequence {
    pub fn name(self) -> &'static str {
        match self {
            Sequence::Halton => "halton",
            Sequence::Sobol => "sobol",
        }
    }

    pub fn parse(s: &str) -> Option<Sequence> {
        [Sequence::Halton, Sequence::Sobol].into_iter().find(|q| q.name() == s)
    }
}

/// The most dimensions a sequence has (one per state).
pub const MAX_DIMS: usize = 16;

/// The first 16 primes: the Halton bases.
const PRIMES: [u64; MAX_DIMS] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];

/// Joe & Kuo (2008), `new-joe-kuo-6.21201`, dimensions 2–16: degree s of the primitive
/// polynomial, its coefficients a, and the initial direction numbers m_1 … m_s.
const JOE_KUO: [(u32, u32, &[u64]); MAX_DIMS - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
];

/// Bits of a Sobol coordinate: a point is an integer below 2^52, exact in an f64.
const BITS: u32 = 52;

/// SplitMix64 (Steele, Lea & Flood 2014): a small, fast, well-mixed generator; here only
/// the source of the scrambles.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in 0 … n−1 (n ≥ 1), without modulo bias (rejection).
    pub fn below(&mut self, n: u64) -> u64 {
        let zone = u64::MAX - u64::MAX % n;
        loop {
            let r = self.next_u64();
            if r < zone {
                return r % n;
            }
        }
    }
}

/// The generator of dimension `dim` of replicate `replicate` under `seed`: independent
/// streams for every (seed, replicate, dimension).
fn stream(seed: u64, replicate: u32, dim: usize) -> SplitMix64 {
    let mut g = SplitMix64::new(seed);
    let a = g.next_u64();
    let mut g = SplitMix64::new(a ^ (u64::from(replicate) + 1).wrapping_mul(0xD1B5_4A32_D192_ED03));
    let b = g.next_u64();
    SplitMix64::new(b ^ (dim as u64 + 1).wrapping_mul(0x8CB9_2BA7_2F3D_8DD7))
}

/// A randomized sequence ready to give points: its scrambles drawn once.
#[derive(Debug, Clone)]
pub struct Scrambled {
    dims: usize,
    kind: Scramble,
}

#[derive(Debug, Clone)]
enum Scramble {
    /// Per dimension: its base and one permutation of 0 … b−1 per digit.
    Halton(Vec<(u64, Vec<Vec<u8>>)>),
    /// Per dimension: the scrambled direction numbers v_1 … v_52 and the digital shift.
    Sobol(Vec<([u64; BITS as usize], u64)>),
}

impl Scrambled {
    /// Replicate `replicate` of `sequence` in `dims` dimensions (1 … 16) under `seed`.
    pub fn new(sequence: Sequence, dims: usize, seed: u64, replicate: u32) -> Scrambled {
        assert!((1..=MAX_DIMS).contains(&dims), "1 to {MAX_DIMS} dimensions");
        let kind = match sequence {
            Sequence::Halton => Scramble::Halton(
                (0..dims)
                    .map(|d| {
                        let b = PRIMES[d];
                        let mut g = stream(seed, replicate, d);
                        let perms = (0..halton_digits(b)).map(|_| permutation(b, &mut g)).collect();
                        (b, perms)
                    })
                    .collect(),
            ),
            Sequence::Sobol => Scramble::Sobol(
                (0..dims)
                    .map(|d| {
                        let mut g = stream(seed, replicate, d);
                        let rows = lms_rows(&mut g);
                        let v = direction_numbers(d).map(|x| lms(&rows, x));
                        (v, g.next_u64() >> (64 - BITS))
                    })
                    .collect(),
            ),
        };
        Scrambled { dims, kind }
    }

    pub fn dims(&self) -> usize {
        self.dims
    }

    /// Point `index` into `out` (its first `dims` entries), each coordinate in [0, 1).
    pub fn point(&self, index: u64, out: &mut [f64]) {
        match &self.kind {
            Scramble::Halton(dims) => {
                for ((b, perms), o) in dims.iter().zip(out.iter_mut()) {
                    *o = scrambled_radical_inverse(index, *b, perms);
                }
            }
            Scramble::Sobol(dims) => {
                for ((v, shift), o) in dims.iter().zip(out.iter_mut()) {
                    *o = (sobol_bits(index, v) ^ shift) as f64 / (1u64 << BITS) as f64;
                }
            }
        }
    }
}

/// Digits of a base-b coordinate kept: down to b^-K ≤ 2^-53 (double precision).
fn halton_digits(b: u64) -> usize {
    let mut k = 0;
    let mut scale = 1.0f64;
    while scale > f64::EPSILON / 2.0 {
        scale /= b as f64;
        k += 1;
    }
    k
}

/// A uniformly random permutation of 0 … b−1 (Fisher–Yates).
fn permutation(b: u64, g: &mut SplitMix64) -> Vec<u8> {
    let mut p: Vec<u8> = (0..b as u8).collect();
    for i in (1..p.len()).rev() {
        p.swap(i, g.below(i as u64 + 1) as usize);
    }
    p
}

/// Σ_k π_k(a_k) b^-(k+1) over the base-b digits a_k of `index` (zeros past its length),
/// summed from the last digit up, and kept below 1.
fn scrambled_radical_inverse(index: u64, b: u64, perms: &[Vec<u8>]) -> f64 {
    let mut digits = [0u8; 64];
    let mut n = index;
    for d in digits.iter_mut().take(perms.len()) {
        *d = (n % b) as u8;
        n /= b;
    }
    let mut v = 0.0f64;
    for k in (0..perms.len()).rev() {
        v = (v + f64::from(perms[k][digits[k] as usize])) / b as f64;
    }
    v.min(1.0 - f64::EPSILON / 2.0)
}

/// Direction numbers v_1 … v_52 of Sobol dimension `d` (0-based), left-aligned at bit 51.
fn direction_numbers(d: usize) -> [u64; BITS as usize] {
    let mut v = [0u64; BITS as usize];
    if d == 0 {
        for (k, x) in v.iter_mut().enumerate() {
            *x = 1 << (BITS - 1 - k as u32);
        }
        return v;
    }
    let (s, a, m) = JOE_KUO[d - 1];
    let s = s as usize;
    for k in 0..s {
        v[k] = m[k] << (BITS - 1 - k as u32);
    }
    for k in s..BITS as usize {
        let mut x = v[k - s] ^ (v[k - s] >> s);
        for j in 1..s {
            if (a >> (s - 1 - j)) & 1 == 1 {
                x ^= v[k - j];
            }
        }
        v[k] = x;
    }
    v
}

/// The 52-bit Sobol coordinate of `index`: XOR of the direction numbers of its set bits.
fn sobol_bits(index: u64, v: &[u64; BITS as usize]) -> u64 {
    let mut x = 0;
    let mut n = index;
    let mut k = 0;
    while n != 0 {
        if n & 1 == 1 {
            x ^= v[k];
        }
        n >>= 1;
        k += 1;
    }
    x
}

/// Rows of a random lower-triangular binary matrix with unit diagonal, over the digits of
/// a coordinate (digit 0 = bit 51, the most significant): row r has digit r and a random
/// subset of the digits before it.
fn lms_rows(g: &mut SplitMix64) -> [u64; BITS as usize] {
    let mut rows = [0u64; BITS as usize];
    for (r, row) in rows.iter_mut().enumerate() {
        let own = 1u64 << (BITS - 1 - r as u32);
        let above = !((own << 1) - 1) & ((1u64 << BITS) - 1);
        *row = own | (g.next_u64() & above);
    }
    rows
}

/// The matrix of `rows` applied to the digits of `x` (over GF(2)).
fn lms(rows: &[u64; BITS as usize], x: u64) -> u64 {
    rows.iter().enumerate().fold(0, |acc, (r, row)| acc | (u64::from((row & x).count_ones() & 1) << (BITS - 1 - r as u32)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(seq: Sequence, dims: usize, n: usize, seed: u64, rep: u32) -> Vec<Vec<f64>> {
        let s = Scrambled::new(seq, dims, seed, rep);
        (0..n as u64)
            .map(|i| {
                let mut p = vec![0.0; dims];
                s.point(i, &mut p);
                p
            })
            .collect()
    }

    /// L2-star discrepancy (Warnock's formula).
    fn l2_star(p: &[Vec<f64>]) -> f64 {
        let (n, d) = (p.len() as f64, p[0].len() as i32);
        let a: f64 = p.iter().map(|x| x.iter().map(|u| 1.0 - u * u).product::<f64>()).sum();
        let mut b = 0.0;
        for x in p {
            for y in p {
                b += x.iter().zip(y).map(|(u, v)| 1.0 - u.max(*v)).product::<f64>();
            }
        }
        (3f64.powi(-d) - 2f64.powi(1 - d) / n * a + b / (n * n)).sqrt()
    }

    /// Root-mean-square L2-star discrepancy of n independent uniform points.
    fn l2_star_random(n: usize, d: i32) -> f64 {
        ((2f64.powi(-d) - 3f64.powi(-d)) / n as f64).sqrt()
    }

    #[test]
    fn plain_sobol_matches_the_published_sequence() {
        // Unscrambled (identity matrix, no shift), natural order: index i is the XOR of the
        // direction numbers of its bits. Joe–Kuo dimensions 1–3, first 8 points (the same
        // set as the Gray-code order of other implementations).
        let pt = |i: u64, d: usize| sobol_bits(i, &direction_numbers(d)) as f64 / (1u64 << BITS) as f64;
        let expect = [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [0.25, 0.75, 0.75],
            [0.75, 0.25, 0.25],
            [0.125, 0.625, 0.375],
            [0.625, 0.125, 0.875],
            [0.375, 0.375, 0.625],
            [0.875, 0.875, 0.125],
        ];
        for (i, e) in expect.iter().enumerate() {
            for (d, want) in e.iter().enumerate() {
                assert_eq!(pt(i as u64, d), *want, "point {i}, dimension {}", d + 1);
            }
        }
        // m_k odd and below 2^k: v_k has its last bit at digit k, and fits the 52 bits.
        for d in 0..MAX_DIMS {
            for (k, v) in direction_numbers(d).iter().enumerate() {
                assert_eq!(v.trailing_zeros(), BITS - 1 - k as u32, "dim {} v_{}", d + 1, k + 1);
                assert!(*v < 1 << BITS);
            }
        }
    }

    #[test]
    fn the_first_b_to_the_m_points_stratify_every_dimension() {
        for seq in [Sequence::Halton, Sequence::Sobol] {
            for d in 0..MAX_DIMS {
                let b = if seq == Sequence::Halton { PRIMES[d] } else { 2 };
                let m = if b < 10 { 3 } else { 1 };
                let n = b.pow(m) as usize;
                let p = points(seq, MAX_DIMS, n, 7, 0);
                let mut cells: Vec<usize> = p.iter().map(|x| (x[d] * n as f64) as usize).collect();
                cells.sort();
                assert_eq!(cells, (0..n).collect::<Vec<_>>(), "{seq:?} dimension {}", d + 1);
            }
        }
        // Sobol's first two dimensions form a (0, m, 2)-net: every elementary box of area
        // 2^-m, of any shape, holds exactly one of the first 2^m points.
        let m = 6;
        let p = points(Sequence::Sobol, 2, 1 << m, 3, 1);
        for kx in 0..=m {
            let (nx, ny) = (1usize << kx, 1usize << (m - kx));
            let mut count = vec![0; nx * ny];
            for x in &p {
                count[(x[0] * nx as f64) as usize * ny + (x[1] * ny as f64) as usize] += 1;
            }
            assert!(count.iter().all(|c| *c == 1), "{nx} x {ny} boxes: {count:?}");
        }
    }

    #[test]
    fn points_are_more_even_than_independent_draws() {
        for seq in [Sequence::Halton, Sequence::Sobol] {
            // Measured 0.06–0.11 of the random value in 2-D, 0.19–0.23 in 4-D. (In 16-D the
            // L2-star discrepancy of 1024 points tells no sequence from random ones.)
            for (d, factor) in [(2, 0.25), (4, 0.5)] {
                let n = 1024;
                let q = l2_star(&points(seq, d, n, 11, 0));
                let mc = l2_star_random(n, d as i32);
                assert!(q < factor * mc, "{seq:?} d = {d}: discrepancy {q:e}, random points {mc:e}");
            }
        }
        // Plain Halton in bases 47 and 53 puts its first points on lines (correlation near
        // 1); the scramble breaks it.
        let p = points(Sequence::Halton, 16, 500, 5, 0);
        let (u, v): (Vec<f64>, Vec<f64>) = p.iter().map(|x| (x[14], x[15])).unzip();
        let mean = |a: &[f64]| a.iter().sum::<f64>() / a.len() as f64;
        let (mu, mv) = (mean(&u), mean(&v));
        let cov: f64 = u.iter().zip(&v).map(|(a, b)| (a - mu) * (b - mv)).sum();
        let (su, sv): (f64, f64) = (u.iter().map(|a| (a - mu).powi(2)).sum(), v.iter().map(|b| (b - mv).powi(2)).sum());
        assert!((cov / (su * sv).sqrt()).abs() < 0.15, "dims 15-16 correlation {}", cov / (su * sv).sqrt());
    }

    #[test]
    fn points_are_reproducible_and_the_seed_and_replicate_change_them() {
        for seq in [Sequence::Halton, Sequence::Sobol] {
            let a = points(seq, 5, 64, 42, 0);
            assert_eq!(a, points(seq, 5, 64, 42, 0), "same seed, same points");
            assert!(a.iter().flatten().all(|u| (0.0..1.0).contains(u)));
            for other in [points(seq, 5, 64, 43, 0), points(seq, 5, 64, 42, 1)] {
                let same = a.iter().flatten().zip(other.iter().flatten()).filter(|(x, y)| x == y).count();
                assert_eq!(same, 0, "{seq:?}: another seed or replicate moves every coordinate");
            }
            // A dimension's coordinates do not depend on how many dimensions are drawn.
            let wide = points(seq, 16, 64, 42, 0);
            assert!(a.iter().zip(&wide).all(|(x, y)| x[..] == y[..5]));
        }
    }

    #[test]
    fn scrambled_points_are_uniform_on_average() {
        // Over independent replicates, the mean of one point's coordinate is 1/2 and its
        // variance 1/12 (each scrambled point is uniform).
        for seq in [Sequence::Halton, Sequence::Sobol] {
            let reps = 2000;
            let v: Vec<f64> = (0..reps).map(|r| points(seq, 3, 6, 9, r)[5][2]).collect();
            let mean = v.iter().sum::<f64>() / reps as f64;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (reps - 1) as f64;
            assert!((mean - 0.5).abs() < 4.0 * (1.0f64 / 12.0 / reps as f64).sqrt(), "{seq:?} mean {mean}");
            assert!((var - 1.0 / 12.0).abs() < 0.01, "{seq:?} variance {var}");
        }
    }

    // The basin fractions of sampled sweeps ([`crate::analysis::sampling`]) from these
    // sequences: their replicate errors must be honest.
    use crate::analysis::sampling::basin_fraction;

    /// Fraction of the quarter disc x² + y² < 1 among `n` points of each of `reps`
    /// replicates: (hits, n) per replicate.
    fn quarter_disc(seq: Sequence, n: u64, reps: u32, seed: u64) -> Vec<(u64, u64)> {
        (0..reps)
            .map(|r| {
                let g = Scrambled::new(seq, 2, seed, r);
                let mut p = [0.0; 2];
                let hits = (0..n)
                    .filter(|i| {
                        g.point(*i, &mut p);
                        p[0] * p[0] + p[1] * p[1] < 1.0
                    })
                    .count() as u64;
                (hits, n)
            })
            .collect()
    }

    #[test]
    fn replicate_errors_cover_the_true_fraction_and_shrink_with_n() {
        let truth = std::f64::consts::FRAC_PI_4;
        for seq in [Sequence::Halton, Sequence::Sobol] {
            let (small, big) = (basin_fraction(&quarter_disc(seq, 256, 16, 1)), basin_fraction(&quarter_disc(seq, 1024, 16, 2)));
            for f in [small, big] {
                assert!((f.fraction - truth).abs() < 4.0 * f.std_error, "{seq:?}: {f:?} against pi/4");
                let binomial = (truth * (1.0 - truth) / f.samples as f64).sqrt();
                assert!(f.std_error < 0.5 * binomial, "{seq:?}: quasi-random beats independent draws: {f:?}, {binomial}");
            }
            // Four times the points: at least the 1/2 of independent draws (quasi-random
            // points on a smooth boundary do better, about N^-3/4).
            let ratio = big.std_error / small.std_error;
            assert!(ratio < 0.7, "{seq:?}: error ratio {ratio} for 4x the points");
        }
    }
}
