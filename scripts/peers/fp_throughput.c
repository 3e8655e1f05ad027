/* How many vector floating-point operations this core retires per cycle: the ceiling
 * under any kernel of quarter-sweep, whose car-step is a fixed count of such operations
 * (README, Performance: "What bounds the linear kernel"; docs/performance-log.md in full).
 *
 *     gcc -O2 scripts/peers/fp_throughput.c -o /tmp/fp_throughput && /tmp/fp_throughput
 *
 * It measures the clock with a chain of dependent integer adds (one cycle each), then the
 * throughput of independent vfmadd231pd, vaddpd and a one-to-one mix of the two, on zmm
 * (AVX-512) registers when the CPU has them and on ymm (AVX2) registers always, and the
 * latency of a chain of fmas and of adds. Twelve independent accumulators per loop, so
 * only the execution ports bound it. Each figure is the best of five runs.
 */
#include <stdio.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

#define N 50000000L
#define BEST(expr)                                   \
    ({                                               \
        double best_ = 1e30;                         \
        for (int r_ = 0; r_ < 5; r_++) {             \
            double t_ = now();                       \
            expr;                                    \
            t_ = now() - t_;                         \
            if (t_ < best_) best_ = t_;              \
        }                                            \
        best_;                                       \
    })

#define X12(op, a)                                                                  \
    op " %%" a "1,%%" a "2,%%" a "3\n\t" op " %%" a "1,%%" a "2,%%" a "4\n\t"          \
    op " %%" a "1,%%" a "2,%%" a "5\n\t" op " %%" a "1,%%" a "2,%%" a "6\n\t"          \
    op " %%" a "1,%%" a "2,%%" a "7\n\t" op " %%" a "1,%%" a "2,%%" a "8\n\t"          \
    op " %%" a "1,%%" a "2,%%" a "9\n\t" op " %%" a "1,%%" a "2,%%" a "10\n\t"         \
    op " %%" a "1,%%" a "2,%%" a "11\n\t" op " %%" a "1,%%" a "2,%%" a "12\n\t"        \
    op " %%" a "1,%%" a "2,%%" a "13\n\t" op " %%" a "1,%%" a "2,%%" a "14\n\t"
#define MIX12(a)                                                                       \
    "vfmadd231pd %%" a "1,%%" a "2,%%" a "3\n\tvaddpd %%" a "1,%%" a "2,%%" a "4\n\t"  \
    "vfmadd231pd %%" a "1,%%" a "2,%%" a "5\n\tvaddpd %%" a "1,%%" a "2,%%" a "6\n\t"  \
    "vfmadd231pd %%" a "1,%%" a "2,%%" a "7\n\tvaddpd %%" a "1,%%" a "2,%%" a "8\n\t"  \
    "vfmadd231pd %%" a "1,%%" a "2,%%" a "9\n\tvaddpd %%" a "1,%%" a "2,%%" a "10\n\t" \
    "vfmadd231pd %%" a "1,%%" a "2,%%" a "11\n\tvaddpd %%" a "1,%%" a "2,%%" a "12\n\t" \
    "vfmadd231pd %%" a "1,%%" a "2,%%" a "13\n\tvaddpd %%" a "1,%%" a "2,%%" a "14\n\t"
#define CLOBBER "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", "xmm11", "xmm12", "xmm13", "xmm14"
#define LOOP(body) \
    for (long i = 0; i < N; i++) __asm__ volatile(body ::: CLOBBER)
#define CHAIN(op, a) \
    for (long i = 0; i < N; i++) __asm__ volatile(op " %%" a "1,%%" a "2,%%" a "3\n\t" op " %%" a "1,%%" a "2,%%" a "3\n\t" op " %%" a "1,%%" a "2,%%" a "3\n\t" op " %%" a "1,%%" a "2,%%" a "3\n\t" ::: "xmm3")
#define ADDCHAIN(a) \
    for (long i = 0; i < N; i++) __asm__ volatile("vaddpd %%" a "1,%%" a "3,%%" a "3\n\tvaddpd %%" a "1,%%" a "3,%%" a "3\n\tvaddpd %%" a "1,%%" a "3,%%" a "3\n\tvaddpd %%" a "1,%%" a "3,%%" a "3\n\t" ::: "xmm3")

static void report(const char *what, double ghz, double ops, double t) {
    printf("  %-34s %5.2f per cycle\n", what, ops / t / 1e9 / ghz);
}

/* One register width's five figures; `a` is the register prefix, "zmm" or "ymm". */
#define WIDTH(fn, a)                                                                  \
    static void fn(const char *name, double ghz) {                                    \
        printf("%s:\n", name);                                                        \
        double t = BEST(LOOP(X12("vfmadd231pd", a)));                              \
        report("vfmadd231pd, independent", ghz, 12.0 * N, t);                         \
        t = BEST(LOOP(X12("vaddpd", a)));                                          \
        report("vaddpd, independent", ghz, 12.0 * N, t);                              \
        t = BEST(LOOP(MIX12(a)));                                                     \
        report("vfmadd231pd + vaddpd, 1:1", ghz, 12.0 * N, t);                        \
        t = BEST(CHAIN("vfmadd231pd", a));                                            \
        printf("  %-34s %5.2f cycles\n", "vfmadd231pd latency", t * ghz * 1e9 / (4.0 * N)); \
        t = BEST(ADDCHAIN(a));                                                        \
        printf("  %-34s %5.2f cycles\n", "vaddpd latency", t * ghz * 1e9 / (4.0 * N));      \
    }
WIDTH(width_zmm, "zmm")
WIDTH(width_ymm, "ymm")

int main(void) {
    __builtin_cpu_init();
    long x = 0;
    double t = BEST(for (long i = 0; i < N; i++) __asm__ volatile(
        "add $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\t"
        "add $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\tadd $1,%0" : "+r"(x)));
    double ghz = 8.0 * N / t / 1e9;
    printf("clock: %.2f GHz (a chain of dependent integer adds)\n", ghz);
    if (!__builtin_cpu_supports("fma") || !__builtin_cpu_supports("avx2")) {
        printf("no AVX2 + FMA: nothing to measure\n");
        return 0;
    }
    if (__builtin_cpu_supports("avx512f")) width_zmm("zmm (AVX-512, 8 f64 lanes per op)", ghz);
    width_ymm("ymm (AVX2, 4 f64 lanes per op)", ghz);
    return 0;
}
