/*
 * Loaded as a NEEDED dependency of a pythonfmu FMU library, next to libpython.
 * 1. Promotes the already loaded libpython to global symbol scope, so that stdlib extension
 *    modules (in lib-dynload, not linked to libpython) resolve the Python C API when a
 *    host that is not a Python process dlopens the FMU with RTLD_LOCAL.
 * 2. If Python is not initialized yet and PYTHONHOME is unset, sets the Python home to the
 *    building installation, so a foreign `python3` on PATH cannot redirect the stdlib search.
 * Compile with -DPYGLOBAL_LIBPYTHON='"libpython3.X.so.1.0"' -DPYGLOBAL_HOME='L"/prefix"'.
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <wchar.h>

#if !defined(PYGLOBAL_LIBPYTHON) || !defined(PYGLOBAL_HOME)
#error "define PYGLOBAL_LIBPYTHON (soname of libpython) and PYGLOBAL_HOME (wide string prefix)"
#endif

typedef int (*is_initialized_fn)(void);
typedef void (*set_python_home_fn)(const wchar_t *);

static const wchar_t python_home[] = PYGLOBAL_HOME;

static void pin_python_home(void *libpython) {
    is_initialized_fn is_initialized = (is_initialized_fn)dlsym(libpython, "Py_IsInitialized");
    set_python_home_fn set_python_home = (set_python_home_fn)dlsym(libpython, "Py_SetPythonHome");
    const char *env_home = getenv("PYTHONHOME");
    if (!is_initialized || !set_python_home || is_initialized()) return;
    if (env_home && *env_home) return;
    set_python_home(python_home);
}

__attribute__((constructor)) static void pyglobal_init(void) {
    void *libpython = dlopen(PYGLOBAL_LIBPYTHON, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
    if (!libpython) {
        fprintf(stderr, "pyglobal shim: cannot promote %s: %s\n", PYGLOBAL_LIBPYTHON, dlerror());
        return;
    }
    pin_python_home(libpython);
}
