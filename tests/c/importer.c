/*
 * A small FMI 2.0 and FMI 3.0 co-simulation importer for crane's binary, the same source for
 * both platforms: compiled with gcc it dlopen()s binaries/linux64/crane.so (or the FMI 3.0
 * unit's binaries/x86_64-linux/crane.so), compiled with x86_64-w64-mingw32-gcc (run under
 * wine64) it LoadLibrary()s binaries/win64/crane.dll. It includes the official FMI 2.0 and
 * FMI 3.0 headers (fmi2FunctionTypes.h, fmi3FunctionTypes.h from FMPy's c-code/), so every
 * function it calls has the standard's type.
 *
 *   importer LIBRARY MODEL_DESCRIPTION_XML RESOURCES OUTPUT_FILE [maneuver]
 *
 * The modelDescription's fmiVersion picks the interface: "2.0" calls the fmi2* functions
 * (RESOURCES is the resource URI, file:///…/resources), "3.0" the fmi3* ones (RESOURCES is
 * the resources folder's path, ending in a separator; the experiment is given to
 * fmi3EnterInitializationMode, enumerations are set as Int64). The scenarios and the keys
 * written are the same for both, so one set of checks holds for both units.
 *
 * It runs the MODEL.md §7 rows (Tables 2 and 3), a bad parameter, state get/set and
 * serialization, a 10^5-step run and a maneuver script shipped in the unit's resources/ named
 * relative to them (`maneuver = "pick_place.rhai"`: the unit finds it through RESOURCES; with
 * the last argument `maneuver` only that), and writes every value read as "key value" lines
 * (%.17g) to OUTPUT_FILE. tests/python/test_windows.py checks those values against the
 * MODEL.md and the Linux file against the Windows one. The importer itself checks only what
 * the FMI standard fixes (status codes, bit-exact restores); any call that should succeed
 * and does not ends the program with a message and exit status 1.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

#ifdef _WIN32
#include <windows.h>
typedef HMODULE Library;
static Library open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(Library lib, const char *name) {
    /* FARPROC to void * without the cast ISO C forbids between function and object pointers */
    FARPROC f = GetProcAddress(lib, name);
    void *p;
    memcpy(&p, &f, sizeof p);
    return p;
}
static void close_library(Library lib) { FreeLibrary(lib); }
#else
#include <dlfcn.h>
typedef void *Library;
static Library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(Library lib, const char *name) { return dlsym(lib, name); }
static void close_library(Library lib) { dlclose(lib); }
#endif

/* The functions this importer calls, typed by the standard's function types. */
static struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetIntegerTYPE *get_integer;
    fmi2SetStringTYPE *set_string;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
} fmi;

/* The FMI 3.0 functions it calls, when the modelDescription is FMI 3.0's. */
static struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_init;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3TerminateTYPE *terminate;
    fmi3SetFloat64TYPE *set_float64;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetInt32TYPE *set_int32;
    fmi3GetInt32TYPE *get_int32;
    fmi3SetInt64TYPE *set_int64;
    fmi3SetStringTYPE *set_string;
    fmi3DoStepTYPE *do_step;
    fmi3GetFMUStateTYPE *get_state;
    fmi3SetFMUStateTYPE *set_state;
    fmi3FreeFMUStateTYPE *free_state;
    fmi3SerializedFMUStateSizeTYPE *serialized_size;
    fmi3SerializeFMUStateTYPE *serialize;
    fmi3DeserializeFMUStateTYPE *deserialize;
} fmi3;

/* 1 when the modelDescription is FMI 3.0's */
static int v3;

static FILE *out;
static char *model_description;
static char guid[128];
static const char *resources;

static void die(const char *what, const char *detail) {
    fprintf(stderr, "importer: %s%s%s\n", what, detail ? ": " : "", detail ? detail : "");
    exit(1);
}

/* ---- the logger callback: keeps the messages of the current scenario ---- */
static char log_text[8192];
static int log_count;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char line[2048];
    va_list args;
    (void)env;
    (void)instance;
    (void)status;
    (void)category;
    va_start(args, message);
    vsnprintf(line, sizeof line, message, args);
    va_end(args);
    log_count++;
    if (strlen(log_text) + strlen(line) + 2 < sizeof log_text) {
        strcat(log_text, line);
        strcat(log_text, "\n");
    }
}

static void clear_log(void) {
    log_text[0] = '\0';
    log_count = 0;
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

/* FMI 3.0's logger: not variadic, no instance name */
static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                        fmi3String message) {
    (void)env;
    (void)status;
    (void)category;
    log_count++;
    if (strlen(log_text) + strlen(message) + 2 < sizeof log_text) {
        strcat(log_text, message);
        strcat(log_text, "\n");
    }
}

/* ---- modelDescription.xml: the GUID and value references by name ---- */
static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    long n;
    char *text;
    if (!f) die("cannot open", path);
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    text = malloc((size_t)n + 1);
    if (!text || fread(text, 1, (size_t)n, f) != (size_t)n) die("cannot read", path);
    text[n] = '\0';
    fclose(f);
    return text;
}

static fmi2ValueReference vr(const char *name) {
    char pattern[160];
    const char *at;
    snprintf(pattern, sizeof pattern, "name=\"%s\" valueReference=\"", name);
    at = strstr(model_description, pattern);
    if (!at) die("modelDescription.xml has no variable", name);
    return (fmi2ValueReference)strtoul(at + strlen(pattern), NULL, 10);
}

/* Whether the FMI 3.0 variable `name` is an Enumeration (set as Int64, not Int32). */
static int is_enumeration(const char *name) {
    char pattern[160];
    snprintf(pattern, sizeof pattern, "<Enumeration name=\"%s\"", name);
    return strstr(model_description, pattern) != NULL;
}

/* The GUID (FMI 2.0) or instantiation token (FMI 3.0). */
static void read_guid(void) {
    const char *key = v3 ? "instantiationToken=\"" : "guid=\"";
    const char *at = strstr(model_description, key);
    size_t n;
    if (!at) die("modelDescription.xml has no guid or instantiationToken", NULL);
    at += strlen(key);
    n = strcspn(at, "\"");
    if (n >= sizeof guid) die("guid too long", NULL);
    memcpy(guid, at, n);
    guid[n] = '\0';
}

/* ---- calls that must succeed ---- */
static void ok(fmi2Status s, const char *call) {
    if (s != fmi2OK) {
        fprintf(stderr, "importer: %s returned status %d; log:\n%s", call, (int)s, log_text);
        exit(1);
    }
}

/* ---- the calls of either version (fmi2Component and fmi3Instance are both void *) ---- */
static fmi2Component instantiate(const char *name) {
    fmi2Component c;
    if (v3)
        c = fmi3.instantiate(name, guid, resources, fmi3False, fmi3True, fmi3False, fmi3False, NULL, 0,
                             NULL, log_message, NULL);
    else
        c = fmi.instantiate(name, fmi2CoSimulation, guid, resources, &callbacks, fmi2False, fmi2True);
    if (!c) die(v3 ? "fmi3InstantiateCoSimulation returned NULL for" : "fmi2Instantiate returned NULL for",
                name);
    return c;
}

/* the experiment: fmi2SetupExperiment now, or with fmi3EnterInitializationMode later */
static void setup(fmi2Component c) {
    if (!v3) ok(fmi.setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
}

static void enter_init(fmi2Component c) {
    if (v3)
        ok((fmi2Status)fmi3.enter_init(c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "fmi3EnterInitializationMode");
    else
        ok(fmi.enter_init(c), "fmi2EnterInitializationMode");
}

/* fmi3Status has fmi2Status's numbers (fmi3OK = 0 … fmi3Fatal = 4) */
static int exit_init(fmi2Component c) { return v3 ? (int)fmi3.exit_init(c) : (int)fmi.exit_init(c); }

static int do_step(fmi2Component c, double t, double h) {
    if (v3) {
        fmi3Boolean event = fmi3True, terminate = fmi3True, early = fmi3True;
        fmi3Float64 last = -1;
        fmi3Status s = fmi3.do_step(c, t, h, fmi3True, &event, &terminate, &early, &last);
        /* the FMU has no event mode and never returns early or asks to stop */
        if (s == fmi3OK && (event || terminate || early || last != t + h))
            die("fmi3DoStep's out-arguments are wrong", NULL);
        return (int)s;
    }
    return (int)fmi.do_step(c, t, h, fmi2True);
}

static void terminate(fmi2Component c) {
    ok(v3 ? (fmi2Status)fmi3.terminate(c) : fmi.terminate(c), "Terminate");
}

static void free_instance(fmi2Component c) {
    if (v3)
        fmi3.free_instance(c);
    else
        fmi.free_instance(c);
}

static double get(fmi2Component c, const char *name) {
    fmi2ValueReference r = vr(name);
    fmi2Real v = 0;
    ok(v3 ? (fmi2Status)fmi3.get_float64(c, &r, 1, &v, 1) : fmi.get_real(c, &r, 1, &v), name);
    return v;
}

static void set(fmi2Component c, const char *name, double value) {
    fmi2ValueReference r = vr(name);
    ok(v3 ? (fmi2Status)fmi3.set_float64(c, &r, 1, &value, 1) : fmi.set_real(c, &r, 1, &value), name);
}

static int get_int(fmi2Component c, const char *name) {
    fmi2ValueReference r = vr(name);
    fmi2Integer v = 0;
    fmi3Int32 v32 = 0;
    if (v3) {
        ok((fmi2Status)fmi3.get_int32(c, &r, 1, &v32, 1), name);
        return v32;
    }
    ok(fmi.get_integer(c, &r, 1, &v), name);
    return v;
}

static void set_int(fmi2Component c, const char *name, int value) {
    fmi2ValueReference r = vr(name);
    fmi2Integer v = value;
    fmi3Int32 v32 = value;
    fmi3Int64 v64 = value;
    if (v3 && is_enumeration(name))
        ok((fmi2Status)fmi3.set_int64(c, &r, 1, &v64, 1), name);
    else if (v3)
        ok((fmi2Status)fmi3.set_int32(c, &r, 1, &v32, 1), name);
    else
        ok(fmi.set_integer(c, &r, 1, &v), name);
}

static void set_string(fmi2Component c, const char *name, const char *value) {
    fmi2ValueReference r = vr(name);
    ok(v3 ? (fmi2Status)fmi3.set_string(c, &r, 1, &value, 1) : fmi.set_string(c, &r, 1, &value), name);
}

/* FMU states: fmi2FMUstate and fmi3FMUState are both void * */
static void get_state(fmi2Component c, void **s) {
    ok(v3 ? (fmi2Status)fmi3.get_state(c, s) : fmi.get_state(c, s), "GetFMUState");
}

static void set_state(fmi2Component c, void *s, const char *what) {
    ok(v3 ? (fmi2Status)fmi3.set_state(c, s) : fmi.set_state(c, s), what);
}

static void free_state(fmi2Component c, void **s) {
    ok(v3 ? (fmi2Status)fmi3.free_state(c, s) : fmi.free_state(c, s), "FreeFMUState");
}

static void serialized_size(fmi2Component c, void *s, size_t *size) {
    ok(v3 ? (fmi2Status)fmi3.serialized_size(c, s, size) : fmi.serialized_size(c, s, size),
       "SerializedFMUStateSize");
}

static void serialize(fmi2Component c, void *s, unsigned char *bytes, size_t size) {
    ok(v3 ? (fmi2Status)fmi3.serialize(c, s, bytes, size) : fmi.serialize(c, s, (fmi2Byte *)bytes, size),
       "SerializeFMUState");
}

static void deserialize(fmi2Component c, const unsigned char *bytes, size_t size, void **s) {
    ok(v3 ? (fmi2Status)fmi3.deserialize(c, bytes, size, s)
          : fmi.deserialize(c, (const fmi2Byte *)bytes, size, s),
       "DeserializeFMUState");
}

static void put(const char *prefix, const char *key, double value) {
    fprintf(out, "%s.%s %.17g\n", prefix, key, value);
}

/* Communication points are k·h (never t += h). */
static void step(fmi2Component c, long k, double h) { ok((fmi2Status)do_step(c, k * h, h), "DoStep"); }

static const char *const SIGNALS[] = {"x", "v", "u_acc", "theta", "theta_dot", "q[1]", "q_dot[1]",
                                      "delta", "F_wall", "psi", "vib_amp"};
#define N_SIGNALS (sizeof SIGNALS / sizeof SIGNALS[0])

static void put_signals(fmi2Component c, const char *prefix) {
    size_t i;
    for (i = 0; i < N_SIGNALS; i++) put(prefix, SIGNALS[i], get(c, SIGNALS[i]));
}

/* ---- MODEL.md §7: one row (h, dtau; dtau = 0 asks for the smallest feasible one) ---- */
static void spec_row(const char *prefix, double level, double dtau) {
    const double h = 1e-3;
    fmi2Component c = instantiate(prefix);
    double T;
    long k, n;
    int i, steps;
    char name[16];
    clear_log();
    setup(c);
    set(c, "h", level);
    set(c, "dtau", dtau);
    set_int(c, "decel", 2); /* mirrored, as MODEL.md's tables */
    enter_init(c);
    ok((fmi2Status)exit_init(c), "ExitInitializationMode");
    steps = get_int(c, "steps");
    put(prefix, "steps", steps);
    for (i = 1; i <= steps; i++) {
        snprintf(name, sizeof name, "A[%d]", i);
        put(prefix, name, get(c, name));
    }
    put(prefix, "dtau_used", get(c, "dtau_used"));
    put(prefix, "t_a", get(c, "t_a"));
    T = get(c, "T");
    put(prefix, "T", T);
    put(prefix, "omega_n[1]", get(c, "omega_n[1]"));
    put(prefix, "omega_n[2]", get(c, "omega_n[2]"));
    /* to the end of the move: Ψ covers [0, t_a], x must reach d */
    n = (long)ceil(T / h - 1e-9);
    for (k = 0; k < n; k++) step(c, k, h);
    put_signals(c, prefix);
    terminate(c);
    free_instance(c);
}

/* ---- a bad parameter: fmi2Error, a logged message, and the process goes on ---- */
static void bad_parameter(void) {
    fmi2Component c = instantiate("bad");
    int s;
    clear_log();
    setup(c);
    set(c, "h", 0.6); /* above H = 0.5 */
    enter_init(c);
    s = exit_init(c);
    fprintf(out, "bad.exit_status %d\n", (int)s);
    fprintf(out, "bad.log_count %d\n", log_count);
    fprintf(out, "bad.log_names_h %d\n", strstr(log_text, "h = 0.6") != NULL);
    s = do_step(c, 0.0, 1e-3);
    fprintf(out, "bad.step_status %d\n", (int)s);
    free_instance(c);
    fprintf(out, "bad.alive 1\n");
}

/* ---- state get/set and serialization: the continuation repeats bit for bit ---- */
#define RECORDED 600
static double first[RECORDED][N_SIGNALS], again[RECORDED][N_SIGNALS];

static void record(fmi2Component c, long k0, double h, double rec[RECORDED][N_SIGNALS]) {
    long k;
    size_t i;
    for (k = 0; k < RECORDED; k++) {
        step(c, k0 + k, h);
        for (i = 0; i < N_SIGNALS; i++) rec[k][i] = get(c, SIGNALS[i]);
    }
}

static int mismatches(void) {
    long k;
    size_t i;
    int n = 0;
    for (k = 0; k < RECORDED; k++)
        for (i = 0; i < N_SIGNALS; i++) n += memcmp(&first[k][i], &again[k][i], sizeof(double)) != 0;
    return n;
}

static void state(void) {
    const double h = 1e-3;
    const long k0 = 800;
    fmi2Component c = instantiate("state");
    void *saved = NULL;
    size_t size = 0;
    unsigned char *bytes;
    long k;
    clear_log();
    setup(c);
    set_int(c, "n_modes", 2);
    enter_init(c);
    ok((fmi2Status)exit_init(c), "ExitInitializationMode");
    for (k = 0; k < k0; k++) step(c, k, h);
    get_state(c, &saved);
    serialized_size(c, saved, &size);
    bytes = malloc(size ? size : 1);
    if (!bytes) die("out of memory", NULL);
    serialize(c, saved, bytes, size);
    record(c, k0, h, first);
    put_signals(c, "state.end");

    set_state(c, saved, "SetFMUState");
    record(c, k0, h, again);
    fprintf(out, "state.set_mismatches %d\n", mismatches());

    free_state(c, &saved);
    saved = NULL;
    deserialize(c, bytes, size, &saved);
    set_state(c, saved, "SetFMUState (deserialized)");
    record(c, k0, h, again);
    fprintf(out, "state.deserialized_mismatches %d\n", mismatches());
    free_state(c, &saved);
    free(bytes);
    terminate(c);
    free_instance(c);
}

/* ---- 10^5 steps of 1 ms with the default parameters ---- */
static void long_run(void) {
    const double h = 1e-3;
    const long n = 100000;
    fmi2Component c = instantiate("long");
    char prefix[32];
    long k;
    clear_log();
    setup(c);
    enter_init(c);
    ok((fmi2Status)exit_init(c), "ExitInitializationMode");
    for (k = 0; k < n; k++) {
        step(c, k, h);
        if ((k + 1) % 500 == 0 && k < 5000) { /* samples through the move */
            snprintf(prefix, sizeof prefix, "long.t%ld", k + 1);
            put_signals(c, prefix);
        }
    }
    put("long", "steps", (double)n);
    put_signals(c, "long.end");
    terminate(c);
    free_instance(c);
}

/* ---- a maneuver script from the unit's resources/, named relative to them: the unit must
 * turn RESOURCES (FMI 2.0's URI, FMI 3.0's native path) into the folder it reads it from.
 * pick_place.rhai: move_to(0.6) + dwell(2) + set_level(0.05) + move_to(0) + dwell(1). The
 * status is written, not required, so that a unit that cannot open the script fails the
 * test of this scenario alone; the log then goes to stderr. ---- */
static void maneuver(void) {
    const double h = 1e-3;
    const long n = 12000; /* 12 s, past the maneuver's end */
    fmi2Component c = instantiate("maneuver");
    double x, x_max = 0.0;
    long k;
    int s;
    clear_log();
    setup(c);
    set(c, "h", 0.20); /* the level the script pours down to 0.05 m */
    set_string(c, "maneuver", "pick_place.rhai");
    enter_init(c);
    s = exit_init(c);
    fprintf(out, "maneuver.exit_status %d\n", s);
    if (s != 0) {
        fprintf(stderr, "importer: the maneuver scenario's ExitInitializationMode returned %d; log:\n%s", s,
                log_text);
        free_instance(c);
        return;
    }
    put("maneuver", "T", get(c, "T"));
    for (k = 0; k < n; k++) {
        step(c, k, h);
        x = get(c, "x");
        if (x > x_max) x_max = x;
    }
    put("maneuver", "x_max", x_max);
    put_signals(c, "maneuver.end");
    terminate(c);
    free_instance(c);
}

#define LOAD(field, name)                                            \
    do {                                                             \
        *(void **)&fmi.field = symbol(lib, name);                    \
        if (!fmi.field) die("the library does not export", name);   \
    } while (0)

#define LOAD3(field, name)                                           \
    do {                                                             \
        *(void **)&fmi3.field = symbol(lib, name);                   \
        if (!fmi3.field) die("the library does not export", name);  \
    } while (0)

int main(int argc, char **argv) {
    Library lib;
    if (argc != 5 && !(argc == 6 && strcmp(argv[5], "maneuver") == 0)) {
        fprintf(stderr, "usage: importer LIBRARY MODEL_DESCRIPTION_XML RESOURCES OUTPUT_FILE [maneuver]\n");
        return 2;
    }
    model_description = read_file(argv[2]);
    v3 = strstr(model_description, "fmiVersion=\"3.0\"") != NULL;
    read_guid();
    resources = argv[3];
    lib = open_library(argv[1]);
    if (!lib) die("cannot load", argv[1]);
    if (v3) {
        LOAD3(instantiate, "fmi3InstantiateCoSimulation");
        LOAD3(free_instance, "fmi3FreeInstance");
        LOAD3(enter_init, "fmi3EnterInitializationMode");
        LOAD3(exit_init, "fmi3ExitInitializationMode");
        LOAD3(terminate, "fmi3Terminate");
        LOAD3(set_float64, "fmi3SetFloat64");
        LOAD3(get_float64, "fmi3GetFloat64");
        LOAD3(set_int32, "fmi3SetInt32");
        LOAD3(get_int32, "fmi3GetInt32");
        LOAD3(set_int64, "fmi3SetInt64");
        LOAD3(set_string, "fmi3SetString");
        LOAD3(do_step, "fmi3DoStep");
        LOAD3(get_state, "fmi3GetFMUState");
        LOAD3(set_state, "fmi3SetFMUState");
        LOAD3(free_state, "fmi3FreeFMUState");
        LOAD3(serialized_size, "fmi3SerializedFMUStateSize");
        LOAD3(serialize, "fmi3SerializeFMUState");
        LOAD3(deserialize, "fmi3DeserializeFMUState");
    } else {
        LOAD(instantiate, "fmi2Instantiate");
        LOAD(free_instance, "fmi2FreeInstance");
        LOAD(setup_experiment, "fmi2SetupExperiment");
        LOAD(enter_init, "fmi2EnterInitializationMode");
        LOAD(exit_init, "fmi2ExitInitializationMode");
        LOAD(terminate, "fmi2Terminate");
        LOAD(set_real, "fmi2SetReal");
        LOAD(get_real, "fmi2GetReal");
        LOAD(set_integer, "fmi2SetInteger");
        LOAD(get_integer, "fmi2GetInteger");
        LOAD(set_string, "fmi2SetString");
        LOAD(do_step, "fmi2DoStep");
        LOAD(get_state, "fmi2GetFMUstate");
        LOAD(set_state, "fmi2SetFMUstate");
        LOAD(free_state, "fmi2FreeFMUstate");
        LOAD(serialized_size, "fmi2SerializedFMUstateSize");
        LOAD(serialize, "fmi2SerializeFMUstate");
        LOAD(deserialize, "fmi2DeSerializeFMUstate");
    }
    out = fopen(argv[4], "w");
    if (!out) die("cannot write", argv[4]);

    if (argc == 5) {
        spec_row("table2.dtau0.24", 0.025, 0.24);
        spec_row("table2.dtau0.30", 0.025, 0.30);
        spec_row("table2.dtau0.35", 0.025, 0.35);
        spec_row("table3.h0.025", 0.025, 0.0);
        spec_row("table3.h0.05", 0.05, 0.0);
        spec_row("table3.h0.15", 0.15, 0.0);
        spec_row("table3.h0.2", 0.20, 0.0);
        bad_parameter();
        state();
        long_run();
    }
    maneuver();
    fprintf(out, "done 1\n");
    fclose(out);
    close_library(lib);
    free(model_description);
    return 0;
}
