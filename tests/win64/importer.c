/* A minimal FMI 2.0 Co-Simulation importer: loads the FMU's binary, runs one experiment at a
 * fixed communication step and prints the chosen Real outputs at its end.
 *
 * python/tests/test_platforms.py cross-compiles it with x86_64-w64-mingw32-gcc and runs it under
 * Wine on the FMU's binaries/win64 DLL, and builds it with the host's cc for binaries/linux64
 * too, so that the importer itself is checked against FMPy on the same binary. It declares the
 * few FMI types it uses itself, so it needs no headers but the C library's and the platform's.
 *
 * usage: importer LIBRARY GUID RESOURCE_URI STOP_TIME STEP [SET...] -- VR...
 *   SET is TVR=VALUE, T one of r (Real), i (Integer), b (Boolean, 0 or 1), s (String):
 *   a start value set before fmi2EnterInitializationMode, e.g. r41=0.1.
 *   Each VR after -- is a Real whose value at STOP_TIME is printed, one "VR VALUE" per line,
 *   VALUE with 17 significant digits (an IEEE double's round trip).
 * Exit status 0 when every call returned fmi2OK, else 1 with the failing call on stderr.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE Library;
static Library open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(Library library, const char *name)
{
    return (void *)GetProcAddress(library, name);
}
static void close_library(Library library) { FreeLibrary(library); }
static void print_load_error(const char *path)
{
    fprintf(stderr, "importer: cannot load %s (error %lu)\n", path, (unsigned long)GetLastError());
}
#else
#include <dlfcn.h>
typedef void *Library;
static Library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(Library library, const char *name) { return dlsym(library, name); }
static void close_library(Library library) { dlclose(library); }
static void print_load_error(const char *path)
{
    fprintf(stderr, "importer: cannot load %s: %s\n", path, dlerror());
}
#endif

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;

typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                      fmi2Boolean, fmi2Real);
typedef fmi2Status (*Mode)(fmi2Component);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t,
                                 const fmi2Integer *);
typedef fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference *, size_t,
                                 const fmi2Boolean *);
typedef fmi2Status (*SetString)(fmi2Component, const fmi2ValueReference *, size_t,
                                const fmi2String *);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    va_list args;
    (void)env;
    fprintf(stderr, "[%s] %d %s: ", instance ? instance : "", (int)status,
            category ? category : "");
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

static int check(fmi2Status status, const char *call)
{
    if (status != fmi2OK) {
        fprintf(stderr, "importer: %s returned status %d\n", call, (int)status);
        return 0;
    }
    return 1;
}

static void *need(Library library, const char *name)
{
    void *f = symbol(library, name);
    if (!f) {
        fprintf(stderr, "importer: the library does not export %s\n", name);
        exit(1);
    }
    return f;
}

int main(int argc, char **argv)
{
    Library library;
    fmi2Component c;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    double stop, step, t = 0.0;
    long n, steps;
    int i, first_output = 0, ok = 1;

    if (argc < 7) {
        fprintf(stderr,
                "usage: importer LIBRARY GUID RESOURCE_URI STOP_TIME STEP [SET...] -- VR...\n");
        return 2;
    }
    for (i = 6; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0) {
            first_output = i + 1;
            break;
        }
    }
    if (first_output == 0) {
        fprintf(stderr, "importer: no -- before the outputs\n");
        return 2;
    }
    stop = strtod(argv[4], NULL);
    step = strtod(argv[5], NULL);

    library = open_library(argv[1]);
    if (!library) {
        print_load_error(argv[1]);
        return 1;
    }
    {
        Instantiate instantiate = (Instantiate)need(library, "fmi2Instantiate");
        FreeInstance free_instance = (FreeInstance)need(library, "fmi2FreeInstance");
        SetupExperiment setup = (SetupExperiment)need(library, "fmi2SetupExperiment");
        Mode enter = (Mode)need(library, "fmi2EnterInitializationMode");
        Mode exit_init = (Mode)need(library, "fmi2ExitInitializationMode");
        Mode terminate = (Mode)need(library, "fmi2Terminate");
        SetReal set_real = (SetReal)need(library, "fmi2SetReal");
        SetInteger set_integer = (SetInteger)need(library, "fmi2SetInteger");
        SetBoolean set_boolean = (SetBoolean)need(library, "fmi2SetBoolean");
        SetString set_string = (SetString)need(library, "fmi2SetString");
        GetReal get_real = (GetReal)need(library, "fmi2GetReal");
        DoStep do_step = (DoStep)need(library, "fmi2DoStep");

        c = instantiate("importer", fmi2CoSimulation, argv[2], argv[3], &callbacks, 0, 0);
        if (!c) {
            fprintf(stderr, "importer: fmi2Instantiate returned NULL\n");
            return 1;
        }
        ok = check(setup(c, 0, 0.0, 0.0, 1, stop), "fmi2SetupExperiment");
        for (i = 6; ok && i < first_output - 1; i++) {
            const char *arg = argv[i];
            const char *value = strchr(arg, '=');
            fmi2ValueReference vr = (fmi2ValueReference)strtoul(arg + 1, NULL, 10);
            if (!value) {
                fprintf(stderr, "importer: %s is not TVR=VALUE\n", arg);
                return 2;
            }
            value++;
            switch (arg[0]) {
            case 'r': {
                fmi2Real x = strtod(value, NULL);
                ok = check(set_real(c, &vr, 1, &x), "fmi2SetReal");
                break;
            }
            case 'i': {
                fmi2Integer x = (fmi2Integer)strtol(value, NULL, 10);
                ok = check(set_integer(c, &vr, 1, &x), "fmi2SetInteger");
                break;
            }
            case 'b': {
                fmi2Boolean x = (fmi2Boolean)strtol(value, NULL, 10);
                ok = check(set_boolean(c, &vr, 1, &x), "fmi2SetBoolean");
                break;
            }
            case 's': {
                fmi2String x = value;
                ok = check(set_string(c, &vr, 1, &x), "fmi2SetString");
                break;
            }
            default:
                fprintf(stderr, "importer: %s: the type must be r, i, b or s\n", arg);
                return 2;
            }
        }
        ok = ok && check(enter(c), "fmi2EnterInitializationMode");
        ok = ok && check(exit_init(c), "fmi2ExitInitializationMode");
        /* The n-th communication point is n * step, as FMPy computes it, not a running sum. */
        steps = (long)(stop / step + 0.5);
        for (n = 0; ok && n < steps; n++) {
            ok = check(do_step(c, t, (double)(n + 1) * step - t, 1), "fmi2DoStep");
            t = (double)(n + 1) * step;
        }
        for (i = first_output; ok && i < argc; i++) {
            fmi2ValueReference vr = (fmi2ValueReference)strtoul(argv[i], NULL, 10);
            fmi2Real x;
            ok = check(get_real(c, &vr, 1, &x), "fmi2GetReal");
            if (ok) {
                printf("%u %.17g\n", vr, x);
            }
        }
        ok = ok && check(terminate(c), "fmi2Terminate");
        free_instance(c);
    }
    close_library(library);
    return ok ? 0 : 1;
}
