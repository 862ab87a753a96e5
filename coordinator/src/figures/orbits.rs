//! The figure of an `[orbits]` sweep, drawn from its tables: every branch's α at its
//! returns to the section against Mach (with the default section, the orbit's local
//! maxima of α, as the bifurcation diagram of a sweep draws them; joined in decreasing
//! order from orbit to orbit), solid where the orbit
//! is stable and dashed where it is not, the located bifurcations marked, over the
//! brute-force maxima of the sweep folders the seeds came from (grey). A seed folder whose
//! maxima cannot be read is named in a warning (issue 32: its points vanished in silence).

use std::collections::BTreeMap;
use std::path::Path;

use plotters::style::RGBColor;

use super::plot::{Figure, PALETTE, Series};
use crate::error::Error;
use crate::output::read::ReadTable;

/// The metadata key listing the seeds' sweep folders, one per line.
pub const SEED_FOLDERS: &str = "orbits_seed_folders";

fn bad(e: String) -> Error {
    Error::Input(e)
}

/// The brute-force maxima (Mach, α max in degrees) of the table `maxima` within `range`
/// of Mach; Err names the table and why it cannot be read.
fn brute_force(maxima: &Path, range: std::ops::RangeInclusive<f64>) -> Result<Vec<(f64, f64)>, String> {
    let why = |e: String| format!("{}: {e}", maxima.display());
    if !maxima.exists() {
        return Err(format!("{} does not exist", maxima.display()));
    }
    let mx = ReadTable::open_columns(maxima, Some(&["mach", "alpha_deg"]))?; // (its errors name the file)
    let (mach, alpha) = (mx.f64("mach").map_err(why)?, mx.f64("alpha_deg").map_err(why)?);
    Ok(mach.into_iter().zip(alpha).filter(|(m, _)| range.contains(m)).collect())
}

/// The orbits figure of the folder `out` (None without an orbits table).
pub fn figure(out: &Path, name: &str) -> Result<Option<Figure>, Error> {
    let p = out.join("orbits.parquet");
    if !p.exists() {
        return Ok(None);
    }
    let t = ReadTable::open_columns(&p, Some(&["branch_id", "returns", "mach", "stable", "section_alpha_deg"])).map_err(bad)?;
    let (ids, returns, mach) = (t.u64("branch_id").map_err(bad)?, t.u64("returns").map_err(bad)?, t.f64("mach").map_err(bad)?);
    let (stable, mut alphas) = (t.bool("stable").map_err(bad)?, t.list_f64("section_alpha_deg").map_err(bad)?);
    // Each orbit's returns in decreasing α: which return comes first changes along a
    // branch (the section slides past a switch), the order of the values rarely does.
    for a in &mut alphas {
        a.sort_by(|x, y| y.total_cmp(x));
    }
    let (m_lo, m_hi) = mach.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| (a.min(*m), b.max(*m)));
    let pad = 0.2 * (m_hi - m_lo).max(1e-4);
    let mut series = Vec::new();
    // Brute force first, under the branches.
    let folders: Vec<String> =
        t.meta(SEED_FOLDERS).unwrap_or_default().lines().filter(|l| !l.is_empty()).map(String::from).collect();
    for f in folders {
        match brute_force(&Path::new(&f).join("maxima.parquet"), m_lo - pad..=m_hi + pad) {
            Ok(points) => series.push(Series {
                label: format!("brute force ({f})"),
                points,
                color: RGBColor(190, 190, 190),
                scatter: true,
                dashed: false,
            }),
            // The figure is still worth drawing without them; the user is told why they are missing.
            Err(why) => eprintln!("warning: the orbits figure has no brute-force points from {f}: {why}"),
        }
    }
    // Per branch: one line per return, broken where the stability changes.
    let mut rows: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (i, id) in ids.iter().enumerate() {
        rows.entry(id.unwrap_or(0)).or_default().push(i);
    }
    for (b, idx) in &rows {
        let color = PALETTE[*b as usize % PALETTE.len()];
        let k = returns[idx[0]].unwrap_or(1);
        for want in [true, false] {
            let mut pts = Vec::new();
            for j in 0..k as usize {
                for (n, &i) in idx.iter().enumerate() {
                    // A point of the other stability ends the piece, shared by both
                    // pieces so the curve has no hole at a change of stability.
                    if stable[i] == want || (n > 0 && stable[idx[n - 1]] == want) {
                        pts.push((mach[i], alphas[i].get(j).copied().unwrap_or(f64::NAN)));
                    } else {
                        pts.push((f64::NAN, f64::NAN));
                    }
                }
                pts.push((f64::NAN, f64::NAN));
            }
            if pts.iter().any(|p| p.0.is_finite()) {
                let what = if want { "stable" } else { "unstable" };
                series.push(Series {
                    label: format!("branch {b} (period {k}) {what}"),
                    points: pts,
                    color,
                    scatter: false,
                    dashed: !want,
                });
            }
        }
    }
    let bp = out.join("bifurcations.parquet");
    if bp.exists() {
        let bt = ReadTable::open_columns(&bp, Some(&["kind", "mach", "x13"])).map_err(bad)?;
        let (kind, bm, ba) = (bt.str("kind").map_err(bad)?, bt.f64("mach").map_err(bad)?, bt.f64("x13").map_err(bad)?);
        let mut by: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        for i in 0..kind.len() {
            by.entry(kind[i].clone()).or_default().push((bm[i], ba[i].to_degrees()));
        }
        for (n, (kind, pts)) in by.into_iter().enumerate() {
            let color =
                [RGBColor(0, 0, 0), RGBColor(200, 0, 0), RGBColor(0, 120, 0), RGBColor(120, 0, 160), RGBColor(0, 0, 200)][n % 5];
            series.push(Series { label: kind.replace('_', " "), points: pts, color, scatter: true, dashed: false });
        }
    }
    Ok(Some(Figure {
        title: format!("{name}: periodic orbits continued in Mach (solid stable, dashed unstable)"),
        x_label: "Mach number".into(),
        y_label: "alpha at the section (deg)".into(),
        series,
        ..Figure::default()
    }))
}
