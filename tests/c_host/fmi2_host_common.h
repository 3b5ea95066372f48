/* Shared by the C hosts fmi2_host.c and system_host.c: status names, the FMI logger and the
 * table of FMI functions resolved from an FMU's library. */
#ifndef FMI2_HOST_COMMON_H
#define FMI2_HOST_COMMON_H

#include <dlfcn.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2FunctionTypes.h"

static const char *status_name(fmi2Status status) {
    switch (status) {
    case fmi2OK: return "fmi2OK";
    case fmi2Warning: return "fmi2Warning";
    case fmi2Discard: return "fmi2Discard";
    case fmi2Error: return "fmi2Error";
    case fmi2Fatal: return "fmi2Fatal";
    case fmi2Pending: return "fmi2Pending";
    }
    return "unknown fmi2Status";
}

/* fmi2CallbackLogger: every FMU log message on stderr, "[instance] status category: message". */
static void logger(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)env;
    fprintf(stderr, "[%s] %s %s: ", instance_name ? instance_name : "?", status_name(status),
            category ? category : "");
    va_start(args, message);
    vfprintf(stderr, message ? message : "", args);
    va_end(args);
    fputc('\n', stderr);
}

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2SetBooleanTYPE *setBoolean;
    fmi2GetRealTYPE *getReal;
    fmi2GetIntegerTYPE *getInteger;
    fmi2GetBooleanTYPE *getBoolean;
    fmi2DoStepTYPE *doStep;
} Fmi2Api;

static void *resolve_symbol(void *library, const char *who, const char *name, int *ok) {
    void *symbol = dlsym(library, name);
    if (!symbol) {
        fprintf(stderr, "%s: dlsym(%s) failed: %s\n", who, name, dlerror());
        *ok = 0;
    }
    return symbol;
}

/* Every function of Fmi2Api from ``library``; 0 (after a message naming ``who``) if one is missing. */
static int resolve_api(void *library, const char *who, Fmi2Api *api) {
    int ok = 1;
#define RESOLVE(field, type, name) api->field = (type *)resolve_symbol(library, who, name, &ok)
    RESOLVE(instantiate, fmi2InstantiateTYPE, "fmi2Instantiate");
    RESOLVE(freeInstance, fmi2FreeInstanceTYPE, "fmi2FreeInstance");
    RESOLVE(setupExperiment, fmi2SetupExperimentTYPE, "fmi2SetupExperiment");
    RESOLVE(enterInitializationMode, fmi2EnterInitializationModeTYPE, "fmi2EnterInitializationMode");
    RESOLVE(exitInitializationMode, fmi2ExitInitializationModeTYPE, "fmi2ExitInitializationMode");
    RESOLVE(terminate, fmi2TerminateTYPE, "fmi2Terminate");
    RESOLVE(setReal, fmi2SetRealTYPE, "fmi2SetReal");
    RESOLVE(setInteger, fmi2SetIntegerTYPE, "fmi2SetInteger");
    RESOLVE(setBoolean, fmi2SetBooleanTYPE, "fmi2SetBoolean");
    RESOLVE(getReal, fmi2GetRealTYPE, "fmi2GetReal");
    RESOLVE(getInteger, fmi2GetIntegerTYPE, "fmi2GetInteger");
    RESOLVE(getBoolean, fmi2GetBooleanTYPE, "fmi2GetBoolean");
    RESOLVE(doStep, fmi2DoStepTYPE, "fmi2DoStep");
#undef RESOLVE
    return ok;
}

/* The file:// URI of ``dir``/resources as an absolute path; 0 (after a message) if it does not exist. */
static int resource_uri(const char *dir, const char *who, char *uri, size_t size) {
    char resources[PATH_MAX + 16], absolute[PATH_MAX];
    snprintf(resources, sizeof resources, "%s/resources", dir);
    if (!realpath(resources, absolute)) {
        fprintf(stderr, "%s: cannot resolve %s\n", who, resources);
        return 0;
    }
    snprintf(uri, size, "file://%s", absolute);
    return 1;
}

#endif
