//! Basin entropy S_b and boundary basin entropy S_bb (Daza, Wagemakers, Georgeot,
//! Guéry-Odelin & Sanjuán, "Basin entropy: a new tool to analyze uncertainty in dynamical
//! systems", Sci. Rep. 6, 31416 (2016)).
//!
//! The grid is tiled by non-overlapping boxes of ε × ε cells from cell (0, 0); cells left
//! over at the top and right edges (when ε does not divide nx or ny) belong to no box.
//! In box i, with p_ij the share of its cells of label j, the Gibbs entropy is
//! S_i = −Σ_j p_ij ln p_ij (natural logarithm, as in the paper). Then
//!
//! - S_b = (1/N) Σ_i S_i over all N boxes: 0 inside one basin, growing with the share of
//!   the window that is uncertain;
//! - S_bb = (1/N_b) Σ_i S_i over the N_b boxes holding more than one label (the boundary
//!   boxes): how mixed the boundary is, whatever its length.
//!
//! S_bb > ln 2 is the paper's sufficient condition for a fractal boundary (the "ln 2
//! criterion"): a smooth boundary between two basins crosses each box nearly straight and
//! gives S_bb ≤ ln 2, the entropy of a box split in halves. It is sufficient, not
//! necessary: a fractal boundary can have S_bb below ln 2.

use super::LabelGrid;

/// S_b and S_bb of a grid for one box size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasinEntropy {
    /// ε: the side of a box in cells.
    pub box_cells: usize,
    /// N: the boxes that fit in the grid, ⌊nx/ε⌋ · ⌊ny/ε⌋.
    pub boxes: usize,
    /// N_b: boxes holding more than one label.
    pub boundary_boxes: usize,
    /// S_b (None when no box fits: the grid is smaller than ε along an axis).
    pub basin_entropy: Option<f64>,
    /// S_bb (None without boundary boxes).
    pub boundary_basin_entropy: Option<f64>,
}

impl BasinEntropy {
    /// S_bb > ln 2: the sufficient criterion for a fractal boundary.
    pub fn fractal_by_log2(&self) -> bool {
        self.boundary_basin_entropy.is_some_and(|s| s > std::f64::consts::LN_2)
    }
}

/// −Σ p ln p over the labels of one box, from its labels (reordered in place).
fn gibbs_entropy(labels: &mut [u32]) -> f64 {
    labels.sort_unstable();
    let n = labels.len() as f64;
    let mut s = 0.0;
    for run in labels.chunk_by(|a, b| a == b) {
        let p = run.len() as f64 / n;
        s -= p * crate::math::ln(p);
    }
    // A box of one label gives −1 · ln 1 = −0.0; report it as 0.
    s.max(0.0)
}

/// S_b and S_bb of `grid` with boxes of `box_cells` × `box_cells` cells. Panics for
/// `box_cells` = 0.
pub fn basin_entropy(grid: &LabelGrid, box_cells: usize) -> BasinEntropy {
    assert!(box_cells > 0, "a box holds at least one cell");
    let e = box_cells;
    let (bx, by) = (grid.nx() / e, grid.ny() / e);
    let (mut total, mut on_boundary, mut boundary_boxes) = (0.0, 0.0, 0usize);
    let mut scratch = Vec::with_capacity(e * e);
    for b in 0..by {
        for a in 0..bx {
            scratch.clear();
            for j in b * e..(b + 1) * e {
                scratch.extend((a * e..(a + 1) * e).map(|i| grid.at(i, j)));
            }
            let mixed = scratch.iter().any(|l| *l != scratch[0]);
            if mixed {
                let s = gibbs_entropy(&mut scratch);
                total += s;
                on_boundary += s;
                boundary_boxes += 1;
            }
        }
    }
    let boxes = bx * by;
    BasinEntropy {
        box_cells,
        boxes,
        boundary_boxes,
        basin_entropy: (boxes > 0).then(|| total / boxes as f64),
        boundary_basin_entropy: (boundary_boxes > 0).then(|| on_boundary / boundary_boxes as f64),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::LN_2;

    #[test]
    fn one_basin_has_zero_entropy() {
        let e = basin_entropy(&LabelGrid::new(20, 15, vec![3; 300]), 5);
        assert_eq!((e.boxes, e.boundary_boxes), (12, 0));
        assert_eq!(e.basin_entropy, Some(0.0));
        assert_eq!(e.boundary_basin_entropy, None);
        assert!(!e.fractal_by_log2());
    }

    #[test]
    fn boxes_split_in_halves_have_entropy_ln_2() {
        // Labels alternate by column: every 2 x 2 box holds two cells of each.
        let e = basin_entropy(&LabelGrid::from_fn(8, 6, |i, _| (i % 2) as u32), 2);
        assert_eq!((e.boxes, e.boundary_boxes), (12, 12));
        assert!((e.basin_entropy.unwrap() - LN_2).abs() < 1e-15 && (e.boundary_basin_entropy.unwrap() - LN_2).abs() < 1e-15);
        assert!(!e.fractal_by_log2(), "ln 2 itself is not above ln 2");
        // Three labels in turn, boxes of 3: each box holds a third of each, ln 3 > ln 2.
        let e = basin_entropy(&LabelGrid::from_fn(9, 9, |i, _| (i % 3) as u32), 3);
        assert!((e.boundary_basin_entropy.unwrap() - 3f64.ln()).abs() < 1e-15, "{e:?}");
        assert!(e.fractal_by_log2());
    }

    #[test]
    fn a_straight_boundary_by_hand() {
        // 20 x 20 cells, label 1 from column 7 on; boxes of 5: 16 boxes, the 4 boxes of
        // columns 5–9 hold 2 columns of label 0 and 3 of label 1:
        // S = −(0.4 ln 0.4 + 0.6 ln 0.6) in each, so S_bb = S and S_b = S / 4.
        let e = basin_entropy(&LabelGrid::from_fn(20, 20, |i, _| (i >= 7) as u32), 5);
        let s = -(0.4f64 * 0.4f64.ln() + 0.6 * 0.6f64.ln());
        assert_eq!((e.boxes, e.boundary_boxes), (16, 4));
        assert!((e.boundary_basin_entropy.unwrap() - s).abs() < 1e-15 && (e.basin_entropy.unwrap() - s / 4.0).abs() < 1e-15);
        assert!(!e.fractal_by_log2());
    }

    #[test]
    fn cells_beyond_the_last_whole_box_are_left_out() {
        // 12 x 7 cells with boxes of 5: 2 x 1 boxes; the odd label sits at (11, 6), outside.
        let e = basin_entropy(&LabelGrid::from_fn(12, 7, |i, j| (i == 11 && j == 6) as u32), 5);
        assert_eq!((e.boxes, e.boundary_boxes, e.basin_entropy), (2, 0, Some(0.0)));
        // A grid narrower than a box has no box and no entropy.
        let e = basin_entropy(&LabelGrid::from_fn(4, 30, |i, _| i as u32), 5);
        assert_eq!((e.boxes, e.basin_entropy, e.boundary_basin_entropy), (0, None, None));
    }
}
