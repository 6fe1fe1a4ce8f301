//! The one error type of the library: every variant prints as one line naming the file.

use std::path::{Path, PathBuf};

/// What went wrong loading or rendering a scene; `Display` is a single line.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A problem at a known line and column of a text file (TOML syntax, unknown key, bad value).
    #[error("{}:{line}:{col}: {msg}", escape_path(file))]
    At {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What is wrong.
        msg: String,
    },
    /// A problem with a file as a whole (missing, unreadable, corrupt, inconsistent).
    #[error("{}: {msg}", escape_path(file))]
    File {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// An image that could not be loaded.
    #[error(transparent)]
    Image(#[from] crate::texture::ImageError),
    /// A bad option or argument (not tied to a file).
    #[error("{}", escape(.0))]
    Usage(String),
}

impl Error {
    /// A whole-file error.
    pub fn file(file: &Path, msg: impl Into<String>) -> Self {
        Error::File {
            file: file.to_owned(),
            msg: one_line(&msg.into()),
        }
    }

    /// An error at byte `offset` of `src` (the text of `file`).
    pub fn at_offset(file: &Path, src: &str, offset: usize, msg: impl Into<String>) -> Self {
        let (line, col) = line_col(src, offset);
        Error::At {
            file: file.to_owned(),
            line,
            col,
            msg: one_line(&msg.into()),
        }
    }
}

/// 1-based line and column of byte `offset` in `src`.
pub fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Collapses a multi-line message to one line, escaping any other control characters.
pub fn one_line(s: &str) -> String {
    escape(&s.split_whitespace().collect::<Vec<_>>().join(" "))
}

pub use weft_synth::error::escape;

/// A path for a message: control characters (a newline in a file name) escaped.
pub fn escape_path(p: &Path) -> String {
    escape(&p.display().to_string())
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
