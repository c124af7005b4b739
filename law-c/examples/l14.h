/* The vehicle of closed loop L14 (issue 17) for the README's C example: a 2.8 kg point mass
 * hovering at 5 m, measured every 1 ms with uniform noise (+-0.01 m on z, +-0.02 m/s on vz,
 * from one LCG seeded 20261223), and the FNV-1a hash of every sample's thrust, m_hat, d_hat
 * (their little-endian bytes). The same generator and hash as tests/c/l14_driver.c, which
 * flies the controller FMU: fmu-build/tests/cosim_driver.rs requires the two hashes equal. */
#ifndef HOVERLOAD_L14_H
#define HOVERLOAD_L14_H
#include "hoverload_law.h"

typedef struct {
    double z, v;                 /* m, m/s: the vehicle's true altitude and velocity */
    unsigned long long x, hash;  /* the noise generator's state; the hash so far */
} L14;

#define L14_START {5, 0, 20261223, 14695981039346656037ull}

static double l14_noise(L14 *s, double amplitude) {
    s->x = s->x * 6364136223846793005ull + 1442695040888963407ull;
    return amplitude * (2 * ((s->x >> 11) * 0x1p-53) - 1);
}

/* The measurements of this sample into `in` (z and vz). */
static void l14_measure(L14 *s, HoverloadLawInputs *in) {
    in->z = s->z + l14_noise(s, 0.01);
    in->vz = s->v + l14_noise(s, 0.02);
}

/* Hash the sample's thrust, m_hat, d_hat, then fly the vehicle h seconds on the thrust. */
static void l14_fly(L14 *s, const HoverloadLawOutputs *out, double h) {
    const unsigned char *b = (const unsigned char *)out;
    for (int i = 0; i < 24; i++) s->hash = (s->hash ^ b[i]) * 1099511628211ull;
    s->v += h * (out->thrust / 2.8 - 9.8);
    s->z += h * s->v;
}
#endif
