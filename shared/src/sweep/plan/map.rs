//! The plan of a two-parameter map: blocks of `block` points in row-major order (y outer,
//! x inner), or, continued along an axis, one chain (one task) per line of the map. Run
//! ids are `j · nx + i` either way.

use std::sync::Arc;

use super::RunMeta;
use super::blocks::basin_block;
use super::builder::{At, Builder, Run};
use crate::sweep::component::Component;
use crate::sweep::spec::{MapStart, ParamAxis, Seed, map_point};
use crate::sweep::start::PlannedStart;

/// Plans the map over `x` × `y` (at `mach` when neither axis is Mach).
pub(super) fn plan(b: &mut Builder, x: &ParamAxis, y: &ParamAxis, mach: Option<f64>, start: &MapStart, block: Option<usize>) {
    b.keep_last_periods();
    let grid = Grid { x, y, mach };
    match start {
        MapStart::Continue { seed, along_x } => continued(b, grid, seed, *along_x),
        MapStart::Seed(s) => fresh(b, grid, PlannedStart::Seed(*s), block),
        // The base itself (its own α and ξ set on it), shared by every run.
        MapStart::Base(base) => {
            let start = PlannedStart::Point {
                base: Arc::new(base.clone()),
                axes: [Component::ALPHA, Component::XI],
                values: [base.state[12], base.state[14]],
            };
            fresh(b, grid, start, block)
        }
    }
}

/// The map's axes and its Mach number when neither axis is Mach.
#[derive(Clone, Copy)]
struct Grid<'a> {
    x: &'a ParamAxis,
    y: &'a ParamAxis,
    mach: Option<f64>,
}

impl Grid<'_> {
    fn size(&self) -> (usize, usize) {
        (self.x.values.len(), self.y.values.len())
    }

    /// Point (i, j) in parameter space.
    fn at(&self, i: usize, j: usize) -> At {
        map_point(self.x, self.y, self.mach, self.x.values[i], self.y.values[j])
    }

    /// The run of point (i, j), started by `start`, in the direction named `dir`.
    fn run(&self, i: usize, j: usize, start: PlannedStart, dir: &str) -> Run {
        let meta = RunMeta { grid: Some((i as u32, j as u32)), direction: Some(dir.to_string()), ..RunMeta::default() };
        ((j * self.size().0 + i) as u64, self.at(i, j), start, meta)
    }
}

/// One task per line along the continued axis, each run from its neighbour's final state.
fn continued(b: &mut Builder, grid: Grid, seed: &Seed, along_x: bool) {
    let (nx, ny) = grid.size();
    let (lines, len) = if along_x { (ny, nx) } else { (nx, ny) };
    let dir = if along_x { "along_x" } else { "along_y" };
    for l in 0..lines {
        let cell = |k: usize| if along_x { (k, l) } else { (l, k) };
        b.task((0..len).map(cell).map(|(i, j)| grid.run(i, j, PlannedStart::Continue(*seed), dir)).collect());
    }
}

/// Every point from `start`, in blocks of `block` points in row-major order.
fn fresh(b: &mut Builder, grid: Grid, start: PlannedStart, block: Option<usize>) {
    let (nx, ny) = grid.size();
    let cells: Vec<(usize, usize)> = (0..ny).flat_map(|j| (0..nx).map(move |i| (i, j))).collect();
    for part in cells.chunks(block.unwrap_or_else(|| basin_block(cells.len()))) {
        b.task(part.iter().map(|&(i, j)| grid.run(i, j, start.clone(), "fresh")).collect());
    }
}
