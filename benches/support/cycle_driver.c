/* A master's communication step, N times, for instruction counts under callgrind:
 * fmi2SetReal of the three inputs, fmi2DoStep, fmi2GetReal of four outputs, as
 * benches/fmu_step.rs times it. scripts/callgrind-step.sh builds and runs it on the
 * estimator's library and on the trivial FMU (benches/support/trivial_fmu.c); callgrind's
 * `--toggle-collect=run_cycles` counts the cycles only, not loading or initialisation.
 *
 *   cycle_driver LIBRARY N [RESOURCES_DIR GUID [THRUST_ESTIMATOR [ROTOR_SPEED GEN_TORQUE]]]
 *
 * Without RESOURCES_DIR the library is taken for the trivial FMU (value references 0-3).
 * THRUST_ESTIMATOR (1 kf_rls, 2 akf, 3 fused; 0 the calibration's own) is set as the
 * parameter before initialisation. The operating point is the rotor speed [rad/s] and
 * the generator torque [N.m] (which only fused reads), by default the WindPACT 1.5 MW's
 * near rated: 2.0 rad/s, 5.9e3 N.m. */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;

typedef struct {
    void *logger, *allocateMemory, *freeMemory, *stepFinished, *componentEnvironment;
} Callbacks;

typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *,
                                     const Callbacks *, int, int);
typedef fmi2Status (*Setup)(fmi2Component, int, double, double, int, double);
typedef fmi2Status (*Mode)(fmi2Component);
typedef void (*Free)(fmi2Component);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t,
                              const double *);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
typedef fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t,
                                 const int *);
typedef fmi2Status (*DoStep)(fmi2Component, double, double, int);

#define SAMPLES 4096

static SetReal set_real;
static GetReal get_real;
static DoStep do_step;
static double inputs[SAMPLES][3];

static void *sym(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "cycle_driver: %s not exported: %s\n", name, dlerror());
        exit(1);
    }
    return p;
}

/* The cycles callgrind counts. */
__attribute__((noinline)) double run_cycles(fmi2Component c, long n, double h,
                                            const fmi2ValueReference *in,
                                            const fmi2ValueReference *out) {
    double y[4] = {0}, sum = 0.0, t = 0.0;
    for (long k = 0; k < n; k++) {
        /* fmi2Warning (1) is a result: DoStep's monitor findings (status output). */
        if (set_real(c, in, 3, inputs[k % SAMPLES]) > 1) return NAN;
        if (do_step(c, t, h, 1) > 1) return NAN;
        if (get_real(c, out, 4, y) > 1) return NAN;
        sum += y[0];
        t += h;
    }
    return sum;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: cycle_driver LIBRARY N [RESOURCES_DIR GUID [THRUST_ESTIMATOR [ROTOR_SPEED GEN_TORQUE]]]\n");
        return 2;
    }
    long n = atol(argv[2]);
    int trivial = argc < 5;
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "cycle_driver: %s\n", dlerror());
        return 1;
    }
    Instantiate instantiate = (Instantiate)sym(lib, "fmi2Instantiate");
    Setup setup = (Setup)sym(lib, "fmi2SetupExperiment");
    Mode enter = (Mode)sym(lib, "fmi2EnterInitializationMode");
    Mode exit_init = (Mode)sym(lib, "fmi2ExitInitializationMode");
    Free free_instance = (Free)sym(lib, "fmi2FreeInstance");
    set_real = (SetReal)sym(lib, "fmi2SetReal");
    get_real = (GetReal)sym(lib, "fmi2GetReal");
    do_step = (DoStep)sym(lib, "fmi2DoStep");

    char uri[4096] = "";
    if (!trivial) snprintf(uri, sizeof uri, "file://%s", argv[3]);
    Callbacks cb = {0};
    fmi2Component c = instantiate("driver", 1 /* fmi2CoSimulation */, trivial ? "" : argv[4],
                                  uri, &cb, 0, 0);
    if (!c) {
        fprintf(stderr, "cycle_driver: fmi2Instantiate failed\n");
        return 1;
    }
    int method = argc > 5 ? atoi(argv[5]) : 0;
    if (setup(c, 0, 0.0, 0.0, 0, 0.0) || enter(c)) return 1;
    if (method) {
        SetInteger set_integer = (SetInteger)sym(lib, "fmi2SetInteger");
        fmi2ValueReference vr = 21; /* thrust_estimator */
        if (set_integer(c, &vr, 1, &method)) return 1;
    }
    if (exit_init(c)) return 1;
    double omega = argc > 7 ? atof(argv[6]) : 2.0;
    double tg = argc > 7 ? atof(argv[7]) : 5.9e3;
    if (!trivial) {
        fmi2ValueReference vr = 7; /* generator_torque */
        if (set_real(c, &vr, 1, &tg)) return 1;
    }
    /* About the WindPACT default's operating point: deflection about its offset, the
     * rotor near rated speed, a little pitch, each varying at its own rate. */
    for (int k = 0; k < SAMPLES; k++) {
        inputs[k][0] = 0.157 + 0.05 * sin(0.37 * k);
        inputs[k][1] = omega * (1.0 + 0.05 * sin(0.011 * k));
        inputs[k][2] = 0.05 + 0.03 * sin(0.007 * k);
    }
    static const fmi2ValueReference in_est[3] = {1, 2, 3}, out_est[4] = {10, 11, 12, 13};
    static const fmi2ValueReference in_triv[3] = {0, 1, 2}, out_triv[4] = {0, 1, 2, 3};
    double h = 0.0125;
    if (!trivial) {
        fmi2ValueReference vr = 30; /* sample_time */
        if (get_real(c, &vr, 1, &h)) return 1;
    }
    double s = run_cycles(c, n, h, trivial ? in_triv : in_est,
                          trivial ? out_triv : out_est);
    free_instance(c);
    if (isnan(s)) {
        fprintf(stderr, "cycle_driver: a call failed\n");
        return 1;
    }
    printf("%ld cycles, mean of output 0: %.6g\n", n, s / n);
    return 0;
}
