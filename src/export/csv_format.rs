//! CSV: one row per point, a header row of column names with units (`t_s`, `time_utc`, ...),
//! written and read by the `csv` crate. Missing values (lat/lon of a plane route, the turn rate
//! of a time-optimal path) are empty cells.

use super::{iso8601_utc, Route, RoutePoint};
use crate::error::{Error, Result};

/// One CSV row; `time_utc` is the ISO 8601 form of `unix_time_s`, for people and spreadsheets.
#[derive(serde::Serialize, serde::Deserialize)]
struct Row {
    t_s: f64,
    time_utc: String,
    unix_time_s: f64,
    x_m: f64,
    y_m: f64,
    heading_rad: f64,
    turn_rate_radps: Option<f64>,
    lat_deg: Option<f64>,
    lon_deg: Option<f64>,
}

fn present(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

pub(super) fn write(route: &Route) -> Result<String> {
    let mut out = csv::Writer::from_writer(Vec::new());
    for p in &route.points {
        let row = Row {
            t_s: p.t_s,
            time_utc: iso8601_utc(p.unix_time_s)?,
            unix_time_s: p.unix_time_s,
            x_m: p.x_m,
            y_m: p.y_m,
            heading_rad: p.heading_rad,
            turn_rate_radps: present(p.turn_rate_radps),
            lat_deg: present(p.lat_deg),
            lon_deg: present(p.lon_deg),
        };
        out.serialize(row).map_err(|e| Error::Internal(format!("CSV: {e}")))?;
    }
    let bytes = out.into_inner().map_err(|e| Error::Internal(format!("CSV: {e}")))?;
    String::from_utf8(bytes).map_err(|e| Error::Internal(format!("CSV: {e}")))
}

pub(super) fn read(text: &str) -> std::result::Result<Vec<RoutePoint>, String> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let mut points = Vec::new();
    for (k, row) in reader.deserialize::<Row>().enumerate() {
        let row = row.map_err(|e| format!("CSV row {}: {e}", k + 1))?;
        points.push(RoutePoint {
            t_s: row.t_s,
            unix_time_s: row.unix_time_s,
            x_m: row.x_m,
            y_m: row.y_m,
            heading_rad: row.heading_rad,
            turn_rate_radps: row.turn_rate_radps.unwrap_or(f64::NAN),
            lat_deg: row.lat_deg.unwrap_or(f64::NAN),
            lon_deg: row.lon_deg.unwrap_or(f64::NAN),
        });
    }
    if points.is_empty() {
        return Err("no CSV rows of route points".into());
    }
    Ok(points)
}
