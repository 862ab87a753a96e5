//! The uncertainty exponent α of a basin map (Grebogi, McDonald, Ott & Yorke, Phys.
//! Lett. A 99, 415 (1983); McDonald, Grebogi, Ott & Yorke, Physica D 17, 125 (1985)).
//!
//! An initial condition is ε-uncertain when a perturbation of size ε can change its
//! outcome. The fraction f(ε) of uncertain initial conditions scales as ε^α with
//! α = d − D, d the dimension of the window (2 here) and D the box dimension of the basin
//! boundary: α = 1 for a smooth boundary, α < 1 for a fractal one, α → 0 for riddled
//! basins (any perturbation may change the outcome).
//!
//! **Estimator (pairs of cells).** At separation ε = k cells, a cell is uncertain along x
//! when its pair with the cell k to its left or the cell k to its right (those inside the
//! grid) has different labels — the perturbation x ± ε of McDonald et al. — and likewise
//! along y. f_x(k) and f_y(k) are the uncertain cells' share of all cells, and f(k) =
//! (f_x + f_y)/2, the share for a perturbation along an axis drawn at random. For a
//! straight boundary away from the grid's edges f_x(k) = 2k / nx exactly (no bias from
//! pairs that leave the grid). k runs over 1, 2, 4, … up to [`default_max_separation`]
//! (a sixteenth of the shorter side, so ε stays small beside the window), α is the
//! least-squares slope of ln f against ln k over the separations where f > 0, and its
//! standard error is the slope's, from the residuals. α is reported along each axis too:
//! an anisotropic boundary (the graph of a rough function of x is rough along x and
//! crossed once along y) shows it. Attractors.jl's `uncertainty_exponent` counts
//! ε-boxes holding more than one label instead; on a smooth boundary both give 1.

use super::LabelGrid;

/// One separation of the uncertainty curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation {
    /// k, in cells.
    pub cells: usize,
    /// Cells uncertain along x, along y at this separation.
    pub uncertain_x: usize,
    pub uncertain_y: usize,
    /// f_x, f_y and f = (f_x + f_y) / 2.
    pub fraction_x: f64,
    pub fraction_y: f64,
    pub fraction: f64,
}

/// A power law f ∝ k^exponent fitted in log–log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    pub exponent: f64,
    /// The standard error of the slope (0 when the points lie on a line).
    pub std_error: f64,
    /// Separations the fit used (those with f > 0).
    pub points: usize,
}

/// The uncertainty curve of a grid and its exponents.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    pub curve: Vec<Separation>,
    /// α from f, f_x and f_y (None: fewer than 3 separations with f > 0 — no boundary, or
    /// a grid too small for three separations).
    pub alpha: Option<PowerLaw>,
    pub alpha_x: Option<PowerLaw>,
    pub alpha_y: Option<PowerLaw>,
}

/// The largest separation used by default: a sixteenth of the shorter side (at least 1).
/// Grids of 64 cells a side or more give the three separations (1, 2, 4) a fit needs;
/// larger ε reach the scale of the basins' own features, where f saturates (on the
/// Weierstrass graphs of the tests the local slope already falls by 0.05–0.1 between
/// ε = 1/32 and 1/16 of the window).
pub fn default_max_separation(grid: &LabelGrid) -> usize {
    (grid.nx().min(grid.ny()) / 16).max(1)
}

/// Cells whose pair with the cell `k` away along x (`along_x`) or y differs, on either side.
fn uncertain_cells(grid: &LabelGrid, k: usize, along_x: bool) -> usize {
    let (nx, ny) = (grid.nx(), grid.ny());
    let mut n = 0;
    for j in 0..ny {
        for i in 0..nx {
            let l = grid.at(i, j);
            let differs = if along_x {
                (i >= k && grid.at(i - k, j) != l) || (i + k < nx && grid.at(i + k, j) != l)
            } else {
                (j >= k && grid.at(i, j - k) != l) || (j + k < ny && grid.at(i, j + k) != l)
            };
            n += differs as usize;
        }
    }
    n
}

/// Least-squares slope of ln f against ln k over the points with f > 0; None below 3.
pub fn fit_power_law(points: &[(usize, f64)]) -> Option<PowerLaw> {
    let xy: Vec<(f64, f64)> =
        points.iter().filter(|(_, f)| *f > 0.0).map(|(k, f)| (crate::math::ln(*k as f64), crate::math::ln(*f))).collect();
    let n = xy.len();
    if n < 3 {
        return None;
    }
    let (mx, my) = (xy.iter().map(|p| p.0).sum::<f64>() / n as f64, xy.iter().map(|p| p.1).sum::<f64>() / n as f64);
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let ssr: f64 = xy.iter().map(|p| (p.1 - my - slope * (p.0 - mx)).powi(2)).sum();
    Some(PowerLaw { exponent: slope, std_error: (ssr / (n - 2) as f64 / sxx).sqrt(), points: n })
}

/// The uncertainty curve at separations 1, 2, 4, … ≤ `max_separation` cells, and α.
pub fn uncertainty_exponent(grid: &LabelGrid, max_separation: usize) -> Uncertainty {
    let cells = grid.cells() as f64;
    let mut curve = Vec::new();
    let mut k = 1;
    while k <= max_separation {
        let (ux, uy) = (uncertain_cells(grid, k, true), uncertain_cells(grid, k, false));
        let (fx, fy) = (ux as f64 / cells, uy as f64 / cells);
        curve.push(Separation {
            cells: k,
            uncertain_x: ux,
            uncertain_y: uy,
            fraction_x: fx,
            fraction_y: fy,
            fraction: 0.5 * (fx + fy),
        });
        k *= 2;
    }
    let fit = |f: &dyn Fn(&Separation) -> f64| fit_power_law(&curve.iter().map(|s| (s.cells, f(s))).collect::<Vec<_>>());
    let (alpha, alpha_x, alpha_y) = (fit(&|s| s.fraction), fit(&|s| s.fraction_x), fit(&|s| s.fraction_y));
    Uncertainty { curve, alpha, alpha_x, alpha_y }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn alpha(g: &LabelGrid) -> Uncertainty {
        uncertainty_exponent(g, default_max_separation(g))
    }

    #[test]
    fn a_straight_boundary_has_exponent_one() {
        // Vertical: f_x(k) = 2k/nx exactly, nothing along y.
        let g = LabelGrid::from_fn(256, 128, |i, _| (i >= 100) as u32);
        let u = alpha(&g);
        assert_eq!(u.curve.iter().map(|s| s.cells).collect::<Vec<_>>(), vec![1, 2, 4, 8]);
        for s in &u.curve {
            assert_eq!((s.uncertain_x, s.uncertain_y), (2 * s.cells * 128, 0));
        }
        let a = u.alpha.unwrap();
        assert!((a.exponent - 1.0).abs() < 1e-12 && a.std_error < 1e-12 && a.points == 4, "{a:?}");
        assert!(u.alpha_y.is_none(), "no boundary crossed along y");
        // Oblique: y = 0.3 x + 40 on a 200 x 200 grid.
        let g = LabelGrid::from_fn(200, 200, |i, j| (j as f64 > 0.3 * i as f64 + 40.0) as u32);
        let a = alpha(&g).alpha.unwrap();
        assert!((a.exponent - 1.0).abs() < 0.05, "{a:?}");
    }

    #[test]
    fn a_curved_smooth_boundary_has_exponent_near_one() {
        // A disc of radius 60 cells in a 200 x 200 grid, and an ellipse off centre (the
        // issue asks for 0.1; measured within 2e-4: every row and column crosses a convex
        // boundary twice, each crossing making 2k cells uncertain).
        let disc = LabelGrid::from_fn(200, 200, |i, j| ((i as f64 - 100.0).hypot(j as f64 - 95.0) < 60.0) as u32);
        let ellipse = LabelGrid::from_fn(240, 160, |i, j| {
            let (x, y) = ((i as f64 - 110.0) / 80.0, (j as f64 - 70.0) / 45.0);
            (x * x + y * y < 1.0) as u32
        });
        for g in [disc, ellipse] {
            let u = alpha(&g);
            for a in [u.alpha, u.alpha_x, u.alpha_y] {
                let a = a.unwrap();
                assert!((a.exponent - 1.0).abs() < 0.01, "{a:?}");
            }
        }
    }

    #[test]
    fn one_basin_has_no_exponent() {
        let u = alpha(&LabelGrid::new(64, 64, vec![1; 64 * 64]));
        assert_eq!(u.curve.len(), 3, "separations 1, 2, 4");
        assert!(u.curve.iter().all(|s| s.fraction == 0.0));
        assert!(u.alpha.is_none() && u.alpha_x.is_none() && u.alpha_y.is_none());
        // A boundary but too small a grid for three separations.
        let g = LabelGrid::from_fn(40, 40, |i, _| (i >= 20) as u32);
        assert_eq!(default_max_separation(&g), 2);
        assert!(alpha(&g).alpha.is_none());
    }

    /// W(x) = Σ_{n=0}^{N} aⁿ cos(2π bⁿ x): its graph has box dimension D = 2 + ln a / ln b
    /// (Kaplan, Mallet-Paret & Yorke, Ergod. Th. Dynam. Sys. 4, 261 (1984)); W is Hölder
    /// with exponent H = −ln a / ln b and its increments over δ scale as δ^H.
    fn weierstrass(x: f64, a: f64, b: f64, terms: i32) -> f64 {
        (0..terms).map(|n| a.powi(n) * (2.0 * std::f64::consts::PI * b.powi(n) * x).cos()).sum()
    }

    #[test]
    fn the_graph_of_a_weierstrass_function_has_exponent_2_minus_its_dimension() {
        // Cells below / above the graph of W over one period, the window just holding the
        // graph. Along x a cell is uncertain when W varies over k cells by more than the
        // cell's distance to the graph: f_x ∝ k^H, α_x = 2 − D = H. Along y the graph is
        // crossed once per column: f_y ∝ k, α_y = 1; f mixes the two, so H < α < 1.
        // b = 2 with separations doubling samples W's log-periodic wobble at one phase, so
        // the fit sees a clean power law; nx = 600 (not a power of 2) keeps the grid from
        // aliasing the high terms away (cos(2π 2ⁿ i / 512) = 1 for n ≥ 9), and 24 terms
        // resolve W far below a cell (2^24 ≫ 600).
        // Tolerance 0.04: the estimate is biased low by the largest separations (ε up to
        // 1/16 of the window), where the graph's slowest wiggles saturate f; measured
        // α_x − H = −0.009 (H = 0.3) and −0.026 (H = 0.5); at H = 0.7 it reaches −0.048,
        // so rougher graphs are the ones this test holds to the known value.
        for h in [0.3, 0.5] {
            let (a, b) = (2f64.powf(-h), 2.0);
            let (nx, ny) = (600, 600);
            let w: Vec<f64> = (0..nx).map(|i| weierstrass(i as f64 / nx as f64, a, b, 24)).collect();
            let (lo, hi) = w.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |m, v| (m.0.min(*v), m.1.max(*v)));
            let g = LabelGrid::from_fn(nx, ny, |i, j| (lo + (hi - lo) * (j as f64 + 0.5) / ny as f64 > w[i]) as u32);
            let u = alpha(&g);
            let (ax, ay, al) = (u.alpha_x.unwrap(), u.alpha_y.unwrap(), u.alpha.unwrap());
            assert_eq!(ax.points, 6, "separations 1 … 32");
            assert!((ax.exponent - h).abs() < 0.04, "H = {h}: {ax:?}");
            assert!((ay.exponent - 1.0).abs() < 0.01, "H = {h}: {ay:?}");
            assert!(al.exponent > h + 0.05 && al.exponent < 0.9, "H = {h}: {al:?}");
        }
    }
}
