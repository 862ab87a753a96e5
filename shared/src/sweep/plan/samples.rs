//! The plan of a sampled sweep: per Mach value and replicate, blocks of `block` samples in
//! index order (without `block`, [`basin_block`] of the samples per Mach value). With the
//! early exit, the first `discovery` samples of replicate 0 at every Mach value are the
//! discovery pass (a low-discrepancy sequence's first points are spread over the whole
//! box). Run ids are `(k · replicates + r) · n + i`.

use std::sync::Arc;

use super::RunMeta;
use super::blocks::basin_block;
use super::builder::{Builder, Run};
use crate::sweep::component::Component;
use crate::sweep::sequence::Sequence;
use crate::sweep::start::{BaseState, PlannedStart, SampleDesign};

/// Plans `n` samples × `replicates` of `sequence` over `ranges` on `bases[k]` at every
/// Mach value `mach[k]`.
#[allow(clippy::too_many_arguments)]
pub(super) fn plan(
    b: &mut Builder,
    mach: &[f64],
    n: u32,
    replicates: u32,
    sequence: Sequence,
    seed: u64,
    ranges: &[(Component, f64, f64)],
    bases: &[BaseState],
    block: Option<usize>,
) {
    let n = n as usize;
    let block = block.unwrap_or_else(|| basin_block(n * replicates as usize));
    let designs: Vec<Vec<Arc<SampleDesign>>> = (0..mach.len())
        .map(|k| {
            (0..replicates)
                .map(|replicate| {
                    Arc::new(SampleDesign { base: bases[k].clone(), sequence, seed, replicate, ranges: ranges.to_vec() })
                })
                .collect()
        })
        .collect();
    let d = b.spec.classify.early_exit.map_or(0, |e| e.discovery).min(n);
    let d = if d == n && replicates == 1 { 0 } else { d };
    let sample = |k: usize, r: usize, i: usize| -> Run {
        (
            ((k * replicates as usize + r) * n + i) as u64,
            (mach[k], Box::default()),
            PlannedStart::Sample { design: designs[k][r].clone(), index: i as u32 },
            RunMeta::default(),
        )
    };
    let first: Vec<usize> = (0..d).collect();
    for k in 0..mach.len() {
        for part in first.chunks(basin_block(d)) {
            b.task(part.iter().map(|i| sample(k, 0, *i)).collect());
        }
    }
    b.end_discovery();
    b.keep_last_periods();
    for k in 0..mach.len() {
        for r in 0..replicates as usize {
            let from = if r == 0 { d } else { 0 };
            let rest: Vec<usize> = (from..n).collect();
            for part in rest.chunks(block) {
                b.task(part.iter().map(|i| sample(k, r, *i)).collect());
            }
        }
    }
}
