//! Days of data in: one field from several NetCDF files that form one time series (daily or
//! hourly files of an ocean model), loaded through the same six steps as one file.
//!
//! The files must share the grid (the same source points, coordinates and layout) and follow
//! each other in time: every file's times strictly ascend and its first time comes after the
//! previous file's last. What a load does:
//! 1. read only each file's time axis, check the order, and choose the steps covering the time
//!    window on the joined axis (as step 1 does for one file); files with no chosen step are
//!    not read beyond their time axis;
//! 2. -3. read the chosen steps of each remaining file with its convention reader (only the
//!    bounding box's hyperslab), and check that its grid equals the first one's; a source point
//!    is water only if it is water in every file;
//! 4. -6. project, lay the grid and interpolate the joined source once, as for one file.
//!
//! Errors name the file that does not fit: [`Error::GridMismatch`] for a different grid or
//! times that overlap or descend, [`Error::MissingVariable`] for a file without the variables
//! (or without a time axis), and the single-file errors otherwise.

use std::path::{Path, PathBuf};

use super::reader::NcFile;
use super::{build_field, read_source, select_time, Layout, NetcdfOptions, Source};
use crate::error::{Error, Result};
use crate::fields::gridded::{select_steps, GriddedField};

/// Most files one series may join.
pub(crate) const MAX_SERIES_FILES: usize = 100_000;

/// Names tried, in order, for a file's time axis when the options name none.
const TIME_NAMES: &[&str] = &["ocean_time", "time", "scrum_time", "time_counter", "t"];

/// The paths that `pattern` stands for: itself when it has no `*`, `?` or `[`, else the files of
/// its directory whose names match its last component (`*` any run, `?` one character, `[abc]`
/// one of a set), sorted by name. Only the last component may hold wildcards.
pub fn expand_glob(pattern: &Path) -> Result<Vec<PathBuf>> {
    let name = pattern.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let wild = |s: &str| s.contains(['*', '?', '[']);
    if !wild(name) {
        if pattern.parent().and_then(|p| p.to_str()).is_some_and(wild) {
            return Err(Error::invalid(format!("{}: only the file name may hold wildcards", pattern.display())));
        }
        return Ok(vec![pattern.to_path_buf()]);
    }
    let dir = match pattern.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if dir.to_str().is_some_and(wild) {
        return Err(Error::invalid(format!("{}: only the file name may hold wildcards", pattern.display())));
    }
    let entries = std::fs::read_dir(&dir).map_err(|e| Error::FileNotFound { path: dir.clone(), message: e.to_string() })?;
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| !t.is_dir()))
        .filter(|e| e.file_name().to_str().is_some_and(|n| matches(name.as_bytes(), n.as_bytes())))
        .map(|e| dir.join(e.file_name()))
        .collect();
    found.sort();
    if found.is_empty() {
        return Err(Error::FileNotFound { path: pattern.to_path_buf(), message: "no file matches the pattern".into() });
    }
    Ok(found)
}

/// Shell-style match of a whole name: `*`, `?`, `[set]` (`[!set]` negated, `a-z` ranges).
fn matches(pattern: &[u8], name: &[u8]) -> bool {
    match pattern.first() {
        None => name.is_empty(),
        Some(b'*') => (0..=name.len()).any(|k| matches(&pattern[1..], &name[k..])),
        Some(b'?') => !name.is_empty() && matches(&pattern[1..], &name[1..]),
        Some(b'[') => {
            let Some(close) = pattern.iter().skip(2).position(|&c| c == b']').map(|p| p + 2) else {
                return name.first() == Some(&b'[') && matches(&pattern[1..], &name[1..]);
            };
            let Some(&c) = name.first() else { return false };
            let (negate, set) = match pattern[1] {
                b'!' | b'^' => (true, &pattern[2..close]),
                _ => (false, &pattern[1..close]),
            };
            let mut hit = false;
            let mut i = 0;
            while i < set.len() {
                if i + 2 < set.len() && set[i + 1] == b'-' {
                    hit |= set[i] <= c && c <= set[i + 2];
                    i += 3;
                } else {
                    hit |= set[i] == c;
                    i += 1;
                }
            }
            hit != negate && matches(&pattern[close + 1..], &name[1..])
        }
        Some(&p) => name.first() == Some(&p) && matches(&pattern[1..], &name[1..]),
    }
}

/// Unix times (s) of a file's time axis: the variable the options name, else the first of the
/// usual names that is 1-D, else the first 1-D variable whose `units` read "... since ...".
fn time_axis(nc: &NcFile, options: &NetcdfOptions) -> Result<Vec<f64>> {
    let is_1d = |n: &str| nc.var_info(n).is_some_and(|v| v.dims.len() <= 1);
    let name = match &options.variables.time {
        Some(t) => t.clone(),
        None => TIME_NAMES
            .iter()
            .map(|n| n.to_string())
            .find(|n| is_1d(n))
            .or_else(|| nc.var_names().into_iter().find(|n| is_1d(n) && nc.attr_string(n, "units").is_some_and(|u| u.contains(" since "))))
            .ok_or_else(|| nc.missing(format!("no time axis (tried {TIME_NAMES:?} and variables with units \"... since ...\")")))?,
    };
    if !nc.has_var(&name) {
        return Err(nc.missing(format!("no time variable `{name}`")));
    }
    Ok(select_time(nc, &name, None)?.1)
}

/// Checks that `next` (from `path`) has the grid of `first` (from `first_path`).
fn same_grid(first: &Source, first_path: &Path, next: &Source, path: &Path) -> Result<()> {
    let mismatch = |what: String| Error::GridMismatch {
        path: path.to_path_buf(),
        message: format!("does not fit the series: {what} (the first file is {})", first_path.display()),
    };
    if (first.nj, first.ni) != (next.nj, next.ni) {
        return Err(mismatch(format!(
            "its grid has {} x {} points in the selection, the first file's {} x {}",
            next.nj, next.ni, first.nj, first.ni
        )));
    }
    let layouts_agree = match (&first.layout, &next.layout) {
        (Layout::Curvilinear, Layout::Curvilinear) => true,
        (Layout::Regular { lat: a, lon: b }, Layout::Regular { lat: c, lon: d }) => {
            let close = |x: &[f64], y: &[f64]| x.len() == y.len() && x.iter().zip(y).all(|(p, q)| (p - q).abs() <= 1e-9);
            close(a, c) && close(b, d)
        }
        _ => false,
    };
    if !layouts_agree {
        return Err(mismatch("its coordinates or grid layout differ".into()));
    }
    let differs = first.latlon.iter().zip(&next.latlon).position(|(p, q)| {
        let d = |a: f64, b: f64| !((a - b).abs() <= 1e-9 || (a.is_nan() && b.is_nan()));
        d(p.lat_deg, q.lat_deg) || d(p.lon_deg, q.lon_deg)
    });
    if let Some(k) = differs {
        let (p, q) = (first.latlon[k], next.latlon[k]);
        return Err(mismatch(format!(
            "point {k} lies at ({:.6}°N, {:.6}°E), in the first file at ({:.6}°N, {:.6}°E)",
            q.lat_deg, q.lon_deg, p.lat_deg, p.lon_deg
        )));
    }
    Ok(())
}

/// Loads the files of `paths` (in order; see [`expand_glob`] for patterns) as one time series
/// (see the module documentation). `options` apply as to one file; the time window selects on
/// the joined time axis.
pub fn load_netcdf_series(paths: &[PathBuf], options: &NetcdfOptions) -> Result<GriddedField> {
    options.validate()?;
    if paths.is_empty() {
        return Err(Error::invalid("a series needs at least one file"));
    }
    if paths.len() > MAX_SERIES_FILES {
        return Err(Error::invalid(format!("a series of {} files is more than {MAX_SERIES_FILES}", paths.len())));
    }
    // Step 1 on every file: its time axis alone, and the order across files.
    let mut axes: Vec<Vec<f64>> = Vec::with_capacity(paths.len());
    for (i, path) in paths.iter().enumerate() {
        let nc = NcFile::open(path)?;
        let times = time_axis(&nc, options)?;
        if let (Some(prev), Some(first)) = (axes.last().and_then(|a: &Vec<f64>| a.last()), times.first()) {
            if !(*first > *prev) {
                return Err(Error::GridMismatch {
                    path: path.clone(),
                    message: format!(
                        "does not follow {} in time: its first time {} (Unix s) is not after that file's last, {} \
                         (times overlap or descend; list the files in time order)",
                        paths[i - 1].display(),
                        first,
                        prev
                    ),
                });
            }
        }
        axes.push(times);
    }
    let joined: Vec<f64> = axes.iter().flatten().copied().collect();
    let (k0, k1) = match options.time_window_unix_s {
        None => (0, joined.len() - 1),
        Some((a, b)) => select_steps(&joined, a, b).ok_or_else(|| {
            Error::EmptySelection(format!(
                "time window [{a}, {b}] (Unix s) does not overlap the series' time span [{}, {}] ({} to {})",
                joined[0],
                joined[joined.len() - 1],
                paths[0].display(),
                paths[paths.len() - 1].display()
            ))
        })?,
    };
    // Steps 2-3 on the files holding chosen steps, with each file's own window on its steps.
    let mut joined_source: Option<(Source, usize)> = None;
    let mut first_nc: Option<NcFile> = None;
    let mut offset = 0;
    let mut used = 0;
    for (i, (path, axis)) in paths.iter().zip(&axes).enumerate() {
        let (lo, hi) = (offset, offset + axis.len());
        offset = hi;
        let (a, b) = (k0.max(lo), (k1 + 1).min(hi));
        if a >= b {
            continue;
        }
        let nc = NcFile::open(path)?;
        let window = Some((axis[a - lo], axis[b - 1 - lo]));
        let source = read_source(&nc, &NetcdfOptions { time_window_unix_s: window, ..options.clone() })?;
        if source.times_unix_s.len() != b - a {
            return Err(nc.format_error(format!("the reader kept {} steps of the {} chosen", source.times_unix_s.len(), b - a)));
        }
        used += 1;
        match &mut joined_source {
            None => {
                joined_source = Some((source, i));
                first_nc = Some(nc);
            }
            Some((all, first)) => {
                same_grid(all, &paths[*first], &source, path)?;
                for (c, d) in all.class.iter_mut().zip(&source.class) {
                    *c = (*c).max(*d);
                }
                all.east_north.extend(source.east_north);
                all.times_unix_s.extend(source.times_unix_s);
            }
        }
    }
    let (Some((mut source, _)), Some(nc)) = (joined_source, first_nc) else {
        return Err(Error::Internal("a non-empty time selection chose no file".into()));
    };
    if used > 1 {
        source.description = format!("{} + {} more files", source.description, used - 1);
    }
    build_field(&nc, options, source)
}

/// Loads what a command-line spec names: one path, or several separated by commas, each of
/// which may be a pattern (see [`expand_glob`]): one file loads as [`super::load_netcdf`] does,
/// several as one series.
pub fn load_netcdf_spec(spec: &str, options: &NetcdfOptions) -> Result<GriddedField> {
    let mut paths = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        paths.extend(expand_glob(Path::new(part))?);
    }
    match paths.as_slice() {
        [one] => super::load_netcdf(one, options),
        _ => load_netcdf_series(&paths, options),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glob_patterns_match_whole_names() {
        assert!(matches(b"day_*.nc", b"day_01.nc"));
        assert!(!matches(b"day_*.nc", b"day_01.nc4"));
        assert!(matches(b"day_0?.nc", b"day_07.nc"));
        assert!(!matches(b"day_0?.nc", b"day_17.nc"));
        assert!(matches(b"day_[0-2]*", b"day_1x"));
        assert!(!matches(b"day_[!0-2]*", b"day_1x"));
        assert!(matches(b"*", b""));
        assert!(matches(b"a*b*c", b"aXXbYYc"));
        assert!(!matches(b"a*b*c", b"aXXbYY"));
    }

    #[test]
    fn globs_expand_sorted_and_refuse_what_matches_nothing() {
        let dir = std::env::temp_dir().join(format!("ocean_nav_glob_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for n in ["b_2.nc", "b_1.nc", "b_10.nc", "other.txt"] {
            std::fs::write(dir.join(n), b"").unwrap();
        }
        let got = expand_glob(&dir.join("b_*.nc")).unwrap();
        let names: Vec<_> = got.iter().map(|p| p.file_name().unwrap().to_str().unwrap().to_string()).collect();
        assert_eq!(names, ["b_1.nc", "b_10.nc", "b_2.nc"]);
        assert_eq!(expand_glob(&dir.join("other.txt")).unwrap(), vec![dir.join("other.txt")]);
        assert!(matches!(expand_glob(&dir.join("z*.nc")), Err(Error::FileNotFound { .. })));
        assert!(matches!(expand_glob(&dir.join("*").join("a.nc")), Err(Error::InvalidArgument(_))));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
