/* ABI safety: an option or info struct whose struct_size the library does not know (a caller
 * built against another header) is refused with INVALID_ARGUMENT and a message naming the struct
 * and both sizes, and is never read past the size it declares. Each short struct is placed so
 * that its declared end is the end of a readable page, followed by an inaccessible page: reading
 * one byte too far would crash this program. Exits non-zero on the first surprise. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "ocean_nav.h"

static int failures = 0;
static unsigned char *guarded = NULL; /* two pages: readable, then PROT_NONE */
static size_t page = 0;

/* A copy of `full` (of `size` bytes) declaring `declared` bytes, ending at the guard page. */
static void *short_copy(const void *full, size_t declared) {
  unsigned char *at = guarded + page - declared;
  memcpy(at, full, declared);
  uint32_t size32 = (uint32_t)declared;
  memcpy(at, &size32, sizeof size32);
  return at;
}

static void expect_refused(OceanNavStatus got, const char *struct_name, const char *what) {
  char message[1024] = {0};
  size_t needed = 0;
  ocean_nav_last_error(message, sizeof message, &needed);
  if (got != OCEAN_NAV_STATUS_INVALID_ARGUMENT || strstr(message, struct_name) == NULL || strstr(message, "struct_size") == NULL) {
    fprintf(stderr, "FAIL %s: got %d (%s); last error: %s\n", what, (int)got, ocean_nav_status_str(got), message);
    ++failures;
    return;
  }
  printf("ok   %-44s -> %s\n", what, message);
}

static void expect_ok(OceanNavStatus got, const char *what) {
  if (got != OCEAN_NAV_STATUS_OK) {
    char message[1024] = {0};
    size_t needed = 0;
    ocean_nav_last_error(message, sizeof message, &needed);
    fprintf(stderr, "FAIL %s: got %d; last error: %s\n", what, (int)got, message);
    ++failures;
  }
}

#define SHORT(var) short_copy(&(var), sizeof(var) - 8)
#define LONG(var, type) (((var).struct_size = (uint32_t)sizeof(type) + 8), &(var))

int main(void) {
  page = (size_t)sysconf(_SC_PAGESIZE);
  guarded = mmap(NULL, 2 * page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (guarded == MAP_FAILED || mprotect(guarded + page, page, PROT_NONE) != 0) {
    perror("mmap");
    return 2;
  }

  OceanNavAnalyticOptions analytic;
  expect_ok(ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_VORTEX, &analytic), "analytic default");
  if (analytic.struct_size != sizeof analytic) {
    fprintf(stderr, "FAIL: analytic default sets struct_size %u, sizeof %zu\n", analytic.struct_size, sizeof analytic);
    ++failures;
  }
  OceanNavField *field = NULL;
  expect_refused(ocean_nav_field_new_analytic(SHORT(analytic), NULL, 0, &field), "OceanNavAnalyticOptions", "analytic options 8 bytes short");
  OceanNavAnalyticOptions zero = analytic;
  zero.struct_size = 0;
  expect_refused(ocean_nav_field_new_analytic(&zero, NULL, 0, &field), "OceanNavAnalyticOptions", "analytic options size 0");
  OceanNavAnalyticOptions big = analytic;
  expect_refused(ocean_nav_field_new_analytic(LONG(big, OceanNavAnalyticOptions), NULL, 0, &field), "OceanNavAnalyticOptions",
                 "analytic options 8 bytes long");
  if (field != NULL) {
    fprintf(stderr, "FAIL: field made from a refused struct\n");
    ++failures;
  }
  expect_ok(ocean_nav_field_new_analytic(&analytic, NULL, 0, &field), "field");

  OceanNavFieldInfo info;
  info.struct_size = sizeof info - 8;
  expect_refused(ocean_nav_field_info(field, &info), "OceanNavFieldInfo", "field info 8 bytes short");
  info.struct_size = sizeof info;
  expect_ok(ocean_nav_field_info(field, &info), "field info");

  OceanNavGliderParams glider;
  expect_ok(ocean_nav_glider_params_default(&glider), "glider default");
  OceanNavState state = {1000.0, 1000.0, 0.0}, next;
  expect_refused(ocean_nav_glider_step(field, SHORT(glider), &state, 0.0, 0.0, 10.0, &next, NULL, NULL, NULL), "OceanNavGliderParams",
                 "glider params 8 bytes short");

  OceanNavMissionOptions mission;
  expect_ok(ocean_nav_mission_options_default(&mission), "mission default");
  size_t needed = 0;
  OceanNavRolloutSummary summary;
  expect_refused(ocean_nav_rollout(field, SHORT(mission), OCEAN_NAV_CONTROLLER_KIND_STRAIGHT, NULL, 0, &needed, &summary),
                 "OceanNavMissionOptions", "mission options 8 bytes short");

  OceanNavPlanOptions plan;
  expect_ok(ocean_nav_plan_options_default(&plan), "plan default");
  OceanNavPlanner *planner = NULL;
  expect_refused(ocean_nav_planner_new(field, SHORT(plan), &planner), "OceanNavPlanOptions", "plan options 8 bytes short");
  OceanNavPlanSummary plan_summary;
  OceanNavState start = {500.0, 500.0, 0.0};
  expect_refused(ocean_nav_plan(field, &start, 0.0, 4000.0, 4000.0, SHORT(plan), NULL, 0, &needed, &plan_summary), "OceanNavPlanOptions",
                 "ocean_nav_plan options 8 bytes short");

  OceanNavMinTravelTimeOptions reach;
  expect_ok(ocean_nav_min_travel_time_options_default(&reach), "min travel time default");
  double t_star = 0.0;
  expect_refused(ocean_nav_min_travel_time(field, 500.0, 500.0, 0.0, 4000.0, 4000.0, 1.0, SHORT(reach), &t_star, NULL, 0, &needed, NULL),
                 "OceanNavMinTravelTimeOptions", "min travel time options 8 bytes short");
  OceanNavMinTravelTimeInfo reach_info;
  reach_info.struct_size = 4;
  expect_refused(ocean_nav_min_travel_time(field, 500.0, 500.0, 0.0, 4000.0, 4000.0, 1.0, &reach, &t_star, NULL, 0, &needed, &reach_info),
                 "OceanNavMinTravelTimeInfo", "min travel time info size 4");

  OceanNavNetcdfOptions netcdf;
  expect_ok(ocean_nav_netcdf_options_default(&netcdf), "netcdf default");
  OceanNavField *loaded = NULL;
  expect_refused(ocean_nav_field_load_netcdf("/nonexistent.nc", SHORT(netcdf), &loaded), "OceanNavNetcdfOptions",
                 "netcdf options 8 bytes short");

  OceanNavPolicyOptions policy_options;
  expect_ok(ocean_nav_policy_options_default(&policy_options), "policy options default");
  OceanNavPolicy *policy = NULL;
  expect_refused(ocean_nav_policy_load("/nonexistent.onnx", SHORT(policy_options), &policy), "OceanNavPolicyOptions",
                 "policy options 8 bytes short");
  OceanNavAgentOptions agent_options;
  expect_ok(ocean_nav_agent_options_default(&agent_options), "agent options default");

  /* Every versioned struct's size as the library knows it is this header's sizeof. */
  struct {
    const char *name;
    size_t size;
  } sizes[] = {
      {"OceanNavAnalyticOptions", sizeof(OceanNavAnalyticOptions)}, {"OceanNavFieldInfo", sizeof(OceanNavFieldInfo)},
      {"OceanNavGliderParams", sizeof(OceanNavGliderParams)},       {"OceanNavMissionOptions", sizeof(OceanNavMissionOptions)},
      {"OceanNavPlanOptions", sizeof(OceanNavPlanOptions)},         {"OceanNavNetcdfOptions", sizeof(OceanNavNetcdfOptions)},
      {"OceanNavPolicyOptions", sizeof(OceanNavPolicyOptions)},     {"OceanNavPolicyInfo", sizeof(OceanNavPolicyInfo)},
      {"OceanNavAgentOptions", sizeof(OceanNavAgentOptions)},       {"OceanNavMinTravelTimeOptions", sizeof(OceanNavMinTravelTimeOptions)},
      {"OceanNavMinTravelTimeInfo", sizeof(OceanNavMinTravelTimeInfo)},
  };
  for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; ++i) {
    uint32_t size = 0;
    expect_ok(ocean_nav_struct_size(sizes[i].name, &size), sizes[i].name);
    if (size != sizes[i].size) {
      fprintf(stderr, "FAIL: %s is %u bytes in the library, %zu in the header\n", sizes[i].name, size, sizes[i].size);
      ++failures;
    }
  }
  uint32_t size = 0;
  if (ocean_nav_struct_size("OceanNavNothing", &size) != OCEAN_NAV_STATUS_INVALID_ARGUMENT) {
    fprintf(stderr, "FAIL: unknown struct name accepted\n");
    ++failures;
  }

  ocean_nav_field_free(field);
  munmap(guarded, 2 * page);
  printf("%d failures\n", failures);
  return failures == 0 ? 0 : 1;
}
