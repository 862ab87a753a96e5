//! The figures of a `basins.parquet`: for a grid, the basin map (the grid as a raster
//! coloured by attractor id); for a sampled sweep, `samples` (the samples projected onto
//! their initial α and ξ, coloured by attractor id). A sweep over several Mach numbers
//! gets one figure per Mach number (`basins_M0.3228`, `samples_M0.3228`), the Mach number
//! of each row read from `runs.parquet` through its `run_id`. Tables are read a batch at a
//! time: a map costs a byte pair per cell, a projection at most [`MAX_SAMPLE_POINTS`]
//! points per Mach number (the first ones: a prefix of a quasi-random sequence is itself
//! evenly spread).

use std::collections::BTreeMap;
use std::path::Path;

use arrow_array::{Array, Float64Array, StringArray, UInt64Array};

use super::plot::{Figure, Raster, color, scatter};
use crate::error::Error;
use crate::output::names;
use crate::output::read::{ReadTable, column, for_each_batch};

/// Samples drawn per Mach number in a `samples` figure, at most.
pub const MAX_SAMPLE_POINTS: usize = 50_000;

/// The figures of the basins table at `path` (stem, figure). `run_ids` and `machs` are the
/// runs table's columns; `samples`: the sweep is a sampled one.
pub fn figures(
    path: &Path,
    name: &str,
    run_ids: &[Option<u64>],
    machs: &[f64],
    samples: bool,
) -> Result<Vec<(String, Figure)>, Error> {
    let mut mach_of = vec![f64::NAN; run_ids.iter().flatten().max().map_or(0, |m| *m as usize + 1)];
    let mut distinct: Vec<f64> = Vec::new();
    for (id, m) in run_ids.iter().zip(machs) {
        if let Some(id) = id {
            mach_of[*id as usize] = *m;
        }
        if !distinct.iter().any(|d| d.to_bits() == m.to_bits()) {
            distinct.push(*m);
        }
    }
    let (stem, per_mach) =
        if samples { (names::FIG_SAMPLES, names::FIG_SAMPLES_AT) } else { (names::FIG_BASINS, names::FIG_BASINS_AT) };
    let one = distinct.len() <= 1;
    let mut out = Vec::new();
    for m in &distinct {
        let only = (!one).then_some((mach_of.as_slice(), *m));
        let fig = if samples { sample_projection(path, name, *m, only)? } else { basin_map(path, name, *m, only)? };
        out.push((if one { stem.to_string() } else { format!("{per_mach}{m}") }, fig));
    }
    Ok(out)
}

/// The legend key of a row: its attractor id and type (or the type alone, without an id).
fn key(id: &UInt64Array, ty: &StringArray, r: usize) -> String {
    if id.is_null(r) { ty.value(r).to_string() } else { format!("attractor {}: {}", id.value(r), ty.value(r)) }
}

/// Does row `r` (run `run_id`) belong to the figure of `only` = (Mach of each run id, Mach)?
fn wanted(only: Option<(&[f64], f64)>, run_id: u64) -> bool {
    only.is_none_or(|(of, m)| of.get(run_id as usize).is_some_and(|x| x.to_bits() == m.to_bits()))
}

/// The samples of Mach number `mach` at their initial α and ξ, one colour per attractor.
fn sample_projection(path: &Path, name: &str, mach: f64, only: Option<(&[f64], f64)>) -> Result<Figure, Error> {
    let bad = |e: String| Error::Input(format!("{}: {e}", path.display()));
    let mut groups: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut kept = 0usize;
    for_each_batch(path, &["run_id", "alpha0", "xi0", "attractor_id", "attractor_type"], |b| {
        let run = column::<UInt64Array>(b, "run_id")?;
        let (a, x) = (column::<Float64Array>(b, "alpha0")?, column::<Float64Array>(b, "xi0")?);
        let (id, ty) = (column::<UInt64Array>(b, "attractor_id")?, column::<StringArray>(b, "attractor_type")?);
        for r in 0..b.num_rows() {
            if kept < MAX_SAMPLE_POINTS && wanted(only, run.value(r)) && !a.is_null(r) && !x.is_null(r) {
                groups.entry(key(id, ty, r)).or_default().push((a.value(r), x.value(r)));
                kept += 1;
            }
        }
        Ok(())
    })
    .map_err(bad)?;
    Ok(Figure {
        title: format!("{name}: samples by attractor at M = {mach} (initial alpha and xi)"),
        x_label: "alpha0".into(),
        y_label: "xi0".into(),
        series: scatter(groups),
        ..Figure::default()
    })
}

/// The basin map of a basins table as a raster (the rows of Mach number `mach` only, when
/// `only` is given).
fn basin_map(path: &Path, name: &str, mach: f64, only: Option<(&[f64], f64)>) -> Result<Figure, Error> {
    let (raster, x_label, y_label) = grid_raster(path, only, false)?;
    Ok(Figure { title: format!("{name}: basins of attraction at M = {mach}"), x_label, y_label, raster, ..Figure::default() })
}

/// A grid table (`i, j, X, Y, …, run_id, attractor_id, attractor_type`: a basins or a map
/// table) as a raster, with the names of its axes: one cell per grid point, coloured by
/// attractor, or by attractor type alone when `by_type` (a map, whose every point is an
/// attractor of its own) (the rows of `only` = (Mach of each run id, Mach) when given). The
/// table is read a batch at a time (grid indices, axis values, ids), so a 1000 × 1000 grid
/// costs one byte pair per cell, not its table.
pub(super) fn grid_raster(
    path: &Path,
    only: Option<(&[f64], f64)>,
    by_type: bool,
) -> Result<(Option<Raster>, String, String), Error> {
    let bad = |e: String| Error::Input(format!("{}: {e}", path.display()));
    // The axis names are the third and fourth columns (`i, j, AXIS_X, AXIS_Y, ...`).
    let schema = ReadTable::schema_of(path).map_err(Error::Input)?;
    if schema.fields().len() < 4 {
        return Err(bad("not a basins table (fewer than 4 columns)".into()));
    }
    let (xn, yn) = (schema.field(2).name().clone(), schema.field(3).name().clone());
    let mut cells: Vec<(u32, u32, Option<u16>)> = Vec::new();
    let (mut nx, mut ny) = (0usize, 0usize);
    let (mut x, mut y) = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
    let mut keys: Vec<String> = Vec::new();
    for_each_batch(path, &["i", "j", &xn, &yn, "attractor_id", "attractor_type", "run_id"], |b| {
        let (i, j) = (column::<UInt64Array>(b, "i")?, column::<UInt64Array>(b, "j")?);
        let run = column::<UInt64Array>(b, "run_id")?;
        let (xv, yv) = (column::<Float64Array>(b, &xn)?, column::<Float64Array>(b, &yn)?);
        let (id, ty) = (column::<UInt64Array>(b, "attractor_id")?, column::<StringArray>(b, "attractor_type")?);
        for r in 0..b.num_rows() {
            if !wanted(only, run.value(r)) {
                continue;
            }
            let key = if by_type { ty.value(r).to_string() } else { key(id, ty, r) };
            let k = match keys.iter().position(|q| *q == key) {
                Some(k) => k,
                None if keys.len() < u16::MAX as usize => {
                    keys.push(key);
                    keys.len() - 1
                }
                None => return Err("more than 65535 attractors".into()),
            };
            let (ci, cj) = (i.value(r) as usize, j.value(r) as usize);
            if ci > 1 << 20 || cj > 1 << 20 {
                return Err(format!("grid index ({ci}, {cj}) is not a basin grid's"));
            }
            nx = nx.max(ci + 1);
            ny = ny.max(cj + 1);
            x = (x.0.min(xv.value(r)), x.1.max(xv.value(r)));
            y = (y.0.min(yv.value(r)), y.1.max(yv.value(r)));
            cells.push((ci as u32, cj as u32, Some(k as u16)));
        }
        Ok(())
    })
    .map_err(Error::Input)?;
    let mut grid = vec![None; nx * ny];
    for (i, j, k) in cells {
        grid[j as usize * nx + i as usize] = k;
    }
    // Legend order: attractor keys sorted, as the scatter legends are.
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|a, b| keys[*a].cmp(&keys[*b]));
    let mut rank = vec![0u16; keys.len()];
    for (r, k) in order.iter().enumerate() {
        rank[*k] = r as u16;
    }
    let grid = grid.into_iter().map(|c| c.map(|k: u16| rank[k as usize])).collect();
    let legend = order.iter().enumerate().map(|(r, k)| (keys[*k].clone(), color(r))).collect();
    Ok(((nx > 0).then_some(Raster { nx, ny, x, y, cells: grid, legend }), xn, yn))
}
