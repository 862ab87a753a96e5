//! Periodic orbits by shooting (shared/src/analysis/orbit): the monodromy matrix against
//! finite differences of the return map on three kinds of orbit, the trivial
//! multiplier, the saltation matrix on a relay oscillator whose orbit and multiplier are
//! known in closed form, stability against brute force, and two grazings located the
//! same under a tighter tolerance: the Hopf branch's of x9 = −C_N1 (approached from the
//! side that does not cross it) and the upper stall orbit's of +C_N1 (approached from the
//! side that crosses it, where no orbit is found closer than a margin of ~1e-6 and the
//! point is extrapolated on the margin's square-root law). At a lower pitch frequency a
//! period doubling is located and the doubled branch switched to.

use lbsweep::analysis::margins::Surface;
use lbsweep::analysis::orbit::branch::{self, BranchOptions, End};
use lbsweep::analysis::orbit::flow::{FlowOptions, Point, return_map};
use lbsweep::analysis::orbit::locate::Kind;
use lbsweep::analysis::orbit::shoot::{LEN, Solution};
use lbsweep::analysis::orbit::variational::{CLOCK, saltation_matrix};
use lbsweep::analysis::orbit::{Constraint, Multipliers, Orbit, Solver, correct, seed};
use lbsweep::analysis::section::{Section, SectionRecorder};
use lbsweep::model::{
    AeroStart, Aeroelastic, InitialCondition, ModelOptions, Motion, Parameter, Params, Switching, with_overrides,
};
use lbsweep::ode::{Options, Tolerances, integrate};
use nalgebra::{DMatrix, DVector};

fn params_at(m: f64) -> Result<Params, lbsweep::error::ModelError> {
    Params::at_mach(m, &ModelOptions::default())
}

/// Brute force from (α0, ξ0) at rest: the α maxima after `transient` (degrees) and the
/// first section point after `span`.
fn brute(mach: f64, alpha0: f64, xi0: f64, transient: f64, span: f64) -> (Vec<f64>, Point) {
    brute_in(&ModelOptions::default(), mach, alpha0, xi0, transient, span)
}

/// [`brute`] in the model `model`.
fn brute_in(model: &ModelOptions, mach: f64, alpha0: f64, xi0: f64, transient: f64, span: f64) -> (Vec<f64>, Point) {
    let p = Params::at_mach(mach, model).unwrap();
    let ic = InitialCondition { alpha: alpha0, alpha_dot: 0.0, xi: xi0, xi_dot: 0.0, aero: AeroStart::Rest };
    let y0 = ic.state(&p, &Motion::Free, 0.0).unwrap();
    let mut sys = Aeroelastic::new(p, Motion::Free, Switching::Events, 0.0, &y0, None);
    let mut rec = SectionRecorder::<16>::new(Section::ALPHA_MAXIMA, transient);
    let out = integrate(&mut sys, 0.0, &y0, span, &Options::new(1e-10, 1e-12), &mut rec).unwrap();
    let tau = sys.tau_v(out.s);
    let start =
        seed::onto_section(&sys.params, &out.y, tau.is_finite().then_some(tau), Section::ALPHA_MAXIMA, &FlowOptions::default())
            .unwrap();
    (rec.points.iter().map(|(_, y)| y[12].to_degrees()).collect(), start)
}

/// The orbit with `returns` returns per period at `mach`, from the end of a brute-force run.
fn orbit(mach: f64, alpha0: f64, xi0: f64, returns: usize) -> Solution {
    let (_, start) = brute(mach, alpha0, xi0, 3000.0, 4000.0);
    correct(&params_at, &start, mach, &Solver::new(returns, Section::ALPHA_MAXIMA), Constraint::Mach, false).unwrap()
}

/// dP by the four-point central stencil on the plain return map at a tighter tolerance,
/// with steps of 1e-4 of each coordinate: the truncation error is O(h⁴), and the
/// return map's noise (event times located to 1e-12, a tolerance over up to 7 periods)
/// divided by h stays below 1e-7 of the entries (at 1e-6 it reaches 1e-5).
fn finite_difference_jacobian(sol: &Solution) -> DMatrix<f64> {
    let p = params_at(sol.mach).unwrap();
    let opts = FlowOptions { tol: Tolerances::new(1e-12, 1e-14), ..FlowOptions::default() };
    let n = sol.free.len();
    let at = |pt: &Point, i: usize| if i == CLOCK { pt.tau_v.unwrap() } else { pt.y[i] };
    let mut j = DMatrix::zeros(n, n);
    for (c, &i) in sol.free.iter().enumerate() {
        let h = 1e-4 * at(&sol.start, i).abs().max(0.1);
        let moved = |d: f64| {
            let mut q = sol.start;
            if i == CLOCK {
                q.tau_v = q.tau_v.map(|t| t + d)
            } else {
                q.y[i] += d
            }
            return_map(&p, &q, Section::ALPHA_MAXIMA, sol.flow.returns, &opts).unwrap().end
        };
        let (p1, m1, p2, m2) = (moved(h), moved(-h), moved(2.0 * h), moved(-2.0 * h));
        for (r, &k) in sol.free.iter().enumerate() {
            j[(r, c)] = (8.0 * (at(&p1, k) - at(&m1, k)) - (at(&p2, k) - at(&m2, k))) / (12.0 * h);
        }
    }
    j
}

#[test]
fn monodromy_matches_finite_differences_of_the_return_map_and_the_trivial_multiplier_is_one() {
    // The Hopf orbit (no vortex), the upper stall orbit (two sheddings a period, the
    // clock free) and the period-7 orbit of the window near M = 0.326.
    for (what, sol) in [
        ("Hopf orbit at M = 0.317", orbit(0.317, 0.05, 0.0, 1)),
        ("upper stall orbit at M = 0.322", orbit(0.322, 0.3, 0.1, 1)),
        ("period-7 orbit at M = 0.326", orbit(0.326, 0.3, 0.1, 7)),
    ] {
        let fd = finite_difference_jacobian(&sol);
        let err = (&sol.dp - &fd).amax() / sol.dp.amax();
        let trivial = (sol.multipliers().trivial - 1.0).norm();
        eprintln!("{what}: |dP - FD| / |dP| = {err:.2e}, |mu_trivial - 1| = {trivial:.2e}, free coordinates {}", sol.free.len());
        assert!(err <= 1e-5, "{what}: the monodromy and the finite differences differ by {err:e}");
        assert!(trivial <= 1e-6, "{what}: the trivial multiplier is {} (rtol 1e-10)", sol.multipliers().trivial);
        // The margins of each turn: one set per return; a surface the period never crosses
        // is as far as its nearest turn.
        let o = Orbit::of(&sol);
        assert_eq!(o.turn_margins.len(), sol.flow.returns);
        for (k, m) in o.margins.iter().enumerate() {
            if *m > 0.0 {
                let nearest = o.turn_margins.iter().map(|t| t[k]).fold(f64::INFINITY, f64::min);
                assert!((nearest - m).abs() < 1e-12, "{what}: margin {k} {m} against the nearest turn's {nearest}");
            }
        }
    }
}

/// The relay oscillator x' = A x + c sgn(x1), A = [[−δ, 1], [−1, −δ]], c = (1, 0): on each
/// side a damped rotation about a focus on the other side, so a symmetric cycle crosses
/// x1 = 0 at (0, y0) and (0, −y0). Its flow on the side sgn = σ is e^{As}(x0 + A⁻¹σc) − A⁻¹σc in closed form.
/// The saltation at each crossing has determinant ∇g·f⁺/∇g·f⁻ = (y0 + 1)/(y0 − 1) and
/// each half-turn det e^{Aτ} = e^{−2δτ}, so the product of the multipliers, 1 times the
/// nontrivial one, is ((y0 + 1)/(y0 − 1))² e^{−4δτ}, τ the half period.
#[test]
fn relay_saltation_gives_the_closed_form_multiplier() {
    let d: f64 = 0.1;
    let a = DMatrix::from_row_slice(2, 2, &[-d, 1.0, -1.0, -d]);
    let ainv = a.clone().try_inverse().unwrap();
    let expm = |t: f64| DMatrix::from_row_slice(2, 2, &[t.cos(), t.sin(), -t.sin(), t.cos()]) * (-d * t).exp();
    let side = |s: f64| DVector::from_row_slice(&[s, 0.0]);
    let flow = |x0: &DVector<f64>, s: f64, t: f64| expm(t) * (x0 + &ainv * side(s)) - &ainv * side(s);
    let field = |x: &DVector<f64>, s: f64| &a * x + side(s);
    // The half-turn from (0, y0) on the side x1 > 0 to x1 = 0 again, and where it ends.
    let half = |y0: f64| {
        let x0 = DVector::from_row_slice(&[0.0, y0]);
        let (mut lo, mut hi) = (1.0, 6.0);
        assert!(flow(&x0, 1.0, lo)[0] > 0.0 && flow(&x0, 1.0, hi)[0] < 0.0);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if flow(&x0, 1.0, m)[0] > 0.0 { lo = m } else { hi = m }
        }
        (lo, flow(&x0, 1.0, lo)[1])
    };
    // The symmetric cycle: the half-turn ends at (0, −y0).
    let (mut y_lo, mut y_hi) = (5.0, 8.0);
    for _ in 0..200 {
        let m = 0.5 * (y_lo + y_hi);
        if half(m).1 + m < 0.0 { y_lo = m } else { y_hi = m }
    }
    let y0 = 0.5 * (y_lo + y_hi);
    let (tau, _) = half(y0);
    // Monodromy from just after the upward crossing: half-turn, downward crossing,
    // half-turn (by symmetry), upward crossing.
    let up = DVector::from_row_slice(&[0.0, y0]);
    let grad = DVector::from_row_slice(&[1.0, 0.0]);
    let id = DMatrix::identity(2, 2);
    let s_down = saltation_matrix(&field(&-&up, 1.0), &field(&-&up, -1.0), &id, &grad).unwrap();
    let s_up = saltation_matrix(&field(&up, -1.0), &field(&up, 1.0), &id, &grad).unwrap();
    let m = &s_up * expm(tau) * &s_down * expm(tau);
    let mult = Multipliers::of(&m, true);
    let expected = ((y0 + 1.0) / (y0 - 1.0)).powi(2) * (-4.0 * d * tau).exp();
    assert!((mult.trivial - 1.0).norm() < 1e-10, "trivial multiplier {}", mult.trivial);
    assert!((mult.others[0].re - expected).abs() < 1e-10 && mult.others[0].im == 0.0, "{} vs {expected}", mult.others[0]);
    // And the return map's own derivative: P(y) = −(half-turn of −(half-turn of y)).
    let p = |y: f64| -half(-half(y).1).1;
    let h = 1e-5;
    let dp = (p(y0 + h) - p(y0 - h)) / (2.0 * h);
    assert!((dp - expected).abs() < 1e-6, "dP/dy = {dp}, multiplier {expected}");
}

#[test]
fn stable_orbits_agree_with_brute_force_and_an_unstable_one_is_left() {
    for (mach, alpha0, xi0) in [(0.317, 0.05, 0.0), (0.322, 0.3, 0.1)] {
        let sol = orbit(mach, alpha0, xi0, 1);
        let o = Orbit::of(&sol);
        let (maxima, _) = brute(mach, alpha0, xi0, 4000.0, 6000.0);
        let top = maxima.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(o.stable, "M = {mach}: the attractor's orbit has multiplier {}", o.max_abs_multiplier);
        assert!((o.alpha_max_deg - top).abs() < 0.01, "M = {mach}: alpha max {} (orbit) vs {top} (brute force)", o.alpha_max_deg);
    }
    // The upper orbit past its Neimark–Sacker point: unstable, and a run started on it
    // (to the solver's tolerance) leaves it.
    let solver = Solver::new(1, Section::ALPHA_MAXIMA);
    let mut sol = orbit(0.322, 0.3, 0.1, 1);
    for m in [0.3225, 0.323, 0.3235] {
        sol = correct(&params_at, &sol.start, m, &solver, Constraint::Mach, false).unwrap();
    }
    let o = Orbit::of(&sol);
    assert!(!o.stable && o.max_abs_multiplier > 1.1, "M = 0.3235: multiplier {}", o.max_abs_multiplier);
    let p = params_at(0.3235).unwrap();
    let mut sys = Aeroelastic::new(p, Motion::Free, Switching::Events, 0.0, &sol.start.y, sol.start.tau_v);
    let mut rec = SectionRecorder::<16>::new(Section::ALPHA_MAXIMA, 2000.0);
    integrate(&mut sys, 0.0, &sol.start.y, 3000.0, &Options::new(1e-10, 1e-12), &mut rec).unwrap();
    let spread = rec.points.iter().map(|(_, y)| (y[12].to_degrees() - o.alpha_max_deg).abs()).fold(0.0, f64::max);
    assert!(spread > 0.1, "a run on the unstable orbit stayed within {spread} deg of it");
}

/// The Hopf branch to M = 0.324: stable all the way, α max growing, and ended by its
/// grazing of x9 = −C_N1, located to 1e-6 in Mach at rtol 1e-10 and 1e-12 alike.
#[test]
fn hopf_branch_ends_at_its_grazing_located_the_same_under_rtol() {
    let mut found = Vec::new();
    for rtol in [1e-10, 1e-12] {
        let mut solver = Solver::new(1, Section::ALPHA_MAXIMA);
        solver.flow = FlowOptions { tol: Tolerances::new(rtol, rtol * 1e-2), ..FlowOptions::default() };
        let h = seed::hopf(&ModelOptions::default(), &params_at, &solver, seed::HOPF_AMPLITUDE).unwrap();
        assert!((h.mach_hopf - 0.3107).abs() < 1e-6, "Hopf point at {}", h.mach_hopf);
        let mut towards = [0.0; LEN];
        towards[12] = 1.0;
        let first = branch::first(h.solution, &towards).unwrap();
        let opts = BranchOptions { mach: (0.30, 0.324), ..BranchOptions::default() };
        let b = branch::follow(&params_at, first, &solver, &opts, |_| {});
        assert_eq!(b.end, End::Grazing(Surface::X9Lower), "rtol {rtol}");
        assert!(b.points.iter().all(|p| p.orbit.stable), "rtol {rtol}: an unstable orbit on the Hopf branch");
        assert!(b.points.windows(2).all(|w| w[1].orbit.alpha_max_deg > w[0].orbit.alpha_max_deg));
        let g = b.bifurcations.iter().find(|x| x.kind == Kind::Grazing(Surface::X9Lower)).expect("the grazing is reported");
        assert!(g.mach_error <= 1e-6, "rtol {rtol}: bracket {}", g.mach_error);
        found.push(g.mach);
    }
    eprintln!("grazing of x9 = -CN1 at M = {:.9} (rtol 1e-10), {:.9} (rtol 1e-12)", found[0], found[1]);
    assert!((found[0] - found[1]).abs() <= 1e-6);
    assert!((0.3214..0.3217).contains(&found[0]), "near 0.32154 where the brute-force diagram loses the orbit");
}

/// The Hopf branch as the continuation's steps: orbits one at a time, then one end, where
/// it grazes x9 = -C_N1 with the grazing located on that step; the steps hold what
/// `follow` reports, orbit for orbit.
#[test]
fn the_hopf_branch_s_steps_are_its_orbits_then_its_grazing_and_make_what_follow_reports() {
    let solver = Solver::new(1, Section::ALPHA_MAXIMA);
    let h = seed::hopf(&ModelOptions::default(), &params_at, &solver, seed::HOPF_AMPLITUDE).unwrap();
    let mut towards = [0.0; LEN];
    towards[12] = 1.0;
    let first = branch::first(h.solution, &towards).unwrap();
    let opts = BranchOptions { mach: (0.30, 0.324), ..BranchOptions::default() };
    let followed = branch::follow(&params_at, first.clone(), &solver, &opts, |_| {});
    let mut steps = branch::Continuation::new(&params_at, first, &solver, &opts);
    let all: Vec<branch::Step> = steps.by_ref().collect();
    assert!(steps.next().is_none(), "nothing after the end");
    let (last, before) = all.split_last().unwrap();
    assert!(before.iter().all(|s| !matches!(s, branch::Step::End { .. })), "one end, the last step");
    let branch::Step::End { why, located, .. } = last else { panic!("the last step is the end: {last:?}") };
    assert_eq!(*why, End::Grazing(Surface::X9Lower));
    assert!(located.iter().any(|b| b.kind == Kind::Grazing(Surface::X9Lower)), "located on the last step");
    let machs: Vec<f64> = all.iter().flat_map(|s| s.points()).map(|p| p.solution.mach).collect();
    assert_eq!(machs, followed.points.iter().map(|p| p.solution.mach).collect::<Vec<_>>());
    assert!(machs.len() > 10 && machs.windows(2).all(|w| w[1] > w[0]), "the Hopf branch grows in Mach: {machs:?}");
    let located: Vec<_> = all.into_iter().flat_map(|s| s.into_parts().1).filter(|b| opts.in_range(b.mach)).collect();
    assert_eq!(located, followed.bifurcations);
}

/// The upper stall orbit continued down from M = 0.322: a fold near 0.3206, then its
/// unstable part back up to where it grazes x9 = +C_N1 and ends. Its orbits cross +C_N1
/// there and the corrector loses them at a margin of ~1e-6, so the point is extrapolated
/// (on √margin, linear in Mach): to 1e-6 in Mach, at rtol 1e-10 and 1e-12 alike.
#[test]
fn the_upper_orbit_s_grazing_from_the_crossing_side_is_located_the_same_under_rtol() {
    let mut found = Vec::new();
    for rtol in [1e-10, 1e-12] {
        let mut solver = Solver::new(1, Section::ALPHA_MAXIMA);
        solver.flow = FlowOptions { tol: Tolerances::new(rtol, rtol * 1e-2), ..FlowOptions::default() };
        let (_, start) = brute(0.322, 0.3, 0.1, 3000.0, 4000.0);
        let sol = correct(&params_at, &start, 0.322, &solver, Constraint::Mach, true).unwrap();
        let mut towards = [0.0; LEN];
        towards[lbsweep::analysis::orbit::shoot::MACH] = -1.0;
        let first = branch::first(sol, &towards).unwrap();
        let opts = BranchOptions { mach: (0.315, 0.33), ..BranchOptions::default() };
        let b = branch::follow(&params_at, first, &solver, &opts, |_| {});
        assert_eq!(b.end, End::Grazing(Surface::X9Upper), "rtol {rtol}");
        let fold = b.bifurcations.iter().find(|x| x.kind == Kind::Fold).expect("the fold is reported");
        assert!((0.3205..0.3207).contains(&fold.mach) && fold.mach_error <= 1e-6, "rtol {rtol}: fold {fold:?}");
        let g = b.bifurcations.iter().find(|x| x.kind == Kind::Grazing(Surface::X9Upper)).expect("the grazing is reported");
        assert!(g.extrapolated && g.test_value < 0.0, "rtol {rtol}: approached from the crossing side");
        assert!(g.mach_error <= 1e-6 && g.mach > fold.mach, "rtol {rtol}: {} +- {}", g.mach, g.mach_error);
        found.push(g.mach);
    }
    eprintln!("grazing of x9 = +CN1 at M = {:.9} (rtol 1e-10), {:.9} (rtol 1e-12)", found[0], found[1]);
    assert!((found[0] - found[1]).abs() <= 1e-6);
}

/// At ω̄ = 0.6 the period-1 orbit loses stability at a period doubling between
/// M = 0.3345 and 0.335, where brute force goes from period 1 to period 2
/// (sweeps/map-mach-omega.toml, the line ω̄ = 0.6): located to 1e-6 with its multiplier
/// at −1, and the doubled branch's first orbit is a true period-2 orbit of twice the
/// period, born there.
#[test]
fn a_period_doubling_is_located_and_the_doubled_branch_starts_from_it() {
    let model = with_overrides(&ModelOptions::default(), &[(Parameter::OmegaBar, 0.6)]);
    let params_at = |m: f64| Params::at_mach(m, &model);
    let solver = Solver::new(1, Section::ALPHA_MAXIMA);
    let (maxima, start) = brute_in(&model, 0.3345, 0.05, 0.0, 3000.0, 4000.0);
    let sol = correct(&params_at, &start, 0.3345, &solver, Constraint::Mach, true).unwrap();
    let o = Orbit::of(&sol);
    let top = maxima.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(o.stable && (o.alpha_max_deg - top).abs() < 0.01, "the period-1 attractor at 0.3345: {o:?} vs {top}");
    let mut towards = [0.0; LEN];
    towards[lbsweep::analysis::orbit::shoot::MACH] = 1.0;
    let opts = BranchOptions { mach: (0.334, 0.3352), ..BranchOptions::default() };
    let b = branch::follow(&params_at, branch::first(sol, &towards).unwrap(), &solver, &opts, |_| {});
    let pd = b.bifurcations.iter().find(|x| x.kind == Kind::PeriodDoubling).expect("a period doubling is located");
    assert!((0.3345..0.335).contains(&pd.mach) && pd.mach_error <= 1e-6, "{} +- {}", pd.mach, pd.mach_error);
    let mu = pd.multiplier.expect("its multiplier");
    assert!((mu.re + 1.0).abs() < 1e-2 && mu.im == 0.0, "multiplier {mu}");
    // Below it the orbits are stable, past it not.
    assert!(b.points.iter().all(|p| p.orbit.stable == (p.orbit.mach < pd.mach)), "stability changes at the doubling");
    let d = seed::doubled(&params_at, &pd.point, pd.mach, &solver).unwrap();
    let od = Orbit::of(&d);
    eprintln!("period doubling at M = {:.9}, doubled orbit at {:.9}, period {} s", pd.mach, d.mach, od.period_s);
    assert_eq!(od.returns, 2);
    assert!((d.mach - pd.mach).abs() < 1e-4, "born at the doubling: {}", d.mach);
    assert!((od.period_s - 2.0 * pd.period_s).abs() < 1e-3 * pd.period_s, "{} vs twice {}", od.period_s, pd.period_s);
    let (a, b) = (od.section_alpha_deg[0], od.section_alpha_deg[1]);
    assert!((a - b).abs() > 1e-4, "its two maxima differ: {a} vs {b}");
}
