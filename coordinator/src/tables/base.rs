//! The final state of a run of another sweep's output, for a `base = { sweep = "out/NAME",
//! run_id = N }` (or `label = "..."`) of a basin grid or a sampled sweep: read from
//! `out/NAME/runs.parquet` (the path as the sweep file writes it, relative to the current
//! folder like the default output folder `out/NAME`), a batch at a time, before the sweep
//! is planned. The source recorded in the plan names the folder, the run and that table's
//! plan fingerprint, so the plan changes when the base does. The table is checked
//! against the checksum its sweep recorded; one that cannot be checked (no
//! `journal/checksums`) is read with a warning saying so, never in silence.
//!
//! τ_v: the run's final vortex clock is taken from the table's `tau_v` column where the
//! table has one (those of sampled sweeps and of grids through a full-state base do);
//! other tables do not record it, and the base then starts with no vortex shed
//! (τ_v = +∞, [D8]) until |x9| next rises through C_N1.

use std::path::Path;

use arrow_array::{Array, Float64Array, StringArray, UInt64Array};
use lbsweep::sweep::orbits::RunSeed;
use lbsweep::sweep::spec::{RunFinal, RunKey, RunRef};

use crate::output::read::{ReadTable, column, for_each_batch, key_value_metadata};

/// A matching row: run id, status, Mach number, final state, final τ_v, period.
type Found = (u64, String, f64, [Option<f64>; 16], Option<f64>, Option<u64>);

/// Finds the run `r` names and its final state.
pub fn resolve(r: &RunRef) -> Result<RunFinal, String> {
    find(r).map(|(f, _, _)| f)
}

/// The run `r` names as the seed of an `[orbits]` sweep: its final state, its Mach number
/// and its period (`period_k`).
pub fn resolve_seed(r: &RunRef) -> Result<RunSeed, String> {
    find(r).map(|(run, mach, period_k)| RunSeed { run, mach, period_k })
}

/// Warns, once per table, that `path` is read without its checksum checked (`why`).
/// Printed here, as it is read: the sweep file's parser that calls [`resolve`] has no
/// channel for warnings.
fn warn_unverified(path: &Path, why: &str) {
    static WARNED: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());
    let mut warned = WARNED.lock().unwrap_or_else(|e| e.into_inner());
    if !warned.iter().any(|p| p == path) {
        warned.push(path.to_path_buf());
        eprintln!("warning: {} is read unverified ({why}): it may not be the table its sweep wrote", path.display());
    }
}

fn find(r: &RunRef) -> Result<(RunFinal, f64, Option<u64>), String> {
    let path = Path::new(&r.sweep).join("runs.parquet");
    if !path.exists() {
        return Err(format!("{} does not exist (run that sweep first, or fix the path)", path.display()));
    }
    if let Some(why) = crate::output::folder::verify_table(Path::new(&r.sweep), "runs.parquet")? {
        warn_unverified(&path, &why);
    }
    let schema = ReadTable::schema_of(&path)?;
    let has_tau = schema.fields().iter().any(|f| f.name() == "tau_v");
    let states: Vec<String> = (1..=16).map(|k| format!("x{k}")).collect();
    let mut cols: Vec<&str> = vec!["run_id", "label", "status", "mach"];
    cols.extend(states.iter().map(String::as_str));
    if has_tau {
        cols.push("tau_v");
    }
    let has_period = schema.fields().iter().any(|f| f.name() == "period_k");
    if has_period {
        cols.push("period_k");
    }
    let mut found: Vec<Found> = Vec::new();
    for_each_batch(&path, &cols, |b| {
        let (id, label) = (column::<UInt64Array>(b, "run_id")?, column::<StringArray>(b, "label")?);
        let (status, mach) = (column::<StringArray>(b, "status")?, column::<Float64Array>(b, "mach")?);
        let xs = states.iter().map(|n| column::<Float64Array>(b, n)).collect::<Result<Vec<_>, _>>()?;
        let tau = if has_tau { Some(column::<Float64Array>(b, "tau_v")?) } else { None };
        let period = if has_period { Some(column::<UInt64Array>(b, "period_k")?) } else { None };
        for row in 0..b.num_rows() {
            let hit = match &r.run {
                RunKey::Id(n) => id.value(row) == *n,
                RunKey::Label(l) => label.value(row) == l,
            };
            if hit {
                let mut y = [None; 16];
                for (k, x) in xs.iter().enumerate() {
                    y[k] = (!x.is_null(row)).then(|| x.value(row));
                }
                let t = tau.and_then(|t| (!t.is_null(row)).then(|| t.value(row)));
                let k = period.and_then(|k| (!k.is_null(row)).then(|| k.value(row)));
                found.push((id.value(row), status.value(row).to_string(), mach.value(row), y, t, k));
            }
        }
        Ok(())
    })?;
    let what = match &r.run {
        RunKey::Id(n) => format!("run_id {n}"),
        RunKey::Label(l) => format!("label \"{l}\""),
    };
    let (id, status, mach, y, tau_v, period_k) = match found.len() {
        0 => return Err(format!("{} has no run with {what}", path.display())),
        1 => found.remove(0),
        n => return Err(format!("{} has {n} runs with {what}; name the run by run_id", path.display())),
    };
    if status != "ok" {
        return Err(format!("run {id} of {} ended `{status}`: its final state is not on an attractor", path.display()));
    }
    let mut state = [0.0; 16];
    for (k, v) in y.iter().enumerate() {
        state[k] = v.ok_or_else(|| format!("run {id} of {} has no final x{}", path.display(), k + 1))?;
    }
    let plan = key_value_metadata(&path)?.into_iter().find(|(k, _)| k == "plan_fingerprint").map(|(_, v)| v).unwrap_or_default();
    let by = if matches!(r.run, RunKey::Id(_)) { String::new() } else { format!(" ({what})") };
    let source = format!("{} run_id {id}{by}, M = {mach}, plan {plan}", r.sweep);
    Ok((RunFinal { state, tau_v, source }, mach, period_k))
}
