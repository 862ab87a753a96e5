//! Basin fractions and basin-boundary measures of a basin sweep, computed from the
//! written `basins.parquet` (so they describe exactly the rows a user queries) and
//! written beside it: `fractions.parquet` for every basin sweep, `boundary.parquet` and
//! `uncertainty.parquet` for the Mach numbers whose rows form a whole grid. Formulas are
//! in `lbsweep::analysis::basin_measures`; schemas in `sweeps/README.md`.
//!
//! The table is read a batch at a time into one label per row (12 bytes per grid point
//! while reading, a `u32` raster after), so a 1000 × 1000 grid costs a few tens of MB,
//! never its RunResults. An outcome is an attractor id, or — for a row without one — its
//! class (`diverged`, `unconverged`, `failed`): each such class is an outcome with its
//! own fraction and its own label in the boundary measures.
//!
//! A sampled sweep with several replicates (independent scrambles of its sequence) gets
//! the replicate standard error, sd(replicate fractions)/√R
//! ([`lbsweep::analysis::sampling::basin_fraction`]): the binomial one overstates the
//! error of low-discrepancy points (measured 1.4–3×).

use std::collections::HashMap;
use std::path::Path;

use arrow_array::{Array, Float64Array, StringArray, UInt64Array};
use lbsweep::analysis::basin_measures::LabelGrid;
use lbsweep::analysis::basin_measures::entropy::{BasinEntropy, basin_entropy};
use lbsweep::analysis::basin_measures::fractions::{Fraction, fractions};
use lbsweep::analysis::basin_measures::uncertainty::{Uncertainty, default_max_separation, uncertainty_exponent};

use crate::error::Error;
use crate::output::folder::OutputFolder;
use crate::output::names;
use crate::output::read::{column, for_each_batch};
use crate::output::table::{Column, Table};

/// One outcome of the initial conditions at a Mach number.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Key {
    /// An attractor id (sorted first, by id).
    Attractor(u64),
    /// A class without an attractor: diverged, unconverged, failed.
    Other(String),
}

/// The rows of one Mach number, as they are read.
#[derive(Default)]
struct Rows {
    keys: Vec<(Key, String)>,
    index: HashMap<Key, u32>,
    counts: Vec<u64>,
    /// (i, j, label) of the rows with grid indices.
    cells: Vec<(u32, u32, u32)>,
    /// Rows without grid indices (sampled initial conditions).
    samples: u64,
    /// Counts per label for each replicate of a sampled sweep (empty without a
    /// `replicate` column).
    replicates: std::collections::BTreeMap<u64, Vec<u64>>,
}

/// The boundary measures of one grid.
pub struct Boundary {
    pub nx: usize,
    pub ny: usize,
    pub boundary_cells: usize,
    pub entropy: BasinEntropy,
    pub uncertainty: Uncertainty,
    pub max_separation: usize,
}

/// One outcome's share of the initial conditions at a Mach number.
pub struct Share {
    /// None for an outcome without an attractor.
    pub attractor_id: Option<u64>,
    /// The attractor's type, or the class of an outcome without an attractor.
    pub attractor_type: String,
    pub fraction: Fraction,
}

/// The measures of one Mach number.
pub struct AtMach {
    pub mach: f64,
    /// Attractors by id, then the other outcomes by class.
    pub fractions: Vec<Share>,
    /// For a whole grid.
    pub boundary: Option<Boundary>,
}

/// What [`write`] computed and wrote.
#[derive(Default)]
pub struct Measures {
    /// Table names written (`fractions`, `boundary`, `uncertainty`).
    pub tables: Vec<String>,
    pub at_mach: Vec<AtMach>,
}

fn internal(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |e| Error::Internal(format!("{}: {e}", path.display()))
}

/// Reads `basins.parquet` into labels per Mach number (in the table's order of Mach).
fn read_rows(path: &Path) -> Result<Vec<(f64, Rows)>, Error> {
    let mut machs: Vec<(f64, Rows)> = Vec::new();
    let mut at: HashMap<u64, usize> = HashMap::new();
    let schema = crate::output::read::ReadTable::schema_of(path).map_err(internal(path))?;
    let with_replicates = schema.field_with_name("replicate").is_ok();
    let mut names = vec!["mach", "i", "j", "class", "attractor_id", "attractor_type"];
    if with_replicates {
        names.push("replicate");
    }
    for_each_batch(path, &names, |b| {
        let replicate = if with_replicates { Some(column::<UInt64Array>(b, "replicate")?) } else { None };
        let (mach, i, j) = (column::<Float64Array>(b, "mach")?, column::<UInt64Array>(b, "i")?, column::<UInt64Array>(b, "j")?);
        let (class, id, ty) = (
            column::<StringArray>(b, "class")?,
            column::<UInt64Array>(b, "attractor_id")?,
            column::<StringArray>(b, "attractor_type")?,
        );
        for r in 0..b.num_rows() {
            let m = mach.value(r);
            let slot = *at.entry(m.to_bits()).or_insert_with(|| {
                machs.push((m, Rows::default()));
                machs.len() - 1
            });
            let rows = &mut machs[slot].1;
            let key = if id.is_null(r) { Key::Other(class.value(r).to_string()) } else { Key::Attractor(id.value(r)) };
            let label = match rows.index.get(&key) {
                Some(l) => *l,
                None => {
                    let name = match &key {
                        Key::Attractor(_) => ty.value(r).to_string(),
                        Key::Other(c) => c.clone(),
                    };
                    let l = u32::try_from(rows.keys.len()).map_err(|_| "more than 2^32 outcomes".to_string())?;
                    rows.keys.push((key.clone(), name));
                    rows.index.insert(key, l);
                    rows.counts.push(0);
                    l
                }
            };
            rows.counts[label as usize] += 1;
            if let Some(rep) = replicate {
                let per = rows.replicates.entry(rep.value(r)).or_default();
                if per.len() <= label as usize {
                    per.resize(label as usize + 1, 0);
                }
                per[label as usize] += 1;
            }
            if i.is_null(r) || j.is_null(r) {
                rows.samples += 1;
            } else {
                let (ci, cj) = (i.value(r), j.value(r));
                let (Ok(ci), Ok(cj)) = (u32::try_from(ci), u32::try_from(cj)) else {
                    return Err(format!("grid index ({ci}, {cj}) is not a basin grid's"));
                };
                rows.cells.push((ci, cj, label));
            }
        }
        Ok(())
    })
    .map_err(internal(path))?;
    Ok(machs)
}

/// The label raster of rows that form a whole grid (every cell of 0..nx × 0..ny once);
/// None for sampled rows. A grid with holes or repeats is a broken table.
fn raster(rows: &Rows, mach: f64, path: &Path) -> Result<Option<LabelGrid>, Error> {
    if rows.samples > 0 || rows.cells.is_empty() {
        return Ok(None);
    }
    let nx = rows.cells.iter().map(|c| c.0 as usize).max().unwrap_or(0) + 1;
    let ny = rows.cells.iter().map(|c| c.1 as usize).max().unwrap_or(0) + 1;
    let mut labels = vec![u32::MAX; nx * ny];
    let mut filled = 0usize;
    for &(i, j, l) in &rows.cells {
        let cell = &mut labels[j as usize * nx + i as usize];
        filled += (*cell == u32::MAX) as usize;
        *cell = l;
    }
    if filled != nx * ny || rows.cells.len() != nx * ny {
        return Err(internal(path)(format!(
            "the grid at M = {mach} is {nx} x {ny} but its {} rows fill {filled} cells",
            rows.cells.len()
        )));
    }
    Ok(Some(LabelGrid::new(nx, ny, labels)))
}

fn measure(mach: f64, rows: Rows, entropy_box: usize, path: &Path) -> Result<AtMach, Error> {
    let grid = raster(&rows, mach, path)?;
    let boundary = grid.map(|g| {
        let max_separation = default_max_separation(&g);
        Boundary {
            nx: g.nx(),
            ny: g.ny(),
            boundary_cells: g.boundary_cells(),
            entropy: basin_entropy(&g, entropy_box),
            uncertainty: uncertainty_exponent(&g, max_separation),
            max_separation,
        }
    });
    let mut f = fractions(&rows.counts);
    if rows.replicates.len() >= 2 {
        for (label, share) in f.iter_mut().enumerate() {
            let per: Vec<(u64, u64)> =
                rows.replicates.values().map(|c| (c.get(label).copied().unwrap_or(0), c.iter().sum())).collect();
            share.std_error = lbsweep::analysis::sampling::basin_fraction(&per).std_error;
        }
    }
    let mut out: Vec<(Key, Share)> = rows
        .keys
        .into_iter()
        .zip(f)
        .map(|((k, attractor_type), fraction)| {
            let attractor_id = match k {
                Key::Attractor(id) => Some(id),
                Key::Other(_) => None,
            };
            (k, Share { attractor_id, attractor_type, fraction })
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(AtMach { mach, fractions: out.into_iter().map(|(_, s)| s).collect(), boundary })
}

/// Computes the measures of `OUT/basins.parquet`, if the sweep wrote one, and writes
/// their tables (claimed in the folder's manifest, written atomically, with `metadata`).
/// `branch_of` gives each attractor id its branch across Mach (`attractors.parquet`).
pub fn write(
    folder: &OutputFolder,
    metadata: &[(String, String)],
    entropy_box: usize,
    branch_of: &super::branches::BranchOf,
) -> Result<Measures, Error> {
    let path = folder.path.join(names::parquet(names::BASINS));
    if !path.exists() {
        return Ok(Measures::default());
    }
    let mut machs = read_rows(&path)?;
    machs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let at_mach = machs.into_iter().map(|(m, rows)| measure(m, rows, entropy_box, &path)).collect::<Result<Vec<_>, _>>()?;
    let mut tables = vec![(names::FRACTIONS, fractions_table(&at_mach, branch_of))];
    if at_mach.iter().any(|a| a.boundary.is_some()) {
        tables.push((names::BOUNDARY, boundary_table(&at_mach)));
        tables.push((names::UNCERTAINTY, uncertainty_table(&at_mach)));
    }
    let mut written = Vec::new();
    for (name, t) in tables {
        t.write_with(&folder.claim(&names::parquet(name))?, metadata.to_vec()).map_err(Error::internal)?;
        written.push(name.to_string());
    }
    Ok(Measures { tables: written, at_mach })
}

fn fractions_table(at: &[AtMach], branch_of: &super::branches::BranchOf) -> Table {
    let rows: Vec<(f64, &Share)> = at.iter().flat_map(|a| a.fractions.iter().map(|f| (a.mach, f))).collect();
    Table::new()
        .column("mach", Column::F64(rows.iter().map(|r| r.0).collect()))
        .column("attractor_id", Column::OptU64(rows.iter().map(|r| r.1.attractor_id).collect()))
        .column(
            "branch_id",
            Column::OptU64(rows.iter().map(|r| r.1.attractor_id.and_then(|id| branch_of.get(&id).copied())).collect()),
        )
        .column("attractor_type", Column::Str(rows.iter().map(|r| r.1.attractor_type.clone()).collect()))
        .column("cells", Column::U64(rows.iter().map(|r| r.1.fraction.cells).collect()))
        .column("fraction", Column::F64(rows.iter().map(|r| r.1.fraction.fraction).collect()))
        .column("std_error", Column::F64(rows.iter().map(|r| r.1.fraction.std_error).collect()))
}

fn boundary_table(at: &[AtMach]) -> Table {
    let rows: Vec<(f64, &Boundary)> = at.iter().filter_map(|a| a.boundary.as_ref().map(|b| (a.mach, b))).collect();
    let u = |f: &dyn Fn(&Boundary) -> u64| Column::U64(rows.iter().map(|r| f(r.1)).collect());
    let of = |f: &dyn Fn(&Boundary) -> Option<f64>| Column::OptF64(rows.iter().map(|r| f(r.1)).collect());
    let cells = |b: &Boundary| (b.nx * b.ny) as u64;
    Table::new()
        .column("mach", Column::F64(rows.iter().map(|r| r.0).collect()))
        .column("nx", u(&|b| b.nx as u64))
        .column("ny", u(&|b| b.ny as u64))
        .column("cells", u(&cells))
        .column("boundary_cells", u(&|b| b.boundary_cells as u64))
        .column("boundary_fraction", Column::F64(rows.iter().map(|r| r.1.boundary_cells as f64 / cells(r.1) as f64).collect()))
        .column("basin_entropy", of(&|b| b.entropy.basin_entropy))
        .column("boundary_basin_entropy", of(&|b| b.entropy.boundary_basin_entropy))
        .column("entropy_box", u(&|b| b.entropy.box_cells as u64))
        .column("boxes", u(&|b| b.entropy.boxes as u64))
        .column("boundary_boxes", u(&|b| b.entropy.boundary_boxes as u64))
        .column("fractal_by_log2", Column::Bool(rows.iter().map(|r| r.1.entropy.fractal_by_log2()).collect()))
        .column("uncertainty_exponent", of(&|b| b.uncertainty.alpha.map(|p| p.exponent)))
        .column("uncertainty_exponent_std_error", of(&|b| b.uncertainty.alpha.map(|p| p.std_error)))
        .column("uncertainty_exponent_x", of(&|b| b.uncertainty.alpha_x.map(|p| p.exponent)))
        .column("uncertainty_exponent_x_std_error", of(&|b| b.uncertainty.alpha_x.map(|p| p.std_error)))
        .column("uncertainty_exponent_y", of(&|b| b.uncertainty.alpha_y.map(|p| p.exponent)))
        .column("uncertainty_exponent_y_std_error", of(&|b| b.uncertainty.alpha_y.map(|p| p.std_error)))
        .column("uncertainty_separations", u(&|b| b.uncertainty.curve.len() as u64))
        .column("uncertainty_max_separation", u(&|b| b.max_separation as u64))
}

fn uncertainty_table(at: &[AtMach]) -> Table {
    let rows: Vec<(f64, usize, &lbsweep::analysis::basin_measures::uncertainty::Separation)> = at
        .iter()
        .filter_map(|a| a.boundary.as_ref().map(|b| (a.mach, b)))
        .flat_map(|(m, b)| b.uncertainty.curve.iter().map(move |s| (m, b.nx * b.ny, s)))
        .collect();
    Table::new()
        .column("mach", Column::F64(rows.iter().map(|r| r.0).collect()))
        .column("separation", Column::U64(rows.iter().map(|r| r.2.cells as u64).collect()))
        .column("cells", Column::U64(rows.iter().map(|r| r.1 as u64).collect()))
        .column("uncertain_x", Column::U64(rows.iter().map(|r| r.2.uncertain_x as u64).collect()))
        .column("uncertain_y", Column::U64(rows.iter().map(|r| r.2.uncertain_y as u64).collect()))
        .column("fraction_x", Column::F64(rows.iter().map(|r| r.2.fraction_x).collect()))
        .column("fraction_y", Column::F64(rows.iter().map(|r| r.2.fraction_y).collect()))
        .column("fraction", Column::F64(rows.iter().map(|r| r.2.fraction).collect()))
}

/// A few lines for the `run` / `serve` summary: each Mach number's outcomes (the six
/// largest) and its boundary measures, for at most four Mach numbers.
pub fn summary_lines(m: &Measures) -> Vec<String> {
    const MACHS: usize = 4;
    const OUTCOMES: usize = 6;
    let mut lines = Vec::new();
    for a in m.at_mach.iter().take(MACHS) {
        let mut f: Vec<&Share> = a.fractions.iter().collect();
        f.sort_by_key(|x| std::cmp::Reverse(x.fraction.cells));
        let mut parts: Vec<String> = f
            .iter()
            .take(OUTCOMES)
            .map(|s| {
                let (name, f) = (&s.attractor_type, &s.fraction);
                let who = s.attractor_id.map_or_else(|| name.clone(), |id| format!("attractor {id} ({name})"));
                format!("{who} {:.4} ± {:.4}", f.fraction, f.std_error)
            })
            .collect();
        if f.len() > OUTCOMES {
            parts.push(format!("{} more outcomes", f.len() - OUTCOMES));
        }
        lines.push(format!("basin fractions at M = {}: {}", a.mach, parts.join(", ")));
        if let Some(b) = &a.boundary {
            let e = &b.entropy;
            let opt = |v: Option<f64>| v.map_or_else(|| "null".to_string(), |v| format!("{v:.3}"));
            let alpha = match b.uncertainty.alpha {
                Some(p) => format!("{:.3} ± {:.3}", p.exponent, p.std_error),
                None if b.uncertainty.curve.len() < 3 => {
                    let s = if b.max_separation == 1 { "" } else { "s" };
                    format!(
                        "null (a {} x {} grid allows separations up to {} cell{s}; a fit needs 1, 2 and 4: 64 cells a side)",
                        b.nx, b.ny, b.max_separation
                    )
                }
                None => "null (fewer than 3 separations with uncertain cells)".into(),
            };
            lines.push(format!(
                "basin boundary at M = {}: boundary_fraction {:.4}, S_b {}, S_bb {} ({} of {} boxes of {}x{} cells{}), uncertainty exponent {alpha}",
                a.mach,
                b.boundary_cells as f64 / (b.nx * b.ny) as f64,
                opt(e.basin_entropy),
                opt(e.boundary_basin_entropy),
                e.boundary_boxes,
                e.boxes,
                e.box_cells,
                e.box_cells,
                if e.fractal_by_log2() { "; S_bb > ln 2: fractal" } else { "" },
            ));
        }
    }
    if m.at_mach.len() > MACHS {
        lines.push(format!("({} more Mach numbers in fractions.parquet)", m.at_mach.len() - MACHS));
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::read::ReadTable;

    /// A folder holding a basins table of `rows`: (mach, grid indices, class, attractor id).
    /// A row of a basins table: Mach number, grid indices, class, attractor id.
    type Row<'a> = (f64, Option<(u64, u64)>, &'a str, Option<u64>);

    fn folder_with(name: &str, rows: &[Row]) -> OutputFolder {
        let d = std::env::temp_dir().join(format!("lbsweep-measures-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let (folder, _) = OutputFolder::for_sweep(&d, "plan", "model", 1, false).unwrap();
        let ty =
            |c: &str, id: Option<u64>| if id.is_some() { format!("{c}, no crossing") } else { format!("{c}, crosses x10=0.7") };
        Table::new()
            .column("i", Column::OptU64(rows.iter().map(|r| r.1.map(|g| g.0)).collect()))
            .column("j", Column::OptU64(rows.iter().map(|r| r.1.map(|g| g.1)).collect()))
            .column("mach", Column::F64(rows.iter().map(|r| r.0).collect()))
            .column("class", Column::Str(rows.iter().map(|r| r.2.to_string()).collect()))
            .column("attractor_id", Column::OptU64(rows.iter().map(|r| r.3).collect()))
            .column("attractor_type", Column::Str(rows.iter().map(|r| ty(r.2, r.3)).collect()))
            .meta("lbsweep_version", "test")
            .write(&folder.path.join("basins.parquet"))
            .unwrap();
        folder
    }

    #[test]
    fn sampled_rows_get_fractions_per_mach_and_no_boundary() {
        // Two Mach numbers of sampled initial conditions (no grid indices): at 0.32 three
        // runs on attractor 4, one diverged; at 0.31 one on attractor 2, one unconverged.
        let rows = [
            (0.32, None, "period_1", Some(4)),
            (0.31, None, "period_1", Some(2)),
            (0.32, None, "diverged", None),
            (0.32, None, "period_1", Some(4)),
            (0.31, None, "unconverged", None),
            (0.32, None, "period_1", Some(4)),
        ];
        let folder = folder_with("sampled", &rows);
        let m = write(&folder, &[("k".into(), "v".into())], 5, &Default::default()).unwrap();
        assert_eq!(m.tables, vec!["fractions"]);
        let t = ReadTable::open(&folder.path.join("fractions.parquet")).unwrap();
        assert_eq!(t.f64("mach").unwrap(), vec![0.31, 0.31, 0.32, 0.32], "Mach numbers in order");
        assert_eq!(t.u64("attractor_id").unwrap(), vec![Some(2), None, Some(4), None]);
        assert_eq!(
            t.str("attractor_type").unwrap(),
            vec!["period_1, no crossing", "unconverged", "period_1, no crossing", "diverged"]
        );
        assert_eq!(t.u64("cells").unwrap(), vec![Some(1), Some(1), Some(3), Some(1)]);
        assert_eq!(t.f64("fraction").unwrap(), vec![0.5, 0.5, 0.75, 0.25]);
        let se = t.f64("std_error").unwrap();
        assert!((se[0] - 0.125f64.sqrt()).abs() < 1e-15 && (se[2] - (0.75f64 * 0.25 / 4.0).sqrt()).abs() < 1e-15, "{se:?}");
        assert_eq!(t.meta("k"), Some("v"), "the sweep's metadata");
        assert!(!folder.path.join("boundary.parquet").exists());
    }

    #[test]
    fn a_grid_gets_its_boundary_measures() {
        // A 4 x 2 grid at M = 0.32: columns 0–1 on attractor 0, column 2 diverged, column 3
        // attractor 1 (rows in any order).
        let label = |i: u64| match i {
            0 | 1 => ("period_1", Some(0)),
            2 => ("diverged", None),
            _ => ("nonperiodic", Some(1)),
        };
        let rows: Vec<_> = [(3, 1), (0, 0), (1, 0), (2, 0), (3, 0), (0, 1), (1, 1), (2, 1)]
            .iter()
            .map(|&(i, j)| (0.32, Some((i, j)), label(i).0, label(i).1))
            .collect();
        let folder = folder_with("grid", &rows);
        let m = write(&folder, &[], 2, &Default::default()).unwrap();
        assert_eq!(m.tables, vec!["fractions", "boundary", "uncertainty"]);
        let b = ReadTable::open(&folder.path.join("boundary.parquet")).unwrap();
        assert_eq!((b.u64("nx").unwrap(), b.u64("cells").unwrap()), (vec![Some(4)], vec![Some(8)]));
        // Columns 1, 2, 3 border another label; boxes of 2 x 2: {0,1} one label, {2,3} two halves.
        assert_eq!(b.f64("boundary_fraction").unwrap(), vec![0.75]);
        assert_eq!((b.u64("boxes").unwrap(), b.u64("boundary_boxes").unwrap()), (vec![Some(2)], vec![Some(1)]));
        assert!((b.f64("basin_entropy").unwrap()[0] - std::f64::consts::LN_2 / 2.0).abs() < 1e-15);
        assert!((b.f64("boundary_basin_entropy").unwrap()[0] - std::f64::consts::LN_2).abs() < 1e-15);
        assert!(b.f64("uncertainty_exponent").unwrap()[0].is_nan(), "one separation only: null");
        let u = ReadTable::open(&folder.path.join("uncertainty.parquet")).unwrap();
        // k = 1 along x: cells 1, 2, 3 of each row differ from a neighbour 1 away; none along y.
        assert_eq!((u.u64("uncertain_x").unwrap(), u.u64("uncertain_y").unwrap()), (vec![Some(6)], vec![Some(0)]));
        assert_eq!(u.f64("fraction").unwrap(), vec![6.0 / 8.0 / 2.0]);
        let lines = summary_lines(&m);
        assert!(
            lines[0].starts_with("basin fractions at M = 0.32: attractor 0 (period_1, no crossing) 0.5000 ± 0.1768"),
            "{lines:?}"
        );
        assert!(lines[1].contains("boundary_fraction 0.7500") && lines[1].contains("1 of 2 boxes of 2x2 cells"), "{lines:?}");
    }

    #[test]
    fn a_grid_with_a_hole_is_a_broken_table() {
        let rows = [(0.32, Some((0, 0)), "period_1", Some(0)), (0.32, Some((1, 1)), "period_1", Some(0))];
        let folder = folder_with("hole", &rows);
        let e = write(&folder, &[], 5, &Default::default()).err().expect("a hole");
        assert!(e.to_string().contains("is 2 x 2 but its 2 rows fill 2 cells"), "{e}");
    }
}
