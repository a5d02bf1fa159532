//! The one error type of screen-file loading: it names the file, the key and (where the TOML
//! parser gives a position) the line, and says what was expected with its unit, so a bad value
//! can be found without reading code.

use std::fmt;
use std::path::PathBuf;

/// A screen file could not be read, parsed or failed validation.
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenFileError {
    /// The file that holds the problem.
    pub file: PathBuf,
    /// Dotted TOML key of the offending value, e.g. `screen.radius_m`, when known.
    pub key: Option<String>,
    /// 1-based line of the offending value, when the parser gave its position.
    pub line: Option<usize>,
    /// What is wrong and what was expected (units included).
    pub message: String,
}

impl fmt::Display for ScreenFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        write!(f, ": ")?;
        if let Some(key) = &self.key {
            write!(f, "key `{key}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for ScreenFileError {}
