/* One FMU step as a co-simulation master pays it, against two peers, in one invocation:
 *
 *   ours         SetReal(strain) + DoStep + GetReal(force) on the shipped DynamicForceSensor,
 *                with its default estimator (the Kalman filter) and with eq. (12)
 *   dense        a naive dense 7x7 recursion w <- P w + q1 y + q0 y_prev in plain C (what
 *                eq. (12) with N = 3 costs without an FMI layer)
 *   feedthrough  the same three calls on the FMI project's Reference-FMUs Feedthrough (its
 *                generic glue and a model that only copies its input)
 *
 * Usage: fmu_step OURS.so FEEDTHROUGH.so [STEPS]. Prints ns per step (best of 7 rounds,
 * the three interleaved in each round) and the ratios of ours to each peer.
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef void *Component;
typedef int Status;
typedef struct {
    void (*logger)(void *, const char *, Status, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(void *, Status);
    void *env;
} Callbacks;

typedef Component (*Instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
typedef Status (*Setup)(Component, int, double, double, int, double);
typedef Status (*Phase)(Component);
typedef Status (*Values)(Component, const unsigned *, size_t, double *);
typedef Status (*SetValues)(Component, const unsigned *, size_t, const double *);
typedef Status (*SetIntegers)(Component, const unsigned *, size_t, const int *);
typedef Status (*DoStep)(Component, double, double, int);
typedef void (*FreeInstance)(Component);

static void quiet(void *env, const char *name, Status s, const char *cat, const char *msg, ...) {
    (void)env; (void)name; (void)s; (void)cat; (void)msg;
}

typedef struct {
    Component c;
    Values get;
    SetValues set;
    DoStep step;
    unsigned in, out;
    double t; /* its own communication point [s] */
} Fmu;

static void *sym(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "missing %s: %s\n", name, dlerror());
        exit(2);
    }
    return f;
}

/* estimator: the sensor's `estimator` parameter (value reference 17), or -1 to keep the
 * FMU's default. */
static Fmu open_fmu(const char *path, const char *guid, unsigned in, unsigned out, int estimator) {
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "%s: %s\n", path, dlerror());
        exit(2);
    }
    static Callbacks cb = {quiet, calloc, free, NULL, NULL};
    Fmu f;
    f.c = ((Instantiate)sym(lib, "fmi2Instantiate"))("bench", 1, guid, "file:///tmp", &cb, 0, 0);
    if (!f.c) {
        fprintf(stderr, "%s: fmi2Instantiate failed\n", path);
        exit(2);
    }
    const unsigned estimator_vr = 17;
    if (estimator >= 0 && ((SetIntegers)sym(lib, "fmi2SetInteger"))(f.c, &estimator_vr, 1, &estimator) != 0) {
        fprintf(stderr, "%s: estimator = %d refused\n", path, estimator);
        exit(2);
    }
    if (((Setup)sym(lib, "fmi2SetupExperiment"))(f.c, 0, 0.0, 0.0, 0, 0.0) != 0 ||
        ((Phase)sym(lib, "fmi2EnterInitializationMode"))(f.c) != 0 ||
        ((Phase)sym(lib, "fmi2ExitInitializationMode"))(f.c) != 0) {
        fprintf(stderr, "%s: initialisation failed\n", path);
        exit(2);
    }
    f.get = (Values)sym(lib, "fmi2GetReal");
    f.set = (SetValues)sym(lib, "fmi2SetReal");
    f.step = (DoStep)sym(lib, "fmi2DoStep");
    f.in = in;
    f.out = out;
    f.t = 0.0;
    return f;
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static volatile double sink;

/* Steps `f` over y[0..n); returns the seconds taken. */
static double run_fmu(Fmu *f, const double *y, long n, double h) {
    double out = 0.0, acc = 0.0;
    double t0 = now();
    for (long j = 0; j < n; j++) {
        if (f->set(f->c, &f->in, 1, &y[j]) != 0 || f->step(f->c, f->t, h, 1) != 0 ||
            f->get(f->c, &f->out, 1, &out) != 0) {
            fprintf(stderr, "a step failed at %ld\n", j);
            exit(3);
        }
        f->t += h;
        acc += out;
    }
    double s = now() - t0;
    sink = acc;
    return s;
}

#define DIM 7
static double run_dense(const double *y, long n) {
    static double p[DIM][DIM], q1[DIM], q0[DIM];
    static int ready = 0;
    if (!ready) {
        for (int i = 0; i < DIM; i++) {
            for (int j = 0; j < DIM; j++) p[i][j] = (i == j ? 0.9 : 0.01) / (1 + i + j);
            q1[i] = 0.1 * (i + 1);
            q0[i] = -0.05 * (i + 1);
        }
        ready = 1;
    }
    double w[DIM] = {0}, next[DIM], acc = 0.0, prev = y[0];
    double t0 = now();
    for (long k = 0; k < n; k++) {
        for (int i = 0; i < DIM; i++) {
            double s = q1[i] * y[k] + q0[i] * prev;
            for (int j = 0; j < DIM; j++) s += p[i][j] * w[j];
            next[i] = s;
        }
        for (int i = 0; i < DIM; i++) w[i] = next[i];
        prev = y[k];
        acc += w[DIM - 1];
    }
    double s = now() - t0;
    sink = acc;
    return s;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: fmu_step OURS.so FEEDTHROUGH.so [STEPS]\n");
        return 1;
    }
    long n = argc > 3 ? atol(argv[3]) : 1000000;
    double h = 0.0005;
    double *y = malloc(n * sizeof *y);
    for (long j = 0; j < n; j++) y[j] = 1e-4 * sin(0.01 * j);
    const char *guid = "{5f3c8a2e-9b1d-4e67-a0c4-d7f1e2b3c4a5}";
    Fmu kalman = open_fmu(argv[1], guid, 9, 10, -1);
    Fmu seed = open_fmu(argv[1], guid, 9, 10, 0);
    Fmu feed = open_fmu(argv[2], "{37B954F1-CC86-4D8F-B97F-C7C36F6670D2}", 7, 8, -1);
    double best[4] = {1e9, 1e9, 1e9, 1e9};
    for (int round = 0; round < 7; round++) {
        double t[4] = {run_fmu(&kalman, y, n, h) / n, run_fmu(&seed, y, n, h) / n, run_dense(y, n) / n,
                       run_fmu(&feed, y, n, h) / n};
        for (int i = 0; i < 4; i++) best[i] = t[i] < best[i] ? t[i] : best[i];
    }
    printf("%-62s %8.2f ns/step\n", "DynamicForceSensor, default (Kalman): SetReal + DoStep + GetReal", 1e9 * best[0]);
    printf("%-62s %8.2f ns/step\n", "DynamicForceSensor, estimator = 0 (eq. (12)): the same", 1e9 * best[1]);
    printf("%-62s %8.2f ns/step\n", "naive dense 7x7 recursion (plain C, no FMI)", 1e9 * best[2]);
    printf("%-62s %8.2f ns/step\n", "Reference-FMUs Feedthrough: SetReal + DoStep + GetReal", 1e9 * best[3]);
    printf("ratio Kalman / dense 7x7:       %.2f\n", best[0] / best[2]);
    printf("ratio eq. (12) / dense 7x7:     %.2f\n", best[1] / best[2]);
    printf("ratio Kalman / Feedthrough:     %.2f\n", best[0] / best[3]);
    printf("ratio eq. (12) / Feedthrough:   %.2f\n", best[1] / best[3]);
    return 0;
}
