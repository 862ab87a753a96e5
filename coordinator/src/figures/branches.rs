//! The figures of attractors followed across Mach (`attractors.parquet`, issue 9 §3):
//! `branches`, the bifurcation diagram (α maxima against Mach, or against the parameter a
//! sweep varies instead, [`Axis`]) coloured by branch, and
//! `fractions_mach`, the basin fraction of each branch stacked against Mach. Both need
//! more than one Mach value; the diagram needs the `maxima` table.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

use super::plot::{Band, Figure, PALETTE, Series};
use crate::error::Error;
use crate::output::names;
use crate::output::read::{ReadTable, column, for_each_batch};

fn bad(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |e| Error::Input(format!("{}: {e}", path.display()))
}

/// Branch of each attractor id, and a label per branch (its attractor type where it
/// first appears, and the Mach range it spans).
struct Branches {
    of: HashMap<u64, u64>,
    label: BTreeMap<u64, String>,
    /// The representative run of every attractor (its first run).
    representatives: BTreeSet<u64>,
}

/// The axis a figure draws against: the column (`mach`, or the swept parameter's key) and
/// its label.
pub struct Axis<'a> {
    pub column: &'a str,
    pub label: String,
}

impl<'a> Axis<'a> {
    /// The axis of a sweep whose tables name it `column` (`sweep_axis` metadata).
    pub fn of(column: &'a str) -> Axis<'a> {
        let label = if column == "mach" { "Mach number".to_string() } else { column.to_string() };
        Axis { column, label }
    }

    /// Short name in legends ("M" for Mach).
    fn short(&self) -> &str {
        if self.column == "mach" { "M" } else { self.column }
    }
}

fn read_branches(out: &Path, axis: &Axis) -> Result<Option<Branches>, Error> {
    let path = out.join("attractors.parquet");
    if !path.exists() {
        return Ok(None);
    }
    let t = ReadTable::open(&path).map_err(Error::Input)?;
    let e = bad(&path);
    let (ids, branch, mach, ty) = (
        t.u64("attractor_id").map_err(&e)?,
        t.u64("branch_id").map_err(&e)?,
        t.f64(axis.column).map_err(&e)?,
        t.str("attractor_type").map_err(&e)?,
    );
    let representatives = t.u64("representative_run").map_err(&e)?.into_iter().flatten().collect();
    let mut of = HashMap::new();
    let mut span: BTreeMap<u64, (f64, f64, String)> = BTreeMap::new();
    for k in 0..ids.len() {
        let (Some(id), Some(b)) = (ids[k], branch[k]) else { return Err(e("null id".into())) };
        of.insert(id, b);
        let s = span.entry(b).or_insert((mach[k], mach[k], ty[k].clone()));
        s.0 = s.0.min(mach[k]);
        s.1 = s.1.max(mach[k]);
    }
    let label = span.into_iter().map(|(b, (lo, hi, ty))| (b, format!("branch {b}: {ty}, {} {lo}-{hi}", axis.short()))).collect();
    Ok(Some(Branches { of, label, representatives }))
}

/// The figures, as (file stem, figure). The diagram of a bifurcation sweep shows every
/// run's maxima; of a basin sweep, the maxima of each attractor's representative run (the
/// first run given its id, integrated in full: runs the early exit stopped record little).
pub fn figures(out: &Path, name: &str, bifurcation: bool, axis: &Axis) -> Result<Vec<(String, Figure)>, Error> {
    let Some(br) = read_branches(out, axis)? else { return Ok(Vec::new()) };
    let mut figs = Vec::new();
    let maxima = out.join("maxima.parquet");
    let runs = out.join("runs.parquet");
    if maxima.exists() && runs.exists() {
        // Read a batch at a time, only the columns needed: a basin sweep's maxima keep
        // the representatives' rows only.
        use arrow_array::{Array, Float64Array, UInt64Array};
        let mut branch_of_run: HashMap<u64, u64> = HashMap::new();
        for_each_batch(&runs, &["run_id", "attractor_id"], |b| {
            let (r, a) = (column::<UInt64Array>(b, "run_id")?, column::<UInt64Array>(b, "attractor_id")?);
            for k in 0..b.num_rows() {
                if !a.is_null(k)
                    && let Some(branch) = br.of.get(&a.value(k))
                    && (bifurcation || br.representatives.contains(&r.value(k)))
                {
                    branch_of_run.insert(r.value(k), *branch);
                }
            }
            Ok(())
        })
        .map_err(Error::Input)?;
        let mut g: BTreeMap<Option<u64>, Vec<(f64, f64)>> = BTreeMap::new();
        let mut machs: BTreeSet<u64> = BTreeSet::new();
        for_each_batch(&maxima, &["run_id", axis.column, "alpha_deg"], |b| {
            let (id, mach, alpha) = (
                column::<UInt64Array>(b, "run_id")?,
                column::<Float64Array>(b, axis.column)?,
                column::<Float64Array>(b, "alpha_deg")?,
            );
            for k in 0..b.num_rows() {
                let branch = branch_of_run.get(&id.value(k)).copied();
                if branch.is_none() && !bifurcation {
                    continue;
                }
                machs.insert(mach.value(k).to_bits());
                g.entry(branch).or_default().push((mach.value(k), alpha.value(k)));
            }
            Ok(())
        })
        .map_err(Error::Input)?;
        if machs.len() > 1 {
            let series = g
                .into_iter()
                .map(|(b, points)| Series {
                    label: b.map_or_else(|| "no attractor (unconverged, diverged)".into(), |b| br.label[&b].clone()),
                    points,
                    color: b.map_or(plotters::style::RGBColor(150, 150, 150), |b| PALETTE[b as usize % PALETTE.len()]),
                    scatter: true,
                    dashed: false,
                })
                .collect();
            let fig = Figure {
                title: format!("{name}: bifurcation diagram by attractor branch"),
                x_label: axis.label.clone(),
                y_label: "alpha max (deg)".into(),
                series,
                ..Figure::default()
            };
            figs.push((names::FIG_BRANCHES.to_string(), fig));
        }
    }
    let fractions = out.join("fractions.parquet");
    if fractions.exists() {
        let t = ReadTable::open(&fractions).map_err(Error::Input)?;
        let e = bad(&fractions);
        let (mach, branch, ty, f) = (
            t.f64("mach").map_err(&e)?,
            t.u64("branch_id").map_err(&e)?,
            t.str("attractor_type").map_err(&e)?,
            t.f64("fraction").map_err(&e)?,
        );
        // Branches first (by id), then outcomes without an attractor (by class).
        let mut share: BTreeMap<(u8, u64, String), BTreeMap<u64, f64>> = BTreeMap::new();
        for k in 0..mach.len() {
            let key = match branch[k] {
                Some(b) => (0, b, String::new()),
                None => (1, 0, ty[k].clone()),
            };
            *share.entry(key).or_default().entry(mach[k].to_bits()).or_default() += f[k];
        }
        let xs: BTreeSet<u64> = mach.iter().map(|m| m.to_bits()).collect();
        let mut xs: Vec<f64> = xs.into_iter().map(f64::from_bits).collect();
        xs.sort_by(f64::total_cmp);
        if xs.len() > 1 {
            let mut below = vec![0.0; xs.len()];
            let mut bands = Vec::new();
            for (k, ((kind, b, class), at)) in share.into_iter().enumerate() {
                let points: Vec<(f64, f64, f64)> = xs
                    .iter()
                    .zip(below.iter_mut())
                    .map(|(x, lo)| {
                        let v = at.get(&x.to_bits()).copied().unwrap_or(0.0);
                        let p = (*x, *lo, *lo + v);
                        *lo += v;
                        p
                    })
                    .collect();
                let (label, color) = if kind == 0 {
                    (br.label.get(&b).cloned().unwrap_or_else(|| format!("branch {b}")), PALETTE[b as usize % PALETTE.len()])
                } else {
                    let grey = (120 + (40 * k) % 100) as u8;
                    (class, plotters::style::RGBColor(grey, grey, grey))
                };
                bands.push(Band { label, color, points });
            }
            let fig = Figure {
                title: format!("{name}: basin fractions by attractor branch"),
                x_label: "Mach number".into(),
                y_label: "basin fraction (stacked)".into(),
                bands,
                ..Figure::default()
            };
            figs.push((names::FIG_FRACTIONS_MACH.to_string(), fig));
        }
    }
    Ok(figs)
}
