/*
 * Finding the Python the FMU runs on, and starting it where the host has none.
 *
 * 1. A process that already has Python (fmpy, any Python host) lends its interpreter.
 * 2. Otherwise the libpython recorded at build time is loaded with RTLD_GLOBAL (numpy's
 *    extension modules need its symbols), or the one named by $TC_ENV_LIBPYTHON.
 * 3. An interpreter that is not running yet is started isolated (the host's PYTHONPATH
 *    or PYTHONHOME must not send it to another Python), imitating the build's python
 *    executable (venv detection via pyvenv.cfg; override $TC_ENV_PYTHON), with the
 *    build's site-packages added. The GIL is released afterwards, so that every FMI call
 *    takes it with PyGILState_Ensure from whatever thread the host calls on.
 * It is never finalised: numpy and scipy do not survive a second initialisation, and a
 * host may still free instances from its exit handlers.
 */
#include "python_api.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "runtime_config.h"

PyApi tc_py;

static pthread_mutex_t load_lock = PTHREAD_MUTEX_INITIALIZER;
static int load_state = 0;          /* 0 not tried, 1 loaded, -1 failed (final) */
static char load_error[2048];

static int fail(const char* fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(load_error, sizeof load_error, fmt, ap);
    va_end(ap);
    return -1;
}

/* A libpython symbol from the process, else from the library we opened. */
static void* py_sym(void* lib, const char* name)
{
    void* f = dlsym(RTLD_DEFAULT, name);
    return f ? f : (lib ? dlsym(lib, name) : NULL);
}

static int start_interpreter(void* lib, int overridden)
{
    __typeof__(&PyConfig_InitIsolatedConfig) init_config = py_sym(lib, "PyConfig_InitIsolatedConfig");
    __typeof__(&PyConfig_SetBytesString) set_string = py_sym(lib, "PyConfig_SetBytesString");
    __typeof__(&Py_InitializeFromConfig) initialize = py_sym(lib, "Py_InitializeFromConfig");
    __typeof__(&PyConfig_Clear) clear_config = py_sym(lib, "PyConfig_Clear");
    __typeof__(&PyStatus_Exception) is_exception = py_sym(lib, "PyStatus_Exception");
    __typeof__(&PyRun_SimpleString) run = py_sym(lib, "PyRun_SimpleString");
    __typeof__(&PyEval_SaveThread) save_thread = py_sym(lib, "PyEval_SaveThread");
    if (!init_config || !set_string || !initialize || !clear_config || !is_exception || !run || !save_thread)
        return fail("libpython lacks the PyConfig API (Python >= 3.8 needed)");

    const char* exe = getenv(TC_ENV_PYTHON);
    if (!exe || !*exe) exe = TC_PYTHON_EXE;

    PyConfig config;
    init_config(&config);
    config.install_signal_handlers = 0;    /* the host's signals stay the host's */
    PyStatus st = set_string(&config, &config.program_name, exe);
    if (!is_exception(st)) st = initialize(&config);
    clear_config(&config);
    if (is_exception(st))
        return fail("Python initialisation failed for %s: %s", exe, st.err_msg ? st.err_msg : "unknown error");

    /* the build's site-packages (and their .pth files); not when the user chose another Python */
    if (!overridden && run(TC_SITE_CODE) != 0)
        fprintf(stderr, "%s: could not add the build's site-packages to sys.path\n", TC_MODEL);
    save_thread();
    return 0;
}

static int resolve_api(void* lib)
{
#define RESOLVE(name) \
    if (!(*(void**)&tc_py.p_##name = py_sym(lib, #name))) return fail("the Python runtime lacks %s", #name);
    PY_API(RESOLVE)
#undef RESOLVE
    *(void**)&tc_py.is_finalizing = py_sym(lib, "Py_IsFinalizing");
    if (!tc_py.is_finalizing) *(void**)&tc_py.is_finalizing = py_sym(lib, "_Py_IsFinalizing");
    return 0;
}

static int load_python(void)
{
    void* lib = NULL;
    int overridden = getenv(TC_ENV_PYTHON) && *getenv(TC_ENV_PYTHON);
    if (!dlsym(RTLD_DEFAULT, "Py_IsInitialized")) {
        const char* path = getenv(TC_ENV_LIBPYTHON);
        if (!path || !*path) path = TC_LIBPYTHON;
        lib = dlopen(path, RTLD_NOW | RTLD_GLOBAL);
        if (!lib)
            return fail("cannot load the Python runtime %s (%s); set %s to the libpython%s.so of a Python "
                        "with numpy and scipy", path, dlerror(), TC_ENV_LIBPYTHON, TC_PY_VERSION);
    }
    if (resolve_api(lib) != 0) return -1;
    const char* version = PY(Py_GetVersion)();
    if (strncmp(version, TC_PY_VERSION ".", strlen(TC_PY_VERSION) + 1) != 0)
        return fail("this FMU was built for Python %s but the process runs Python %.20s", TC_PY_VERSION, version);
    if (!PY(Py_IsInitialized)()) return start_interpreter(lib, overridden);
    return 0;
}

int tc_python_load(const char** why)
{
    pthread_mutex_lock(&load_lock);
    if (load_state == 0) load_state = load_python() == 0 ? 1 : -1;
    int ok = load_state == 1;
    pthread_mutex_unlock(&load_lock);
    if (!ok && why) *why = load_error;
    return ok ? 0 : -1;
}

int tc_python_usable(void)
{
    if (load_state != 1 || !PY(Py_IsInitialized)()) return 0;
    return !(tc_py.is_finalizing && tc_py.is_finalizing());
}
