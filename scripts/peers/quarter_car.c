/* The performance workload as a plain C program: the peer that `sweep run` is measured
 * against (scripts/bench_numpy.py --peers builds and runs it).
 *
 *   gcc -O3 -march=native -ffast-math -fopenmp scripts/peers/quarter_car.c -o quarter_car -lm
 *   ./quarter_car MODEL PARAMS OUT THREADS
 *
 * MODEL is linear_passive or air_skyhook. PARAMS holds, per car, two little-endian f64:
 * (damping_n_s_per_m, spring_stiffness_n_per_m) for linear_passive, (p0_pa, zeta_sky) for
 * air_skyhook; every other parameter at its default (README, "Spec reference"). The cars are
 * simulated in blocks of 32 (OpenMP over blocks, the compiler vectorising over the cars of
 * a block): classic RK4, dt = 1 ms, 10,000 steps on z = 0.02 sin(2 pi 1.5 t), skyhook
 * clipped and held for the step, the tire's force capped at the static load; only the
 * three seed RMS sums (body acceleration, body displacement, tire force) over
 * t >= 1 s. OUT receives three f64 per car; stdout the kernel's wall time in seconds
 * (timed in-process, without reading or writing files).
 */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BLOCK 32
enum { N_STEPS = 10000, WARMUP = 1000 };
static const double DT = 1e-3, AMP = 0.02, FREQ = 1.5;
static const double MS = 800.0, MU = 50.0, KU = 100000.0, G = 9.81;
static const double PA = 0.1e6, V0 = 0.095, POLY_N = 1.381, H0 = 0.252;
static const double C_MIN = 0.0, C_MAX = 10000.0, K_SKY_DESIGN = 23390.0;
/* The seed's effective area A(dh), eq. 5, highest power first. */
static const double AE[6] = {-531.0, -4.68, 10.6, -0.601, 0.00261, 0.0451};

typedef struct {
    double c, k;            /* linear_passive */
    double p0, c_sky;       /* air_skyhook */
} Car;

static inline double area(double dh) {
    double a = AE[0];
    for (int j = 1; j < 6; j++) a = a * dh + AE[j];
    return a;
}

/* The suspension force (tension-positive, as bench_numpy.py's f_spring). */
static inline double spring_force(int air, double k, double p0, double travel) {
    if (!air) return k * travel;
    double dh = -travel, a = area(dh);
    double reservoir = V0 - AE[5] * H0, stat = (p0 - PA) * AE[5];
    double vol = reservoir + a * (H0 - dh);
    return stat - (p0 * pow(V0 / vol, POLY_N) - PA) * a;
}

#define ACC(X, V, Y, W, Z, A, U, FT)                                         \
    {                                                                        \
        double fsp = spring_force(air, kk[i], pp[i], (X) - (Y));             \
        double fd = c * ((V) - (W));                                         \
        FT = fmin(KU * ((Y) - (Z)), cap);                                    \
        A = (-fsp - fd) * inv_ms;                                            \
        U = (fsp + fd - FT) * inv_mu;                                        \
    }

typedef struct {
    double xs[BLOCK], vs[BLOCK], xu[BLOCK], vu[BLOCK];
    double sa[BLOCK], sd[BLOCK], st[BLOCK];
    double cc[BLOCK], kk[BLOCK], pp[BLOCK], sky[BLOCK];
} Block;

/* One step point of a block: observe it (if `count`) and, unless `last`, advance. */
static inline __attribute__((always_inline)) void step_block(const int air, const int count,
                                                             const int last, Block *b,
                                                             double z0, double zm, double z1) {
    const double inv_ms = 1.0 / MS, inv_mu = 1.0 / MU, cap = (MS + MU) * G;
    const double h = 0.5 * DT, s6 = DT / 6.0;
    double *restrict xs = b->xs, *restrict vs = b->vs, *restrict xu = b->xu, *restrict vu = b->vu;
    double *restrict sa = b->sa, *restrict sd = b->sd, *restrict st = b->st;
    const double *restrict kk = b->kk, *restrict pp = b->pp;
#pragma omp simd
    for (int i = 0; i < BLOCK; i++) {
        double c = b->cc[i];
        const double rel = vs[i] - vu[i];
        if (air) {
            double cmd = b->sky[i] * vs[i] / rel;
            cmd = cmd < C_MIN ? C_MIN : (cmd > C_MAX ? C_MAX : cmd);
            c = vs[i] * rel > 0.0 ? cmd : C_MIN;
        }
        double a1, u1, ft, a2, u2, f2, a3, u3, f3, a4, u4, f4;
        ACC(xs[i], vs[i], xu[i], vu[i], z0, a1, u1, ft);
        if (count) {
            sa[i] += a1 * a1; sd[i] += xs[i] * xs[i]; st[i] += ft * ft;
        }
        if (!last) {
            double x2 = xs[i] + h * vs[i], v2 = vs[i] + h * a1, y2 = xu[i] + h * vu[i], w2 = vu[i] + h * u1;
            ACC(x2, v2, y2, w2, zm, a2, u2, f2);
            double x3 = xs[i] + h * v2, v3 = vs[i] + h * a2, y3 = xu[i] + h * w2, w3 = vu[i] + h * u2;
            ACC(x3, v3, y3, w3, zm, a3, u3, f3);
            double x4 = xs[i] + DT * v3, v4 = vs[i] + DT * a3, y4 = xu[i] + DT * w3, w4 = vu[i] + DT * u3;
            ACC(x4, v4, y4, w4, z1, a4, u4, f4);
            xs[i] += s6 * (vs[i] + 2.0 * v2 + 2.0 * v3 + v4);
            xu[i] += s6 * (vu[i] + 2.0 * w2 + 2.0 * w3 + w4);
            vs[i] += s6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            vu[i] += s6 * (u1 + 2.0 * u2 + 2.0 * u3 + u4);
        }
    }
}

static inline __attribute__((always_inline)) void run_block(const int air, const Car *cars, int n,
                                                            const double *zh, double *out) {
    Block b;
    memset(&b, 0, sizeof b);
    for (int i = 0; i < BLOCK; i++) {
        const Car *c = &cars[i < n ? i : n - 1];
        b.cc[i] = c->c; b.kk[i] = c->k; b.pp[i] = c->p0; b.sky[i] = c->c_sky;
    }
    int step = 0;
    for (; step < WARMUP; step++) step_block(air, 0, 0, &b, zh[2 * step], zh[2 * step + 1], zh[2 * step + 2]);
    for (; step < N_STEPS; step++) step_block(air, 1, 0, &b, zh[2 * step], zh[2 * step + 1], zh[2 * step + 2]);
    step_block(air, 1, 1, &b, zh[2 * step], 0.0, 0.0);
    const double m = N_STEPS + 1 - WARMUP;
    for (int i = 0; i < n; i++) {
        out[3 * i] = sqrt(b.sa[i] / m);
        out[3 * i + 1] = sqrt(b.sd[i] / m);
        out[3 * i + 2] = sqrt(b.st[i] / m);
    }
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s linear_passive|air_skyhook PARAMS OUT THREADS\n", argv[0]);
        return 2;
    }
    int air = strcmp(argv[1], "air_skyhook") == 0;
    if (!air && strcmp(argv[1], "linear_passive") != 0) {
        fprintf(stderr, "unknown model %s (linear_passive or air_skyhook)\n", argv[1]);
        return 2;
    }
    FILE *f = fopen(argv[2], "rb");
    if (!f) { perror(argv[2]); return 1; }
    fseek(f, 0, SEEK_END);
    long bytes = ftell(f);
    fseek(f, 0, SEEK_SET);
    int n = (int)(bytes / 16);
    double *raw = malloc(bytes);
    if (fread(raw, 16, n, f) != (size_t)n) { perror(argv[2]); return 1; }
    fclose(f);
    Car *cars = malloc(sizeof(Car) * n);
    for (int i = 0; i < n; i++) {
        if (air) {
            cars[i].p0 = raw[2 * i];
            cars[i].c_sky = 2.0 * raw[2 * i + 1] * sqrt(K_SKY_DESIGN * MS);
            cars[i].k = 0.0; cars[i].c = C_MIN;
        } else {
            cars[i].c = raw[2 * i];
            cars[i].k = raw[2 * i + 1];
            cars[i].p0 = 0.0; cars[i].c_sky = 0.0;
        }
    }
    double *zh = malloc(sizeof(double) * (2 * N_STEPS + 1));
    for (int j = 0; j <= 2 * N_STEPS; j++) zh[j] = AMP * sin(2.0 * M_PI * FREQ * j * (DT / 2.0));
    double *out = malloc(sizeof(double) * 3 * n);
    omp_set_num_threads(atoi(argv[4]));
    int blocks = (n + BLOCK - 1) / BLOCK;
    double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static)
    for (int b = 0; b < blocks; b++) {
        int m = n - b * BLOCK < BLOCK ? n - b * BLOCK : BLOCK;
        if (air)
            run_block(1, cars + b * BLOCK, m, zh, out + 3 * b * BLOCK);
        else
            run_block(0, cars + b * BLOCK, m, zh, out + 3 * b * BLOCK);
    }
    double wall = omp_get_wtime() - t0;
    f = fopen(argv[3], "wb");
    if (!f) { perror(argv[3]); return 1; }
    fwrite(out, sizeof(double), 3 * n, f);
    fclose(f);
    printf("%.6f\n", wall);
    return 0;
}
