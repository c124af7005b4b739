/*
 * A plain C importer of an FMI 3.0 Co-Simulation binary, for running an FMU's whole life cycle
 * under valgrind memcheck (tests/python/test_memory.py builds and runs it); the FMI 3.0 twin of
 * fmi_lifecycle.c.
 *
 *   fmi3_lifecycle LIB.so TOKEN -t TIME_VR [-p VR=X]... [-i VR=X]... [-o VR]... [-s VR=TEXT]...
 *                  [-n STEPS] [--panic VR]
 *
 *   -t  value reference of the independent variable `time` (read back and compared)
 *   -p  Float64 parameter set in initialization mode  -i  Float64 input set before every step
 *   -o  Float64 output read after every step          -s  String parameter set and read back
 *   -n  steps per run (default 1000)                  --panic  Int32 parameter that makes the
 *       model panic at that step count (the Probe FMU): its panic path is run as well.
 *
 * What it does: instantiate with bad arguments (wrong token, NULL name; Model Exchange and
 * Scheduled Execution, which these FMUs do not offer: NULL expected), then instantiate, enter
 * initialization (start time 0, stop time 100), set parameters, run STEPS steps (checking
 * fmi3DoStep's output arguments and `time`), call functions of what is not offered (Event Mode,
 * Configuration Mode, a type without variables: fmi3Error expected), take an FMU state,
 * serialize, deserialize, restore, deserialize corrupted bytes (fmi3Error expected), reset, hit
 * an unknown value reference (fmi3Error expected), reset, rerun STEPS steps, terminate, free;
 * optionally the panic path (fmi3Fatal, then fmi3Error, then free); dlclose.
 * Exit code 0 when every call returned what it should.
 */
#include <dlfcn.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "driver_common.h"

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef double fmi3Float64;
typedef float fmi3Float32;
typedef int32_t fmi3Int32;
typedef bool fmi3Boolean;
typedef const char *fmi3String;
typedef uint8_t fmi3Byte;
typedef int fmi3Status;
enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal };

typedef void (*LogFn)(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
typedef fmi3Instance (*InstantiateCSFn)(fmi3String, fmi3String, fmi3String, fmi3Boolean,
                                        fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                        const fmi3ValueReference[], size_t,
                                        fmi3InstanceEnvironment, LogFn, void *);
typedef fmi3Instance (*InstantiateMEFn)(fmi3String, fmi3String, fmi3String, fmi3Boolean,
                                        fmi3Boolean, fmi3InstanceEnvironment, LogFn);
typedef fmi3Instance (*InstantiateSEFn)(fmi3String, fmi3String, fmi3String, fmi3Boolean,
                                        fmi3Boolean, fmi3InstanceEnvironment, LogFn, void *,
                                        void *, void *);
typedef void (*FreeInstanceFn)(fmi3Instance);
typedef fmi3Status (*SetDebugLoggingFn)(fmi3Instance, fmi3Boolean, size_t, const fmi3String[]);
typedef fmi3Status (*EnterInitFn)(fmi3Instance, fmi3Boolean, fmi3Float64, fmi3Float64,
                                  fmi3Boolean, fmi3Float64);
typedef fmi3Status (*InstanceFn)(fmi3Instance);
typedef fmi3Status (*GetFloat64Fn)(fmi3Instance, const fmi3ValueReference[], size_t,
                                   fmi3Float64[], size_t);
typedef fmi3Status (*SetFloat64Fn)(fmi3Instance, const fmi3ValueReference[], size_t,
                                   const fmi3Float64[], size_t);
typedef fmi3Status (*GetFloat32Fn)(fmi3Instance, const fmi3ValueReference[], size_t,
                                   fmi3Float32[], size_t);
typedef fmi3Status (*SetInt32Fn)(fmi3Instance, const fmi3ValueReference[], size_t,
                                 const fmi3Int32[], size_t);
typedef fmi3Status (*GetStringFn)(fmi3Instance, const fmi3ValueReference[], size_t, fmi3String[],
                                  size_t);
typedef fmi3Status (*SetStringFn)(fmi3Instance, const fmi3ValueReference[], size_t,
                                  const fmi3String[], size_t);
typedef fmi3Status (*GetFMUStateFn)(fmi3Instance, fmi3FMUState *);
typedef fmi3Status (*SetFMUStateFn)(fmi3Instance, fmi3FMUState);
typedef fmi3Status (*SerializedSizeFn)(fmi3Instance, fmi3FMUState, size_t *);
typedef fmi3Status (*SerializeFn)(fmi3Instance, fmi3FMUState, fmi3Byte[], size_t);
typedef fmi3Status (*DeserializeFn)(fmi3Instance, const fmi3Byte[], size_t, fmi3FMUState *);
typedef fmi3Status (*DoStepFn)(fmi3Instance, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Boolean *,
                               fmi3Boolean *, fmi3Boolean *, fmi3Float64 *);
typedef fmi3Status (*UpdateDiscreteStatesFn)(fmi3Instance, fmi3Boolean *, fmi3Boolean *,
                                             fmi3Boolean *, fmi3Boolean *, fmi3Boolean *,
                                             fmi3Float64 *);

static struct {
    InstantiateCSFn InstantiateCoSimulation;
    InstantiateMEFn InstantiateModelExchange;
    InstantiateSEFn InstantiateScheduledExecution;
    FreeInstanceFn FreeInstance;
    SetDebugLoggingFn SetDebugLogging;
    EnterInitFn EnterInitializationMode;
    InstanceFn ExitInitializationMode, Terminate, Reset, EnterEventMode, EnterConfigurationMode;
    GetFloat64Fn GetFloat64;
    SetFloat64Fn SetFloat64;
    GetFloat32Fn GetFloat32;
    SetInt32Fn SetInt32;
    GetStringFn GetString;
    SetStringFn SetString;
    GetFMUStateFn GetFMUState, FreeFMUState;
    SetFMUStateFn SetFMUState;
    SerializedSizeFn SerializedFMUStateSize;
    SerializeFn SerializeFMUState;
    DeserializeFn DeserializeFMUState;
    DoStepFn DoStep;
    UpdateDiscreteStatesFn UpdateDiscreteStates;
} F;

#define MAXV 64
static fmi3ValueReference par_vr[MAXV], in_vr[MAXV], out_vr[MAXV], str_vr[MAXV], time_vr;
static fmi3Float64 par_x[MAXV], in_x[MAXV], out_x[MAXV];
static const char *str_x[MAXV];
static size_t n_par, n_in, n_out, n_str;
static long steps = 1000;
static long panic_vr = -1;
static int have_time;
static unsigned long messages;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    messages++;
    if (env != (void *)&messages) {
        fprintf(stderr, "logger: wrong instanceEnvironment\n");
        failures++;
    }
    if (!category || !message || strlen(message) == 0) {
        fprintf(stderr, "logger: empty category or message\n");
        failures++;
    }
    if (getenv("FMI_LIFECYCLE_VERBOSE"))
        fprintf(stderr, "%d %s: %s\n", status, category, message);
}



static fmi3Instance instantiate(const char *name, const char *token) {
    return F.InstantiateCoSimulation(name, token, "file:///tmp/fmi3_lifecycle/", false, true,
                                     false, false, NULL, 0, &messages, logger, NULL);
}

static void check_time(fmi3Instance c, double t) {
    fmi3Float64 now = -1.0;
    if (!have_time) return;
    EXPECT(F.GetFloat64(c, &time_vr, 1, &now, 1), fmi3OK);
    if (now != t) {
        fprintf(stderr, "time is %.17g, expected %.17g\n", now, t);
        failures++;
    }
}

static void run(fmi3Instance c, double *t, long n) {
    for (long k = 0; k < n; k++) {
        fmi3Boolean event = true, terminate = true, early = true;
        fmi3Float64 last = -1;
        if (n_in) EXPECT(F.SetFloat64(c, in_vr, n_in, in_x, n_in), fmi3OK);
        fmi3Status st = F.DoStep(c, *t, 1e-3, true, &event, &terminate, &early, &last);
        if (st > fmi3Warning) {
            fprintf(stderr, "fmi3DoStep at t = %g returned %d\n", *t, st);
            failures++;
            return;
        }
        if (event || terminate || early || last != *t + 1e-3) {
            fprintf(stderr, "fmi3DoStep at t = %g: output arguments %d %d %d %.17g\n", *t, event,
                    terminate, early, last);
            failures++;
        }
        *t += 1e-3;
        if (n_out) EXPECT(F.GetFloat64(c, out_vr, n_out, out_x, n_out), fmi3OK);
    }
    check_time(c, *t);
}

static void start(fmi3Instance c, double *t) {
    EXPECT(F.EnterInitializationMode(c, false, 0.0, 0.0, true, 100.0), fmi3OK);
    if (n_par) EXPECT(F.SetFloat64(c, par_vr, n_par, par_x, n_par), fmi3OK);
    if (n_in) EXPECT(F.SetFloat64(c, in_vr, n_in, in_x, n_in), fmi3OK);
    if (n_str) EXPECT(F.SetString(c, str_vr, n_str, str_x, n_str), fmi3OK);
    if (n_out) EXPECT(F.GetFloat64(c, out_vr, n_out, out_x, n_out), fmi3OK);
    EXPECT(F.ExitInitializationMode(c), fmi3OK);
    *t = 0.0;
    check_time(c, *t);
}

/* Functions of what these FMUs do not offer: each refused with fmi3Error, nothing changed. */
static void not_offered(fmi3Instance c) {
    fmi3Boolean a, b, d, e, g;
    fmi3Float64 next;
    fmi3Float32 f32;
    fmi3ValueReference vr0 = 0;
    EXPECT(F.EnterEventMode(c), fmi3Error);
    EXPECT(F.UpdateDiscreteStates(c, &a, &b, &d, &e, &g, &next), fmi3Error);
    EXPECT(F.EnterConfigurationMode(c), fmi3Error);
    EXPECT(F.GetFloat32(c, &vr0, 1, &f32, 1), fmi3Error);
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s LIB.so TOKEN [options]\n", argv[0]);
        return 2;
    }
    const char *path = argv[1], *token = argv[2];
    int offers_me = 0; /* --me: the FMU has Model Exchange (the plant, issue 18) */
    for (int a = 3; a < argc; a++) {
        const char *rest;
        fmi3ValueReference vr;
        if (!strcmp(argv[a], "-p") && a + 1 < argc && parse_pair(argv[a + 1], &vr, &rest)) {
            par_vr[n_par] = vr, par_x[n_par++] = atof(rest), a++;
        } else if (!strcmp(argv[a], "-i") && a + 1 < argc && parse_pair(argv[a + 1], &vr, &rest)) {
            in_vr[n_in] = vr, in_x[n_in++] = atof(rest), a++;
        } else if (!strcmp(argv[a], "-s") && a + 1 < argc && parse_pair(argv[a + 1], &vr, &rest)) {
            str_vr[n_str] = vr, str_x[n_str++] = rest, a++;
        } else if (!strcmp(argv[a], "-o") && a + 1 < argc) {
            out_vr[n_out++] = (fmi3ValueReference)strtoul(argv[++a], NULL, 10);
        } else if (!strcmp(argv[a], "-t") && a + 1 < argc) {
            time_vr = (fmi3ValueReference)strtoul(argv[++a], NULL, 10), have_time = 1;
        } else if (!strcmp(argv[a], "--me")) {
            offers_me = 1;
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
#define SYM(field, name) *(void **)(&F.field) = symbol(lib, path, name)
    SYM(InstantiateCoSimulation, "fmi3InstantiateCoSimulation");
    SYM(InstantiateModelExchange, "fmi3InstantiateModelExchange");
    SYM(InstantiateScheduledExecution, "fmi3InstantiateScheduledExecution");
    SYM(FreeInstance, "fmi3FreeInstance");
    SYM(SetDebugLogging, "fmi3SetDebugLogging");
    SYM(EnterInitializationMode, "fmi3EnterInitializationMode");
    SYM(ExitInitializationMode, "fmi3ExitInitializationMode");
    SYM(Terminate, "fmi3Terminate");
    SYM(Reset, "fmi3Reset");
    SYM(EnterEventMode, "fmi3EnterEventMode");
    SYM(EnterConfigurationMode, "fmi3EnterConfigurationMode");
    SYM(UpdateDiscreteStates, "fmi3UpdateDiscreteStates");
    SYM(GetFloat64, "fmi3GetFloat64");
    SYM(SetFloat64, "fmi3SetFloat64");
    SYM(GetFloat32, "fmi3GetFloat32");
    SYM(SetInt32, "fmi3SetInt32");
    SYM(GetString, "fmi3GetString");
    SYM(SetString, "fmi3SetString");
    SYM(GetFMUState, "fmi3GetFMUState");
    SYM(SetFMUState, "fmi3SetFMUState");
    SYM(FreeFMUState, "fmi3FreeFMUState");
    SYM(SerializedFMUStateSize, "fmi3SerializedFMUStateSize");
    SYM(SerializeFMUState, "fmi3SerializeFMUState");
    SYM(DeserializeFMUState, "fmi3DeserializeFMUState");
    SYM(DoStep, "fmi3DoStep");
#undef SYM

    /* error paths of instantiation: each must give NULL and leak nothing */
    if (F.InstantiateCoSimulation("bad", "{not-the-token}", "", false, true, false, false, NULL,
                                  0, &messages, logger, NULL) ||
        F.InstantiateCoSimulation(NULL, token, "", false, true, false, false, NULL, 0, &messages,
                                  logger, NULL) ||
        (!offers_me && F.InstantiateModelExchange("me", token, "", false, true, &messages, logger)) ||
        F.InstantiateScheduledExecution("se", token, "", false, true, &messages, logger, NULL,
                                        NULL, NULL)) {
        fprintf(stderr, "an instantiation that must fail returned an instance\n");
        failures++;
    }

    if (offers_me) { /* a valid instantiation there: it must succeed and free cleanly */
        fmi3Instance me = F.InstantiateModelExchange("me", token, "", false, true, &messages, logger);
        if (!me) {
            fprintf(stderr, "fmi3InstantiateModelExchange failed on an FMU with Model Exchange\n");
            failures++;
        } else {
            F.FreeInstance(me);
        }
    }

    fmi3Instance c = instantiate("lifecycle", token);
    if (!c) {
        fprintf(stderr, "fmi3InstantiateCoSimulation failed\n");
        return 1;
    }
    EXPECT(F.SetDebugLogging(c, true, 0, NULL), fmi3OK);
    double t;
    start(c, &t);
    run(c, &t, steps);
    not_offered(c);
    EXPECT(F.Reset(c), fmi3OK); /* the refusals moved nothing; a reset starts over cleanly */
    start(c, &t);
    run(c, &t, steps);

    /* FMU states: get, serialize, deserialize, restore */
    fmi3FMUState s1 = NULL, s2 = NULL, s3 = NULL;
    EXPECT(F.GetFMUState(c, &s1), fmi3OK);
    size_t size = 0;
    EXPECT(F.SerializedFMUStateSize(c, s1, &size), fmi3OK);
    fmi3Byte *bytes = malloc(size);
    EXPECT(F.SerializeFMUState(c, s1, bytes, size), fmi3OK);
    EXPECT(F.DeserializeFMUState(c, bytes, size, &s2), fmi3OK);
    double t1 = t;
    run(c, &t, 10);
    EXPECT(F.SetFMUState(c, s2), fmi3OK);
    t = t1;
    check_time(c, t);
    run(c, &t, 10);
    EXPECT(F.GetFMUState(c, &s1), fmi3OK);                      /* reuses s1 */
    EXPECT(F.DeserializeFMUState(c, bytes, size, &s2), fmi3OK); /* into the existing s2 */
    EXPECT(F.SetFMUState(c, s1), fmi3OK);
    bytes[size / 2] ^= 0x5a; /* corrupted: the checksum refuses it */
    EXPECT(F.DeserializeFMUState(c, bytes, size, &s3), fmi3Error);
    free(bytes);
    EXPECT(F.FreeFMUState(c, &s1), fmi3OK);
    EXPECT(F.FreeFMUState(c, &s2), fmi3OK);
    EXPECT(F.FreeFMUState(c, &s3), fmi3OK); /* NULL: nothing to free */
    if (s1 || s2) {
        fprintf(stderr, "fmi3FreeFMUState did not clear the handle\n");
        failures++;
    }

    /* error path: unknown value reference, then reset and rerun */
    EXPECT(F.Reset(c), fmi3OK);
    start(c, &t);
    fmi3ValueReference bad = 100000;
    fmi3Float64 v;
    EXPECT(F.GetFloat64(c, &bad, 1, &v, 1), fmi3Error);
    EXPECT(F.Reset(c), fmi3OK);
    start(c, &t);
    run(c, &t, steps);
    if (n_str) {
        fmi3String got[MAXV];
        EXPECT(F.GetString(c, str_vr, n_str, got, n_str), fmi3OK);
        for (size_t i = 0; i < n_str; i++)
            if (strcmp(got[i], str_x[i])) {
                fprintf(stderr, "fmi3GetString: \"%s\" != \"%s\"\n", got[i], str_x[i]);
                failures++;
            }
    }
    EXPECT(F.Terminate(c), fmi3OK);
    F.FreeInstance(c);

    /* the panic path: a panic inside fmi3DoStep becomes fmi3Fatal; then only freeing is left */
    if (panic_vr >= 0) {
        fmi3Instance p = instantiate("panic", token);
        if (!p) return 1;
        fmi3ValueReference pvr = (fmi3ValueReference)panic_vr;
        fmi3Int32 at = 3;
        fmi3Boolean e1, e2, e3;
        fmi3Float64 last;
        EXPECT(F.EnterInitializationMode(p, false, 0, 0, false, 0), fmi3OK);
        EXPECT(F.SetInt32(p, &pvr, 1, &at, 1), fmi3OK);
        EXPECT(F.ExitInitializationMode(p), fmi3OK);
        fmi3Status st = fmi3OK;
        t = 0;
        for (int k = 0; k < 10 && st == fmi3OK; k++, t += 1e-3)
            st = F.DoStep(p, t, 1e-3, true, &e1, &e2, &e3, &last);
        if (st != fmi3Fatal) {
            fprintf(stderr, "the forced panic gave %d, expected fmi3Fatal\n", st);
            failures++;
        }
        EXPECT(F.DoStep(p, t, 1e-3, true, &e1, &e2, &e3, &last), fmi3Error);
        F.FreeInstance(p);
    }

    if (dlclose(lib)) {
        fprintf(stderr, "dlclose: %s\n", dlerror());
        failures++;
    }
    printf("fmi3_lifecycle: %s: %ld steps x 3, %lu log messages, %d failures\n", path, steps,
           messages, failures);
    return failures ? 1 : 0;
}
