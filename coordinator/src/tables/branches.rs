//! `attractors.parquet`: every attractor of a sweep (one per id and Mach number, with its
//! representative run's class, crossing signature, α range and grazing margins) and the *branch* it
//! belongs to across Mach ([`lbsweep::analysis::continuation`]), so a bifurcation
//! diagram or a table of basin fractions can follow one attractor along Mach. Written for
//! every sweep; a sweep at one Mach number has one branch per attractor.

use std::collections::HashMap;

use lbsweep::analysis::attractors::{AttractorIds, attractor_type, signature};
use lbsweep::analysis::continuation::branches;
use lbsweep::model::Parameter;
use lbsweep::sweep::spec::Kind;

use super::margins::margin_columns;
use crate::error::Error;
use crate::output::folder::OutputFolder;
use crate::output::names;
use crate::output::table::{Column, Table};

/// The branch of every attractor id.
pub type BranchOf = HashMap<u64, u64>;

/// Follows the attractors of `ids` along the sweep's axis (distance below `tolerance`)
/// and writes `attractors.parquet` with `metadata`; `runs` counts the runs of each id.
/// A sweep over another parameter (or a map) has the Mach number of each attractor in
/// `mach` and the parameters' values in columns named by their keys, after it.
pub fn write(
    folder: &OutputFolder,
    metadata: &[(String, String)],
    kind: &Kind,
    ids: &AttractorIds,
    runs: &HashMap<u64, u64>,
    tolerance: f64,
) -> Result<BranchOf, Error> {
    let input = ids.continuation_input();
    let branch = branches(&input, tolerance);
    let reps: Vec<_> = ids.attractors().collect();
    let mut order: Vec<usize> = (0..reps.len()).collect();
    order.sort_by(|&a, &b| {
        let (p, q) = (reps[a].1, reps[b].1);
        p.line.total_cmp(&q.line).then(p.axis.total_cmp(&q.axis)).then(reps[a].0.cmp(&reps[b].0))
    });
    let col = |f: &dyn Fn(usize) -> f64| Column::F64(order.iter().map(|&k| f(k)).collect());
    // The Mach number and the varied parameters of each attractor, from its coordinates.
    let (axis, line) = (kind.axis_parameter(), kind.line_parameter());
    let value = |p: Parameter, k: usize| {
        if p == axis {
            reps[k].1.axis
        } else if Some(p) == line {
            reps[k].1.line
        } else {
            kind.fixed_mach().unwrap_or(f64::NAN)
        }
    };
    let mut t = Table::new()
        .column("attractor_id", Column::U64(order.iter().map(|&k| reps[k].0).collect()))
        .column("mach", col(&|k| value(Parameter::Mach, k)));
    for p in kind.varied_parameters() {
        t.push(p.name(), col(&|k| value(p, k)));
    }
    let mut t = t
        .column("branch_id", Column::U64(order.iter().map(|&k| branch[k]).collect()))
        .column("class", Column::Str(order.iter().map(|&k| reps[k].2.class.name()).collect()))
        .column("attractor_type", Column::Str(order.iter().map(|&k| attractor_type(reps[k].2)).collect()))
        .column("crosses_x9", Column::Bool(order.iter().map(|&k| signature(reps[k].2).0).collect()))
        .column("crosses_x10", Column::Bool(order.iter().map(|&k| signature(reps[k].2).1).collect()))
        .column("period_k", Column::OptU64(order.iter().map(|&k| reps[k].2.class.period()).collect()))
        .column("period_s", Column::OptF64(order.iter().map(|&k| reps[k].2.period_s).collect()))
        .column("alpha_min_deg", col(&|k| reps[k].2.alpha_min.to_degrees()))
        .column("alpha_max_deg", col(&|k| reps[k].2.alpha_max.to_degrees()));
    margin_columns(&mut t, &order.iter().map(|&k| reps[k].2).collect::<Vec<_>>());
    let t = t
        .column("representative_run", Column::U64(order.iter().map(|&k| reps[k].2.run_id).collect()))
        .column("runs", Column::U64(order.iter().map(|&k| runs.get(&reps[k].0).copied().unwrap_or(0)).collect()));
    t.write_with(&folder.claim(&names::parquet(names::ATTRACTORS))?, metadata.to_vec()).map_err(Error::internal)?;
    Ok(reps.iter().zip(&branch).map(|(r, b)| (r.0, *b)).collect())
}
