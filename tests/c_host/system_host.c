/*
 * system_host: a small fixed-step FMI 2.0 Co-Simulation master in plain C.
 *
 * Usage:
 *   system_host [--timing] [--quiet] <system description file>
 *
 *   --timing  print "timing: <steps> steps, <us> us per step (<us> us per FMI call)" to stderr
 *   --quiet   do not print the CSV rows (header and rows go to stdout otherwise)
 *
 * It runs the same algorithm, in the same order, as the project's Python master
 * (cosim/master.py): a Gauss-Seidel loop over the components in the order the description
 * lists them; before a component steps, its inputs are set (one fmi2SetReal) from the latest
 * outputs of their sources; after it steps, its outputs are read (one fmi2GetReal,
 * fmi2GetInteger, fmi2GetBoolean each). Initialization: instantiate, fmi2SetupExperiment,
 * fmi2EnterInitializationMode and the parameters of every component; then the outputs of
 * every component are read; then, component by component, inputs set, fmi2ExitInitializationMode,
 * outputs read. Communication point k is start_time + k * step_size (an integer k, no
 * accumulated floating-point time).
 *
 * The description is a text file that cosim/tests generate from cosim.system.grip_force_system()
 * and a scenario; one record per line, fields separated by blanks, '#' starts a comment:
 *
 *   gripforce-system 1
 *   start_time <seconds>
 *   step_size <seconds>
 *   n_steps <count>
 *   stop_time <seconds>
 *   component <name> <modelIdentifier> <guid> <unzipped FMU directory>
 *   parameter <component index> <R|I|B> <value reference> <value>
 *   output <component index> <R|I|B> <value reference> <column name>
 *   connection <source component index> <source value reference> <target component index> <target value reference>
 *
 * Components are numbered from 0 in the order they are listed (the stepping order). Outputs
 * are printed in the order listed; connections are Real to Real, in the order listed. Each
 * FMU's <dir>/binaries/linux64/<modelIdentifier>.so is loaded with dlopen(RTLD_NOW | RTLD_LOCAL),
 * and its resource location is "file://" + realpath(<dir>/resources) (keep paths free of
 * blanks and '%').
 *
 * Output on stdout: "time,<column>,..." and one CSV row per communication point, the first at
 * the start time (after initialization); reals as %.17g, integers and booleans as integers.
 *
 * Exit code: 0 if every call returned fmi2OK or fmi2Warning, 2 if a doStep returned
 * fmi2Discard (the component keeps its outputs and the run goes on, as in cosim/master.py),
 * 1 on any error (bad description, load failure, fmi2Error, fmi2Fatal, fmi2Pending).
 *
 * Build: cc -std=c99 -O2 -I <fmpy package dir>/c-code system_host.c -o system_host -ldl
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

#define MAX_COMPONENTS 16
#define MAX_VARS 256
#define MAX_LINE 4096
#define MAX_NAME 256

enum { EXIT_OK = 0, EXIT_ERROR = 1, EXIT_DISCARD = 2 };
enum { REAL = 0, INTEGER = 1, BOOLEAN = 2, N_TYPES = 3 };

typedef struct {
    char name[MAX_NAME];
    char model_identifier[MAX_NAME];
    char guid[MAX_NAME];
    char dir[PATH_MAX];
    void *library;
    Fmi2Api api;
    fmi2Component instance;
    int initialized;
    /* parameters by type */
    fmi2ValueReference par_vr[N_TYPES][MAX_VARS];
    fmi2Real par_real[MAX_VARS];
    fmi2Integer par_int[MAX_VARS];
    fmi2Boolean par_bool[MAX_VARS];
    size_t n_par[N_TYPES];
    /* outputs by type, with their latest values */
    fmi2ValueReference out_vr[N_TYPES][MAX_VARS];
    fmi2Real out_real[MAX_VARS];
    fmi2Integer out_int[MAX_VARS];
    fmi2Boolean out_bool[MAX_VARS];
    size_t n_out[N_TYPES];
    /* inputs: value reference, source component, position in the source's real outputs */
    fmi2ValueReference in_vr[MAX_VARS];
    int in_source[MAX_VARS];
    size_t in_position[MAX_VARS];
    fmi2Real in_value[MAX_VARS];
    size_t n_in;
} Component;

typedef struct {
    int component;
    int type;
    size_t position;
    char name[MAX_NAME];
} Column;

typedef struct {
    double start_time, step_size, stop_time;
    long n_steps;
    Component components[MAX_COMPONENTS];
    int n_components;
    Column columns[MAX_COMPONENTS * MAX_VARS];
    size_t n_columns;
} System;

static int worst_exit = EXIT_OK;
static long fmi_calls = 0;

/* 1: go on (fmi2OK, fmi2Warning, and fmi2Discard when `discard_ok`), 0: stop. */
static int check(const Component *c, const char *call, fmi2Status status, int discard_ok) {
    fmi_calls++;
    if (status == fmi2OK) return 1;
    fprintf(stderr, "system_host: %s: %s returned %s\n", c->name, call, status_name(status));
    if (status == fmi2Warning) return 1;
    if (status == fmi2Discard) {
        if (worst_exit == EXIT_OK) worst_exit = EXIT_DISCARD;
        return discard_ok;
    }
    worst_exit = EXIT_ERROR;
    return 0;
}

static int fail(const char *path, int line, const char *what) {
    fprintf(stderr, "system_host: %s:%d: %s\n", path, line, what);
    return 0;
}

static int type_code(const char *text) {
    if (strcmp(text, "R") == 0) return REAL;
    if (strcmp(text, "I") == 0) return INTEGER;
    if (strcmp(text, "B") == 0) return BOOLEAN;
    return -1;
}

static int find_real_output(const Component *c, fmi2ValueReference vr, size_t *position) {
    for (size_t k = 0; k < c->n_out[REAL]; k++)
        if (c->out_vr[REAL][k] == vr) {
            *position = k;
            return 1;
        }
    return 0;
}

static int parse_record(System *s, const char *path, int line, char *text) {
    char key[64], a[MAX_NAME], b[MAX_NAME], d[MAX_NAME], e[PATH_MAX], type[8];
    int index, other, header_version;
    unsigned vr, other_vr;
    if (sscanf(text, "%63s", key) != 1) return 1; /* blank line */
    if (strcmp(key, "gripforce-system") == 0) {
        if (sscanf(text, "%*s %d", &header_version) != 1 || header_version != 1)
            return fail(path, line, "unsupported description version");
    } else if (strcmp(key, "start_time") == 0) {
        if (sscanf(text, "%*s %lf", &s->start_time) != 1) return fail(path, line, "bad start_time");
    } else if (strcmp(key, "step_size") == 0) {
        if (sscanf(text, "%*s %lf", &s->step_size) != 1 || !(s->step_size > 0))
            return fail(path, line, "bad step_size");
    } else if (strcmp(key, "stop_time") == 0) {
        if (sscanf(text, "%*s %lf", &s->stop_time) != 1) return fail(path, line, "bad stop_time");
    } else if (strcmp(key, "n_steps") == 0) {
        if (sscanf(text, "%*s %ld", &s->n_steps) != 1 || s->n_steps < 0) return fail(path, line, "bad n_steps");
    } else if (strcmp(key, "component") == 0) {
        Component *c;
        if (s->n_components >= MAX_COMPONENTS) return fail(path, line, "too many components");
        if (sscanf(text, "%*s %255s %255s %255s %4095s", a, b, d, e) != 4)
            return fail(path, line, "expected: component <name> <modelIdentifier> <guid> <dir>");
        c = &s->components[s->n_components++];
        snprintf(c->name, sizeof c->name, "%s", a);
        snprintf(c->model_identifier, sizeof c->model_identifier, "%s", b);
        snprintf(c->guid, sizeof c->guid, "%s", d);
        snprintf(c->dir, sizeof c->dir, "%s", e);
    } else if (strcmp(key, "parameter") == 0) {
        Component *c;
        int t;
        size_t n;
        if (sscanf(text, "%*s %d %7s %u %255s", &index, type, &vr, a) != 4 || index < 0 ||
            index >= s->n_components || (t = type_code(type)) < 0)
            return fail(path, line, "expected: parameter <component> <R|I|B> <vr> <value>");
        c = &s->components[index];
        n = c->n_par[t];
        if (n >= MAX_VARS) return fail(path, line, "too many parameters");
        c->par_vr[t][n] = vr;
        if (t == REAL) c->par_real[n] = strtod(a, NULL);
        else if (t == INTEGER) c->par_int[n] = (fmi2Integer)strtol(a, NULL, 10);
        else c->par_bool[n] = strtol(a, NULL, 10) != 0 ? fmi2True : fmi2False;
        c->n_par[t]++;
    } else if (strcmp(key, "output") == 0) {
        Component *c;
        Column *col;
        int t;
        if (sscanf(text, "%*s %d %7s %u %255s", &index, type, &vr, a) != 4 || index < 0 ||
            index >= s->n_components || (t = type_code(type)) < 0)
            return fail(path, line, "expected: output <component> <R|I|B> <vr> <column>");
        c = &s->components[index];
        if (c->n_out[t] >= MAX_VARS || s->n_columns >= MAX_COMPONENTS * MAX_VARS)
            return fail(path, line, "too many outputs");
        col = &s->columns[s->n_columns++];
        col->component = index;
        col->type = t;
        col->position = c->n_out[t];
        snprintf(col->name, sizeof col->name, "%s", a);
        c->out_vr[t][c->n_out[t]++] = vr;
    } else if (strcmp(key, "connection") == 0) {
        Component *target;
        size_t position;
        if (sscanf(text, "%*s %d %u %d %u", &index, &vr, &other, &other_vr) != 4 || index < 0 ||
            index >= s->n_components || other < 0 || other >= s->n_components)
            return fail(path, line, "expected: connection <source> <vr> <target> <vr>");
        if (!find_real_output(&s->components[index], vr, &position))
            return fail(path, line, "connection source is not a Real output declared before");
        target = &s->components[other];
        if (target->n_in >= MAX_VARS) return fail(path, line, "too many inputs");
        target->in_vr[target->n_in] = other_vr;
        target->in_source[target->n_in] = index;
        target->in_position[target->n_in] = position;
        target->n_in++;
    } else {
        return fail(path, line, "unknown record");
    }
    return 1;
}

static int read_description(const char *path, System *s) {
    char text[MAX_LINE];
    int line = 0, ok = 1;
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "system_host: cannot open %s\n", path);
        return 0;
    }
    memset(s, 0, sizeof *s);
    s->n_steps = -1;
    while (ok && fgets(text, sizeof text, f)) {
        char *comment = strchr(text, '#');
        line++;
        if (comment) *comment = '\0';
        ok = parse_record(s, path, line, text);
    }
    fclose(f);
    if (ok && (s->n_components == 0 || s->n_steps < 0 || !(s->step_size > 0)))
        ok = fail(path, line, "incomplete description (components, step_size, n_steps)");
    return ok;
}

static int load(Component *c) {
    char path[PATH_MAX + 2 * MAX_NAME], who[MAX_NAME + 16];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", c->dir, c->model_identifier);
    c->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!c->library) {
        fprintf(stderr, "system_host: %s: dlopen failed: %s\n", c->name, dlerror());
        return 0;
    }
    snprintf(who, sizeof who, "system_host: %s", c->name);
    return resolve_api(c->library, who, &c->api);
}

static int instantiate(Component *c, const System *s) {
    static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    char uri[PATH_MAX + 16], who[MAX_NAME + 16];
    snprintf(who, sizeof who, "system_host: %s", c->name);
    if (!resource_uri(c->dir, who, uri, sizeof uri)) return 0;
    c->instance = c->api.instantiate(c->name, fmi2CoSimulation, c->guid, uri, &callbacks, fmi2False, fmi2False);
    fmi_calls++;
    if (!c->instance) {
        fprintf(stderr, "system_host: %s: fmi2Instantiate returned NULL\n", c->name);
        worst_exit = EXIT_ERROR;
        return 0;
    }
    return check(c, "fmi2SetupExperiment",
                 c->api.setupExperiment(c->instance, fmi2False, 0.0, s->start_time, fmi2True, s->stop_time), 0) &&
           check(c, "fmi2EnterInitializationMode", c->api.enterInitializationMode(c->instance), 0) &&
           (!c->n_par[REAL] || check(c, "fmi2SetReal",
                c->api.setReal(c->instance, c->par_vr[REAL], c->n_par[REAL], c->par_real), 0)) &&
           (!c->n_par[INTEGER] || check(c, "fmi2SetInteger",
                c->api.setInteger(c->instance, c->par_vr[INTEGER], c->n_par[INTEGER], c->par_int), 0)) &&
           (!c->n_par[BOOLEAN] || check(c, "fmi2SetBoolean",
                c->api.setBoolean(c->instance, c->par_vr[BOOLEAN], c->n_par[BOOLEAN], c->par_bool), 0));
}

static int read_outputs(Component *c) {
    return (!c->n_out[REAL] ||
            check(c, "fmi2GetReal", c->api.getReal(c->instance, c->out_vr[REAL], c->n_out[REAL], c->out_real), 0)) &&
           (!c->n_out[INTEGER] || check(c, "fmi2GetInteger",
                c->api.getInteger(c->instance, c->out_vr[INTEGER], c->n_out[INTEGER], c->out_int), 0)) &&
           (!c->n_out[BOOLEAN] || check(c, "fmi2GetBoolean",
                c->api.getBoolean(c->instance, c->out_vr[BOOLEAN], c->n_out[BOOLEAN], c->out_bool), 0));
}

static int apply_inputs(Component *c, const System *s) {
    if (!c->n_in) return 1;
    for (size_t k = 0; k < c->n_in; k++)
        c->in_value[k] = s->components[c->in_source[k]].out_real[c->in_position[k]];
    return check(c, "fmi2SetReal", c->api.setReal(c->instance, c->in_vr, c->n_in, c->in_value), 0);
}

static void print_header(const System *s) {
    fputs("time", stdout);
    for (size_t k = 0; k < s->n_columns; k++) printf(",%s", s->columns[k].name);
    fputc('\n', stdout);
}

static void print_row(const System *s, double t) {
    printf("%.17g", t);
    for (size_t k = 0; k < s->n_columns; k++) {
        const Column *col = &s->columns[k];
        const Component *c = &s->components[col->component];
        if (col->type == REAL) printf(",%.17g", c->out_real[col->position]);
        else if (col->type == INTEGER) printf(",%d", (int)c->out_int[col->position]);
        else printf(",%d", c->out_bool[col->position] ? 1 : 0);
    }
    fputc('\n', stdout);
}

static double now_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int initialize(System *s) {
    for (int i = 0; i < s->n_components; i++) {
        if (!instantiate(&s->components[i], s)) return 0;
        s->components[i].initialized = 1;
    }
    for (int i = 0; i < s->n_components; i++)
        if (!read_outputs(&s->components[i])) return 0;
    for (int i = 0; i < s->n_components; i++) {
        Component *c = &s->components[i];
        if (!apply_inputs(c, s) ||
            !check(c, "fmi2ExitInitializationMode", c->api.exitInitializationMode(c->instance), 0) ||
            !read_outputs(c))
            return 0;
    }
    return 1;
}

static int simulate(System *s, int quiet, int timing) {
    double started, elapsed;
    long calls_before;
    if (!quiet) {
        print_header(s);
        print_row(s, s->start_time);
    }
    started = now_seconds();
    calls_before = fmi_calls;
    for (long k = 0; k < s->n_steps; k++) {
        double t = s->start_time + k * s->step_size;
        for (int i = 0; i < s->n_components; i++) {
            Component *c = &s->components[i];
            if (!apply_inputs(c, s) ||
                !check(c, "fmi2DoStep", c->api.doStep(c->instance, t, s->step_size, fmi2True), 1) ||
                !read_outputs(c))
                return 0;
        }
        if (!quiet) print_row(s, s->start_time + (k + 1) * s->step_size);
    }
    elapsed = now_seconds() - started;
    if (timing && s->n_steps > 0)
        fprintf(stderr, "timing: %ld steps, %.3f us per step (%.3f us per FMI call)\n", s->n_steps,
                elapsed / s->n_steps * 1e6, elapsed / (double)(fmi_calls - calls_before) * 1e6);
    return 1;
}

int main(int argc, char **argv) {
    static System s;
    const char *path = NULL;
    int quiet = 0, timing = 0, ready = 1;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quiet") == 0) quiet = 1;
        else if (strcmp(argv[i], "--timing") == 0) timing = 1;
        else if (!path) path = argv[i];
        else path = NULL, i = argc;
    }
    if (!path) {
        fprintf(stderr, "usage: system_host [--timing] [--quiet] <system description file>\n");
        return EXIT_ERROR;
    }
    if (!read_description(path, &s)) return EXIT_ERROR;
    for (int i = 0; ready && i < s.n_components; i++) ready = load(&s.components[i]);
    if (ready && initialize(&s)) simulate(&s, quiet, timing);
    if (!ready) worst_exit = EXIT_ERROR;
    fflush(stdout);
    for (int i = 0; i < s.n_components; i++) {
        Component *c = &s.components[i];
        if (c->instance) {
            if (c->initialized) check(c, "fmi2Terminate", c->api.terminate(c->instance), 0);
            c->api.freeInstance(c->instance);
        }
    }
    /* The FMUs share one embedded Python interpreter: do not dlclose while others may use it. */
    return worst_exit;
}
