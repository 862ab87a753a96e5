//! One arclength step of a branch: its points ([`BranchPoint`]: the orbit, its unit
//! tangent and its report), the tangent, the predictor and the corrector of
//! pseudo-arclength continuation ([`step`]). Below [`super::branch`] (which follows a
//! branch) and [`super::locate`] (which brackets points between two of its orbits).

use nalgebra::{DMatrix, DVector};

use super::floquet::Multipliers;
use super::flow::OrbitError;
use super::shoot::{BranchVector, Constraint, LEN, MACH, ParamsAt, Solution, Solver, correct, scale};
use super::summary::Orbit;
use super::variational::CLOCK;

/// One point of a branch.
#[derive(Clone, Debug)]
pub struct BranchPoint {
    pub solution: Solution,
    /// Unit tangent in scaled coordinates (0 on coordinates that are not free).
    pub tangent: BranchVector,
    /// The monodromy's eigenvalues, computed once: the test functions and the report
    /// both read them.
    pub multipliers: Multipliers,
    pub orbit: Orbit,
}

impl BranchPoint {
    /// The point of `solution` with unit tangent `tangent`.
    pub fn new(solution: Solution, tangent: BranchVector) -> BranchPoint {
        let multipliers = solution.multipliers();
        let orbit = Orbit::with(&solution, &multipliers);
        BranchPoint { solution, tangent, multipliers, orbit }
    }

    /// The test functions, in the order of `locate::Kind::of_test`: the tangent's Mach
    /// component, the flip and torus tests, then [`Orbit::margin_tests`].
    pub fn tests(&self) -> Vec<f64> {
        let m = &self.multipliers;
        [self.tangent[MACH], m.flip_test(), m.torus_test()].into_iter().chain(self.orbit.margin_tests()).collect()
    }
}

/// The unit tangent at `sol` (scaled), oriented along `towards` (scaled).
pub fn tangent(sol: &Solution, towards: &BranchVector) -> Result<BranchVector, OrbitError> {
    let n = sol.free.len();
    let pm = sol.p_mach.as_ref().expect("a branch point carries dP/dM");
    let idx: Vec<usize> = sol.free.iter().copied().chain(std::iter::once(MACH)).collect();
    // [DP − I, P_M] in scaled coordinates, bordered by the orientation.
    let mut a = DMatrix::zeros(n + 1, n + 1);
    for r in 0..n {
        for (c, &i) in idx.iter().enumerate() {
            let v = if c < n { sol.dp[(r, c)] - if r == c { 1.0 } else { 0.0 } } else { pm[r] };
            a[(r, c)] = v / scale(i);
        }
    }
    for (c, &i) in idx.iter().enumerate() {
        a[(n, c)] = towards[i];
    }
    let mut b = DVector::zeros(n + 1);
    b[n] = 1.0;
    let t = a.lu().solve(&b).ok_or(OrbitError::Singular)?;
    let norm = t.norm();
    let mut out = [0.0; LEN];
    for (c, &i) in idx.iter().enumerate() {
        out[i] = t[c] / norm;
    }
    Ok(out)
}

/// Scaled distance between two branch vectors, without the clock: its reading at the
/// section jumps by a period when the section slides past a shedding, while the orbit
/// does not move.
pub fn distance(a: &BranchVector, b: &BranchVector) -> f64 {
    (0..LEN).filter(|&i| i != CLOCK).map(|i| ((a[i] - b[i]) * scale(i)).powi(2)).sum::<f64>().sqrt()
}

pub fn dot(a: &BranchVector, b: &BranchVector) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The predictor Z + ds·t (t scaled) and the corrector's constraint.
pub fn predict(z: &BranchVector, t: &BranchVector, ds: f64) -> (BranchVector, Constraint) {
    let mut zp = *z;
    let mut w = [0.0; LEN];
    for i in 0..LEN {
        zp[i] += ds * t[i] / scale(i);
        w[i] = t[i] * scale(i);
    }
    let c = dot(&w, &zp);
    (zp, Constraint::Linear { w, c })
}

/// A guess point from a branch vector (the clock as the solution had it).
pub fn point_of(z: &BranchVector, like: &Solution) -> super::flow::Point {
    let mut y = [0.0; 16];
    y.copy_from_slice(&z[..16]);
    super::flow::Point { y, tau_v: like.start.tau_v.map(|_| z[CLOCK]) }
}

/// Corrects the predictor at distance `ds` from `a` along its tangent.
pub fn step(params_at: ParamsAt, a: &BranchPoint, ds: f64, solver: &Solver) -> Result<BranchPoint, OrbitError> {
    let (zp, constraint) = predict(&a.solution.vector(), &a.tangent, ds);
    let sol = correct(params_at, &point_of(&zp, &a.solution), zp[MACH], solver, constraint, true)?;
    let tangent = tangent(&sol, &a.tangent)?;
    Ok(BranchPoint::new(sol, tangent))
}

/// The first point of a branch from a solved orbit (which must carry dP/dM), heading
/// along `towards` (scaled; e.g. +Mach).
pub fn first(sol: Solution, towards: &BranchVector) -> Result<BranchPoint, OrbitError> {
    let tangent = tangent(&sol, towards)?;
    Ok(BranchPoint::new(sol, tangent))
}
