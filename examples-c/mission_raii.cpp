// The C API from C++: RAII owners for the handles, exceptions for error statuses, and one const
// field flown through from several threads at once (fields may be shared between threads).
//
// Build against an installed library (see examples-c/Makefile and examples-c/CMakeLists.txt):
//   c++ -std=c++17 mission_raii.cpp $(pkg-config --cflags --libs ocean_nav) -pthread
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
