/* The baseline of the controller benchmark (issue 12, BENCHMARKS.md): SPEC section 1's LR-SMC law
 * with its estimator behind SPEC 2.i's Kalman observer, at the SPEC v3 defaults (observer
 * `kalman`, exact derivative, boundary-layer adaptation, regressor `desired`, anti-windup
 * `freeze`, projection, tilt floor, thrust limits), written as a
 * C programmer would write a bare FMU: every value in one array indexed by the AltitudeController's
 * own value references, the standard's function names and signatures, and NO argument, pointer,
 * range or state checks, no call guard, no logging. Not shipped; compiled by the benchmark
 * (benches/common/bare_c.rs: `cc -O2 -shared -fPIC ... -lm`) and loaded with dlopen beside the
 * Rust FMU, so that both call the same libm (pow, asinh, cos, sqrt).
 *
 * Only the functions the benchmark calls exist: fmi2Instantiate (start values; arguments
 * ignored), fmi2ExitInitializationMode (outputs from the initial inputs, nothing advanced),
 * fmi2SetReal, fmi2GetReal, fmi2DoStep, fmi2FreeInstance. */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>

/* Value references: the AltitudeController's (src/models/controller/variables.rs). */
enum {
    Z = 0, VZ = 1, Z_REF = 2, VZ_REF = 3, AZ_REF = 4, PHI = 5, THETA = 6,
    THRUST = 7, M_HAT = 8, D_HAT = 9, S = 10, E = 11, SATURATED = 12,
    A0 = 14, B = 15, BETA = 16, P = 17, Q = 18, DELTA = 19, K1 = 20, K2 = 21,
    GAMMA1 = 22, GAMMA2 = 23, G = 24, M_HAT_START = 25, D_HAT_START = 26,
    M_HAT_MIN = 27, M_HAT_MAX = 28, SINGULARITY_FLOOR = 31,
    THRUST_MIN = 36, THRUST_MAX = 37, COS_TILT_MIN = 38,
    SIGMA_Z = 42, SIGMA_VZ = 43, Q_ACCEL = 44, Q_BIAS = 45, Z_HAT = 46, VZ_HAT = 47,
    /* hidden states (no value reference in the FMU) */
    M_HAT_STATE = 48, D_HAT_STATE = 49,
    X_HAT = 50,    /* x = (z_hat, vz_hat, b_hat): 50..52 */
    P_COV = 53,    /* P, row-major: 53..61 */
    A_PREV = 62, H_PREV = 63, SAMPLED = 64,
    N_VALUES = 65
};

typedef struct {
    double v[N_VALUES];
} Bare;

/* What a sample computes for the estimator update. */
typedef struct {
    double s, u1z, T, tilt;
} Sample;

void *fmi2Instantiate(const char *name, int type, const char *guid, const char *resources,
                      const void *functions, int visible, int logging_on) {
    (void)name; (void)type; (void)guid; (void)resources; (void)functions; (void)visible;
    (void)logging_on;
    Bare *m = calloc(1, sizeof(Bare));
    double *v = m->v;
    v[A0] = 10; v[B] = 3; v[BETA] = 1.5; v[P] = 1; v[Q] = 3; v[DELTA] = 1;
    v[K1] = 7.5; v[K2] = 8; v[GAMMA1] = 1.5; v[GAMMA2] = 2; v[G] = 9.8;
    v[M_HAT_START] = 2; v[D_HAT_START] = 0; v[M_HAT_MIN] = 0.05; v[M_HAT_MAX] = 1000;
    v[SINGULARITY_FLOOR] = 1e-3; v[THRUST_MIN] = 0; v[THRUST_MAX] = 1e6; v[COS_TILT_MIN] = 0.5;
    v[SIGMA_Z] = 0.01; v[SIGMA_VZ] = 0.02; v[Q_ACCEL] = 0.5; v[Q_BIAS] = 2;
    return m;
}

void fmi2FreeInstance(void *c) { free(c); }

/* SPEC 2.i: the first sample starts the filter at the measurement; every later one predicts
 * over h_prev with a_prev and updates with y = (z, vz). */
static void observe(double *v) {
    double *x = &v[X_HAT], *P = &v[P_COV];
    double rz = v[SIGMA_Z] * v[SIGMA_Z], rv = v[SIGMA_VZ] * v[SIGMA_VZ];
    if (!v[SAMPLED]) {
        x[0] = v[Z]; x[1] = v[VZ]; x[2] = 0;
        for (int i = 0; i < 9; i++) P[i] = 0;
        P[0] = rz; P[4] = rv; P[8] = 1;
        v[SAMPLED] = 1;
    } else {
        double h = v[H_PREV], h2 = h * h / 2, a = v[A_PREV];
        double xm0 = x[0] + h * x[1] + h2 * x[2] + h2 * a;
        double xm1 = x[1] + h * x[2] + h * a;
        double xm2 = x[2];
        double FP[9], M[9], K[6];
        for (int j = 0; j < 3; j++) {
            FP[j] = P[j] + h * P[3 + j] + h2 * P[6 + j];
            FP[3 + j] = P[3 + j] + h * P[6 + j];
            FP[6 + j] = P[6 + j];
        }
        for (int i = 0; i < 3; i++) {
            M[3 * i] = FP[3 * i] + h * FP[3 * i + 1] + h2 * FP[3 * i + 2];
            M[3 * i + 1] = FP[3 * i + 1] + h * FP[3 * i + 2];
            M[3 * i + 2] = FP[3 * i + 2];
        }
        M[4] += v[Q_ACCEL] * v[Q_ACCEL] * h;
        M[8] += v[Q_BIAS] * v[Q_BIAS] * h;
        double s00 = M[0] + rz, s01 = M[1], s10 = M[3], s11 = M[4] + rv;
        double det = s00 * s11 - s01 * s10;
        for (int i = 0; i < 3; i++) {
            K[2 * i] = (M[3 * i] * s11 - M[3 * i + 1] * s10) / det;
            K[2 * i + 1] = (M[3 * i + 1] * s00 - M[3 * i] * s01) / det;
        }
        double r0 = v[Z] - xm0, r1 = v[VZ] - xm1;
        x[0] = xm0 + K[0] * r0 + K[1] * r1;
        x[1] = xm1 + K[2] * r0 + K[3] * r1;
        x[2] = xm2 + K[4] * r0 + K[5] * r1;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                P[3 * i + j] = M[3 * i + j] - K[2 * i] * M[j] - K[2 * i + 1] * M[3 + j];
        for (int i = 0; i < 3; i++)
            for (int j = i + 1; j < 3; j++) {
                double mean = (P[3 * i + j] + P[3 * j + i]) / 2;
                P[3 * i + j] = mean;
                P[3 * j + i] = mean;
            }
    }
}

/* SPEC section 1, eqs. 4, 5, 9, 10, 19, 21, 28: thrust(tc) and the outputs held over the step,
 * the law on (zh, vzh). */
static Sample sample(double *v, double zh, double vzh) {
    double e = zh - v[Z_REF];
    double ed = vzh - v[VZ_REF];
    double alpha = pow(v[B], fabs(ed)) - 1;
    double a = v[A0] + alpha * fabs(ed);
    double r = v[Q] / v[P];
    double Pe = e == 0 ? 0 : copysign(pow(fabs(e), r), e);
    double s = ed + a * e + v[BETA] * Pe;
    double base = r < 1 ? fmax(fabs(e), v[SINGULARITY_FLOOR]) : fabs(e);
    double D = v[BETA] * r * pow(base, r - 1) * ed;
    double sat = fmin(fmax(s / v[DELTA], -1), 1);
    double R = -v[K1] * sqrt(fabs(s)) * sat - v[K2] * asinh(s);
    double u1z = v[AZ_REF] + v[G] - a * ed - D + R;
    double U = v[M_HAT_STATE] * u1z - v[D_HAT_STATE];
    double tilt = cos(v[PHI]) * cos(v[THETA]);
    if (tilt < v[COS_TILT_MIN]) tilt = v[COS_TILT_MIN];
    double T = U / tilt;
    v[THRUST] = fmin(fmax(T, v[THRUST_MIN]), v[THRUST_MAX]);
    v[SATURATED] = T < v[THRUST_MIN] || T > v[THRUST_MAX];
    v[M_HAT] = v[M_HAT_STATE];
    v[D_HAT] = v[D_HAT_STATE];
    v[S] = s;
    v[E] = e;
    v[Z_HAT] = zh;
    v[VZ_HAT] = vzh;
    Sample out = {s, u1z, T, tilt};
    return out;
}

/* Eq. 26 by one explicit Euler step, gated to |s| <= delta (2.e), regressor g + az_ref (2.h),
 * held while the command is beyond a limit and the update would push it further (2.g), then the
 * projection of m_hat. */
static void advance(double *v, Sample smp, double h) {
    if (fabs(smp.s) <= v[DELTA]) {
        double d_rate = v[GAMMA1] * smp.s;
        double m_rate = -v[GAMMA2] * smp.s * (v[G] + v[AZ_REF]);
        double push = m_rate * smp.u1z - d_rate;
        int hold = (smp.T > v[THRUST_MAX] && push > 0) || (smp.T < v[THRUST_MIN] && push < 0);
        if (!hold) {
            v[D_HAT_STATE] += h * d_rate;
            v[M_HAT_STATE] += h * m_rate;
        }
    }
    v[M_HAT_STATE] = fmin(fmax(v[M_HAT_STATE], v[M_HAT_MIN]), v[M_HAT_MAX]);
}

int fmi2ExitInitializationMode(void *c) {
    double *v = ((Bare *)c)->v;
    v[M_HAT_STATE] = v[M_HAT_START];
    v[D_HAT_STATE] = v[D_HAT_START];
    v[SAMPLED] = 0;
    sample(v, v[Z], v[VZ]);
    return 0;
}

int fmi2SetReal(void *c, const unsigned *vr, size_t n, const double *value) {
    double *v = ((Bare *)c)->v;
    for (size_t i = 0; i < n; i++) v[vr[i]] = value[i];
    return 0;
}

int fmi2GetReal(void *c, const unsigned *vr, size_t n, double *value) {
    const double *v = ((Bare *)c)->v;
    for (size_t i = 0; i < n; i++) value[i] = v[vr[i]];
    return 0;
}

int fmi2DoStep(void *c, double t, double h, int no_set_prior_state) {
    (void)t; (void)no_set_prior_state;
    double *v = ((Bare *)c)->v;
    observe(v);
    Sample smp = sample(v, v[X_HAT], v[X_HAT + 1]);
    /* SPEC 2.i: what the next sample predicts with (the estimates used, before their update). */
    v[A_PREV] = (v[THRUST] * smp.tilt + v[D_HAT_STATE]) / v[M_HAT_STATE] - v[G];
    v[H_PREV] = h;
    advance(v, smp, h);
    return 0;
}
