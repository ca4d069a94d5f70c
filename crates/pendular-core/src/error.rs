//! The error types of the core. Every fallible public function returns one of them, and
//! each says what the user can do about it:
//!
//! - [`InvalidInput`]: a bad value (the parameter, its value and the valid range);
//! - [`Error::Io`]: the operating system refused a file operation (the path and the
//!   `std::io::Error`, kept so its kind, e.g. not found, reaches the caller);
//! - [`Error::Corrupt`]: a file was read but is not what it claims (the file and what is
//!   wrong: a checksum, a truncation, a field the constructors refuse);
//! - [`Error::Numerical`]: a run went unstable ([`NumericalTrouble`]: the step, the
//!   particle or pair, the quantity, its value and limit, and how to fix it).
//!
//! The bindings map them to Python's `ValueError`, `FileNotFoundError`/`OSError`,
//! `pendular.CorruptFileError` and `pendular.SimulationError`.
use std::fmt;
use std::path::{Path, PathBuf};

/// A bad value. The message names the parameter, its value and the valid range; the
/// bindings turn it into a Python `ValueError`.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidInput {
    /// Name of the offending parameter, as the user spelled it.
    pub parameter: String,
    /// Human-readable message: value and valid range.
    pub message: String,
}

impl InvalidInput {
    /// Build an error for `parameter` with a message that gives its value and valid range.
    pub fn new(parameter: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            parameter: parameter.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for InvalidInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.parameter, self.message)
    }
}

impl std::error::Error for InvalidInput {}

/// Where and why a run went unstable, with the limit it crossed and the usual fix.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericalTrouble {
    /// Step count at which the check failed.
    pub step: u64,
    /// The particle (`"particle 12"`, user id) or pair (`"pair 3-17"`) concerned, or
    /// `"cell"` / `"the sample"` when no single one is.
    pub item: String,
    /// The quantity checked, with its unit (`"displacement in one step [m]"`).
    pub quantity: String,
    /// Its value.
    pub value: f64,
    /// The limit it crossed (same unit).
    pub limit: f64,
    /// How to fix it (a smaller time step, a softer contact, ...).
    pub hint: String,
}

impl fmt::Display for NumericalTrouble {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "the simulation went unstable at step {}: ", self.step)?;
        if self.value.is_finite() {
            write!(
                f,
                "{} of {} is {:.4e}, beyond the limit {:.4e}",
                self.quantity, self.item, self.value, self.limit
            )?;
        } else {
            write!(
                f,
                "{} of {} is {} (not finite)",
                self.quantity, self.item, self.value
            )?;
        }
        write!(f, "; {}", self.hint)
    }
}

/// Any error of the core (see the module documentation).
#[derive(Debug)]
pub enum Error {
    /// A bad value: parameter, value, valid range.
    Invalid(InvalidInput),
    /// A file operation failed.
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A file is not a valid file of its kind.
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        what: String,
    },
    /// A run went unstable.
    Numerical(NumericalTrouble),
}

impl Error {
    /// A corrupt-file error for `path`.
    pub fn corrupt(path: &Path, what: impl Into<String>) -> Self {
        Self::Corrupt {
            path: path.to_path_buf(),
            what: what.into(),
        }
    }
    /// An I/O error for `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Invalid(e) => e.fmt(f),
            Self::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Self::Corrupt { path, what } => {
                write!(
                    f,
                    "{}: corrupt or not a pendular file: {what}",
                    path.display()
                )
            }
            Self::Numerical(t) => t.fmt(f),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } => Some(source),
            Self::Invalid(e) => Some(e),
            _ => None,
        }
    }
}

impl From<InvalidInput> for Error {
    fn from(e: InvalidInput) -> Self {
        Self::Invalid(e)
    }
}

impl From<NumericalTrouble> for Error {
    fn from(t: NumericalTrouble) -> Self {
        Self::Numerical(t)
    }
}
