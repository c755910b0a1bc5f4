//! `ocean-nav eval` end to end on tiny suites: outputs exist, their structure holds, counts add
//! up, no method beats the minimum travel time, and results do not depend on the number of threads.
#![cfg(feature = "eval")]

use std::path::Path;
use std::process::Command;

fn run_eval(out: &Path, extra: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_ocean-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["eval", "--quiet", "--pictures", "1", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .expect("run ocean-nav");
    assert!(output.status.success(), "ocean-nav eval failed:\n{}", String::from_utf8_lossy(&output.stderr));
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn scratch(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("ocean-nav-eval-{name}-{}", std::process::id()))
}

/// Every trial is counted: all-trials figures over every trial, reachable-goals figures over the
/// trials T* calls reachable, and reachable + unreachable + T* failed = all.
fn check_summaries(json: &serde_json::Value, suites: usize, methods: usize, trials: u64) {
    let summaries = json["summaries"].as_array().unwrap();
    assert_eq!(summaries.len(), suites * methods);
    for s in summaries {
        let all = s["trials"].as_u64().unwrap();
        let successes = s["successes"].as_u64().unwrap();
        let outcomes: u64 = s["outcomes"].as_array().unwrap().iter().map(|o| o[1].as_u64().unwrap()).sum();
        assert_eq!(all, trials, "{s}");
        assert_eq!(outcomes, all);
        assert!(successes <= all);
        let rate = s["success_rate"].as_f64().unwrap();
        assert!((rate - successes as f64 / all as f64).abs() < 1e-12);
        if json["reference"] == true {
            let reachable = s["reachable"].as_u64().unwrap();
            assert_eq!(reachable + s["unreachable"].as_u64().unwrap() + s["t_star_failed"].as_u64().unwrap(), all, "{s}");
            let ok = s["successes_on_reachable"].as_u64().unwrap();
            assert!(ok <= reachable && ok <= successes);
        } else {
            assert!(s["reachable"].is_null());
        }
    }
}

fn run_fail(cwd: &Path, args: &[&str], env: &[(&str, &str)]) -> String {
    let mut command = Command::new(env!("CARGO_BIN_EXE_ocean-nav"));
    command.current_dir(cwd).args(args);
    for (k, v) in env {
        command.env(k, v);
    }
    let output = command.output().expect("run ocean-nav");
    assert!(!output.status.success(), "ocean-nav {args:?} should fail:\n{}", String::from_utf8_lossy(&output.stdout));
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn read_csv(path: &Path) -> (csv::StringRecord, Vec<csv::StringRecord>) {
    let mut reader = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let headers = reader.headers().unwrap().clone();
    let rows = reader.records().map(|r| r.unwrap()).collect();
    (headers, rows)
}

fn column(headers: &csv::StringRecord, name: &str) -> usize {
    headers.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {headers:?}"))
}

#[test]
fn baselines_end_to_end_independent_of_threads() {
    let dir = scratch("baselines");
    let (one, two) = (dir.join("one"), dir.join("two"));
    let common = ["--trials", "3", "--patterns", "vortex,spin", "--methods", "straight,compensating", "--real", "none", "--no-reference"];
    let stdout = run_eval(&one, &[&common[..], &["--threads", "1"]].concat());
    run_eval(&two, &[&common[..], &["--threads", "2"]].concat());
    assert!(stdout.contains("### Success rate over all trials"), "{stdout}");
    let csv1 = std::fs::read_to_string(one.join("trials.csv")).unwrap();
    let csv2 = std::fs::read_to_string(two.join("trials.csv")).unwrap();
    assert_eq!(csv1, csv2, "results depend on the number of threads");
    assert_eq!(csv1.lines().count(), 1 + 2 * 3 * 2);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(one.join("results.json")).unwrap()).unwrap();
    check_summaries(&json, 2, 2, 3);
    assert_eq!(json["trials"].as_array().unwrap().len(), 12);
    for name in ["vortex_trial0.png", "vortex_trial0.svg", "spin_costs.png", "spin_costs.svg"] {
        let p = one.join("pictures").join(name);
        assert!(std::fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false), "{} missing or empty", p.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_method_beats_the_minimum_travel_time() {
    let dir = scratch("reference");
    let args =
        ["--trials", "2", "--patterns", "meander", "--methods", "ilqr-mpc,time-optimal,straight", "--real", "none", "--threads", "2"];
    run_eval(&dir, &args);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    check_summaries(&json, 1, 3, 2);
    let tolerance = json["reference_tolerance"].as_f64().unwrap();
    assert!(tolerance > 0.0 && tolerance < 0.1);
    let mut compared = 0;
    for t in json["trials"].as_array().unwrap() {
        if t["outcome"] == "Reached" {
            let t_star = t["t_star_s"].as_f64().expect("reachable trials carry T*");
            let time = t["metrics"]["time_cost_s"].as_f64().unwrap();
            assert!(time >= t_star * (1.0 - tolerance), "{} took {time} s, below T* = {t_star} s", t["method"]);
            compared += 1;
        }
    }
    assert!(compared >= 3, "too few successful trials to compare: {compared}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn invalid_counts_are_refused_with_a_clear_message() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (flag, value, expected) in [
        ("--trials", "0", "must be at least 1, got 0"),
        ("--trials", "-3", "must be at least 1, got -3"),
        ("--real-trials", "0", "must be at least 1, got 0"),
        ("--threads", "-1", "must be at least 1, got -1"),
        ("--trials", "many", "`many` is not a whole number"),
        ("--peak-speed", "-1", "must be a positive number"),
    ] {
        let stderr = run_fail(root, &["eval", flag, value], &[]);
        assert!(stderr.contains(flag) && stderr.contains(expected), "{flag} {value}: {stderr}");
    }
    let stderr = run_fail(root, &["eval", "--real", "none", "--area", "gs=-70,40,-75,45", "--patterns", "none"], &[]);
    assert!(stderr.contains("--area `gs=-70,40,-75,45`"), "{stderr}");
    let stderr = run_fail(root, &["eval", "--real", "reef", "--patterns", "none"], &[]);
    assert!(stderr.contains("unknown real-data preset `reef`"), "{stderr}");
}

#[test]
fn defaults_are_found_from_the_installation_or_the_environment() {
    // From another directory: the model and the data are found relative to the executable's
    // source tree, or through OCEAN_NAV_POLICY / OCEAN_NAV_DATA_DIR.
    let elsewhere = scratch("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let out = elsewhere.join("out");
    let out_s = out.to_str().unwrap();
    let args = [
        "eval",
        "--quiet",
        "--out",
        out_s,
        "--patterns",
        "vortex",
        "--trials",
        "1",
        "--methods",
        "policy",
        "--no-reference",
        "--real",
        "none",
        "--pictures",
        "0",
    ];
    let output = Command::new(env!("CARGO_BIN_EXE_ocean-nav")).current_dir(&elsewhere).args(args).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    // Without a usable ONNX Runtime the built-in backend flies the policy, with a notice.
    let output = Command::new(env!("CARGO_BIN_EXE_ocean-nav"))
        .current_dir(&elsewhere)
        .args(args)
        .env("ORT_DYLIB_PATH", "/nonexistent/libonnxruntime.so")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(stderr.contains("notice") && stderr.contains("built-in backend"), "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(json["trials"][0]["method"], "policy");
    assert!(json["trials"][0]["error"].is_null(), "{}", json["trials"][0]);
    // A variable naming a missing file is an error that names it.
    let stderr = run_fail(&elsewhere, &args, &[("OCEAN_NAV_POLICY", "/nonexistent/policy.onnx")]);
    assert!(stderr.contains("/nonexistent/policy.onnx") && stderr.contains("OCEAN_NAV_POLICY"), "{stderr}");
    let stderr = run_fail(
        &elsewhere,
        &["eval", "--quiet", "--out", out_s, "--patterns", "none", "--real", "shelf", "--methods", "straight"],
        &[("OCEAN_NAV_DATA_DIR", "/nonexistent/data")],
    );
    assert!(stderr.contains("/nonexistent/data") && stderr.contains("OCEAN_NAV_DATA_DIR"), "{stderr}");
    let _ = std::fs::remove_dir_all(&elsewhere);
}

/// The shelf preset end to end on one trial per area: T* for every trial, every method's
/// trajectory in CSV and GeoJSON (parsed back and checked against the results), pictures in
/// longitude/latitude with the date.
#[test]
fn real_shelf_trajectories_parse_back() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ocean");
    if !data.join("WCOFS_subset.nc").exists() {
        eprintln!("skipped: no shared ocean data at {}", data.display());
        return;
    }
    let dir = scratch("shelf");
    let data_s = data.to_str().unwrap();
    run_eval(
        &dir,
        &[
            "--patterns",
            "none",
            "--real",
            "shelf",
            "--real-trials",
            "2",
            "--methods",
            "straight,compensating,time-optimal",
            "--data-dir",
            data_s,
        ],
    );
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    check_summaries(&json, 3, 3, 2);
    let (headers, rows) = read_csv(&dir.join("trials.csv"));
    assert_eq!(rows.len(), 3 * 3 * 2);
    let speed = column(&headers, "speed_mps");
    assert!(rows.iter().all(|r| &r[speed] == "0.5"), "the shelf glider flies at 0.5 m/s");
    let (suite_col, method_col, trial_col, outcome_col) =
        (column(&headers, "suite"), column(&headers, "method"), column(&headers, "trial"), column(&headers, "outcome"));
    let status = column(&headers, "t_star_status");
    assert!(rows.iter().all(|r| ["reachable", "unreachable", "failed"].contains(&&r[status])), "T* for every trial");
    for suite in ["shelf_south", "shelf_central", "shelf_north"] {
        for trial in 0..2 {
            let results: Vec<&serde_json::Value> =
                json["trials"].as_array().unwrap().iter().filter(|t| t["suite"] == suite && t["trial"] == trial).collect();
            let base = dir.join("trajectories").join(suite).join(format!("trial{trial}"));
            let (headers, points) = read_csv(&base.with_extension("csv"));
            let (m, t, x, y, lon, lat, utc) = (
                column(&headers, "method"),
                column(&headers, "t_s"),
                column(&headers, "x_m"),
                column(&headers, "y_m"),
                column(&headers, "lon_deg"),
                column(&headers, "lat_deg"),
                column(&headers, "utc"),
            );
            let geojson: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(base.with_extension("geojson")).unwrap()).unwrap();
            assert_eq!(geojson["type"], "FeatureCollection");
            let lines: Vec<&serde_json::Value> =
                geojson["features"].as_array().unwrap().iter().filter(|f| f["geometry"]["type"] == "LineString").collect();
            assert_eq!(lines.len(), 3, "one line per method");
            for r in &results {
                let method = r["method"].as_str().unwrap();
                let mine: Vec<&csv::StringRecord> = points.iter().filter(|p| &p[m] == method).collect();
                assert!(mine.len() >= 2, "{suite} {trial} {method}: {} points", mine.len());
                // The first point is the mission's start, times increase, positions are on the shelf.
                let start = &r["mission"]["start"];
                assert!((mine[0][x].parse::<f64>().unwrap() - start["x_m"].as_f64().unwrap()).abs() < 1e-6);
                assert!((mine[0][y].parse::<f64>().unwrap() - start["y_m"].as_f64().unwrap()).abs() < 1e-6);
                assert!(mine.windows(2).all(|w| w[1][t].parse::<f64>().unwrap() > w[0][t].parse::<f64>().unwrap()));
                assert!(mine[0][utc].starts_with("2024-10-17"), "{}", &mine[0][utc]);
                let last_t: f64 = mine[mine.len() - 1][t].parse().unwrap();
                assert!(last_t <= r["mission"]["start_time_s"].as_f64().unwrap() + r["mission"]["time_limit_s"].as_f64().unwrap() + 1e-6);
                let line = lines.iter().find(|l| l["properties"]["method"] == method).expect("method's line");
                let outcome = rows
                    .iter()
                    .find(|row| &row[suite_col] == suite && &row[method_col] == method && row[trial_col] == trial.to_string())
                    .map(|row| row[outcome_col].to_string())
                    .expect("the trial's row");
                assert_eq!(line["properties"]["outcome"], outcome.as_str());
                let coords = line["geometry"]["coordinates"].as_array().unwrap();
                assert_eq!(coords.len(), mine.len());
                for (c, p) in coords.iter().zip(&mine) {
                    let (lo, la) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
                    assert!((lo - p[lon].parse::<f64>().unwrap()).abs() < 2e-6 && (la - p[lat].parse::<f64>().unwrap()).abs() < 2e-6);
                    assert!((-125.3..-124.4).contains(&lo) && (43.9..45.9).contains(&la), "{lo}, {la}");
                }
            }
        }
    }
    let svg = std::fs::read_to_string(dir.join("pictures").join("shelf_south_trial0.svg")).unwrap();
    for text in ["longitude", "latitude", "2024-10-17", "current speed (m/s)", " m/s"] {
        assert!(svg.contains(text), "the map lacks `{text}`");
    }
    let costs = std::fs::read_to_string(dir.join("pictures").join("shelf_south_costs.svg")).unwrap();
    assert!(costs.contains("time / T*") && costs.contains("time-optimal ("), "the box plot names every method");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The basin preset on one trial per area: loads (under the loader's limit), trials placed in
/// water at the asked distances, T* over the 25 days with a reported status for every trial.
#[test]
fn real_basin_suites_fit_a_glider() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ocean");
    if !data.join("cmems_glo_cur_2024-01_1deg_5day.nc").exists() {
        eprintln!("skipped: no shared ocean data at {}", data.display());
        return;
    }
    let dir = scratch("basin");
    let stdout = run_eval(
        &dir,
        &[
            "--patterns",
            "none",
            "--real",
            "basin",
            "--real-trials",
            "1",
            "--methods",
            "straight,time-optimal",
            "--data-dir",
            data.to_str().unwrap(),
        ],
    );
    assert!(stdout.contains("gulf_stream") && stdout.contains("equatorial_pacific") && stdout.contains("acc_indian"), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    check_summaries(&json, 3, 2, 1);
    for t in json["trials"].as_array().unwrap() {
        let m = &t["mission"];
        let d = (m["goal_in_world_m"][0].as_f64().unwrap() - m["start"]["x_m"].as_f64().unwrap())
            .hypot(m["goal_in_world_m"][1].as_f64().unwrap() - m["start"]["y_m"].as_f64().unwrap());
        assert!((300e3..=800e3).contains(&d), "{d} m");
        assert_eq!(m["glider"]["speed_mps"], 0.4);
        assert!((m["time_limit_s"].as_f64().unwrap() - 25.0 * 86400.0).abs() < 1.0);
        if let Some(t_star) = t["t_star_s"].as_f64() {
            // Longer than a day: the horizon followed the mission.
            assert!(t_star > 86400.0 && t_star <= 25.0 * 86400.0, "{t_star}");
        }
    }
    assert!(dir.join("trajectories/gulf_stream/trial0.geojson").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--forecast file:PATH`: the methods decide on another file of the same area while the trials
/// fly the truth. A still-water copy of the WCOFS file (written here with the test Python's
/// netCDF4) makes current compensation fly exactly like straight-to-goal, straight-to-goal's
/// results do not change (the trials fly the truth), and a copy of the truth itself changes
/// nothing. Bad forecast files are refused with their name.
#[test]
fn a_forecast_file_is_decided_on_while_the_truth_is_flown() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = root.join("../shared/data/ocean");
    if !data.join("WCOFS_subset.nc").exists() {
        eprintln!("skipped: no shared ocean data at {}", data.display());
        return;
    }
    let python = root.join(".venv/bin/python");
    assert!(python.exists(), "{} is missing: run scripts/setup.sh to create the test virtual environment", python.display());
    let dir = scratch("forecast-file");
    std::fs::create_dir_all(&dir).unwrap();
    let still = dir.join("wcofs_still.nc");
    let script = "import shutil, sys, netCDF4\n\
                  shutil.copyfile(sys.argv[1], sys.argv[2])\n\
                  d = netCDF4.Dataset(sys.argv[2], 'a')\n\
                  for name in ('u_sur', 'v_sur'):\n    v = d.variables[name]\n    v[:] = 0.0 * v[:]\n\
                  d.close()\n";
    let status = Command::new(&python).args(["-c", script]).arg(data.join("WCOFS_subset.nc")).arg(&still).status().unwrap();
    assert!(status.success(), "writing the still-water copy failed");
    let data_s = data.to_str().unwrap();
    let common = ["--patterns", "none", "--real", "shelf", "--real-trials", "2", "--methods", "straight,compensating", "--no-reference"];
    let load = |out: &Path, forecast: &Path| -> serde_json::Value {
        let spec = format!("file:{}", forecast.display());
        let mut args: Vec<&str> = common.to_vec();
        args.extend(["--data-dir", data_s, "--forecast", spec.as_str(), "--no-trajectories"]);
        run_eval(out, &args);
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap()
    };
    let time = |json: &serde_json::Value, suite: &str, method: &str, trial: u64| -> (String, f64) {
        let t = json["trials"].as_array().unwrap().iter().find(|t| t["suite"] == suite && t["method"] == method && t["trial"] == trial);
        let t = t.unwrap_or_else(|| panic!("no {suite} {method} #{trial}"));
        (t["outcome"].to_string(), t["metrics"]["time_cost_s"].as_f64().unwrap())
    };
    let json = load(&dir.join("still"), &still);
    check_summaries(&json, 6, 2, 2);
    let mut compensation_mattered = false;
    for suite in ["shelf_south", "shelf_central", "shelf_north"] {
        let forecast_suite = format!("{suite}+file");
        for trial in 0..2 {
            let straight = time(&json, suite, "straight", trial);
            assert_eq!(time(&json, &forecast_suite, "straight", trial), straight, "{suite} #{trial}: the truth is flown");
            // The same up to rounding (the compensating heading is computed through the zero current).
            let seen = time(&json, &forecast_suite, "compensating", trial);
            assert!(
                seen.0 == straight.0 && (seen.1 - straight.1).abs() < 1e-6,
                "{suite} #{trial}: still water seen: {seen:?} vs {straight:?}"
            );
            let truth = time(&json, suite, "compensating", trial);
            compensation_mattered |= truth.0 != straight.0 || (truth.1 - straight.1).abs() > 1.0;
        }
    }
    assert!(compensation_mattered, "with the truth's currents compensation changes some trial");
    // The truth as its own forecast file: the same results as the truth suite.
    let json = load(&dir.join("same"), &data.join("WCOFS_subset.nc"));
    for suite in ["shelf_south", "shelf_central", "shelf_north"] {
        for trial in 0..2 {
            assert_eq!(time(&json, &format!("{suite}+file"), "compensating", trial), time(&json, suite, "compensating", trial));
        }
    }
    // A missing file and a file that does not cover the areas: refused, naming the file.
    for bad in [dir.join("missing.nc"), data.join("cmems_glo_cur_2024-01_1deg_5day.nc")] {
        let spec = format!("file:{}", bad.display());
        let out = dir.join("bad");
        let mut args: Vec<&str> = vec!["eval", "--quiet", "--out", out.to_str().unwrap()];
        args.extend(common);
        args.extend(["--data-dir", data_s, "--forecast", spec.as_str()]);
        let stderr = run_fail(root, &args, &[]);
        assert!(stderr.contains(bad.file_name().unwrap().to_str().unwrap()), "{stderr}");
    }
    // Only real-data areas can take a forecast file.
    let stderr =
        run_fail(root, &["eval", "--quiet", "--patterns", "vortex", "--trials", "1", "--real", "none", "--forecast", "file:x.nc"], &[]);
    assert!(stderr.contains("real-data areas"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every trial of every method writes its track, a failed one too: on the shelf with a 15 min
/// limit no 2–4 km goal is reachable, so the time-optimal controller fails when it plans (its
/// track is the start point, outcome `error`, the message on its row and in the GeoJSON), while
/// straight-to-goal flies the 15 min and times out. The tracks match `trials.csv` row for row.
#[test]
fn a_trial_that_fails_keeps_its_track() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ocean");
    if !data.join("WCOFS_subset.nc").exists() {
        eprintln!("skipped: no shared ocean data at {}", data.display());
        return;
    }
    let dir = scratch("failed-tracks");
    let args = [
        "--patterns",
        "none",
        "--real",
        "shelf",
        "--real-trials",
        "1",
        "--real-time-limit-h",
        "0.25",
        "--methods",
        "straight,time-optimal",
        "--no-reference",
        "--data-dir",
        data.to_str().unwrap(),
    ];
    run_eval(&dir, &args);
    let (headers, rows) = read_csv(&dir.join("trials.csv"));
    assert_eq!(rows.len(), 3 * 2);
    let start_col = column(&headers, "start_time_s");
    let (suite_col, method_col, trial_col, outcome_col, error_col, x_col, y_col) = (
        column(&headers, "suite"),
        column(&headers, "method"),
        column(&headers, "trial"),
        column(&headers, "outcome"),
        column(&headers, "error"),
        column(&headers, "start_x_m"),
        column(&headers, "start_y_m"),
    );
    let mut failed = 0;
    for row in &rows {
        let (suite, method, trial) = (&row[suite_col], &row[method_col], &row[trial_col]);
        let base = dir.join("trajectories").join(suite).join(format!("trial{trial}"));
        let (h, points) = read_csv(&base.with_extension("csv"));
        let mine: Vec<&csv::StringRecord> = points.iter().filter(|p| &p[column(&h, "method")] == method).collect();
        assert!(!mine.is_empty(), "{suite} {method} #{trial}: no track");
        assert!(mine.iter().all(|p| p[column(&h, "outcome")] == row[outcome_col]), "{suite} {method}: outcome differs");
        let last = mine[mine.len() - 1];
        assert_eq!(&last[column(&h, "error")], &row[error_col], "{suite} {method}: the error on the last row");
        assert!(mine[..mine.len() - 1].iter().all(|p| p[column(&h, "error")].is_empty()));
        let t_last = last[column(&h, "t_s")].parse::<f64>().unwrap() - row[start_col].parse::<f64>().unwrap();
        let geojson: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(base.with_extension("geojson")).unwrap()).unwrap();
        let feature = geojson["features"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["properties"]["method"] == method)
            .unwrap_or_else(|| panic!("{suite} {method}: no GeoJSON feature"));
        assert_eq!(feature["properties"]["outcome"], &row[outcome_col]);
        match method {
            "time-optimal" => {
                assert_eq!(&row[outcome_col], "error", "{suite}: an unreachable goal is the controller's error");
                assert!(row[error_col].contains("reach"), "{}", &row[error_col]);
                // Failed when planning: the start point, at the start.
                assert_eq!(mine.len(), 1);
                assert_eq!(&mine[0][column(&h, "x_m")], &row[x_col]);
                assert_eq!(&mine[0][column(&h, "y_m")], &row[y_col]);
                assert_eq!(t_last, 0.0);
                assert_eq!(feature["geometry"]["type"], "Point");
                assert_eq!(feature["properties"]["error"], &row[error_col]);
                failed += 1;
            }
            _ => {
                assert_eq!(&row[outcome_col], "timed_out", "{suite}: 15 min cannot reach a 2 km goal at 0.5 m/s");
                assert_eq!(mine.len(), 16, "15 steps of 60 s and the end");
                assert!((t_last - 900.0).abs() < 1e-6, "{t_last}");
                assert_eq!(feature["geometry"]["type"], "LineString");
            }
        }
    }
    assert_eq!(failed, 3);
    // The failed tracks are in the picture's data too: every method of the trial is drawn.
    assert!(dir.join("pictures").join("shelf_south_trial0.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad real-data input at the command line: a box outside the file and files that do not form
/// one series are refused, each message naming the file and the problem.
#[test]
fn bad_real_data_is_refused_naming_the_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = root.join("../shared/data/ocean");
    let (wcofs, cmems) = (data.join("WCOFS_subset.nc"), data.join("cmems_glo_cur_2024-01_1deg_5day.nc"));
    if !wcofs.exists() || !cmems.exists() {
        eprintln!("skipped: no shared ocean data at {}", data.display());
        return;
    }
    let out = scratch("bad-real");
    let base = ["eval", "--quiet", "--out", out.to_str().unwrap(), "--patterns", "none", "--methods", "straight", "--no-reference"];
    // A box in the Indian Ocean on the Oregon shelf file.
    let area = format!("far=60,-10,61,-9@{}", wcofs.display());
    let stderr = run_fail(root, &[&base[..], &["--real", "none", "--area", area.as_str()]].concat(), &[]);
    assert!(stderr.contains(wcofs.to_str().unwrap()) && stderr.contains("box"), "{stderr}");
    // Two files of different grids given as one series.
    let series = format!("{},{}", wcofs.display(), cmems.display());
    let stderr = run_fail(root, &[&base[..], &["--real", "shelf", "--shelf-file", series.as_str()]].concat(), &[]);
    assert!(stderr.contains("cmems_glo_cur_2024-01_1deg_5day.nc"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}
