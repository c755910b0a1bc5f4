/* Plans a glider mission with the one-call ocean_nav_plan() (what legacy glider software calls)
 * and prints the time-stamped waypoints; then flies the same mission closed-loop with a planner
 * handle's receding-horizon "next control". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "ocean_nav.h"

static int check(OceanNavStatus status, const char *what) {
  if (status == OCEAN_NAV_STATUS_OK) return 0;
  char message[512];
  size_t needed = 0;
  ocean_nav_last_error(message, sizeof message, &needed);
  fprintf(stderr, "%s failed: %s (%s)\n", what, ocean_nav_status_str(status), message);
  return 1;
}

/* The currents to plan through: the paper's vortex pattern (5 km square, 0.5 m/s peak). Swap in
 * a field loaded from an ocean-model file here (ocean_nav_field_load_netcdf) and pick a start and
 * goal inside it: on ../shared/data/ocean/WCOFS_subset.nc, start (-20000, 1234.5) m at
 * t = 500 s to the goal (-14000, 3000) m is a tested crossing of the Oregon shelf
 * (tests/ilqr_loaded.rs), and the waypoints then carry lat/lon. */
static OceanNavField *make_field(void) {
  OceanNavAnalyticOptions options;
  OceanNavField *field = NULL;
  if (check(ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_VORTEX, &options), "field options")) return NULL;
  if (check(ocean_nav_field_new_analytic(&options, NULL, 0, &field), "field")) return NULL;
  return field;
}

static const char *plan_status_name(int32_t status) {
  switch (status) {
    case OCEAN_NAV_PLAN_STATUS_REACHED: return "reached";
    case OCEAN_NAV_PLAN_STATUS_NOT_CONVERGED: return "not converged";
    default: return "unreachable within the horizon";
  }
}

int main(void) {
  OceanNavField *field = make_field();
  if (field == NULL) return 1;

  OceanNavPlanOptions options;
  if (check(ocean_nav_plan_options_default(&options), "plan options")) return 1;
  const OceanNavState start = {600.0, 600.0, 0.0};
  const double goal_x_m = 4300.0, goal_y_m = 4000.0, start_time_s = 0.0;

  /* horizon_steps + 1 waypoints always suffice. */
  size_t capacity = (size_t)options.horizon_steps + 1, needed = 0;
  OceanNavWaypoint *waypoints = malloc(capacity * sizeof *waypoints);
  if (waypoints == NULL) return 1;
  OceanNavPlanSummary summary;
  OceanNavStatus status = ocean_nav_plan(field, &start, start_time_s, goal_x_m, goal_y_m, &options, waypoints, capacity,
                                         &needed, &summary);
  if (status != OCEAN_NAV_STATUS_OK && status != OCEAN_NAV_STATUS_NOT_CONVERGED && status != OCEAN_NAV_STATUS_UNREACHABLE) {
    return check(status, "ocean_nav_plan");
  }
  printf("plan from (%.0f, %.0f) to (%.0f, %.0f): %s, %s; %u solver iterations, cost %.3f -> %.3f\n", start.x_m, start.y_m,
         goal_x_m, goal_y_m, ocean_nav_status_str(status), plan_status_name(summary.plan_status), summary.iterations,
         summary.initial_cost, summary.cost);
  printf("%zu waypoints every %.0f s; arrival at t = %.0f s, %.1f m from the goal\n", needed, options.dt_s, summary.arrival_time_s,
         summary.final_distance_m);
  printf("%8s %9s %9s %9s %12s %11s %11s\n", "t [s]", "x [m]", "y [m]", "hdg [deg]", "turn [deg/s]", "lat", "lon");
  for (size_t i = 0; i < needed; ++i) {
    if (i % 20 != 0 && i + 1 != needed) continue;
    const OceanNavWaypoint *w = &waypoints[i];
    printf("%8.0f %9.1f %9.1f %9.1f %12.4f", w->t_s, w->x_m, w->y_m, w->heading_rad * 57.29577951308232,
           w->turn_rate_radps * 57.29577951308232);
    if (isnan(w->lat_deg)) {
      printf(" %11s %11s\n", "-", "-");
    } else {
      printf(" %11.5f %11.5f\n", w->lat_deg, w->lon_deg);
    }
  }
  free(waypoints);

  /* Closed loop: ask the planner for the turn rate at each step and fly it with the library's
   * glider step (a real vehicle would measure its state instead). */
  OceanNavPlanner *planner = NULL;
  if (check(ocean_nav_planner_new(field, &options, &planner), "planner")) return 1;
  OceanNavGliderParams glider;
  if (check(ocean_nav_glider_params_default(&glider), "glider")) return 1;
  OceanNavState state = start;
  double t = start_time_s;
  int steps = 0;
  while (steps < (int)options.horizon_steps && hypot(state.x_m - goal_x_m, state.y_m - goal_y_m) > options.goal_radius_m) {
    double turn_rate = 0.0;
    if (check(ocean_nav_planner_next_control(planner, &state, t, goal_x_m, goal_y_m, &turn_rate), "next control")) return 1;
    OceanNavState next;
    if (check(ocean_nav_glider_step(field, &glider, &state, turn_rate, t, options.dt_s, &next, NULL, NULL, NULL), "step")) return 1;
    state = next;
    t += options.dt_s;
    ++steps;
  }
  OceanNavMpcStats stats;
  if (check(ocean_nav_planner_mpc_stats(planner, &stats), "stats")) return 1;
  printf("closed loop (re-plan every step): %s after %d steps (%.0f s), %llu solves, %.1f iterations per solve\n",
         steps < (int)options.horizon_steps ? "reached" : "not reached", steps, t - start_time_s,
         (unsigned long long)stats.solves, stats.solves ? (double)stats.iterations / (double)stats.solves : 0.0);

  ocean_nav_planner_free(planner);
  ocean_nav_field_free(field);
  return status == OCEAN_NAV_STATUS_OK ? 0 : 1;
}
