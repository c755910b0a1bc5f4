//! The library's error type. Every fallible Rust function returns [`Result`]; the C API maps each
//! variant to one [`crate::ffi::OceanNavStatus`] code in exactly one place (`ffi::status`).

use std::path::PathBuf;

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong, as values.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An argument is out of its documented range (negative speed, NaN, zero dt, ...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// A required pointer was NULL (C API only).
    #[error("null pointer: `{0}` must not be NULL")]
    NullPointer(&'static str),
    /// A caller-provided buffer cannot hold the result; `needed` elements are required.
    #[error("buffer too small: {what} needs {needed} elements, {given} given")]
    BufferTooSmall { what: &'static str, needed: usize, given: usize },
    /// A file does not exist or cannot be opened.
    #[error("cannot open {}: {message}", path.display())]
    FileNotFound { path: PathBuf, message: String },
    /// A file exists but is not what it should be (not NetCDF, truncated, corrupt, not ONNX).
    #[error("{}: malformed file: {message}", path.display())]
    Format { path: PathBuf, message: String },
    /// A variable or dimension the chosen convention needs is missing from the file.
    #[error("{}: missing variable: {message}", path.display())]
    MissingVariable { path: PathBuf, message: String },
    /// Grids or arrays whose shapes do not fit together.
    #[error("{}: inconsistent grid: {message}", path.display())]
    GridMismatch { path: PathBuf, message: String },
    /// Valid input that this library does not support (an unknown calendar, say).
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A selection (time window, bounding box, crop) that selects nothing, or data that is all fill.
    #[error("empty selection: {0}")]
    EmptySelection(String),
    /// A point (start, goal, query) outside the field's domain or time range.
    #[error("outside the domain: {0}")]
    OutsideDomain(String),
    /// A point (start, goal) on land or inside an obstacle.
    #[error("on land: {0}")]
    OnLand(String),
    /// An iterative solver stopped without meeting its tolerance.
    #[error("not converged: {0}")]
    NotConverged(String),
    /// The goal cannot be reached within the horizon.
    #[error("unreachable: {0}")]
    Unreachable(String),
    /// The ONNX Runtime library could not be found or is too old.
    #[error("ONNX Runtime unavailable: {0}")]
    RuntimeUnavailable(String),
    /// A model whose inputs, outputs or `ocean_nav.policy` metadata do not match the contract.
    #[error("model contract violated: {0}")]
    ModelContract(String),
    /// Inference failed inside ONNX Runtime.
    #[error("inference failed: {0}")]
    Inference(String),
    /// A request whose memory or work would exceed a documented limit (see `crate::limits`).
    #[error("too large: {0}")]
    TooLarge(String),
    /// A panic was caught at the C boundary, or an internal invariant broke.
    #[error("internal error: {0}")]
    Internal(String),
}

impl Error {
    /// Shorthand for [`Error::InvalidArgument`].
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::InvalidArgument(message.into())
    }
}

/// Fails with [`Error::InvalidArgument`] unless `value` is finite.
pub fn ensure_finite(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(format!("{name} must be finite, got {value}")))
    }
}

/// Fails with [`Error::InvalidArgument`] unless `value` is finite and strictly positive.
pub fn ensure_positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(format!("{name} must be finite and > 0, got {value}")))
    }
}

/// Fails with [`Error::InvalidArgument`] unless `value` is finite and not negative.
pub fn ensure_non_negative(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(format!("{name} must be finite and >= 0, got {value}")))
    }
}
