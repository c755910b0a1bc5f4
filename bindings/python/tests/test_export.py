"""Plans out from Python (ocean_nav.export): every format written and parsed back."""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pytest

import ocean_nav as on
from data_paths import ocean_data


def _ddmm(text: str) -> float:
    v = float(text)
    whole = math.trunc(abs(v) / 100)
    return math.copysign(whole + (abs(v) - 100 * whole) / 60, v)


@pytest.fixture(scope="module")
def wcofs_plan():
    field = on.Field.load_netcdf(str(ocean_data("WCOFS_subset.nc")))
    x0, y0 = field.lonlat_to_xy(-124.60, 44.60)
    x1, y1 = field.lonlat_to_xy(-124.57, 44.62)
    options = on.plan_options(speed_mps=0.5, dt_s=60.0, horizon_steps=150, goal_radius_m=200.0)
    return field, on.plan(field, [x0, y0, 0.0], (x1, y1), 0.0, options)


def test_geojson_round_trip(wcofs_plan):
    _, plan = wcofs_plan
    w = plan.waypoints
    doc = json.loads(on.export_plan(plan, "geojson"))
    assert doc["type"] == "FeatureCollection"
    line, points = doc["features"][0], doc["features"][1:]
    assert line["geometry"]["type"] == "LineString" and len(line["geometry"]["coordinates"]) == len(w)
    assert [p["geometry"]["coordinates"] for p in points] == [[lo, la] for lo, la in zip(w["lon_deg"], w["lat_deg"])]
    assert [p["properties"]["t_s"] for p in points] == list(w["t_s"])
    headings = np.array([p["properties"]["heading_rad"] for p in points])
    assert np.all((headings > -math.pi) & (headings <= math.pi))
    assert np.allclose(np.cos(headings), np.cos(w["heading_rad"]), atol=1e-12)


def test_csv_round_trip_through_a_file(wcofs_plan, tmp_path):
    _, plan = wcofs_plan
    path = tmp_path / "plan.csv"
    assert on.export_plan(plan, on.ExportFormat.CSV, path) is None
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    assert len(rows) == len(plan.waypoints)
    for row, w in zip(rows, plan.waypoints):
        assert float(row["x_m"]) == w["x_m"] and float(row["lat_deg"]) == w["lat_deg"] and float(row["unix_time_s"]) == w["unix_time_s"]
        assert row["time_utc"].endswith("Z")


def test_slocum_round_trip(wcofs_plan):
    _, plan = wcofs_plan
    text = on.export_plan(plan, "slocum", min_spacing_m=0.0, when_wpt_dist_m=150.0)
    lines = text.splitlines()
    assert lines[0] == "behavior_name=goto_list" and "b_arg: list_when_wpt_dist(m) 150" in lines
    body = lines[lines.index("<start:waypoints>") + 1 : lines.index("<end:waypoints>")]
    n = int(next(l for l in lines if l.startswith("b_arg: num_waypoints(nodim)")).split()[-1])
    assert n == len(body) == len(plan.waypoints) - 1
    for line, w in zip(body, plan.waypoints[1:]):
        lon, lat = line.split("#")[0].split()
        assert abs(_ddmm(lon) - w["lon_deg"]) <= 0.5e-4 / 60 + 1e-12 and abs(_ddmm(lat) - w["lat_deg"]) <= 0.5e-4 / 60 + 1e-12


def test_trajectory_and_errors(wcofs_plan, tmp_path):
    field, plan = wcofs_plan
    w = plan.waypoints
    mission = on.mission_options(start=(w["x_m"][0], w["y_m"][0]), goal=(w["x_m"][-1], w["y_m"][-1]), speed_mps=0.5, dt_s=60.0, time_limit_s=9000.0, goal_radius_m=200.0)
    flown = on.rollout(field, mission, "compensating")
    doc = json.loads(on.export_trajectory(field, flown, "geojson"))
    assert len(doc["features"]) == len(flown.trajectory) + 1
    on.export_trajectory(field, flown, "csv", tmp_path / "track.csv")
    rows = list(csv.DictReader(io.StringIO((tmp_path / "track.csv").read_text())))
    assert [float(r["t_s"]) for r in rows] == list(flown.trajectory["t_s"])
    with pytest.raises(ValueError):
        on.export_options("kml")
    with pytest.raises(AttributeError):
        on.export_options("csv", spacing=3)
    plane = on.Field.analytic("uniform")
    flat = on.plan(plane, [500.0, 500.0, 0.0], (1500.0, 900.0))
    with pytest.raises(on.UnsupportedError):
        on.export_plan(flat, "geojson")
    assert on.export_plan(flat, "csv").startswith("t_s,time_utc,")
