//! How a Rust value becomes an opaque C handle and back, and how a C path becomes a Rust one
//! (after rustls-ffi's `to_boxed_mut_ptr` / `free_box` / `try_mut_from_ptr!`): every export
//! makes, borrows and frees handles through these, never with inline `Box::into_raw`,
//! `Box::from_raw` or `as_mut`.

use std::ffi::{c_char, CStr};
use std::path::PathBuf;

use crate::error::{Error, Result};

/// Moves `value` to the heap and hands its ownership to C. Release it with [`free_box`].
pub(crate) fn to_boxed_mut_ptr<T>(value: T) -> *mut T {
    Box::into_raw(Box::new(value))
}

/// Takes back and drops a handle made by [`to_boxed_mut_ptr`]; NULL is ignored.
///
/// # Safety
/// `ptr` must be NULL or come from [`to_boxed_mut_ptr`] with the same `T`, and not be used again.
pub(crate) unsafe fn free_box<T>(ptr: *mut T) {
    if !ptr.is_null() {
        // SAFETY: the caller guarantees `ptr` came from `Box::into_raw` and is released once.
        drop(unsafe { Box::from_raw(ptr) });
    }
}

/// Borrows `*ptr` mutably (a handle used by one thread at a time), or fails with
/// [`Error::NullPointer`].
///
/// # Safety
/// `ptr` must be NULL or valid for reads and writes, not aliased, for the returned lifetime.
pub(crate) unsafe fn borrow_mut<'a, T>(ptr: *mut T, name: &'static str) -> Result<&'a mut T> {
    // SAFETY: the caller guarantees validity and exclusivity when non-NULL.
    unsafe { ptr.as_mut() }.ok_or(Error::NullPointer(name))
}

/// The one rule for file paths from C: a non-NULL, non-empty, NUL-terminated UTF-8 string
/// (UTF-8 on every platform, so a path means the same on Linux, macOS and Windows).
///
/// # Safety
/// `ptr` must be NULL or a valid NUL-terminated string.
pub(crate) unsafe fn path_from_c(ptr: *const c_char, name: &'static str) -> Result<PathBuf> {
    if ptr.is_null() {
        return Err(Error::NullPointer(name));
    }
    // SAFETY: the caller guarantees a NUL-terminated string.
    let s = unsafe { CStr::from_ptr(ptr) }.to_str().map_err(|_| Error::invalid(format!("`{name}` is not valid UTF-8")))?;
    if s.is_empty() {
        return Err(Error::invalid(format!("`{name}` is empty")));
    }
    Ok(PathBuf::from(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_round_trip_and_null_is_refused() {
        let p = to_boxed_mut_ptr(41_i32);
        // SAFETY: `p` is a fresh box, used here only.
        unsafe {
            *borrow_mut(p, "p").unwrap() += 1;
            assert_eq!(*p, 42);
            free_box(p);
            free_box::<i32>(std::ptr::null_mut());
        }
        // SAFETY: NULL is allowed.
        assert!(matches!(unsafe { borrow_mut::<i32>(std::ptr::null_mut(), "p") }, Err(Error::NullPointer("p"))));
    }

    #[test]
    fn paths_follow_one_rule() {
        // SAFETY: static NUL-terminated strings or NULL.
        unsafe {
            assert_eq!(path_from_c(c"a/b.nc".as_ptr(), "path").unwrap(), PathBuf::from("a/b.nc"));
            assert!(matches!(path_from_c(std::ptr::null(), "path"), Err(Error::NullPointer(_))));
            assert!(matches!(path_from_c(c"".as_ptr(), "path"), Err(Error::InvalidArgument(_))));
            assert!(matches!(path_from_c(c"\xff\xfe".as_ptr(), "path"), Err(Error::InvalidArgument(_))));
        }
    }
}
