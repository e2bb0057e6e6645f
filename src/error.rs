//! The one error type of the core. Every fallible public function returns [`Result`]; the binding layer maps
//! [`Error::InvalidArgument`] to Python's `ValueError` and the rest to `ValueError` or `RuntimeError`.

use std::fmt;

/// What went wrong, always naming the argument or the stage at fault.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// An input is out of its domain: `name` is the argument as the user spells it.
    InvalidArgument { name: String, reason: String },
    /// A numerical stage failed on valid input (singular matrix, divergence, no convergence).
    Numerical(String),
}

impl Error {
    /// `Error::InvalidArgument` for argument `name`.
    pub fn arg(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidArgument {
            name: name.into(),
            reason: reason.into(),
        }
    }

    /// `Error::Numerical` with a message.
    pub fn numerical(msg: impl Into<String>) -> Self {
        Error::Numerical(msg.into())
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidArgument { name, reason } => write!(f, "{name}: {reason}"),
            Error::Numerical(msg) => write!(f, "{msg}"),
        }
    }
}

impl std::error::Error for Error {}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks shared by many entry points. Each names the argument in its error.
pub mod check {
    use super::{Error, Result};

    /// `value` must be finite and > 0.
    pub fn positive(name: &str, value: f64) -> Result<f64> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(Error::arg(name, format!("must be finite and > 0, got {value}")))
        }
    }

    /// `value` must be finite and ≥ 0.
    pub fn non_negative(name: &str, value: f64) -> Result<f64> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(Error::arg(name, format!("must be finite and >= 0, got {value}")))
        }
    }

    /// `value` must be finite.
    pub fn finite(name: &str, value: f64) -> Result<f64> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(Error::arg(name, format!("must be finite, got {value}")))
        }
    }

    /// Every sample finite; the error gives the first bad index.
    pub fn all_finite(name: &str, values: &[f64]) -> Result<()> {
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(Error::arg(
                name,
                format!("contains a non-finite value ({}) at index {i}", values[i]),
            )),
        }
    }

    /// Strictly increasing and finite; the error gives the first offending index.
    pub fn strictly_increasing(name: &str, values: &[f64]) -> Result<()> {
        all_finite(name, values)?;
        match values.windows(2).position(|w| w[1] <= w[0]) {
            None => Ok(()),
            Some(i) => Err(Error::arg(
                name,
                format!(
                    "must be strictly increasing; value at index {} ({}) is not above index {i} ({})",
                    i + 1,
                    values[i + 1],
                    values[i]
                ),
            )),
        }
    }
}
