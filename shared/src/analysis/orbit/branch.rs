//! Pseudo-arclength continuation of a periodic orbit in Mach, through folds and unstable
//! segments, with an adaptive step and the bifurcations on the way detected and located.
//!
//! **The branch** is a curve Z(σ) = (x on the section, M) of solutions of P^k(x) = x. From
//! a point Z_a with unit tangent t_a (the null vector of [DP − I, ∂P/∂M], oriented like the
//! previous one) the predictor is Z_a + Δσ t_a and the corrector solves the orbit equation
//! with tᵀ(Z − Z_a − Δσ t_a) = 0 ([`super::shoot`], `Constraint::Linear`). Lengths are
//! measured in scaled coordinates ([`SCALE`]): the Mach number ×10 (a branch moves its
//! states by ~0.1–1 while Mach moves by ~0.01), the clock ×0.01 (seconds, not states).
//!
//! **The step** grows ×1.5 after a corrector of at most 3 iterations, halves after a
//! failure or a turn of the tangent by more than ~25° (a jump to another branch), and the
//! branch ends when it falls below `ds_min`.
//!
//! **Test functions**, evaluated at every point, whose sign change between two points
//! marks a bifurcation between them ([`Kind`]): the tangent's Mach component (fold), the
//! flip test Π(μ + 1) (period doubling), the torus test (Neimark–Sacker), the grazing
//! margins to x9 = ±C_N1, x10 = 0.7 and α = 0 (a crossing appears or disappears: the
//! orbit's crossing signature changes). Each is located by [`super::locate`].

use nalgebra::{DMatrix, DVector};

use super::floquet::Multipliers;
use super::flow::OrbitError;
use super::locate::{Bifurcation, Kind, locate};
use super::shoot::{BranchVector, Constraint, LEN, MACH, ParamsAt, Solution, Solver, correct};
use super::summary::Orbit;
use super::variational::CLOCK;
use crate::analysis::margins::Surface;

/// Scale of each branch-vector component in arclength (module doc).
pub fn scale(i: usize) -> f64 {
    match i {
        MACH => 10.0,
        CLOCK => 0.01,
        _ => 1.0,
    }
}

/// Settings of one continuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BranchOptions {
    /// The Mach range the branch is followed in.
    pub mach: (f64, f64),
    /// First, smallest and largest steps (scaled arclength).
    pub ds: f64,
    pub ds_min: f64,
    pub ds_max: f64,
    pub max_points: usize,
    /// Locate bifurcations to this half-width in Mach.
    pub mach_tol: f64,
}

impl Default for BranchOptions {
    fn default() -> Self {
        BranchOptions { mach: (0.30, 0.80), ds: 2e-3, ds_min: 1e-6, ds_max: 0.05, max_points: 400, mach_tol: 1e-7 }
    }
}

/// One point of a branch.
#[derive(Clone, Debug)]
pub struct BranchPoint {
    pub solution: Solution,
    /// Unit tangent in scaled coordinates (0 on coordinates that are not free).
    pub tangent: BranchVector,
    pub orbit: Orbit,
}

impl BranchPoint {
    fn multipliers(&self) -> Multipliers {
        self.solution.multipliers()
    }

    /// The test functions of [`Kind::DETECTED`], in that order.
    pub fn tests(&self) -> [f64; 7] {
        let m = self.multipliers();
        let mut t = [self.tangent[MACH], m.flip_test(), m.torus_test(), 0.0, 0.0, 0.0, 0.0];
        for (k, s) in Surface::ALL.iter().enumerate() {
            t[3 + k] = self.orbit.margin(*s);
        }
        t
    }
}

/// Why a branch ended.
#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// It left the Mach range.
    MachRange,
    /// `max_points` reached.
    MaxPoints,
    /// The orbits reach a grazing and none continues past it (located).
    Grazing(Surface),
    /// The corrector failed at the smallest step (the last error).
    Stuck(String),
}

impl End {
    pub fn text(&self) -> String {
        match self {
            End::MachRange => "left the Mach range".into(),
            End::MaxPoints => "max_points reached".into(),
            End::Grazing(s) => format!("ends where it grazes {}", s.name()),
            End::Stuck(e) => format!("no continuation at the smallest step: {e}"),
        }
    }
}

/// A followed branch.
#[derive(Clone, Debug)]
pub struct Branch {
    pub points: Vec<BranchPoint>,
    pub bifurcations: Vec<Bifurcation>,
    pub end: End,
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

/// When the branch cannot go on: a surface its last orbits approach, located
/// ([`super::locate::grazing_end`]), if any is within [`GRAZING_NEAR`].
fn grazing_ahead(params_at: ParamsAt, points: &[BranchPoint], solver: &Solver, mach_tol: f64) -> Option<super::locate::Bifurcation> {
    let [.., prev, last] = points else { return None };
    Surface::ALL
        .iter()
        .filter(|s| (0.0..GRAZING_NEAR).contains(&last.orbit.margin(**s)))
        .find_map(|s| super::locate::grazing_end(params_at, prev, last, *s, solver, mach_tol))
}

/// A margin under which a branch that cannot go on is taken to end at that surface.
pub const GRAZING_NEAR: f64 = 1e-2;

/// Scaled distance between two branch vectors.
fn distance(a: &BranchVector, b: &BranchVector) -> f64 {
    (0..LEN).map(|i| ((a[i] - b[i]) * scale(i)).powi(2)).sum::<f64>().sqrt()
}

/// The first orbit past a grazing of `surface`, with its tangent along the new piece
/// of the branch: the orientation in which the orbit crosses the surface deeper (its
/// margin falls), tried with a short step each way. None when neither way continues.
fn past_grazing(params_at: ParamsAt, far: BranchPoint, surface: Surface, solver: &Solver, ds: f64) -> Option<BranchPoint> {
    let m0 = far.orbit.margin(surface);
    let t = tangent(&far.solution, &far.tangent).ok()?;
    let trial = 0.1 * ds;
    for sign in [1.0, -1.0] {
        let mut p = far.clone();
        p.tangent = t.map(|v| sign * v);
        if let Ok(q) = step(params_at, &p, trial, solver)
            && q.orbit.margin(surface) < m0
        {
            return Some(p);
        }
    }
    None
}

fn dot(a: &BranchVector, b: &BranchVector) -> f64 {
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
    let orbit = Orbit::of(&sol);
    Ok(BranchPoint { solution: sol, tangent, orbit })
}

/// The first point of a branch from a solved orbit (which must carry dP/dM), heading
/// along `towards` (scaled; e.g. +Mach).
pub fn first(sol: Solution, towards: &BranchVector) -> Result<BranchPoint, OrbitError> {
    let tangent = tangent(&sol, towards)?;
    let orbit = Orbit::of(&sol);
    Ok(BranchPoint { solution: sol, tangent, orbit })
}

/// Follows the branch from `start`; `progress` hears of every point.
pub fn follow(
    params_at: ParamsAt,
    start: BranchPoint,
    solver: &Solver,
    opts: &BranchOptions,
    mut progress: impl FnMut(&BranchPoint),
) -> Branch {
    progress(&start);
    let mut points = vec![start];
    let mut bifurcations = Vec::new();
    let mut ds = opts.ds;
    let end = loop {
        if points.len() >= opts.max_points {
            break End::MaxPoints;
        }
        let a = points.last().expect("a branch has a first point");
        let next = step(params_at, a, ds, solver).and_then(|b| {
            // A jump to another branch, not a bend: the tangent turns sharply, or the
            // corrector moves farther from the predictor than the step is long.
            let (zp, _) = predict(&a.solution.vector(), &a.tangent, ds);
            let moved = distance(&zp, &b.solution.vector());
            if dot(&a.tangent, &b.tangent) < 0.9 || moved > ds {
                Err(OrbitError::Seed(format!("the corrector left the branch (moved {moved:.2e} for a step of {ds:.2e})")))
            } else {
                Ok(b)
            }
        });
        let b = match next {
            Ok(b) => b,
            Err(e) => {
                ds *= 0.5;
                if ds < opts.ds_min {
                    if let Some(bif) = grazing_ahead(params_at, &points, solver, opts.mach_tol) {
                        let surface = bif.kind.surface().expect("a grazing");
                        bifurcations.push(bif);
                        break End::Grazing(surface);
                    }
                    break End::Stuck(e.to_string());
                }
                continue;
            }
        };
        let changed: Vec<(usize, Kind)> = Kind::DETECTED
            .iter()
            .enumerate()
            .filter(|(k, kind)| {
                let (ta, tb) = (a.tests()[*k], b.tests()[*k]);
                let comparable = **kind != Kind::NeimarkSacker || a.multipliers().complex_pairs() == b.multipliers().complex_pairs();
                comparable && ta.is_finite() && tb.is_finite() && (ta > 0.0) != (tb > 0.0)
            })
            .map(|(k, kind)| (k, *kind))
            .collect();
        // A grazing is a corner of the branch: the orbits past it are another smooth
        // piece, which the step may have overshot. The first grazing on the way is
        // located, the branch goes on from the first orbit past it along the new piece,
        // and `b` is dropped (what else changed is tested again on the new piece).
        let grazing = changed
            .iter()
            .filter(|(_, kind)| kind.surface().is_some())
            .map(|&(k, kind)| locate(params_at, a, &b, kind, k, ds, solver, opts.mach_tol))
            .min_by(|x, y| x.1.s_near.total_cmp(&y.1.s_near));
        if let Some((bif, bracket)) = grazing {
            let a = a.clone();
            for &(k, kind) in changed.iter().filter(|(_, kind)| kind.surface().is_none()) {
                if (a.tests()[k] > 0.0) != (bracket.near.tests()[k] > 0.0) {
                    bifurcations.push(locate(params_at, &a, &bracket.near, kind, k, bracket.s_near, solver, opts.mach_tol).0);
                }
            }
            let surface = bif.kind.surface().expect("a grazing");
            bifurcations.push(bif);
            if bracket.s_near > 0.0 {
                progress(&bracket.near);
                points.push(bracket.near);
            }
            match bracket.far.and_then(|far| past_grazing(params_at, far, surface, solver, opts.ds)) {
                Some(far) => {
                    progress(&far);
                    points.push(far);
                    ds = opts.ds;
                    continue;
                }
                None => break End::Stuck(format!("no orbit continues past the grazing of {}", surface.name())),
            }
        }
        for (k, kind) in changed {
            bifurcations.push(locate(params_at, a, &b, kind, k, ds, solver, opts.mach_tol).0);
        }
        ds = if b.solution.iterations <= 3 { (ds * 1.5).min(opts.ds_max) } else if b.solution.iterations >= 6 { ds * 0.5 } else { ds };
        let m = b.solution.mach;
        progress(&b);
        points.push(b);
        if !(opts.mach.0..=opts.mach.1).contains(&m) {
            break End::MachRange;
        }
    };
    Branch { points, bifurcations, end }
}
