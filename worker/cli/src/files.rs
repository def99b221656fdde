//! Reading inputs: the only place the CLI touches files it is given.

use std::path::{Path, PathBuf};

/// A file's path (as given) and text.
pub struct InputFile {
    /// The path as given on the command line (shown in diagnostics).
    pub name: String,
    /// The text.
    pub text: String,
}

/// Why a file could not be read.
#[derive(Debug)]
pub struct ReadError {
    /// Which file.
    pub path: PathBuf,
    /// What went wrong.
    pub source: std::io::Error,
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot read `{}`: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for ReadError {}

/// Reads a UTF-8 text file; bytes that are not UTF-8 become U+FFFD, which the checker
/// reports at its place (`invalid_character`), so two names cannot silently collide.
pub fn read(path: &Path) -> Result<InputFile, ReadError> {
    let bytes =
        std::fs::read(path).map_err(|source| ReadError { path: path.to_path_buf(), source })?;
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
    };
    Ok(InputFile { name: path.display().to_string(), text })
}
