//! The plan of a basin grid: per Mach value, blocks of `block` grid points in row-major
//! order (y outer, x inner; without `block`, [`basin_block`] sizes them from the grid),
//! the discovery subgrid of every Mach value first with the early exit. Run ids are
//! `k · nx·ny + j · nx + i`.

use std::sync::Arc;

use super::RunMeta;
use super::blocks::{basin_block, discovery_strides, is_discovery};
use super::builder::{Builder, Run};
use crate::sweep::spec::{Axis, GridBase};
use crate::sweep::start::{BaseState, PlannedStart};

/// Plans the grid `x` × `y` on `base` at every Mach value of `mach`. The points are made
/// as they are cut into blocks, so the grid is never held twice (a 1000 × 1000 grid is a
/// million runs); a full-state base is held once per Mach value, shared by its points.
pub(super) fn plan(b: &mut Builder, mach: &[f64], x: &Axis, y: &Axis, base: &GridBase, block: Option<usize>) {
    let nx = x.values.len();
    let ny = y.values.len();
    let total = nx * ny;
    let shared: Vec<Option<Arc<BaseState>>> = (0..mach.len())
        .map(|k| match base {
            GridBase::States(v) => Some(Arc::new(v[k].clone())),
            GridBase::Seed(_) => None,
        })
        .collect();
    let point = |k: usize, n: usize| -> Run {
        let (i, j) = (n % nx, n / nx);
        let start = match (&shared[k], base) {
            (Some(b), _) => {
                PlannedStart::Point { base: b.clone(), axes: [x.component, y.component], values: [x.values[i], y.values[j]] }
            }
            (None, GridBase::Seed(seed)) => {
                let mut s = *seed;
                s.set(x.component, x.values[i]);
                s.set(y.component, y.values[j]);
                PlannedStart::Seed(s)
            }
            (None, GridBase::States(_)) => unreachable!("a full-state base is shared above"),
        };
        let id = (k * total + n) as u64;
        (id, (mach[k], Box::default()), start, RunMeta { grid: Some((i as u32, j as u32)), ..RunMeta::default() })
    };
    // The discovery subgrid of every Mach value first (unless it would be the whole grid),
    // in blocks sized for it; then the rest of every grid.
    let strides = b.spec.classify.early_exit.and_then(|e| discovery_strides(nx, ny, e.discovery));
    let (first, rest): (Vec<usize>, Vec<usize>) =
        (0..total).partition(|n| strides.is_some_and(|st| is_discovery(n % nx, n / nx, st)));
    for k in 0..mach.len() {
        for part in first.chunks(basin_block(first.len())) {
            b.task(part.iter().map(|n| point(k, *n)).collect());
        }
    }
    b.end_discovery();
    b.keep_last_periods();
    let block = block.unwrap_or_else(|| basin_block(rest.len()));
    for k in 0..mach.len() {
        for part in rest.chunks(block) {
            b.task(part.iter().map(|n| point(k, *n)).collect());
        }
    }
}
