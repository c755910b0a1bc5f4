//! Status codes, the thread's last error message, and the one panic boundary every export runs
//! behind. This is the only place where [`Error`] becomes a status code.

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::error::{Error, Result};

/// Result of every fallible function. 0 is success; values are never renumbered.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OceanNavStatus {
    /// Success.
    Ok = 0,
    /// A required pointer argument was NULL.
    NullPointer = 1,
    /// An argument is out of range: NaN or infinite, negative speed or dt, unknown kind code.
    InvalidArgument = 2,
    /// An output buffer is too small; the size needed was written to the `needed` argument.
    BufferTooSmall = 3,
    /// A Rust panic was caught at the boundary (a bug: please report it with the message).
    Panic = 4,
    /// A file does not exist or cannot be opened.
    FileNotFound = 5,
    /// A file is not of the expected format, or is truncated or corrupt.
    MalformedFile = 6,
    /// A variable or dimension the file should have is missing.
    MissingVariable = 7,
    /// Grids or arrays whose shapes do not fit together.
    GridMismatch = 8,
    /// Valid input this library does not support (e.g. an unknown calendar).
    Unsupported = 9,
    /// A selection (time window, box) selects nothing, or the data is all fill.
    EmptySelection = 10,
    /// A point or time lies outside the field's domain.
    OutsideDomain = 11,
    /// A point lies on land or inside an obstacle.
    OnLand = 12,
    /// A solver stopped before meeting its tolerance; results are the best found.
    NotConverged = 13,
    /// The goal cannot be reached within the horizon.
    Unreachable = 14,
    /// The ONNX Runtime library could not be loaded, or is too old.
    RuntimeUnavailable = 15,
    /// A model does not match the ocean-nav policy contract.
    ModelContract = 16,
    /// ONNX Runtime failed while running the model.
    InferenceFailed = 17,
    /// An internal invariant failed (a bug).
    Internal = 18,
    /// The request would need more memory or work than a documented limit allows (the memory
    /// limit of `ocean_nav_set_memory_limit`, or a count limit named in the message).
    TooLarge = 19,
}

impl OceanNavStatus {
    /// Every status, for tests and tables.
    ///
    /// cbindgen:ignore
    pub const ALL: [OceanNavStatus; 20] = [
        OceanNavStatus::Ok,
        OceanNavStatus::NullPointer,
        OceanNavStatus::InvalidArgument,
        OceanNavStatus::BufferTooSmall,
        OceanNavStatus::Panic,
        OceanNavStatus::FileNotFound,
        OceanNavStatus::MalformedFile,
        OceanNavStatus::MissingVariable,
        OceanNavStatus::GridMismatch,
        OceanNavStatus::Unsupported,
        OceanNavStatus::EmptySelection,
        OceanNavStatus::OutsideDomain,
        OceanNavStatus::OnLand,
        OceanNavStatus::NotConverged,
        OceanNavStatus::Unreachable,
        OceanNavStatus::RuntimeUnavailable,
        OceanNavStatus::ModelContract,
        OceanNavStatus::InferenceFailed,
        OceanNavStatus::Internal,
        OceanNavStatus::TooLarge,
    ];

    /// The status an error maps to.
    pub fn of(error: &Error) -> Self {
        match error {
            Error::InvalidArgument(_) => OceanNavStatus::InvalidArgument,
            Error::NullPointer(_) => OceanNavStatus::NullPointer,
            Error::BufferTooSmall { .. } => OceanNavStatus::BufferTooSmall,
            Error::FileNotFound { .. } => OceanNavStatus::FileNotFound,
            Error::Format { .. } => OceanNavStatus::MalformedFile,
            Error::MissingVariable { .. } => OceanNavStatus::MissingVariable,
            Error::GridMismatch { .. } => OceanNavStatus::GridMismatch,
            Error::Unsupported(_) => OceanNavStatus::Unsupported,
            Error::EmptySelection(_) => OceanNavStatus::EmptySelection,
            Error::OutsideDomain(_) => OceanNavStatus::OutsideDomain,
            Error::OnLand(_) => OceanNavStatus::OnLand,
            Error::NotConverged(_) => OceanNavStatus::NotConverged,
            Error::Unreachable(_) => OceanNavStatus::Unreachable,
            Error::RuntimeUnavailable(_) => OceanNavStatus::RuntimeUnavailable,
            Error::ModelContract(_) => OceanNavStatus::ModelContract,
            Error::Inference(_) => OceanNavStatus::InferenceFailed,
            Error::Internal(_) => OceanNavStatus::Internal,
            Error::TooLarge(_) => OceanNavStatus::TooLarge,
        }
    }

    /// A static, NUL-terminated description.
    pub fn description(self) -> &'static CStr {
        match self {
            OceanNavStatus::Ok => c"ok",
            OceanNavStatus::NullPointer => c"a required pointer argument was NULL",
            OceanNavStatus::InvalidArgument => c"invalid argument",
            OceanNavStatus::BufferTooSmall => c"output buffer too small",
            OceanNavStatus::Panic => c"internal panic caught at the C boundary",
            OceanNavStatus::FileNotFound => c"file not found or not readable",
            OceanNavStatus::MalformedFile => c"malformed or unsupported file",
            OceanNavStatus::MissingVariable => c"missing variable in file",
            OceanNavStatus::GridMismatch => c"inconsistent grid shapes",
            OceanNavStatus::Unsupported => c"unsupported input",
            OceanNavStatus::EmptySelection => c"selection is empty",
            OceanNavStatus::OutsideDomain => c"outside the field's domain",
            OceanNavStatus::OnLand => c"on land or inside an obstacle",
            OceanNavStatus::NotConverged => c"solver did not converge",
            OceanNavStatus::Unreachable => c"goal unreachable within the horizon",
            OceanNavStatus::RuntimeUnavailable => c"ONNX Runtime library unavailable",
            OceanNavStatus::ModelContract => c"model does not match the ocean-nav policy contract",
            OceanNavStatus::InferenceFailed => c"inference failed",
            OceanNavStatus::Internal => c"internal error",
            OceanNavStatus::TooLarge => c"request exceeds a documented size or memory limit",
        }
    }
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Records `message` as the calling thread's last error.
pub(crate) fn set_last_error(message: &str) {
    let clean: String = message.chars().map(|c| if c == '\0' { '?' } else { c }).collect();
    let c_message = CString::new(clean).unwrap_or_default();
    LAST_ERROR.with(|slot| *slot.borrow_mut() = c_message);
}

/// Copies the calling thread's last error into `buf` (NUL-terminated). `needed` receives the
/// buffer size the whole message needs, NUL included.
pub(crate) fn copy_last_error(buf: *mut c_char, len: usize, needed: *mut usize) -> OceanNavStatus {
    LAST_ERROR.with(|slot| {
        let message = slot.borrow();
        let bytes = message.as_bytes_with_nul();
        if !needed.is_null() {
            // SAFETY: the caller passes a valid pointer or NULL, checked above.
            unsafe { *needed = bytes.len() };
        }
        if buf.is_null() || len < bytes.len() {
            return if buf.is_null() && len > 0 { OceanNavStatus::NullPointer } else { OceanNavStatus::BufferTooSmall };
        }
        // SAFETY: `buf` holds at least `len >= bytes.len()` bytes, as the caller promises.
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr().cast::<c_char>(), buf, bytes.len()) };
        OceanNavStatus::Ok
    })
}

/// Runs `body` behind the panic boundary: an error becomes its status and the thread's last
/// error message; a panic becomes [`OceanNavStatus::Panic`], never an abort across the ABI.
pub(crate) fn guard(function: &str, body: impl FnOnce() -> Result<()>) -> OceanNavStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => OceanNavStatus::Ok,
        Ok(Err(error)) => {
            set_last_error(&format!("{function}: {error}"));
            OceanNavStatus::of(&error)
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic payload".to_string());
            set_last_error(&format!("{function}: internal panic: {what}"));
            OceanNavStatus::Panic
        }
    }
}

/// Like [`guard`] for functions that return a value rather than a status; `fallback` is
/// returned on error or panic.
pub(crate) fn guard_value<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn last_error() -> String {
        let mut needed = 0usize;
        let _ = copy_last_error(std::ptr::null_mut(), 0, &mut needed);
        let mut buf = vec![0 as c_char; needed];
        assert_eq!(copy_last_error(buf.as_mut_ptr(), buf.len(), &mut needed), OceanNavStatus::Ok);
        // SAFETY: copy_last_error wrote a NUL-terminated string into buf.
        unsafe { CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned()
    }

    #[test]
    fn a_panic_becomes_a_status_not_an_abort() {
        let status = guard("ocean_nav_test", || panic!("boom {}", 42));
        assert_eq!(status, OceanNavStatus::Panic);
        assert!(last_error().contains("boom 42"));
        let status = guard("ocean_nav_test", || -> Result<()> { panic!("static boom") });
        assert_eq!(status, OceanNavStatus::Panic);
        assert!(last_error().contains("static boom"));
    }

    #[test]
    fn errors_carry_status_and_message() {
        let status = guard("ocean_nav_f", || Err(Error::invalid("speed must be > 0")));
        assert_eq!(status, OceanNavStatus::InvalidArgument);
        assert_eq!(last_error(), "ocean_nav_f: invalid argument: speed must be > 0");
    }

    #[test]
    fn small_buffer_reports_the_size_needed() {
        set_last_error("twelve chars");
        let mut needed = 0usize;
        let mut small = [0 as c_char; 4];
        assert_eq!(copy_last_error(small.as_mut_ptr(), small.len(), &mut needed), OceanNavStatus::BufferTooSmall);
        assert_eq!(needed, 13);
    }

    #[test]
    fn status_codes_never_move() {
        // Published values: appended, never renumbered.
        let published =
            [(OceanNavStatus::Ok, 0), (OceanNavStatus::ModelContract, 16), (OceanNavStatus::Internal, 18), (OceanNavStatus::TooLarge, 19)];
        for (s, code) in published {
            assert_eq!(s as i32, code);
        }
        for (i, s) in OceanNavStatus::ALL.iter().enumerate() {
            assert_eq!(*s as i32, i as i32);
            assert!(!s.description().to_bytes().is_empty());
        }
    }
}
