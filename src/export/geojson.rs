//! GeoJSON (RFC 7946): a FeatureCollection with the route as one `LineString` feature
//! (`[lon, lat]` positions, WGS 84, as the RFC requires) and one `Point` feature per point
//! carrying its time, plane position, heading and turn rate as properties. Built and read with
//! `serde_json`.

use serde_json::{json, Value};

use super::{iso8601_utc, Route, RoutePoint};
use crate::error::{Error, Result};

/// Numbers that JSON cannot hold (NaN) become `null`.
fn number(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

pub(super) fn write(route: &Route) -> Result<String> {
    let line: Vec<Value> = route.points.iter().map(|p| json!([p.lon_deg, p.lat_deg])).collect();
    let first = &route.points[0];
    let last = &route.points[route.points.len() - 1];
    let mut features = vec![json!({
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": line},
        "properties": {
            "name": route.name,
            "role": "route",
            "start_time_utc": iso8601_utc(first.unix_time_s)?,
            "end_time_utc": iso8601_utc(last.unix_time_s)?,
            "points": route.points.len(),
        },
    })];
    for (k, p) in route.points.iter().enumerate() {
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [p.lon_deg, p.lat_deg]},
            "properties": {
                "role": "waypoint",
                "index": k,
                "t_s": p.t_s,
                "time_utc": iso8601_utc(p.unix_time_s)?,
                "unix_time_s": p.unix_time_s,
                "x_m": p.x_m,
                "y_m": p.y_m,
                "heading_rad": p.heading_rad,
                "turn_rate_radps": number(p.turn_rate_radps),
            },
        }));
    }
    let collection = json!({"type": "FeatureCollection", "features": features});
    serde_json::to_string_pretty(&collection).map_err(|e| Error::Internal(format!("GeoJSON: {e}")))
}

fn field(properties: &Value, name: &str, k: usize) -> std::result::Result<f64, String> {
    match &properties[name] {
        Value::Null => Ok(f64::NAN),
        v => v.as_f64().ok_or_else(|| format!("waypoint {k}: property {name} is not a number")),
    }
}

pub(super) fn read(text: &str) -> std::result::Result<Vec<RoutePoint>, String> {
    let doc: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    if doc["type"] != "FeatureCollection" {
        return Err("not a GeoJSON FeatureCollection".into());
    }
    let features = doc["features"].as_array().ok_or("the FeatureCollection has no features array")?;
    let mut points = Vec::new();
    for f in features.iter().filter(|f| f["properties"]["role"] == "waypoint") {
        let k = points.len();
        let at = f["geometry"]["coordinates"].as_array().filter(|c| c.len() >= 2).ok_or(format!("waypoint {k}: no coordinates"))?;
        let (lon, lat) = (at[0].as_f64(), at[1].as_f64());
        let (Some(lon_deg), Some(lat_deg)) = (lon, lat) else { return Err(format!("waypoint {k}: coordinates are not numbers")) };
        let p = &f["properties"];
        points.push(RoutePoint {
            t_s: field(p, "t_s", k)?,
            unix_time_s: field(p, "unix_time_s", k)?,
            x_m: field(p, "x_m", k)?,
            y_m: field(p, "y_m", k)?,
            heading_rad: field(p, "heading_rad", k)?,
            turn_rate_radps: field(p, "turn_rate_radps", k)?,
            lat_deg,
            lon_deg,
        });
    }
    if points.is_empty() {
        return Err("no waypoint features".into());
    }
    Ok(points)
}
