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

/// Walks a classic (CDF-1, CDF-2 or CDF-5) header and checks that every count and length it
/// declares fits in the file, before libnetcdf parses it: libnetcdf allocates a name, an
/// attribute's values or a list of dimensions, attributes or variables by its declared count
/// before reading it, so a damaged header declaring 6.7 GB of attribute values made `nc_open`
/// allocate 6.7 GB (the fuzzer's first out-of-memory input, `fuzz/regressions/load_netcdf/`).
/// Layout: the NetCDF classic format specification (big-endian; CDF-5 widens counts,
/// lengths and dimension ids to 8 bytes; CDF-2 and CDF-5 offsets are 8 bytes).
pub(crate) fn check_classic_header(path: &Path) -> Result<()> {
    let file = std::fs::File::open(path).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })?;
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut header = ClassicHeader { reader: std::io::BufReader::new(file), pos: 0, len, version: 0, path };
    header.walk()
}

/// A cursor over a classic header that never moves past the file's end.
struct ClassicHeader<'a> {
    reader: std::io::BufReader<std::fs::File>,
    pos: u64,
    len: u64,
    version: u8,
    path: &'a Path,
}

const NC_DIMENSION: u32 = 0x0A;
const NC_VARIABLE: u32 = 0x0B;
const NC_ATTRIBUTE: u32 = 0x0C;

impl ClassicHeader<'_> {
    fn damaged(&self, what: &str) -> Error {
        Error::Format {
            path: self.path.to_path_buf(),
            message: format!("damaged classic NetCDF header at byte {} of {}: {what}", self.pos, self.len),
        }
    }

    /// Refuses `bytes` more bytes (named `what`) when the file does not hold them.
    fn need(&self, bytes: u64, what: &str) -> Result<()> {
        if bytes > self.len.saturating_sub(self.pos) {
            return Err(self.damaged(&format!("{what} of {bytes} bytes declared, beyond the file's end")));
        }
        Ok(())
    }

    /// The next `N` bytes, which the file must still hold.
    fn read_array<const N: usize>(&mut self, what: &str) -> Result<[u8; N]> {
        self.need(N as u64, what)?;
        let mut b = [0u8; N];
        self.reader.read_exact(&mut b).map_err(|e| self.damaged(&format!("{what}: {e}")))?;
        self.pos += N as u64;
        Ok(b)
    }

    fn read_u32(&mut self, what: &str) -> Result<u32> {
        self.read_array(what).map(u32::from_be_bytes)
    }

    fn read_u64(&mut self, what: &str) -> Result<u64> {
        self.read_array(what).map(u64::from_be_bytes)
    }

    /// A NON_NEG count or length: 4 bytes (8 in CDF-5), never negative.
    fn count(&mut self, what: &str) -> Result<u64> {
        if self.version == 5 {
            let n = self.read_u64(what)?;
            if n > i64::MAX as u64 {
                return Err(self.damaged(&format!("{what} is negative")));
            }
            Ok(n)
        } else {
            let n = self.read_u32(what)?;
            if n > i32::MAX as u32 {
                return Err(self.damaged(&format!("{what} is negative")));
            }
            Ok(u64::from(n))
        }
    }

    fn skip(&mut self, bytes: u64, what: &str) -> Result<()> {
        self.need(bytes, what)?;
        let step = i64::try_from(bytes).map_err(|_| self.damaged(what))?;
        self.reader.seek_relative(step).map_err(|e| self.damaged(&format!("{what}: {e}")))?;
        self.pos += bytes;
        Ok(())
    }

    /// `count` elements of `size` bytes, padded to 4 bytes.
    fn skip_padded(&mut self, count: u64, size: u64, what: &str) -> Result<()> {
        let bytes = count.checked_mul(size).and_then(|b| b.checked_add(3)).map(|b| b & !3);
        match bytes {
            Some(b) => self.skip(b, what),
            None => Err(self.damaged(&format!("{what}: {count} elements overflow"))),
        }
    }

    /// A name: its length, its bytes (UTF-8, as the format requires: the netcdf crate panics
    /// on a name that is not, a fuzz input found it) and its padding.
    fn name(&mut self, what: &str) -> Result<()> {
        let n = self.count(&format!("{what}'s name length"))?;
        self.need(n, &format!("{what}'s name"))?;
        // NC_MAX_NAME: the format's longest name (so this buffer's size has a bound).
        const MAX_NAME_BYTES: u64 = 256;
        if n > MAX_NAME_BYTES {
            return Err(self.damaged(&format!("{what}'s name is {n} bytes, longer than NetCDF's {MAX_NAME_BYTES}")));
        }
        let mut bytes = vec![0u8; n as usize];
        self.reader.read_exact(&mut bytes).map_err(|e| self.damaged(&format!("{what}'s name: {e}")))?;
        self.pos += n;
        if std::str::from_utf8(&bytes).is_err() {
            return Err(self.damaged(&format!("{what}'s name {bytes:02x?} is not UTF-8")));
        }
        self.skip((4 - n % 4) % 4, &format!("{what}'s name padding"))
    }

    /// A list's tag and element count (0 for ABSENT), each element taking at least `min_item` bytes.
    fn list(&mut self, tag: u32, min_item: u64, what: &str) -> Result<u64> {
        let found = self.read_u32(&format!("the {what} list's tag"))?;
        let n = self.count(&format!("the {what} count"))?;
        if found == 0 && n == 0 {
            return Ok(0);
        }
        if found != tag {
            return Err(self.damaged(&format!("the {what} list's tag is {found:#x}, not {tag:#x}")));
        }
        self.need(n.saturating_mul(min_item), &format!("a list of {n} {what}s"))?;
        Ok(n)
    }

    fn attributes(&mut self, owner: &str) -> Result<()> {
        let count_bytes: u64 = if self.version == 5 { 8 } else { 4 };
        let attributes = self.list(NC_ATTRIBUTE, 2 * count_bytes + 4, &format!("{owner} attribute"))?;
        for _ in 0..attributes {
            self.name("an attribute")?;
            let nc_type = self.read_u32("an attribute's type")?;
            let size = match nc_type {
                1 | 2 => 1,
                3 => 2,
                4 | 5 => 4,
                6 => 8,
                7 if self.version == 5 => 1,
                8 if self.version == 5 => 2,
                9 if self.version == 5 => 4,
                10 | 11 if self.version == 5 => 8,
                other => return Err(self.damaged(&format!("an attribute's type {other} is not a NetCDF type"))),
            };
            let values = self.count("an attribute's value count")?;
            self.skip_padded(values, size, "an attribute's values")?;
        }
        Ok(())
    }

    fn walk(&mut self) -> Result<()> {
        let magic: [u8; 4] = self.read_array("the signature")?;
        self.version = magic[3];
        let count_bytes: u64 = if self.version == 5 { 8 } else { 4 };
        // numrecs may be STREAMING (all ones): read, not checked.
        self.skip(count_bytes, "the record count")?;
        let dimensions = self.list(NC_DIMENSION, 2 * count_bytes, "dimension")?;
        for _ in 0..dimensions {
            self.name("a dimension")?;
            self.count("a dimension's length")?;
        }
        self.attributes("global")?;
        let variables = self.list(NC_VARIABLE, 4 * count_bytes + 8, "variable")?;
        let offset_bytes = if self.version == 1 { 4 } else { 8 };
        for _ in 0..variables {
            self.name("a variable")?;
            let rank = self.count("a variable's rank")?;
            self.skip_padded(rank, count_bytes, "a variable's dimension ids")?;
            self.attributes("a variable's")?;
            self.read_u32("a variable's type")?;
            self.count("a variable's size")?;
            self.skip(offset_bytes, "a variable's offset")?;
        }
        Ok(())
    }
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

    /// Classic, 64-bit-offset and CDF-5 files as ncgen (netcdf-bin) writes them, with
    /// dimensions, a record dimension, global and variable attributes of several types.
    fn ncgen_files() -> Vec<std::path::PathBuf> {
        let cdl = "netcdf t {\ndimensions:\n time = UNLIMITED ;\n y = 3 ;\n x = 4 ;\nvariables:\n \
                   double time(time) ;\n  time:units = \"seconds since 2020-01-01\" ;\n \
                   float u(time, y, x) ;\n  u:_FillValue = -999.f ;\n  u:scale = 1.5, 2.5 ;\n \
                   short v(time, y, x) ;\n  v:valid_range = 0s, 100s ;\n int64 n ;\n\
                   // global attributes:\n :title = \"a test\" ;\n :version = 3 ;\n\
                   data:\n time = 0, 3600 ;\n}\n";
        let dir = std::env::temp_dir().join(format!("ocean-nav-limits-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cdl_path = dir.join("t.cdl");
        std::fs::write(&cdl_path, cdl).unwrap();
        let mut files = Vec::new();
        for kind in ["classic", "64-bit-offset", "cdf5"] {
            // int64 exists only in CDF-5
            let text = if kind == "cdf5" { cdl.to_string() } else { cdl.replace(" int64 n ;\n", "") };
            let src = dir.join(format!("t-{kind}.cdl"));
            std::fs::write(&src, text).unwrap();
            let out = dir.join(format!("t-{kind}.nc"));
            let status =
                std::process::Command::new("ncgen").args(["-k", kind, "-o"]).arg(&out).arg(&src).status().expect("ncgen (netcdf-bin)");
            assert!(status.success(), "ncgen -k {kind}");
            files.push(out);
        }
        files
    }

    #[test]
    fn classic_headers_that_fit_pass_and_damaged_ones_are_refused() {
        for file in ncgen_files() {
            assert_eq!(check_signature(&file).unwrap(), Container::Classic);
            check_classic_header(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
            // every cut inside the header is refused (the header of these files is under 600 bytes)
            let bytes = std::fs::read(&file).unwrap();
            for cut in [5, 9, 20, 60, 150] {
                let cut_file = scratch("cut.nc", &bytes[..cut]);
                let e = check_classic_header(&cut_file).unwrap_err();
                assert!(
                    matches!(&e, Error::Format { message, .. } if message.contains("damaged classic")),
                    "{}: cut at {cut}: {e}",
                    file.display()
                );
            }
        }
        // the fuzzer's out-of-memory input: an attribute declaring 6.7 GB of values in a 1.1 kB file
        let oom = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions/load_netcdf/oom-classic-attribute-6.7GB.nc");
        let e = check_classic_header(&oom).unwrap_err();
        assert!(matches!(&e, Error::Format { message, .. } if message.contains("beyond the file's end")), "{e}");
        // the fuzzer's panic input: a variable name that is not UTF-8
        let bad_name = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions/load_netcdf/panic-classic-name-not-utf8.nc");
        let e = check_classic_header(&bad_name).unwrap_err();
        assert!(matches!(&e, Error::Format { message, .. } if message.contains("not UTF-8")), "{e}");
        // a count with the sign bit set
        let mut negative = b"CDF\x01\0\0\0\0\0\0\0\x0a\x80\0\0\0".to_vec();
        negative.extend_from_slice(&[0u8; 64]);
        let e = check_classic_header(&scratch("neg.nc", &negative)).unwrap_err();
        assert!(matches!(&e, Error::Format { message, .. } if message.contains("negative")), "{e}");
    }
}
