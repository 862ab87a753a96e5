//! A `base` taken from another sweep's output: which run it names, what the caller
//! found for it, and the resolver that reads it (the coordinator reads `runs.parquet`;
//! the library reads no tables).

/// A run of another sweep's output, named by a `base` table.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRef {
    /// The output folder, as the sweep file writes it (`out/NAME`).
    pub sweep: String,
    pub run: RunKey,
}

/// Which run of that output.
#[derive(Debug, Clone, PartialEq)]
pub enum RunKey {
    Id(u64),
    Label(String),
}

/// What the caller found for a [`RunRef`]: the run's final state x1 … x16, its final τ_v
/// if the table has one, and a description of the source (recorded in the plan).
#[derive(Debug, Clone, PartialEq)]
pub struct RunFinal {
    pub state: [f64; 16],
    pub tau_v: Option<f64>,
    pub source: String,
}

/// Reads the final state of a run of another sweep's output.
pub type BaseResolver<'a> = &'a dyn Fn(&RunRef) -> Result<RunFinal, String>;

/// The resolver of [`super::spec::SweepSpec::parse`]: the library reads no tables.
pub fn no_outputs(r: &RunRef) -> Result<RunFinal, String> {
    Err(format!(
        "a base from another sweep's output ({}) is read from that folder's runs.parquet by the lbsweep command, not by the library",
        r.sweep
    ))
}
