// The C API from C++: RAII owners for the handles (field, planner), exceptions for error
// statuses, one const field flown through from several threads at once (fields may be shared
// between threads), and a receding-horizon iLQR loop as legacy glider software would run it.
//
// Build against an installed library (see examples-c/Makefile and examples-c/CMakeLists.txt):
//   c++ -std=c++17 mission_raii.cpp $(pkg-config --cflags --libs ocean_nav) -pthread
#include <cmath>
#include <cstdio>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ocean_nav.h"

namespace ocean_nav {

// An error status from the library, with the message of the call that failed.
class Error : public std::runtime_error {
 public:
  Error(OceanNavStatus status, const std::string &what) : std::runtime_error(what), status_(status) {}
  OceanNavStatus status() const noexcept { return status_; }

 private:
  OceanNavStatus status_;
};

// The calling thread's last error message.
inline std::string last_error() {
  size_t needed = 0;
  ocean_nav_last_error(nullptr, 0, &needed);
  std::string message(needed, '\0');
  if (needed == 0 || ocean_nav_last_error(&message[0], message.size(), &needed) != OCEAN_NAV_STATUS_OK) return {};
  message.resize(needed - 1);  // drop the NUL
  return message;
}

// Throws ocean_nav::Error unless `status` is OCEAN_NAV_STATUS_OK.
inline void check(OceanNavStatus status) {
  if (status != OCEAN_NAV_STATUS_OK) throw Error(status, std::string(ocean_nav_status_str(status)) + ": " + last_error());
}

// Owns an OceanNavField; movable, not copyable, released exactly once.
class Field {
 public:
  static Field analytic(const OceanNavAnalyticOptions &options, const std::vector<OceanNavObstacle> &obstacles = {}) {
    OceanNavField *raw = nullptr;
    check(ocean_nav_field_new_analytic(&options, obstacles.empty() ? nullptr : obstacles.data(), obstacles.size(), &raw));
    return Field(raw);
  }

  OceanNavCurrentSample sample(double x_m, double y_m, double t_s) const {
    OceanNavCurrentSample out;
    check(ocean_nav_field_sample(get(), x_m, y_m, t_s, &out));
    return out;
  }

  const OceanNavField *get() const noexcept { return handle_.get(); }

 private:
  struct Free {
    void operator()(OceanNavField *field) const noexcept { ocean_nav_field_free(field); }
  };
  explicit Field(OceanNavField *raw) : handle_(raw) {}
  std::unique_ptr<OceanNavField, Free> handle_;
};

// Owns an OceanNavPlanner (iLQR, warm-started re-planning); one thread at a time.
class Planner {
 public:
  Planner(const Field &field, const OceanNavPlanOptions &options) {
    OceanNavPlanner *raw = nullptr;
    check(ocean_nav_planner_new(field.get(), &options, &raw));
    handle_.reset(raw);
  }

  // The turn rate to command now for the measured state (receding-horizon control).
  double next_control(const OceanNavState &state, double t_s, double goal_x_m, double goal_y_m) {
    double turn_rate_radps = 0.0;
    check(ocean_nav_planner_next_control(handle_.get(), &state, t_s, goal_x_m, goal_y_m, &turn_rate_radps));
    return turn_rate_radps;
  }

  OceanNavMpcStats stats() const {
    OceanNavMpcStats out;
    check(ocean_nav_planner_mpc_stats(handle_.get(), &out));
    return out;
  }

 private:
  struct Free {
    void operator()(OceanNavPlanner *planner) const noexcept { ocean_nav_planner_free(planner); }
  };
  std::unique_ptr<OceanNavPlanner, Free> handle_;
};

// A rollout's track and summary.
struct Rollout {
  std::vector<OceanNavTrajectoryPoint> track;
  OceanNavRolloutSummary summary;
};

// Flies a built-in controller, sizing the track buffer from the library's answer.
inline Rollout rollout(const Field &field, const OceanNavMissionOptions &mission, int32_t controller) {
  Rollout result;
  size_t needed = 0;
  OceanNavStatus status = ocean_nav_rollout(field.get(), &mission, controller, nullptr, 0, &needed, &result.summary);
  if (status != OCEAN_NAV_STATUS_BUFFER_TOO_SMALL) check(status);
  result.track.resize(needed);
  check(ocean_nav_rollout(field.get(), &mission, controller, result.track.data(), result.track.size(), &needed, &result.summary));
  return result;
}

}  // namespace ocean_nav

int main() {
  try {
    std::printf("ocean-nav %s from C++\n", ocean_nav_version());
    OceanNavAnalyticOptions options;
    ocean_nav::check(ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_MEANDER, &options));
    OceanNavObstacle reef{};
    reef.shape = OCEAN_NAV_OBSTACLE_SHAPE_RECTANGLE;
    reef.min_x_m = 2300.0;
    reef.min_y_m = 300.0;
    reef.max_x_m = 2700.0;
    reef.max_y_m = 900.0;
    const ocean_nav::Field field = ocean_nav::Field::analytic(options, {reef});

    OceanNavMissionOptions mission;
    ocean_nav::check(ocean_nav_mission_options_default(&mission));
    mission.start_x_m = 600.0;
    mission.start_y_m = 2500.0;
    mission.goal_x_m = 4400.0;
    mission.goal_y_m = 2500.0;

    // The field is const and shared: both controllers fly through it concurrently.
    auto straight = std::async(std::launch::async, [&] { return ocean_nav::rollout(field, mission, OCEAN_NAV_CONTROLLER_KIND_STRAIGHT); });
    auto compensating = std::async(std::launch::async, [&] { return ocean_nav::rollout(field, mission, OCEAN_NAV_CONTROLLER_KIND_COMPENSATING); });
    const char *names[2] = {"straight", "compensating"};
    ocean_nav::Rollout results[2] = {straight.get(), compensating.get()};
    for (int i = 0; i < 2; ++i) {
      const OceanNavRolloutSummary &s = results[i].summary;
      std::printf("%-12s outcome %d  time %7.1f s  steps %4llu  path %7.1f m  closest %6.1f m\n", names[i], static_cast<int>(s.outcome),
                  s.time_cost_s, static_cast<unsigned long long>(s.steps), s.path_length_m, s.min_distance_m);
      if (results[i].track.size() != s.steps + 1) throw std::logic_error("track length differs from steps + 1");
    }

    // The legacy-glider loop: measure, ask the planner for the next turn rate, step, repeat.
    OceanNavPlanOptions plan_options;
    ocean_nav::check(ocean_nav_plan_options_default(&plan_options));
    plan_options.horizon_steps = 150;
    ocean_nav::Planner planner(field, plan_options);
    OceanNavGliderParams glider;
    ocean_nav::check(ocean_nav_glider_params_default(&glider));
    OceanNavState state{mission.start_x_m, mission.start_y_m, 0.0};
    double t_s = 0.0;
    int32_t medium = OCEAN_NAV_MEDIUM_WATER;
    auto distance = [&] { return std::hypot(state.x_m - mission.goal_x_m, state.y_m - mission.goal_y_m); };
    while (distance() > plan_options.goal_radius_m && t_s < mission.time_limit_s && medium == OCEAN_NAV_MEDIUM_WATER) {
      const double u = planner.next_control(state, t_s, mission.goal_x_m, mission.goal_y_m);
      OceanNavState next;
      ocean_nav::check(ocean_nav_glider_step(field.get(), &glider, &state, u, t_s, plan_options.dt_s, &next, nullptr, nullptr, &medium));
      state = next;
      t_s += plan_options.dt_s;
    }
    const OceanNavMpcStats stats = planner.stats();
    std::printf("ilqr-mpc     %s after %.0f s, %.1f m from the goal (%llu solves, %llu iterations)\n",
                distance() <= plan_options.goal_radius_m ? "reached" : "missed", t_s, distance(),
                static_cast<unsigned long long>(stats.solves), static_cast<unsigned long long>(stats.iterations));
    if (distance() > plan_options.goal_radius_m) return 1;

    // A start on the reef comes back as an exception carrying the status.
    mission.start_x_m = 2500.0;
    mission.start_y_m = 600.0;
    try {
      ocean_nav::rollout(field, mission, OCEAN_NAV_CONTROLLER_KIND_STRAIGHT);
      std::fprintf(stderr, "a start on the reef was accepted\n");
      return 1;
    } catch (const ocean_nav::Error &e) {
      std::printf("start on the reef -> status %d: %s\n", static_cast<int>(e.status()), e.what());
      if (e.status() != OCEAN_NAV_STATUS_ON_LAND) return 1;
    }
    return 0;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
