//! The one error type of screen-file loading: it names the file, the key and (where the TOML
//! parser gives a position) the line, and says what was expected with its unit, so a bad value
//! can be found without reading code. It is the vehicle files' error type
//! ([`rigsim_vehicle::LoadError`]): every rigsim data file reports its problems the same way.

/// A screen file could not be read, parsed or failed validation.
pub type ScreenFileError = rigsim_vehicle::LoadError;
