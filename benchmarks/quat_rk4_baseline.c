/*
 * In-run C baseline for the allattitude benchmarks (issue 4).
 *
 * Quaternion kinematics q' = 1/2 q (x) (0, w_body), Hamilton product, scalar first,
 * driven by the 2006 study's rate profile P = (pi/4) sin(pi t), Q = pi, R = -P.
 * Classical RK4 with fixed step h, renormalized to unit norm after every step, and the
 * whole trajectory (n+1 quaternions) stored -- the same work the Python propagate()
 * does in its hot loop (derived outputs excluded on both sides).
 *
 * Usage: quat_rk4_baseline NSTEPS STEP_S REPEATS
 * Prints one JSON object on stdout: per-repeat ns/step (min, median), the final
 * quaternion and a checksum of the stored trajectory (so nothing is optimized away).
 * Compiled by benchmarks/_cbaseline.py with `gcc -O3` (no -ffast-math), and by
 * benchmarks/attitude_kernel.py with `gcc -O3 -march=native` (issue 13 item 10).
 *
 * -DREUSE_END_NODE: the rates at t + h are kept as the next step's rates at t (2 evaluations of
 * sin a step instead of 3), with the nodes at (i + c) h -- what allattitude's kernel does; a
 * reference for how much of its speed is that, not the compiler.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static const double PI = 3.14159265358979323846;

static inline void rates(double t, double *p, double *q, double *r) {
    double s = 0.25 * PI * sin(PI * t);
    *p = s;
    *q = PI;
    *r = -s;
}

/* qdot = 1/2 q (x) (0, p, q, r) */
static inline void qdot(const double *e, double p, double q, double r, double *d) {
    d[0] = -0.5 * (e[1] * p + e[2] * q + e[3] * r);
    d[1] = 0.5 * (e[0] * p + e[2] * r - e[3] * q);
    d[2] = 0.5 * (e[0] * q + e[3] * p - e[1] * r);
    d[3] = 0.5 * (e[0] * r + e[1] * q - e[2] * p);
}

static void propagate(long n, double h, double *out) {
    double e[4] = {1.0, 0.0, 0.0, 0.0};
    double k1[4], k2[4], k3[4], k4[4], y[4];
    double p, q, r;
    for (int j = 0; j < 4; ++j) out[j] = e[j];
#ifdef REUSE_END_NODE
    double pe, qe, re;
    rates(0.0, &pe, &qe, &re);
#endif
    for (long i = 0; i < n; ++i) {
#ifdef REUSE_END_NODE
        qdot(e, pe, qe, re, k1);
        rates(((double)i + 0.5) * h, &p, &q, &r);
#else
        double t = (double)i * h;
        rates(t, &p, &q, &r);
        qdot(e, p, q, r, k1);
        rates(t + 0.5 * h, &p, &q, &r);
#endif
        for (int j = 0; j < 4; ++j) y[j] = e[j] + 0.5 * h * k1[j];
        qdot(y, p, q, r, k2);
        for (int j = 0; j < 4; ++j) y[j] = e[j] + 0.5 * h * k2[j];
        qdot(y, p, q, r, k3);
#ifdef REUSE_END_NODE
        rates((double)(i + 1) * h, &pe, &qe, &re);
        p = pe; q = qe; r = re;
#else
        rates(t + h, &p, &q, &r);
#endif
        for (int j = 0; j < 4; ++j) y[j] = e[j] + h * k3[j];
        qdot(y, p, q, r, k4);
        double nn = 0.0;
        for (int j = 0; j < 4; ++j) {
            e[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            nn += e[j] * e[j];
        }
        double inv = 1.0 / sqrt(nn);
        for (int j = 0; j < 4; ++j) {
            e[j] *= inv;
            out[4 * (i + 1) + j] = e[j];
        }
    }
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s NSTEPS STEP_S REPEATS\n", argv[0]);
        return 2;
    }
    long n = atol(argv[1]);
    double h = atof(argv[2]);
    int reps = atoi(argv[3]);
    if (n <= 0 || !(h > 0.0) || reps <= 0) {
        fprintf(stderr, "bad arguments\n");
        return 2;
    }
    double *out = malloc(sizeof(double) * 4 * (size_t)(n + 1));
    double *ns = malloc(sizeof(double) * (size_t)reps);
    if (!out || !ns) return 3;
    double checksum = 0.0;
    for (int k = 0; k < reps; ++k) {
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        propagate(n, h, out);
        clock_gettime(CLOCK_MONOTONIC, &b);
        ns[k] = ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / (double)n;
        checksum += out[4 * n] + out[4 * (n / 2) + 1];
    }
    qsort(ns, (size_t)reps, sizeof(double), cmp);
    double med = (reps % 2) ? ns[reps / 2] : 0.5 * (ns[reps / 2 - 1] + ns[reps / 2]);
    printf("{\"nsteps\": %ld, \"step_s\": %.17g, \"repeats\": %d, \"ns_per_step_min\": %.6f, "
           "\"ns_per_step_median\": %.6f, \"final_quat\": [%.17g, %.17g, %.17g, %.17g], \"checksum\": %.17g}\n",
           n, h, reps, ns[0], med, out[4 * n], out[4 * n + 1], out[4 * n + 2], out[4 * n + 3], checksum);
    free(out);
    free(ns);
    return 0;
}
