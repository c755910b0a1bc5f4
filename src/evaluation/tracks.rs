//! Every method's trajectory of one trial, as files a user can open: a CSV (one row per point
//! and method, written with the `csv` crate; a trial that ended in an error has outcome `error`
//! on every row, the track flown until the failure, and the message on its last row) and, on geographic fields, a GeoJSON
//! FeatureCollection (one LineString per method in longitude/latitude, a Point for a track that
//! failed at its start, the start and the goal
//! as points, the trial's facts as properties, written with `serde_json`).

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::{Evaluation, Suite, TrialResult};
use crate::error::{Error, Result};
use crate::fields::CurrentField;
use crate::missions::Outcome;

/// Columns of the trajectory CSV.
pub const CSV_HEADER: [&str; 14] = [
    "method",
    "outcome",
    "point",
    "t_s",
    "utc",
    "x_m",
    "y_m",
    "lon_deg",
    "lat_deg",
    "heading_rad",
    "turn_rate_radps",
    "current_east_mps",
    "current_north_mps",
    "error",
];

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::FileNotFound { path: path.to_path_buf(), message: e.to_string() }
}

/// The trajectory CSV of the given results (every kept point of every method).
pub fn trial_csv(field: &dyn CurrentField, results: &[&TrialResult]) -> Result<String> {
    let err = |e: csv::Error| Error::Internal(format!("writing a trajectory CSV: {e}"));
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(CSV_HEADER).map_err(err)?;
    let geographic = field.geo_reference().is_some();
    let start_unix_s = field.start_unix_s();
    for r in results {
        let outcome = r.outcome.map_or("error", Outcome::name);
        let last = r.trajectory.len().saturating_sub(1);
        for (k, p) in r.trajectory.iter().enumerate() {
            let ll = field.xy_to_latlon(p.state.x_m, p.state.y_m);
            let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6}"));
            let record = [
                r.method.clone(),
                outcome.to_string(),
                k.to_string(),
                p.t_s.to_string(),
                if geographic { super::plots::utc_string(start_unix_s + p.t_s) } else { String::new() },
                p.state.x_m.to_string(),
                p.state.y_m.to_string(),
                opt(ll.map(|l| l.lon_deg)),
                opt(ll.map(|l| l.lat_deg)),
                p.state.heading_rad.to_string(),
                p.turn_rate_radps.to_string(),
                p.current_mps[0].to_string(),
                p.current_mps[1].to_string(),
                if k == last { r.error.clone().unwrap_or_default() } else { String::new() },
            ];
            w.write_record(&record).map_err(err)?;
        }
    }
    let bytes = w.into_inner().map_err(|e| Error::Internal(format!("writing a trajectory CSV: {e}")))?;
    String::from_utf8(bytes).map_err(|e| Error::Internal(format!("trajectory CSV is not UTF-8: {e}")))
}

/// The trajectory GeoJSON of the given results, or `None` when the field is not geographic.
pub fn trial_geojson(field: &dyn CurrentField, results: &[&TrialResult]) -> Option<Value> {
    field.geo_reference()?;
    let lonlat = |x: f64, y: f64| field.xy_to_latlon(x, y).map(|l| json!([l.lon_deg, l.lat_deg]));
    let first = results.first()?;
    let m = &first.mission;
    let start_unix_s = field.start_unix_s();
    let mut features = vec![
        json!({"type": "Feature", "geometry": {"type": "Point", "coordinates": lonlat(m.start.x_m, m.start.y_m)?},
               "properties": {"role": "start", "utc": super::plots::utc_string(start_unix_s + m.start_time_s)}}),
        json!({"type": "Feature", "geometry": {"type": "Point", "coordinates": lonlat(m.goal_in_world_m[0], m.goal_in_world_m[1])?},
               "properties": {"role": "goal", "goal_radius_m": m.goal_radius_m}}),
    ];
    for r in results {
        let mut coordinates: Vec<Value> = r.trajectory.iter().filter_map(|p| lonlat(p.state.x_m, p.state.y_m)).collect();
        // A track that failed before its first step is one point (a LineString needs two).
        let geometry = if coordinates.len() == 1 {
            json!({"type": "Point", "coordinates": coordinates.swap_remove(0)})
        } else {
            json!({"type": "LineString", "coordinates": coordinates})
        };
        features.push(json!({
            "type": "Feature",
            "geometry": geometry,
            "properties": {
                "role": "trajectory",
                "method": r.method,
                "outcome": r.outcome.map_or("error", Outcome::name),
                "error": r.error,
                "time_cost_s": r.metrics.time_cost_s,
                "t_star_s": r.t_star_s,
                "t_star_status": r.reference_status(),
                "start_utc": super::plots::utc_string(start_unix_s + r.mission.start_time_s),
                "times_s": r.trajectory.iter().map(|p| p.t_s).collect::<Vec<_>>(),
            },
        }));
    }
    Some(json!({
        "type": "FeatureCollection",
        "properties": {"suite": first.suite, "trial": first.trial, "seed": first.seed, "speed_mps": m.glider.speed_mps},
        "features": features,
    }))
}

/// Writes `<dir>/<suite>/trial<k>.csv` (and `.geojson` on geographic fields) with every
/// method's kept trajectory of trial `trial`; returns the files written (none when no
/// trajectory of the trial was kept).
pub fn write_trial(eval: &Evaluation, suite: &Suite, trial: usize, dir: &Path) -> Result<Vec<PathBuf>> {
    let results: Vec<&TrialResult> =
        eval.results.iter().filter(|r| r.suite == suite.name && r.trial == trial && !r.trajectory.is_empty()).collect();
    if results.is_empty() {
        return Ok(Vec::new());
    }
    let dir = dir.join(&suite.name);
    std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
    let csv_path = dir.join(format!("trial{trial}.csv"));
    std::fs::write(&csv_path, trial_csv(suite.field.as_ref(), &results)?).map_err(io_err(&csv_path))?;
    let mut written = vec![csv_path];
    if let Some(geojson) = trial_geojson(suite.field.as_ref(), &results) {
        let path = dir.join(format!("trial{trial}.geojson"));
        let text = serde_json::to_string(&geojson).map_err(|e| Error::Internal(format!("writing {}: {e}", path.display())))?;
        std::fs::write(&path, text).map_err(io_err(&path))?;
        written.push(path);
    }
    Ok(written)
}
