//! gearoma: order-based operational modal analysis of planetary gearboxes.
//!
//! The core is binding-free: `model`, `sim`, `signal`, `modal` and `calibrate` know nothing of Python. The `py` module,
//! compiled only with the `python` feature, converts NumPy arrays and maps [`Error`] to Python exceptions.

pub mod calibrate;
pub mod error;
pub mod limits;
pub mod modal;
pub mod model;
pub mod named;
pub mod options;
pub mod parallel;
pub mod signal;
pub mod sim;

#[cfg(feature = "python")]
mod py;

pub use error::{Error, Result};

/// The crate version, which is also the Python package's `__version__`.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
