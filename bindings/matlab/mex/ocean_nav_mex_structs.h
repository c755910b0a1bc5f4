/* Part of ocean_nav_mex.c (included once, by it): C struct descriptors and conversion. */

/* ---------------------------------------------------------------------------------------- */
/* Struct descriptors: C struct fields by name, offset and type                              */

typedef enum { T_F64, T_F32, T_I32, T_U32, T_I64, T_U64, T_CHARS, T_CSTR } FieldType;

typedef struct {
    const char *name;
    size_t offset;
    FieldType type;
    size_t size; /* bytes of the field (the capacity of T_CHARS) */
} FieldDesc;

typedef struct {
    const char *c_name;
    size_t size;
    const FieldDesc *fields;
    size_t count;
} StructDesc;

#define FIELD(S, name, type) {#name, offsetof(S, name), type, sizeof(((S *)0)->name)}
#define DESCRIBE(S, table) {#S, sizeof(S), table, sizeof(table) / sizeof(table[0])}

static const FieldDesc ANALYTIC_OPTIONS_FIELDS[] = {
    FIELD(OceanNavAnalyticOptions, kind, T_I32),
    FIELD(OceanNavAnalyticOptions, width_m, T_F64),
    FIELD(OceanNavAnalyticOptions, height_m, T_F64),
    FIELD(OceanNavAnalyticOptions, cell_size_m, T_F64),
    FIELD(OceanNavAnalyticOptions, peak_speed_mps, T_F64),
    FIELD(OceanNavAnalyticOptions, length_scale_m, T_F64),
    FIELD(OceanNavAnalyticOptions, period_s, T_F64),
    FIELD(OceanNavAnalyticOptions, direction_rad, T_F64),
    FIELD(OceanNavAnalyticOptions, perturbation, T_F64),
};
static const StructDesc ANALYTIC_OPTIONS = DESCRIBE(OceanNavAnalyticOptions, ANALYTIC_OPTIONS_FIELDS);

static const FieldDesc OBSTACLE_FIELDS[] = {
    FIELD(OceanNavObstacle, shape, T_I32),
    FIELD(OceanNavObstacle, center_x_m, T_F64),
    FIELD(OceanNavObstacle, center_y_m, T_F64),
    FIELD(OceanNavObstacle, radius_m, T_F64),
    FIELD(OceanNavObstacle, min_x_m, T_F64),
    FIELD(OceanNavObstacle, min_y_m, T_F64),
    FIELD(OceanNavObstacle, max_x_m, T_F64),
    FIELD(OceanNavObstacle, max_y_m, T_F64),
};
static const StructDesc OBSTACLE = DESCRIBE(OceanNavObstacle, OBSTACLE_FIELDS);

static const FieldDesc CURRENT_SAMPLE_FIELDS[] = {
    FIELD(OceanNavCurrentSample, medium, T_I32),
    FIELD(OceanNavCurrentSample, u_mps, T_F64),
    FIELD(OceanNavCurrentSample, v_mps, T_F64),
    FIELD(OceanNavCurrentSample, du_dx_per_s, T_F64),
    FIELD(OceanNavCurrentSample, du_dy_per_s, T_F64),
    FIELD(OceanNavCurrentSample, dv_dx_per_s, T_F64),
    FIELD(OceanNavCurrentSample, dv_dy_per_s, T_F64),
};
static const StructDesc CURRENT_SAMPLE = DESCRIBE(OceanNavCurrentSample, CURRENT_SAMPLE_FIELDS);

static const FieldDesc GLIDER_PARAMS_FIELDS[] = {
    FIELD(OceanNavGliderParams, speed_mps, T_F64),
    FIELD(OceanNavGliderParams, max_turn_rate_radps, T_F64),
    FIELD(OceanNavGliderParams, integrator, T_I32),
};
static const StructDesc GLIDER_PARAMS = DESCRIBE(OceanNavGliderParams, GLIDER_PARAMS_FIELDS);

static const FieldDesc STATE_FIELDS[] = {
    FIELD(OceanNavState, x_m, T_F64),
    FIELD(OceanNavState, y_m, T_F64),
    FIELD(OceanNavState, heading_rad, T_F64),
};
static const StructDesc STATE = DESCRIBE(OceanNavState, STATE_FIELDS);

static const FieldDesc MISSION_OPTIONS_FIELDS[] = {
    FIELD(OceanNavMissionOptions, start_x_m, T_F64),
    FIELD(OceanNavMissionOptions, start_y_m, T_F64),
    FIELD(OceanNavMissionOptions, start_heading_rad, T_F64),
    FIELD(OceanNavMissionOptions, start_time_s, T_F64),
    FIELD(OceanNavMissionOptions, goal_x_m, T_F64),
    FIELD(OceanNavMissionOptions, goal_y_m, T_F64),
    FIELD(OceanNavMissionOptions, goal_radius_m, T_F64),
    FIELD(OceanNavMissionOptions, speed_mps, T_F64),
    FIELD(OceanNavMissionOptions, max_turn_rate_radps, T_F64),
    FIELD(OceanNavMissionOptions, dt_s, T_F64),
    FIELD(OceanNavMissionOptions, time_limit_s, T_F64),
    FIELD(OceanNavMissionOptions, integrator, T_I32),
};
static const StructDesc MISSION_OPTIONS = DESCRIBE(OceanNavMissionOptions, MISSION_OPTIONS_FIELDS);

static const FieldDesc TRAJECTORY_POINT_FIELDS[] = {
    FIELD(OceanNavTrajectoryPoint, t_s, T_F64),
    FIELD(OceanNavTrajectoryPoint, x_m, T_F64),
    FIELD(OceanNavTrajectoryPoint, y_m, T_F64),
    FIELD(OceanNavTrajectoryPoint, heading_rad, T_F64),
    FIELD(OceanNavTrajectoryPoint, turn_rate_radps, T_F64),
    FIELD(OceanNavTrajectoryPoint, current_u_mps, T_F64),
    FIELD(OceanNavTrajectoryPoint, current_v_mps, T_F64),
};
static const StructDesc TRAJECTORY_POINT = DESCRIBE(OceanNavTrajectoryPoint, TRAJECTORY_POINT_FIELDS);

static const FieldDesc ROLLOUT_SUMMARY_FIELDS[] = {
    FIELD(OceanNavRolloutSummary, outcome, T_I32),
    FIELD(OceanNavRolloutSummary, time_cost_s, T_F64),
    FIELD(OceanNavRolloutSummary, step_cost, T_U64),
    FIELD(OceanNavRolloutSummary, steps, T_U64),
    FIELD(OceanNavRolloutSummary, path_length_m, T_F64),
    FIELD(OceanNavRolloutSummary, control_effort, T_F64),
    FIELD(OceanNavRolloutSummary, final_distance_m, T_F64),
    FIELD(OceanNavRolloutSummary, min_distance_m, T_F64),
};
static const StructDesc ROLLOUT_SUMMARY = DESCRIBE(OceanNavRolloutSummary, ROLLOUT_SUMMARY_FIELDS);

static const FieldDesc NETCDF_OPTIONS_FIELDS[] = {
    FIELD(OceanNavNetcdfOptions, convention, T_I32),
    FIELD(OceanNavNetcdfOptions, vertical, T_I32),
    FIELD(OceanNavNetcdfOptions, level, T_I32),
    FIELD(OceanNavNetcdfOptions, time_outside, T_I32),
    FIELD(OceanNavNetcdfOptions, t_start_unix_s, T_F64),
    FIELD(OceanNavNetcdfOptions, t_end_unix_s, T_F64),
    FIELD(OceanNavNetcdfOptions, south_deg, T_F64),
    FIELD(OceanNavNetcdfOptions, north_deg, T_F64),
    FIELD(OceanNavNetcdfOptions, west_deg, T_F64),
    FIELD(OceanNavNetcdfOptions, east_deg, T_F64),
    FIELD(OceanNavNetcdfOptions, cell_size_m, T_F64),
    FIELD(OceanNavNetcdfOptions, reference_lat_deg, T_F64),
    FIELD(OceanNavNetcdfOptions, reference_lon_deg, T_F64),
    FIELD(OceanNavNetcdfOptions, u_variable, T_CHARS),
    FIELD(OceanNavNetcdfOptions, v_variable, T_CHARS),
    FIELD(OceanNavNetcdfOptions, time_variable, T_CHARS),
    FIELD(OceanNavNetcdfOptions, lon_variable, T_CHARS),
    FIELD(OceanNavNetcdfOptions, lat_variable, T_CHARS),
    FIELD(OceanNavNetcdfOptions, time_reference_unix_s, T_F64),
    FIELD(OceanNavNetcdfOptions, grid_file, T_CHARS),
    FIELD(OceanNavNetcdfOptions, depth_m, T_F64),
    FIELD(OceanNavNetcdfOptions, depth_top_m, T_F64),
    FIELD(OceanNavNetcdfOptions, depth_bottom_m, T_F64),
    FIELD(OceanNavNetcdfOptions, band_coverage, T_I32),
};
static const StructDesc NETCDF_OPTIONS = DESCRIBE(OceanNavNetcdfOptions, NETCDF_OPTIONS_FIELDS);

static const FieldDesc FIELD_INFO_FIELDS[] = {
    FIELD(OceanNavFieldInfo, x_min_m, T_F64),
    FIELD(OceanNavFieldInfo, x_max_m, T_F64),
    FIELD(OceanNavFieldInfo, y_min_m, T_F64),
    FIELD(OceanNavFieldInfo, y_max_m, T_F64),
    FIELD(OceanNavFieldInfo, cell_size_m, T_F64),
    FIELD(OceanNavFieldInfo, t_min_s, T_F64),
    FIELD(OceanNavFieldInfo, t_max_s, T_F64),
    FIELD(OceanNavFieldInfo, start_unix_s, T_F64),
    FIELD(OceanNavFieldInfo, time_steps, T_U64),
    FIELD(OceanNavFieldInfo, nx, T_U64),
    FIELD(OceanNavFieldInfo, ny, T_U64),
    FIELD(OceanNavFieldInfo, is_geographic, T_I32),
    FIELD(OceanNavFieldInfo, reference_lat_deg, T_F64),
    FIELD(OceanNavFieldInfo, reference_lon_deg, T_F64),
    FIELD(OceanNavFieldInfo, times_are_relative, T_I32),
    FIELD(OceanNavFieldInfo, lat_min_deg, T_F64),
    FIELD(OceanNavFieldInfo, lat_max_deg, T_F64),
    FIELD(OceanNavFieldInfo, lon_min_deg, T_F64),
    FIELD(OceanNavFieldInfo, lon_max_deg, T_F64),
};
static const StructDesc FIELD_INFO = DESCRIBE(OceanNavFieldInfo, FIELD_INFO_FIELDS);

static const FieldDesc PLAN_OPTIONS_FIELDS[] = {
    FIELD(OceanNavPlanOptions, speed_mps, T_F64),
    FIELD(OceanNavPlanOptions, max_turn_rate_radps, T_F64),
    FIELD(OceanNavPlanOptions, dt_s, T_F64),
    FIELD(OceanNavPlanOptions, goal_radius_m, T_F64),
    FIELD(OceanNavPlanOptions, running_weight_x_per_m2, T_F64),
    FIELD(OceanNavPlanOptions, running_weight_y_per_m2, T_F64),
    FIELD(OceanNavPlanOptions, running_weight_heading_per_rad2, T_F64),
    FIELD(OceanNavPlanOptions, final_weight_x_per_m2, T_F64),
    FIELD(OceanNavPlanOptions, final_weight_y_per_m2, T_F64),
    FIELD(OceanNavPlanOptions, final_weight_heading_per_rad2, T_F64),
    FIELD(OceanNavPlanOptions, control_weight_s2_per_rad2, T_F64),
    FIELD(OceanNavPlanOptions, goal_heading_rad, T_F64),
    FIELD(OceanNavPlanOptions, domain_margin_m, T_F64),
    FIELD(OceanNavPlanOptions, domain_weight_relative, T_F64),
    FIELD(OceanNavPlanOptions, land_clearance_m, T_F64),
    FIELD(OceanNavPlanOptions, land_weight_relative, T_F64),
    FIELD(OceanNavPlanOptions, relative_cost_tolerance, T_F64),
    FIELD(OceanNavPlanOptions, step_tolerance, T_F64),
    FIELD(OceanNavPlanOptions, horizon_steps, T_U32),
    FIELD(OceanNavPlanOptions, max_iterations, T_U32),
    FIELD(OceanNavPlanOptions, integrator, T_I32),
    FIELD(OceanNavPlanOptions, running_cost, T_I32),
    FIELD(OceanNavPlanOptions, replan_every_steps, T_U32),
    FIELD(OceanNavPlanOptions, max_iterations_per_replan, T_U32),
    FIELD(OceanNavPlanOptions, feedback, T_I32),
    FIELD(OceanNavPlanOptions, initial_guess, T_I32),
};
static const StructDesc PLAN_OPTIONS = DESCRIBE(OceanNavPlanOptions, PLAN_OPTIONS_FIELDS);

static const FieldDesc WAYPOINT_FIELDS[] = {
    FIELD(OceanNavWaypoint, t_s, T_F64),
    FIELD(OceanNavWaypoint, unix_time_s, T_F64),
    FIELD(OceanNavWaypoint, x_m, T_F64),
    FIELD(OceanNavWaypoint, y_m, T_F64),
    FIELD(OceanNavWaypoint, heading_rad, T_F64),
    FIELD(OceanNavWaypoint, turn_rate_radps, T_F64),
    FIELD(OceanNavWaypoint, lat_deg, T_F64),
    FIELD(OceanNavWaypoint, lon_deg, T_F64),
    FIELD(OceanNavWaypoint, medium, T_I32),
};
static const StructDesc WAYPOINT = DESCRIBE(OceanNavWaypoint, WAYPOINT_FIELDS);

static const FieldDesc PLAN_SUMMARY_FIELDS[] = {
    FIELD(OceanNavPlanSummary, plan_status, T_I32),
    FIELD(OceanNavPlanSummary, stop_reason, T_I32),
    FIELD(OceanNavPlanSummary, iterations, T_U32),
    FIELD(OceanNavPlanSummary, horizon_steps, T_U32),
    FIELD(OceanNavPlanSummary, waypoint_count, T_U64),
    FIELD(OceanNavPlanSummary, arrival_index, T_I64),
    FIELD(OceanNavPlanSummary, first_infeasible_index, T_I64),
    FIELD(OceanNavPlanSummary, infeasible_count, T_U64),
    FIELD(OceanNavPlanSummary, initial_cost, T_F64),
    FIELD(OceanNavPlanSummary, cost, T_F64),
    FIELD(OceanNavPlanSummary, arrival_time_s, T_F64),
    FIELD(OceanNavPlanSummary, final_distance_m, T_F64),
};
static const StructDesc PLAN_SUMMARY = DESCRIBE(OceanNavPlanSummary, PLAN_SUMMARY_FIELDS);

static const FieldDesc MPC_STATS_FIELDS[] = {
    FIELD(OceanNavMpcStats, solves, T_U64),
    FIELD(OceanNavMpcStats, cold_solves, T_U64),
    FIELD(OceanNavMpcStats, iterations, T_U64),
    FIELD(OceanNavMpcStats, not_converged, T_U64),
    FIELD(OceanNavMpcStats, last_stop_reason, T_I32),
};
static const StructDesc MPC_STATS = DESCRIBE(OceanNavMpcStats, MPC_STATS_FIELDS);

static const FieldDesc POLICY_OPTIONS_FIELDS[] = {
    FIELD(OceanNavPolicyOptions, runtime_library_path, T_CSTR),
    FIELD(OceanNavPolicyOptions, intra_op_threads, T_I32),
    FIELD(OceanNavPolicyOptions, backend, T_I32),
};
static const StructDesc POLICY_OPTIONS = DESCRIBE(OceanNavPolicyOptions, POLICY_OPTIONS_FIELDS);

static const FieldDesc POLICY_INFO_FIELDS[] = {
    FIELD(OceanNavPolicyInfo, patch_size, T_U32),
    FIELD(OceanNavPolicyInfo, num_actions, T_U32),
    FIELD(OceanNavPolicyInfo, history_length, T_U32),
    FIELD(OceanNavPolicyInfo, vehicle_features, T_U32),
    FIELD(OceanNavPolicyInfo, dt_s, T_F64),
    FIELD(OceanNavPolicyInfo, speed_mps, T_F64),
    FIELD(OceanNavPolicyInfo, max_turn_rate_radps, T_F64),
    FIELD(OceanNavPolicyInfo, cell_size_m, T_F64),
};
static const StructDesc POLICY_INFO = DESCRIBE(OceanNavPolicyInfo, POLICY_INFO_FIELDS);

static const FieldDesc AGENT_OPTIONS_FIELDS[] = {
    FIELD(OceanNavAgentOptions, selection, T_I32),
    FIELD(OceanNavAgentOptions, vehicle_count, T_U32),
    FIELD(OceanNavAgentOptions, seed, T_U64),
    FIELD(OceanNavAgentOptions, speed_mps, T_F64),
};
static const StructDesc AGENT_OPTIONS = DESCRIBE(OceanNavAgentOptions, AGENT_OPTIONS_FIELDS);

static const FieldDesc MIN_TRAVEL_TIME_OPTIONS_FIELDS[] = {
    FIELD(OceanNavMinTravelTimeOptions, cell_size_m, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, horizon_s, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, goal_radius_m, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, cfl, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, field_sample_interval_s, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, path_interval_s, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, use_bounds, T_I32),
    FIELD(OceanNavMinTravelTimeOptions, time_order, T_I32),
    FIELD(OceanNavMinTravelTimeOptions, bounds_x_min_m, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, bounds_x_max_m, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, bounds_y_min_m, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, bounds_y_max_m, T_F64),
    FIELD(OceanNavMinTravelTimeOptions, target_relative_accuracy, T_F64),
};
static const StructDesc MIN_TRAVEL_TIME_OPTIONS = DESCRIBE(OceanNavMinTravelTimeOptions, MIN_TRAVEL_TIME_OPTIONS_FIELDS);

static const FieldDesc PATH_POINT_FIELDS[] = {
    FIELD(OceanNavPathPoint, t_s, T_F64),
    FIELD(OceanNavPathPoint, x_m, T_F64),
    FIELD(OceanNavPathPoint, y_m, T_F64),
    FIELD(OceanNavPathPoint, heading_rad, T_F64),
};
static const StructDesc PATH_POINT = DESCRIBE(OceanNavPathPoint, PATH_POINT_FIELDS);

static const FieldDesc MIN_TRAVEL_TIME_INFO_FIELDS[] = {
    FIELD(OceanNavMinTravelTimeInfo, arrival_time_s, T_F64),
    FIELD(OceanNavMinTravelTimeInfo, contact_x_m, T_F64),
    FIELD(OceanNavMinTravelTimeInfo, contact_y_m, T_F64),
    FIELD(OceanNavMinTravelTimeInfo, closure_error_m, T_F64),
    FIELD(OceanNavMinTravelTimeInfo, cell_size_x_m, T_F64),
    FIELD(OceanNavMinTravelTimeInfo, cell_size_y_m, T_F64),
    FIELD(OceanNavMinTravelTimeInfo, grid_nx, T_U64),
    FIELD(OceanNavMinTravelTimeInfo, grid_ny, T_U64),
    FIELD(OceanNavMinTravelTimeInfo, steps, T_U64),
    FIELD(OceanNavMinTravelTimeInfo, reinitialisations, T_U64),
    FIELD(OceanNavMinTravelTimeInfo, relative_error_estimate, T_F64),
    FIELD(OceanNavMinTravelTimeInfo, grids_solved, T_U64),
};
static const StructDesc MIN_TRAVEL_TIME_INFO = DESCRIBE(OceanNavMinTravelTimeInfo, MIN_TRAVEL_TIME_INFO_FIELDS);

static const FieldDesc EXPORT_OPTIONS_FIELDS[] = {
    FIELD(OceanNavExportOptions, format, T_I32),
    FIELD(OceanNavExportOptions, when_wpt_dist_m, T_F64),
    FIELD(OceanNavExportOptions, min_spacing_m, T_F64),
};
static const StructDesc EXPORT_OPTIONS = DESCRIBE(OceanNavExportOptions, EXPORT_OPTIONS_FIELDS);

static const FieldDesc ARRAY_FIELD_OPTIONS_FIELDS[] = {
    FIELD(OceanNavArrayFieldOptions, grid, T_I32),
    FIELD(OceanNavArrayFieldOptions, time_outside, T_I32),
    FIELD(OceanNavArrayFieldOptions, cell_size_m, T_F64),
    FIELD(OceanNavArrayFieldOptions, reference_lat_deg, T_F64),
    FIELD(OceanNavArrayFieldOptions, reference_lon_deg, T_F64),
};
static const StructDesc ARRAY_FIELD_OPTIONS = DESCRIBE(OceanNavArrayFieldOptions, ARRAY_FIELD_OPTIONS_FIELDS);

static const FieldDesc FORECAST_OPTIONS_FIELDS[] = {
    FIELD(OceanNavForecastOptions, kind, T_I32),
    FIELD(OceanNavForecastOptions, eddy_modes, T_U32),
    FIELD(OceanNavForecastOptions, seed, T_U64),
    FIELD(OceanNavForecastOptions, issue_time_s, T_F64),
    FIELD(OceanNavForecastOptions, lag_s, T_F64),
    FIELD(OceanNavForecastOptions, smoothing_scale_m, T_F64),
    FIELD(OceanNavForecastOptions, smoothing_time_step_s, T_F64),
    FIELD(OceanNavForecastOptions, horizon_s, T_F64),
    FIELD(OceanNavForecastOptions, eddy_amplitude_mps, T_F64),
    FIELD(OceanNavForecastOptions, eddy_length_scale_m, T_F64),
    FIELD(OceanNavForecastOptions, eddy_period_s, T_F64),
};
static const StructDesc FORECAST_OPTIONS = DESCRIBE(OceanNavForecastOptions, FORECAST_OPTIONS_FIELDS);

/* Every descriptor, for the 'describe' command (the tests compare them with the header). */
static const StructDesc *const DESCRIPTORS[] = {
    &ANALYTIC_OPTIONS, &OBSTACLE, &CURRENT_SAMPLE, &GLIDER_PARAMS, &STATE, &MISSION_OPTIONS, &TRAJECTORY_POINT,
    &ROLLOUT_SUMMARY, &NETCDF_OPTIONS, &FIELD_INFO, &PLAN_OPTIONS, &WAYPOINT, &PLAN_SUMMARY, &MPC_STATS,
    &POLICY_OPTIONS, &POLICY_INFO, &AGENT_OPTIONS, &MIN_TRAVEL_TIME_OPTIONS, &PATH_POINT, &MIN_TRAVEL_TIME_INFO,
    &EXPORT_OPTIONS, &ARRAY_FIELD_OPTIONS, &FORECAST_OPTIONS,
};

/* ---------------------------------------------------------------------------------------- */
/* Struct conversion                                                                         */

static mxClassID class_of(FieldType type) {
    switch (type) {
    case T_F32: return mxSINGLE_CLASS;
    case T_I32: return mxINT32_CLASS;
    case T_U32: return mxUINT32_CLASS;
    case T_I64: return mxINT64_CLASS;
    case T_U64: return mxUINT64_CLASS;
    default: return mxDOUBLE_CLASS;
    }
}

/* One C field as a MATLAB scalar (or string). */
static mxArray *field_to_mx(const void *base, const FieldDesc *f) {
    const char *p = (const char *)base + f->offset;
    mxArray *out;
    switch (f->type) {
    case T_CHARS: {
        char text[1024];
        size_t n = f->size < sizeof text ? f->size : sizeof text - 1;
        memcpy(text, p, n);
        text[n] = '\0';
        return mxCreateString(text);
    }
    case T_CSTR: {
        const char *s = *(const char *const *)p;
        return mxCreateString(s ? s : "");
    }
    case T_F64: return mxCreateDoubleScalar(*(const double *)p);
    default:
        out = mxCreateNumericMatrix(1, 1, class_of(f->type), mxREAL);
        memcpy(mxGetData(out), p, f->size);
        return out;
    }
}

/* A C struct as a 1x1 MATLAB struct with its fields. */
static mxArray *struct_to_mx(const void *c, const StructDesc *d) {
    mxArray *out = mxCreateStructMatrix(1, 1, 0, NULL);
    size_t k;
    for (k = 0; k < d->count; k++) {
        mxAddField(out, d->fields[k].name);
        mxSetField(out, 0, d->fields[k].name, field_to_mx(c, &d->fields[k]));
    }
    return out;
}

/* COUNT C structs (consecutive, d->size apart) as one struct of COUNT x 1 columns. */
static mxArray *array_to_mx(const void *c, size_t count, const StructDesc *d) {
    mxArray *out = mxCreateStructMatrix(1, 1, 0, NULL);
    size_t k, i;
    for (k = 0; k < d->count; k++) {
        const FieldDesc *f = &d->fields[k];
        mxArray *column = mxCreateNumericMatrix(count, 1, class_of(f->type), mxREAL);
        char *dst = (char *)mxGetData(column);
        size_t width = f->type == T_F64 ? sizeof(double) : f->size;
        for (i = 0; i < count; i++) {
            memcpy(dst + i * width, (const char *)c + i * d->size + f->offset, width);
        }
        mxAddField(out, f->name);
        mxSetField(out, 0, f->name, column);
    }
    return out;
}

/* Stores the MATLAB value V into the C field F of BASE (checking type and range). */
static void field_from_mx(void *base, const FieldDesc *f, const mxArray *v, const char *where) {
    char *p = (char *)base + f->offset;
    double x;
    if (f->type == T_CHARS || f->type == T_CSTR) {
        char *s;
        if (!mxIsChar(v)) {
            fail("%s.%s must be a character vector", where, f->name);
        }
        s = mxArrayToString(v);
        if (s == NULL) {
            fail("%s.%s: cannot convert the string", where, f->name);
        }
        if (f->type == T_CSTR) {
            /* mxArrayToString's memory lives until the command returns: long enough. */
            *(const char **)p = s[0] ? s : NULL;
        } else {
            if (strlen(s) + 1 > f->size) {
                fail("%s.%s is longer than %u characters", where, f->name, (unsigned)(f->size - 1));
            }
            memset(p, 0, f->size);
            memcpy(p, s, strlen(s));
        }
        return;
    }
    if ((!mxIsNumeric(v) && !mxIsLogical(v)) || mxGetNumberOfElements(v) != 1 || mxIsComplex(v)) {
        fail("%s.%s must be a real scalar", where, f->name);
    }
    if (f->type == T_U64 && mxIsUint64(v)) {
        memcpy(p, mxGetData(v), sizeof(uint64_t));
        return;
    }
    if (f->type == T_I64 && mxIsInt64(v)) {
        memcpy(p, mxGetData(v), sizeof(int64_t));
        return;
    }
    x = mxGetScalar(v);
    switch (f->type) {
    case T_F64: *(double *)p = x; return;
    case T_F32: *(float *)p = (float)x; return;
    default: break;
    }
    if (!(x == floor(x))) {
        fail("%s.%s must be an integer, not %g", where, f->name, x);
    }
    switch (f->type) {
    case T_I32:
        if (x < -2147483648.0 || x > 2147483647.0) fail("%s.%s is out of the int32 range", where, f->name);
        *(int32_t *)p = (int32_t)x;
        return;
    case T_U32:
        if (x < 0 || x > 4294967295.0) fail("%s.%s is out of the uint32 range", where, f->name);
        *(uint32_t *)p = (uint32_t)x;
        return;
    case T_I64:
        if (x < -9223372036854775808.0 || x >= 9223372036854775808.0) fail("%s.%s is out of the int64 range", where, f->name);
        *(int64_t *)p = (int64_t)x;
        return;
    case T_U64:
        if (x < 0 || x >= 18446744073709551616.0) fail("%s.%s is out of the uint64 range", where, f->name);
        *(uint64_t *)p = (uint64_t)x;
        return;
    default: return;
    }
}

/* Element INDEX of the MATLAB struct (array) S copied over the C struct C by field name. Names
 * the C struct does not have are errors; 'reserved' is ignored. */
static void struct_from_mx(void *c, const StructDesc *d, const mxArray *s, size_t index, const char *where) {
    int n, k;
    size_t j;
    if (!mxIsStruct(s)) {
        fail("%s must be a struct (of %s fields)", where, d->c_name);
    }
    n = mxGetNumberOfFields(s);
    for (k = 0; k < n; k++) {
        const char *name = mxGetFieldNameByNumber(s, k);
        const FieldDesc *f = NULL;
        for (j = 0; j < d->count; j++) {
            if (strcmp(d->fields[j].name, name) == 0) {
                f = &d->fields[j];
                break;
            }
        }
        if (f == NULL) {
            if (strncmp(name, "reserved", 8) == 0) { /* padding */
                continue;
            }
            fail("%s has no field '%s' (%s)", where, name, d->c_name);
        }
        field_from_mx(c, f, mxGetFieldByNumber(s, (mwIndex)index, k), where);
    }
}

/* An options argument: DEFAULTS (filled by the library's _default()) with the MATLAB struct's
 * fields copied over; an empty array keeps the defaults. */
static void options_arg(void *defaults, const StructDesc *d, const mxArray *a, int position) {
    char where[64];
    snprintf(where, sizeof where, "argument %d", position);
    if (mxIsEmpty(a) && !mxIsStruct(a)) {
        return;
    }
    if (mxGetNumberOfElements(a) != 1) {
        fail("%s must be one struct", where);
    }
    struct_from_mx(defaults, d, a, 0, where);
}


/* A struct of equally long columns (as array_to_mx makes them) back into C structs: each column
 * of a field the descriptor names fills that field (a field missing from the struct stays 0);
 * returns the count (the structs are mxCalloc'd). */
static void *columns_to_array(const mxArray *s, const StructDesc *d, size_t *count, const char *where) {
    size_t n = 0, k, i;
    int have = 0;
    char *base;
    if (!mxIsStruct(s) || mxGetNumberOfElements(s) != 1) {
        fail("%s must be one struct of column vectors (as the planner returns them)", where);
    }
    for (k = 0; k < d->count; k++) {
        const mxArray *column = mxGetField(s, 0, d->fields[k].name);
        if (column != NULL) {
            if (have && mxGetNumberOfElements(column) != n) {
                fail("%s: the columns differ in length (%s)", where, d->fields[k].name);
            }
            n = mxGetNumberOfElements(column);
            have = 1;
        }
    }
    base = (char *)mxCalloc(n ? n : 1, d->size);
    for (k = 0; k < d->count; k++) {
        const FieldDesc *f = &d->fields[k];
        const mxArray *column = mxGetField(s, 0, f->name);
        double *values;
        if (column == NULL) {
            continue;
        }
        if (!mxIsNumeric(column) || mxIsComplex(column)) {
            fail("%s.%s must be a real numeric column", where, f->name);
        }
        values = arg_doubles(column, n, 0, NULL);
        for (i = 0; i < n; i++) {
            char *p = base + i * d->size + f->offset;
            switch (f->type) {
            case T_F64: *(double *)p = values[i]; break;
            case T_I32: *(int32_t *)p = (int32_t)values[i]; break;
            default: fail("%s.%s: unsupported column type", where, f->name);
            }
        }
    }
    *count = n;
    return base;
}
