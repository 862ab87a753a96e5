//! The grazing-margin columns of `runs.parquet` and `attractors.parquet`
//! ([`lbsweep::analysis::margins`]), and the summary line naming the attractors that
//! graze a switching surface.

use lbsweep::analysis::margins::{GRAZING_TOLERANCE, Surface, grazed};
use lbsweep::sweep::RunResult;

use crate::output::table::{Column, Table};

/// The grazing margins of runs `r`, one column per surface ([`Surface::ALL`]; null for
/// runs without: stopped early, not ok).
pub fn margin_columns(t: &mut Table, r: &[&RunResult]) {
    for (k, sf) in Surface::ALL.iter().enumerate() {
        t.push(sf.column(), Column::OptF64(r.iter().map(|x| x.margins.map(|m| m[k])).collect()));
    }
}

/// The summary's lines on attractors `(id, where, representative run)` closer than
/// [`GRAZING_TOLERANCE`] to a switching surface: a heading and one line per attractor, at
/// most `most` of them (then how many more); none when no attractor is.
pub fn grazing_summary<'a>(attractors: impl Iterator<Item = (u64, String, &'a RunResult)>, most: usize) -> Vec<String> {
    let near: Vec<String> = attractors
        .filter_map(|(id, at, r)| {
            let g = grazed(&r.margins?, GRAZING_TOLERANCE);
            (!g.is_empty()).then(|| {
                let what: Vec<String> = g.iter().map(|(s, m)| format!("{} (margin {m:+.2e})", s.name())).collect();
                format!("  attractor {id} at {at} ({}): {}", r.class.name(), what.join(", "))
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
    lines.extend(near.iter().take(most).cloned());
    if near.len() > most {
        lines.push(format!("  ... and {} more (attractors.parquet, margin_* columns)", near.len() - most));
    }
    lines
}
