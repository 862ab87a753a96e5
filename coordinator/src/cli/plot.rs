//! `lbsweep plot OUTDIR`: redraw a sweep folder's figures from its Parquet tables.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use crate::sweep::figures;

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A folder written by `lbsweep run`.
    pub out: PathBuf,
}

pub fn run(a: PlotArgs) -> Result<(), CliError> {
    if !a.out.is_dir() {
        return Err(CliError::Input(format!("{} is not a folder", a.out.display())));
    }
    let drawn = figures::draw_all(&a.out)?;
    crate::outln!("drew {} in {}", drawn.join(", "), a.out.display());
    Ok(())
}
