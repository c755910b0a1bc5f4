/* Loads a real ROMS forecast (NOAA WCOFS, Oregon shelf) into a field, prints its extent, time
 * span and a few sampled currents, and turns positions between lon/lat and the local plane.
 *
 * Usage: load_roms [file.nc]   (default ../shared/data/ocean/WCOFS_subset.nc, from the project root) */
#include <stdio.h>
#include <time.h>

#include "ocean_nav.h"

static int check(OceanNavStatus status, const char *what) {
  if (status == OCEAN_NAV_STATUS_OK) return 0;
  char message[1024];
  size_t needed = 0;
  ocean_nav_last_error(message, sizeof message, &needed);
  fprintf(stderr, "%s failed: %s (%s)\n", what, ocean_nav_status_str(status), message);
  return 1;
}

static void print_utc(const char *label, double unix_s) {
  time_t t = (time_t)unix_s;
  char text[64];
  strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", gmtime(&t));
  printf("%s%s\n", label, text);
}

static const char *medium_name(int32_t medium) {
  switch (medium) {
    case OCEAN_NAV_MEDIUM_WATER: return "water";
    case OCEAN_NAV_MEDIUM_LAND: return "land";
    case OCEAN_NAV_MEDIUM_OUTSIDE_DOMAIN: return "outside the domain";
    default: return "outside the time span";
  }
}

int main(int argc, char **argv) {
  const char *path = argc > 1 ? argv[1] : "../shared/data/ocean/WCOFS_subset.nc";

  OceanNavNetcdfOptions options;
  if (check(ocean_nav_netcdf_options_default(&options), "options")) return 1;
  OceanNavField *field = NULL;
  if (check(ocean_nav_field_load_netcdf(path, &options, &field), "load")) return 1;

  OceanNavFieldInfo info;
  info.struct_size = sizeof info;
  if (check(ocean_nav_field_info(field, &info), "info")) return 1;
  printf("loaded %s\n", path);
  printf("extent: x %.0f .. %.0f m, y %.0f .. %.0f m, cells %.0f m (%llu x %llu nodes)\n", info.x_min_m, info.x_max_m,
         info.y_min_m, info.y_max_m, info.cell_size_m, (unsigned long long)info.nx, (unsigned long long)info.ny);
  printf("        lat %.3f .. %.3f, lon %.3f .. %.3f; plane origin at (%.4f N, %.4f E)\n", info.lat_min_deg,
         info.lat_max_deg, info.lon_min_deg, info.lon_max_deg, info.reference_lat_deg, info.reference_lon_deg);
  printf("time: %llu steps over %.0f s\n", (unsigned long long)info.time_steps, info.t_max_s - info.t_min_s);
  print_utc("      first ", info.start_unix_s);
  print_utc("      last  ", info.start_unix_s + info.t_max_s);

  /* A few places on the Oregon shelf, one ashore in the Coast Range, one off the rotated grid. */
  const double places[5][2] = {{-124.60, 44.60}, {-124.90, 45.20}, {-125.30, 44.00}, {-124.30, 45.80}, {-123.70, 44.30}};
  for (int k = 0; k < 5; ++k) {
    double x = 0.0, y = 0.0;
    if (check(ocean_nav_field_lonlat_to_xy(field, places[k][0], places[k][1], &x, &y), "lonlat_to_xy")) return 1;
    for (int step = 0; step < 2; ++step) {
      double t = step * 0.5 * info.t_max_s;
      OceanNavCurrentSample s;
      if (check(ocean_nav_field_sample(field, x, y, t, &s), "sample")) return 1;
      printf("(%.2f E, %.2f N) = (%8.0f m, %8.0f m) at t = %5.0f s: ", places[k][0], places[k][1], x, y, t);
      if (s.medium == OCEAN_NAV_MEDIUM_WATER) {
        printf("u %+.3f m/s, v %+.3f m/s, du/dx %+.2e 1/s\n", s.u_mps, s.v_mps, s.du_dx_per_s);
      } else {
        printf("%s\n", medium_name(s.medium));
      }
    }
  }

  /* Back from the plane to a waypoint. */
  double lon = 0.0, lat = 0.0;
  if (check(ocean_nav_field_xy_to_lonlat(field, 10000.0, -20000.0, &lon, &lat), "xy_to_lonlat")) return 1;
  printf("waypoint (10000 m, -20000 m) is at (%.5f E, %.5f N)\n", lon, lat);

  /* Errors come back as a status and a message naming the file. */
  OceanNavField *missing = NULL;
  OceanNavStatus status = ocean_nav_field_load_netcdf("no/such/file.nc", NULL, &missing);
  char message[512];
  size_t needed = 0;
  ocean_nav_last_error(message, sizeof message, &needed);
  printf("loading a missing file -> %s: %s\n", ocean_nav_status_str(status), message);

  ocean_nav_field_free(field);
  return 0;
}
