//! `lbsweep plot OUTDIR`: redraw a sweep folder's figures from its Parquet tables.

use std::path::PathBuf;

use clap::Args;

use super::Error;
use crate::figures;
use crate::output::folder::OutputFolder;

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A folder written by `lbsweep run`.
    pub out: PathBuf,
}

pub fn run(a: PlotArgs) -> Result<(), Error> {
    let folder = OutputFolder::existing(&a.out)?;
    let drawn = figures::draw_all(&folder)?;
    crate::outln!("drew {} in {}", drawn.join(", "), a.out.display());
    Ok(())
}
