//! `ocean-nav plan` end to end on the real WCOFS file: plan, write every format, read each back
//! and compare them with each other and with the request.
#![cfg(feature = "eval")]

use std::path::{Path, PathBuf};
use std::process::Command;

use ocean_nav::export::{iso8601_utc, parse_iso8601, read, ExportFormat, RoutePoint};

const START: (f64, f64) = (-124.60, 44.60);
const GOAL: (f64, f64) = (-124.57, 44.62);
const START_TIME: &str = "2024-10-17T01:30:00Z";

fn wcofs() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let beside = root.join("../shared/data/ocean/WCOFS_subset.nc");
    if beside.exists() {
        beside
    } else {
        PathBuf::from("/work/shared/data/ocean/WCOFS_subset.nc")
    }
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ocean_nav_plan_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `ocean-nav plan` with the common arguments, those of `extra` replacing them; returns
/// (success, stdout, stderr).
fn plan(extra: &[&str]) -> (bool, String, String) {
    let start = format!("{},{}", START.0, START.1);
    let goal = format!("{},{}", GOAL.0, GOAL.1);
    let field = wcofs().display().to_string();
    let common = [
        ("--field", field.as_str()),
        ("--start", start.as_str()),
        ("--goal", goal.as_str()),
        ("--start-time", START_TIME),
        ("--speed", "0.5"),
        ("--dt", "60"),
        ("--horizon", "9000"),
        ("--goal-radius", "200"),
    ];
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ocean-nav"));
    cmd.arg("plan");
    for (flag, value) in common {
        if !extra.contains(&flag) {
            cmd.args([flag, value]);
        }
    }
    let out = cmd.args(extra).output().expect("run ocean-nav");
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn written(path: &Path, format: ExportFormat) -> Vec<RoutePoint> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    read(&text, format, &path.display().to_string()).unwrap()
}

/// Metres between two lon/lat points (spherical; enough at these distances).
fn metres(a: (f64, f64), b: (f64, f64)) -> f64 {
    let r = 6_371_000.0;
    let (dlon, dlat) = ((b.0 - a.0).to_radians() * a.1.to_radians().cos(), (b.1 - a.1).to_radians());
    r * dlon.hypot(dlat)
}

#[test]
fn plans_on_wcofs_in_every_format() {
    let dir = scratch();
    let paths = [
        (dir.join("plan.geojson"), ExportFormat::GeoJson),
        (dir.join("plan.csv"), ExportFormat::Csv),
        (dir.join("goto_l10.ma"), ExportFormat::Slocum),
    ];
    for (path, _) in &paths {
        // The format comes from the extension.
        let (ok, _, err) = plan(&["--method", "ilqr", "--waypoint-spacing", "500", "-o", path.to_str().unwrap()]);
        assert!(ok, "{err}");
        assert!(err.contains("reaches the goal"), "{err}");
    }
    let geo = written(&paths[0].0, ExportFormat::GeoJson);
    let csv = written(&paths[1].0, ExportFormat::Csv);
    assert_eq!(geo, csv, "GeoJSON and CSV hold the same points");
    let first = &geo[0];
    assert!(metres((first.lon_deg, first.lat_deg), START) < 1.0, "starts at --start: {first:?}");
    assert!((first.unix_time_s - parse_iso8601(START_TIME).unwrap()).abs() < 1e-6);
    assert_eq!(iso8601_utc(first.unix_time_s).unwrap(), "2024-10-17T01:30:00.000Z");
    let last = geo.last().unwrap();
    assert!(metres((last.lon_deg, last.lat_deg), GOAL) <= 200.0 + 1.0, "ends within the goal radius: {last:?}");
    for p in &geo {
        assert!(p.heading_rad > -std::f64::consts::PI && p.heading_rad <= std::f64::consts::PI);
    }
    for w in geo.windows(2) {
        assert!((w[1].t_s - w[0].t_s - 60.0).abs() < 1e-9, "60 s between waypoints");
    }
    // The goto list: the points after the start, at least 500 m apart along the route, ending at
    // the plan's last point, to 1e-4 minute.
    let list = written(&paths[2].0, ExportFormat::Slocum);
    assert!(!list.is_empty() && list.len() < geo.len() - 1, "{} of {}", list.len(), geo.len());
    let end = list.last().unwrap();
    assert!((end.lat_deg - last.lat_deg).abs() < 1e-5 && (end.lon_deg - last.lon_deg).abs() < 1e-5);
    for w in list.windows(2) {
        assert!(metres((w[0].lon_deg, w[0].lat_deg), (w[1].lon_deg, w[1].lat_deg)) > 100.0);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_simulated_controller_to_standard_output() {
    let (ok, out, err) = plan(&["--method", "compensating", "--format", "csv"]);
    assert!(ok, "{err}");
    let points = read(&out, ExportFormat::Csv, "stdout").unwrap();
    assert!(points.len() > 10 && points.iter().all(|p| p.is_geographic()));
    assert!(err.contains("reaches the goal"), "{err}");
}

#[test]
fn bad_requests_are_refused_with_a_message() {
    for (args, expected) in [
        (vec!["--speed", "-1"], "speed"),
        (vec!["--method", "teleport"], "--method 'teleport'"),
        (vec!["--format", "kml"], "kml"),
        (vec!["--start-time", "2024-10-17 01:30"], "ISO 8601"),
        (vec!["--start", "60,44.6"], "cannot be placed"),
        (vec!["--start", "-124.6"], "LON,LAT"),
    ] {
        let (ok, _, err) = plan(&args);
        assert!(!ok, "{args:?} accepted");
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}
