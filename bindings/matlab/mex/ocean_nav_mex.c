/*
 * ocean_nav_mex: the one MEX gateway between MATLAB (or GNU Octave) and libocean_nav's C ABI.
 *
 *   out = ocean_nav_mex('command', args...)
 *
 * The first argument names a command of the table `COMMANDS` at the end of this file; each
 * command is a small function that converts MATLAB values to the C call's arguments and the
 * results back. The `+ocean_nav` package calls it; users call the package.
 *
 * Build (ocean_nav.build_mex does this for both):
 *   GNU Octave: mkoctfile --mex -I<include> ocean_nav_mex.c -L<lib> -locean_nav -Wl,-rpath,<lib>
 *   MATLAB:     mex -I<include> ocean_nav_mex.c -L<lib> -locean_nav LDFLAGS='$LDFLAGS -Wl,-rpath,<lib>'
 *
 * Conventions
 *  - Handles (fields, planners, policies, agents) are uint64 scalars. The gateway keeps a
 *    registry of the handles it made with their kind, so a stale, freed or wrong-kind handle is
 *    an 'ocean_nav:INVALID_ARGUMENT' error instead of a crash; freeing twice is harmless.
 *    While any handle lives the MEX file is locked in memory (mexLock), and whatever is still
 *    alive when MATLAB unloads it is freed (mexAtExit).
 *  - C option structs are built from the library's `_default()` initialiser, then the fields of
 *    the MATLAB struct passed in are copied over by name through the descriptor tables below
 *    (an unknown name is an error). Fields the library adds (a size/version field first) keep
 *    their default value, so the gateway does not depend on the struct's layout beyond the
 *    fields it names.
 *  - Info (output) structs that start with struct_size (OceanNavFieldInfo, OceanNavPolicyInfo,
 *    OceanNavMinTravelTimeInfo) get struct_size = sizeof before the call, as the header asks;
 *    'struct_size' compares the gateway's compiled sizes with the library's.
 *  - C result structs come back as MATLAB structs with the C field names; arrays of structs
 *    (waypoints, trajectories, paths) as one struct of column vectors.
 *  - A failing call raises an error with identifier 'ocean_nav:<STATUS>' (e.g.
 *    'ocean_nav:ON_LAND') and the library's own message (ocean_nav_last_error).
 *
 * Adding a C call: write `static void cmd_NAME(int nlhs, mxArray *plhs[], int nrhs, const
 * mxArray *prhs[])` with the helpers below (arg_*, handle_arg, options_arg, struct_to_mx,
 * array_to_mx, check) and append one line `{"NAME", cmd_NAME, MIN_ARGS, MAX_ARGS, MAX_OUTPUTS}` to COMMANDS.
 */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mex.h"
#include "ocean_nav.h"

#include "ocean_nav_mex_support.h"
#include "ocean_nav_mex_structs.h"

/* ---------------------------------------------------------------------------------------- */
/* Commands                                                                                  */

#define CMD(name) static void cmd_##name(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[])
#define UNUSED_ARGS (void)nlhs, (void)plhs, (void)nrhs, (void)prhs

CMD(version) {
    UNUSED_ARGS;
    plhs[0] = mxCreateString(ocean_nav_version());
}

CMD(status_str) {
    UNUSED_ARGS;
    plhs[0] = mxCreateString(ocean_nav_status_str(arg_int32(prhs[0], 1)));
}

CMD(status_names) {
    mxArray *out = mxCreateCellMatrix(1, STATUS_COUNT);
    int k;
    UNUSED_ARGS;
    for (k = 0; k < STATUS_COUNT; k++) {
        mxSetCell(out, k, mxCreateString(STATUS_NAMES[k]));
    }
    plhs[0] = out;
}

CMD(last_error) {
    char message[2048];
    size_t needed = 0;
    UNUSED_ARGS;
    message[0] = '\0';
    (void)ocean_nav_last_error(message, sizeof message, &needed);
    plhs[0] = mxCreateString(message);
}

CMD(live_handles) {
    UNUSED_ARGS;
    plhs[0] = mxCreateDoubleScalar((double)registry_len);
}

/* describe(): the descriptor tables, as struct('OceanNavX', {field names}) (for the tests). */
CMD(describe) {
    mxArray *out = mxCreateStructMatrix(1, 1, 0, NULL);
    size_t k, j;
    UNUSED_ARGS;
    for (k = 0; k < sizeof DESCRIPTORS / sizeof DESCRIPTORS[0]; k++) {
        const StructDesc *d = DESCRIPTORS[k];
        mxArray *names = mxCreateCellMatrix(1, d->count);
        for (j = 0; j < d->count; j++) {
            mxSetCell(names, j, mxCreateString(d->fields[j].name));
        }
        mxAddField(out, d->c_name);
        mxSetField(out, 0, d->c_name, names);
    }
    plhs[0] = out;
}

CMD(analytic_options_default) {
    OceanNavAnalyticOptions o;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_analytic_options_default(arg_int32(prhs[0], 1), &o), "ocean_nav_analytic_options_default");
    plhs[0] = struct_to_mx(&o, &ANALYTIC_OPTIONS);
}

/* field_new_analytic(options, obstacles): OBSTACLES is a struct array (or []). */
CMD(field_new_analytic) {
    OceanNavAnalyticOptions o;
    OceanNavObstacle *obstacles = NULL;
    size_t count = 0, k;
    OceanNavField *field = NULL;
    int32_t kind;
    UNUSED_ARGS;
    if (!mxIsStruct(prhs[0]) || mxGetField(prhs[0], 0, "kind") == NULL) {
        fail("argument 1 must be analytic options (ocean_nav.analytic_options)");
    }
    kind = arg_int32(mxGetField(prhs[0], 0, "kind"), 1);
    memset(&o, 0, sizeof o);
    check(ocean_nav_analytic_options_default(kind, &o), "ocean_nav_analytic_options_default");
    options_arg(&o, &ANALYTIC_OPTIONS, prhs[0], 1);
    if (nrhs > 1 && !mxIsEmpty(prhs[1])) {
        if (!mxIsStruct(prhs[1])) {
            fail("argument 2 must be a struct array of obstacles (ocean_nav.obstacle)");
        }
        count = mxGetNumberOfElements(prhs[1]);
        obstacles = (OceanNavObstacle *)mxCalloc(count, sizeof *obstacles);
        for (k = 0; k < count; k++) {
            struct_from_mx(&obstacles[k], &OBSTACLE, prhs[1], k, "obstacle");
        }
    }
    check(ocean_nav_field_new_analytic(&o, obstacles, count, &field), "ocean_nav_field_new_analytic");
    plhs[0] = handle_to_mx(field, KIND_FIELD);
}

CMD(field_free) {
    UNUSED_ARGS;
    free_handle(prhs[0], KIND_FIELD);
}

/* Expands up to three arguments to one element count (scalars broadcast); returns it. */
static size_t common_count(const mxArray *const *args, int n) {
    size_t count = 1;
    int k;
    for (k = 0; k < n; k++) {
        size_t m = mxGetNumberOfElements(args[k]);
        if (m != 1) {
            if (count != 1 && m != count) {
                fail("arguments must be scalars or arrays of one size");
            }
            count = m;
        }
    }
    return count;
}

static double at(const double *v, size_t len, size_t k) {
    return len == 1 ? v[0] : v[k];
}

/* field_sample(field, x_m, y_m, t_s) -> struct of medium, u_mps, v_mps, du_dx_per_s, ...
 * (arrays of the broadcast size). */
CMD(field_sample) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    size_t nx, ny, nt, count, k;
    double *x = arg_doubles(prhs[1], 0, 2, &nx);
    double *y = arg_doubles(prhs[2], 0, 3, &ny);
    double *t = arg_doubles(prhs[3], 0, 4, &nt);
    OceanNavCurrentSample *samples;
    UNUSED_ARGS;
    count = common_count(prhs + 1, 3);
    samples = (OceanNavCurrentSample *)mxCalloc(count ? count : 1, sizeof *samples);
    for (k = 0; k < count; k++) {
        check(ocean_nav_field_sample(field, at(x, nx, k), at(y, ny, k), at(t, nt, k), &samples[k]), "ocean_nav_field_sample");
    }
    plhs[0] = array_to_mx(samples, count, &CURRENT_SAMPLE);
}

CMD(netcdf_options_default) {
    OceanNavNetcdfOptions o;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_netcdf_options_default(&o), "ocean_nav_netcdf_options_default");
    plhs[0] = struct_to_mx(&o, &NETCDF_OPTIONS);
}

CMD(field_load_netcdf) {
    char *path = arg_string(prhs[0], 1);
    OceanNavNetcdfOptions o;
    OceanNavField *field = NULL;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_netcdf_options_default(&o), "ocean_nav_netcdf_options_default");
    if (nrhs > 1) {
        options_arg(&o, &NETCDF_OPTIONS, prhs[1], 2);
    }
    check(ocean_nav_field_load_netcdf(path, &o, &field), "ocean_nav_field_load_netcdf");
    plhs[0] = handle_to_mx(field, KIND_FIELD);
}

CMD(field_info) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    OceanNavFieldInfo info;
    UNUSED_ARGS;
    memset(&info, 0, sizeof info);
    info.struct_size = (uint32_t)sizeof info; /* info structs: the caller sets the size */
    check(ocean_nav_field_info(field, &info), "ocean_nav_field_info");
    plhs[0] = struct_to_mx(&info, &FIELD_INFO);
}

/* field_lonlat_to_xy(field, lon_deg, lat_deg) -> [x_m, y_m] (arrays of the broadcast size) and
 * field_xy_to_lonlat(field, x_m, y_m) -> [lon_deg, lat_deg]. */
typedef OceanNavStatus (*PointMap)(const OceanNavField *, double, double, double *, double *);

static void map_points(int nlhs, mxArray *plhs[], const mxArray *prhs[], PointMap map, const char *name) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    size_t na, nb, count, k;
    double *a = arg_doubles(prhs[1], 0, 2, &na);
    double *b = arg_doubles(prhs[2], 0, 3, &nb);
    double *out_a, *out_b;
    const mxArray *shape = na >= nb ? prhs[1] : prhs[2];
    count = common_count(prhs + 1, 2);
    plhs[0] = mxCreateDoubleMatrix(mxGetM(shape), mxGetN(shape), mxREAL);
    plhs[1] = mxCreateDoubleMatrix(mxGetM(shape), mxGetN(shape), mxREAL);
    out_a = mxGetPr(plhs[0]);
    out_b = mxGetPr(plhs[1]);
    for (k = 0; k < count; k++) {
        check(map(field, at(a, na, k), at(b, nb, k), &out_a[k], &out_b[k]), name);
    }
    (void)nlhs;
}

CMD(field_lonlat_to_xy) {
    UNUSED_ARGS;
    map_points(nlhs, plhs, prhs, ocean_nav_field_lonlat_to_xy, "ocean_nav_field_lonlat_to_xy");
}

CMD(field_xy_to_lonlat) {
    UNUSED_ARGS;
    map_points(nlhs, plhs, prhs, ocean_nav_field_xy_to_lonlat, "ocean_nav_field_xy_to_lonlat");
}

CMD(glider_params_default) {
    OceanNavGliderParams p;
    UNUSED_ARGS;
    memset(&p, 0, sizeof p);
    check(ocean_nav_glider_params_default(&p), "ocean_nav_glider_params_default");
    plhs[0] = struct_to_mx(&p, &GLIDER_PARAMS);
}

/* glider_step(field, params, state, turn_rate, t_s, dt_s) -> [next (1x3), A (3x3), B (3x1), medium] */
CMD(glider_step) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    OceanNavGliderParams params;
    OceanNavState state = arg_state(prhs[2], 3), next;
    double a[9], b[3];
    int32_t medium = -1;
    double *out;
    int i, j;
    UNUSED_ARGS;
    memset(&params, 0, sizeof params);
    check(ocean_nav_glider_params_default(&params), "ocean_nav_glider_params_default");
    options_arg(&params, &GLIDER_PARAMS, prhs[1], 2);
    check(ocean_nav_glider_step(field, &params, &state, arg_double(prhs[3], 4), arg_double(prhs[4], 5), arg_double(prhs[5], 6), &next, a, b,
              &medium),
          "ocean_nav_glider_step");
    plhs[0] = mxCreateDoubleMatrix(1, 3, mxREAL);
    out = mxGetPr(plhs[0]);
    out[0] = next.x_m;
    out[1] = next.y_m;
    out[2] = next.heading_rad;
    plhs[1] = mxCreateDoubleMatrix(3, 3, mxREAL);
    out = mxGetPr(plhs[1]);
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            out[i + 3 * j] = a[3 * i + j]; /* the library writes row-major */
        }
    }
    plhs[2] = double_column(b, 3);
    plhs[3] = mxCreateDoubleScalar((double)medium);
}

CMD(mission_options_default) {
    OceanNavMissionOptions m;
    UNUSED_ARGS;
    memset(&m, 0, sizeof m);
    check(ocean_nav_mission_options_default(&m), "ocean_nav_mission_options_default");
    plhs[0] = struct_to_mx(&m, &MISSION_OPTIONS);
}

/* rollout(field, mission, controller_code) -> [track, summary] */
CMD(rollout) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    OceanNavMissionOptions m;
    OceanNavRolloutSummary summary;
    OceanNavTrajectoryPoint *points;
    int32_t controller = arg_int32(prhs[2], 3);
    size_t capacity, needed = 0;
    int32_t status;
    double steps;
    UNUSED_ARGS;
    memset(&m, 0, sizeof m);
    memset(&summary, 0, sizeof summary);
    check(ocean_nav_mission_options_default(&m), "ocean_nav_mission_options_default");
    options_arg(&m, &MISSION_OPTIONS, prhs[1], 2);
    /* One point per step plus the final state; the library reports the size if it needs more. */
    steps = (m.dt_s > 0 && isfinite(m.time_limit_s / m.dt_s)) ? floor(m.time_limit_s / m.dt_s) + 2 : 2;
    capacity = steps < 1e7 ? (size_t)steps : (size_t)1e7;
    points = (OceanNavTrajectoryPoint *)mxCalloc(capacity, sizeof *points);
    status = ocean_nav_rollout(field, &m, controller, points, capacity, &needed, &summary);
    if (status == OCEAN_NAV_STATUS_BUFFER_TOO_SMALL) {
        capacity = needed;
        points = (OceanNavTrajectoryPoint *)mxRealloc(points, capacity * sizeof *points);
        status = ocean_nav_rollout(field, &m, controller, points, capacity, &needed, &summary);
    }
    check(status, "ocean_nav_rollout");
    plhs[0] = array_to_mx(points, needed, &TRAJECTORY_POINT);
    plhs[1] = struct_to_mx(&summary, &ROLLOUT_SUMMARY);
}

CMD(plan_options_default) {
    OceanNavPlanOptions o;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_plan_options_default(&o), "ocean_nav_plan_options_default");
    plhs[0] = struct_to_mx(&o, &PLAN_OPTIONS);
}

/* Plans that do not reach the goal (NOT_CONVERGED, UNREACHABLE) are results, not errors. */
static int plan_result(int32_t status) {
    return status == OCEAN_NAV_STATUS_OK || status == OCEAN_NAV_STATUS_NOT_CONVERGED || status == OCEAN_NAV_STATUS_UNREACHABLE;
}

/* plan(field, start [x y heading], start_time_s, goal [x y], options) -> [waypoints, summary, status] */
CMD(plan) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    OceanNavState start = arg_state(prhs[1], 2);
    double t0 = arg_double(prhs[2], 3), gx, gy;
    OceanNavPlanOptions o;
    OceanNavPlanSummary summary;
    OceanNavWaypoint *points;
    size_t capacity, needed = 0;
    int32_t status;
    UNUSED_ARGS;
    arg_xy(prhs[3], 4, &gx, &gy);
    memset(&o, 0, sizeof o);
    memset(&summary, 0, sizeof summary);
    check(ocean_nav_plan_options_default(&o), "ocean_nav_plan_options_default");
    if (nrhs > 4) {
        options_arg(&o, &PLAN_OPTIONS, prhs[4], 5);
    }
    capacity = (size_t)o.horizon_steps + 1;
    points = (OceanNavWaypoint *)mxCalloc(capacity, sizeof *points);
    status = ocean_nav_plan(field, &start, t0, gx, gy, &o, points, capacity, &needed, &summary);
    if (status == OCEAN_NAV_STATUS_BUFFER_TOO_SMALL) {
        capacity = needed;
        points = (OceanNavWaypoint *)mxRealloc(points, capacity * sizeof *points);
        status = ocean_nav_plan(field, &start, t0, gx, gy, &o, points, capacity, &needed, &summary);
    }
    if (!plan_result(status)) {
        check(status, "ocean_nav_plan");
    }
    plhs[0] = array_to_mx(points, needed, &WAYPOINT);
    plhs[1] = struct_to_mx(&summary, &PLAN_SUMMARY);
    plhs[2] = mxCreateDoubleScalar((double)status);
}

CMD(planner_new) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    OceanNavPlanOptions o;
    OceanNavPlanner *planner = NULL;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_plan_options_default(&o), "ocean_nav_plan_options_default");
    if (nrhs > 1) {
        options_arg(&o, &PLAN_OPTIONS, prhs[1], 2);
    }
    check(ocean_nav_planner_new(field, &o, &planner), "ocean_nav_planner_new");
    plhs[0] = handle_to_mx(planner, KIND_PLANNER);
}

/* planner_solve(planner, start, start_time_s, goal) -> [summary, status] */
CMD(planner_solve) {
    OceanNavPlanner *planner = (OceanNavPlanner *)handle_arg(prhs[0], KIND_PLANNER, 1);
    OceanNavState start = arg_state(prhs[1], 2);
    double t0 = arg_double(prhs[2], 3), gx, gy;
    OceanNavPlanSummary summary;
    int32_t status;
    UNUSED_ARGS;
    arg_xy(prhs[3], 4, &gx, &gy);
    memset(&summary, 0, sizeof summary);
    status = ocean_nav_planner_solve(planner, &start, t0, gx, gy, &summary);
    if (!plan_result(status)) {
        check(status, "ocean_nav_planner_solve");
    }
    plhs[0] = struct_to_mx(&summary, &PLAN_SUMMARY);
    plhs[1] = mxCreateDoubleScalar((double)status);
}

CMD(planner_waypoints) {
    const OceanNavPlanner *planner = (const OceanNavPlanner *)handle_arg(prhs[0], KIND_PLANNER, 1);
    size_t needed = 0;
    int32_t status = ocean_nav_planner_waypoints(planner, NULL, 0, &needed);
    OceanNavWaypoint *points;
    UNUSED_ARGS;
    if (status != OCEAN_NAV_STATUS_BUFFER_TOO_SMALL) {
        check(status, "ocean_nav_planner_waypoints");
    }
    points = (OceanNavWaypoint *)mxCalloc(needed ? needed : 1, sizeof *points);
    if (needed > 0) {
        check(ocean_nav_planner_waypoints(planner, points, needed, &needed), "ocean_nav_planner_waypoints");
    }
    plhs[0] = array_to_mx(points, needed, &WAYPOINT);
}

/* planner_next_control(planner, state, t_s, goal) -> turn rate (rad/s) */
CMD(planner_next_control) {
    OceanNavPlanner *planner = (OceanNavPlanner *)handle_arg(prhs[0], KIND_PLANNER, 1);
    OceanNavState state = arg_state(prhs[1], 2);
    double t = arg_double(prhs[2], 3), gx, gy, u = 0;
    UNUSED_ARGS;
    arg_xy(prhs[3], 4, &gx, &gy);
    check(ocean_nav_planner_next_control(planner, &state, t, gx, gy, &u), "ocean_nav_planner_next_control");
    plhs[0] = mxCreateDoubleScalar(u);
}

CMD(planner_mpc_stats) {
    const OceanNavPlanner *planner = (const OceanNavPlanner *)handle_arg(prhs[0], KIND_PLANNER, 1);
    OceanNavMpcStats stats;
    UNUSED_ARGS;
    memset(&stats, 0, sizeof stats);
    check(ocean_nav_planner_mpc_stats(planner, &stats), "ocean_nav_planner_mpc_stats");
    plhs[0] = struct_to_mx(&stats, &MPC_STATS);
}

CMD(planner_reset) {
    UNUSED_ARGS;
    check(ocean_nav_planner_reset((OceanNavPlanner *)handle_arg(prhs[0], KIND_PLANNER, 1)), "ocean_nav_planner_reset");
}

CMD(planner_free) {
    UNUSED_ARGS;
    free_handle(prhs[0], KIND_PLANNER);
}

CMD(policy_options_default) {
    OceanNavPolicyOptions o;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_policy_options_default(&o), "ocean_nav_policy_options_default");
    plhs[0] = struct_to_mx(&o, &POLICY_OPTIONS);
}

CMD(policy_load) {
    char *path = arg_string(prhs[0], 1);
    OceanNavPolicyOptions o;
    OceanNavPolicy *policy = NULL;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_policy_options_default(&o), "ocean_nav_policy_options_default");
    if (nrhs > 1) {
        options_arg(&o, &POLICY_OPTIONS, prhs[1], 2);
    }
    check(ocean_nav_policy_load(path, &o, &policy), "ocean_nav_policy_load");
    plhs[0] = handle_to_mx(policy, KIND_POLICY);
}

/* The policy's info and its K turn rates (mxMalloc'd); returns K. */
static size_t policy_info_of(const OceanNavPolicy *policy, OceanNavPolicyInfo *info, double **rates) {
    size_t needed = 0;
    int32_t status;
    memset(info, 0, sizeof *info);
    info->struct_size = (uint32_t)sizeof *info;
    status = ocean_nav_policy_info(policy, info, NULL, 0, &needed);
    if (status != OCEAN_NAV_STATUS_BUFFER_TOO_SMALL) {
        check(status, "ocean_nav_policy_info");
    }
    *rates = (double *)mxCalloc(needed ? needed : 1, sizeof **rates);
    check(ocean_nav_policy_info(policy, info, *rates, needed, &needed), "ocean_nav_policy_info");
    return needed;
}

/* policy_info(policy) -> [info, turn_rates_radps (K x 1)] */
CMD(policy_info) {
    const OceanNavPolicy *policy = (const OceanNavPolicy *)handle_arg(prhs[0], KIND_POLICY, 1);
    OceanNavPolicyInfo info;
    double *rates = NULL;
    size_t k;
    UNUSED_ARGS;
    k = policy_info_of(policy, &info, &rates);
    plhs[0] = struct_to_mx(&info, &POLICY_INFO);
    plhs[1] = double_column(rates, k);
}

/* policy_observe(policy, field, state, speed_mps, goal, t_s) -> [patch (single, C order
 * channel-row-column as a flat row), vehicle (single row)] */
CMD(policy_observe) {
    const OceanNavPolicy *policy = (const OceanNavPolicy *)handle_arg(prhs[0], KIND_POLICY, 1);
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[1], KIND_FIELD, 2);
    OceanNavState state = arg_state(prhs[2], 3);
    double speed = arg_double(prhs[3], 4), gx, gy, t = arg_double(prhs[5], 6);
    OceanNavPolicyInfo info;
    double *rates = NULL;
    size_t patch_len, vehicle_len;
    UNUSED_ARGS;
    arg_xy(prhs[4], 5, &gx, &gy);
    (void)policy_info_of(policy, &info, &rates);
    patch_len = 3 * (size_t)info.patch_size * (size_t)info.patch_size;
    vehicle_len = info.vehicle_features;
    plhs[0] = mxCreateNumericMatrix(1, patch_len, mxSINGLE_CLASS, mxREAL);
    plhs[1] = mxCreateNumericMatrix(1, vehicle_len, mxSINGLE_CLASS, mxREAL);
    check(ocean_nav_policy_observe(policy, field, &state, speed, gx, gy, t, (float *)mxGetData(plhs[0]), patch_len,
              (float *)mxGetData(plhs[1]), vehicle_len),
          "ocean_nav_policy_observe");
}

CMD(policy_free) {
    UNUSED_ARGS;
    free_handle(prhs[0], KIND_POLICY);
}

CMD(agent_options_default) {
    OceanNavAgentOptions o;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_agent_options_default(&o), "ocean_nav_agent_options_default");
    plhs[0] = struct_to_mx(&o, &AGENT_OPTIONS);
}

CMD(agent_new) {
    const OceanNavPolicy *policy = (const OceanNavPolicy *)handle_arg(prhs[0], KIND_POLICY, 1);
    OceanNavAgentOptions o;
    OceanNavAgent *agent = NULL;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_agent_options_default(&o), "ocean_nav_agent_options_default");
    if (nrhs > 1) {
        options_arg(&o, &AGENT_OPTIONS, prhs[1], 2);
    }
    check(ocean_nav_agent_new(policy, &o, &agent), "ocean_nav_agent_new");
    plhs[0] = handle_to_mx(agent, KIND_AGENT);
}

CMD(agent_reset) {
    UNUSED_ARGS;
    check(ocean_nav_agent_reset((OceanNavAgent *)handle_arg(prhs[0], KIND_AGENT, 1)), "ocean_nav_agent_reset");
}

/* agent_act(agent, field, state, goal, t_s, num_actions) -> [turn_rate, probabilities (1 x K)] */
CMD(agent_act) {
    OceanNavAgent *agent = (OceanNavAgent *)handle_arg(prhs[0], KIND_AGENT, 1);
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[1], KIND_FIELD, 2);
    OceanNavState state = arg_state(prhs[2], 3);
    double gx, gy, t = arg_double(prhs[4], 5), u = 0;
    int32_t k = arg_int32(prhs[5], 6);
    UNUSED_ARGS;
    arg_xy(prhs[3], 4, &gx, &gy);
    if (k < 1 || k > 65536) {
        fail("argument 6 (the number of actions) must be in 1..65536");
    }
    plhs[1] = mxCreateDoubleMatrix(1, (size_t)k, mxREAL);
    check(ocean_nav_agent_act(agent, field, &state, gx, gy, t, &u, mxGetPr(plhs[1]), (size_t)k), "ocean_nav_agent_act");
    plhs[0] = mxCreateDoubleScalar(u);
}

/* agent_act_batch(agent, field, states (N x 3), goals (N x 2), t_s, num_actions)
 * -> [turn_rates (N x 1), probabilities (N x K)] */
CMD(agent_act_batch) {
    OceanNavAgent *agent = (OceanNavAgent *)handle_arg(prhs[0], KIND_AGENT, 1);
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[1], KIND_FIELD, 2);
    size_t n = mxGetM(prhs[2]), i, j, len;
    double *s = arg_doubles(prhs[2], 0, 3, &len);
    double *g = arg_doubles(prhs[3], 2 * n, 4, NULL);
    double t = arg_double(prhs[4], 5);
    int32_t k = arg_int32(prhs[5], 6);
    OceanNavState *states;
    double *goals, *u, *p, *out;
    UNUSED_ARGS;
    if (mxGetN(prhs[2]) != 3 || len != 3 * n || mxGetM(prhs[3]) != n) {
        fail("states must be N x 3 and goals N x 2");
    }
    if (k < 1 || k > 65536) {
        fail("argument 6 (the number of actions) must be in 1..65536");
    }
    states = (OceanNavState *)mxCalloc(n ? n : 1, sizeof *states);
    goals = (double *)mxCalloc(2 * n + 1, sizeof *goals);
    for (i = 0; i < n; i++) {
        states[i].x_m = s[i];
        states[i].y_m = s[i + n];
        states[i].heading_rad = s[i + 2 * n];
        goals[2 * i] = g[i];
        goals[2 * i + 1] = g[i + n];
    }
    u = (double *)mxCalloc(n ? n : 1, sizeof *u);
    p = (double *)mxCalloc(n * (size_t)k + 1, sizeof *p);
    check(ocean_nav_agent_act_batch(agent, field, states, goals, n, t, u, p, n * (size_t)k), "ocean_nav_agent_act_batch");
    plhs[0] = double_column(u, n);
    plhs[1] = mxCreateDoubleMatrix(n, (size_t)k, mxREAL);
    out = mxGetPr(plhs[1]);
    for (i = 0; i < n; i++) {
        for (j = 0; j < (size_t)k; j++) {
            out[i + n * j] = p[i * (size_t)k + j]; /* the library writes row-major */
        }
    }
}

CMD(agent_free) {
    UNUSED_ARGS;
    free_handle(prhs[0], KIND_AGENT);
}

CMD(min_travel_time_options_default) {
    OceanNavMinTravelTimeOptions o;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_min_travel_time_options_default(&o), "ocean_nav_min_travel_time_options_default");
    plhs[0] = struct_to_mx(&o, &MIN_TRAVEL_TIME_OPTIONS);
}

/* min_travel_time(field, start [x y], start_time_s, goal [x y], speed_mps, options)
 * -> [t_star_s, path, info] */
CMD(min_travel_time) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    double sx, sy, gx, gy, t0 = arg_double(prhs[2], 3), speed = arg_double(prhs[4], 5), t_star = 0;
    OceanNavMinTravelTimeOptions o;
    OceanNavMinTravelTimeInfo info;
    OceanNavPathPoint *path;
    size_t capacity = 1024, needed = 0;
    int32_t status;
    UNUSED_ARGS;
    arg_xy(prhs[1], 2, &sx, &sy);
    arg_xy(prhs[3], 4, &gx, &gy);
    memset(&o, 0, sizeof o);
    memset(&info, 0, sizeof info);
    info.struct_size = (uint32_t)sizeof info;
    check(ocean_nav_min_travel_time_options_default(&o), "ocean_nav_min_travel_time_options_default");
    if (nrhs > 5) {
        options_arg(&o, &MIN_TRAVEL_TIME_OPTIONS, prhs[5], 6);
    }
    path = (OceanNavPathPoint *)mxCalloc(capacity, sizeof *path);
    status = ocean_nav_min_travel_time(field, sx, sy, t0, gx, gy, speed, &o, &t_star, path, capacity, &needed, &info);
    if (status == OCEAN_NAV_STATUS_BUFFER_TOO_SMALL) {
        capacity = needed;
        path = (OceanNavPathPoint *)mxRealloc(path, capacity * sizeof *path);
        status = ocean_nav_min_travel_time(field, sx, sy, t0, gx, gy, speed, &o, &t_star, path, capacity, &needed, &info);
    }
    check(status, "ocean_nav_min_travel_time");
    plhs[0] = mxCreateDoubleScalar(t_star);
    plhs[1] = array_to_mx(path, needed, &PATH_POINT);
    plhs[2] = struct_to_mx(&info, &MIN_TRAVEL_TIME_INFO);
}

CMD(export_options_default) {
    OceanNavExportOptions o;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_export_options_default(&o), "ocean_nav_export_options_default");
    plhs[0] = struct_to_mx(&o, &EXPORT_OPTIONS);
}

static OceanNavExportOptions export_options_arg(const mxArray *a, int position) {
    OceanNavExportOptions o;
    memset(&o, 0, sizeof o);
    check(ocean_nav_export_options_default(&o), "ocean_nav_export_options_default");
    options_arg(&o, &EXPORT_OPTIONS, a, position);
    return o;
}

/* Text of an export through the size protocol: ask for the size, then fill. */
typedef OceanNavStatus (*ExportText)(const void *context, char *buf, size_t capacity, size_t *needed);

static mxArray *export_text(ExportText run, const void *context, const char *name) {
    size_t needed = 0;
    char *buf;
    int32_t status = run(context, NULL, 0, &needed);
    if (status != OCEAN_NAV_STATUS_BUFFER_TOO_SMALL) {
        check(status, name);
    }
    buf = (char *)mxCalloc(needed ? needed : 1, 1);
    check(run(context, buf, needed, &needed), name);
    return mxCreateString(buf);
}

typedef struct {
    const OceanNavField *field;
    const void *points;
    size_t count;
    OceanNavExportOptions options;
} ExportCall;

static OceanNavStatus run_export_waypoints(const void *c, char *buf, size_t capacity, size_t *needed) {
    const ExportCall *e = (const ExportCall *)c;
    return ocean_nav_export_waypoints((const OceanNavWaypoint *)e->points, e->count, &e->options, buf, capacity, needed);
}

static OceanNavStatus run_export_trajectory(const void *c, char *buf, size_t capacity, size_t *needed) {
    const ExportCall *e = (const ExportCall *)c;
    return ocean_nav_export_trajectory(e->field, (const OceanNavTrajectoryPoint *)e->points, e->count, &e->options, buf, capacity, needed);
}

/* export_waypoints(waypoints, options) -> text; waypoints as ocean_nav.plan returns them. */
CMD(export_waypoints) {
    ExportCall e;
    UNUSED_ARGS;
    e.field = NULL;
    e.points = columns_to_array(prhs[0], &WAYPOINT, &e.count, "waypoints");
    e.options = export_options_arg(prhs[1], 2);
    plhs[0] = export_text(run_export_waypoints, &e, "ocean_nav_export_waypoints");
}

/* export_waypoints_file(waypoints, options, path) */
CMD(export_waypoints_file) {
    size_t count = 0;
    const OceanNavWaypoint *points = (const OceanNavWaypoint *)columns_to_array(prhs[0], &WAYPOINT, &count, "waypoints");
    OceanNavExportOptions o = export_options_arg(prhs[1], 2);
    char *path = arg_string(prhs[2], 3);
    UNUSED_ARGS;
    check(ocean_nav_export_waypoints_file(points, count, &o, path), "ocean_nav_export_waypoints_file");
}

/* export_trajectory(field, track, options) -> text; track as ocean_nav.rollout returns it. */
CMD(export_trajectory) {
    ExportCall e;
    UNUSED_ARGS;
    e.field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    e.points = columns_to_array(prhs[1], &TRAJECTORY_POINT, &e.count, "track");
    e.options = export_options_arg(prhs[2], 3);
    plhs[0] = export_text(run_export_trajectory, &e, "ocean_nav_export_trajectory");
}

/* export_trajectory_file(field, track, options, path) */
CMD(export_trajectory_file) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    size_t count = 0;
    const OceanNavTrajectoryPoint *points =
        (const OceanNavTrajectoryPoint *)columns_to_array(prhs[1], &TRAJECTORY_POINT, &count, "track");
    OceanNavExportOptions o = export_options_arg(prhs[2], 3);
    char *path = arg_string(prhs[3], 4);
    UNUSED_ARGS;
    check(ocean_nav_export_trajectory_file(field, points, count, &o, path), "ocean_nav_export_trajectory_file");
}

/* ---------------------------------------------------------------------------------------- */
/* Batched calls, fields from arrays, forecasts, series, sizes and limits                    */

/* N values of argument A (a scalar broadcasts to all N), as doubles. */
static double *broadcast(const mxArray *a, size_t n, int position) {
    size_t len, k;
    double *v = arg_doubles(a, 0, position, &len);
    double *out;
    if (len == n) {
        return v;
    }
    if (len != 1) {
        fail("argument %d must be a scalar or have %u elements, not %u", position, (unsigned)n, (unsigned)len);
    }
    out = (double *)mxMalloc((n ? n : 1) * sizeof *out);
    for (k = 0; k < n; k++) {
        out[k] = v[0];
    }
    return out;
}

/* field_sample_batch(field, x_m, y_m, t_s) -> struct of column vectors (scalars broadcast),
 * through one ocean_nav_field_sample_batch call. */
CMD(field_sample_batch) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    size_t count = common_count(prhs + 1, 3);
    double *x = broadcast(prhs[1], count, 2), *y = broadcast(prhs[2], count, 3), *t = broadcast(prhs[3], count, 4);
    OceanNavCurrentSample *samples = (OceanNavCurrentSample *)mxCalloc(count ? count : 1, sizeof *samples);
    UNUSED_ARGS;
    check(ocean_nav_field_sample_batch(field, x, y, t, count, samples), "ocean_nav_field_sample_batch");
    plhs[0] = array_to_mx(samples, count, &CURRENT_SAMPLE);
}

/* field_lonlat_to_xy_batch(field, lon_deg, lat_deg) -> [x_m, y_m, point_status] and
 * field_xy_to_lonlat_batch(field, x_m, y_m) -> [lon_deg, lat_deg, point_status]: arrays of
 * the inputs' shape; points that cannot be converted are NaN with status OUTSIDE_DOMAIN (11),
 * not an error. */
typedef OceanNavStatus (*PointMapBatch)(const OceanNavField *, const double *, const double *, size_t, double *, double *, int32_t *);

static void map_points_batch(mxArray *plhs[], const mxArray *prhs[], PointMapBatch map, const char *name) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    size_t count = common_count(prhs + 1, 2), k;
    const mxArray *shape = mxGetNumberOfElements(prhs[1]) >= mxGetNumberOfElements(prhs[2]) ? prhs[1] : prhs[2];
    double *a = broadcast(prhs[1], count, 2), *b = broadcast(prhs[2], count, 3), *st;
    int32_t *point_status = (int32_t *)mxCalloc(count ? count : 1, sizeof *point_status);
    int32_t status;
    plhs[0] = mxCreateDoubleMatrix(mxGetM(shape), mxGetN(shape), mxREAL);
    plhs[1] = mxCreateDoubleMatrix(mxGetM(shape), mxGetN(shape), mxREAL);
    plhs[2] = mxCreateDoubleMatrix(mxGetM(shape), mxGetN(shape), mxREAL);
    status = map(field, a, b, count, mxGetPr(plhs[0]), mxGetPr(plhs[1]), point_status);
    if (status != OCEAN_NAV_STATUS_OUTSIDE_DOMAIN) {
        check(status, name);
    }
    st = mxGetPr(plhs[2]);
    for (k = 0; k < count; k++) {
        st[k] = (double)point_status[k];
    }
}

CMD(field_lonlat_to_xy_batch) {
    UNUSED_ARGS;
    map_points_batch(plhs, prhs, ocean_nav_field_lonlat_to_xy_batch, "ocean_nav_field_lonlat_to_xy_batch");
}

CMD(field_xy_to_lonlat_batch) {
    UNUSED_ARGS;
    map_points_batch(plhs, prhs, ocean_nav_field_xy_to_lonlat_batch, "ocean_nav_field_xy_to_lonlat_batch");
}

/* glider_step_batch(field, params, states (N x 3), turn_rates (N), t_s (N or scalar), dt_s)
 * -> [next (N x 3), A (3 x 3 x N), B (3 x N), medium (N x 1)] */
CMD(glider_step_batch) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    OceanNavGliderParams params;
    size_t n = mxGetM(prhs[2]), len, i, j, k;
    double *s = arg_doubles(prhs[2], 0, 3, &len);
    double *u, *t, *a, *b, *out;
    double dt = arg_double(prhs[5], 6);
    OceanNavState *states, *next;
    int32_t *medium;
    UNUSED_ARGS;
    if (mxGetN(prhs[2]) != 3 || len != 3 * n) {
        fail("argument 3 (the states) must be N x 3: x_m, y_m, heading_rad per row");
    }
    u = broadcast(prhs[3], n, 4);
    t = broadcast(prhs[4], n, 5);
    memset(&params, 0, sizeof params);
    check(ocean_nav_glider_params_default(&params), "ocean_nav_glider_params_default");
    options_arg(&params, &GLIDER_PARAMS, prhs[1], 2);
    states = (OceanNavState *)mxCalloc(n ? n : 1, sizeof *states);
    next = (OceanNavState *)mxCalloc(n ? n : 1, sizeof *next);
    a = (double *)mxCalloc(9 * n + 1, sizeof *a);
    b = (double *)mxCalloc(3 * n + 1, sizeof *b);
    medium = (int32_t *)mxCalloc(n ? n : 1, sizeof *medium);
    for (k = 0; k < n; k++) {
        states[k].x_m = s[k];
        states[k].y_m = s[k + n];
        states[k].heading_rad = s[k + 2 * n];
    }
    check(ocean_nav_glider_step_batch(field, &params, states, u, t, n, dt, next, a, b, medium), "ocean_nav_glider_step_batch");
    plhs[0] = mxCreateDoubleMatrix(n, 3, mxREAL);
    out = mxGetPr(plhs[0]);
    for (k = 0; k < n; k++) {
        out[k] = next[k].x_m;
        out[k + n] = next[k].y_m;
        out[k + 2 * n] = next[k].heading_rad;
    }
    {
        mwSize dims[3];
        dims[0] = 3;
        dims[1] = 3;
        dims[2] = (mwSize)n;
        plhs[1] = mxCreateNumericArray(3, dims, mxDOUBLE_CLASS, mxREAL);
    }
    out = mxGetPr(plhs[1]);
    for (k = 0; k < n; k++) {
        for (i = 0; i < 3; i++) {
            for (j = 0; j < 3; j++) {
                out[9 * k + i + 3 * j] = a[9 * k + 3 * i + j]; /* row-major per vehicle */
            }
        }
    }
    plhs[2] = mxCreateDoubleMatrix(3, n, mxREAL);
    if (n > 0) {
        memcpy(mxGetPr(plhs[2]), b, 3 * n * sizeof *b);
    }
    plhs[3] = mxCreateDoubleMatrix(n, 1, mxREAL);
    out = mxGetPr(plhs[3]);
    for (k = 0; k < n; k++) {
        out[k] = (double)medium[k];
    }
}

CMD(array_field_options_default) {
    OceanNavArrayFieldOptions o;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_array_field_options_default(&o), "ocean_nav_array_field_options_default");
    plhs[0] = struct_to_mx(&o, &ARRAY_FIELD_OPTIONS);
}

/* field_new_from_arrays(options, x, y, times_unix_s, u_mps, v_mps, water_mask): U and V hold
 * nx * ny * nt values with x fastest, then y, then time (MATLAB's u(i, j, k) of an
 * nx x ny x nt array, the order ncread returns a CF uo(time, lat, lon) in); WATER_MASK ([] for
 * none) nx * ny values, 0 for land. */
CMD(field_new_from_arrays) {
    OceanNavArrayFieldOptions o;
    size_t nx, ny, nt, nu, nv, nm = 0, k;
    double *x = arg_doubles(prhs[1], 0, 2, &nx);
    double *y = arg_doubles(prhs[2], 0, 3, &ny);
    double *t = arg_doubles(prhs[3], 0, 4, &nt);
    double *u = arg_doubles(prhs[4], 0, 5, &nu);
    double *v = arg_doubles(prhs[5], 0, 6, &nv);
    uint8_t *mask = NULL;
    OceanNavField *field = NULL;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_array_field_options_default(&o), "ocean_nav_array_field_options_default");
    options_arg(&o, &ARRAY_FIELD_OPTIONS, prhs[0], 1);
    if (nu != nv) {
        fail("u_mps and v_mps must have one size (%u and %u values)", (unsigned)nu, (unsigned)nv);
    }
    if (nrhs > 6 && !mxIsEmpty(prhs[6])) {
        double *m;
        if (mxIsLogical(prhs[6])) {
            const mxLogical *l = mxGetLogicals(prhs[6]);
            nm = mxGetNumberOfElements(prhs[6]);
            mask = (uint8_t *)mxCalloc(nm, 1);
            for (k = 0; k < nm; k++) {
                mask[k] = l[k] ? 1 : 0;
            }
        } else {
            m = arg_doubles(prhs[6], 0, 7, &nm);
            mask = (uint8_t *)mxCalloc(nm, 1);
            for (k = 0; k < nm; k++) {
                mask[k] = m[k] != 0 ? 1 : 0;
            }
        }
    }
    check(ocean_nav_field_new_from_arrays(&o, x, nx, y, ny, t, nt, u, v, nu, mask, nm, &field), "ocean_nav_field_new_from_arrays");
    plhs[0] = handle_to_mx(field, KIND_FIELD);
}

CMD(forecast_options_default) {
    OceanNavForecastOptions o;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_forecast_options_default(&o), "ocean_nav_forecast_options_default");
    plhs[0] = struct_to_mx(&o, &FORECAST_OPTIONS);
}

/* field_new_forecast(truth, options) -> a new field handle (it keeps the truth alive itself). */
CMD(field_new_forecast) {
    const OceanNavField *truth = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    OceanNavForecastOptions o;
    OceanNavField *field = NULL;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_forecast_options_default(&o), "ocean_nav_forecast_options_default");
    if (nrhs > 1) {
        options_arg(&o, &FORECAST_OPTIONS, prhs[1], 2);
    }
    check(ocean_nav_field_new_forecast(truth, &o, &field), "ocean_nav_field_new_forecast");
    plhs[0] = handle_to_mx(field, KIND_FIELD);
}

/* rollout_forecast(field, forecast or [], mission, controller_code) -> [track, summary]: the
 * controller decides on FORECAST while the glider flies FIELD. */
CMD(rollout_forecast) {
    const OceanNavField *field = (const OceanNavField *)handle_arg(prhs[0], KIND_FIELD, 1);
    const OceanNavField *forecast = mxIsEmpty(prhs[1]) ? NULL : (const OceanNavField *)handle_arg(prhs[1], KIND_FIELD, 2);
    OceanNavMissionOptions m;
    OceanNavRolloutSummary summary;
    OceanNavTrajectoryPoint *points;
    int32_t controller = arg_int32(prhs[3], 4);
    size_t capacity, needed = 0;
    int32_t status;
    double steps;
    UNUSED_ARGS;
    memset(&m, 0, sizeof m);
    memset(&summary, 0, sizeof summary);
    check(ocean_nav_mission_options_default(&m), "ocean_nav_mission_options_default");
    options_arg(&m, &MISSION_OPTIONS, prhs[2], 3);
    steps = (m.dt_s > 0 && isfinite(m.time_limit_s / m.dt_s)) ? floor(m.time_limit_s / m.dt_s) + 2 : 2;
    capacity = steps < 1e7 ? (size_t)steps : (size_t)1e7;
    points = (OceanNavTrajectoryPoint *)mxCalloc(capacity, sizeof *points);
    status = ocean_nav_rollout_forecast(field, forecast, &m, controller, points, capacity, &needed, &summary);
    if (status == OCEAN_NAV_STATUS_BUFFER_TOO_SMALL) {
        capacity = needed;
        points = (OceanNavTrajectoryPoint *)mxRealloc(points, capacity * sizeof *points);
        status = ocean_nav_rollout_forecast(field, forecast, &m, controller, points, capacity, &needed, &summary);
    }
    check(status, "ocean_nav_rollout_forecast");
    plhs[0] = array_to_mx(points, needed, &TRAJECTORY_POINT);
    plhs[1] = struct_to_mx(&summary, &ROLLOUT_SUMMARY);
}

/* field_load_netcdf_series(paths, options): PATHS one string, file names separated by
 * newlines (the package joins a cell array). */
CMD(field_load_netcdf_series) {
    char *paths = arg_string(prhs[0], 1);
    OceanNavNetcdfOptions o;
    OceanNavField *field = NULL;
    UNUSED_ARGS;
    memset(&o, 0, sizeof o);
    check(ocean_nav_netcdf_options_default(&o), "ocean_nav_netcdf_options_default");
    if (nrhs > 1) {
        options_arg(&o, &NETCDF_OPTIONS, prhs[1], 2);
    }
    check(ocean_nav_field_load_netcdf_series(paths, &o, &field), "ocean_nav_field_load_netcdf_series");
    plhs[0] = handle_to_mx(field, KIND_FIELD);
}

/* struct_size(type_name) -> [library's size, this gateway's sizeof (0 when it has no
 * descriptor of the struct)], both uint32: equal when the gateway was built against the
 * library's header. */
CMD(struct_size) {
    char *name = arg_string(prhs[0], 1);
    uint32_t size = 0, mine = 0;
    size_t k;
    UNUSED_ARGS;
    check(ocean_nav_struct_size(name, &size), "ocean_nav_struct_size");
    for (k = 0; k < sizeof DESCRIPTORS / sizeof DESCRIPTORS[0]; k++) {
        if (strcmp(DESCRIPTORS[k]->c_name, name) == 0) {
            mine = (uint32_t)DESCRIPTORS[k]->size;
        }
    }
    plhs[0] = mxCreateNumericMatrix(1, 1, mxUINT32_CLASS, mxREAL);
    *(uint32_t *)mxGetData(plhs[0]) = size;
    plhs[1] = mxCreateNumericMatrix(1, 1, mxUINT32_CLASS, mxREAL);
    *(uint32_t *)mxGetData(plhs[1]) = mine;
}

/* set_memory_limit(bytes): a uint64 scalar, or a double holding an integer. */
CMD(set_memory_limit) {
    uint64_t bytes;
    UNUSED_ARGS;
    if (mxIsUint64(prhs[0]) && mxGetNumberOfElements(prhs[0]) == 1) {
        bytes = *(const uint64_t *)mxGetData(prhs[0]);
    } else {
        double v = arg_double(prhs[0], 1);
        if (!(v >= 0 && v < 18446744073709551616.0 && v == floor(v))) {
            fail("argument 1 (bytes) must be a non-negative integer");
        }
        bytes = (uint64_t)v;
    }
    check(ocean_nav_set_memory_limit(bytes), "ocean_nav_set_memory_limit");
}

/* memory_limit() -> bytes (uint64) */
CMD(memory_limit) {
    uint64_t bytes = 0;
    UNUSED_ARGS;
    check(ocean_nav_memory_limit(&bytes), "ocean_nav_memory_limit");
    plhs[0] = mxCreateNumericMatrix(1, 1, mxUINT64_CLASS, mxREAL);
    *(uint64_t *)mxGetData(plhs[0]) = bytes;
}

/* ---------------------------------------------------------------------------------------- */
/* The command table                                                                         */

typedef void (*Command)(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]);

typedef struct {
    const char *name;
    Command run;
    int min_args; /* arguments after the command name */
    int max_args;
    int max_outputs;
} CommandEntry;

static const CommandEntry COMMANDS[] = {
    {"version", cmd_version, 0, 0, 1},
    {"status_str", cmd_status_str, 1, 1, 1},
    {"status_names", cmd_status_names, 0, 0, 1},
    {"last_error", cmd_last_error, 0, 0, 1},
    {"live_handles", cmd_live_handles, 0, 0, 1},
    {"describe", cmd_describe, 0, 0, 1},
    {"analytic_options_default", cmd_analytic_options_default, 1, 1, 1},
    {"field_new_analytic", cmd_field_new_analytic, 1, 2, 1},
    {"field_free", cmd_field_free, 1, 1, 0},
    {"field_sample", cmd_field_sample, 4, 4, 1},
    {"netcdf_options_default", cmd_netcdf_options_default, 0, 0, 1},
    {"field_load_netcdf", cmd_field_load_netcdf, 1, 2, 1},
    {"field_info", cmd_field_info, 1, 1, 1},
    {"field_lonlat_to_xy", cmd_field_lonlat_to_xy, 3, 3, 2},
    {"field_xy_to_lonlat", cmd_field_xy_to_lonlat, 3, 3, 2},
    {"glider_params_default", cmd_glider_params_default, 0, 0, 1},
    {"glider_step", cmd_glider_step, 6, 6, 4},
    {"mission_options_default", cmd_mission_options_default, 0, 0, 1},
    {"rollout", cmd_rollout, 3, 3, 2},
    {"plan_options_default", cmd_plan_options_default, 0, 0, 1},
    {"plan", cmd_plan, 4, 5, 3},
    {"planner_new", cmd_planner_new, 1, 2, 1},
    {"planner_solve", cmd_planner_solve, 4, 4, 2},
    {"planner_waypoints", cmd_planner_waypoints, 1, 1, 1},
    {"planner_next_control", cmd_planner_next_control, 4, 4, 1},
    {"planner_mpc_stats", cmd_planner_mpc_stats, 1, 1, 1},
    {"planner_reset", cmd_planner_reset, 1, 1, 0},
    {"planner_free", cmd_planner_free, 1, 1, 0},
    {"policy_options_default", cmd_policy_options_default, 0, 0, 1},
    {"policy_load", cmd_policy_load, 1, 2, 1},
    {"policy_info", cmd_policy_info, 1, 1, 2},
    {"policy_observe", cmd_policy_observe, 6, 6, 2},
    {"policy_free", cmd_policy_free, 1, 1, 0},
    {"agent_options_default", cmd_agent_options_default, 0, 0, 1},
    {"agent_new", cmd_agent_new, 1, 2, 1},
    {"agent_reset", cmd_agent_reset, 1, 1, 0},
    {"agent_act", cmd_agent_act, 6, 6, 2},
    {"agent_act_batch", cmd_agent_act_batch, 6, 6, 2},
    {"agent_free", cmd_agent_free, 1, 1, 0},
    {"min_travel_time_options_default", cmd_min_travel_time_options_default, 0, 0, 1},
    {"min_travel_time", cmd_min_travel_time, 5, 6, 3},
    {"export_options_default", cmd_export_options_default, 0, 0, 1},
    {"export_waypoints", cmd_export_waypoints, 2, 2, 1},
    {"export_waypoints_file", cmd_export_waypoints_file, 3, 3, 0},
    {"export_trajectory", cmd_export_trajectory, 3, 3, 1},
    {"export_trajectory_file", cmd_export_trajectory_file, 4, 4, 0},
    {"field_sample_batch", cmd_field_sample_batch, 4, 4, 1},
    {"field_lonlat_to_xy_batch", cmd_field_lonlat_to_xy_batch, 3, 3, 3},
    {"field_xy_to_lonlat_batch", cmd_field_xy_to_lonlat_batch, 3, 3, 3},
    {"glider_step_batch", cmd_glider_step_batch, 6, 6, 4},
    {"array_field_options_default", cmd_array_field_options_default, 0, 0, 1},
    {"field_new_from_arrays", cmd_field_new_from_arrays, 6, 7, 1},
    {"forecast_options_default", cmd_forecast_options_default, 0, 0, 1},
    {"field_new_forecast", cmd_field_new_forecast, 1, 2, 1},
    {"rollout_forecast", cmd_rollout_forecast, 4, 4, 2},
    {"field_load_netcdf_series", cmd_field_load_netcdf_series, 1, 2, 1},
    {"struct_size", cmd_struct_size, 1, 1, 2},
    {"set_memory_limit", cmd_set_memory_limit, 1, 1, 0},
    {"memory_limit", cmd_memory_limit, 0, 0, 1},
};

void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    static int registered = 0;
    char name[64];
    size_t k;
    if (!registered) {
        mexAtExit(release_all);
        registered = 1;
    }
    if (nrhs < 1 || !mxIsChar(prhs[0]) || mxGetString(prhs[0], name, sizeof name) != 0) {
        fail("usage: ocean_nav_mex('command', args...)");
    }
    for (k = 0; k < sizeof COMMANDS / sizeof COMMANDS[0]; k++) {
        const CommandEntry *c = &COMMANDS[k];
        if (strcmp(c->name, name) == 0) {
            /* Room for every output a command writes, whatever nlhs asks for. */
            mxArray *outputs[8] = {NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL};
            int i;
            if (nrhs - 1 < c->min_args || nrhs - 1 > c->max_args) {
                fail("%s takes %d to %d arguments, got %d", name, c->min_args, c->max_args, nrhs - 1);
            }
            if (nlhs > (c->max_outputs > 0 ? c->max_outputs : 1)) {
                fail("%s returns %d values, %d requested", name, c->max_outputs, nlhs);
            }
            c->run(nlhs, outputs, nrhs - 1, prhs + 1);
            for (i = 0; i < 8; i++) {
                if (i < (nlhs > 0 ? nlhs : 1)) {
                    plhs[i] = outputs[i];
                } else if (outputs[i] != NULL) {
                    mxDestroyArray(outputs[i]);
                }
            }
            return;
        }
    }
    fail("unknown command '%s'", name);
}
