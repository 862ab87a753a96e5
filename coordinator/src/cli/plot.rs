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
    match figures::draw_all(&folder) {
        Ok(drawn) => {
            crate::outln!("drew {} in {}", drawn.join(", "), a.out.display());
            Ok(())
        }
        // A folder that is not (yet) a sweep's is left as it was found: no lock file or
        // journal folder of ours in it.
        Err(e) => {
            folder.abandon();
            Err(e)
        }
    }
}
