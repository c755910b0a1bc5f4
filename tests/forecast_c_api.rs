//! Forecasts as a C user makes and flies them: `ocean_nav_field_new_forecast` with every kind and
//! bad options, and `ocean_nav_rollout_forecast` whose controller decides on the forecast while
//! the glider flies in the truth (NULL = the truth).

mod common;

use common::*;

const PROGRAM: &str = r#"
#include <math.h>
#include <stdio.h>
#include "ocean_nav.h"

static OceanNavField *uniform(double speed, double direction) {
  OceanNavAnalyticOptions o;
  ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_UNIFORM, &o);
  o.peak_speed_mps = speed;
  o.direction_rad = direction;
  o.perturbation = 0.0;
  OceanNavField *f = NULL;
  if (ocean_nav_field_new_analytic(&o, NULL, 0, &f) != OCEAN_NAV_STATUS_OK) return NULL;
  return f;
}

static void fly(const char *name, const OceanNavField *truth, const OceanNavField *forecast, int controller) {
  OceanNavMissionOptions m;
  ocean_nav_mission_options_default(&m);
  m.start_x_m = 500.0;
  m.start_y_m = 1000.0;
  m.goal_x_m = 4500.0;
  m.goal_y_m = 1000.0;
  m.time_limit_s = 400.0;
  OceanNavTrajectoryPoint track[64];
  size_t needed = 0;
  OceanNavRolloutSummary s;
  OceanNavStatus r = ocean_nav_rollout_forecast(truth, forecast, &m, controller, track, 64, &needed, &s);
  if (r != OCEAN_NAV_STATUS_OK) {
    printf("%s status %d\n", name, (int)r);
    return;
  }
  printf("%s status %d y1 %.6f y_end %.6f current %.6f\n", name, (int)r, track[1].y_m, track[needed - 1].y_m,
         track[needed - 1].current_v_mps);
}

static void make(const char *name, const OceanNavField *truth, const OceanNavForecastOptions *o) {
  OceanNavField *f = (OceanNavField *)0x1;
  OceanNavStatus r = ocean_nav_field_new_forecast(truth, o, &f);
  printf("%s status %d untouched %d\n", name, (int)r, f == (OceanNavField *)0x1);
  if (r == OCEAN_NAV_STATUS_OK) ocean_nav_field_free(f);
}

int main(void) {
  OceanNavField *truth = uniform(0.5, 1.5707963267948966);
  OceanNavField *still = uniform(0.0, 0.0);
  if (truth == NULL || still == NULL) return 1;

  fly("truth", truth, NULL, OCEAN_NAV_CONTROLLER_KIND_COMPENSATING);
  fly("still_forecast", truth, still, OCEAN_NAV_CONTROLLER_KIND_COMPENSATING);
  fly("straight", truth, NULL, OCEAN_NAV_CONTROLLER_KIND_STRAIGHT);
  fly("null_truth_rollout", NULL, still, OCEAN_NAV_CONTROLLER_KIND_STRAIGHT);

  OceanNavForecastOptions o;
  if (ocean_nav_forecast_options_default(&o) != OCEAN_NAV_STATUS_OK) return 1;
  printf("default kind %d lag %.1f modes %u horizon_inf %d\n", (int)o.kind, o.lag_s, o.eddy_modes, isinf(o.horizon_s) != 0);

  /* Eddies of 0.4 m/s, 500 m across: the compensating controller corrects for currents that are
     not there and ends off the line, while the truth's current is still what is recorded. */
  OceanNavForecastOptions e = o;
  e.kind = OCEAN_NAV_FORECAST_KIND_EDDIES;
  e.eddy_amplitude_mps = 0.4;
  e.eddy_length_scale_m = 500.0;
  e.seed = 3;
  OceanNavField *eddies = NULL;
  if (ocean_nav_field_new_forecast(still, &e, &eddies) != OCEAN_NAV_STATUS_OK) return 1;
  fly("eddy_forecast", still, eddies, OCEAN_NAV_CONTROLLER_KIND_COMPENSATING);
  OceanNavCurrentSample a, b;
  ocean_nav_field_sample(eddies, 1234.0, 2345.0, 100.0, &a);
  ocean_nav_field_sample(still, 1234.0, 2345.0, 100.0, &b);
  printf("eddy_sample u %.6f v %.6f truth_u %.6f\n", a.u_mps, a.v_mps, b.u_mps);

  OceanNavForecastOptions p = o;
  p.kind = OCEAN_NAV_FORECAST_KIND_PERSISTENCE;
  make("persistence", truth, &p);
  p.kind = OCEAN_NAV_FORECAST_KIND_LAG;
  make("lag", truth, &p);
  p.kind = OCEAN_NAV_FORECAST_KIND_SMOOTHED;
  p.smoothing_scale_m = 300.0;
  p.horizon_s = 1200.0;
  p.smoothing_time_step_s = 600.0;
  make("smoothed", truth, &p);

  OceanNavForecastOptions bad = o;
  bad.kind = 9;
  make("bad_kind", truth, &bad);
  bad = o;
  bad.kind = OCEAN_NAV_FORECAST_KIND_SMOOTHED;
  make("endless_smoothing", truth, &bad);
  bad = o;
  bad.kind = OCEAN_NAV_FORECAST_KIND_EDDIES;
  bad.eddy_length_scale_m = -1.0;
  make("bad_length", truth, &bad);
  bad.eddy_length_scale_m = 100.0;
  bad.eddy_modes = 0;
  make("no_modes", truth, &bad);
  bad = o;
  bad.kind = OCEAN_NAV_FORECAST_KIND_LAG;
  bad.lag_s = NAN;
  make("nan_lag", truth, &bad);
  make("null_truth", NULL, &o);
  make("null_options", truth, NULL);
  printf("null_out status %d\n", (int)ocean_nav_field_new_forecast(truth, &o, NULL));

  /* The forecast keeps its own reference to the truth. */
  OceanNavField *late = NULL;
  ocean_nav_field_new_forecast(still, &e, &late);
  ocean_nav_field_free(still);
  ocean_nav_field_sample(late, 1234.0, 2345.0, 100.0, &b);
  printf("after_free u %.6f\n", b.u_mps);
  ocean_nav_field_free(late);
  ocean_nav_field_free(eddies);
  ocean_nav_field_free(truth);
  return 0;
}
"#;

#[test]
fn forecasts_through_the_c_abi() {
    let dir = scratch("forecast_api");
    let src = dir.join("forecast_api.c");
    std::fs::write(&src, PROGRAM).unwrap();
    let exe = build_c("forecast_api", &[src]);
    let out = run_example(&exe);
    println!("{out}");
    const OK: f64 = 0.0;
    const NULL_POINTER: f64 = 1.0;
    const INVALID: f64 = 2.0;

    // NULL forecast: the compensating controller knows the 0.5 m/s cross-current and holds y.
    assert_eq!(value(&out, "truth", "status"), OK);
    assert!((value(&out, "truth", "y_end") - 1000.0).abs() < 20.0, "{out}");
    // A still-water forecast: it flies like the straight controller and drifts 20 s × 0.5 m/s a step.
    assert!((value(&out, "still_forecast", "y1") - 1010.0).abs() < 1e-6);
    assert!((value(&out, "still_forecast", "y_end") - value(&out, "straight", "y_end")).abs() < 1e-6);
    assert!(value(&out, "still_forecast", "y_end") > 1150.0);
    assert_eq!(value(&out, "still_forecast", "current"), 0.5);

    assert_eq!(value(&out, "null_truth_rollout", "status"), NULL_POINTER);
    assert_eq!(value(&out, "default", "kind"), 0.0);
    assert_eq!(value(&out, "default", "lag"), 21600.0);
    assert_eq!(value(&out, "default", "modes"), 16.0);
    assert_eq!(value(&out, "default", "horizon_inf"), 1.0);

    // In still water, a controller misled by eddies leaves the line; the truth's current (0) is recorded.
    assert_eq!(value(&out, "eddy_forecast", "status"), OK);
    assert!((value(&out, "eddy_forecast", "y_end") - 1000.0).abs() > 1.0, "{out}");
    assert_eq!(value(&out, "eddy_forecast", "current"), 0.0);
    assert!(value(&out, "eddy_sample", "u").abs() + value(&out, "eddy_sample", "v").abs() > 1e-3);
    assert_eq!(value(&out, "eddy_sample", "truth_u"), 0.0);
    assert_eq!(value(&out, "after_free", "u"), value(&out, "eddy_sample", "u"));

    for name in ["persistence", "lag", "smoothed"] {
        assert_eq!(value(&out, name, "status"), OK, "{name}");
    }
    for (name, status) in [
        ("bad_kind", INVALID),
        ("endless_smoothing", INVALID),
        ("bad_length", INVALID),
        ("no_modes", INVALID),
        ("nan_lag", INVALID),
        ("null_truth", NULL_POINTER),
        ("null_options", NULL_POINTER),
    ] {
        assert_eq!(value(&out, name, "status"), status, "{name}");
        assert_eq!(value(&out, name, "untouched"), 1.0, "{name} wrote out");
    }
    assert_eq!(value(&out, "null_out", "status"), NULL_POINTER);
}
