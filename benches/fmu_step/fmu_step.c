/* One FMU step as a co-simulation master pays it, against two peers, in one invocation:
 *
 *   ours         SetReal(strain) + DoStep + GetReal(force) on the shipped DynamicForceSensor,
 *                with its default estimator (the Kalman filter) and with eq. (12); and with
 *                two gauges, force and moment (gauges = loads = 2): two strains in, both
 *                loads out
 *   dense        a naive dense 7x7 recursion w <- P w + q1 y + q0 y_prev in plain C (what
 *                eq. (12) with N = 3 costs without an FMI layer)
 *   feedthrough  the same three calls on the FMI project's Reference-FMUs Feedthrough (its
 *                generic glue and a model that only copies its input)
 *   fmi3         the same binary through its FMI 3.0 entry points: fmi3SetFloat64 +
 *                fmi3DoStep + fmi3GetFloat64, Kalman and eq. (12), against the FMI 2.0 step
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

/* FMI 3.0 (fmi3FunctionTypes.h); fmi3Boolean is C's bool. */
typedef _Bool Bool3;
typedef Component (*Instantiate3)(const char *, const char *, const char *, Bool3, Bool3, Bool3, Bool3,
                                  const unsigned *, size_t, void *, void *, void *);
typedef Status (*Enter3)(Component, Bool3, double, double, Bool3, double);
typedef Status (*Values3)(Component, const unsigned *, size_t, double *, size_t);
typedef Status (*SetValues3)(Component, const unsigned *, size_t, const double *, size_t);
typedef Status (*SetIntegers3)(Component, const unsigned *, size_t, const int *, size_t);
typedef Status (*DoStep3)(Component, double, double, Bool3, Bool3 *, Bool3 *, Bool3 *, double *);

typedef struct {
    Component c;
    Values3 get;
    SetValues3 set;
    DoStep3 step;
    double t;
} Fmu3;

static void quiet(void *env, const char *name, Status s, const char *cat, const char *msg, ...) {
    (void)env; (void)name; (void)s; (void)cat; (void)msg;
}

typedef struct {
    Component c;
    Values get;
    SetValues set;
    DoStep step;
    unsigned in[2], out[2];
    size_t n_in, n_out;
    double t; /* its own communication point [s] */
} Fmu;

/* The sensor's parameters a bench run sets before initialisation. */
typedef struct {
    int estimator; /* `estimator` (vr 17), or -1 for the FMU's default */
    int gauges;    /* 2: gauges = loads = 2 (vr 24, 25), alpha = 2 (vr 8) for eq. (12) */
} Setup2;

static void *sym(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "missing %s: %s\n", name, dlerror());
        exit(2);
    }
    return f;
}

static Fmu open_fmu(const char *path, const char *guid, unsigned in, unsigned out, Setup2 set) {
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
    SetIntegers set_integer = (SetIntegers)sym(lib, "fmi2SetInteger");
    const unsigned estimator_vr = 17, shape_vr[2] = {24, 25}, alpha_vr = 8;
    const int shape[2] = {2, 2};
    const double alpha = 2.0;
    if ((set.estimator >= 0 && set_integer(f.c, &estimator_vr, 1, &set.estimator) != 0) ||
        (set.gauges == 2 && set_integer(f.c, shape_vr, 2, shape) != 0) ||
        (set.gauges == 2 && set.estimator == 0 &&
         ((SetValues)sym(lib, "fmi2SetReal"))(f.c, &alpha_vr, 1, &alpha) != 0)) {
        fprintf(stderr, "%s: the bench's parameters were refused\n", path);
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
    f.in[0] = in;
    f.out[0] = out;
    f.n_in = f.n_out = 1;
    if (set.gauges == 2) {
        f.in[1] = 902;  /* gauge2.strain */
        f.out[1] = 26;  /* moment */
        f.n_in = f.n_out = 2;
    }
    f.t = 0.0;
    return f;
}

/* The sensor through its FMI 3.0 entry points, one gauge, `estimator` or -1 for the default. */
static Fmu3 open_fmu3(const char *path, const char *token, int estimator) {
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "%s: %s\n", path, dlerror());
        exit(2);
    }
    Fmu3 f;
    f.c = ((Instantiate3)sym(lib, "fmi3InstantiateCoSimulation"))("bench3", token, NULL, 0, 0, 0, 0, NULL, 0,
                                                                  NULL, NULL, NULL);
    const unsigned estimator_vr = 17;
    if (!f.c || (estimator >= 0 &&
                 ((SetIntegers3)sym(lib, "fmi3SetInt32"))(f.c, &estimator_vr, 1, &estimator, 1) != 0) ||
        ((Enter3)sym(lib, "fmi3EnterInitializationMode"))(f.c, 0, 0.0, 0.0, 0, 0.0) != 0 ||
        ((Phase)sym(lib, "fmi3ExitInitializationMode"))(f.c) != 0) {
        fprintf(stderr, "%s: FMI 3.0 instantiation or initialisation failed\n", path);
        exit(2);
    }
    f.get = (Values3)sym(lib, "fmi3GetFloat64");
    f.set = (SetValues3)sym(lib, "fmi3SetFloat64");
    f.step = (DoStep3)sym(lib, "fmi3DoStep");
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
    double out[2] = {0.0, 0.0}, acc = 0.0;
    double t0 = now();
    for (long j = 0; j < n; j++) {
        /* Gauge 2 reads 0.6 of gauge 1's strain (y holds each sample twice, interleaved). */
        if (f->set(f->c, f->in, f->n_in, &y[2 * j]) != 0 || f->step(f->c, f->t, h, 1) != 0 ||
            f->get(f->c, f->out, f->n_out, out) != 0) {
            fprintf(stderr, "a step failed at %ld\n", j);
            exit(3);
        }
        f->t += h;
        acc += out[0];
    }
    double s = now() - t0;
    sink = acc;
    return s;
}

static double run_fmu3(Fmu3 *f, const double *y, long n, double h) {
    const unsigned in = 9, out_vr = 10;
    double out = 0.0, acc = 0.0, last;
    Bool3 event, terminate, early;
    double t0 = now();
    for (long j = 0; j < n; j++) {
        if (f->set(f->c, &in, 1, &y[2 * j], 1) != 0 ||
            f->step(f->c, f->t, h, 1, &event, &terminate, &early, &last) != 0 ||
            f->get(f->c, &out_vr, 1, &out, 1) != 0) {
            fprintf(stderr, "an FMI 3.0 step failed at %ld\n", j);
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
    double *y = malloc(2 * n * sizeof *y);
    for (long j = 0; j < n; j++) {
        y[2 * j] = 1e-4 * sin(0.01 * j);
        y[2 * j + 1] = 0.6 * y[2 * j];
    }
    double *y1 = malloc(n * sizeof *y1);
    for (long j = 0; j < n; j++) y1[j] = y[2 * j];
    const char *guid = "{5f3c8a2e-9b1d-4e67-a0c4-d7f1e2b3c4a5}";
    Fmu kalman = open_fmu(argv[1], guid, 9, 10, (Setup2){-1, 1});
    Fmu seed = open_fmu(argv[1], guid, 9, 10, (Setup2){0, 1});
    Fmu kalman2 = open_fmu(argv[1], guid, 9, 10, (Setup2){-1, 2});
    Fmu seed2 = open_fmu(argv[1], guid, 9, 10, (Setup2){0, 2});
    Fmu feed = open_fmu(argv[2], "{37B954F1-CC86-4D8F-B97F-C7C36F6670D2}", 7, 8, (Setup2){-1, 1});
    Fmu3 kalman3 = open_fmu3(argv[1], guid, -1);
    Fmu3 seed3 = open_fmu3(argv[1], guid, 0);
    double best[8] = {1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9, 1e9};
    for (int round = 0; round < 7; round++) {
        double t[8] = {run_fmu(&kalman, y, n, h) / n, run_fmu(&seed, y, n, h) / n, run_dense(y1, n) / n,
                       run_fmu(&feed, y, n, h) / n, run_fmu(&kalman2, y, n, h) / n, run_fmu(&seed2, y, n, h) / n,
                       run_fmu3(&kalman3, y, n, h) / n, run_fmu3(&seed3, y, n, h) / n};
        for (int i = 0; i < 8; i++) best[i] = t[i] < best[i] ? t[i] : best[i];
    }
    printf("%-62s %8.2f ns/step\n", "DynamicForceSensor, default (Kalman): SetReal + DoStep + GetReal", 1e9 * best[0]);
    printf("%-62s %8.2f ns/step\n", "DynamicForceSensor, estimator = 0 (eq. (12)): the same", 1e9 * best[1]);
    printf("%-62s %8.2f ns/step\n", "naive dense 7x7 recursion (plain C, no FMI)", 1e9 * best[2]);
    printf("%-62s %8.2f ns/step\n", "Reference-FMUs Feedthrough: SetReal + DoStep + GetReal", 1e9 * best[3]);
    printf("%-62s %8.2f ns/step\n", "gauges = loads = 2, Kalman: SetReal(2) + DoStep + GetReal(2)", 1e9 * best[4]);
    printf("%-62s %8.2f ns/step\n", "gauges = loads = 2, eq. (12) at alpha 2: the same", 1e9 * best[5]);
    printf("%-62s %8.2f ns/step\n", "FMI 3.0, default (Kalman): SetFloat64 + DoStep + GetFloat64", 1e9 * best[6]);
    printf("%-62s %8.2f ns/step\n", "FMI 3.0, estimator = 0 (eq. (12)): the same", 1e9 * best[7]);
    printf("ratio Kalman / dense 7x7:       %.2f\n", best[0] / best[2]);
    printf("ratio eq. (12) / dense 7x7:     %.2f\n", best[1] / best[2]);
    printf("ratio Kalman / Feedthrough:     %.2f\n", best[0] / best[3]);
    printf("ratio eq. (12) / Feedthrough:   %.2f\n", best[1] / best[3]);
    printf("ratio FMI 3.0 / FMI 2.0, Kalman:    %.2f\n", best[6] / best[0]);
    printf("ratio FMI 3.0 / FMI 2.0, eq. (12):  %.2f\n", best[7] / best[1]);
    return 0;
}
