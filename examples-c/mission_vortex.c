/* Flies a glider across the paper's vortex pattern with both built-in baseline controllers,
 * prints the outcome and costs of each, and shows how errors come back. */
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

static const char *outcome_name(int32_t outcome) {
  switch (outcome) {
    case OCEAN_NAV_OUTCOME_REACHED: return "reached";
    case OCEAN_NAV_OUTCOME_GROUNDED: return "grounded";
    case OCEAN_NAV_OUTCOME_LEFT_DOMAIN: return "left the domain";
    case OCEAN_NAV_OUTCOME_TIMED_OUT: return "timed out";
    default: return "field time exhausted";
  }
}

int main(void) {
  printf("ocean-nav %s\n", ocean_nav_version());

  OceanNavAnalyticOptions options;
  if (check(ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_VORTEX, &options), "options")) return 1;
  options.peak_speed_mps = 0.6;

  OceanNavObstacle island = {0};
  island.shape = OCEAN_NAV_OBSTACLE_SHAPE_CIRCLE;
  island.center_x_m = 3800.0;
  island.center_y_m = 1200.0;
  island.radius_m = 250.0;

  OceanNavField *field = NULL;
  if (check(ocean_nav_field_new_analytic(&options, &island, 1, &field), "field")) return 1;

  OceanNavCurrentSample sample;
  if (check(ocean_nav_field_sample(field, 2000.0, 1500.0, 600.0, &sample), "sample")) return 1;
  printf("current at (2000 m, 1500 m, 600 s): u = %.3f m/s, v = %.3f m/s, medium %d\n", sample.u_mps, sample.v_mps,
         (int)sample.medium);

  OceanNavMissionOptions mission;
  if (check(ocean_nav_mission_options_default(&mission), "mission")) return 1;
  mission.start_x_m = 500.0;
  mission.start_y_m = 500.0;
  mission.goal_x_m = 4500.0;
  mission.goal_y_m = 4200.0;

  const char *names[2] = {"straight", "compensating"};
  for (int32_t controller = 0; controller < 2; ++controller) {
    size_t needed = 0;
    OceanNavRolloutSummary summary;
    /* Ask for the size first, then fly again into a buffer that fits. */
    OceanNavStatus status = ocean_nav_rollout(field, &mission, controller, NULL, 0, &needed, &summary);
    if (status != OCEAN_NAV_STATUS_BUFFER_TOO_SMALL && check(status, "rollout size")) return 1;
    OceanNavTrajectoryPoint *points = malloc(needed * sizeof *points);
    if (points == NULL) return 1;
    if (check(ocean_nav_rollout(field, &mission, controller, points, needed, &needed, &summary), "rollout")) return 1;
    printf("%-12s %-16s time %7.1f s  steps %4llu  step cost %3llu  path %7.1f m  end (%.0f, %.0f)\n", names[controller],
           outcome_name(summary.outcome), summary.time_cost_s, (unsigned long long)summary.steps,
           (unsigned long long)summary.step_cost, summary.path_length_m, points[needed - 1].x_m, points[needed - 1].y_m);
    free(points);
  }

  /* Bad input comes back as a status and a message, never a crash. */
  mission.start_x_m = 3800.0;
  mission.start_y_m = 1200.0;
  OceanNavRolloutSummary unused;
  size_t needed = 0;
  OceanNavStatus status = ocean_nav_rollout(field, &mission, 0, NULL, 0, &needed, &unused);
  char message[256];
  ocean_nav_last_error(message, sizeof message, &needed);
  printf("start on the island -> %s: %s\n", ocean_nav_status_str(status), message);

  ocean_nav_field_free(field);
  return status == OCEAN_NAV_STATUS_ON_LAND ? 0 : 1;
}
