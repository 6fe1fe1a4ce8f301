//! Errors of weft-synth: bad images and bad parameters, each one line.

use std::path::PathBuf;

/// Anything that stops a synthesis.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file that cannot be read, decoded or written.
    #[error("{}: {msg}", file.display())]
    File {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// A parameter out of range or inconsistent with the exemplar.
    #[error("{0}")]
    Param(String),
}

/// Results of weft-synth.
pub type Result<T> = std::result::Result<T, Error>;
