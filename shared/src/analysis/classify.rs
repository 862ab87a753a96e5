//! Attractor classification of one run from its section points after the transient:
//! fixed point, period-k, nonperiodic, or unconverged (still drifting), with the period.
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
    /// Still drifting at the end of the record (slow transient): rerun longer.
    Unconverged,
    /// The integration failed for another reason (see the status).
    Failed,
}

impl Class {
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
/// - unconverged: fewer than 4 returns, or α at the section drifting one way in every
///   phase of some k ≤ `max_period` (a period-k approach still under way);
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

/// Does α at the section move one way in every phase of k returns, over the tail (at least
/// four steps per phase)? That is an approach still under way — to a fixed point, a
/// period-k cycle or a drifting orbit — not nonperiodic motion, whose phases wander.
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
        d.len() >= 4 && (d.iter().all(|x| *x > 0.0) || d.iter().all(|x| *x < 0.0))
    })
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
        let p2 = classify(&pts(&[0.3, 0.2, 0.3, 0.2, 0.3, 0.2, 0.3]), 0.2, 8, 1e-6, 1e-4);
        assert_eq!(p2.period_s, Some(20.0));
    }
}
