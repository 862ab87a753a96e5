//! The grazing-margin columns of `runs.parquet` and `attractors.parquet`
//! ([`lbsweep::analysis::margins`]), and the summary line naming the attractors that
//! graze a switching surface.

use lbsweep::analysis::attractors::{AttractorIds, Coordinates};
use lbsweep::analysis::margins::{GRAZING_TOLERANCE, Surface, grazed};
use lbsweep::sweep::RunResult;
use lbsweep::sweep::spec::Kind;

use crate::output::table::{Column, Table};

/// The grazing margins of runs `r`, one column per surface ([`Surface::ALL`]; null for
/// runs without: stopped early, not ok).
pub fn margin_columns(t: &mut Table, r: &[&RunResult]) {
    for (k, sf) in Surface::ALL.iter().enumerate() {
        t.push(sf.column(), Column::OptF64(r.iter().map(|x| x.margins.map(|m| m[k])).collect()));
    }
}

/// Grazing attractors the summary names one by one (the rest are counted).
const GRAZING_LINES: usize = 10;

/// The summary's lines on the attractors of `ids` (a sweep of `kind`) closer than
/// [`GRAZING_TOLERANCE`] to a switching surface: a heading and one line per attractor, at
/// most [`GRAZING_LINES`] of them (then how many more); none when no attractor is.
pub fn grazing_summary(kind: &Kind, ids: &AttractorIds) -> Vec<String> {
    let (axis, line) = (kind.axis_parameter(), kind.line_parameter());
    let at = |c: Coordinates| match line {
        Some(l) => format!("{} = {}, {} = {}", axis.name(), c.axis, l.name(), c.line),
        None => format!("{} = {}", axis.name(), c.axis),
    };
    let near: Vec<String> = ids
        .attractors()
        .filter_map(|(id, c, r)| {
            let g = grazed(&r.margins?, GRAZING_TOLERANCE);
            (!g.is_empty()).then(|| {
                let what: Vec<String> = g.iter().map(|(s, m)| format!("{} (margin {m:+.2e})", s.name())).collect();
                format!("  attractor {id} at {} ({}): {}", at(c), r.class.name(), what.join(", "))
            })
        })
        .collect();
    if near.is_empty() {
        return Vec::new();
    }
    let mut lines = vec![format!(
        "grazing: {} attractor(s) within {GRAZING_TOLERANCE:e} of a switching surface (brute force is least reliable there):",
        near.len()
    )];
    lines.extend(near.iter().take(GRAZING_LINES).cloned());
    if near.len() > GRAZING_LINES {
        lines.push(format!("  ... and {} more (attractors.parquet, margin_* columns)", near.len() - GRAZING_LINES));
    }
    lines
}
