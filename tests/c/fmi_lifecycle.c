/*
 * A plain C importer of an FMI 2.0 Co-Simulation binary, for running an FMU's whole life cycle
 * under valgrind memcheck (tests/python/test_memory.py builds and runs it).
 *
 *   fmi_lifecycle LIB.so GUID [-p VR=X]... [-i VR=X]... [-o VR]... [-s VR=TEXT]...
 *                 [-n STEPS] [--panic VR]
 *
 *   -p  Real parameter set in initialization mode     -i  Real input set before every step
 *   -o  Real output read after every step             -s  String parameter set and read back
 *   -n  steps per run (default 1000)                  --panic  Integer parameter that makes
 *       the model panic at that step count (the Probe FMU): its panic path is run as well.
 *
 * What it does: instantiate with bad arguments (wrong GUID, NULL callbacks, NULL name: NULL
 * expected), then instantiate, set up, initialize, set parameters, run STEPS steps, take an
 * FMU state, serialize it, deserialize it, restore it, deserialize corrupted bytes (fmi2Error
 * expected) and reset, hit an unknown value reference (fmi2Error expected) and reset, rerun
 * STEPS steps, terminate, free; optionally the panic path (fmi2Fatal, then free); dlclose.
 * Exit code 0 when every call returned what it should. The logger formats every message with
 * vsnprintf and no arguments, as a printf-style importer does (an unescaped % would read
 * garbage arguments, which memcheck reports).
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "driver_common.h"

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef char fmi2Byte;
typedef int fmi2Status;
enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending };
enum { fmi2ModelExchange, fmi2CoSimulation };
#define fmi2True 1
#define fmi2False 0

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*InstantiateFn)(fmi2String, int, fmi2String, fmi2String,
                                       const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstanceFn)(fmi2Component);
typedef fmi2Status (*SetDebugLoggingFn)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
typedef fmi2Status (*SetupExperimentFn)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                        fmi2Boolean, fmi2Real);
typedef fmi2Status (*ComponentFn)(fmi2Component);
typedef fmi2Status (*GetRealFn)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
typedef fmi2Status (*SetRealFn)(fmi2Component, const fmi2ValueReference[], size_t,
                                const fmi2Real[]);
typedef fmi2Status (*SetIntegerFn)(fmi2Component, const fmi2ValueReference[], size_t,
                                   const fmi2Integer[]);
typedef fmi2Status (*GetStringFn)(fmi2Component, const fmi2ValueReference[], size_t,
                                  fmi2String[]);
typedef fmi2Status (*SetStringFn)(fmi2Component, const fmi2ValueReference[], size_t,
                                  const fmi2String[]);
typedef fmi2Status (*GetFMUstateFn)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*SetFMUstateFn)(fmi2Component, fmi2FMUstate);
typedef fmi2Status (*SerializedSizeFn)(fmi2Component, fmi2FMUstate, size_t *);
typedef fmi2Status (*SerializeFn)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
typedef fmi2Status (*DeSerializeFn)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
typedef fmi2Status (*DoStepFn)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef fmi2Status (*GetRealStatusFn)(fmi2Component, int, fmi2Real *);

static struct {
    InstantiateFn Instantiate;
    FreeInstanceFn FreeInstance;
    SetDebugLoggingFn SetDebugLogging;
    SetupExperimentFn SetupExperiment;
    ComponentFn EnterInitializationMode, ExitInitializationMode, Terminate, Reset;
    GetRealFn GetReal;
    SetRealFn SetReal;
    SetIntegerFn SetInteger;
    GetStringFn GetString;
    SetStringFn SetString;
    GetFMUstateFn GetFMUstate;
    SetFMUstateFn SetFMUstate;
    GetFMUstateFn FreeFMUstate;
    SerializedSizeFn SerializedFMUstateSize;
    SerializeFn SerializeFMUstate;
    DeSerializeFn DeSerializeFMUstate;
    DoStepFn DoStep;
    GetRealStatusFn GetRealStatus;
} F;

#define MAXV 64
static fmi2ValueReference par_vr[MAXV], in_vr[MAXV], out_vr[MAXV], str_vr[MAXV];
static fmi2Real par_x[MAXV], in_x[MAXV], out_x[MAXV];
static const char *str_x[MAXV];
static size_t n_par, n_in, n_out, n_str;
static long steps = 1000;
static long panic_vr = -1;
static unsigned long messages;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char buf[2048];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap); /* printf-style: the FMU must escape every % */
    va_end(ap);
    messages++;
    if (env != (void *)&messages) {
        fprintf(stderr, "logger: wrong componentEnvironment\n");
        failures++;
    }
    if (getenv("FMI_LIFECYCLE_VERBOSE"))
        fprintf(stderr, "[%s] %d %s: %s\n", name, status, category, buf);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &messages};



static void run(fmi2Component c, double *t, long n) {
    for (long k = 0; k < n; k++) {
        if (n_in) EXPECT(F.SetReal(c, in_vr, n_in, in_x), fmi2OK);
        fmi2Status st = F.DoStep(c, *t, 1e-3, fmi2True);
        if (st > fmi2Warning) {
            fprintf(stderr, "fmi2DoStep at t = %g returned %d\n", *t, st);
            failures++;
            return;
        }
        *t += 1e-3;
        if (n_out) EXPECT(F.GetReal(c, out_vr, n_out, out_x), fmi2OK);
    }
}

static void start(fmi2Component c, double *t) {
    EXPECT(F.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, 100.0), fmi2OK);
    EXPECT(F.EnterInitializationMode(c), fmi2OK);
    if (n_par) EXPECT(F.SetReal(c, par_vr, n_par, par_x), fmi2OK);
    if (n_in) EXPECT(F.SetReal(c, in_vr, n_in, in_x), fmi2OK);
    if (n_str) EXPECT(F.SetString(c, str_vr, n_str, str_x), fmi2OK);
    if (n_out) EXPECT(F.GetReal(c, out_vr, n_out, out_x), fmi2OK);
    EXPECT(F.ExitInitializationMode(c), fmi2OK);
    *t = 0.0;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s LIB.so GUID [options]\n", argv[0]);
        return 2;
    }
    const char *path = argv[1], *guid = argv[2];
    for (int a = 3; a < argc; a++) {
        const char *rest;
        fmi2ValueReference vr;
        if (!strcmp(argv[a], "-p") && a + 1 < argc && parse_pair(argv[a + 1], &vr, &rest)) {
            par_vr[n_par] = vr, par_x[n_par++] = atof(rest), a++;
        } else if (!strcmp(argv[a], "-i") && a + 1 < argc && parse_pair(argv[a + 1], &vr, &rest)) {
            in_vr[n_in] = vr, in_x[n_in++] = atof(rest), a++;
        } else if (!strcmp(argv[a], "-s") && a + 1 < argc && parse_pair(argv[a + 1], &vr, &rest)) {
            str_vr[n_str] = vr, str_x[n_str++] = rest, a++;
        } else if (!strcmp(argv[a], "-o") && a + 1 < argc) {
            out_vr[n_out++] = (fmi2ValueReference)strtoul(argv[++a], NULL, 10);
        } else if (!strcmp(argv[a], "-n") && a + 1 < argc) {
            steps = strtol(argv[++a], NULL, 10);
        } else if (!strcmp(argv[a], "--panic") && a + 1 < argc) {
            panic_vr = strtol(argv[++a], NULL, 10);
        } else {
            fprintf(stderr, "bad argument %s\n", argv[a]);
            return 2;
        }
        if (n_par >= MAXV || n_in >= MAXV || n_out >= MAXV || n_str >= MAXV) return 2;
    }

    void *lib = load_library(path);
    if (!lib)
        return 2;
    F.Instantiate = (InstantiateFn)symbol(lib, path, "fmi2Instantiate");
    F.FreeInstance = (FreeInstanceFn)symbol(lib, path, "fmi2FreeInstance");
    F.SetDebugLogging = (SetDebugLoggingFn)symbol(lib, path, "fmi2SetDebugLogging");
    F.SetupExperiment = (SetupExperimentFn)symbol(lib, path, "fmi2SetupExperiment");
    F.EnterInitializationMode = (ComponentFn)symbol(lib, path, "fmi2EnterInitializationMode");
    F.ExitInitializationMode = (ComponentFn)symbol(lib, path, "fmi2ExitInitializationMode");
    F.Terminate = (ComponentFn)symbol(lib, path, "fmi2Terminate");
    F.Reset = (ComponentFn)symbol(lib, path, "fmi2Reset");
    F.GetReal = (GetRealFn)symbol(lib, path, "fmi2GetReal");
    F.SetReal = (SetRealFn)symbol(lib, path, "fmi2SetReal");
    F.SetInteger = (SetIntegerFn)symbol(lib, path, "fmi2SetInteger");
    F.GetString = (GetStringFn)symbol(lib, path, "fmi2GetString");
    F.SetString = (SetStringFn)symbol(lib, path, "fmi2SetString");
    F.GetFMUstate = (GetFMUstateFn)symbol(lib, path, "fmi2GetFMUstate");
    F.SetFMUstate = (SetFMUstateFn)symbol(lib, path, "fmi2SetFMUstate");
    F.FreeFMUstate = (GetFMUstateFn)symbol(lib, path, "fmi2FreeFMUstate");
    F.SerializedFMUstateSize = (SerializedSizeFn)symbol(lib, path, "fmi2SerializedFMUstateSize");
    F.SerializeFMUstate = (SerializeFn)symbol(lib, path, "fmi2SerializeFMUstate");
    F.DeSerializeFMUstate = (DeSerializeFn)symbol(lib, path, "fmi2DeSerializeFMUstate");
    F.DoStep = (DoStepFn)symbol(lib, path, "fmi2DoStep");
    F.GetRealStatus = (GetRealStatusFn)symbol(lib, path, "fmi2GetRealStatus");

    /* error paths of fmi2Instantiate: each must give NULL and leak nothing; fmi2ModelExchange is
       one only for an FMU without Model Exchange (the plant has it since issue 18: it exports
       fmi2GetDerivatives, and its ME instance is flown by tests/me_hardening.rs) */
    const int offers_me = dlsym(lib, "fmi2GetDerivatives") != NULL;
    const fmi2CallbackFunctions no_mem = {logger, NULL, NULL, NULL, &messages};
    if (F.Instantiate("bad", fmi2CoSimulation, "{not-the-guid}", "", &callbacks, 0, 1) ||
        F.Instantiate("bad", fmi2CoSimulation, guid, "", NULL, 0, 1) ||
        F.Instantiate(NULL, fmi2CoSimulation, guid, "", &callbacks, 0, 1) ||
        (!offers_me && F.Instantiate("bad", fmi2ModelExchange, guid, "", &callbacks, 0, 1)) ||
        F.Instantiate("bad", fmi2CoSimulation, guid, "", &no_mem, 0, 1) ||
        F.Instantiate("bad", fmi2CoSimulation, guid, "http://x", &callbacks, 0, 1)) {
        fprintf(stderr, "fmi2Instantiate accepted an invalid argument\n");
        failures++;
    }

    fmi2Component c = F.Instantiate("lifecycle", fmi2CoSimulation, guid,
                                    "file:///tmp/fmi_lifecycle", &callbacks, 0, fmi2True);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate failed\n");
        return 1;
    }
    EXPECT(F.SetDebugLogging(c, fmi2True, 0, NULL), fmi2OK);
    double t;
    start(c, &t);
    run(c, &t, steps);

    /* FMU states: get, serialize, deserialize, restore */
    fmi2FMUstate s1 = NULL, s2 = NULL, s3 = NULL;
    EXPECT(F.GetFMUstate(c, &s1), fmi2OK);
    size_t size = 0;
    EXPECT(F.SerializedFMUstateSize(c, s1, &size), fmi2OK);
    fmi2Byte *bytes = malloc(size);
    EXPECT(F.SerializeFMUstate(c, s1, bytes, size), fmi2OK);
    EXPECT(F.DeSerializeFMUstate(c, bytes, size, &s2), fmi2OK);
    double t1 = t;
    run(c, &t, 10);
    EXPECT(F.SetFMUstate(c, s2), fmi2OK);
    t = t1;
    run(c, &t, 10);
    EXPECT(F.GetFMUstate(c, &s1), fmi2OK); /* reuses s1 */
    EXPECT(F.DeSerializeFMUstate(c, bytes, size, &s2), fmi2OK); /* into the existing s2 */
    EXPECT(F.SetFMUstate(c, s1), fmi2OK);
    bytes[size / 2] ^= 0x5a; /* corrupted: the checksum refuses it */
    EXPECT(F.DeSerializeFMUstate(c, bytes, size, &s3), fmi2Error);
    free(bytes);
    EXPECT(F.FreeFMUstate(c, &s1), fmi2OK);
    EXPECT(F.FreeFMUstate(c, &s2), fmi2OK);
    EXPECT(F.FreeFMUstate(c, &s3), fmi2OK); /* NULL: nothing to free */
    if (s1 || s2) {
        fprintf(stderr, "fmi2FreeFMUstate did not clear the handle\n");
        failures++;
    }

    /* error path: unknown value reference, then reset and rerun */
    EXPECT(F.Reset(c), fmi2OK);
    start(c, &t);
    fmi2ValueReference bad = 100000;
    fmi2Real v;
    EXPECT(F.GetReal(c, &bad, 1, &v), fmi2Error);
    EXPECT(F.Reset(c), fmi2OK);
    start(c, &t);
    run(c, &t, steps);
    if (n_str) {
        fmi2String got[MAXV];
        EXPECT(F.GetString(c, str_vr, n_str, got), fmi2OK);
        for (size_t i = 0; i < n_str; i++)
            if (strcmp(got[i], str_x[i])) {
                fprintf(stderr, "fmi2GetString: \"%s\" != \"%s\"\n", got[i], str_x[i]);
                failures++;
            }
    }
    fmi2Real last = -1;
    EXPECT(F.GetRealStatus(c, 2 /* fmi2LastSuccessfulTime */, &last), fmi2OK);
    EXPECT(F.Terminate(c), fmi2OK);
    F.FreeInstance(c);

    /* the panic path: a panic inside fmi2DoStep becomes fmi2Fatal; the instance can only be freed */
    if (panic_vr >= 0) {
        fmi2Component p = F.Instantiate("panic", fmi2CoSimulation, guid, "", &callbacks, 0, 1);
        if (!p) return 1;
        fmi2ValueReference pvr = (fmi2ValueReference)panic_vr;
        fmi2Integer at = 3;
        EXPECT(F.SetupExperiment(p, 0, 0, 0, 0, 0), fmi2OK);
        EXPECT(F.EnterInitializationMode(p), fmi2OK);
        EXPECT(F.SetInteger(p, &pvr, 1, &at), fmi2OK);
        EXPECT(F.ExitInitializationMode(p), fmi2OK);
        fmi2Status st = fmi2OK;
        t = 0;
        for (int k = 0; k < 10 && st == fmi2OK; k++, t += 1e-3) st = F.DoStep(p, t, 1e-3, 1);
        if (st != fmi2Fatal) {
            fprintf(stderr, "the forced panic gave %d, expected fmi2Fatal\n", st);
            failures++;
        }
        EXPECT(F.DoStep(p, t, 1e-3, 1), fmi2Error);
        F.FreeInstance(p);
    }

    if (dlclose(lib)) {
        fprintf(stderr, "dlclose: %s\n", dlerror());
        failures++;
    }
    printf("fmi_lifecycle: %s: %ld steps x 2, %lu log messages, %d failures\n", path, steps,
           messages, failures);
    return failures ? 1 : 0;
}
