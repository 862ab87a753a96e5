//! The coordinator's one error type, for every layer: whether the user's input (the
//! command's options, the sweep file, the output folder, a message from the network) is at
//! fault or lbsweep itself. The CLI maps it to the exit code (2 and 1); nothing below the
//! CLI knows about exit codes.

/// A command or a sweep that could not go on.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The input is wrong: the sweep file, the output folder, the command's options.
    #[error("{0}")]
    Input(String),
    /// Something failed that should not have (a write to a folder we own, a bug).
    #[error("{0}")]
    Internal(String),
}

impl Error {
    pub fn input(e: impl std::fmt::Display) -> Self {
        Error::Input(e.to_string())
    }
    pub fn internal(e: impl std::fmt::Display) -> Self {
        Error::Internal(e.to_string())
    }
    /// An I/O failure on `path` while doing `what`.
    pub fn io(what: &str, path: &std::path::Path, e: std::io::Error) -> Self {
        Error::Internal(format!("{what} {}: {e}", path.display()))
    }
}
