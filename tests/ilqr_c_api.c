/* ocean_nav_plan and the planner handle through the C ABI, as a C user calls them: results,
 * every documented status and what is written with it, and the error paths (NULL, NaN, start
 * on land, buffer too small with the size needed). Built and run by tests/ilqr_c_api.rs. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ocean_nav.h"

static int failures = 0;

#define EXPECT(cond)                                                     \
  do {                                                                   \
    if (!(cond)) {                                                       \
      fprintf(stderr, "FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);    \
      ++failures;                                                        \
    }                                                                    \
  } while (0)

#define EXPECT_STATUS(call, expected)                                                                 \
  do {                                                                                                \
    OceanNavStatus got_ = (call);                                                                     \
    if (got_ != (expected)) {                                                                         \
      char msg_[512];                                                                                 \
      size_t n_ = 0;                                                                                  \
      ocean_nav_last_error(msg_, sizeof msg_, &n_);                                                   \
      fprintf(stderr, "FAIL %s:%d: %s returned %d (%s: %s), expected %d\n", __FILE__, __LINE__, #call, \
              (int)got_, ocean_nav_status_str(got_), msg_, (int)(expected));                          \
      ++failures;                                                                                     \
    }                                                                                                 \
  } while (0)

static OceanNavField *analytic(int32_t kind, const OceanNavObstacle *obstacles, size_t count) {
  OceanNavAnalyticOptions options;
  OceanNavField *field = NULL;
  if (ocean_nav_analytic_options_default(kind, &options) != OCEAN_NAV_STATUS_OK) return NULL;
  if (ocean_nav_field_new_analytic(&options, obstacles, count, &field) != OCEAN_NAV_STATUS_OK) return NULL;
  return field;
}

static int same_bytes(const void *a, const void *b, size_t n) { return memcmp(a, b, n) == 0; }

/* ocean_nav_plan on a field loaded from a real ROMS file: waypoints carry lat/lon and Unix times. */
static void loaded_field_plan(const char *path) {
  OceanNavNetcdfOptions load;
  OceanNavField *field = NULL;
  EXPECT_STATUS(ocean_nav_netcdf_options_default(&load), OCEAN_NAV_STATUS_OK);
  EXPECT_STATUS(ocean_nav_field_load_netcdf(path, &load, &field), OCEAN_NAV_STATUS_OK);
  if (field == NULL) return;
  OceanNavFieldInfo info;
  info.struct_size = sizeof info;
  EXPECT_STATUS(ocean_nav_field_info(field, &info), OCEAN_NAV_STATUS_OK);
  OceanNavPlanOptions options;
  EXPECT_STATUS(ocean_nav_plan_options_default(&options), OCEAN_NAV_STATUS_OK);
  const OceanNavState start = {-20000.0, 1234.5, 0.3};
  OceanNavWaypoint *wp = malloc(((size_t)options.horizon_steps + 1) * sizeof *wp);
  size_t needed = 0;
  OceanNavPlanSummary summary;
  EXPECT_STATUS(ocean_nav_plan(field, &start, 500.0, -14000.0, 3000.0, &options, wp, (size_t)options.horizon_steps + 1, &needed,
                               &summary),
                OCEAN_NAV_STATUS_OK);
  for (size_t i = 0; i < needed; ++i) {
    EXPECT(!isnan(wp[i].lat_deg) && wp[i].lat_deg > 43.5 && wp[i].lat_deg < 46.2);
    EXPECT(!isnan(wp[i].lon_deg) && wp[i].lon_deg > -125.8 && wp[i].lon_deg < -123.1);
    EXPECT(wp[i].unix_time_s == info.start_unix_s + wp[i].t_s);
    double x = 0.0, y = 0.0;
    EXPECT_STATUS(ocean_nav_field_lonlat_to_xy(field, wp[i].lon_deg, wp[i].lat_deg, &x, &y), OCEAN_NAV_STATUS_OK);
    EXPECT(fabs(x - wp[i].x_m) < 1e-3 && fabs(y - wp[i].y_m) < 1e-3);
  }
  printf("loaded field: %zu waypoints, first at (%.5f N, %.5f E), arrival %.0f s\n", needed, wp[0].lat_deg, wp[0].lon_deg,
         summary.arrival_time_s);
  free(wp);
  ocean_nav_field_free(field);
}

int main(int argc, char **argv) {
  if (argc > 1) loaded_field_plan(argv[1]);
  OceanNavField *vortex = analytic(OCEAN_NAV_PATTERN_KIND_VORTEX, NULL, 0);
  OceanNavObstacle island;
  memset(&island, 0, sizeof island);
  island.shape = OCEAN_NAV_OBSTACLE_SHAPE_CIRCLE;
  island.center_x_m = 2500.0;
  island.center_y_m = 2500.0;
  island.radius_m = 300.0;
  OceanNavField *islanded = analytic(OCEAN_NAV_PATTERN_KIND_MEANDER, &island, 1);
  EXPECT(vortex != NULL && islanded != NULL);

  OceanNavPlanOptions options;
  EXPECT_STATUS(ocean_nav_plan_options_default(NULL), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_plan_options_default(&options), OCEAN_NAV_STATUS_OK);
  EXPECT(options.horizon_steps == 300 && options.dt_s == 20.0 && options.goal_radius_m == 100.0);
  EXPECT(options.running_cost == OCEAN_NAV_RUNNING_COST_GOAL_RELATIVE && options.integrator == OCEAN_NAV_INTEGRATOR_RK4);
  /* Cold solves are seeded with the time-optimal path by default. */
  EXPECT(options.initial_guess == OCEAN_NAV_INITIAL_GUESS_TIME_OPTIMAL && options.reserved_initial_guess == 0);
  const OceanNavPlanOptions seeded = options;
  /* The checks below run with the paper's plain initialisation (the solver's behaviour before
     seeding existed); the seeded default is checked after them. */
  options.initial_guess = OCEAN_NAV_INITIAL_GUESS_CURRENT_COMPENSATING;

  const OceanNavState start = {600.0, 600.0, 0.0};
  const double gx = 4300.0, gy = 4000.0;
  const size_t capacity = (size_t)options.horizon_steps + 1;
  OceanNavWaypoint *wp = malloc(capacity * sizeof *wp);
  OceanNavWaypoint *wp2 = malloc(capacity * sizeof *wp2);
  EXPECT(wp != NULL && wp2 != NULL);
  size_t needed = 0;
  OceanNavPlanSummary summary, sentinel;
  memset(&sentinel, 0x5a, sizeof sentinel);

  /* Reached: waypoints from the start to the first one inside the goal circle. */
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &options, wp, capacity, &needed, &summary), OCEAN_NAV_STATUS_OK);
  EXPECT(summary.plan_status == OCEAN_NAV_PLAN_STATUS_REACHED);
  EXPECT(needed == summary.waypoint_count && needed > 100 && needed <= capacity);
  EXPECT(summary.arrival_index == (int64_t)needed - 1 && summary.first_infeasible_index == -1 && summary.infeasible_count == 0);
  EXPECT(summary.cost < summary.initial_cost && summary.iterations >= 1);
  EXPECT(summary.horizon_steps == options.horizon_steps);
  EXPECT(wp[0].x_m == start.x_m && wp[0].y_m == start.y_m && wp[0].heading_rad == start.heading_rad && wp[0].t_s == 0.0);
  EXPECT(hypot(wp[needed - 1].x_m - gx, wp[needed - 1].y_m - gy) <= options.goal_radius_m);
  EXPECT(fabs(summary.final_distance_m - hypot(wp[needed - 1].x_m - gx, wp[needed - 1].y_m - gy)) < 1e-9);
  EXPECT(summary.arrival_time_s == wp[needed - 1].t_s);
  EXPECT(wp[needed - 1].turn_rate_radps == 0.0);
  for (size_t i = 0; i < needed; ++i) {
    EXPECT(fabs(wp[i].t_s - 20.0 * (double)i) < 1e-9);
    EXPECT(wp[i].unix_time_s == wp[i].t_s); /* analytic fields start at Unix time 0 */
    EXPECT(fabs(wp[i].turn_rate_radps) <= options.max_turn_rate_radps);
    EXPECT(wp[i].medium == OCEAN_NAV_MEDIUM_WATER);
    EXPECT(isnan(wp[i].lat_deg) && isnan(wp[i].lon_deg)); /* not a geographic field */
    if (i + 1 < needed) EXPECT(hypot(wp[i].x_m - gx, wp[i].y_m - gy) > options.goal_radius_m);
  }
  /* The waypoints are the glider's own steps under the planned turn rates. */
  OceanNavGliderParams glider;
  EXPECT_STATUS(ocean_nav_glider_params_default(&glider), OCEAN_NAV_STATUS_OK);
  for (size_t i = 0; i + 1 < needed; i += 17) {
    OceanNavState s = {wp[i].x_m, wp[i].y_m, wp[i].heading_rad}, next;
    EXPECT_STATUS(ocean_nav_glider_step(vortex, &glider, &s, wp[i].turn_rate_radps, wp[i].t_s, 20.0, &next, NULL, NULL, NULL),
                  OCEAN_NAV_STATUS_OK);
    /* Headings come out wrapped to (-pi, pi]: equal up to whole turns (and the last bits). */
    EXPECT(fabs(next.x_m - wp[i + 1].x_m) < 1e-9 && fabs(next.y_m - wp[i + 1].y_m) < 1e-9 &&
           fabs(remainder(next.heading_rad - wp[i + 1].heading_rad, 6.283185307179586)) < 1e-12);
    EXPECT(wp[i + 1].heading_rad > -3.141592653589794 && wp[i + 1].heading_rad <= 3.141592653589794);
  }
  const size_t reached_count = needed;

  /* Buffer too small: only `needed` is written. */
  OceanNavWaypoint small[4];
  memset(small, 0x33, sizeof small);
  OceanNavWaypoint small_copy[4];
  memcpy(small_copy, small, sizeof small);
  OceanNavPlanSummary untouched = sentinel;
  needed = 0;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &options, small, 4, &needed, &untouched),
                OCEAN_NAV_STATUS_BUFFER_TOO_SMALL);
  EXPECT(needed == reached_count);
  EXPECT(same_bytes(small, small_copy, sizeof small) && same_bytes(&untouched, &sentinel, sizeof sentinel));
  /* Size query with no buffer. */
  needed = 0;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &options, NULL, 0, &needed, &untouched), OCEAN_NAV_STATUS_BUFFER_TOO_SMALL);
  EXPECT(needed == reached_count);

  /* NULL arguments. */
  EXPECT_STATUS(ocean_nav_plan(NULL, &start, 0.0, gx, gy, &options, wp, capacity, &needed, &summary), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_plan(vortex, NULL, 0.0, gx, gy, &options, wp, capacity, &needed, &summary), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, NULL, wp, capacity, &needed, &summary), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &options, wp, capacity, NULL, &summary), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &options, wp, capacity, &needed, NULL), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &options, NULL, capacity, &needed, &untouched),
                OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT(same_bytes(&untouched, &sentinel, sizeof sentinel));

  /* NaN and bad options. */
  OceanNavState nan_start = start;
  nan_start.x_m = NAN;
  EXPECT_STATUS(ocean_nav_plan(vortex, &nan_start, 0.0, gx, gy, &options, wp, capacity, &needed, &untouched),
                OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, NAN, gx, gy, &options, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, INFINITY, &options, wp, capacity, &needed, &untouched),
                OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  OceanNavPlanOptions bad = options;
  bad.dt_s = 0.0;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &bad, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  bad = options;
  bad.integrator = 7;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &bad, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  bad = options;
  bad.running_cost = 9;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &bad, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  bad = options;
  bad.horizon_steps = 0;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &bad, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  bad = options;
  bad.control_weight_s2_per_rad2 = NAN;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &bad, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  bad = options;
  bad.feedback = 2;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &bad, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  bad = options;
  bad.initial_guess = 2;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &bad, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  /* The seeded default plans the same mission; a cold planner solve is the same computation. */
  {
    OceanNavPlanSummary seeded_summary, planner_summary;
    EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &seeded, wp2, capacity, &needed, &seeded_summary), OCEAN_NAV_STATUS_OK);
    EXPECT(seeded_summary.plan_status == OCEAN_NAV_PLAN_STATUS_REACHED && seeded_summary.cost <= seeded_summary.initial_cost);
    EXPECT(needed == seeded_summary.waypoint_count && hypot(wp2[needed - 1].x_m - gx, wp2[needed - 1].y_m - gy) <= seeded.goal_radius_m);
    for (size_t i = 0; i < needed; ++i) EXPECT(fabs(wp2[i].turn_rate_radps) <= seeded.max_turn_rate_radps);
    OceanNavPlanner *seeded_planner = NULL;
    EXPECT_STATUS(ocean_nav_planner_new(vortex, &seeded, &seeded_planner), OCEAN_NAV_STATUS_OK);
    EXPECT_STATUS(ocean_nav_planner_solve(seeded_planner, &start, 0.0, gx, gy, &planner_summary), OCEAN_NAV_STATUS_OK);
    EXPECT(planner_summary.waypoint_count == seeded_summary.waypoint_count && planner_summary.cost == seeded_summary.cost);
    ocean_nav_planner_free(seeded_planner);
  }
  EXPECT(same_bytes(&untouched, &sentinel, sizeof sentinel));

  /* Start or goal on land, outside the domain, before the field's time. */
  const OceanNavState on_island = {2500.0, 2600.0, 0.0}, outside = {-50.0, 600.0, 0.0};
  EXPECT_STATUS(ocean_nav_plan(islanded, &on_island, 0.0, gx, gy, &options, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_ON_LAND);
  EXPECT_STATUS(ocean_nav_plan(islanded, &start, 0.0, 2500.0, 2400.0, &options, wp, capacity, &needed, &untouched),
                OCEAN_NAV_STATUS_ON_LAND);
  EXPECT_STATUS(ocean_nav_plan(islanded, &outside, 0.0, gx, gy, &options, wp, capacity, &needed, &untouched),
                OCEAN_NAV_STATUS_OUTSIDE_DOMAIN);
  EXPECT_STATUS(ocean_nav_plan(islanded, &start, -100.0, gx, gy, &options, wp, capacity, &needed, &untouched),
                OCEAN_NAV_STATUS_OUTSIDE_DOMAIN);
  EXPECT(same_bytes(&untouched, &sentinel, sizeof sentinel));
  {
    char message[256];
    size_t n = 0;
    EXPECT_STATUS(ocean_nav_plan(islanded, &on_island, 0.0, gx, gy, &options, wp, capacity, &needed, &untouched), OCEAN_NAV_STATUS_ON_LAND);
    EXPECT_STATUS(ocean_nav_last_error(message, sizeof message, &n), OCEAN_NAV_STATUS_OK);
    EXPECT(strstr(message, "ocean_nav_plan") != NULL && strstr(message, "land") != NULL);
  }

  /* Unreachable within the horizon: 50 steps cover 1 km of the 5 km. The whole plan is written. */
  OceanNavPlanOptions short_horizon = options;
  short_horizon.horizon_steps = 50;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &short_horizon, wp, capacity, &needed, &summary),
                OCEAN_NAV_STATUS_UNREACHABLE);
  EXPECT(needed == 51 && summary.waypoint_count == 51 && summary.plan_status == OCEAN_NAV_PLAN_STATUS_UNREACHABLE);
  EXPECT(summary.arrival_index == -1 && isnan(summary.arrival_time_s));
  EXPECT(summary.stop_reason == OCEAN_NAV_STOP_REASON_COST_CONVERGED || summary.stop_reason == OCEAN_NAV_STOP_REASON_STEP_CONVERGED);
  EXPECT(fabs(wp[50].t_s - 1000.0) < 1e-9);
  /* Not converged: one iteration allowed. */
  short_horizon.max_iterations = 1;
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &short_horizon, wp, capacity, &needed, &summary),
                OCEAN_NAV_STATUS_NOT_CONVERGED);
  EXPECT(needed == 51 && summary.plan_status == OCEAN_NAV_PLAN_STATUS_NOT_CONVERGED);
  EXPECT(summary.stop_reason == OCEAN_NAV_STOP_REASON_MAX_ITERATIONS && summary.iterations == 1);
  /* A plan through an island: reported, never NaN. */
  const OceanNavState west = {1000.0, 2500.0, 0.0};
  OceanNavStatus through = ocean_nav_plan(islanded, &west, 0.0, 4000.0, 2500.0, &options, wp, capacity, &needed, &summary);
  EXPECT(through == OCEAN_NAV_STATUS_OK || through == OCEAN_NAV_STATUS_UNREACHABLE || through == OCEAN_NAV_STATUS_NOT_CONVERGED);
  for (size_t i = 0; i < needed; ++i) EXPECT(isfinite(wp[i].x_m) && isfinite(wp[i].y_m) && isfinite(wp[i].heading_rad));
  if (through == OCEAN_NAV_STATUS_OK) {
    for (size_t i = 0; i < needed; ++i) EXPECT(wp[i].medium == OCEAN_NAV_MEDIUM_WATER);
  } else {
    EXPECT(summary.first_infeasible_index > 0 && wp[summary.first_infeasible_index].medium == OCEAN_NAV_MEDIUM_LAND);
  }

  /* The planner handle. */
  OceanNavPlanner *planner = NULL;
  EXPECT_STATUS(ocean_nav_planner_new(NULL, &options, &planner), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_planner_new(vortex, NULL, &planner), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_planner_new(vortex, &options, NULL), OCEAN_NAV_STATUS_NULL_POINTER);
  bad = options;
  bad.replan_every_steps = 0;
  EXPECT_STATUS(ocean_nav_planner_new(vortex, &bad, &planner), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  EXPECT(planner == NULL);
  /* The planner keeps its own reference: the caller may free its field handle first. */
  OceanNavField *own = analytic(OCEAN_NAV_PATTERN_KIND_VORTEX, NULL, 0);
  EXPECT_STATUS(ocean_nav_planner_new(own, &options, &planner), OCEAN_NAV_STATUS_OK);
  ocean_nav_field_free(own);
  EXPECT_STATUS(ocean_nav_planner_waypoints(planner, wp2, capacity, &needed), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  EXPECT_STATUS(ocean_nav_planner_solve(planner, &start, 0.0, gx, gy, &summary), OCEAN_NAV_STATUS_OK);
  EXPECT(summary.plan_status == OCEAN_NAV_PLAN_STATUS_REACHED && summary.waypoint_count == reached_count);
  EXPECT_STATUS(ocean_nav_planner_waypoints(planner, NULL, 0, &needed), OCEAN_NAV_STATUS_BUFFER_TOO_SMALL);
  EXPECT(needed == reached_count);
  EXPECT_STATUS(ocean_nav_planner_waypoints(planner, wp2, capacity, &needed), OCEAN_NAV_STATUS_OK);
  /* A cold planner solve is the same computation as ocean_nav_plan. */
  EXPECT_STATUS(ocean_nav_plan(vortex, &start, 0.0, gx, gy, &options, wp, capacity, &needed, &summary), OCEAN_NAV_STATUS_OK);
  EXPECT(needed == reached_count && same_bytes(wp, wp2, needed * sizeof *wp));
  /* Re-planning 10 steps later along the plan is warm-started and quick. */
  OceanNavState later = {wp[10].x_m, wp[10].y_m, wp[10].heading_rad};
  EXPECT_STATUS(ocean_nav_planner_solve(planner, &later, wp[10].t_s, gx, gy, &summary), OCEAN_NAV_STATUS_OK);
  EXPECT(summary.iterations <= 5);
  OceanNavMpcStats stats;
  EXPECT_STATUS(ocean_nav_planner_mpc_stats(planner, &stats), OCEAN_NAV_STATUS_OK);
  EXPECT(stats.solves == 2 && stats.cold_solves == 1);
  EXPECT_STATUS(ocean_nav_planner_solve(planner, &on_island, 0.0, gx, gy, &summary), OCEAN_NAV_STATUS_OK); /* no island here */
  EXPECT_STATUS(ocean_nav_planner_solve(planner, &nan_start, 0.0, gx, gy, &untouched), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  EXPECT(same_bytes(&untouched, &sentinel, sizeof sentinel));
  EXPECT_STATUS(ocean_nav_planner_waypoints(planner, wp2, capacity, &needed), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  EXPECT_STATUS(ocean_nav_planner_solve(NULL, &start, 0.0, gx, gy, &summary), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_planner_solve(planner, &start, 0.0, gx, gy, NULL), OCEAN_NAV_STATUS_NULL_POINTER);

  /* Receding horizon: fly the mission closed loop with "next control". */
  EXPECT_STATUS(ocean_nav_planner_reset(planner), OCEAN_NAV_STATUS_OK);
  OceanNavState s = start;
  double t = 0.0;
  int steps = 0;
  for (; steps < 300 && hypot(s.x_m - gx, s.y_m - gy) > 100.0; ++steps, t += 20.0) {
    double u = 99.0;
    EXPECT_STATUS(ocean_nav_planner_next_control(planner, &s, t, gx, gy, &u), OCEAN_NAV_STATUS_OK);
    EXPECT(fabs(u) <= options.max_turn_rate_radps);
    OceanNavState next;
    EXPECT_STATUS(ocean_nav_glider_step(vortex, &glider, &s, u, t, 20.0, &next, NULL, NULL, NULL), OCEAN_NAV_STATUS_OK);
    s = next;
  }
  EXPECT(steps < 300);
  EXPECT_STATUS(ocean_nav_planner_mpc_stats(planner, &stats), OCEAN_NAV_STATUS_OK);
  EXPECT(stats.solves == (uint64_t)steps && stats.cold_solves == 1 && stats.last_stop_reason >= 0);
  double u = 42.0;
  EXPECT_STATUS(ocean_nav_planner_next_control(planner, &s, t, gx, gy, NULL), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_planner_next_control(planner, &outside, t, gx, gy, &u), OCEAN_NAV_STATUS_OUTSIDE_DOMAIN);
  EXPECT_STATUS(ocean_nav_planner_next_control(planner, &nan_start, t, gx, gy, &u), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  EXPECT_STATUS(ocean_nav_planner_next_control(NULL, &s, t, gx, gy, &u), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT(u == 42.0);
  EXPECT_STATUS(ocean_nav_planner_mpc_stats(planner, NULL), OCEAN_NAV_STATUS_NULL_POINTER);
  EXPECT_STATUS(ocean_nav_planner_reset(NULL), OCEAN_NAV_STATUS_NULL_POINTER);
  ocean_nav_planner_free(planner);
  ocean_nav_planner_free(NULL);

  /* A planner on a field with land refuses a measured state on the island. */
  EXPECT_STATUS(ocean_nav_planner_new(islanded, &options, &planner), OCEAN_NAV_STATUS_OK);
  EXPECT_STATUS(ocean_nav_planner_next_control(planner, &on_island, 0.0, gx, gy, &u), OCEAN_NAV_STATUS_ON_LAND);
  EXPECT_STATUS(ocean_nav_planner_solve(planner, &on_island, 0.0, gx, gy, &untouched), OCEAN_NAV_STATUS_ON_LAND);
  ocean_nav_planner_free(planner);

  /* The built-in iLQR-MPC controller of ocean_nav_rollout. */
  OceanNavMissionOptions mission;
  EXPECT_STATUS(ocean_nav_mission_options_default(&mission), OCEAN_NAV_STATUS_OK);
  mission.start_x_m = start.x_m;
  mission.start_y_m = start.y_m;
  mission.goal_x_m = gx;
  mission.goal_y_m = gy;
  OceanNavRolloutSummary rollout;
  EXPECT_STATUS(ocean_nav_rollout(vortex, &mission, OCEAN_NAV_CONTROLLER_KIND_ILQR_MPC, NULL, 0, &needed, &rollout),
                OCEAN_NAV_STATUS_BUFFER_TOO_SMALL);
  OceanNavTrajectoryPoint *points = malloc(needed * sizeof *points);
  EXPECT(points != NULL);
  EXPECT_STATUS(ocean_nav_rollout(vortex, &mission, OCEAN_NAV_CONTROLLER_KIND_ILQR_MPC, points, needed, &needed, &rollout),
                OCEAN_NAV_STATUS_OK);
  EXPECT(rollout.outcome == OCEAN_NAV_OUTCOME_REACHED);
  EXPECT(fabs(points[needed - 1].t_s - rollout.time_cost_s) < 1e-9);
  EXPECT_STATUS(ocean_nav_rollout(vortex, &mission, 99, NULL, 0, &needed, &rollout), OCEAN_NAV_STATUS_INVALID_ARGUMENT);
  free(points);

  free(wp);
  free(wp2);
  ocean_nav_field_free(vortex);
  ocean_nav_field_free(islanded);
  if (failures) {
    fprintf(stderr, "%d failures\n", failures);
    return 1;
  }
  printf("all planner C API checks passed\n");
  return 0;
}
