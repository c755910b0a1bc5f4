//! Real-data suites at a glider's scale: areas of ocean-model files (a bounding box in
//! longitude/latitude), a glider speed, a range of mission distances and a time limit that fit
//! the data.
//!
//! Two presets ship, both on the shared test files:
//! - **shelf**: three 8–15 km × 15 km areas of the WCOFS ROMS file off Oregon (3 h of hourly data), a
//!   0.5 m/s glider, missions of 2–4 km that fit the 3 h;
//! - **basin**: three ocean-basin areas of the CMEMS month (1°, 5-day steps, 25 days) — the
//!   Gulf Stream, the equatorial Pacific and the Antarctic Circumpolar Current south of the
//!   Indian Ocean — a 0.4 m/s glider, missions of 300–800 km (several 1° cells) within 25 days.
//!
//! Each area is loaded from its file with the box as the loader's bounding box (so only that
//! hyperslab is read and the local plane stays within the loader's limit), and its trials are
//! drawn like the artificial ones: seeded, start and goal in water, separated as asked. The
//! draws rejected on the way are counted in the suite and reported beside the tables.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::trials::{generate_trials_counted, MissionTemplate, Suite};
use crate::error::{Error, Result};
use crate::fields::netcdf::load_netcdf_spec;
use crate::fields::{CurrentField, NetcdfOptions};
use crate::geo::LatLonBox;
use crate::vehicle::Glider;

/// One real-data area and the missions flown in it.
#[derive(Debug, Clone, PartialEq)]
pub struct RealArea {
    /// Suite name in tables and file names.
    pub name: String,
    /// The ocean-model file.
    pub file: PathBuf,
    /// The area, in longitude/latitude.
    pub area: LatLonBox,
    /// Glider speed through the water (m/s).
    pub speed_mps: f64,
    /// Start–goal distance range (m).
    pub min_distance_m: f64,
    pub max_distance_m: f64,
    /// Mission time limit (s); `None`: the data's whole span (missions start at its first step).
    pub time_limit_s: Option<f64>,
    /// Control interval (s).
    pub dt_s: f64,
    /// Goal radius (m).
    pub goal_radius_m: f64,
    /// Start and goal keep this far from the area's edges (m).
    pub margin_m: f64,
}

/// Names of the presets [`preset_areas`] knows.
pub const PRESETS: [&str; 2] = ["shelf", "basin"];

/// Default file of the shelf preset (in the data directory).
pub const SHELF_FILE: &str = "WCOFS_subset.nc";
/// Default file of the basin preset (in the data directory).
pub const BASIN_FILE: &str = "cmems_glo_cur_2024-01_1deg_5day.nc";

fn lon_lat_box(west_deg: f64, south_deg: f64, east_deg: f64, north_deg: f64) -> LatLonBox {
    LatLonBox { south_deg, north_deg, west_deg, east_deg }
}

/// The WCOFS shelf areas: boxes of 0.19° × 0.14° of open shelf water off Oregon (8–15 km × 15 km after the loader clips them to the data), a 0.5 m/s glider,
/// 2–4 km missions (4000–8000 s in still water) within the file's 3 h, 60 s steps.
pub fn shelf_areas(file: &Path) -> Vec<RealArea> {
    let area = |name: &str, b: LatLonBox| RealArea {
        name: name.to_string(),
        file: file.to_path_buf(),
        area: b,
        speed_mps: 0.5,
        min_distance_m: 2_000.0,
        max_distance_m: 4_000.0,
        time_limit_s: None,
        dt_s: 60.0,
        goal_radius_m: 200.0,
        margin_m: 1_000.0,
    };
    vec![
        area("shelf_south", lon_lat_box(-124.75, 44.02, -124.56, 44.16)),
        area("shelf_central", lon_lat_box(-125.05, 44.92, -124.86, 45.06)),
        area("shelf_north", lon_lat_box(-125.15, 45.62, -124.96, 45.76)),
    ]
}

/// The CMEMS basin areas (each about 1100–1800 km across, mostly water, well inside the
/// loader's 2000 km half-width): the Gulf Stream after it leaves Cape Hatteras, the equatorial
/// Pacific (South Equatorial Current and North Equatorial Countercurrent), and the Antarctic
/// Circumpolar Current south of the Indian Ocean. A 0.4 m/s glider (864 km in still water in
/// 25 days), 300–800 km missions, 30 min steps, a 10 km goal radius.
pub fn basin_areas(file: &Path) -> Vec<RealArea> {
    let area = |name: &str, b: LatLonBox| RealArea {
        name: name.to_string(),
        file: file.to_path_buf(),
        area: b,
        speed_mps: 0.4,
        min_distance_m: 300_000.0,
        max_distance_m: 800_000.0,
        time_limit_s: None,
        dt_s: 1_800.0,
        goal_radius_m: 10_000.0,
        margin_m: 60_000.0,
    };
    vec![
        area("gulf_stream", lon_lat_box(-72.0, 33.0, -52.0, 41.0)),
        area("equatorial_pacific", lon_lat_box(-150.0, -5.0, -130.0, 8.0)),
        area("acc_indian", lon_lat_box(85.0, -55.0, 110.0, -45.0)),
    ]
}

/// The areas of a preset by name (see [`PRESETS`]), on the given files.
pub fn preset_areas(name: &str, shelf_file: &Path, basin_file: &Path) -> Result<Vec<RealArea>> {
    match name {
        "shelf" => Ok(shelf_areas(shelf_file)),
        "basin" => Ok(basin_areas(basin_file)),
        other => Err(Error::invalid(format!("unknown real-data preset `{other}` (available: {}, none)", PRESETS.join(", ")))),
    }
}

/// Changes the command line may make to every real area.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Overrides {
    pub speed_mps: Option<f64>,
    pub distance_m: Option<(f64, f64)>,
    pub time_limit_s: Option<f64>,
    pub dt_s: Option<f64>,
}

impl Overrides {
    /// Applies the overrides, checking every number.
    pub fn apply(&self, area: &mut RealArea) -> Result<()> {
        if let Some(v) = self.speed_mps {
            area.speed_mps = crate::error::ensure_positive("real-data vehicle speed (m/s)", v)?;
        }
        if let Some((lo, hi)) = self.distance_m {
            if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
                return Err(Error::invalid(format!("mission distance range [{lo}, {hi}] m must satisfy 0 <= min < max")));
            }
            area.min_distance_m = lo;
            area.max_distance_m = hi;
        }
        if let Some(t) = self.time_limit_s {
            area.time_limit_s = Some(crate::error::ensure_positive("real-data time limit (s)", t)?);
        }
        if let Some(dt) = self.dt_s {
            area.dt_s = crate::error::ensure_positive("real-data control interval (s)", dt)?;
        }
        Ok(())
    }
}

/// Parses `NAME=WEST,SOUTH,EAST,NORTH[@FILE]` (degrees, the GeoJSON bbox order) into an area
/// with the basin preset's mission settings; without `@FILE` the area is on `default_file`.
pub fn parse_area(spec: &str, default_file: &Path) -> Result<RealArea> {
    let bad = |why: &str| Error::invalid(format!("--area `{spec}`: {why} (expected NAME=WEST,SOUTH,EAST,NORTH[@FILE], degrees)"));
    let (name, rest) = spec.split_once('=').ok_or_else(|| bad("no `=`"))?;
    let name = name.trim();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        return Err(bad("the name must be letters, digits, `_` or `-`"));
    }
    let (bbox, file) = match rest.split_once('@') {
        Some((b, f)) => (b, PathBuf::from(f)),
        None => (rest, default_file.to_path_buf()),
    };
    let values: Vec<f64> = bbox
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad("a number does not parse"))?;
    let [west, south, east, north] = values[..] else {
        return Err(bad("four numbers are needed"));
    };
    let area = lon_lat_box(west, south, east, north);
    area.validate().map_err(|e| bad(&e.to_string()))?;
    let mut out = basin_areas(&file).swap_remove(0);
    out.name = name.to_string();
    out.area = area;
    Ok(out)
}

/// Loads `file` (one file, or several of one time series: comma-separated or a glob) cropped
/// to the area's box, as the area's own field is: a forecast file for the area is loaded so,
/// and shares the truth's local frame.
pub fn load_area_field(area: &RealArea, file: &Path) -> Result<crate::fields::GriddedField> {
    let options = NetcdfOptions { area: Some(area.area), ..NetcdfOptions::default() };
    load_netcdf_spec(&file.to_string_lossy(), &options)
}

/// The area's suite with the methods deciding on `file` (loaded with the area's box) while the
/// trials fly the truth: named `NAME+file`, the truth suite's trials, T* the truth's. Fails
/// with an error naming the file when it does not load for the area's box or its frame or
/// times do not fit the truth.
pub fn with_forecast_file(truth: &Suite, area: &RealArea, file: &Path) -> Result<Suite> {
    let name = |e: Error| Error::invalid(format!("forecast file {} for area {}: {e}", file.display(), area.name));
    let forecast = load_area_field(area, file).map_err(name)?;
    // The same frame (refused otherwise) and times that cover the truth's missions.
    crate::fields::align_forecast(truth.field.as_ref(), &forecast, |seen| {
        let (t, e) = (truth.field.extent(), seen.extent());
        if e.t_min_s > t.t_min_s + 1e-6 || e.t_max_s < t.t_max_s - 1e-6 {
            return Err(Error::invalid(format!(
                "its data span [{:.0}, {:.0}] s on the truth's clock does not cover the truth's [{:.0}, {:.0}] s",
                e.t_min_s, e.t_max_s, t.t_min_s, t.t_max_s
            )));
        }
        Ok(())
    })
    .map_err(name)?;
    let mut s = truth.clone();
    s.name = format!("{}+file", truth.name);
    s.template.forecast = None;
    s.forecast_field = Some(Arc::new(forecast));
    s.note = format!("{} Methods decide on the forecast file {}.", truth.note, file.display()).trim().to_string();
    Ok(s)
}

/// Loads the area's field and draws its trials.
pub fn real_suite(area: &RealArea, trials: usize, seed: u64) -> Result<Suite> {
    let field = load_area_field(area, &area.file)?;
    let extent = field.extent();
    let span_s = extent.t_max_s - extent.t_min_s;
    let time_limit_s = area.time_limit_s.unwrap_or(span_s);
    if !(span_s > 0.0) || !time_limit_s.is_finite() {
        return Err(Error::invalid(format!(
            "{} in {}: the data span {span_s} s leaves no time for a mission",
            area.name,
            area.file.display()
        )));
    }
    let template = MissionTemplate {
        glider: Glider { speed_mps: area.speed_mps, ..Glider::default() },
        dt_s: area.dt_s,
        time_limit_s,
        goal_radius_m: area.goal_radius_m,
        margin_m: area.margin_m,
        min_separation_m: area.min_distance_m,
        max_separation_m: area.max_distance_m,
        start_time_spread_s: 0.0,
        forecast: None,
    };
    let water_nodes = field.water_nodes();
    let cell_km = extent.cell_size_m / 1000.0;
    let field: Arc<dyn CurrentField> = Arc::new(field);
    let (trials, rejected_draws) = generate_trials_counted(field.as_ref(), &template, trials, seed).map_err(|e| match e {
        Error::EmptySelection(m) => Error::EmptySelection(format!(
            "{m} (area {} of {}: {:.0} km × {:.0} km, {water_nodes} water nodes, distances {:.0}–{:.0} km)",
            area.name,
            area.file.display(),
            extent.width_m() / 1000.0,
            extent.height_m() / 1000.0,
            area.min_distance_m / 1000.0,
            area.max_distance_m / 1000.0
        )),
        other => other,
    })?;
    let start = crate::evaluation::plots::utc_string(field.start_unix_s() + extent.t_min_s.max(0.0));
    let note = format!(
        "{} cropped to {}–{}, {}–{} ({:.0} km × {:.0} km, cells {cell_km:.1} km, {:.1} h of data from {start}); \
         glider {} m/s, missions {:.0}–{:.0} km, time limit {:.1} h, steps {} s, goal radius {:.1} km",
        area.file.file_name().map_or_else(|| area.file.display().to_string(), |f| f.to_string_lossy().into_owned()),
        degrees(area.area.south_deg, 'N', 'S'),
        degrees(area.area.north_deg, 'N', 'S'),
        degrees(area.area.west_deg, 'E', 'W'),
        degrees(area.area.east_deg, 'E', 'W'),
        extent.width_m() / 1000.0,
        extent.height_m() / 1000.0,
        span_s / 3600.0,
        area.speed_mps,
        area.min_distance_m / 1000.0,
        area.max_distance_m / 1000.0,
        time_limit_s / 3600.0,
        area.dt_s,
        area.goal_radius_m / 1000.0,
    );
    Ok(Suite { name: area.name.clone(), field, template, trials, note, rejected_draws, forecast_field: None })
}

/// `12.50°N`, `3.00°S`, `72.00°W`: an angle with its hemisphere.
fn degrees(value_deg: f64, positive: char, negative: char) -> String {
    let wrapped = if positive == 'E' { crate::geo::wrap_lon_deg(value_deg) } else { value_deg };
    format!("{:.2}°{}", wrapped.abs(), if wrapped < 0.0 { negative } else { positive })
}

/// Every area's suite; the seed of area `i` is `seed + 1000 + i`.
pub fn real_suites(areas: &[RealArea], trials: usize, seed: u64) -> Result<Vec<Suite>> {
    areas.iter().enumerate().map(|(i, area)| real_suite(area, trials, seed.wrapping_add(1000 + i as u64))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn areas_parse_in_lon_lat_order_and_bad_specs_are_refused() {
        let a = parse_area("drake=-70,-62,-55,-54", Path::new("f.nc")).unwrap();
        assert_eq!(a.name, "drake");
        assert_eq!(a.area, LatLonBox { south_deg: -62.0, north_deg: -54.0, west_deg: -70.0, east_deg: -55.0 });
        assert_eq!(a.file, PathBuf::from("f.nc"));
        let b = parse_area("x=1,2,3,4@/data/other.nc", Path::new("f.nc")).unwrap();
        assert_eq!(b.file, PathBuf::from("/data/other.nc"));
        for bad in ["nobox", "a=1,2,3", "a=1,2,3,x", "a=3,2,1,4", "a b=1,2,3,4", "=1,2,3,4", "a=1,5,3,4"] {
            let e = parse_area(bad, Path::new("f.nc")).unwrap_err().to_string();
            assert!(e.contains("--area"), "{bad}: {e}");
        }
    }

    #[test]
    fn overrides_are_checked() {
        let mut a = shelf_areas(Path::new("f.nc")).swap_remove(0);
        Overrides { speed_mps: Some(0.3), distance_m: Some((1000.0, 3000.0)), time_limit_s: Some(7200.0), dt_s: Some(30.0) }
            .apply(&mut a)
            .unwrap();
        assert_eq!((a.speed_mps, a.min_distance_m, a.max_distance_m, a.time_limit_s, a.dt_s), (0.3, 1000.0, 3000.0, Some(7200.0), 30.0));
        assert!(Overrides { speed_mps: Some(0.0), ..Overrides::default() }.apply(&mut a).is_err());
        assert!(Overrides { distance_m: Some((3000.0, 1000.0)), ..Overrides::default() }.apply(&mut a).is_err());
        assert!(Overrides { time_limit_s: Some(f64::NAN), ..Overrides::default() }.apply(&mut a).is_err());
    }
}
