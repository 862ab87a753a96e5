//! Attractor classification of one run from its section points after the transient:
//! fixed point, period-k, nonperiodic, or unconverged (still on its way: an approach at a
//! steady rate, too few returns), with the period.
//! Diverged and failed runs are classified by the task runner before this is called.

use serde::{Deserialize, Serialize};

/// What a run settled on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Class {
    FixedPoint,
    /// Period-k on the section (k section points repeat).
    Periodic(u32),
    Nonperiodic,
    /// Non-finite or |α| beyond the bound.
    Diverged,
    /// Still on its way at the end of the record (a slow transient, too few returns): the
    /// task runner extends such a run up to `[classify] extend_max`, and a run still
    /// undecided then keeps this label.
    Unconverged,
    /// The integration failed for another reason (see the status).
    Failed,
}

impl Class {
    /// k of a period-k class (the tables' `period_k`); None for every other class.
    pub fn period(&self) -> Option<u64> {
        match self {
            Class::Periodic(k) => Some(u64::from(*k)),
            _ => None,
        }
    }

    /// Stable name for tables: `fixed_point`, `period_3`, `nonperiodic`, ...
    pub fn name(&self) -> String {
        match self {
            Class::FixedPoint => "fixed_point".into(),
            Class::Periodic(k) => format!("period_{k}"),
            Class::Nonperiodic => "nonperiodic".into(),
            Class::Diverged => "diverged".into(),
            Class::Unconverged => "unconverged".into(),
            Class::Failed => "failed".into(),
        }
    }
}

/// The outcome of classification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classification {
    pub class: Class,
    /// Period in s (period-k: k section returns; nonperiodic: the mean return time).
    pub period_s: Option<f64>,
}

/// Largest component difference of two states.
pub fn distance(a: &[f64; 16], b: &[f64; 16]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Classifies from the section points (s, state) recorded after the transient and the
/// range of α over the record.
///
/// - fixed point: α varies by less than `fixed_point_amplitude` (the task runner then
///   demotes it to unconverged if the linearisation there is unstable);
/// - period-k: the smallest k ≤ `max_period` for which every point of the second half of
///   the record (at least the last 4k) is within `tolerance` of the last point of its phase
///   (k returns repeat, and nothing drifts across the window);
/// - unconverged: fewer than 4 returns, or α at the section drifting one way at a steady
///   rate in every phase of some k ≤ `max_period` (a period-k approach still under way,
///   see `drifts_in_phase`);
/// - nonperiodic otherwise.
pub fn classify(
    points: &[(f64, [f64; 16])],
    alpha_range: f64,
    max_period: u32,
    tolerance: f64,
    fixed_point_amplitude: f64,
) -> Classification {
    let n = points.len();
    if alpha_range < fixed_point_amplitude {
        return Classification { class: Class::FixedPoint, period_s: None };
    }
    let mean_return = if n >= 2 { Some((points[n - 1].0 - points[0].0) / (n - 1) as f64) } else { None };
    if n < 4 {
        return Classification { class: Class::Unconverged, period_s: mean_return };
    }
    for k in 1..=max_period as usize {
        if n < k + 2 {
            break;
        }
        // Every point of the tail (the second half of the record, at least 4k points) is within `tolerance` of the last
        // point of the same phase: consecutive returns close *and* no drift across the
        // tail (a slowly decaying oscillation moves a little each cycle, in one direction).
        let tail = (4 * k).max(n / 2).min(n);
        let last_of_phase = |i: usize| i + k * ((n - 1 - i) / k);
        if (n - tail..n - k).all(|i| {
            distance(&points[i].1, &points[i + k].1) < tolerance
                && distance(&points[i].1, &points[last_of_phase(i)].1) < tolerance
        }) {
            return Classification { class: Class::Periodic(k as u32), period_s: Some(points[n - 1].0 - points[n - 1 - k].0) };
        }
    }
    let drifting = (1..=max_period as usize).any(|k| drifts_in_phase(points, k));
    Classification { class: if drifting { Class::Unconverged } else { Class::Nonperiodic }, period_s: mean_return }
}

/// Is the oscillation dying out? The α range over the second half of the record (from
/// s_mid on) is smaller than over the first half, each half's range measured from its
/// located α maxima and minima, given as (s, α). Where the fixed point is stable (linear
/// margin < 0, below the Hopf point) such a run is still approaching it, however
/// irregular its returns look: a decaying pitch–plunge oscillation beats between its two
/// modes, so neither its maxima nor its section points fall monotonically, and a short
/// record of it is neither periodic nor visibly drifting. The task runner then calls it
/// unconverged, never nonperiodic.
pub fn envelope_shrinking(maxima: &[(f64, f64)], minima: &[(f64, f64)], s_mid: f64) -> bool {
    let range = |second: bool| {
        let half = |p: &&(f64, f64)| (p.0 >= s_mid) == second;
        let hi = maxima.iter().filter(half).map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let lo = minima.iter().filter(half).map(|p| p.1).fold(f64::INFINITY, f64::min);
        (hi > lo).then_some(hi - lo)
    };
    matches!((range(false), range(true)), (Some(first), Some(second)) if second < first)
}

/// Largest spread (largest over smallest) of the ratios of consecutive in-phase steps that
/// an approach may show: a linear approach to a cycle is dominated by one multiplier λ of
/// its return map, so each step is about λ times the one before; 2 leaves room for a
/// second, faster multiplier still fading. Measured on fig4-ours (M = 0.3228): the 83
/// records of chaotic motion that drift one way in every phase of 3 returns over their
/// last 15 have spreads of 2.45 to 110 (sweeps/README.md, "Labels").
pub const APPROACH_RATIO_SPREAD: f64 = 2.0;

/// Is the record still approaching (or leaving) a cycle? Over the tail (at least four steps
/// per phase of k returns), α at the section moves one way in every phase, each step about
/// a fixed multiple of the one before (their ratios within [`APPROACH_RATIO_SPREAD`]).
/// That is an approach under way — to a fixed point, a period-k cycle or away from an
/// unstable one — not nonperiodic motion. A chaotic record can move one way in every phase
/// for a while too, when it passes near an unstable cycle (it spirals out of it), but its
/// steps do not shrink or grow at a steady rate.
fn drifts_in_phase(points: &[(f64, [f64; 16])], k: usize) -> bool {
    let n = points.len();
    let window = (5 * k).max(11);
    if n < window {
        return false;
    }
    let tail = &points[n - window..];
    (0..k).all(|r| {
        let a: Vec<f64> = tail.iter().skip(r).step_by(k).map(|p| p.1[12]).collect();
        let d: Vec<f64> = a.windows(2).map(|w| w[1] - w[0]).collect();
        let one_way = d.iter().all(|x| *x > 0.0) || d.iter().all(|x| *x < 0.0);
        d.len() >= 4 && one_way && steady(&d)
    })
}

/// Do the steps `d` (all of one sign) change by about the same factor each time?
fn steady(d: &[f64]) -> bool {
    let q = d.windows(2).map(|w| w[1] / w[0]);
    let (lo, hi) = q.fold((f64::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    hi <= APPROACH_RATIO_SPREAD * lo
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(values: &[f64]) -> Vec<(f64, [f64; 16])> {
        values
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let mut y = [0.0; 16];
                y[12] = *v;
                y[8] = 2.0 * v;
                (10.0 * i as f64, y)
            })
            .collect()
    }

    #[test]
    fn classes_of_synthetic_sections() {
        let c = |v: &[f64]| classify(&pts(v), 0.2, 8, 1e-6, 1e-4).class;
        assert_eq!(c(&[0.3; 12]), Class::Periodic(1));
        assert_eq!(c(&[0.3, 0.2, 0.3, 0.2, 0.3, 0.2, 0.3, 0.2]), Class::Periodic(2));
        assert_eq!(c(&[0.1, 0.2, 0.3, 0.1, 0.2, 0.3, 0.1, 0.2, 0.3, 0.1]), Class::Periodic(3));
        assert_eq!(c(&[0.1, 0.11, 0.12, 0.13, 0.14, 0.15, 0.16, 0.17, 0.18, 0.19, 0.2, 0.21]), Class::Unconverged);
        assert_eq!(c(&[0.1, 0.31, 0.17, 0.25, 0.12, 0.29, 0.2, 0.23, 0.15, 0.27, 0.11, 0.3]), Class::Nonperiodic);
        assert_eq!(classify(&pts(&[0.0; 3]), 1e-6, 8, 1e-6, 1e-4).class, Class::FixedPoint);
        // A slow decay: consecutive returns closer than the tolerance, but a drift across
        // the window, in one direction — not a cycle.
        let decay: Vec<f64> = (0..14).map(|i| 1e-3 * 0.9993f64.powi(i)).collect();
        assert!(decay.windows(2).all(|w| (w[0] - w[1]).abs() * 2.0 < 2e-6), "consecutive differences below tolerance");
        assert_eq!(classify(&pts(&decay), 1e-3, 8, 2e-6, 1e-4).class, Class::Unconverged);
        // A period-2 cycle still converging: the phases alternate, each drifts one way.
        let p2: Vec<f64> =
            (0..16).map(|i| if i % 2 == 0 { 0.3 + 1e-3 * 0.8f64.powi(i) } else { 0.2 - 1e-3 * 0.8f64.powi(i) }).collect();
        assert_eq!(classify(&pts(&p2), 0.2, 8, 1e-6, 1e-4).class, Class::Unconverged);
        // Chaotic motion passing near an unstable period-3 cycle (the last 20 α maxima of
        // fig4-ours's cell (97, 44), rad): every phase of 3 returns moves one way over the
        // last 15, spiralling out, but the steps do not change at a steady rate.
        let chaotic = [
            0.29563, 0.27424, 0.29361, 0.30017, 0.26794, 0.28543, 0.30247, 0.27564, 0.27740, 0.29921, 0.28998, 0.27607, 0.29629,
            0.29654, 0.27266, 0.29237, 0.30129, 0.26626, 0.28377, 0.30170,
        ];
        let phase = |r: usize| chaotic[5..].iter().skip(r).step_by(3).copied().collect::<Vec<f64>>();
        assert!((0..3).all(|r| phase(r).windows(2).all(|w| w[1] > w[0]) || phase(r).windows(2).all(|w| w[1] < w[0])));
        assert_eq!(c(&chaotic), Class::Nonperiodic);
        let p2 = classify(&pts(&[0.3, 0.2, 0.3, 0.2, 0.3, 0.2, 0.3]), 0.2, 8, 1e-6, 1e-4);
        assert_eq!(p2.period_s, Some(20.0));
    }

    #[test]
    fn a_shrinking_envelope_is_seen_and_a_steady_one_is_not() {
        // Two beating decaying modes: the maxima do not fall monotonically, the range does.
        let a = |s: f64| (-0.003 * s).exp() * (0.05 * (0.28 * s).sin() + 0.02 * (0.17 * s).sin());
        let (mut max, mut min) = (vec![], vec![]);
        for i in 1..2000 {
            let (s0, s1, s2) = (0.1 * (i - 1) as f64, 0.1 * i as f64, 0.1 * (i + 1) as f64);
            if a(s1) > a(s0) && a(s1) >= a(s2) {
                max.push((s1, a(s1)));
            }
            if a(s1) < a(s0) && a(s1) <= a(s2) {
                min.push((s1, a(s1)));
            }
        }
        assert!(max.windows(2).any(|w| w[1].1 > w[0].1), "the maxima are not monotone");
        assert!(envelope_shrinking(&max, &min, 100.0));
        let steady: Vec<(f64, f64)> = max.iter().map(|p| (p.0, 0.05)).collect();
        let steady_min: Vec<(f64, f64)> = min.iter().map(|p| (p.0, -0.05)).collect();
        assert!(!envelope_shrinking(&steady, &steady_min, 100.0));
        assert!(!envelope_shrinking(&max, &[], 100.0), "no minima: nothing to compare");
    }
}
