//! Load errors that name the file, the place in it, the unit and what was expected.

use std::path::PathBuf;

/// Why a track file could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    /// The file could not be read from disk.
    #[error("{file}: cannot read track file: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML or has a field of the wrong type / an unknown field.
    /// The message from the TOML parser names the line and column.
    #[error("{file}: {message}")]
    Syntax { file: PathBuf, message: String },
    /// A value is present and well-typed but not acceptable.
    #[error("{file}: {location}: {message}")]
    Invalid {
        file: PathBuf,
        /// Where in the file, e.g. `segment[3] (arc)` or `kerb[0]`.
        location: String,
        /// What was wrong, with the unit and what was expected.
        message: String,
    },
}

impl TrackError {
    pub(crate) fn invalid(
        file: &std::path::Path,
        location: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        TrackError::Invalid {
            file: file.to_path_buf(),
            location: location.into(),
            message: message.into(),
        }
    }
}
