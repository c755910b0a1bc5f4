/* Bad input through the C API: every case returns its documented status and a message; none
 * crashes, and out-parameters stay untouched. Exits non-zero on the first surprise. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ocean_nav.h"

static int failures = 0;

static void expect(OceanNavStatus got, OceanNavStatus want, const char *what) {
  char message[512] = {0};
  size_t needed = 0;
  if (got != want) {
    ocean_nav_last_error(message, sizeof message, &needed);
    fprintf(stderr, "FAIL %s: got %d (%s), want %d; last error: %s\n", what, (int)got, ocean_nav_status_str(got), (int)want,
            message);
    ++failures;
    return;
  }
  if (want != OCEAN_NAV_STATUS_OK) {
    if (ocean_nav_last_error(message, sizeof message, &needed) != OCEAN_NAV_STATUS_OK || strlen(message) == 0) {
      fprintf(stderr, "FAIL %s: no message\n", what);
      ++failures;
      return;
    }
    printf("ok   %-40s -> %s: %s\n", what, ocean_nav_status_str(got), message);
  }
}

int main(void) {
  OceanNavAnalyticOptions options;
  OceanNavField *field = NULL;
  expect(ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_VORTEX, NULL), OCEAN_NAV_STATUS_NULL_POINTER, "options default NULL");
  expect(ocean_nav_analytic_options_default(42, &options), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "options default kind 42");
  expect(ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_MEANDER, &options), OCEAN_NAV_STATUS_OK, "options default");

  OceanNavAnalyticOptions bad = options;
  bad.kind = -3;
  expect(ocean_nav_field_new_analytic(&bad, NULL, 0, &field), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "unknown field kind");
  bad = options;
  bad.peak_speed_mps = -1.0;
  expect(ocean_nav_field_new_analytic(&bad, NULL, 0, &field), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "negative peak speed");
  bad = options;
  bad.period_s = NAN;
  expect(ocean_nav_field_new_analytic(&bad, NULL, 0, &field), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "NaN period");
  bad = options;
  bad.width_m = INFINITY;
  expect(ocean_nav_field_new_analytic(&bad, NULL, 0, &field), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "infinite width");
  expect(ocean_nav_field_new_analytic(NULL, NULL, 0, &field), OCEAN_NAV_STATUS_NULL_POINTER, "NULL options");
  expect(ocean_nav_field_new_analytic(&options, NULL, 2, &field), OCEAN_NAV_STATUS_NULL_POINTER, "NULL obstacles with count 2");
  OceanNavObstacle weird = {0};
  weird.shape = 9;
  expect(ocean_nav_field_new_analytic(&options, &weird, 1, &field), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "unknown obstacle shape");
  weird.shape = OCEAN_NAV_OBSTACLE_SHAPE_CIRCLE;
  weird.radius_m = -5.0;
  expect(ocean_nav_field_new_analytic(&options, &weird, 1, &field), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "negative obstacle radius");
  expect(ocean_nav_field_new_analytic(&options, NULL, 0, NULL), OCEAN_NAV_STATUS_NULL_POINTER, "NULL out");
  if (field != NULL) {
    fprintf(stderr, "FAIL: out-parameter written on failure\n");
    ++failures;
  }
  expect(ocean_nav_field_new_analytic(&options, NULL, 0, &field), OCEAN_NAV_STATUS_OK, "field");

  OceanNavCurrentSample sample;
  expect(ocean_nav_field_sample(NULL, 1.0, 1.0, 0.0, &sample), OCEAN_NAV_STATUS_NULL_POINTER, "sample NULL field");
  expect(ocean_nav_field_sample(field, NAN, 1.0, 0.0, &sample), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "sample NaN x");
  expect(ocean_nav_field_sample(field, 1.0, 1.0, INFINITY, &sample), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "sample infinite t");
  expect(ocean_nav_field_sample(field, 1.0, 1.0, 0.0, NULL), OCEAN_NAV_STATUS_NULL_POINTER, "sample NULL out");
  expect(ocean_nav_field_sample(field, -10.0, 1.0, 0.0, &sample), OCEAN_NAV_STATUS_OK, "sample outside");
  if (sample.medium != OCEAN_NAV_MEDIUM_OUTSIDE_DOMAIN) {
    fprintf(stderr, "FAIL: outside point not reported as outside\n");
    ++failures;
  }

  OceanNavGliderParams glider;
  expect(ocean_nav_glider_params_default(&glider), OCEAN_NAV_STATUS_OK, "glider default");
  OceanNavState state = {1000.0, 1000.0, 0.0}, next = {-1.0, -1.0, -1.0};
  expect(ocean_nav_glider_step(field, &glider, &state, 0.0, 0.0, -1.0, &next, NULL, NULL, NULL), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "negative dt");
  expect(ocean_nav_glider_step(field, &glider, &state, NAN, 0.0, 1.0, &next, NULL, NULL, NULL), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "NaN turn rate");
  OceanNavGliderParams slow = glider;
  slow.speed_mps = -0.5;
  expect(ocean_nav_glider_step(field, &slow, &state, 0.0, 0.0, 1.0, &next, NULL, NULL, NULL), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "negative speed");
  slow = glider;
  slow.integrator = 7;
  expect(ocean_nav_glider_step(field, &slow, &state, 0.0, 0.0, 1.0, &next, NULL, NULL, NULL), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "unknown integrator");
  OceanNavState nan_state = {NAN, 0.0, 0.0};
  expect(ocean_nav_glider_step(field, &glider, &nan_state, 0.0, 0.0, 1.0, &next, NULL, NULL, NULL), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "NaN state");
  expect(ocean_nav_glider_step(field, &glider, NULL, 0.0, 0.0, 1.0, &next, NULL, NULL, NULL), OCEAN_NAV_STATUS_NULL_POINTER, "NULL state");
  if (next.x_m != -1.0) {
    fprintf(stderr, "FAIL: next written on failure\n");
    ++failures;
  }

  OceanNavMissionOptions mission;
  expect(ocean_nav_mission_options_default(&mission), OCEAN_NAV_STATUS_OK, "mission default");
  mission.start_x_m = 500.0;
  mission.start_y_m = 500.0;
  mission.goal_x_m = 4000.0;
  mission.goal_y_m = 4000.0;
  size_t needed = 0;
  OceanNavRolloutSummary summary;
  OceanNavTrajectoryPoint few[3];
  expect(ocean_nav_rollout(field, &mission, 0, few, 3, &needed, &summary), OCEAN_NAV_STATUS_BUFFER_TOO_SMALL, "rollout buffer too small");
  if (needed <= 3) {
    fprintf(stderr, "FAIL: needed %zu not reported\n", needed);
    ++failures;
  }
  expect(ocean_nav_rollout(field, &mission, 5, NULL, 0, &needed, &summary), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "unknown controller");
  OceanNavMissionOptions m2 = mission;
  m2.goal_x_m = 9000.0;
  expect(ocean_nav_rollout(field, &m2, 0, NULL, 0, &needed, &summary), OCEAN_NAV_STATUS_OUTSIDE_DOMAIN, "goal outside the domain");
  m2 = mission;
  m2.dt_s = 0.0;
  expect(ocean_nav_rollout(field, &m2, 0, NULL, 0, &needed, &summary), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "zero dt");
  m2 = mission;
  m2.goal_radius_m = NAN;
  expect(ocean_nav_rollout(field, &m2, 0, NULL, 0, &needed, &summary), OCEAN_NAV_STATUS_INVALID_ARGUMENT, "NaN goal radius");

  /* The last-error buffer protocol. */
  size_t size = 0;
  expect(ocean_nav_last_error(NULL, 0, &size), OCEAN_NAV_STATUS_BUFFER_TOO_SMALL, "last error size query");
  char tiny[4];
  expect(ocean_nav_last_error(tiny, sizeof tiny, &size), OCEAN_NAV_STATUS_BUFFER_TOO_SMALL, "last error tiny buffer");
  if (size <= sizeof tiny) {
    fprintf(stderr, "FAIL: last error needed size %zu\n", size);
    ++failures;
  }

  ocean_nav_field_free(field);
  ocean_nav_field_free(NULL);
  printf("%d failures\n", failures);
  return failures == 0 ? 0 : 1;
}
