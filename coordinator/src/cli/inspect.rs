//! `lbsweep inspect OUTDIR`: the tables of an output folder, their schemas, row counts and
//! provenance (version, model and plan fingerprints, the sweep), and the journal's state,
//! with the process running or serving its sweep, if one holds the folder.

use std::path::PathBuf;

use clap::Args;

use super::Error;
use crate::output::read::ReadTable;

#[derive(Debug, Args)]
pub struct InspectArgs {
    /// A folder written by `lbsweep run` or `lbsweep simulate`.
    pub out: PathBuf,
    /// Also print the sweep file stored in the metadata.
    #[arg(long)]
    pub toml: bool,
}

pub fn run(a: InspectArgs) -> Result<(), Error> {
    let rd = std::fs::read_dir(&a.out).map_err(|e| Error::Input(format!("{}: {e}", a.out.display())))?;
    let mut files: Vec<PathBuf> =
        rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "parquet")).collect();
    files.sort();
    let journal = a.out.join(crate::output::folder::JOURNAL);
    let segments = crate::engine::journal::segments(&journal);
    // A stamped journal without a segment yet is a sweep that has finished no task (being
    // run or served, issue 32): shown as such, not as a folder without a journal.
    let stamped = crate::output::folder::journal_stamp(&a.out).is_some();
    if files.is_empty() && segments.is_empty() && !stamped {
        return Err(Error::Input(format!("{} holds no .parquet tables and no journal", a.out.display())));
    }
    let mut toml = None;
    for f in &files {
        let crate::output::read::Footer { schema, metadata, rows } = ReadTable::footer(f).map_err(Error::Input)?;
        crate::outln!("{} ({rows} rows)", f.file_name().unwrap_or_default().to_string_lossy());
        for field in schema.fields() {
            crate::outln!("  {:<26} {}{}", field.name(), field.data_type(), if field.is_nullable() { " (nullable)" } else { "" });
        }
        for (k, v) in &metadata {
            if k == "ARROW:schema" {
                continue; // arrow-rs's own copy of the schema printed above
            }
            if k == "sweep_toml" || k == "spec" {
                toml.get_or_insert_with(|| v.clone());
                continue;
            }
            crate::outln!("  meta {k} = {v}");
        }
    }
    if !segments.is_empty() || stamped {
        journal_progress(&journal, &segments)?;
    }
    if a.toml
        && let Some(t) = toml
    {
        crate::outln!("--- sweep ---\n{t}");
    }
    Ok(())
}

/// The journal's state: the finished tasks of the sweep its stamp names (each task once,
/// whatever copies of its record the segments hold), and what else is there.
fn journal_progress(journal: &std::path::Path, segments: &[(u64, PathBuf)]) -> Result<(), Error> {
    use crate::engine::journal::{Piece, scan};
    let out = journal.parent().unwrap_or(journal);
    let stamp = crate::output::folder::journal_stamp(out);
    let (plan, model, total) = stamp.as_deref().map(crate::output::folder::stamp_parts).unwrap_or(("", "", None));
    let mut tasks = std::collections::BTreeSet::new();
    let (mut bytes, mut damaged, mut foreign, mut repeated) = (0u64, 0usize, 0usize, 0usize);
    for (_, p) in segments {
        let b = std::fs::read(p).map_err(|e| Error::Input(format!("{}: {e}", p.display())))?;
        bytes += b.len() as u64;
        for piece in scan(&b) {
            let Piece::Record { at, len } = piece else {
                damaged += 1;
                continue;
            };
            let Ok((h, body, _)) = lbsweep::record::parse(&b[at..at + len]) else { continue };
            let ours = format!("{:016x}", h.plan) == plan && format!("{:016x}", h.model) == model;
            match lbsweep::codec::decode_prefix::<u64>(body) {
                Ok(id) if ours && total.is_none_or(|t| id < t as u64) => repeated += !tasks.insert(id) as usize,
                _ => foreign += 1,
            }
        }
    }
    let mut notes = Vec::new();
    if foreign > 0 {
        notes.push(format!("{foreign} records of another sweep or build (moved aside by the next run)"));
    }
    if repeated > 0 {
        notes.push(format!("{repeated} repeated records (dropped by the next run)"));
    }
    if damaged > 0 {
        notes.push(format!("{damaged} damaged records (recomputed by the next run)"));
    }
    let of = total.map(|t| format!(" of {t}")).unwrap_or_default();
    let held = crate::output::folder::lock_holder(out);
    if let Some(who) = &held {
        notes.push(format!("the folder is in use by {who}: its sweep is being run or served"));
    }
    let stored = if segments.is_empty() {
        " (no segment yet)".to_string()
    } else {
        format!(", in {} segments ({bytes} bytes)", segments.len())
    };
    crate::outln!(
        "journal: {}{of} tasks finished{stored} in {}{}",
        tasks.len(),
        journal.display(),
        if notes.is_empty() { String::new() } else { format!("; {}", notes.join("; ")) }
    );
    Ok(())
}
