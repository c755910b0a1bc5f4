//! Plans and trajectories out, in the formats other tools read: GeoJSON (RFC 7946: GIS, web
//! maps), CSV (spreadsheets, pandas, MATLAB's `readtable`) and the Slocum glider's goto-list
//! waypoint file (`goto_lNN.ma`, see [`slocum`]). Each writer has a reader, used by the
//! round-trip tests and by anyone who wants the points back.
//!
//! Every route is a list of [`RoutePoint`]s: the time, the position in the field's plane and,
//! when the field is geographic, in latitude/longitude; the heading wrapped to (−π, π]. Plans
//! ([`Route::from_plan`]), simulated tracks ([`Route::from_trajectory`]) and time-optimal paths
//! ([`Route::from_path`]) all become routes.

// The `ocean-nav plan` command line (clap): only with the binary's feature, so the library builds
// without `eval`/`train` (the default features, the packagers' and the fuzz build).
#[cfg(feature = "eval")]
pub mod cli;
mod csv_format;
mod geojson;
pub mod slocum;

use crate::controllers::time_optimal::PathPoint;
use crate::controllers::Plan;
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::missions::TrajectoryPoint;
use crate::vehicle::wrap_angle;

pub use slocum::{format_ddmm, parse_ddmm, SlocumOptions};

/// One point of a route.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoutePoint {
    /// Seconds from the field's start.
    pub t_s: f64,
    /// The same instant as Unix time (s since 1970-01-01 UTC).
    pub unix_time_s: f64,
    /// Position in the field's local east-north plane (m).
    pub x_m: f64,
    pub y_m: f64,
    /// Heading through the water, rad counter-clockwise from east, in (−π, π].
    pub heading_rad: f64,
    /// Turn rate held from this point to the next (rad/s); NaN when the source has none (a
    /// time-optimal path).
    pub turn_rate_radps: f64,
    /// Latitude and longitude (degrees, WGS 84) when the field is geographic; NaN otherwise.
    pub lat_deg: f64,
    pub lon_deg: f64,
}

/// A route: its points in time order and a name for the files' headers.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pub name: String,
    pub points: Vec<RoutePoint>,
}

/// The file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    GeoJson = 0,
    Csv = 1,
    Slocum = 2,
}

impl ExportFormat {
    /// The format from its C code (`OceanNavExportFormat`).
    pub fn from_code(code: i32) -> Result<Self> {
        match code {
            0 => Ok(ExportFormat::GeoJson),
            1 => Ok(ExportFormat::Csv),
            2 => Ok(ExportFormat::Slocum),
            other => Err(Error::invalid(format!("unknown export format {other} (0 = GeoJSON, 1 = CSV, 2 = Slocum goto list)"))),
        }
    }

    /// The format from its name: `geojson`, `csv` or `slocum`.
    pub fn from_name(name: &str) -> Result<Self> {
        match name.to_ascii_lowercase().as_str() {
            "geojson" | "json" => Ok(ExportFormat::GeoJson),
            "csv" => Ok(ExportFormat::Csv),
            "slocum" | "ma" | "goto" => Ok(ExportFormat::Slocum),
            other => Err(Error::invalid(format!("unknown export format '{other}' (geojson, csv or slocum)"))),
        }
    }
}

impl RoutePoint {
    fn at(field: &dyn CurrentField, t_s: f64, x_m: f64, y_m: f64, heading_rad: f64, turn_rate_radps: f64) -> Self {
        let geo = field.xy_to_latlon(x_m, y_m);
        RoutePoint {
            t_s,
            unix_time_s: field.start_unix_s() + t_s,
            x_m,
            y_m,
            heading_rad: wrap_angle(heading_rad),
            turn_rate_radps,
            lat_deg: geo.map_or(f64::NAN, |p| p.lat_deg),
            lon_deg: geo.map_or(f64::NAN, |p| p.lon_deg),
        }
    }

    /// Whether the point has latitude/longitude.
    pub fn is_geographic(&self) -> bool {
        self.lat_deg.is_finite() && self.lon_deg.is_finite()
    }
}

impl Route {
    /// The waypoints of an iLQR plan.
    pub fn from_plan(name: impl Into<String>, field: &dyn CurrentField, plan: &Plan) -> Self {
        let points = plan
            .waypoints
            .iter()
            .map(|w| RoutePoint::at(field, w.t_s, w.state.x_m, w.state.y_m, w.state.heading_rad, w.turn_rate_radps))
            .collect();
        Route { name: name.into(), points }
    }

    /// A simulated track (`missions::rollout`).
    pub fn from_trajectory(name: impl Into<String>, field: &dyn CurrentField, track: &[TrajectoryPoint]) -> Self {
        let points =
            track.iter().map(|p| RoutePoint::at(field, p.t_s, p.state.x_m, p.state.y_m, p.state.heading_rad, p.turn_rate_radps)).collect();
        Route { name: name.into(), points }
    }

    /// A time-optimal path (`min_travel_time`); it has headings but no turn rates.
    pub fn from_path(name: impl Into<String>, field: &dyn CurrentField, path: &[PathPoint]) -> Self {
        let points = path.iter().map(|p| RoutePoint::at(field, p.t_s, p.x_m, p.y_m, p.heading_rad, f64::NAN)).collect();
        Route { name: name.into(), points }
    }

    /// Points given directly (the C API's waypoints); headings are wrapped here.
    pub fn from_points(name: impl Into<String>, points: impl IntoIterator<Item = RoutePoint>) -> Self {
        let points = points.into_iter().map(|p| RoutePoint { heading_rad: wrap_angle(p.heading_rad), ..p }).collect();
        Route { name: name.into(), points }
    }

    /// Checks what every format needs: at least one point, finite times and positions, times in
    /// order.
    pub fn validate(&self) -> Result<()> {
        if self.points.is_empty() {
            return Err(Error::invalid("the route has no points"));
        }
        for (k, p) in self.points.iter().enumerate() {
            for (what, v) in
                [("t_s", p.t_s), ("unix_time_s", p.unix_time_s), ("x_m", p.x_m), ("y_m", p.y_m), ("heading_rad", p.heading_rad)]
            {
                if !v.is_finite() {
                    return Err(Error::invalid(format!("point {k}: {what} is {v}")));
                }
            }
            if k > 0 && p.t_s < self.points[k - 1].t_s {
                return Err(Error::invalid(format!("point {k}: time {} s is before the previous point's", p.t_s)));
            }
        }
        Ok(())
    }

    /// Fails unless every point has latitude/longitude (GeoJSON and the Slocum file are
    /// geographic formats).
    fn require_geographic(&self, format: &str) -> Result<()> {
        match self.points.iter().position(|p| !p.is_geographic()) {
            None => Ok(()),
            Some(k) => Err(Error::Unsupported(format!(
                "{format} needs latitude/longitude, and point {k} has none: plan on a geographic field (a NetCDF file)"
            ))),
        }
    }

    /// The route as text in `format`.
    pub fn write(&self, format: ExportFormat, slocum: &SlocumOptions) -> Result<String> {
        self.validate()?;
        match format {
            ExportFormat::GeoJson => {
                self.require_geographic("GeoJSON")?;
                geojson::write(self)
            }
            ExportFormat::Csv => csv_format::write(self),
            ExportFormat::Slocum => {
                self.require_geographic("a Slocum goto list")?;
                slocum::write(self, slocum)
            }
        }
    }

    /// Writes the route to `path` in `format`.
    pub fn write_file(&self, path: &std::path::Path, format: ExportFormat, slocum: &SlocumOptions) -> Result<()> {
        let text = self.write(format, slocum)?;
        std::fs::write(path, text).map_err(|e| Error::FileNotFound { path: path.to_path_buf(), message: format!("cannot write: {e}") })
    }
}

/// Reads a route back from text written by [`Route::write`] (a Slocum file gives only the
/// positions: lat/lon, other fields NaN). `what` names the source in errors.
pub fn read(text: &str, format: ExportFormat, what: &str) -> Result<Vec<RoutePoint>> {
    let malformed = |message: String| Error::Format { path: what.into(), message };
    match format {
        ExportFormat::GeoJson => geojson::read(text).map_err(malformed),
        ExportFormat::Csv => csv_format::read(text).map_err(malformed),
        ExportFormat::Slocum => slocum::read(text).map_err(malformed),
    }
}

/// Unix time (s) as ISO 8601 UTC with millisecond precision, `2024-01-05T12:00:00.000Z`.
pub fn iso8601_utc(unix_s: f64) -> Result<String> {
    let ms = (unix_s * 1e3).round();
    if !ms.is_finite() || ms.abs() > 8.0e15 {
        return Err(Error::invalid(format!("time {unix_s} s cannot be written as a date")));
    }
    let ts = jiff::Timestamp::from_millisecond(ms as i64).map_err(|e| Error::invalid(format!("time {unix_s} s: {e}")))?;
    Ok(format!("{ts:.3}"))
}

/// ISO 8601 / RFC 3339 date-time with a UTC offset (`2024-01-05T12:00:00Z`,
/// `2024-01-05T04:00:00-08:00`) as Unix time (s).
pub fn parse_iso8601(text: &str) -> Result<f64> {
    let ts: jiff::Timestamp = text
        .trim()
        .parse()
        .map_err(|e| Error::invalid(format!("'{text}' is not an ISO 8601 date-time with a UTC offset (e.g. 2024-01-05T12:00:00Z): {e}")))?;
    Ok(ts.as_millisecond() as f64 / 1e3)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A route of `n` geographic points along a curve, headings going round several times.
    pub(super) fn sample_route(n: usize) -> Route {
        let points = (0..n)
            .map(|k| {
                let t = k as f64 * 60.0;
                RoutePoint {
                    t_s: t,
                    unix_time_s: 1_704_067_200.0 + t,
                    x_m: 1000.0 + 37.5 * k as f64,
                    y_m: -250.0 + 11.25 * (k as f64).powi(2),
                    heading_rad: wrap_angle(-17.2 + 0.9 * k as f64),
                    turn_rate_radps: if k + 1 == n { 0.0 } else { 0.015 * (k as f64).sin() },
                    lat_deg: 44.5 + 0.0123456 * k as f64,
                    lon_deg: -124.75 + 0.0234567 * k as f64,
                }
            })
            .collect();
        Route { name: "test route, with a comma".into(), points }
    }

    #[test]
    fn headings_are_wrapped_at_the_edge() {
        let route = Route::from_points("r", [RoutePoint { heading_rad: -17.2, ..sample_route(1).points[0] }]);
        let h = route.points[0].heading_rad;
        assert!(h > -std::f64::consts::PI && h <= std::f64::consts::PI);
        assert!((h.sin() - (-17.2f64).sin()).abs() < 1e-12 && (h.cos() - (-17.2f64).cos()).abs() < 1e-12);
    }

    #[test]
    fn iso8601_round_trips_and_needs_an_offset() {
        for t in [0.0, 1_704_067_200.0, 1_704_067_200.125, 1_735_689_599.999] {
            let text = iso8601_utc(t).unwrap();
            assert!(text.ends_with('Z'), "{text}");
            assert!((parse_iso8601(&text).unwrap() - t).abs() < 1e-6, "{text}");
        }
        assert_eq!(iso8601_utc(1_704_067_200.0).unwrap(), "2024-01-01T00:00:00.000Z");
        assert_eq!(parse_iso8601("2024-01-01T04:00:00-08:00").unwrap(), 1_704_110_400.0);
        assert!(parse_iso8601("2024-01-01T00:00:00").is_err());
        assert!(parse_iso8601("yesterday").is_err());
        assert!(iso8601_utc(f64::NAN).is_err());
    }

    #[test]
    fn every_format_round_trips() {
        let route = sample_route(7);
        let slocum = SlocumOptions { min_spacing_m: 0.0, ..SlocumOptions::default() };
        for format in [ExportFormat::GeoJson, ExportFormat::Csv, ExportFormat::Slocum] {
            let text = route.write(format, &slocum).unwrap();
            let back = read(&text, format, "test").unwrap();
            match format {
                ExportFormat::Slocum => {
                    // The goto list holds the positions after the start, to 1e-4 minute (~0.2 m).
                    assert_eq!(back.len(), route.points.len() - 1);
                    for (a, b) in route.points[1..].iter().zip(&back) {
                        assert!((a.lat_deg - b.lat_deg).abs() <= 0.5e-4 / 60.0 + 1e-12, "{a:?} {b:?}");
                        assert!((a.lon_deg - b.lon_deg).abs() <= 0.5e-4 / 60.0 + 1e-12, "{a:?} {b:?}");
                    }
                }
                _ => assert_eq!(back, route.points, "{format:?}:\n{text}"),
            }
        }
    }

    #[test]
    fn geographic_formats_refuse_plane_routes_and_bad_routes_are_refused() {
        let mut route = sample_route(3);
        for p in &mut route.points {
            p.lat_deg = f64::NAN;
            p.lon_deg = f64::NAN;
        }
        let opts = SlocumOptions::default();
        assert!(matches!(route.write(ExportFormat::GeoJson, &opts), Err(Error::Unsupported(_))));
        assert!(matches!(route.write(ExportFormat::Slocum, &opts), Err(Error::Unsupported(_))));
        let text = route.write(ExportFormat::Csv, &opts).unwrap();
        let back = read(&text, ExportFormat::Csv, "t").unwrap();
        assert!(back.iter().all(|p| p.lat_deg.is_nan()) && back[2].x_m == route.points[2].x_m);
        assert!(Route { name: "e".into(), points: vec![] }.write(ExportFormat::Csv, &opts).is_err());
        let mut backwards = sample_route(3);
        backwards.points[2].t_s = -1.0;
        assert!(backwards.write(ExportFormat::Csv, &opts).is_err());
        for format in [ExportFormat::GeoJson, ExportFormat::Csv, ExportFormat::Slocum] {
            assert!(matches!(read("not a route", format, "junk"), Err(Error::Format { .. })), "{format:?}");
        }
    }

    #[test]
    fn format_names_and_codes() {
        assert_eq!(ExportFormat::from_name("GeoJSON").unwrap(), ExportFormat::GeoJson);
        assert_eq!(ExportFormat::from_code(2).unwrap(), ExportFormat::Slocum);
        assert!(ExportFormat::from_code(3).is_err() && ExportFormat::from_name("kml").is_err());
    }
}
