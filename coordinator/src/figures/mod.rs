//! The figures of a sweep folder, drawn from its Parquet tables (so `lbsweep plot OUTDIR`
//! redraws them without recomputing): the bifurcation diagram (Mach vs α maxima, coloured
//! by attractor type), the basin maps and sample projections ([`basins`]), the plane of a
//! two-parameter map with its Hopf curve ([`map`]), the continued periodic orbits of an
//! `[orbits]` sweep ([`orbits`]),
//! the Poincaré map
//! (α against ξ at the section), and for runs with a recorded trajectory the x9–x10
//! phase plot with the discontinuity lines and the α time history.

use std::collections::BTreeMap;
use std::path::Path;

use lbsweep::model::table1::Table1Row;
use lbsweep::sweep::filename::escape_label;

use crate::error::Error;
use crate::output::folder::{self, OutputFolder};
use crate::output::names;
use crate::output::read::ReadTable;
use plot::{Figure, PALETTE, Series, scatter};

fn open(out: &Path, name: &str) -> Result<Option<ReadTable>, Error> {
    open_columns(out, name, None)
}

fn open_columns(out: &Path, name: &str, columns: Option<&[&str]>) -> Result<Option<ReadTable>, Error> {
    let p = out.join(format!("{name}.parquet"));
    if p.exists() { ReadTable::open_columns(&p, columns).map(Some).map_err(Error::Input) } else { Ok(None) }
}

/// A table that is not what lbsweep writes is the user's input problem (exit 2).
fn bad(e: String) -> Error {
    Error::Input(e)
}

/// (x, y) points of one series.
type Points = Vec<(f64, f64)>;

/// Saves `figure` as `stem`.png and .svg in `folder` (both recorded in the manifest
/// first) and adds `stem` to the figures `drawn`.
fn save(folder: &OutputFolder, drawn: &mut Vec<String>, stem: String, figure: Figure) -> Result<(), Error> {
    folder.claim(&format!("{stem}.png"))?;
    folder.claim(&format!("{stem}.svg"))?;
    figure.save(&folder.path.join(&stem)).map_err(Error::Internal)?;
    drawn.push(stem);
    Ok(())
}

/// The refusal for a folder without the table its figures are drawn from: for the
/// folder of an unfinished sweep (a journal, no tables yet: interrupted, or still
/// running), the table its kind needs and how far its journal got (issue 32: an
/// interrupted `[orbits]` sweep was asked for `runs.parquet`).
fn no_tables(out: &Path) -> Error {
    let Some(p) = folder::progress(out) else {
        return Error::Input(format!("{} has no runs.parquet or orbits.parquet: not a sweep output folder", out.display()));
    };
    let what = match p.orbits {
        Some(true) => "has no orbits.parquet: the [orbits] sweep there",
        Some(false) => "has no runs.parquet: the sweep there",
        None => "has no tables (runs.parquet, or orbits.parquet for an [orbits] sweep): the sweep there",
    };
    let of = p.total.map(|t| format!(" of {t}")).unwrap_or_default();
    Error::Input(format!(
        "{} {what} has not written its tables (its journal holds {}{of} tasks); run the same sweep again to finish it, \
         which writes the tables and draws the figures",
        out.display(),
        p.done
    ))
}

/// Draws every figure the folder's tables allow; returns the file stems written.
pub fn draw_all(folder: &OutputFolder) -> Result<Vec<String>, Error> {
    let out: &Path = &folder.path;
    if let Some(t) = open_columns(out, "orbits", Some(&["branch_id"]))? {
        let name = t.meta("sweep_name").unwrap_or("orbits").to_string();
        let mut drawn = Vec::new();
        if let Some(f) = orbits::figure(out, &name)? {
            save(folder, &mut drawn, names::FIG_ORBITS.into(), f)?;
        }
        return Ok(drawn);
    }
    let runs =
        open_columns(out, names::RUNS, Some(&["run_id", "attractor_type", "label", "mach"]))?.ok_or_else(|| no_tables(out))?;
    let name = runs.meta("sweep_name").unwrap_or("sweep").to_string();
    let run_ids = runs.u64("run_id").map_err(bad)?;
    let types = runs.str("attractor_type").map_err(bad)?;
    let labels = runs.str("label").map_err(bad)?;
    let machs = runs.f64("mach").map_err(bad)?;
    // Row of each run id (a sweep's maxima are many times its runs).
    let row: std::collections::HashMap<u64, usize> = run_ids.iter().enumerate().filter_map(|(i, r)| r.map(|r| (r, i))).collect();
    let type_of = |id: u64| row.get(&id).map(|i| types[*i].clone()).unwrap_or_default();
    let label_of = |id: u64| {
        row.get(&id).map(|&i| if labels[i].is_empty() { format!("run {id}") } else { labels[i].clone() }).unwrap_or_default()
    };
    let mut drawn = Vec::new();
    let kind = runs.meta("sweep_kind").unwrap_or_default().to_string();
    let axis = branches::Axis::of(runs.meta("sweep_axis").unwrap_or("mach"));

    if kind == "bifurcation"
        && let Some(m) = open(out, "maxima")?
    {
        let (ids, mach, al) = (m.u64("run_id").map_err(bad)?, m.f64(axis.column).map_err(bad)?, m.f64("alpha_deg").map_err(bad)?);
        let mut g: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        for i in 0..ids.len() {
            g.entry(type_of(ids[i].unwrap_or(0))).or_default().push((mach[i], al[i]));
        }
        let figure = Figure {
            title: format!("{name}: bifurcation diagram (local maxima of alpha after the transient)"),
            x_label: axis.label.clone(),
            y_label: "alpha max (deg)".into(),
            series: scatter(g),
            ..Figure::default()
        };
        save(folder, &mut drawn, names::FIG_BIFURCATION.into(), figure)?;
    }

    let basins = out.join("basins.parquet");
    if basins.exists() {
        for (stem, figure) in basins::figures(&basins, &name, &run_ids, &machs, kind == "samples")? {
            save(folder, &mut drawn, stem, figure)?;
        }
    }

    if kind == "map" {
        save(folder, &mut drawn, names::FIG_MAP.into(), map::figure(out, &name)?)?;
    } else {
        for (stem, figure) in branches::figures(out, &name, kind == "bifurcation", &axis)? {
            save(folder, &mut drawn, stem, figure)?;
        }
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
            let figure = Figure {
                title: format!("{name}: Poincare section points"),
                x_label: "alpha (deg)".into(),
                y_label: "xi".into(),
                series: scatter(g),
                ..Figure::default()
            };
            save(folder, &mut drawn, names::FIG_POINCARE.into(), figure)?;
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
            let cn1 = Table1Row::at_mach(mach).map(|r| r.c_n1).map_err(|e| Error::Input(e.to_string()))?;
            // Distinct labels give distinct files (an injective escape; labels that no
            // file name can hold are refused when the sweep file is read).
            // (Only list runs keep trajectories, and every list run has a label.)
            let own = run_ids.iter().position(|r| *r == Some(id)).map(|i| labels[i].clone()).filter(|l| !l.is_empty());
            let stem = escape_label(&own.unwrap_or_else(|| format!("run{id}")));
            let phase_plot = Figure {
                title: format!("{label}: x9-x10 phase plane, M = {mach}"),
                x_label: "x9 = C'_N".into(),
                y_label: "x10 = f'".into(),
                series: vec![Series { label: type_of(id), points: phase, color: PALETTE[0], scatter: false, dashed: false }],
                vlines: vec![(-cn1, "x9 = -C_N1".into()), (cn1, "x9 = +C_N1".into())],
                hlines: vec![(0.7, "x10 = 0.7".into())],
                raster: None,
                bands: Vec::new(),
            };
            save(folder, &mut drawn, format!("{}{stem}", names::FIG_PHASE), phase_plot)?;
            let history = Figure {
                title: format!("{label}: pitch angle, M = {mach}"),
                x_label: "s (semichords)".into(),
                y_label: "alpha (deg)".into(),
                series: vec![Series { label: "alpha".into(), points: hist, color: PALETTE[0], scatter: false, dashed: false }],
                ..Figure::default()
            };
            save(folder, &mut drawn, format!("{}{stem}", names::FIG_ALPHA), history)?;
        }
    }
    Ok(drawn)
}

pub mod basins;
pub mod branches;
pub mod map;
pub mod orbits;
pub mod plot;
