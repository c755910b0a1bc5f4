//! The C ABI: a thin skin over the Rust API.
//!
//! Conventions (see `include/ocean_nav.h`): every fallible function returns an
//! [`OceanNavStatus`]; out-parameters are written only on success; handles are opaque, made by
//! `ocean_nav_X_new`/`_load` and released by `ocean_nav_X_free` (NULL accepted); arrays are
//! `(pointer, length)` pairs; every export runs behind one panic boundary ([`status::guard`]).
//! Handles are made, borrowed and freed through [`handle`]; file paths from C follow one rule
//! ([`handle::path_from_c`]: non-empty NUL-terminated UTF-8).
//!
//! ABI evolution ([`abi`]): option and info structs start with `uint32_t struct_size` and grow
//! only by appending fields; an export refuses a size it does not know with
//! `INVALID_ARGUMENT`; each growth bumps the minor version and keeps the older sizes accepted
//! (listed in the struct's `Versioned::OLDER_SIZES`); a breaking change bumps the major version.

pub mod abi;
pub mod field;
// The field calls of later work live beside `field`'s own, under `ffi/field/`; their old paths stay.
pub use field::{arrays, batch, forecast, netcdf};
pub mod glider;
pub mod handle;
pub mod limits;
pub mod mission;
pub mod planner;
pub mod policy;
pub mod reachability;
pub mod status;
pub mod export;

use std::ffi::c_char;

pub use abi::ocean_nav_struct_size;
pub use arrays::*;
pub use batch::*;
pub use export::*;
pub use field::*;
pub use forecast::*;
pub use glider::*;
pub use limits::*;
pub use mission::*;
pub use netcdf::*;
pub use planner::*;
pub use policy::*;
pub use reachability::*;
pub use status::OceanNavStatus;

use crate::error::{Error, Result};

/// Major version of the library (matches `ocean_nav_version()`).
pub const OCEAN_NAV_VERSION_MAJOR: u32 = 0;
/// Minor version of the library.
pub const OCEAN_NAV_VERSION_MINOR: u32 = 3;
/// Patch version of the library.
pub const OCEAN_NAV_VERSION_PATCH: u32 = 0;

/// The library's version as a static NUL-terminated string, "MAJOR.MINOR.PATCH".
#[no_mangle]
pub extern "C" fn ocean_nav_version() -> *const c_char {
    static VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    VERSION.as_ptr().cast()
}

/// A static NUL-terminated description of a status code ("unknown status" for codes this
/// version does not know).
#[no_mangle]
pub extern "C" fn ocean_nav_status_str(status: i32) -> *const c_char {
    status::guard_value(c"unknown status".as_ptr(), || {
        OceanNavStatus::ALL.get(status as usize).filter(|_| status >= 0).map_or(c"unknown status".as_ptr(), |s| s.description().as_ptr())
    })
}

/// Copies the calling thread's last error message into `buf` (`len` bytes), NUL-terminated.
///
/// `needed` (may be NULL) receives the size the message needs, NUL included, also when the
/// buffer is too small. Pass `buf = NULL, len = 0` to ask for the size alone. Returns
/// `OCEAN_NAV_STATUS_BUFFER_TOO_SMALL` when the message does not fit (nothing is written then).
/// Each thread has its own last error; successful calls leave it unchanged.
#[no_mangle]
pub extern "C" fn ocean_nav_last_error(buf: *mut c_char, len: usize, needed: *mut usize) -> OceanNavStatus {
    status::guard_value(OceanNavStatus::Panic, || status::copy_last_error(buf, len, needed))
}

/// Every versioned (option or info) struct and its size, for `ocean_nav_struct_size`. A new
/// option or info struct starts with `struct_size`, implements `abi::Versioned` and is listed here.
pub(crate) fn versioned_sizes() -> Vec<(&'static str, usize)> {
    use std::mem::size_of;
    vec![
        ("OceanNavAnalyticOptions", size_of::<OceanNavAnalyticOptions>()),
        ("OceanNavFieldInfo", size_of::<OceanNavFieldInfo>()),
        ("OceanNavGliderParams", size_of::<OceanNavGliderParams>()),
        ("OceanNavMissionOptions", size_of::<OceanNavMissionOptions>()),
        ("OceanNavPlanOptions", size_of::<OceanNavPlanOptions>()),
        ("OceanNavNetcdfOptions", size_of::<OceanNavNetcdfOptions>()),
        ("OceanNavPolicyOptions", size_of::<OceanNavPolicyOptions>()),
        ("OceanNavPolicyInfo", size_of::<OceanNavPolicyInfo>()),
        ("OceanNavAgentOptions", size_of::<OceanNavAgentOptions>()),
        ("OceanNavMinTravelTimeOptions", size_of::<OceanNavMinTravelTimeOptions>()),
        ("OceanNavMinTravelTimeInfo", size_of::<OceanNavMinTravelTimeInfo>()),
        ("OceanNavForecastOptions", size_of::<OceanNavForecastOptions>()),
        ("OceanNavExportOptions", size_of::<OceanNavExportOptions>()),
        ("OceanNavArrayFieldOptions", size_of::<OceanNavArrayFieldOptions>()),
    ]
}

/// Borrows `*ptr`, or fails with [`Error::NullPointer`].
///
/// # Safety
/// `ptr` must be NULL or valid for reads for the returned lifetime.
pub(crate) unsafe fn borrow<'a, T>(ptr: *const T, name: &'static str) -> Result<&'a T> {
    // SAFETY: the caller guarantees validity when non-NULL.
    unsafe { ptr.as_ref() }.ok_or(Error::NullPointer(name))
}

/// Checks an out-pointer for NULL before any work is done.
pub(crate) fn require_out<T>(ptr: *mut T, name: &'static str) -> Result<()> {
    if ptr.is_null() {
        Err(Error::NullPointer(name))
    } else {
        Ok(())
    }
}

/// Writes `value` to a checked out-pointer.
///
/// # Safety
/// `ptr` must be valid for writes (checked non-NULL by [`require_out`]).
pub(crate) unsafe fn write_out<T>(ptr: *mut T, value: T) {
    // SAFETY: the caller guarantees validity.
    unsafe { ptr.write(value) }
}

/// Borrows `len` elements at `ptr` (NULL allowed when `len == 0`).
///
/// # Safety
/// `ptr` must be valid for `len` reads.
pub(crate) unsafe fn borrow_slice<'a, T>(ptr: *const T, len: usize, name: &'static str) -> Result<&'a [T]> {
    if len == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Error::NullPointer(name));
    }
    // SAFETY: the caller guarantees `len` valid elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// Copies `values` into the caller's buffer `(ptr, capacity)`, reporting the size needed.
///
/// # Safety
/// `ptr` must be valid for `capacity` writes; `needed` NULL or valid.
pub(crate) unsafe fn fill_buffer<T: Copy>(
    values: &[T],
    ptr: *mut T,
    capacity: usize,
    needed: *mut usize,
    what: &'static str,
) -> Result<()> {
    if !needed.is_null() {
        // SAFETY: checked non-NULL; the caller guarantees validity.
        unsafe { *needed = values.len() };
    }
    if capacity < values.len() {
        return Err(Error::BufferTooSmall { what, needed: values.len(), given: capacity });
    }
    if !values.is_empty() {
        if ptr.is_null() {
            return Err(Error::NullPointer(what));
        }
        // SAFETY: `ptr` holds `capacity >= values.len()` elements.
        unsafe { std::ptr::copy_nonoverlapping(values.as_ptr(), ptr, values.len()) };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    #[test]
    fn version_matches_cargo_toml() {
        // SAFETY: the function returns a static NUL-terminated string.
        let v = unsafe { CStr::from_ptr(ocean_nav_version()) }.to_str().unwrap();
        assert_eq!(v, env!("CARGO_PKG_VERSION"));
        assert_eq!(format!("{OCEAN_NAV_VERSION_MAJOR}.{OCEAN_NAV_VERSION_MINOR}.{OCEAN_NAV_VERSION_PATCH}"), env!("CARGO_PKG_VERSION"));
    }

    #[test]
    fn status_strings_cover_unknown_codes() {
        // SAFETY: static strings.
        let s = |c| unsafe { CStr::from_ptr(ocean_nav_status_str(c)) }.to_str().unwrap().to_owned();
        assert_eq!(s(0), "ok");
        assert_eq!(s(-1), "unknown status");
        assert_eq!(s(9999), "unknown status");
    }
}
