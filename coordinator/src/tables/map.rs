//! The tables of a two-parameter map (`[map]`): `map.parquet`, one row per point of the
//! plane (streamed with the per-run tables, [`map_table`]), and `hopf_curve.parquet`, the
//! linear stability boundary traced across it ([`write_hopf_curve`]).
//!
//! `map.parquet` begins `i, j, X, Y` (grid indices, then the two parameters' values under
//! their keys), as `basins.parquet` does, so that one raster reader draws both.
//! `hopf_curve.parquet` has one row per value of the axis that is not Mach: the Mach
//! number where the fixed point first loses stability at that value
//! ([`lbsweep::analysis::stability::first_hopf`]: no integration) and the frequency of the
//! critical pair; null where no crossing lies in Table 1's range (`margin_at_m030`, the
//! linear margin at M = 0.30, tells a fixed point stable throughout, < 0, from one
//! unstable from the start, > 0).

use lbsweep::analysis::attractors::attractor_type;
use lbsweep::analysis::stability::{FirstHopf, first_hopf};
use lbsweep::model::{Parameter, with_overrides};
use lbsweep::sweep::SweepSpec;
use lbsweep::sweep::spec::{Kind, ParamAxis};

use super::assembled::Assembled;
use crate::error::Error;
use crate::output::folder::OutputFolder;
use crate::output::names;
use crate::output::table::{Column, Table, finite};

/// The rows of `map.parquet` for a piece of a map sweep.
pub fn map_table(kind: &Kind, a: &Assembled) -> Table {
    let Kind::Map { x, y, .. } = kind else { unreachable!("opened for maps only") };
    let g: Vec<(u32, u32)> = a.specs.iter().map(|s| s.meta.grid.expect("map runs have grid indices")).collect();
    let r = &a.results;
    let mut t = Table::new()
        .column("i", Column::U64(g.iter().map(|p| p.0 as u64).collect()))
        .column("j", Column::U64(g.iter().map(|p| p.1 as u64).collect()))
        .column(x.parameter.name(), Column::F64(g.iter().map(|p| x.values[p.0 as usize]).collect()))
        .column(y.parameter.name(), Column::F64(g.iter().map(|p| y.values[p.1 as usize]).collect()))
        .column("run_id", Column::U64(a.specs.iter().map(|s| s.run_id).collect()));
    if x.parameter != Parameter::Mach && y.parameter != Parameter::Mach {
        t.push("mach", Column::F64(a.specs.iter().map(|s| s.mach).collect()));
    }
    t.column("class", Column::Str(r.iter().map(|r| r.class.name()).collect()))
        .column("attractor_id", Column::OptU64(a.ids.clone()))
        .column("attractor_type", Column::Str(r.iter().map(|r| attractor_type(r)).collect()))
        .column("period_k", Column::OptU64(r.iter().map(|r| r.class.period()).collect()))
        .column("period_s", Column::OptF64(r.iter().map(|r| r.period_s).collect()))
        .column("alpha_max_deg", Column::OptF64(r.iter().map(|r| finite(r.alpha_max.to_degrees())).collect()))
        .column("x9_crossings", Column::U64(r.iter().map(|r| r.x9_crossings).collect()))
        .column("x10_crossings", Column::U64(r.iter().map(|r| r.x10_crossings).collect()))
        .column("x9_crossings_per_cycle", Column::OptF64(r.iter().map(|r| r.per_cycle(r.x9_crossings)).collect()))
        .column("x10_crossings_per_cycle", Column::OptF64(r.iter().map(|r| r.per_cycle(r.x10_crossings)).collect()))
        .column("linear_margin", Column::OptF64(r.iter().map(|r| r.linear_margin).collect()))
}

/// One row of the Hopf curve: the other parameter's value and the first loss of stability
/// along Mach there.
pub type HopfPoint = (f64, FirstHopf);

/// The Hopf curve of a map with a Mach axis (None for a map over two other parameters:
/// there is no Mach number to solve for). A linearisation that fails is an error naming
/// the point (a checked sweep's model is valid at every point).
pub fn hopf_curve(spec: &SweepSpec) -> Result<Option<(Parameter, Vec<HopfPoint>)>, Error> {
    let Kind::Map { x, y, .. } = &spec.kind else { return Ok(None) };
    let other: &ParamAxis = match (x.parameter, y.parameter) {
        (Parameter::Mach, _) => y,
        (_, Parameter::Mach) => x,
        _ => return Ok(None),
    };
    let rows = other
        .values
        .iter()
        .map(|v| {
            first_hopf(&with_overrides(&spec.model, &[(other.parameter, *v)]))
                .map(|h| (*v, h))
                .map_err(|e| Error::Input(format!("Hopf curve at {} = {v}: {e}", other.parameter.name())))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Some((other.parameter, rows)))
}

/// Writes `hopf_curve.parquet` for a map with a Mach axis; returns its summary lines (None
/// when the map has no Mach axis, and no curve).
pub fn write_hopf_curve(
    folder: &OutputFolder,
    metadata: &[(String, String)],
    spec: &SweepSpec,
) -> Result<Option<Vec<String>>, Error> {
    let Some((parameter, rows)) = hopf_curve(spec)? else { return Ok(None) };
    let t = Table::new()
        .column("parameter", Column::Str(rows.iter().map(|_| parameter.name().to_string()).collect()))
        .column("value", Column::F64(rows.iter().map(|r| r.0).collect()))
        .column("mach_hopf", Column::OptF64(rows.iter().map(|r| r.1.crossing.map(|h| h.0)).collect()))
        .column("frequency", Column::OptF64(rows.iter().map(|r| r.1.crossing.map(|h| h.1)).collect()))
        .column("margin_at_m030", Column::OptF64(rows.iter().map(|r| r.1.margin_at_lowest).collect()));
    t.write_with(&folder.claim(&names::parquet(names::HOPF_CURVE))?, metadata.to_vec()).map_err(Error::internal)?;
    Ok(Some(hopf_summary(parameter, &rows)))
}

/// Values listed one by one in the summary, at most; past that, the extremes.
const LISTED: usize = 6;

/// The run summary's lines about the Hopf curve.
fn hopf_summary(parameter: Parameter, rows: &[HopfPoint]) -> Vec<String> {
    let name = parameter.name();
    let crossing: Vec<(f64, f64)> = rows.iter().filter_map(|r| r.1.crossing.map(|h| (r.0, h.0))).collect();
    let none = rows.len() - crossing.len();
    let mut line = if crossing.len() <= LISTED {
        let parts: Vec<String> = crossing.iter().map(|(v, m)| format!("{m:.6} at {name} = {v}")).collect();
        format!("Hopf curve: M_H = {}", if parts.is_empty() { "none".into() } else { parts.join(", ") })
    } else {
        let lo = crossing.iter().min_by(|a, b| a.1.total_cmp(&b.1)).expect("crossings");
        let hi = crossing.iter().max_by(|a, b| a.1.total_cmp(&b.1)).expect("crossings");
        format!(
            "Hopf curve: M_H from {:.6} (at {name} = {}) to {:.6} (at {name} = {}) over {} values",
            lo.1,
            lo.0,
            hi.1,
            hi.0,
            crossing.len()
        )
    };
    if none > 0 {
        line.push_str(&format!("; {none} values of {name} without a loss of stability in Table 1's range"));
    }
    vec![line]
}
