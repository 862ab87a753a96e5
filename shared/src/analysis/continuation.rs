//! Attractors followed across Mach (issue 9 §3): the ids of [`super::attractors`] are
//! matched only at equal Mach; here the attractors of neighbouring Mach values are joined
//! into *branches*, so a branch keeps one id from where it appears to where it vanishes —
//! Attractors.jl's `global_continuation` with matching by distance, here with the
//! discontinuity signature as part of the match.
//!
//! Two attractors at consecutive Mach values of the sweep continue each other when
//! - they cross the same switching surfaces (x9 = ±C_N1, x10 = 0.7): an orbit that starts
//!   crossing a surface has met a grazing bifurcation of the nonsmooth system and is
//!   another branch (the Hopf orbit dies at its tangency with x9 = −C_N1, docs/model.md §8);
//! - both are fixed points, or neither is (a cycle born at the Hopf point is not the
//!   fixed point's continuation; a period-k cycle and a nonperiodic attractor with the
//!   same surfaces may continue each other: a periodic window of a chaotic attractor);
//! - the Hausdorff distance (max-norm over the 16 states) between their section points is
//!   below `tolerance`;
//!
//! and are matched one to one, nearest pairs first. An attractor no one continues starts a
//! branch of its own. Branch ids are numbered from 0 in order of Mach, then attractor id.

use super::classify::{Class, distance};

/// One attractor at one Mach number.
#[derive(Debug, Clone, PartialEq)]
pub struct AttractorAt {
    pub id: u64,
    /// The axis attractors are followed along: Mach, or the swept parameter.
    pub mach: f64,
    /// The line of a map the attractor lies on (its y value; 0 elsewhere): attractors of
    /// different lines never continue each other.
    pub line: f64,
    pub class: Class,
    /// Crosses x9 = ±C_N1 / x10 = 0.7.
    pub signature: (bool, bool),
    /// Its section points (a fixed point: its state).
    pub points: Vec<[f64; 16]>,
}

/// Symmetric Hausdorff distance between two point sets (∞ if either is empty).
pub fn hausdorff(a: &[[f64; 16]], b: &[[f64; 16]]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::INFINITY;
    }
    let one = |p: &[[f64; 16]], q: &[[f64; 16]]| {
        p.iter().map(|x| q.iter().map(|y| distance(x, y)).fold(f64::INFINITY, f64::min)).fold(0.0, f64::max)
    };
    one(a, b).max(one(b, a))
}

fn may_continue(a: &AttractorAt, b: &AttractorAt) -> bool {
    a.signature == b.signature && (a.class == Class::FixedPoint) == (b.class == Class::FixedPoint)
}

/// The branch id of every attractor, in the order given.
pub fn branches(attractors: &[AttractorAt], tolerance: f64) -> Vec<u64> {
    let mut order: Vec<usize> = (0..attractors.len()).collect();
    let (a, at) = (attractors, |i: usize| (attractors[i].line, attractors[i].mach));
    order.sort_by(|&i, &j| a[i].line.total_cmp(&a[j].line).then(a[i].mach.total_cmp(&a[j].mach)).then(a[i].id.cmp(&a[j].id)));
    let mut branch: Vec<Option<u64>> = vec![None; attractors.len()];
    let mut next = 0u64;
    let mut previous: Vec<usize> = Vec::new();
    let mut k = 0;
    while k < order.len() {
        let point = at(order[k]);
        let here: Vec<usize> = order[k..].iter().copied().take_while(|&i| at(i) == point).collect();
        k += here.len();
        if previous.first().is_some_and(|&j| a[j].line != point.0) {
            previous.clear(); // a new line of a map
        }
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for &i in &here {
            for &j in &previous {
                if may_continue(&attractors[i], &attractors[j]) {
                    let d = hausdorff(&attractors[i].points, &attractors[j].points);
                    if d < tolerance {
                        pairs.push((d, i, j));
                    }
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut taken: Vec<usize> = Vec::new();
        for (_, i, j) in pairs {
            if branch[i].is_none() && !taken.contains(&j) {
                branch[i] = branch[j];
                taken.push(j);
            }
        }
        for &i in &here {
            if branch[i].is_none() {
                branch[i] = Some(next);
                next += 1;
            }
        }
        previous = here;
    }
    branch.into_iter().map(|b| b.expect("every attractor has a branch")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(id: u64, mach: f64, class: Class, signature: (bool, bool), alpha: &[f64]) -> AttractorAt {
        let points = alpha
            .iter()
            .map(|a| {
                let mut y = [0.0; 16];
                y[12] = *a;
                y
            })
            .collect();
        AttractorAt { id, mach, line: 0.0, class, signature, points }
    }

    #[test]
    fn branches_follow_signature_and_distance_one_to_one() {
        let p1 = Class::Periodic(1);
        let a = [
            // M = 0.31: the Hopf cycle (no crossing) and a fixed point far away.
            at(0, 0.31, p1, (false, false), &[0.10]),
            at(1, 0.31, Class::FixedPoint, (false, false), &[0.0]),
            // M = 0.32: the Hopf cycle has grown; an upper cycle crossing x9 appears.
            at(2, 0.32, p1, (false, false), &[0.12]),
            at(3, 0.32, p1, (true, false), &[0.28]),
            // M = 0.33: the Hopf cycle is gone; the upper one continues as a period-3
            // window (same surfaces); a nonperiodic attractor crossing both appears near it.
            at(4, 0.33, Class::Periodic(3), (true, false), &[0.27, 0.29, 0.28]),
            at(5, 0.33, Class::Nonperiodic, (true, true), &[0.28, 0.3]),
            // M = 0.34: two candidates for the nonperiodic branch: the nearer one takes it.
            at(6, 0.34, Class::Nonperiodic, (true, true), &[0.5]),
            at(7, 0.34, Class::Nonperiodic, (true, true), &[0.29, 0.31]),
        ];
        let b = branches(&a, 0.1);
        // Hopf 0, fixed point 1 (a cycle never continues a fixed point), the upper cycle 2
        // through its period-3 window, the nonperiodic attractor 3, and a newcomer 4.
        assert_eq!(b, vec![0, 1, 0, 2, 2, 3, 4, 3]);
        // Beyond the tolerance nothing continues.
        assert_eq!(branches(&a, 0.001), vec![0, 1, 2, 3, 4, 5, 6, 7]);
        assert_eq!(hausdorff(&[], &a[0].points), f64::INFINITY);
    }
}
