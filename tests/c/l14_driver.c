/*
 * Closed loop L14 of issue 17 through the controller's FMI 2.0 C ABI: the same program on every
 * platform (gcc and dlopen on linux64 and aarch64-linux under qemu-user, MinGW-w64 and
 * LoadLibrary on win64 under wine), printing one FNV-1a hash of everything the controller said.
 *
 *   l14_driver LIB GUID VR_Z VR_VZ VR_Z_REF VR_THRUST VR_M_HAT VR_D_HAT VR_M_HAT_START VR_THRUST_MAX
 *
 * L14 (h = 1 ms, 20,000 samples): a 2.8 kg point mass at z = 5 m, v = 0. Per sample k two draws of
 * x <- x*6364136223846793005 + 1442695040888963407 (mod 2^64, x starts at 20261223), each
 * r = (x >> 11)*2^-53; z + 0.01*(2 r1 - 1) and v + 0.02*(2 r2 - 1) are the controller's `z` and
 * `vz` (at k = 0 set in Initialization Mode, its initial inputs), `z_ref` = 5, the other inputs 0;
 * parameters thrust_max = 56, m_hat_start = 2, the rest default; fmi2DoStep(k*h, h); then
 * v += h*(thrust/2.8 - 9.8), z += h*v. The hash is FNV-1a 64 (offset 14695981039346656037, prime
 * 1099511628211) over the little-endian bytes of (thrust, m_hat, d_hat) after every step.
 *
 * Prints "<16 hex digits> L14" as its last line (with L14_TRACE set, every sample's k, thrust,
 * m_hat, d_hat before it). The value references come from the command line
 * (fmu-build/tests/cosim_driver.rs looks them up by name in the variable table). Only + - * / on
 * doubles here, each correctly rounded by IEEE 754, and no contraction into fused multiply-adds
 * (-ffp-contract=off; C99 mode forbids it across statements anyway): the loop's own arithmetic
 * is the same on every platform, so the hash shows the FMU's bits. firmware/src/l14.rs is the
 * same loop in Rust around hoverload-law on a Cortex-M4F (the fourth platform of the test).
 *
 * Exit code 0 when every call returned fmi2OK, 1 otherwise, 2 on a usage or load error.
 */
#ifdef _WIN32
#define __USE_MINGW_ANSI_STDIO 1
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "driver_common.h"

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef int fmi2Status;
enum { fmi2OK = 0, fmi2CoSimulation = 1 };

typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static void logger(void *env, const char *name, fmi2Status status, const char *category,
                   const char *message, ...) {
    (void)env;
    if (status != fmi2OK) fprintf(stderr, "[%s] status %d %s: %s\n", name, status, category, message);
}

static uint64_t fnv1a(uint64_t hash, double x) {
    uint64_t bits;
    int i;
    memcpy(&bits, &x, sizeof bits);
    for (i = 0; i < 8; i++) { /* little-endian bytes, whatever the host's order */
        hash ^= (bits >> (8 * i)) & 0xff;
        hash *= 1099511628211ULL;
    }
    return hash;
}

/* One draw of the generator: r in [0, 1). */
static double draw(uint64_t *x) {
    *x = *x * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*x >> 11) * (1.0 / 9007199254740992.0); /* 2^-53 */
}

int main(int argc, char **argv) {
    typedef fmi2Component (*InstantiateFn)(const char *, int, const char *, const char *,
                                           const fmi2CallbackFunctions *, fmi2Boolean,
                                           fmi2Boolean);
    typedef fmi2Status (*SetupFn)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                  fmi2Real);
    typedef fmi2Status (*CompFn)(fmi2Component);
    typedef fmi2Status (*RealFn)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    typedef fmi2Status (*DoStepFn)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    InstantiateFn instantiate;
    SetupFn setup;
    CompFn enter, exit_init, terminate;
    RealFn get, set;
    DoStepFn do_step;
    void (*free_instance)(fmi2Component);
    fmi2ValueReference vr[8], zv[2], out[3];
    fmi2Real meas[2], y[3], p;
    fmi2Component c;
    const double h = 1e-3, mass = 2.8;
    double z = 5.0, v = 0.0;
    uint64_t x = 20261223u, hash = 14695981039346656037ULL;
    const int trace = getenv("L14_TRACE") != NULL; /* every sample's outputs too */
    void *lib;
    long k;
    int i;

    if (argc != 11) {
        fprintf(stderr, "usage: l14_driver LIB GUID VR_Z VR_VZ VR_Z_REF VR_THRUST VR_M_HAT "
                        "VR_D_HAT VR_M_HAT_START VR_THRUST_MAX\n");
        return 2;
    }
    for (i = 0; i < 8; i++) vr[i] = (fmi2ValueReference)strtoul(argv[3 + i], NULL, 10);
    lib = load_library(argv[1]);
    if (!lib) return 2;
#define SYM(var, name) *(void **)(&var) = symbol(lib, argv[1], name)
    SYM(instantiate, "fmi2Instantiate");
    SYM(setup, "fmi2SetupExperiment");
    SYM(enter, "fmi2EnterInitializationMode");
    SYM(exit_init, "fmi2ExitInitializationMode");
    SYM(terminate, "fmi2Terminate");
    SYM(get, "fmi2GetReal");
    SYM(set, "fmi2SetReal");
    SYM(do_step, "fmi2DoStep");
    SYM(free_instance, "fmi2FreeInstance");
#undef SYM
    zv[0] = vr[0];
    zv[1] = vr[1];
    out[0] = vr[3];
    out[1] = vr[4];
    out[2] = vr[5];
    c = instantiate("l14", fmi2CoSimulation, argv[2], NULL, &callbacks, 0, 0);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate returned NULL\n");
        return 1;
    }
    EXPECT(setup(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    EXPECT(enter(c), fmi2OK);
    p = 56.0;
    EXPECT(set(c, &vr[7], 1, &p), fmi2OK);
    p = 2.0;
    EXPECT(set(c, &vr[6], 1, &p), fmi2OK);
    p = 5.0;
    EXPECT(set(c, &vr[2], 1, &p), fmi2OK);
    for (k = 0; k < 20000; k++) {
        double r1 = draw(&x), r2 = draw(&x);
        meas[0] = z + 0.01 * (2.0 * r1 - 1.0);
        meas[1] = v + 0.02 * (2.0 * r2 - 1.0);
        EXPECT(set(c, zv, 2, meas), fmi2OK);
        if (k == 0) EXPECT(exit_init(c), fmi2OK);
        EXPECT(do_step(c, (double)k * h, h, 1), fmi2OK);
        EXPECT(get(c, out, 3, y), fmi2OK);
        for (i = 0; i < 3; i++) hash = fnv1a(hash, y[i]);
        if (trace) printf("%ld %.17g %.17g %.17g\n", k, y[0], y[1], y[2]);
        v += h * (y[0] / mass - 9.8);
        z += h * v;
    }
    EXPECT(terminate(c), fmi2OK);
    free_instance(c);
    printf("z %.17g v %.17g after %ld samples\n", z, v, k);
    printf("%016llx L14\n", (unsigned long long)hash);
    return failures ? 1 : 0;
}
