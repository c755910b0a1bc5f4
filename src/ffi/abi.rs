//! ABI evolution: every option and info struct of the C API starts with `uint32_t struct_size`,
//! so a caller built against another `ocean_nav.h` is detected instead of read past its end.
//!
//! Rules (also in the header's conventions):
//! - A struct grows only by appending fields at its end; fields are never reordered, resized or
//!   removed. A growth bumps the minor version, and the old size is added to the struct's
//!   [`Versioned::OLDER_SIZES`], so callers built against the older header keep working: the
//!   fields they do not know take their defaults.
//! - Options (inputs): `_default()` sets `struct_size`; an export refuses a size it does not
//!   know (not one of the published layouts: smaller than the first, larger than its own) with
//!   `OCEAN_NAV_STATUS_INVALID_ARGUMENT` and a message naming the struct and both sizes.
//!   `_default()` writes the whole struct without reading the caller's storage first (see
//!   [`write_default`]).
//! - Info (outputs): the caller sets `struct_size = sizeof` (the Python binding does it when a
//!   struct is made; MATLAB asks `ocean_nav_struct_size`); the library writes that many bytes.

use std::ffi::{c_char, CStr};
use std::mem::size_of;

use super::status::{guard, OceanNavStatus};
use super::{require_out, write_out};
use crate::error::{Error, Result};

/// A C struct whose first field is `uint32_t struct_size`.
///
/// # Safety
/// Implementors must be `#[repr(C)]` with a `u32` size as their first field, and every byte
/// pattern of a published prefix must be a valid value of the fields it covers (plain numbers,
/// arrays of them, and C pointers checked before use).
pub(crate) unsafe trait Versioned: Copy {
    /// The C name, for messages.
    const NAME: &'static str;
    /// Sizes of the layouts published before this one (bytes), oldest first; empty while the
    /// struct has only its first layout.
    const OLDER_SIZES: &'static [usize] = &[];
    /// The value of every field, for the fields an older caller does not have.
    fn defaults() -> Self;
}

/// The size of `T` as written in `struct_size`.
pub(crate) fn size_u32<T>() -> u32 {
    size_of::<T>() as u32
}

/// Checks a caller's `struct_size` against the layouts this library knows.
fn check_size<T: Versioned>(size: u32, what: &str) -> Result<usize> {
    let size = size as usize;
    if size == size_of::<T>() || T::OLDER_SIZES.contains(&size) {
        return Ok(size);
    }
    let first = T::OLDER_SIZES.first().copied().unwrap_or(size_of::<T>());
    Err(Error::invalid(format!(
        "{what}: {}.struct_size is {size} bytes, this library knows {} bytes{} (initialise it with its _default() \
         function, or set struct_size = sizeof; a different size means the program was built against another ocean_nav.h)",
        T::NAME,
        size_of::<T>(),
        if first == size_of::<T>() { String::new() } else { format!(" (and older layouts from {first} bytes)") },
    )))
}

/// Reads the `struct_size` at the start of `*ptr`.
///
/// # Safety
/// `ptr` must be non-NULL and valid for reading 4 bytes.
unsafe fn declared_size<T>(ptr: *const T) -> u32 {
    // SAFETY: the first field of every `Versioned` struct is a u32; the caller guarantees 4
    // readable bytes.
    unsafe { ptr.cast::<u32>().read_unaligned() }
}

/// Reads an options struct: checks its `struct_size`, then copies that many bytes over the
/// defaults (so an older caller's missing fields take their defaults). Never reads past the
/// size the caller declared.
///
/// # Safety
/// `ptr` must be NULL or valid for reading the `struct_size` bytes it declares.
pub(crate) unsafe fn read_options<T: Versioned>(ptr: *const T, name: &'static str) -> Result<T> {
    if ptr.is_null() {
        return Err(Error::NullPointer(name));
    }
    // SAFETY: non-NULL; the caller guarantees the declared size is readable.
    let size = check_size::<T>(unsafe { declared_size(ptr) }, name)?;
    let mut value = T::defaults();
    // SAFETY: `size <= size_of::<T>()` bytes are readable at `ptr` and writable in `value`; the
    // trait's contract makes every prefix a valid value.
    unsafe {
        std::ptr::copy_nonoverlapping(ptr.cast::<u8>(), (&mut value as *mut T).cast::<u8>(), size);
        (&mut value as *mut T).cast::<u32>().write(size_u32::<T>());
    }
    Ok(value)
}

/// Checks an info out-pointer before any work: non-NULL, with a `struct_size` this library
/// knows. Returns the size to write.
///
/// # Safety
/// `ptr` must be NULL or valid for reading 4 bytes.
pub(crate) unsafe fn info_size<T: Versioned>(ptr: *mut T, name: &'static str) -> Result<usize> {
    require_out(ptr, name)?;
    // SAFETY: non-NULL; the caller guarantees the first 4 bytes are readable.
    check_size::<T>(unsafe { declared_size(ptr) }, name)
}

/// Writes the first `size` bytes (from [`info_size`]) of `value` to `ptr`, keeping the caller's
/// `struct_size`.
///
/// # Safety
/// `ptr` must be valid for writing `size` bytes; `size <= size_of::<T>()`.
pub(crate) unsafe fn write_info<T: Versioned>(ptr: *mut T, size: usize, mut value: T) {
    // SAFETY: `value` is a local `T`; the caller guarantees `size` writable bytes at `ptr`.
    unsafe {
        (&mut value as *mut T).cast::<u32>().write(size as u32);
        std::ptr::copy_nonoverlapping((&value as *const T).cast::<u8>(), ptr.cast::<u8>(), size);
    }
}

/// Fills an options struct with `value` for a `_default()` function: the whole struct of this
/// library's header. It never reads the caller's storage first (it is uninitialised when a
/// caller asks for defaults, so its `struct_size` cannot tell an older caller: valgrind caught
/// the conditional jump on it). Older callers never get here with a smaller struct: in 0.x the
/// soname carries the minor version (`libocean_nav.so.0.3`), so a program built against an
/// older header, whose structs are smaller, does not load this library at all; the older sizes
/// a struct lists ([`Versioned::OLDER_SIZES`]) are accepted where a filled struct is *read*.
///
/// # Safety
/// `ptr` must be NULL or valid for writing `size_of::<T>()` bytes.
pub(crate) unsafe fn write_default<T: Versioned>(ptr: *mut T, value: T) -> Result<()> {
    require_out(ptr, "out")?;
    // SAFETY: the caller provides a whole `T`.
    unsafe { write_out(ptr, value) };
    Ok(())
}

/// The size (bytes) this library gives the option or info struct named `type_name` (e.g.
/// "OceanNavPlanOptions"), for bindings that cannot take `sizeof` (MATLAB) and for ABI checks:
/// a binding whose struct size differs was written for another version.
///
/// Returns `OCEAN_NAV_STATUS_INVALID_ARGUMENT` for a name that is not a versioned struct of
/// this library.
#[no_mangle]
pub extern "C" fn ocean_nav_struct_size(type_name: *const c_char, size: *mut u32) -> OceanNavStatus {
    guard("ocean_nav_struct_size", || {
        if type_name.is_null() {
            return Err(Error::NullPointer("type_name"));
        }
        require_out(size, "size")?;
        // SAFETY: non-NULL, NUL-terminated as documented.
        let name = unsafe { CStr::from_ptr(type_name) }.to_string_lossy();
        let found = super::versioned_sizes().into_iter().find(|(n, _)| *n == name).map(|(_, s)| s);
        let bytes = found.ok_or_else(|| Error::invalid(format!("`{name}` is not a versioned struct of this library")))?;
        // SAFETY: non-NULL.
        unsafe { write_out(size, bytes as u32) };
        Ok(())
    })
}

/// Implements [`Versioned`] for a struct of the C API: `versioned!(Type, defaults)` or
/// `versioned!(Type, defaults, older = [sizes])` once it has grown.
macro_rules! versioned {
    ($ty:ty, $defaults:expr) => {
        // SAFETY: `$ty` is `#[repr(C)]`, starts with `struct_size: u32`, and holds plain numbers,
        // arrays of them and C pointers that are checked before use.
        unsafe impl $crate::ffi::abi::Versioned for $ty {
            const NAME: &'static str = stringify!($ty);
            fn defaults() -> Self {
                $defaults
            }
        }
    };
    ($ty:ty, $defaults:expr, older = [$($size:expr),+ $(,)?]) => {
        // SAFETY: as above; every older size is a prefix of the layout (fields only appended).
        unsafe impl $crate::ffi::abi::Versioned for $ty {
            const NAME: &'static str = stringify!($ty);
            const OLDER_SIZES: &'static [usize] = &[$($size),+];
            fn defaults() -> Self {
                $defaults
            }
        }
    };
}
pub(crate) use versioned;
