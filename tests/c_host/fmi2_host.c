/*
 * fmi2_host: a minimal, generic FMI 2.0 Co-Simulation host in plain C.
 *
 * Usage:
 *   fmi2_host [--instances N] [--log] [--timing] [--quiet]
 *             <unzipped_fmu_dir> <modelIdentifier> <guid> <stop_time> <step>
 *             [set:VR=VALUE ...] [set@K:VR=VALUE ...] [get:VR ...]
 *
 *   --instances N  instantiate N instances of the FMU in this process (default 1)
 *   --log          instantiate with loggingOn = fmi2True
 *   --timing       print "timing: <steps> steps, <us> us per doStep" to stderr
 *   --quiet        do not print the per-step CSV lines
 *   set:VR=VALUE   fmi2SetReal on every instance (before entering initialization mode)
 *   set@K:VR=VALUE fmi2SetReal on instance K only (0-based)
 *   get:VR         fmi2GetReal printed after every step
 *
 * The library <dir>/binaries/linux64/<modelIdentifier>.so is loaded with
 * dlopen(RTLD_NOW | RTLD_LOCAL) and the fmi2 functions are resolved with dlsym.
 * The resource location passed to fmi2Instantiate is "file://" + realpath(<dir>/resources),
 * i.e. file:///abs/path (not percent-encoded: keep the path free of spaces and '%').
 *
 * Output on stdout: a header line "time,i0.vr<VR>,...,i1.vr<VR>,..." and then after every step
 * one CSV line: time, then the requested reals of instance 0, then of instance 1, ...
 * Every call that does not return fmi2OK is reported on stderr; FMU log messages go to stderr.
 *
 * Exit code: 0 if every call returned fmi2OK or fmi2Warning, 2 if a doStep returned fmi2Discard
 * (stepping stops there), 1 on any error (load failure, fmi2Error, fmi2Fatal, fmi2Pending).
 *
 * Build: cc -O2 -I <fmpy package dir>/c-code fmi2_host.c -o fmi2_host -ldl
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2FunctionTypes.h"
#include "fmi2_host_common.h"

#define MAX_VARS 256
#define MAX_INSTANCES 16

typedef struct {
    int instance; /* -1: all instances */
    fmi2ValueReference vr;
    fmi2Real value;
} Assignment;

typedef struct {
    const char *dir;
    const char *model_identifier;
    const char *guid;
    double stop_time;
    double step;
    int instances;
    int logging;
    int timing;
    int quiet;
    Assignment sets[MAX_VARS];
    size_t n_sets;
    fmi2ValueReference gets[MAX_VARS];
    size_t n_gets;
} Options;

enum { EXIT_OK = 0, EXIT_ERROR = 1, EXIT_DISCARD = 2 };

static int worst_exit = EXIT_OK;

static void record_error(void) { worst_exit = EXIT_ERROR; }

static void record_discard(void) {
    if (worst_exit == EXIT_OK) worst_exit = EXIT_DISCARD;
}

/* Returns 1 if the caller may go on (fmi2OK, fmi2Warning), 0 otherwise. */
static int check(const char *call, int instance, fmi2Status status) {
    if (status == fmi2OK) return 1;
    fprintf(stderr, "fmi2_host: instance %d: %s returned %s\n", instance, call,
            status_name(status));
    if (status == fmi2Warning) return 1;
    if (status == fmi2Discard) record_discard(); else record_error();
    return 0;
}

static void usage(void) {
    fprintf(stderr,
            "usage: fmi2_host [--instances N] [--log] [--timing] [--quiet] <unzipped_fmu_dir> "
            "<modelIdentifier> <guid> <stop_time> <step> [set:VR=VALUE ...] [set@K:VR=VALUE ...] "
            "[get:VR ...]\n");
}

static int parse_set(const char *arg, Options *opt) {
    Assignment *a = &opt->sets[opt->n_sets];
    unsigned vr;
    double value;
    int instance;
    if (opt->n_sets >= MAX_VARS) return 0;
    if (sscanf(arg, "set:%u=%lf", &vr, &value) == 2) {
        instance = -1;
    } else if (sscanf(arg, "set@%d:%u=%lf", &instance, &vr, &value) != 3) {
        return 0;
    }
    a->instance = instance;
    a->vr = vr;
    a->value = value;
    opt->n_sets++;
    return 1;
}

static int parse_get(const char *arg, Options *opt) {
    unsigned vr;
    if (opt->n_gets >= MAX_VARS || sscanf(arg, "get:%u", &vr) != 1) return 0;
    opt->gets[opt->n_gets++] = vr;
    return 1;
}

static int parse_options(int argc, char **argv, Options *opt) {
    int i = 1, positional = 0;
    memset(opt, 0, sizeof *opt);
    opt->instances = 1;
    for (; i < argc; i++) {
        const char *arg = argv[i];
        if (strcmp(arg, "--instances") == 0 && i + 1 < argc) {
            opt->instances = atoi(argv[++i]);
        } else if (strcmp(arg, "--log") == 0) {
            opt->logging = 1;
        } else if (strcmp(arg, "--timing") == 0) {
            opt->timing = 1;
        } else if (strcmp(arg, "--quiet") == 0) {
            opt->quiet = 1;
        } else if (strncmp(arg, "set", 3) == 0 && positional == 5) {
            if (!parse_set(arg, opt)) return 0;
        } else if (strncmp(arg, "get:", 4) == 0 && positional == 5) {
            if (!parse_get(arg, opt)) return 0;
        } else {
            switch (positional++) {
            case 0: opt->dir = arg; break;
            case 1: opt->model_identifier = arg; break;
            case 2: opt->guid = arg; break;
            case 3: opt->stop_time = atof(arg); break;
            case 4: opt->step = atof(arg); break;
            default: return 0;
            }
        }
    }
    for (size_t k = 0; k < opt->n_sets; k++)
        if (opt->sets[k].instance >= opt->instances) return 0;
    return positional == 5 && opt->step > 0 && opt->instances >= 1 &&
           opt->instances <= MAX_INSTANCES;
}

static void *load_library(const Options *opt) {
    char path[PATH_MAX];
    void *handle;
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", opt->dir, opt->model_identifier);
    handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!handle) fprintf(stderr, "fmi2_host: dlopen failed: %s\n", dlerror());
    return handle;
}

static int instantiate_all(const Fmi2Api *api, const Options *opt, fmi2Component *instances) {
    static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    char uri[PATH_MAX + 16], name[256];
    if (!resource_uri(opt->dir, "fmi2_host", uri, sizeof uri)) return 0;
    for (int i = 0; i < opt->instances; i++) {
        snprintf(name, sizeof name, "%s_%d", opt->model_identifier, i);
        instances[i] = api->instantiate(name, fmi2CoSimulation, opt->guid, uri, &callbacks,
                                        fmi2False, opt->logging ? fmi2True : fmi2False);
        if (!instances[i]) {
            fprintf(stderr, "fmi2_host: instance %d: fmi2Instantiate returned NULL\n", i);
            record_error();
            return 0;
        }
    }
    return 1;
}

static int apply_sets(const Fmi2Api *api, const Options *opt, fmi2Component c, int instance) {
    for (size_t k = 0; k < opt->n_sets; k++) {
        const Assignment *a = &opt->sets[k];
        if (a->instance != -1 && a->instance != instance) continue;
        if (!check("fmi2SetReal", instance, api->setReal(c, &a->vr, 1, &a->value))) return 0;
    }
    return 1;
}

static int initialize(const Fmi2Api *api, const Options *opt, fmi2Component c, int instance) {
    return check("fmi2SetupExperiment", instance,
                 api->setupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, opt->stop_time)) &&
           apply_sets(api, opt, c, instance) &&
           check("fmi2EnterInitializationMode", instance, api->enterInitializationMode(c)) &&
           check("fmi2ExitInitializationMode", instance, api->exitInitializationMode(c));
}

static void print_header(const Options *opt) {
    fputs("time", stdout);
    for (int i = 0; i < opt->instances; i++)
        for (size_t k = 0; k < opt->n_gets; k++) printf(",i%d.vr%u", i, opt->gets[k]);
    fputc('\n', stdout);
}

static int print_row(const Fmi2Api *api, const Options *opt, fmi2Component *instances, double t) {
    fmi2Real values[MAX_VARS];
    printf("%.17g", t);
    for (int i = 0; i < opt->instances; i++) {
        if (opt->n_gets &&
            !check("fmi2GetReal", i, api->getReal(instances[i], opt->gets, opt->n_gets, values)))
            return 0;
        for (size_t k = 0; k < opt->n_gets; k++) printf(",%.17g", values[k]);
    }
    fputc('\n', stdout);
    return 1;
}

static double now_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void simulate(const Fmi2Api *api, const Options *opt, fmi2Component *instances) {
    long n_steps = (long)(opt->stop_time / opt->step + 0.5);
    double step_time = 0.0;
    if (!opt->quiet) print_header(opt);
    for (long n = 0; n < n_steps; n++) {
        double t = n * opt->step, started = now_seconds();
        for (int i = 0; i < opt->instances; i++)
            if (!check("fmi2DoStep", i, api->doStep(instances[i], t, opt->step, fmi2True))) return;
        step_time += now_seconds() - started;
        if (!opt->quiet && !print_row(api, opt, instances, (n + 1) * opt->step)) return;
    }
    if (opt->timing && n_steps > 0)
        fprintf(stderr, "timing: %ld steps, %.3f us per doStep\n", n_steps,
                step_time / (n_steps * opt->instances) * 1e6);
}

static void run(const Fmi2Api *api, const Options *opt) {
    fmi2Component instances[MAX_INSTANCES] = {0};
    int ready = instantiate_all(api, opt, instances);
    for (int i = 0; ready && i < opt->instances; i++) ready = initialize(api, opt, instances[i], i);
    if (ready) simulate(api, opt, instances);
    for (int i = 0; i < opt->instances; i++) {
        if (!instances[i]) continue;
        if (ready) check("fmi2Terminate", i, api->terminate(instances[i]));
        api->freeInstance(instances[i]);
    }
}

int main(int argc, char **argv) {
    Options opt;
    Fmi2Api api;
    void *handle;
    if (!parse_options(argc, argv, &opt)) {
        usage();
        return EXIT_ERROR;
    }
    handle = load_library(&opt);
    if (!handle) return EXIT_ERROR;
    if (resolve_api(handle, "fmi2_host", &api)) run(&api, &opt); else record_error();
    fflush(stdout);
    if (dlclose(handle) != 0) {
        fprintf(stderr, "fmi2_host: dlclose failed: %s\n", dlerror());
        record_error();
    }
    return worst_exit;
}
