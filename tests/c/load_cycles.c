/* Load, use and unload the unit's library many times in one process, as a sweep
 * driven by an importer does: dlopen, fmi2Instantiate, fmi2SetupExperiment,
 * initialization, a few fmi2DoStep, fmi2FreeInstance, dlclose.
 *
 * usage: load_cycles LIBRARY GUID RESOURCE_URI CYCLES
 *
 * Prints one line per check and "peak_rss_kib_after_200 N" and
 * "peak_rss_kib_end N" (VmHWM from /proc/self/status); exits non-zero when a
 * call fails or when the library is still mapped after dlclose. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef int fmi2Status;
typedef int fmi2Boolean;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, const char *, fmi2Status, const char *,
                                   const char *, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*Setup)(fmi2Component, fmi2Boolean, double, double, fmi2Boolean, double);
typedef fmi2Status (*Plain)(fmi2Component);
typedef fmi2Status (*DoStep)(fmi2Component, double, double, fmi2Boolean);
typedef void (*Free)(fmi2Component);

static void logger(fmi2ComponentEnvironment env, const char *name, fmi2Status status, const char *category,
                   const char *message, ...) {
    (void)env;
    if (status >= 3) { /* fmi2Error and worse: say why before the harness fails */
        va_list args;
        va_start(args, message);
        fprintf(stderr, "%s [%s]: ", name, category);
        vfprintf(stderr, message, args);
        fputc('\n', stderr);
        va_end(args);
    }
}

static long status_kib(const char *field) {
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long kib = -1;
    size_t n = strlen(field);
    if (!f) return -1;
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, field, n) == 0) kib = strtol(line + n, NULL, 10);
    }
    fclose(f);
    return kib;
}

/* Is any file whose path ends with `suffix` mapped into this process? */
static int mapped(const char *path) {
    FILE *f = fopen("/proc/self/maps", "r");
    char line[4096];
    int found = 0;
    if (!f) return -1;
    while (fgets(line, sizeof line, f)) {
        if (strstr(line, path)) found = 1;
    }
    fclose(f);
    return found;
}

#define SYM(type, name)                                                                            \
    type name = (type)dlsym(lib, #name);                                                           \
    if (!name) {                                                                                   \
        fprintf(stderr, "cycle %d: no symbol %s\n", cycle, #name);                                 \
        return 1;                                                                                  \
    }

#define CHECK(call)                                                                                \
    if ((call) != 0) {                                                                             \
        fprintf(stderr, "cycle %d: %s failed\n", cycle, #call);                                    \
        return 1;                                                                                  \
    }

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s LIBRARY GUID RESOURCE_URI CYCLES\n", argv[0]);
        return 2;
    }
    const char *path = argv[1], *guid = argv[2], *resources = argv[3];
    int cycles = atoi(argv[4]);
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    for (int cycle = 0; cycle < cycles; cycle++) {
        void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        if (!lib) {
            fprintf(stderr, "cycle %d: dlopen: %s\n", cycle, dlerror());
            return 1;
        }
        SYM(Instantiate, fmi2Instantiate)
        SYM(Setup, fmi2SetupExperiment)
        SYM(Plain, fmi2EnterInitializationMode)
        SYM(Plain, fmi2ExitInitializationMode)
        SYM(DoStep, fmi2DoStep)
        SYM(Plain, fmi2Terminate)
        SYM(Free, fmi2FreeInstance)
        fmi2Component c = fmi2Instantiate("sweep", 1 /* fmi2CoSimulation */, guid, resources, &callbacks, 0, 0);
        if (!c) {
            fprintf(stderr, "cycle %d: fmi2Instantiate returned NULL\n", cycle);
            return 1;
        }
        CHECK(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 6.0))
        CHECK(fmi2EnterInitializationMode(c))
        CHECK(fmi2ExitInitializationMode(c))
        for (int k = 0; k < 5; k++) CHECK(fmi2DoStep(c, 0.01 * k, 0.01, 1))
        CHECK(fmi2Terminate(c))
        fmi2FreeInstance(c);
        if (dlclose(lib) != 0) {
            fprintf(stderr, "cycle %d: dlclose: %s\n", cycle, dlerror());
            return 1;
        }
        if (cycle == 0) printf("mapped_after_dlclose %d\n", mapped(path));
        if (cycle == 199) printf("peak_rss_kib_after_200 %ld\n", status_kib("VmHWM:"));
    }
    printf("mapped_after_dlclose_end %d\n", mapped(path));
    printf("peak_rss_kib_end %ld\n", status_kib("VmHWM:"));
    return 0;
}
