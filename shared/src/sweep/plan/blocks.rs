//! How grids are cut into tasks when the file says nothing: the default block of a basin
//! grid, and the discovery subgrid of the early exit ([`crate::analysis::library`]).

/// Fewest tasks a basin grid is cut into when the file gives no `block`: enough for the
/// scheduler to balance runs of unequal cost over the cores of a host or several workers.
pub const BASIN_MIN_TASKS: usize = 16;
/// Most grid points per task when the file gives no `block`.
pub const BASIN_MAX_BLOCK: usize = 50;

/// The default block of a basin grid of `total` points: total / 16 (rounded down), between
/// 1 and 50. A grid of 16 points or more then makes at least 16 tasks (a 10 × 10 grid 17
/// tasks of 6), one of 800 or more tasks of 50; fewer than 16 points run one per task.
pub fn basin_block(total: usize) -> usize {
    (total / BASIN_MIN_TASKS).clamp(1, BASIN_MAX_BLOCK)
}

/// The strides (along x, along y) of the discovery subgrid of an `nx` × `ny` grid when
/// about `cells` discovery cells are wanted: ⌈√(nx·ny / cells)⌉ on both axes, or, on a
/// grid that is thinner than that stride along one axis, one line (the middle one) along
/// that axis and ⌈n / cells⌉ along the other. None when the subgrid would be the whole
/// grid (no separate pass).
pub fn discovery_strides(nx: usize, ny: usize, cells: usize) -> Option<(usize, usize)> {
    let cells = cells.max(1);
    let s = ((nx as f64 * ny as f64 / cells as f64).sqrt().ceil() as usize).max(1);
    let (sx, sy) = if ny <= s {
        (nx.div_ceil(cells).max(1), ny.max(1))
    } else if nx <= s {
        (nx.max(1), ny.div_ceil(cells).max(1))
    } else {
        (s, s)
    };
    (sx * sy > 1).then_some((sx, sy))
}

/// Is grid point (i, j) on the discovery subgrid of strides (sx, sy)? Centred: i is sx/2
/// modulo sx, j is sy/2 modulo sy (a stride never exceeds its axis, so every axis has a
/// line of the subgrid).
pub fn is_discovery(i: usize, j: usize, (sx, sy): (usize, usize)) -> bool {
    i % sx == sx / 2 && j % sy == sy / 2
}
