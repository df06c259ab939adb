/* A trivial FMI 2.0 co-simulation slave, y_i = k u_i, the speed reference of
 * benches/fmu_step.rs: the same calls as the estimator's communication step, with
 * nothing behind them but a multiplication. Compiled by the bench with `cc`. */
#include <stddef.h>
#include <stdlib.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef int fmi2Status; /* fmi2OK = 0, fmi2Error = 3 */

#define N 8

typedef struct {
    double k;
    double u[N];
    double y[N];
    double time;
} Trivial;

fmi2Component fmi2Instantiate(const char *name, int type, const char *guid,
                              const char *resources, const void *functions,
                              fmi2Boolean visible, fmi2Boolean logging) {
    (void)name; (void)type; (void)guid; (void)resources; (void)functions;
    (void)visible; (void)logging;
    Trivial *t = calloc(1, sizeof(Trivial));
    if (t) t->k = 2.0;
    return t;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol,
                               fmi2Real start, fmi2Boolean sd, fmi2Real stop) {
    (void)td; (void)tol; (void)sd; (void)stop;
    if (!c) return 3;
    ((Trivial *)c)->time = start;
    return 0;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return c ? 0 : 3; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return c ? 0 : 3; }

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference *vr, size_t n,
                       const fmi2Real *v) {
    Trivial *t = c;
    if (!t || (n && (!vr || !v))) return 3;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N) return 3;
        t->u[vr[i]] = v[i];
    }
    return 0;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference *vr, size_t n,
                       fmi2Real *v) {
    Trivial *t = c;
    if (!t || (n && (!vr || !v))) return 3;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N) return 3;
        v[i] = t->y[vr[i]];
    }
    return 0;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t0, fmi2Real h, fmi2Boolean no_prior) {
    Trivial *t = c;
    (void)t0; (void)no_prior;
    if (!t || !(h > 0.0)) return 3;
    for (int i = 0; i < N; i++) t->y[i] = t->k * t->u[i];
    t->time += h;
    return 0;
}
