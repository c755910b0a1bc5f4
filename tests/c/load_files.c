/* Loads every file named on the command line with ocean_nav_field_load_netcdf, each in its own
 * child process with a 60 s alarm, and prints one verdict per file: ok (any status but PANIC /
 * INTERNAL, with a message when not OK), CRASH, HANG, or PANIC-OR-INTERNAL. Exits 1 when any
 * file misbehaved. */
#define _DEFAULT_SOURCE
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "ocean_nav.h"

static int load(const char *path) {
  OceanNavField *field = NULL;
  OceanNavStatus status = ocean_nav_field_load_netcdf(path, NULL, &field);
  if (status == OCEAN_NAV_STATUS_OK) {
    OceanNavFieldInfo info;
    info.struct_size = sizeof info;
    OceanNavCurrentSample sample;
    if (ocean_nav_field_info(field, &info) == OCEAN_NAV_STATUS_OK) {
      ocean_nav_field_sample(field, 0.5 * (info.x_min_m + info.x_max_m), 0.5 * (info.y_min_m + info.y_max_m), info.t_min_s, &sample);
    }
    ocean_nav_field_free(field);
    return 0;
  }
  char message[512] = {0};
  size_t needed = 0;
  ocean_nav_last_error(message, sizeof message, &needed);
  return needed > 1 ? (int)status : 100 + (int)status;
}

int main(int argc, char **argv) {
  int bad = 0, refused = 0, loaded = 0;
  for (int i = 1; i < argc; ++i) {
    fflush(stdout);
    pid_t child = fork();
    if (child == 0) {
      alarm(60);
      _exit(load(argv[i]));
    }
    int status = 0;
    waitpid(child, &status, 0);
    const char *verdict = "ok";
    int code = -1;
    if (WIFSIGNALED(status)) {
      verdict = WTERMSIG(status) == SIGALRM ? "HANG" : "CRASH";
    } else {
      code = WEXITSTATUS(status);
      if (code >= 100) verdict = "NO-MESSAGE";
      else if (code == OCEAN_NAV_STATUS_PANIC || code == OCEAN_NAV_STATUS_INTERNAL) verdict = "PANIC-OR-INTERNAL";
      if (code == 0) ++loaded;
      else ++refused;
    }
    if (strcmp(verdict, "ok") != 0) ++bad;
    printf("%-18s %s -> %d\n", verdict, argv[i], code);
  }
  printf("%d files, %d loaded, %d refused, %d bad\n", argc - 1, loaded, refused, bad);
  return bad == 0 ? 0 : 1;
}
