/* Flies a glider across the paper's vortex pattern closed-loop with the learned policy: at each
 * 20 s step the agent answers "which way now?" (ocean_nav_agent_act) and the glider moves
 * (ocean_nav_glider_step), until the goal is reached, the vehicle grounds or leaves the domain,
 * or the time limit passes. Prints the outcome.
 *
 * Usage: policy_mission [model.onnx]   (default: models/policy.onnx)
 * ONNX Runtime is found through ORT_DYLIB_PATH or the system's library path
 * (scripts/env.sh exports ORT_DYLIB_PATH). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "ocean_nav.h"

static int check(OceanNavStatus status, const char *what) {
  if (status == OCEAN_NAV_STATUS_OK) return 0;
  char message[1024];
  size_t needed = 0;
  ocean_nav_last_error(message, sizeof message, &needed);
  fprintf(stderr, "%s failed: %s (%s)\n", what, ocean_nav_status_str(status), message);
  return 1;
}

int main(int argc, char **argv) {
  const char *model = argc > 1 ? argv[1] : "models/policy.onnx";
  OceanNavPolicy *policy = NULL;
  if (check(ocean_nav_policy_load(model, NULL, &policy), "policy_load")) return 1;

  OceanNavPolicyInfo info;
  info.struct_size = sizeof info;
  double turn_rates[64];
  size_t k = 0;
  if (check(ocean_nav_policy_info(policy, &info, turn_rates, 64, &k), "policy_info")) return 1;
  printf("policy %s: %u x %u patch, %u observations, %u actions from %.4f to %.4f rad/s, dt %.0f s, speed %.2f m/s\n", model,
         (unsigned)info.patch_size, (unsigned)info.patch_size, (unsigned)info.history_length, (unsigned)info.num_actions,
         turn_rates[0], turn_rates[k - 1], info.dt_s, info.speed_mps);

  OceanNavAnalyticOptions options;
  if (check(ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_VORTEX, &options), "options")) return 1;
  OceanNavField *field = NULL;
  if (check(ocean_nav_field_new_analytic(&options, NULL, 0, &field), "field")) return 1;

  OceanNavGliderParams glider;
  if (check(ocean_nav_glider_params_default(&glider), "glider")) return 1;
  glider.speed_mps = info.speed_mps;
  glider.max_turn_rate_radps = info.max_turn_rate_radps;

  OceanNavAgent *agent = NULL;
  if (check(ocean_nav_agent_new(policy, NULL, &agent), "agent_new")) return 1;
  /* The agent holds the model: the policy handle may go now. */
  ocean_nav_policy_free(policy);

  const double goal_x = 4200.0, goal_y = 4000.0, goal_radius = 100.0, dt = info.dt_s;
  OceanNavState state = {800.0, 900.0, 0.0};
  double t = 0.0, distance = hypot(goal_x - state.x_m, goal_y - state.y_m), closest = distance;
  const char *outcome = "timed out";
  int steps = 0;
  double *probabilities = malloc(info.num_actions * sizeof *probabilities);
  if (probabilities == NULL) return 1;
  for (; steps < 300 && distance > goal_radius; ++steps) {
    double turn_rate = 0.0;
    if (check(ocean_nav_agent_act(agent, field, &state, goal_x, goal_y, t, &turn_rate, probabilities, info.num_actions), "agent_act"))
      return 1;
    OceanNavState next;
    int32_t medium = OCEAN_NAV_MEDIUM_WATER;
    if (check(ocean_nav_glider_step(field, &glider, &state, turn_rate, t, dt, &next, NULL, NULL, &medium), "glider_step")) return 1;
    state = next;
    t += dt;
    distance = hypot(goal_x - state.x_m, goal_y - state.y_m);
    if (distance < closest) closest = distance;
    if (medium == OCEAN_NAV_MEDIUM_LAND) { outcome = "grounded"; ++steps; break; }
    if (medium != OCEAN_NAV_MEDIUM_WATER) { outcome = "left the domain"; ++steps; break; }
  }
  if (distance <= goal_radius) outcome = "reached";
  printf("policy mission: %s after %d steps (%.0f s); end (%.0f, %.0f), %.0f m from the goal, closest %.0f m\n", outcome, steps, t,
         state.x_m, state.y_m, distance, closest);

  free(probabilities);
  ocean_nav_agent_free(agent);
  ocean_nav_field_free(field);
  return 0;
}
