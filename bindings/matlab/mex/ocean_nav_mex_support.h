/* Part of ocean_nav_mex.c (included once, by it): errors, the handle registry, arguments. */
/* ---------------------------------------------------------------------------------------- */
/* Errors                                                                                    */

/* OceanNavStatus names by code (tests/bindings/matlab/tests/test_matlab_gateway.py checks them against the header). */
static const char *const STATUS_NAMES[] = {
    "OK",
    "NULL_POINTER",
    "INVALID_ARGUMENT",
    "BUFFER_TOO_SMALL",
    "PANIC",
    "FILE_NOT_FOUND",
    "MALFORMED_FILE",
    "MISSING_VARIABLE",
    "GRID_MISMATCH",
    "UNSUPPORTED",
    "EMPTY_SELECTION",
    "OUTSIDE_DOMAIN",
    "ON_LAND",
    "NOT_CONVERGED",
    "UNREACHABLE",
    "RUNTIME_UNAVAILABLE",
    "MODEL_CONTRACT",
    "INFERENCE_FAILED",
    "INTERNAL",
    "TOO_LARGE",
};
#define STATUS_COUNT ((int)(sizeof(STATUS_NAMES) / sizeof(STATUS_NAMES[0])))

static const char *status_name(int32_t status) {
    return (status >= 0 && status < STATUS_COUNT) ? STATUS_NAMES[status] : "UNKNOWN";
}

/* Raises 'ocean_nav:INVALID_ARGUMENT' with a printf-style message (does not return). */
static void fail(const char *format, ...) {
    char message[512];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    mexErrMsgIdAndTxt("ocean_nav:INVALID_ARGUMENT", "%s", message);
}

/* Raises 'ocean_nav:<STATUS>' with the library's message unless STATUS is OK. */
static void check(int32_t status, const char *function) {
    char message[1024];
    char id[64];
    size_t needed = 0;
    if (status == OCEAN_NAV_STATUS_OK) {
        return;
    }
    message[0] = '\0';
    if (ocean_nav_last_error(message, sizeof message, &needed) != OCEAN_NAV_STATUS_OK || message[0] == '\0') {
        snprintf(message, sizeof message, "%s: %s", function, ocean_nav_status_str(status));
    }
    snprintf(id, sizeof id, "ocean_nav:%s", status_name(status));
    mexErrMsgIdAndTxt(id, "%s (status %d, %s)", message, (int)status, status_name(status));
}

/* ---------------------------------------------------------------------------------------- */
/* Handles                                                                                   */

typedef enum { KIND_FIELD = 1, KIND_PLANNER, KIND_POLICY, KIND_AGENT } HandleKind;
static const char *const KIND_NAMES[] = {"", "field", "planner", "policy", "agent"};

typedef struct {
    void *pointer;
    HandleKind kind;
} Handle;

static Handle *registry = NULL;
static size_t registry_len = 0;
static size_t registry_cap = 0;

static void release(Handle h) {
    switch (h.kind) {
    case KIND_FIELD: ocean_nav_field_free((OceanNavField *)h.pointer); break;
    case KIND_PLANNER: ocean_nav_planner_free((OceanNavPlanner *)h.pointer); break;
    case KIND_POLICY: ocean_nav_policy_free((OceanNavPolicy *)h.pointer); break;
    case KIND_AGENT: ocean_nav_agent_free((OceanNavAgent *)h.pointer); break;
    }
}

static void release_all(void) {
    size_t k;
    for (k = 0; k < registry_len; k++) {
        release(registry[k]);
    }
    free(registry);
    registry = NULL;
    registry_len = registry_cap = 0;
}

/* Registers a handle the library made and returns it as a uint64 scalar. */
static mxArray *handle_to_mx(void *pointer, HandleKind kind) {
    mxArray *out;
    if (registry_len == registry_cap) {
        size_t cap = registry_cap ? 2 * registry_cap : 16;
        Handle *grown = (Handle *)realloc(registry, cap * sizeof *grown);
        if (grown == NULL) {
            Handle lost = {pointer, kind};
            release(lost);
            mexErrMsgIdAndTxt("ocean_nav:INTERNAL", "out of memory for the handle registry");
        }
        registry = grown;
        registry_cap = cap;
    }
    registry[registry_len].pointer = pointer;
    registry[registry_len].kind = kind;
    registry_len++;
    if (registry_len == 1) {
        mexLock();
    }
    out = mxCreateNumericMatrix(1, 1, mxUINT64_CLASS, mxREAL);
    *(uint64_t *)mxGetData(out) = (uint64_t)(uintptr_t)pointer;
    return out;
}

static uint64_t handle_value(const mxArray *a, int position) {
    if (!mxIsUint64(a) || mxGetNumberOfElements(a) != 1 || mxIsComplex(a)) {
        fail("argument %d must be a handle (a uint64 scalar made by ocean_nav_mex)", position);
    }
    return *(const uint64_t *)mxGetData(a);
}

/* The live handle of KIND given as argument POSITION (1-based after the command). */
static void *handle_arg(const mxArray *a, HandleKind kind, int position) {
    uint64_t value = handle_value(a, position);
    size_t k;
    for (k = 0; k < registry_len; k++) {
        if ((uint64_t)(uintptr_t)registry[k].pointer == value) {
            if (registry[k].kind != kind) {
                fail("argument %d is a %s handle, not a %s handle", position, KIND_NAMES[registry[k].kind], KIND_NAMES[kind]);
            }
            return registry[k].pointer;
        }
    }
    fail("argument %d is not a live %s handle (freed already, or from an earlier session)", position, KIND_NAMES[kind]);
    return NULL;
}

/* Frees a handle of KIND; an unknown (already freed) handle is ignored. */
static void free_handle(const mxArray *a, HandleKind kind) {
    uint64_t value = handle_value(a, 1);
    size_t k;
    for (k = 0; k < registry_len; k++) {
        if ((uint64_t)(uintptr_t)registry[k].pointer == value && registry[k].kind == kind) {
            release(registry[k]);
            registry[k] = registry[registry_len - 1];
            registry_len--;
            if (registry_len == 0) {
                mexUnlock();
            }
            return;
        }
    }
}

/* ---------------------------------------------------------------------------------------- */
/* Scalars, vectors, strings                                                                 */

static double arg_double(const mxArray *a, int position) {
    if (!mxIsNumeric(a) && !mxIsLogical(a)) {
        fail("argument %d must be a number", position);
    }
    if (mxGetNumberOfElements(a) != 1 || mxIsComplex(a)) {
        fail("argument %d must be a real scalar", position);
    }
    return mxGetScalar(a);
}

static int32_t arg_int32(const mxArray *a, int position) {
    double v = arg_double(a, position);
    if (!(v == floor(v)) || v < -2147483648.0 || v > 2147483647.0) {
        fail("argument %d must be an integer", position);
    }
    return (int32_t)v;
}

/* A real numeric array of exactly COUNT elements (or any count when COUNT is 0), as doubles
 * (mxMalloc'd; MATLAB frees it when the command returns). */
static double *arg_doubles(const mxArray *a, size_t count, int position, size_t *len) {
    size_t n;
    double *out;
    if (!mxIsNumeric(a) || mxIsComplex(a)) {
        fail("argument %d must be a real numeric array", position);
    }
    n = mxGetNumberOfElements(a);
    if (count != 0 && n != count) {
        fail("argument %d must have %u elements, not %u", position, (unsigned)count, (unsigned)n);
    }
    out = (double *)mxMalloc((n ? n : 1) * sizeof *out);
    if (mxIsDouble(a)) {
        memcpy(out, mxGetData(a), n * sizeof *out);
    } else {
        mxArray *converted = NULL;
        mxArray *input = (mxArray *)a;
        /* Any other numeric class: convert through MATLAB's own double(). */
        mexCallMATLAB(1, &converted, 1, &input, "double");
        memcpy(out, mxGetData(converted), n * sizeof *out);
        mxDestroyArray(converted);
    }
    if (len != NULL) {
        *len = n;
    }
    return out;
}

/* A vehicle state [x_m y_m heading_rad]. */
static OceanNavState arg_state(const mxArray *a, int position) {
    double *v = arg_doubles(a, 3, position, NULL);
    OceanNavState s;
    s.x_m = v[0];
    s.y_m = v[1];
    s.heading_rad = v[2];
    return s;
}

/* A point [x y] (two numbers). */
static void arg_xy(const mxArray *a, int position, double *x, double *y) {
    double *v = arg_doubles(a, 2, position, NULL);
    *x = v[0];
    *y = v[1];
}

/* A char row vector as a NUL-terminated string (mxMalloc'd). */
static char *arg_string(const mxArray *a, int position) {
    char *s;
    if (!mxIsChar(a)) {
        fail("argument %d must be a character vector", position);
    }
    s = mxArrayToString(a);
    if (s == NULL) {
        fail("argument %d: cannot convert the string", position);
    }
    return s;
}

static mxArray *double_column(const double *v, size_t n) {
    mxArray *out = mxCreateDoubleMatrix(n, 1, mxREAL);
    if (n > 0) {
        memcpy(mxGetPr(out), v, n * sizeof *v);
    }
    return out;
}
