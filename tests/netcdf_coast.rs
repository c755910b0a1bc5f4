//! Coasts as the model has them, on synthetic fjords: a land barrier across a rotated ROMS grid
//! with a channel one or two rho-cells wide. The model's water stays water and its land land
//! (at the native resolution and at finer cells), the channel stays navigable (a time-optimal
//! path through it exists and a simple controller flies a mission through it), and a barrier
//! without a channel stays closed.

mod netcdf_common;

use netcdf_common::*;
use ocean_nav::controllers::{min_travel_time, MinTimeOptions, StraightToGoal};
use ocean_nav::fields::{load_netcdf, CurrentField, GriddedField, LatLon, Medium, NetcdfOptions, NodeClass, TimeOutside};
use ocean_nav::missions::{rollout, Mission, Outcome};
use ocean_nav::vehicle::{Glider, GliderState};

const MP: usize = 16;
const LP: usize = 24;
const SPACING_M: f64 = 200.0;
const ROTATION_DEG: f64 = 30.0;
/// Columns of the barrier.
const BARRIER: std::ops::RangeInclusive<usize> = 9..=13;

/// A fjord file whose barrier is open on `channel_rows`; the current runs along ξ (0.1 m/s).
fn fjord(name: &str, channel_rows: &[usize]) -> (std::path::PathBuf, RomsFile) {
    let dir = scratch(&format!("coast_{name}"));
    let path = dir.join("fjord.nc");
    let land = (0..MP).flat_map(|j| BARRIER.map(move |i| (j, i))).filter(|(j, _)| !channel_rows.contains(j)).collect();
    let spec = RomsFile {
        mp: MP,
        lp: LP,
        spacing_m: SPACING_M,
        rotation_deg: ROTATION_DEG,
        angle_rad: ROTATION_DEG.to_radians(),
        origin: LatLon { lat_deg: 60.4, lon_deg: 5.3 },
        uv: |_, _| (0.1, 0.0),
        land,
        ..Default::default()
    };
    spec.write(&path);
    (path, spec)
}

/// A point of the rho grid at fractional indices (j, i), through the writer's own grid.
fn at(j: f64, i: f64) -> LatLon {
    let g = RomsGrid::new(MP, LP, SPACING_M, ROTATION_DEG, LatLon { lat_deg: 60.4, lon_deg: 5.3 });
    let (j0, i0) = (j.floor() as usize, i.floor() as usize);
    let (fj, fi) = (j - j0 as f64, i - i0 as f64);
    let v = |a: &[f64], jj: usize, ii: usize| a[jj * LP + ii];
    let mix = |a: &[f64]| {
        (1.0 - fj) * ((1.0 - fi) * v(a, j0, i0) + fi * v(a, j0, i0 + 1)) + fj * ((1.0 - fi) * v(a, j0 + 1, i0) + fi * v(a, j0 + 1, i0 + 1))
    };
    LatLon { lat_deg: mix(&g.lat), lon_deg: mix(&g.lon) }
}

fn xy(field: &GriddedField, p: LatLon) -> [f64; 2] {
    let (x, y) = field.latlon_to_xy(p).unwrap();
    [x, y]
}

fn medium(field: &GriddedField, p: LatLon) -> Medium {
    let q = xy(field, p);
    field.medium(q[0], q[1], 0.0)
}

/// Every interior water rho-point is water and every land one is not.
fn assert_model_coast(field: &GriddedField, spec: &RomsFile) {
    let mut water = 0;
    for j in 1..MP - 1 {
        for i in 1..LP - 1 {
            let m = medium(field, at(j as f64, i as f64));
            if spec.land.contains(&(j, i)) {
                assert_ne!(m, Medium::Water, "land rho-point ({j}, {i}) is water (cell {})", field.grid().cell_size_m);
            } else {
                assert_eq!(m, Medium::Water, "water rho-point ({j}, {i}) is {m:?} (cell {})", field.grid().cell_size_m);
                water += 1;
            }
        }
    }
    assert!(water > 150, "{water}");
}

/// Largest difference between the reported Jacobian and central differences (step 0.01 m) at
/// water points whose neighbourhood is water.
fn jacobian_error(field: &GriddedField, points: &[[f64; 2]]) -> (f64, usize) {
    let (mut worst, mut n) = (0f64, 0);
    let h = 0.01;
    for p in points {
        let s = field.sample(p[0], p[1], 1000.0);
        if s.medium != Medium::Water {
            continue;
        }
        let f = |dx: f64, dy: f64| field.sample(p[0] + dx, p[1] + dy, 1000.0);
        let around = [f(h, 0.0), f(-h, 0.0), f(0.0, h), f(0.0, -h)];
        if around.iter().any(|a| a.medium != Medium::Water) {
            continue;
        }
        n += 1;
        for c in 0..2 {
            let fd = [
                (around[0].velocity_mps[c] - around[1].velocity_mps[c]) / (2.0 * h),
                (around[2].velocity_mps[c] - around[3].velocity_mps[c]) / (2.0 * h),
            ];
            for d in 0..2 {
                worst = worst.max((s.jacobian_per_s[c][d] - fd[d]).abs());
            }
        }
    }
    (worst, n)
}

/// Through the channel along `row` (fractional for a two-cell channel): T* exists and is about
/// the straight-line time, and a straight-to-goal mission arrives.
fn assert_navigable(field: &GriddedField, row: f64) {
    let (start, goal) = (xy(field, at(row, 3.0)), xy(field, at(row, 20.0)));
    let speed = 0.4;
    let options = MinTimeOptions { horizon_s: 20_000.0, ..Default::default() };
    let sol = min_travel_time(field, start, 0.0, goal, speed, &options)
        .unwrap_or_else(|e| panic!("no time-optimal path through the channel at cell {}: {e}", field.grid().cell_size_m));
    let distance = (goal[0] - start[0]).hypot(goal[1] - start[1]);
    // With 0.1 m/s along the channel the straight run takes distance / 0.5 s.
    let straight = distance / (speed + 0.1);
    assert!(sol.travel_time_s > 0.95 * straight && sol.travel_time_s < 1.15 * straight, "T* {} vs {straight}", sol.travel_time_s);
    let heading = (goal[1] - start[1]).atan2(goal[0] - start[0]);
    let mut mission = Mission::new(GliderState::new(start[0], start[1], heading), goal);
    mission.glider = Glider { speed_mps: speed, ..Glider::default() };
    mission.time_limit_s = 20_000.0;
    let run = rollout(field, &mission, &mut StraightToGoal).unwrap();
    assert_eq!(run.outcome, Outcome::Reached, "mission through the channel: {:?}", run.metrics);
}

fn load(path: &std::path::Path, cell: Option<f64>) -> GriddedField {
    let options = NetcdfOptions { cell_size_m: cell, time_outside: TimeOutside::HoldEnds, ..Default::default() };
    load_netcdf(path, &options).unwrap()
}

#[test]
fn one_cell_channel_stays_open_and_as_wide_as_the_model_has_it() {
    let (path, spec) = fjord("one", &[8]);
    for cell in [None, Some(50.0), Some(140.0)] {
        let field = load(&path, cell);
        assert_model_coast(&field, &spec);
        // Across the channel (rows 8 ± 0.5 are its banks): inside at ±0.3 cells, land at ±0.7.
        for i in [10.0, 11.0, 12.5] {
            assert_eq!(medium(&field, at(8.3, i)), Medium::Water, "cell {cell:?}, i {i}");
            assert_eq!(medium(&field, at(7.7, i)), Medium::Water, "cell {cell:?}, i {i}");
            assert_eq!(medium(&field, at(8.7, i)), Medium::Land, "cell {cell:?}, i {i}");
            assert_eq!(medium(&field, at(7.3, i)), Medium::Land, "cell {cell:?}, i {i}");
        }
        // In the channel the current is the model's, not diluted by land.
        let p = xy(&field, at(8.0, 11.0));
        let s = field.sample(p[0], p[1], 0.0);
        let speed = s.velocity_mps[0].hypot(s.velocity_mps[1]);
        assert!((speed - 0.1).abs() < 1e-6, "channel current {speed} m/s at cell {cell:?}");
        assert_navigable(&field, 8.0);
    }
}

#[test]
fn two_cell_channel_stays_open() {
    let (path, spec) = fjord("two", &[7, 8]);
    for cell in [None, Some(60.0)] {
        let field = load(&path, cell);
        assert_model_coast(&field, &spec);
        assert_navigable(&field, 7.5);
    }
}

#[test]
fn a_closed_barrier_stays_closed() {
    let (path, spec) = fjord("closed", &[]);
    let field = load(&path, None);
    assert_model_coast(&field, &spec);
    let (start, goal) = (xy(&field, at(8.0, 3.0)), xy(&field, at(8.0, 20.0)));
    let options = MinTimeOptions { horizon_s: 20_000.0, ..Default::default() };
    assert!(min_travel_time(&field, start, 0.0, goal, 0.4, &options).is_err(), "a path through a closed barrier");
}

/// Near the coast of the real WCOFS file the reported Jacobian is the derivative of the
/// sampled current, and nodes next to land carry water values only.
#[test]
fn wcofs_jacobian_is_exact_at_the_coast() {
    let path = ocean_data("WCOFS_subset.nc");
    let file = netcdf::open(&path).unwrap();
    let read = |n: &str| file.variable(n).unwrap().get_values::<f64, _>(..).unwrap();
    let (lon, lat, mask) = (read("lon_rho"), read("lat_rho"), read("mask_rho"));
    for cell in [None, Some(1000.0)] {
        let field = load_netcdf(&path, &NetcdfOptions { cell_size_m: cell, ..Default::default() }).unwrap();
        let h = field.grid().cell_size_m;
        let mut rng = Lcg(3);
        let mut points = Vec::new();
        for k in (0..mask.len()).filter(|&k| mask[k] == 0.0) {
            let Some((x, y)) = field.latlon_to_xy(LatLon { lat_deg: lat[k], lon_deg: lon[k] }) else { continue };
            for _ in 0..12 {
                // Within about two source cells (4 km) of the land point.
                points.push([x + (rng.next() - 0.5) * 16_000.0, y + (rng.next() - 0.5) * 16_000.0]);
            }
        }
        let (err, n) = jacobian_error(&field, &points);
        eprintln!("cell {h}: {n} near-coast water points, Jacobian error {err:e}");
        assert!(n > 300, "{n}");
        assert!(err < 1e-9, "Jacobian error {err} near the coast");
        // A water node next to a land node: its value is finite and of ocean size.
        let g = field.grid();
        for j in 0..g.ny {
            for i in 0..g.nx {
                if field.node_class(i, j) == Some(NodeClass::Water) {
                    let v = field.node_velocity_mps(0, i, j).unwrap();
                    assert!(v[0].hypot(v[1]) < 3.0, "{v:?}");
                }
            }
        }
    }
}
