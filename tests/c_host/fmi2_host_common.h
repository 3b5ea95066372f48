/* Shared by the C hosts fmi2_host.c and system_host.c: status names and the FMI logger. */
#ifndef FMI2_HOST_COMMON_H
#define FMI2_HOST_COMMON_H

#include <stdarg.h>
#include <stdio.h>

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

#endif
