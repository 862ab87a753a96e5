//! `lbsweep plot OUTDIR`: redraw a sweep folder's figures from its Parquet tables.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use crate::output::folder::OutputFolder;
use crate::sweep::figures;

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A folder written by `lbsweep run`.
    pub out: PathBuf,
}

pub fn run(a: PlotArgs) -> Result<(), CliError> {
    let folder = OutputFolder::existing(&a.out)?;
    let drawn = figures::draw_all(&folder)?;
    crate::outln!("drew {} in {}", drawn.join(", "), a.out.display());
    Ok(())
}
