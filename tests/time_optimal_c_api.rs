//! `ocean_nav_min_travel_time` as a C user calls it: results against the closed form, the
//! buffer protocol, every error status and what is (not) written then, and the time-optimal
//! built-in controller of `ocean_nav_rollout`.

mod common;

use common::*;

/// A C program that exercises the API and prints `key value` lines.
const PROGRAM: &str = r#"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "ocean_nav.h"

#define SENTINEL -12345.0

static OceanNavField *uniform(double speed, double direction) {
  OceanNavAnalyticOptions o;
  ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_UNIFORM, &o);
  o.peak_speed_mps = speed;
  o.direction_rad = direction;
  OceanNavObstacle rock = {0};
  rock.shape = OCEAN_NAV_OBSTACLE_SHAPE_CIRCLE;
  rock.center_x_m = 4000.0;
  rock.center_y_m = 4000.0;
  rock.radius_m = 200.0;
  OceanNavField *f = NULL;
  if (ocean_nav_field_new_analytic(&o, &rock, 1, &f) != OCEAN_NAV_STATUS_OK) return NULL;
  return f;
}

/* Calls with path = NULL, capacity 0 and reports status, t_star, needed (sentinels if unwritten). */
static void report(const char *name, const OceanNavField *f, double sx, double sy, double t0, double gx, double gy,
                   double v, const OceanNavMinTravelTimeOptions *o) {
  double t = SENTINEL;
  size_t needed = 777;
  OceanNavMinTravelTimeInfo info;
  info.struct_size = sizeof info;
  info.steps = 999;
  OceanNavStatus s = ocean_nav_min_travel_time(f, sx, sy, t0, gx, gy, v, o, &t, NULL, 0, &needed, &info);
  printf("%s status %d t_star %.6f needed %zu steps %llu\n", name, (int)s, t, needed, (unsigned long long)info.steps);
}

int main(void) {
  OceanNavField *f = uniform(0.5, 0.0);
  if (f == NULL) return 1;
  OceanNavMinTravelTimeOptions o;
  if (ocean_nav_min_travel_time_options_default(&o) != OCEAN_NAV_STATUS_OK) return 1;
  printf("default cfl %.3f horizon %.1f interval %.1f order %d radius %.1f\n", o.cfl, o.horizon_s, o.path_interval_s,
         (int)o.time_order, o.goal_radius_m);
  o.cell_size_m = 50.0;

  /* The closed form: along a 0.5 m/s following current, 3000 m at 1.5 m/s. */
  report("ok", f, 1000.0, 2000.0, 0.0, 4000.0, 2000.0, 1.0, &o);

  /* The buffer protocol. */
  double t = SENTINEL;
  size_t needed = 0;
  OceanNavPathPoint small[3];
  memset(small, 0, sizeof small);
  OceanNavStatus s = ocean_nav_min_travel_time(f, 1000.0, 2000.0, 0.0, 4000.0, 2000.0, 1.0, &o, &t, small, 3, &needed, NULL);
  printf("small status %d t_star %.6f needed %zu untouched %d\n", (int)s, t, needed, small[0].t_s == 0.0 && small[0].x_m == 0.0);
  OceanNavPathPoint path[400];
  size_t got = 0;
  OceanNavMinTravelTimeInfo info;
  info.struct_size = sizeof info;
  s = ocean_nav_min_travel_time(f, 1000.0, 2000.0, 0.0, 4000.0, 2000.0, 1.0, &o, &t, path, 400, &got, &info);
  printf("path status %d t_star %.6f points %zu first %.3f %.3f %.3f %.3f last %.3f %.3f %.3f arrival %.6f grid %llu %llu\n",
         (int)s, t, got, path[0].t_s, path[0].x_m, path[0].y_m, path[0].heading_rad, path[got - 1].t_s, path[got - 1].x_m,
         path[got - 1].y_m, info.arrival_time_s, (unsigned long long)info.grid_nx, (unsigned long long)info.grid_ny);
  int monotone = 1;
  for (size_t k = 1; k < got; ++k) monotone &= path[k].t_s > path[k - 1].t_s;
  printf("monotone %d\n", monotone);

  /* A goal circle, against the current, starting later. */
  o.goal_radius_m = 200.0;
  report("radius", f, 4000.0, 1000.0, 500.0, 1000.0, 1000.0, 1.0, &o);
  o.goal_radius_m = 0.0;

  /* Error paths. */
  report("on_land_start", f, 4000.0, 4050.0, 0.0, 1000.0, 1000.0, 1.0, &o);
  report("on_land_goal", f, 1000.0, 1000.0, 0.0, 4100.0, 4000.0, 1.0, &o);
  report("outside_start", f, -10.0, 1000.0, 0.0, 1000.0, 1000.0, 1.0, &o);
  report("outside_goal", f, 1000.0, 1000.0, 0.0, 1000.0, 5200.0, 1.0, &o);
  report("outside_time", f, 1000.0, 1000.0, -1.0, 3000.0, 1000.0, 1.0, &o);
  report("zero_speed", f, 1000.0, 1000.0, 0.0, 3000.0, 1000.0, 0.0, &o);
  report("nan_goal", f, 1000.0, 1000.0, 0.0, NAN, 1000.0, 1.0, &o);
  report("null_field", NULL, 1000.0, 1000.0, 0.0, 3000.0, 1000.0, 1.0, &o);
  report("null_options", f, 1000.0, 1000.0, 0.0, 3000.0, 1000.0, 1.0, NULL);
  OceanNavMinTravelTimeOptions bad = o;
  bad.time_order = 7;
  report("bad_order", f, 1000.0, 1000.0, 0.0, 3000.0, 1000.0, 1.0, &bad);
  bad = o;
  bad.cfl = 0.0;
  report("bad_cfl", f, 1000.0, 1000.0, 0.0, 3000.0, 1000.0, 1.0, &bad);
  bad = o;
  bad.cell_size_m = 1.0;
  report("huge_grid", f, 1000.0, 1000.0, 0.0, 3000.0, 1000.0, 1.0, &bad);
  bad = o;
  bad.use_bounds = 1;
  bad.bounds_x_min_m = 0.0;
  bad.bounds_x_max_m = 2000.0;
  bad.bounds_y_min_m = 0.0;
  bad.bounds_y_max_m = 2000.0;
  report("outside_bounds", f, 1000.0, 1000.0, 0.0, 3000.0, 1000.0, 1.0, &bad);
  bad = o;
  bad.horizon_s = 500.0;
  report("unreachable", f, 1000.0, 1000.0, 0.0, 4000.0, 1000.0, 1.0, &bad);
  OceanNavField *river = uniform(1.5, 3.14159265358979);
  report("unreachable_current", river, 1000.0, 1000.0, 0.0, 4000.0, 1000.0, 1.0, &o);
  ocean_nav_field_free(river);
  t = SENTINEL;
  s = ocean_nav_min_travel_time(f, 1000.0, 1000.0, 0.0, 3000.0, 1000.0, 1.0, &o, &t, NULL, 5, &needed, NULL);
  printf("null_path status %d t_star %.6f\n", (int)s, t);
  s = ocean_nav_min_travel_time(f, 1000.0, 1000.0, 0.0, 3000.0, 1000.0, 1.0, &o, NULL, NULL, 0, &needed, NULL);
  printf("null_t_star status %d\n", (int)s);
  char message[256];
  ocean_nav_last_error(message, sizeof message, &needed);
  printf("message %s\n", message);

  /* The time-optimal built-in controller flies to the goal in about T*. */
  OceanNavMissionOptions m;
  ocean_nav_mission_options_default(&m);
  m.start_x_m = 1000.0;
  m.start_y_m = 1000.0;
  m.goal_x_m = 3000.0;
  m.goal_y_m = 3500.0;
  OceanNavMinTravelTimeOptions mo;
  ocean_nav_min_travel_time_options_default(&mo);
  mo.goal_radius_m = m.goal_radius_m;
  double t_goal = SENTINEL;
  OceanNavPathPoint first;
  OceanNavPathPoint buffer[1000];
  s = ocean_nav_min_travel_time(f, m.start_x_m, m.start_y_m, 0.0, m.goal_x_m, m.goal_y_m, m.speed_mps, &mo, &t_goal, buffer,
                                1000, &needed, NULL);
  first = buffer[0];
  m.start_heading_rad = first.heading_rad;
  OceanNavTrajectoryPoint track[400];
  OceanNavRolloutSummary summary;
  OceanNavStatus r = ocean_nav_rollout(f, &m, OCEAN_NAV_CONTROLLER_KIND_TIME_OPTIMAL, track, 400, &needed, &summary);
  printf("rollout status %d %d outcome %d time %.6f t_star %.6f\n", (int)s, (int)r, (int)summary.outcome, summary.time_cost_s, t_goal);
  m.goal_x_m = 4000.0;
  m.goal_y_m = 4000.0;
  r = ocean_nav_rollout(f, &m, OCEAN_NAV_CONTROLLER_KIND_TIME_OPTIMAL, track, 400, &needed, &summary);
  printf("rollout_on_land status %d\n", (int)r);
  r = ocean_nav_rollout(f, &m, 2, track, 400, &needed, &summary);
  ocean_nav_field_free(f);
  return 0;
}
"#;

#[test]
fn min_travel_time_through_the_c_abi() {
    let dir = scratch("min_travel_time_api");
    let src = dir.join("min_travel_time_api.c");
    std::fs::write(&src, PROGRAM).unwrap();
    let exe = build_c("min_travel_time_api", &[src]);
    let out = run_example(&exe);
    println!("{out}");
    const OK: f64 = 0.0;
    const NULL_POINTER: f64 = 1.0;
    const INVALID: f64 = 2.0;
    const TOO_SMALL: f64 = 3.0;
    const OUTSIDE: f64 = 11.0;
    const ON_LAND: f64 = 12.0;
    const UNREACHABLE: f64 = 14.0;
    const UNWRITTEN: f64 = -12345.0;

    assert_eq!(value(&out, "default", "cfl"), 0.5);
    assert_eq!(value(&out, "default", "order"), 2.0);
    assert_eq!(value(&out, "default", "radius"), 0.0);

    // 3000 m with a 0.5 m/s following current at 1 m/s: 2000 s.
    assert_eq!(value(&out, "ok", "status"), OK);
    let t = value(&out, "ok", "t_star");
    assert!((t - 2000.0).abs() < 2.0, "T* = {t}");
    let needed = value(&out, "ok", "needed");
    assert!(needed >= 200.0 && needed <= 86400.0 / 10.0 + 3.0);
    assert!(value(&out, "ok", "steps") > 10.0);

    assert_eq!(value(&out, "small", "status"), TOO_SMALL);
    assert_eq!(value(&out, "small", "t_star"), UNWRITTEN);
    assert_eq!(value(&out, "small", "needed"), needed);
    assert_eq!(value(&out, "small", "untouched"), 1.0);

    assert_eq!(value(&out, "path", "status"), OK);
    assert_eq!(value(&out, "path", "points"), needed);
    assert_eq!(value(&out, "path", "t_star"), t);
    assert_eq!(value(&out, "path", "arrival"), t);
    assert_eq!(value(&out, "path", "first"), 0.0);
    assert_eq!(value(&out, "monotone", "monotone"), 1.0);
    let line = out.lines().find(|l| l.starts_with("path ")).unwrap();
    let w: Vec<f64> = line.split_whitespace().filter_map(|x| x.parse().ok()).collect();
    // status, t_star, points, first t, x, y, heading, last t, x, y, arrival, nx, ny
    assert_eq!((w[4], w[5]), (1000.0, 2000.0), "path starts at the start");
    assert!(w[6].abs() < 0.02, "heads east, {}", w[6]);
    assert!((w[7] - t).abs() < 1e-3, "last point at {} vs T* {t}", w[7]);
    assert_eq!((w[8], w[9]), (4000.0, 2000.0), "path ends at the goal");
    assert_eq!((w[11], w[12]), (101.0, 101.0));

    // Against 0.5 m/s for 3000 − 200 m at 0.5 m/s ground speed.
    assert_eq!(value(&out, "radius", "status"), OK);
    let t = value(&out, "radius", "t_star");
    assert!((t - 5600.0).abs() < 10.0, "T* = {t}");

    for (name, status) in [
        ("on_land_start", ON_LAND),
        ("on_land_goal", ON_LAND),
        ("outside_start", OUTSIDE),
        ("outside_goal", OUTSIDE),
        ("outside_time", OUTSIDE),
        ("zero_speed", INVALID),
        ("nan_goal", INVALID),
        ("null_field", NULL_POINTER),
        ("null_options", NULL_POINTER),
        ("bad_order", INVALID),
        ("bad_cfl", INVALID),
        ("huge_grid", INVALID),
        ("outside_bounds", OUTSIDE),
        ("unreachable", UNREACHABLE),
        ("unreachable_current", UNREACHABLE),
    ] {
        assert_eq!(value(&out, name, "status"), status, "{name}");
        assert_eq!(value(&out, name, "t_star"), UNWRITTEN, "{name} wrote t_star");
        assert_eq!(value(&out, name, "needed"), 777.0, "{name} wrote needed");
        assert_eq!(value(&out, name, "steps"), 999.0, "{name} wrote info");
    }
    assert_eq!(value(&out, "null_path", "status"), NULL_POINTER);
    assert_eq!(value(&out, "null_path", "t_star"), UNWRITTEN);
    assert_eq!(value(&out, "null_t_star", "status"), NULL_POINTER);
    assert!(out.contains("message ocean_nav_min_travel_time: null pointer: `t_star_s`"), "{out}");

    assert_eq!(value(&out, "rollout", "status"), OK);
    assert_eq!(value(&out, "rollout", "outcome"), 0.0);
    let (achieved, t_star) = (value(&out, "rollout", "time"), value(&out, "rollout", "t_star"));
    assert!(achieved >= t_star * 0.995 && achieved <= t_star * 1.02, "achieved {achieved} vs T* {t_star}");
    assert_eq!(value(&out, "rollout_on_land", "status"), ON_LAND);
}

#[test]
fn min_travel_time_example_runs() {
    let exe = build_c("min_travel_time", &[root().join("examples-c/min_travel_time.c")]);
    let out = run_example(&exe);
    println!("{out}");
    assert!(out.contains("minimum travel time T* = "), "{out}");
    assert!(out.contains("time-optimal  reached in"), "{out}");
    assert!(out.contains("goal on the island -> on land or inside an obstacle"), "{out}");
    assert!(out.contains("horizon of 600 s -> goal unreachable within the horizon"), "{out}");
}
