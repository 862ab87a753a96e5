//! The figures of a sweep folder, drawn from its Parquet tables (so `lbsweep plot OUTDIR`
//! redraws them without recomputing): the bifurcation diagram (Mach vs α maxima, coloured
//! by attractor type), the basin map (grid coloured by attractor id), the Poincaré map
//! (α against ξ at the section), and for runs with a recorded trajectory the x9–x10
//! phase plot with the discontinuity lines and the α time history.

use std::collections::BTreeMap;
use std::path::Path;

use lbsweep::model::table1::Table1Row;
use lbsweep::sweep::filename::escape_label;

use super::error::SweepError;
use crate::output::folder::OutputFolder;
use crate::output::read::ReadTable;
use crate::plot::{Figure, PALETTE, Raster, Series};

fn open(out: &Path, name: &str) -> Result<Option<ReadTable>, SweepError> {
    let p = out.join(format!("{name}.parquet"));
    if p.exists() { ReadTable::open(&p).map(Some).map_err(SweepError::Input) } else { Ok(None) }
}

/// A table that is not what lbsweep writes is the user's input problem (exit 2).
fn bad(e: String) -> SweepError {
    SweepError::Input(e)
}

/// (x, y) points of one series.
type Points = Vec<(f64, f64)>;

fn color(k: usize) -> plotters::style::RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// Groups points by a key, in key order, as coloured scatter series.
fn scatter(groups: BTreeMap<String, Vec<(f64, f64)>>) -> Vec<Series> {
    groups.into_iter().enumerate().map(|(k, (label, points))| Series { label, points, color: color(k), scatter: true }).collect()
}

/// The path stem of figure `stem` (its .png and .svg recorded in the manifest first).
fn claim(folder: &OutputFolder, stem: &str) -> Result<std::path::PathBuf, SweepError> {
    folder.claim(&format!("{stem}.png"))?;
    folder.claim(&format!("{stem}.svg"))?;
    Ok(folder.path.join(stem))
}

/// Draws every figure the folder's tables allow; returns the file stems written.
pub fn draw_all(folder: &OutputFolder) -> Result<Vec<String>, SweepError> {
    let out: &Path = &folder.path;
    let runs = open(out, "runs")?
        .ok_or_else(|| SweepError::Input(format!("{} has no runs.parquet: not a sweep output folder", out.display())))?;
    let name = runs.meta("sweep_name").unwrap_or("sweep").to_string();
    let run_ids = runs.u64("run_id").map_err(bad)?;
    let types = runs.str("attractor_type").map_err(bad)?;
    let labels = runs.str("label").map_err(bad)?;
    let machs = runs.f64("mach").map_err(bad)?;
    let type_of = |id: u64| run_ids.iter().position(|r| *r == Some(id)).map(|i| types[i].clone()).unwrap_or_default();
    let label_of = |id: u64| {
        run_ids
            .iter()
            .position(|r| *r == Some(id))
            .map(|i| if labels[i].is_empty() { format!("run {id}") } else { labels[i].clone() })
            .unwrap_or_default()
    };
    let mut drawn = Vec::new();

    if runs.meta("sweep_kind") == Some("bifurcation")
        && let Some(m) = open(out, "maxima")?
    {
        let (ids, mach, al) = (m.u64("run_id").map_err(bad)?, m.f64("mach").map_err(bad)?, m.f64("alpha_deg").map_err(bad)?);
        let mut g: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        for i in 0..ids.len() {
            g.entry(type_of(ids[i].unwrap_or(0))).or_default().push((mach[i], al[i]));
        }
        Figure {
            title: format!("{name}: bifurcation diagram (local maxima of alpha after the transient)"),
            x_label: "Mach number".into(),
            y_label: "alpha max (deg)".into(),
            series: scatter(g),
            ..Figure::default()
        }
        .save(&claim(folder, "bifurcation")?)
        .map_err(SweepError::Internal)?;
        drawn.push("bifurcation".into());
    }

    let basins = out.join("basins.parquet");
    if basins.exists() {
        let mach = machs.first().copied().unwrap_or(f64::NAN);
        basin_map(&basins, &name, mach)?.save(&claim(folder, "basins")?).map_err(SweepError::Internal)?;
        drawn.push("basins".into());
    }

    if let Some(p) = open(out, "poincare")? {
        let ids = p.u64("run_id").map_err(bad)?;
        let distinct: std::collections::BTreeSet<u64> = ids.iter().flatten().copied().collect();
        if !distinct.is_empty() && distinct.len() <= 16 {
            let (a, x) = (p.f64("x13").map_err(bad)?, p.f64("x15").map_err(bad)?);
            let mut g: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
            for i in 0..ids.len() {
                g.entry(label_of(ids[i].unwrap_or(0))).or_default().push((a[i].to_degrees(), x[i]));
            }
            Figure {
                title: format!("{name}: Poincare section points"),
                x_label: "alpha (deg)".into(),
                y_label: "xi".into(),
                series: scatter(g),
                ..Figure::default()
            }
            .save(&claim(folder, "poincare")?)
            .map_err(SweepError::Internal)?;
            drawn.push("poincare".into());
        }
    }

    if let Some(t) = open(out, "trajectories")? {
        let (ids, s, x9, x10, a) = (
            t.u64("run_id").map_err(bad)?,
            t.f64("s").map_err(bad)?,
            t.f64("x9").map_err(bad)?,
            t.f64("x10").map_err(bad)?,
            t.f64("x13").map_err(bad)?,
        );
        let mut per: BTreeMap<u64, (Points, Points)> = BTreeMap::new();
        for i in 0..ids.len() {
            let e = per.entry(ids[i].unwrap_or(0)).or_default();
            e.0.push((x9[i], x10[i]));
            e.1.push((s[i], a[i].to_degrees()));
        }
        for (id, (phase, hist)) in per {
            let label = label_of(id);
            let mach = run_ids.iter().position(|r| *r == Some(id)).map(|i| machs[i]).unwrap_or(f64::NAN);
            let cn1 = Table1Row::at_mach(mach).map(|r| r.c_n1).map_err(|e| SweepError::Input(e.to_string()))?;
            // Distinct labels give distinct files (an injective escape; labels that no
            // file name can hold are refused when the sweep file is read).
            // (Only list runs keep trajectories, and every list run has a label.)
            let own = run_ids.iter().position(|r| *r == Some(id)).map(|i| labels[i].clone()).filter(|l| !l.is_empty());
            let stem = escape_label(&own.unwrap_or_else(|| format!("run{id}")));
            Figure {
                title: format!("{label}: x9-x10 phase plane, M = {mach}"),
                x_label: "x9 = C'_N".into(),
                y_label: "x10 = f'".into(),
                series: vec![Series { label: type_of(id), points: phase, color: PALETTE[0], scatter: false }],
                vlines: vec![(-cn1, "x9 = -C_N1".into()), (cn1, "x9 = +C_N1".into())],
                hlines: vec![(0.7, "x10 = 0.7".into())],
                raster: None,
            }
            .save(&claim(folder, &format!("phase_{stem}"))?)
            .map_err(SweepError::Internal)?;
            Figure {
                title: format!("{label}: pitch angle, M = {mach}"),
                x_label: "s (semichords)".into(),
                y_label: "alpha (deg)".into(),
                series: vec![Series { label: "alpha".into(), points: hist, color: PALETTE[0], scatter: false }],
                ..Figure::default()
            }
            .save(&claim(folder, &format!("alpha_{stem}"))?)
            .map_err(SweepError::Internal)?;
            drawn.push(format!("phase_{stem}"));
            drawn.push(format!("alpha_{stem}"));
        }
    }
    Ok(drawn)
}

/// The basin map of a basins table as a raster: one cell per grid point, coloured by
/// attractor. The table is read a batch at a time (grid indices, axis values, ids), so a
/// 1000 × 1000 grid costs one byte pair per cell, not its table.
fn basin_map(path: &Path, name: &str, mach: f64) -> Result<Figure, SweepError> {
    use crate::output::read::{column, for_each_batch};
    use arrow_array::{Array, Float64Array, StringArray, UInt64Array};
    let bad = |e: String| SweepError::Input(format!("{}: {e}", path.display()));
    // The axis names are the third and fourth columns (`i, j, AXIS_X, AXIS_Y, ...`).
    let schema = crate::output::read::ReadTable::schema_of(path).map_err(SweepError::Input)?;
    if schema.fields().len() < 4 {
        return Err(bad("not a basins table (fewer than 4 columns)".into()));
    }
    let (xn, yn) = (schema.field(2).name().clone(), schema.field(3).name().clone());
    let mut cells: Vec<(u32, u32, Option<u16>)> = Vec::new();
    let (mut nx, mut ny) = (0usize, 0usize);
    let (mut x, mut y) = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
    let mut keys: Vec<String> = Vec::new();
    for_each_batch(path, &["i", "j", &xn, &yn, "attractor_id", "attractor_type"], |b| {
        let (i, j) = (column::<UInt64Array>(b, "i")?, column::<UInt64Array>(b, "j")?);
        let (xv, yv) = (column::<Float64Array>(b, &xn)?, column::<Float64Array>(b, &yn)?);
        let (id, ty) = (column::<UInt64Array>(b, "attractor_id")?, column::<StringArray>(b, "attractor_type")?);
        for r in 0..b.num_rows() {
            let key = if id.is_null(r) { ty.value(r).to_string() } else { format!("attractor {}: {}", id.value(r), ty.value(r)) };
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
    .map_err(SweepError::Input)?;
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
    Ok(Figure {
        title: format!("{name}: basins of attraction at M = {mach}"),
        x_label: xn,
        y_label: yn,
        raster: (nx > 0).then_some(Raster { nx, ny, x, y, cells: grid, legend }),
        ..Figure::default()
    })
}
