/* The physical limit: the minimum travel time T* across the paper's vortex pattern (with an
 * island in the way), the time-optimal path, and how much longer each built-in controller
 * takes than is possible. */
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

int main(void) {
  OceanNavAnalyticOptions field_options;
  if (check(ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_VORTEX, &field_options), "field options")) return 1;
  OceanNavObstacle island = {0};
  island.shape = OCEAN_NAV_OBSTACLE_SHAPE_CIRCLE;
  island.center_x_m = 3000.0;
  island.center_y_m = 2200.0;
  island.radius_m = 350.0;
  OceanNavField *field = NULL;
  if (check(ocean_nav_field_new_analytic(&field_options, &island, 1, &field), "field")) return 1;

  OceanNavMissionOptions mission;
  if (check(ocean_nav_mission_options_default(&mission), "mission")) return 1;
  mission.start_x_m = 600.0;
  mission.start_y_m = 700.0;
  mission.goal_x_m = 4400.0;
  mission.goal_y_m = 3900.0;
  mission.time_limit_s = 9000.0;

  /* T* to the mission's goal circle, and the path; a buffer of horizon / interval + 3 points
   * always suffices, so one call is enough. */
  OceanNavMinTravelTimeOptions options;
  if (check(ocean_nav_min_travel_time_options_default(&options), "options")) return 1;
  options.goal_radius_m = mission.goal_radius_m;
  options.horizon_s = 4.0 * 3600.0;
  options.cell_size_m = 25.0; /* 201 x 201 nodes; 0 would choose 50 m here */
  size_t capacity = (size_t)(options.horizon_s / options.path_interval_s) + 3;
  OceanNavPathPoint *path = malloc(capacity * sizeof *path);
  if (path == NULL) return 1;
  double t_star = 0.0;
  size_t points = 0;
  OceanNavMinTravelTimeInfo info;
  info.struct_size = sizeof info;
  if (check(ocean_nav_min_travel_time(field, mission.start_x_m, mission.start_y_m, mission.start_time_s, mission.goal_x_m,
                                      mission.goal_y_m, mission.speed_mps, &options, &t_star, path, capacity, &points, &info),
            "min travel time"))
    return 1;
  printf("minimum travel time T* = %.1f s (grid %llu x %llu, %.1f m cells, %llu steps)\n", t_star,
         (unsigned long long)info.grid_nx, (unsigned long long)info.grid_ny, info.cell_size_x_m,
         (unsigned long long)info.steps);
  printf("time-optimal path: %zu points, leaves heading %.3f rad, touches the goal circle at (%.0f, %.0f) at t = %.1f s\n",
         points, path[0].heading_rad, info.contact_x_m, info.contact_y_m, info.arrival_time_s);
  for (size_t k = 0; k < points; k += points / 6) {
    printf("  t = %7.1f s  (%6.0f, %6.0f) m  heading %+.3f rad\n", path[k].t_s, path[k].x_m, path[k].y_m, path[k].heading_rad);
  }

  /* Every controller measured against the limit (starting on the optimal heading). */
  mission.start_heading_rad = path[0].heading_rad;
  const int32_t controllers[3] = {OCEAN_NAV_CONTROLLER_KIND_STRAIGHT, OCEAN_NAV_CONTROLLER_KIND_COMPENSATING,
                                  OCEAN_NAV_CONTROLLER_KIND_TIME_OPTIMAL};
  const char *names[3] = {"straight", "compensating", "time-optimal"};
  OceanNavTrajectoryPoint *track = malloc(1000 * sizeof *track);
  if (track == NULL) return 1;
  for (int c = 0; c < 3; ++c) {
    size_t needed = 0;
    OceanNavRolloutSummary summary;
    if (check(ocean_nav_rollout(field, &mission, controllers[c], track, 1000, &needed, &summary), names[c])) return 1;
    if (summary.outcome == OCEAN_NAV_OUTCOME_REACHED) {
      printf("%-13s reached in %7.1f s: %+6.2f %% against T*\n", names[c], summary.time_cost_s,
             100.0 * (summary.time_cost_s / t_star - 1.0));
    } else {
      printf("%-13s did not reach the goal (outcome %d)\n", names[c], (int)summary.outcome);
    }
  }
  free(track);

  /* Errors come back as statuses: a goal on the island, a horizon too short. */
  double unused = 0.0;
  size_t needed = 0;
  OceanNavStatus status = ocean_nav_min_travel_time(field, 600.0, 700.0, 0.0, 3000.0, 2200.0, 1.0, &options, &unused, NULL, 0,
                                                    &needed, NULL);
  printf("goal on the island -> %s\n", ocean_nav_status_str(status));
  options.horizon_s = 600.0;
  OceanNavStatus late = ocean_nav_min_travel_time(field, 600.0, 700.0, 0.0, 4400.0, 3900.0, 1.0, &options, &unused, NULL, 0,
                                                  &needed, NULL);
  printf("horizon of 600 s -> %s\n", ocean_nav_status_str(late));

  free(path);
  ocean_nav_field_free(field);
  return status == OCEAN_NAV_STATUS_ON_LAND && late == OCEAN_NAV_STATUS_UNREACHABLE ? 0 : 1;
}
