//! The figure of a two-parameter map: the plane as a raster coloured by attractor type
//! (read from `map.parquet` as a basin map is, [`super::basins::grid_raster`]; the ids
//! differ at every point of a map, the types are what the plane shows), with the Hopf
//! curve of `hopf_curve.parquet` drawn over it, where the fixed point loses stability.

use std::path::Path;

use super::basins::grid_raster;
use super::plot::{Figure, Series};
use crate::error::Error;
use crate::output::read::ReadTable;

/// The map figure of the folder `out`.
pub fn figure(out: &Path, name: &str) -> Result<Figure, Error> {
    let (raster, x_label, y_label) = grid_raster(&out.join("map.parquet"), None, true)?;
    let mut series = Vec::new();
    let curve = out.join("hopf_curve.parquet");
    if curve.exists() {
        let t = ReadTable::open(&curve).map_err(Error::Input)?;
        let bad = |e: String| Error::Input(format!("{}: {e}", curve.display()));
        let (value, mach) = (t.f64("value").map_err(bad)?, t.f64("mach_hopf").map_err(bad)?);
        // Mach on whichever axis the map has it.
        let points: Vec<(f64, f64)> = value
            .iter()
            .zip(&mach)
            .filter(|(_, m)| m.is_finite()) // null: no crossing in Table 1's range
            .map(|(v, m)| if x_label == "mach" { (*m, *v) } else { (*v, *m) })
            .collect();
        series.push(Series {
            label: "Hopf curve (fixed point loses stability)".into(),
            points,
            color: plotters::style::RGBColor(0, 0, 0),
            scatter: false,
            dashed: false,
        });
    }
    Ok(Figure { title: format!("{name}: attractor type over the plane"), x_label, y_label, raster, series, ..Figure::default() })
}
