//! Cheap checks before a file is handed to libnetcdf/HDF5, and before each read: the file's
//! signature, and the size a read would produce against the file's size and the memory limit.
//!
//! What they catch: files that are not NetCDF at all (refused before the C libraries parse
//! them), and files whose declared dimensions promise far more data than they hold or than
//! memory allows (a 184 kB file declaring 2 × 20000 × 20000 values is refused, not read).
//! What remains: a file with a valid signature and plausible sizes is still parsed by
//! libnetcdf and HDF5, C libraries that have crashed on crafted or corrupted files; an
//! application that loads untrusted files should load them in a separate process, and hand the
//! numbers it needs to the navigating process (or re-write them as a file it trusts).

use std::io::Read;
use std::ops::Range;
use std::path::Path;

use crate::error::{Error, Result};
use crate::limits::check_memory;

/// The on-disk formats NetCDF files come in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Container {
    /// Classic, 64-bit offset or CDF5: uncompressed, every declared value occupies file bytes.
    Classic,
    /// NetCDF-4 (HDF5): chunks may be compressed.
    Hdf5,
}

/// The most a deflate-compressed chunk expands (zlib's bound is about 1032:1): a netCDF-4 file
/// declaring more than this times its size is refused.
const MAX_COMPRESSION_RATIO: f64 = 1100.0;

/// Bytes each value read takes in memory along the loader: the unpacked f64, and the east/north
/// copies made from it before regridding.
const BYTES_PER_VALUE_READ: f64 = 24.0;

/// The file's container from its first bytes, or [`Error::Format`] for anything else. HDF5's
/// signature may also sit at 512, 1024, 2048, ... bytes (after a user block).
pub(crate) fn check_signature(path: &Path) -> Result<Container> {
    let not_netcdf = |m: String| Error::Format { path: path.to_path_buf(), message: m };
    let mut file = std::fs::File::open(path).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })?;
    let mut head = [0u8; 8];
    let n = file.read(&mut head).map_err(|e| not_netcdf(format!("cannot read its first bytes ({e})")))?;
    if n >= 4 && &head[..3] == b"CDF" && matches!(head[3], 1 | 2 | 5) {
        return Ok(Container::Classic);
    }
    const HDF5: &[u8; 8] = b"\x89HDF\r\n\x1a\n";
    if n == 8 && &head == HDF5 {
        return Ok(Container::Hdf5);
    }
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut offset = 512u64;
    while offset + 8 <= len && offset <= 1 << 20 {
        use std::io::{Seek, SeekFrom};
        let mut sig = [0u8; 8];
        if file.seek(SeekFrom::Start(offset)).is_ok() && file.read_exact(&mut sig).is_ok() && &sig == HDF5 {
            return Ok(Container::Hdf5);
        }
        offset *= 2;
    }
    Err(not_netcdf(format!(
        "not a readable NetCDF file: it starts with {:02x?}, neither \"CDF\\x01/\\x02/\\x05\" (classic, 64-bit offset, CDF5) nor the HDF5 signature (netCDF-4)",
        &head[..n]
    )))
}

/// Checks a read of `ranges` of variable `var` (values of `type_size` bytes) before it is made:
/// its stored bytes against the file's size (classic files hold every value uncompressed;
/// netCDF-4 ones at most [`MAX_COMPRESSION_RATIO`] times compressed), and its memory against
/// the memory limit.
pub(crate) fn check_read(path: &Path, var: &str, type_size: usize, ranges: &[Range<usize>]) -> Result<()> {
    let values: f64 = ranges.iter().map(|r| r.len() as f64).product();
    let stored = values * type_size.max(1) as f64;
    let file_len = std::fs::metadata(path).map(|m| m.len() as f64).unwrap_or(f64::INFINITY);
    let holds = match check_signature(path)? {
        Container::Classic => file_len,
        Container::Hdf5 => file_len * MAX_COMPRESSION_RATIO,
    };
    if stored > holds {
        return Err(Error::Format {
            path: path.to_path_buf(),
            message: format!(
                "variable `{var}`: the read of {values:.0} values ({:.3} GB stored) is more than a file of {:.3} MB can hold: its declared dimensions are wrong",
                stored / 1e9,
                file_len / 1e6
            ),
        });
    }
    check_memory(&format!("{}: reading {values:.0} values of `{var}`", path.display()), values * BYTES_PER_VALUE_READ)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("ocean-nav-limits-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn signatures_are_recognised_and_others_refused() {
        assert_eq!(check_signature(&scratch("a.nc", b"CDF\x01\0\0\0\0rest")).unwrap(), Container::Classic);
        assert_eq!(check_signature(&scratch("b.nc", b"\x89HDF\r\n\x1a\nrest")).unwrap(), Container::Hdf5);
        let mut user_block = vec![0u8; 512];
        user_block.extend_from_slice(b"\x89HDF\r\n\x1a\n");
        user_block.extend_from_slice(&[0; 64]);
        assert_eq!(check_signature(&scratch("c.nc", &user_block)).unwrap(), Container::Hdf5);
        for bad in [&b"PK\x03\x04zip"[..], b"", b"CDF\x07", b"<html>"] {
            assert!(matches!(check_signature(&scratch("d.nc", bad)), Err(Error::Format { .. })), "{bad:?}");
        }
    }

    #[test]
    fn declared_sizes_beyond_the_file_or_memory_are_refused_before_reading() {
        let classic = scratch("e.nc", &[b"CDF\x01".as_slice(), &[0u8; 4096]].concat());
        assert!(check_read(&classic, "u", 4, &[0..10, 0..10]).is_ok());
        let e = check_read(&classic, "u", 4, &[0..2, 0..20000, 0..20000]).unwrap_err();
        assert!(matches!(&e, Error::Format { message, .. } if message.contains("declared dimensions")), "{e}");
        let hdf = scratch("f.nc", &[b"\x89HDF\r\n\x1a\n".as_slice(), &[0u8; 184_000]].concat());
        assert!(check_read(&hdf, "u", 4, &[0..2, 0..200, 0..200]).is_ok(), "compressed data may exceed the file");
        assert!(check_read(&hdf, "u", 4, &[0..2, 0..20000, 0..20000]).is_err());
    }
}
