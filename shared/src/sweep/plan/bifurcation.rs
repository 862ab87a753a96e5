//! The plan of a bifurcation sweep, over Mach or over another parameter at one Mach
//! number: fresh, blocks of `chunk` values × every seed; continued (up, down or both), one
//! chain per seed and direction over the values in order, cut into pieces of `chunk`.

use super::RunMeta;
use super::builder::{At, Builder};
use crate::sweep::spec::{Continuation, ParamAxis, Seed};
use crate::sweep::start::PlannedStart;

/// Values of the axis per task of a fresh sweep without `chunk`.
const FRESH_CHUNK: usize = 8;

/// The axis of the sweep: the Mach values, or another parameter's values at `mach[0]`.
#[derive(Clone, Copy)]
struct Values<'a> {
    mach: &'a [f64],
    axis: Option<&'a ParamAxis>,
}

impl Values<'_> {
    /// The values in the file's order.
    fn keys(&self) -> &[f64] {
        self.axis.map_or(self.mach, |a| &a.values)
    }

    /// The point in parameter space of value `k`, made as each run is planned.
    fn at(&self, k: usize) -> At {
        match self.axis {
            None => (self.mach[k], Box::default()),
            Some(a) => (self.mach[0], Box::new([(a.parameter, a.values[k])])),
        }
    }
}

/// Plans a bifurcation sweep over `mach` (or over `axis` at `mach[0]`).
pub(super) fn plan(
    b: &mut Builder,
    mach: &[f64],
    axis: Option<&ParamAxis>,
    seeds: &[Seed],
    continuation: Continuation,
    chunk: Option<usize>,
) {
    let values = Values { mach, axis };
    match continuation {
        Continuation::Fresh => fresh(b, values, seeds, chunk),
        Continuation::Up | Continuation::Down | Continuation::Both => continued(b, values, seeds, continuation, chunk),
    }
}

/// Every value from every seed, in blocks of `chunk` values; with the early exit, seed 0
/// at every value is the discovery pass, planned first.
fn fresh(b: &mut Builder, values: Values, seeds: &[Seed], chunk: Option<usize>) {
    let early = b.spec.classify.early_exit.is_some();
    let passes: Vec<Vec<(usize, Seed)>> = match (early, seeds.split_first()) {
        (true, Some((first, rest))) if !rest.is_empty() => {
            vec![vec![(0, *first)], rest.iter().enumerate().map(|(k, s)| (k + 1, *s)).collect()]
        }
        _ => vec![seeds.iter().copied().enumerate().collect()],
    };
    let (n, per_value) = (values.keys().len(), seeds.len() as u64);
    for (pass, seeds) in passes.iter().enumerate() {
        let c = chunk.unwrap_or(FRESH_CHUNK);
        for start in (0..n).step_by(c) {
            let runs: Vec<_> = (start..(start + c).min(n))
                .flat_map(|i| seeds.iter().map(move |(k, s)| (i, *k, *s)))
                .map(|(i, k, s)| (i as u64 * per_value + k as u64, values.at(i), PlannedStart::Seed(s), meta(k, "fresh")))
                .collect();
            b.task(runs);
        }
        if pass == 0 && early {
            b.end_discovery();
        }
    }
}

/// One chain per direction and seed over the values in increasing (up) or decreasing
/// (down) order, each run starting from the previous run's final state; `chunk` cuts a
/// chain into pieces that each restart from the seed.
fn continued(b: &mut Builder, values: Values, seeds: &[Seed], continuation: Continuation, chunk: Option<usize>) {
    let keys = values.keys();
    // The values in increasing order (indices: no copy of the axis).
    let mut asc: Vec<usize> = (0..keys.len()).collect();
    asc.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
    let dirs: Vec<(&str, bool)> = match continuation {
        Continuation::Up => vec![("up", false)],
        Continuation::Down => vec![("down", true)],
        _ => vec![("up", false), ("down", true)],
    };
    let n = asc.len();
    let mut id = 0u64;
    for (dir, down) in dirs {
        let nth = |i: usize| if down { asc[n - 1 - i] } else { asc[i] };
        for (k, s) in seeds.iter().enumerate() {
            let c = chunk.unwrap_or(n);
            for start in (0..n).step_by(c) {
                b.task(
                    (start..(start + c).min(n))
                        .map(|i| {
                            id += 1;
                            (id - 1, values.at(nth(i)), PlannedStart::Continue(*s), meta(k, dir))
                        })
                        .collect(),
                );
            }
        }
    }
}

/// A bifurcation run's place: its seed and direction.
fn meta(seed: usize, dir: &str) -> RunMeta {
    RunMeta { seed: Some(seed as u32), direction: Some(dir.to_string()), ..RunMeta::default() }
}
