//! A thin layer over the `netcdf` crate: opening with errors that name the file, attributes,
//! and reading hyperslabs with CF unpacking (`scale_factor`, `add_offset`, `_FillValue`,
//! `missing_value`, `valid_min`/`valid_max`/`valid_range`; missing values become NaN).

use std::ops::Range;
use std::path::{Path, PathBuf};

use ::netcdf::AttributeValue;

use crate::error::{Error, Result};

/// An open NetCDF file and its path (for messages).
pub(crate) struct NcFile {
    pub path: PathBuf,
    file: ::netcdf::File,
}

/// A variable's name, dimension names and lengths.
#[derive(Debug, Clone)]
pub(crate) struct VarInfo {
    pub name: String,
    pub dims: Vec<(String, usize)>,
}

impl VarInfo {
    pub fn shape(&self) -> Vec<usize> {
        self.dims.iter().map(|d| d.1).collect()
    }

    pub fn dim_names(&self) -> Vec<&str> {
        self.dims.iter().map(|d| d.0.as_str()).collect()
    }
}

impl NcFile {
    /// Opens `path` read-only: [`Error::FileNotFound`] when it is missing or unreadable,
    /// [`Error::Format`] when it is not NetCDF (classic, 64-bit offset, CDF5 or netCDF-4/HDF5).
    pub fn open(path: &Path) -> Result<Self> {
        let meta = std::fs::metadata(path).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })?;
        if meta.is_dir() {
            return Err(Error::FileNotFound { path: path.to_path_buf(), message: "is a directory, not a file".into() });
        }
        // Read access is checked here so that permission problems are not reported as format ones.
        std::fs::File::open(path).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() })?;
        if super::limits::check_signature(path)? == super::limits::Container::Classic {
            super::limits::check_classic_header(path)?;
        }
        silence_hdf5_error_printing();
        let file = ::netcdf::open(path)
            .map_err(|e| Error::Format { path: path.to_path_buf(), message: format!("not a readable NetCDF file ({e})") })?;
        Ok(NcFile { path: path.to_path_buf(), file })
    }

    pub fn format_error(&self, message: impl Into<String>) -> Error {
        Error::Format { path: self.path.clone(), message: message.into() }
    }

    pub fn missing(&self, message: impl Into<String>) -> Error {
        Error::MissingVariable { path: self.path.clone(), message: message.into() }
    }

    pub fn mismatch(&self, message: impl Into<String>) -> Error {
        Error::GridMismatch { path: self.path.clone(), message: message.into() }
    }

    pub fn unsupported(&self, message: impl std::fmt::Display) -> Error {
        Error::Unsupported(format!("{}: {message}", self.path.display()))
    }

    pub fn empty(&self, message: impl std::fmt::Display) -> Error {
        Error::EmptySelection(format!("{}: {message}", self.path.display()))
    }

    /// Whether the file has a dimension of this name.
    pub fn has_dimension(&self, name: &str) -> bool {
        self.file.dimension(name).is_some()
    }

    pub fn has_var(&self, name: &str) -> bool {
        self.file.variable(name).is_some()
    }

    /// Names of all variables.
    pub fn var_names(&self) -> Vec<String> {
        self.file.variables().map(|v| v.name()).collect()
    }

    pub fn var_info(&self, name: &str) -> Option<VarInfo> {
        let v = self.file.variable(name)?;
        Some(VarInfo { name: name.to_string(), dims: v.dimensions().iter().map(|d| (d.name(), d.len())).collect() })
    }

    /// The first of `names` that the file has.
    pub fn first_var(&self, names: &[&str]) -> Option<String> {
        names.iter().find(|n| self.has_var(n)).map(|n| n.to_string())
    }

    /// Variables whose `standard_name` is one of `standard_names`.
    pub fn vars_with_standard_name(&self, standard_names: &[&str]) -> Vec<String> {
        self.file
            .variables()
            .filter(|v| matches!(self.attr_string(&v.name(), "standard_name"), Some(s) if standard_names.contains(&s.trim())))
            .map(|v| v.name())
            .collect()
    }

    /// A text attribute of a variable (trimmed of NULs).
    pub fn attr_string(&self, var: &str, attr: &str) -> Option<String> {
        match self.file.variable(var)?.attribute_value(attr)?.ok()? {
            AttributeValue::Str(s) => Some(s.trim_end_matches('\0').to_string()),
            AttributeValue::Strs(v) => Some(v.join(" ")),
            _ => None,
        }
    }

    /// A numeric attribute of a variable, as f64 values.
    pub fn attr_numbers(&self, var: &str, attr: &str) -> Option<Vec<f64>> {
        let value = self.file.variable(var)?.attribute_value(attr)?.ok()?;
        numbers(value)
    }

    /// A numeric global attribute, as f64 values.
    pub fn global_numbers(&self, attr: &str) -> Option<Vec<f64>> {
        numbers(self.file.attribute(attr)?.value().ok()?)
    }

    /// A text global attribute (trimmed of NULs).
    pub fn global_string(&self, attr: &str) -> Option<String> {
        match self.file.attribute(attr)?.value().ok()? {
            AttributeValue::Str(s) => Some(s.trim_end_matches('\0').to_string()),
            AttributeValue::Strs(v) => Some(v.join(" ")),
            _ => None,
        }
    }

    pub fn attr_number(&self, var: &str, attr: &str) -> Option<f64> {
        self.attr_numbers(var, attr).and_then(|v| v.first().copied())
    }

    /// Reads a hyperslab of raw (packed) values as f64, one range per dimension.
    pub fn read_raw(&self, var: &str, ranges: &[Range<usize>]) -> Result<Vec<f64>> {
        let v = self.file.variable(var).ok_or_else(|| self.missing(format!("variable `{var}` not found")))?;
        let dims = v.dimensions();
        if dims.len() != ranges.len() {
            return Err(Error::Internal(format!("{var}: {} ranges for {} dimensions", ranges.len(), dims.len())));
        }
        for (d, r) in dims.iter().zip(ranges) {
            if r.start >= r.end || r.end > d.len() {
                return Err(Error::Internal(format!("{var}: range {r:?} outside dimension {} of length {}", d.name(), d.len())));
            }
        }
        super::limits::check_read(&self.path, var, v.vartype().size(), ranges)?;
        let extents: Vec<::netcdf::Extent> = ranges.iter().map(|r| ::netcdf::Extent::from(r.clone())).collect();
        if ranges.is_empty() {
            return v.get_values::<f64, _>(..).map_err(|e| self.format_error(format!("cannot read variable `{var}` ({e})")));
        }
        v.get_values::<f64, _>(extents).map_err(|e| self.format_error(format!("cannot read variable `{var}` ({e})")))
    }

    /// Reads a whole variable as unpacked physical values (NaN where missing).
    pub fn read_all(&self, var: &str) -> Result<Vec<f64>> {
        let info = self.var_info(var).ok_or_else(|| self.missing(format!("variable `{var}` not found")))?;
        let ranges: Vec<Range<usize>> = info.dims.iter().map(|d| 0..d.1).collect();
        if ranges.iter().any(|r| r.is_empty()) {
            return Err(self.empty(format!("variable `{var}` has no values (a dimension of length 0)")));
        }
        self.read(var, &ranges)
    }

    /// Reads a hyperslab as unpacked physical values (NaN where missing).
    pub fn read(&self, var: &str, ranges: &[Range<usize>]) -> Result<Vec<f64>> {
        let packing = self.packing(var);
        let mut values = self.read_raw(var, ranges)?;
        for x in &mut values {
            *x = packing.unpack(*x);
        }
        Ok(values)
    }

    /// Reads a hyperslab in the variable's own storage type where that is float32, int16 or
    /// float64 (others as float64), to be unpacked value by value where used ([`Slab::get`]):
    /// no conversion pass over values a caller may not need, half the memory for float32 and
    /// a quarter for packed shorts. The values equal [`NcFile::read`]'s bit for bit.
    pub fn read_slab(&self, var: &str, ranges: &[Range<usize>]) -> Result<Slab> {
        use ::netcdf::types::{FloatType, IntType, NcVariableType as T};
        let v = self.file.variable(var).ok_or_else(|| self.missing(format!("variable `{var}` not found")))?;
        let dims = v.dimensions();
        if dims.len() != ranges.len() || ranges.is_empty() {
            return Err(Error::Internal(format!("{var}: {} ranges for {} dimensions", ranges.len(), dims.len())));
        }
        for (d, r) in dims.iter().zip(ranges) {
            if r.start >= r.end || r.end > d.len() {
                return Err(Error::Internal(format!("{var}: range {r:?} outside dimension {} of length {}", d.name(), d.len())));
            }
        }
        super::limits::check_read(&self.path, var, v.vartype().size(), ranges)?;
        let extents = || -> Vec<::netcdf::Extent> { ranges.iter().map(|r| ::netcdf::Extent::from(r.clone())).collect() };
        let error = |e: ::netcdf::Error| self.format_error(format!("cannot read variable `{var}` ({e})"));
        let raw = match v.vartype() {
            T::Float(FloatType::F32) => Raw::F32(v.get_values::<f32, _>(extents()).map_err(error)?),
            T::Int(IntType::I16) => Raw::I16(v.get_values::<i16, _>(extents()).map_err(error)?),
            _ => Raw::F64(v.get_values::<f64, _>(extents()).map_err(error)?),
        };
        Ok(Slab::new(raw, self.packing(var)))
    }

    /// How a variable's stored values become physical ones.
    pub fn packing(&self, var: &str) -> Packing {
        let mut fills = Vec::new();
        let has_fill_attr = self.file.variable(var).is_some_and(|v| v.attribute("_FillValue").is_some());
        fills.extend(self.attr_numbers(var, "_FillValue").unwrap_or_default());
        fills.extend(self.attr_numbers(var, "missing_value").unwrap_or_default());
        if !has_fill_attr {
            // Without `_FillValue`, libnetcdf's default fill for the type marks unwritten data.
            if let Some(v) = self.file.variable(var) {
                if let Some(fill) = default_fill(&v.vartype()) {
                    fills.push(fill);
                }
            }
        }
        let range = self.attr_numbers(var, "valid_range").filter(|r| r.len() == 2);
        Packing {
            scale: self.attr_number(var, "scale_factor").unwrap_or(1.0),
            offset: self.attr_number(var, "add_offset").unwrap_or(0.0),
            fills,
            valid_min: range.as_ref().map(|r| r[0]).or_else(|| self.attr_number(var, "valid_min")),
            valid_max: range.as_ref().map(|r| r[1]).or_else(|| self.attr_number(var, "valid_max")),
        }
    }
}

/// Turns off HDF5's printing of its error stack to stderr on the calling thread.
///
/// libnetcdf does this once, for the thread that first opens a netCDF-4 file; a thread-safe
/// HDF5 keeps the setting per thread, so loads from other threads would print harmless but
/// alarming "HDF5-DIAG" traces (from probing optional attributes). Errors still come back as
/// values. The call goes to the HDF5 that libnetcdf itself uses (the copy built into the
/// library with `static-netcdf`, else the system's), never to another copy a host process may
/// have loaded, and holds the process-wide NetCDF/HDF5 lock as every libnetcdf call does
/// (HDF5 as built here is not thread-safe: see [`netcdf_lock`]).
fn silence_hdf5_error_printing() {
    thread_local! {
        static DONE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }
    if DONE.with(|d| d.replace(true)) {
        return;
    }
    let _lock = netcdf_lock();
    // SAFETY: H5E_DEFAULT and no function disable the automatic printing of the default error
    // stack; HDF5 initialises itself on first use. Serialised with every other HDF5 call.
    unsafe {
        let _ = hdf5_sys::h5e::H5Eset_auto2(hdf5_sys::h5e::H5E_DEFAULT, None, std::ptr::null_mut());
    }
}

/// The process-wide lock around libnetcdf and HDF5 (neither is thread-safe as built here).
///
/// The `netcdf` crate takes it around each of its calls into libnetcdf, so loads from many
/// host threads at once are safe and run their C parts one at a time; code here that calls
/// HDF5 directly takes it too. Reentrant: a thread holding it may take it again.
pub(crate) fn netcdf_lock() -> impl Drop {
    hdf5_sys::LOCK.lock()
}

/// CF packing and missing-value rules of one variable.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Packing {
    pub scale: f64,
    pub offset: f64,
    /// Stored values that mean "missing" (`_FillValue`, `missing_value`, the type's default fill).
    pub fills: Vec<f64>,
    /// Valid range of stored values.
    pub valid_min: Option<f64>,
    pub valid_max: Option<f64>,
}

impl Packing {
    /// The physical value of a stored one, or NaN when it is missing.
    pub fn unpack(&self, raw: f64) -> f64 {
        if raw.is_nan() || self.is_fill(raw) {
            return f64::NAN;
        }
        if self.valid_min.is_some_and(|m| raw < m) || self.valid_max.is_some_and(|m| raw > m) {
            return f64::NAN;
        }
        raw * self.scale + self.offset
    }

    fn is_fill(&self, raw: f64) -> bool {
        // Large float fills (1e37, 9.96921e36) may have been stored at another precision
        // than the attribute: compare them relatively.
        self.fills.iter().any(|&f| raw == f || (f.abs() > 1e30 && (raw - f).abs() <= 1e-6 * f.abs()))
    }
}

/// Stored values of a hyperslab in their file type.
#[derive(Debug, Clone)]
pub(crate) enum Raw {
    F32(Vec<f32>),
    I16(Vec<i16>),
    F64(Vec<f64>),
}

/// A hyperslab read by [`NcFile::read_slab`]: stored values and how to unpack them.
#[derive(Debug, Clone)]
pub(crate) struct Slab {
    raw: Raw,
    packing: Packing,
    /// Stored values of smaller magnitude are neither fill nor out of range (0 when that
    /// cannot be said): they unpack without looking at the fill values.
    plain_below: f64,
}

impl Slab {
    fn new(raw: Raw, packing: Packing) -> Self {
        let plain_below = if packing.valid_min.is_some() || packing.valid_max.is_some() {
            0.0
        } else {
            // A fill `f` matches raw == f, or (|f| > 1e30) |raw - f| <= 1e-6 |f|: below
            // |f| (1 - 2e-6) neither can hold.
            packing.fills.iter().fold(f64::INFINITY, |m, f| m.min(if f.abs() > 1e30 { f.abs() * (1.0 - 2e-6) } else { f.abs() }))
        };
        Slab { raw, packing, plain_below }
    }

    #[cfg(test)]
    pub fn len(&self) -> usize {
        match &self.raw {
            Raw::F32(v) => v.len(),
            Raw::I16(v) => v.len(),
            Raw::F64(v) => v.len(),
        }
    }

    /// The physical value at flat index `q` (NaN where missing), as [`Packing::unpack`] gives it.
    #[inline]
    pub fn get(&self, q: usize) -> f64 {
        let raw = match &self.raw {
            Raw::F32(v) => v[q] as f64,
            Raw::I16(v) => v[q] as f64,
            Raw::F64(v) => v[q],
        };
        if raw.abs() < self.plain_below {
            raw * self.packing.scale + self.packing.offset
        } else {
            self.packing.unpack(raw)
        }
    }
}

fn numbers(value: AttributeValue) -> Option<Vec<f64>> {
    use AttributeValue as A;
    Some(match value {
        A::Uchar(x) => vec![x as f64],
        A::Uchars(x) => x.into_iter().map(f64::from).collect(),
        A::Schar(x) => vec![x as f64],
        A::Schars(x) => x.into_iter().map(f64::from).collect(),
        A::Ushort(x) => vec![x as f64],
        A::Ushorts(x) => x.into_iter().map(f64::from).collect(),
        A::Short(x) => vec![x as f64],
        A::Shorts(x) => x.into_iter().map(f64::from).collect(),
        A::Uint(x) => vec![x as f64],
        A::Uints(x) => x.into_iter().map(f64::from).collect(),
        A::Int(x) => vec![x as f64],
        A::Ints(x) => x.into_iter().map(f64::from).collect(),
        A::Ulonglong(x) => vec![x as f64],
        A::Ulonglongs(x) => x.into_iter().map(|v| v as f64).collect(),
        A::Longlong(x) => vec![x as f64],
        A::Longlongs(x) => x.into_iter().map(|v| v as f64).collect(),
        A::Float(x) => vec![x as f64],
        A::Floats(x) => x.into_iter().map(f64::from).collect(),
        A::Double(x) => vec![x],
        A::Doubles(x) => x,
        A::Str(s) => vec![s.trim().parse().ok()?],
        A::Strs(_) => return None,
    })
}

/// libnetcdf's default fill value for a numeric type (NC_FILL_*); none for bytes, as the
/// netCDF conventions advise.
fn default_fill(t: &::netcdf::types::NcVariableType) -> Option<f64> {
    use ::netcdf::types::{FloatType, IntType, NcVariableType as T};
    Some(match t {
        T::Int(IntType::I16) => -32767.0,
        T::Int(IntType::U16) => 65535.0,
        T::Int(IntType::I32) => -2147483647.0,
        T::Int(IntType::U32) => 4294967295.0,
        T::Int(IntType::I64) => -9223372036854775806.0,
        T::Int(IntType::U64) => 18446744073709551614.0,
        T::Float(FloatType::F32) => 9.969_209_968_386_869e36,
        T::Float(FloatType::F64) => 9.969_209_968_386_869e36,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unpacking_applies_scale_offset_fill_and_range() {
        let p = Packing { scale: 0.001, offset: 0.5, fills: vec![-32767.0, -32768.0], valid_min: Some(-30000.0), valid_max: None };
        assert!((p.unpack(100.0) - 0.6).abs() < 1e-15);
        assert!(p.unpack(-32767.0).is_nan());
        assert!(p.unpack(-32768.0).is_nan());
        assert!(p.unpack(-30001.0).is_nan());
        assert!(p.unpack(f64::NAN).is_nan());
        let big = Packing { scale: 1.0, offset: 0.0, fills: vec![1e37], valid_min: None, valid_max: None };
        assert!(big.unpack(9.99999993381581e36).is_nan());
        assert_eq!(big.unpack(0.25), 0.25);
    }
    #[test]
    fn slabs_unpack_as_the_packing_does() {
        let packed = Packing { scale: 0.001, offset: 0.5, fills: vec![-32767.0], valid_min: None, valid_max: None };
        let shorts = Slab::new(Raw::I16(vec![100, -32767, -32766, 32767, 0]), packed.clone());
        for (q, raw) in [100.0, -32767.0, -32766.0, 32767.0, 0.0].into_iter().enumerate() {
            assert_eq!(shorts.get(q).to_bits(), packed.unpack(raw).to_bits(), "{raw}");
        }
        assert!(shorts.get(1).is_nan());
        let big = Packing { scale: 1.0, offset: 0.0, fills: vec![1e37], valid_min: None, valid_max: None };
        let floats = Slab::new(Raw::F32(vec![0.25, 1e37, 9.999995e36, -3.5, f32::NAN, 9.9e36]), big.clone());
        assert_eq!(floats.len(), 6);
        for q in 0..6 {
            let raw = [0.25f32, 1e37, 9.999995e36, -3.5, f32::NAN, 9.9e36][q] as f64;
            assert_eq!(floats.get(q).is_nan(), big.unpack(raw).is_nan(), "{raw}");
            if !floats.get(q).is_nan() {
                assert_eq!(floats.get(q), big.unpack(raw));
            }
        }
        assert!(floats.get(1).is_nan() && floats.get(2).is_nan() && floats.get(4).is_nan());
        assert_eq!(floats.get(5), 9.9e36f32 as f64, "beyond the relative tolerance: a value");
        let ranged = Packing { scale: 1.0, offset: 0.0, fills: vec![], valid_min: Some(-2.0), valid_max: Some(2.0) };
        let f64s = Slab::new(Raw::F64(vec![1.0, 3.0]), ranged);
        assert_eq!(f64s.get(0), 1.0);
        assert!(f64s.get(1).is_nan());
    }
}
