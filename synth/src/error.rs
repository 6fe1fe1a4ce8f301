//! Errors of weft-synth: bad images and bad parameters, each one line.

use std::path::PathBuf;

/// Anything that stops a synthesis.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file that cannot be read, decoded or written.
    #[error("{}: {}", escape(&file.display().to_string()), escape(msg))]
    File {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// A parameter out of range or inconsistent with the exemplar.
    #[error("{}", escape(.0))]
    Param(String),
}

/// Results of weft-synth.
pub type Result<T> = std::result::Result<T, Error>;

/// `s` with every control character (newline, tab, escape, DEL, C1 controls) written as a Rust
/// escape (`\n`, `\u{1b}`), so that a message echoing a file name or a file's bytes stays one
/// line and cannot drive the terminal.
pub fn escape(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_owned();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(super::escape("a\nb\x1b[31m\t"), "a\\nb\\u{1b}[31m\\t");
        assert_eq!(super::escape("plain é"), "plain é");
    }
}
