//! The sweep layer's error: whether the user's input (the sweep file, the output folder,
//! a message from the network) is at fault or lbsweep itself. The CLI maps it to the exit
//! code; nothing below the CLI knows about exit codes.

/// A sweep that could not go on.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The input is wrong: the sweep file, the output folder, the command's options.
    #[error("{0}")]
    Input(String),
    /// Something failed that should not have (a write to a folder we own, a bug).
    #[error("{0}")]
    Internal(String),
}

impl SweepError {
    pub fn input(e: impl std::fmt::Display) -> Self {
        SweepError::Input(e.to_string())
    }
    pub fn internal(e: impl std::fmt::Display) -> Self {
        SweepError::Internal(e.to_string())
    }
    /// An I/O failure on `path` while doing `what`.
    pub fn io(what: &str, path: &std::path::Path, e: std::io::Error) -> Self {
        SweepError::Internal(format!("{what} {}: {e}", path.display()))
    }
}
