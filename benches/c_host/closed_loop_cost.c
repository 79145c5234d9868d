/*
 * Cost of one closed-loop communication step (Reference -> controller ->
 * FlexibleJoint, h = 1 ms) through the FMI 2.0 C API of the built FMUs, in
 * the call orders real hosts use, beside the same arithmetic written in
 * plain C in this file, all in one binary (compile at -O3; scripts/bench).
 *
 *   gauss-seidel  reference doStep and get; plant get; controller set its 9
 *                 inputs, doStep, get tau; plant set tau, doStep (fmpy's and
 *                 OMSimulator's masters, most hand-written ones);
 *   project       plant get, reference get, controller set and get, plant
 *                 set tau, then every doStep (study/closed_loop.py);
 *   plain-c       the reference sine, the law and one RK4 step of the plant,
 *                 computed here directly, with the parameters read at run
 *                 time: the floor an FMU cannot beat (ratios are to it);
 *   plain-c-constants  the same with the parameters as compile-time
 *                 constants, which the compiler folds (for reference);
 *   plain-c-law-first  plain C with the RK4 step made to wait for the law
 *                 (x1 += 0 * tau, which changes no value): what plain C
 *                 costs when the CPU cannot work on the law and the plant's
 *                 sines at once, as it can in one short loop (for reference);
 *   gauss-seidel-fmi3  the Gauss-Seidel loop through the fmi3 functions of
 *                 the same binaries (which the FMI 3.0 FMUs carry too),
 *                 instantiated with the FMI 3.0 FMUs' tokens;
 *   gauss-seidel-unchecked  the Gauss-Seidel loop on the binaries in
 *                 <unchecked-dir>, built with the feature unchecked-floor:
 *                 get, set and doStep without any check, the floor of an FMU
 *                 step (for reference; only if that directory is given).
 *
 * Every variant runs the paper's tracking case (the FMUs' defaults: sin(0.5 t)
 * from rest) for STEPS steps per round; rounds interleave the variants so
 * that the machine's load hits all alike. Prints one JSON object.
 *
 * Usage: closed_loop_cost <fmu-dir> <rounds> [<controller>] [--unchecked <unchecked-dir>],
 * where <fmu-dir> holds, per model, <Model>/binaries/linux64/<Model>.so
 * (extracted from the .fmu) and <Model>/interface.txt ("guid <GUID>", "token
 * <FMI 3.0 instantiation token>" and "vr <name> <value reference>" lines, written from modelDescription.xml by
 * benches/c_host/prepare.py); <unchecked-dir> the same with the unchecked
 * binaries; <controller> (synergetic or sliding_mode) runs that one only.
 * The loops are functions of their own (noinline), so that callgrind can
 * count the instructions of each: valgrind --tool=callgrind
 * --toggle-collect=<loop> (the unchecked variant runs gauss_seidel_loop too:
 * count it by giving <unchecked-dir> as <fmu-dir>).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"
#include "fmi3Functions.h"

#define STEPS 2000
#define H 1e-3

/* ------------------------------------------------------------------ */
/* The same arithmetic in plain C: the project's own code, written for
 * this benchmark from docs/DERIVATION.md (not generated from the Rust).
 *
 * Its parameters (plant, gains, reference) are read at run time from a
 * global the compiler cannot see through, as the FMUs read theirs: that
 * is the comparison (plain_c). The same code with the parameters as
 * compile-time constants (plain_c_constants) lets the compiler fold them
 * (a division by I = 1 vanishes, K / T3 is computed once at compile time):
 * less arithmetic than any parameterised code does, shown for reference. */

typedef struct { double m, l, g, I, J, k; } Plant;
typedef struct {
    Plant plant;
    double K, T1, T2, T3;            /* synergetic */
    double A1, A2, A3, GAMMA, PHI;   /* sliding mode */
    double tau_max, omega;           /* torque limit; reference sin(omega t) */
} Parameters;

/* The paper's case, the FMUs' defaults. */
static const Parameters PAPER = {
    {1.0, 1.0, 9.81, 1.0, 1.0, 50.0}, -31.0, 0.2, 0.2, 0.3, 27.0, 27.0, 9.0, 1040.0, 1.0, 10.0, 0.5,
};
/* A copy of PAPER made in main: external linkage, so the compiler cannot
 * assume its values. */
Parameters runtime_parameters;

static inline void derivative(const Plant *p, const double x[4], double tau, double out[4]) {
    double spring = p->k * (x[0] - x[2]);
    out[0] = x[1];
    out[1] = (-p->m * p->g * p->l * sin(x[0]) - spring) / p->I;
    out[2] = x[3];
    out[3] = (spring + tau) / p->J;
}

static inline void rk4(const Plant *p, double x[4], double tau, double h) {
    double k1[4], k2[4], k3[4], k4[4], y[4];
    derivative(p, x, tau, k1);
    for (int i = 0; i < 4; i++) y[i] = x[i] + 0.5 * h * k1[i];
    derivative(p, y, tau, k2);
    for (int i = 0; i < 4; i++) y[i] = x[i] + 0.5 * h * k2[i];
    derivative(p, y, tau, k3);
    for (int i = 0; i < 4; i++) y[i] = x[i] + h * k3[i];
    derivative(p, y, tau, k4);
    for (int i = 0; i < 4; i++) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

/* xd = sin(w t) and its four derivatives. */
static inline void reference(const Parameters *q, double t, double r[5]) {
    const double w = q->omega;
    double s = sin(w * t), c = cos(w * t);
    r[0] = s;
    r[1] = w * c;
    r[2] = -w * w * s;
    r[3] = -w * w * w * c;
    r[4] = w * w * w * w * s;
}

static inline double limit(double v, double max) { return v > max ? max : (v < -max ? -max : v); }

/* Tracking errors e1..e4 and the terms both laws share. */
typedef struct { double a, b, sin1, cos1, f1, e1, e2, e3, e4; } Errors;

static inline Errors errors(const Plant *p, const double x[4], const double r[5]) {
    Errors e;
    e.a = p->m * p->g * p->l / p->I;
    e.b = p->k / p->I;
    e.sin1 = sin(x[0]);
    e.cos1 = cos(x[0]);
    e.f1 = -e.a * e.sin1 - e.b * (x[0] - x[2]);
    double df1 = -(e.a * e.cos1 + e.b) * x[1] + e.b * x[3];
    e.e1 = x[0] - r[0];
    e.e2 = x[1] - r[1];
    e.e3 = e.f1 - r[2];
    e.e4 = df1 - r[3];
    return e;
}

/* Synergetic law on the paper's outer manifold (K, T1, T2, T3). */
static inline double synergetic(const Parameters *q, const double x[4], const double r[5]) {
    const Plant *p = &q->plant;
    Errors e = errors(p, x, r);
    double c0 = q->K / q->T3, c1 = q->K - 1.0 / q->T3;
    double w = -r[1] / q->T3, dw = -r[2] / q->T3, ddw = -r[3] / q->T3;
    double v = c0 * e.e1 + c1 * e.e2 + w;
    double ratio = e.a / e.b;
    double phi2 = x[0] + ratio * e.sin1 + v / e.b;
    double psi2 = x[2] - phi2;
    double dphi2 = x[1] * (1.0 + ratio * e.cos1) + (c0 * e.e2 + c1 * e.e3 + dw) / e.b;
    double ddphi2 = e.f1 * (1.0 + ratio * e.cos1) - ratio * x[1] * x[1] * e.sin1 + (c0 * e.e3 + c1 * e.e4 + ddw) / e.b;
    double phi1 = dphi2 - psi2 / q->T2;
    double s1 = x[3] - phi1;
    double dphi1 = ddphi2 - (x[3] - dphi2) / q->T2;
    double tau_cmd = -p->k * (x[0] - x[2]) + p->J * (dphi1 - s1 / q->T1);
    return limit(tau_cmd, q->tau_max);
}

/* Sliding mode law, sigma = A1 e1 + A2 e2 + A3 e3 + e4, gain GAMMA, boundary layer PHI. */
static inline double sliding_mode(const Parameters *q, const double x[4], const double r[5]) {
    const Plant *p = &q->plant;
    Errors e = errors(p, x, r);
    double spring_acceleration = p->k / p->J * (x[0] - x[2]);
    double f1_rate = e.a * x[1] * x[1] * e.sin1 - (e.a * e.cos1 + e.b) * e.f1 + e.b * spring_acceleration;
    double sigma = q->A1 * e.e1 + q->A2 * e.e2 + q->A3 * e.e3 + e.e4;
    double drift = q->A1 * e.e2 + q->A2 * e.e3 + q->A3 * e.e4 + f1_rate - r[4];
    double tau_cmd = (-q->GAMMA * limit(sigma / q->PHI, 1.0) - drift) / (e.b / p->J);
    return limit(tau_cmd, q->tau_max);
}

/* The whole closed loop in plain C; returns the final q1 (kept live). With
 * law_first, the RK4 step waits for the law: x1 + 0 * tau is x1 for any
 * finite tau, but the compiler must keep it and the CPU must wait for it. */
static inline __attribute__((always_inline)) double closed_loop(const Parameters *q, int sliding, int law_first) {
    double x[4] = {0, 0, 0, 0}, r[5];
    for (int n = 0; n < STEPS; n++) {
        double t = n * H;
        reference(q, t, r);
        double tau = sliding ? sliding_mode(q, x, r) : synergetic(q, x, r);
        if (law_first) x[0] += 0.0 * tau;
        rk4(&q->plant, x, tau, H);
    }
    return x[0];
}

/* Parameters read at run time: the comparison. */
__attribute__((noinline)) static double plain_loop(int sliding) { return closed_loop(&runtime_parameters, sliding, 0); }

/* Parameters as compile-time constants, for reference. */
__attribute__((noinline)) static double plain_constants_loop(int sliding) { return closed_loop(&PAPER, sliding, 0); }

/* Plain C with the plant's step after the law, for reference. */
__attribute__((noinline)) static double plain_law_first_loop(int sliding) {
    return closed_loop(&runtime_parameters, sliding, 1);
}

/* ------------------------------------------------------------------ */
/* A host of the built FMUs */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s %d %s] ", name, (int)status, category);
    vfprintf(stderr, message, args);
    fputc('\n', stderr);
    va_end(args);
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", (int)status, category, message);
}

typedef struct {
    void *library;
    fmi2Component c;
    char guid[128];
    char names[64][32];
    unsigned vrs[64];
    int count;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2GetRealTYPE *get;
    fmi2SetRealTYPE *set;
    fmi2DoStepTYPE *step;
    /* The same binary through FMI 3.0. */
    char token[128];
    fmi3Instance c3;
    fmi3InstantiateCoSimulationTYPE *instantiate3;
    fmi3FreeInstanceTYPE *free_instance3;
    fmi3EnterInitializationModeTYPE *enter3;
    fmi3ExitInitializationModeTYPE *exit_init3;
    fmi3GetFloat64TYPE *get3;
    fmi3SetFloat64TYPE *set3;
    fmi3DoStepTYPE *step3;
} Fmu;

static void *symbol(void *library, const char *name) {
    void *p = dlsym(library, name);
    if (!p) {
        fprintf(stderr, "missing %s\n", name);
        exit(2);
    }
    return p;
}

static void load(Fmu *f, const char *dir, const char *model) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s/interface.txt", dir, model);
    FILE *file = fopen(path, "r");
    if (!file) {
        fprintf(stderr, "cannot read %s\n", path);
        exit(2);
    }
    char word[16];
    f->count = 0;
    while (fscanf(file, "%15s", word) == 1) {
        if (strcmp(word, "guid") == 0) {
            if (fscanf(file, "%127s", f->guid) != 1) exit(2);
        } else if (strcmp(word, "token") == 0) {
            if (fscanf(file, "%127s", f->token) != 1) exit(2);
        } else if (fscanf(file, "%31s %u", f->names[f->count], &f->vrs[f->count]) == 2 && f->count < 63) {
            f->count++;
        }
    }
    fclose(file);
    /* RTLD_LOCAL: the four libraries export the same symbols. */
    snprintf(path, sizeof path, "%s/%s/binaries/linux64/%s.so", dir, model, model);
    f->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!f->library) {
        fprintf(stderr, "%s\n", dlerror());
        exit(2);
    }
    f->instantiate = symbol(f->library, "fmi2Instantiate");
    f->free_instance = symbol(f->library, "fmi2FreeInstance");
    f->setup = symbol(f->library, "fmi2SetupExperiment");
    f->enter = symbol(f->library, "fmi2EnterInitializationMode");
    f->exit_init = symbol(f->library, "fmi2ExitInitializationMode");
    f->get = symbol(f->library, "fmi2GetReal");
    f->set = symbol(f->library, "fmi2SetReal");
    f->step = symbol(f->library, "fmi2DoStep");
    f->instantiate3 = symbol(f->library, "fmi3InstantiateCoSimulation");
    f->free_instance3 = symbol(f->library, "fmi3FreeInstance");
    f->enter3 = symbol(f->library, "fmi3EnterInitializationMode");
    f->exit_init3 = symbol(f->library, "fmi3ExitInitializationMode");
    f->get3 = symbol(f->library, "fmi3GetFloat64");
    f->set3 = symbol(f->library, "fmi3SetFloat64");
    f->step3 = symbol(f->library, "fmi3DoStep");
}

static unsigned vr(const Fmu *f, const char *name) {
    for (int i = 0; i < f->count; i++)
        if (strcmp(f->names[i], name) == 0) return f->vrs[i];
    fprintf(stderr, "no variable %s\n", name);
    exit(2);
}

/* A status of either standard (the same numbers, fmi2OK = fmi3OK = 0). */
static void check(int status, const char *what) {
    if (status != fmi2OK) {
        fprintf(stderr, "%s returned %d\n", what, (int)status);
        exit(3);
    }
}

static void start(Fmu *f, const char *name) {
    f->c = f->instantiate(name, fmi2CoSimulation, f->guid, "", &CALLBACKS, fmi2False, fmi2False);
    if (!f->c) {
        fprintf(stderr, "fmi2Instantiate of %s failed\n", name);
        exit(3);
    }
    check(f->setup(f->c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    check(f->enter(f->c), "fmi2EnterInitializationMode");
    check(f->exit_init(f->c), "fmi2ExitInitializationMode");
}

static void start3(Fmu *f, const char *name) {
    f->c3 = f->instantiate3(name, f->token, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0, NULL, logger3,
                            NULL);
    if (!f->c3) {
        fprintf(stderr, "fmi3InstantiateCoSimulation of %s failed\n", name);
        exit(3);
    }
    check(f->enter3(f->c3, fmi3False, 0.0, 0.0, fmi3False, 0.0), "fmi3EnterInitializationMode");
    check(f->exit_init3(f->c3), "fmi3ExitInitializationMode");
}

typedef struct {
    Fmu *reference, *controller, *plant;
    unsigned state_vr[4], reference_vr[5], input_vr[9], tau_vr, plant_tau_vr;
} Loop;

/* The loop's three instances, through FMI 2.0 or FMI 3.0. */
static void instantiate_loop(Loop *loop, int fmi3) {
    Fmu *fmus[3] = {loop->reference, loop->controller, loop->plant};
    const char *names[3] = {"reference", "controller", "plant"};
    for (int k = 0; k < 3; k++) (fmi3 ? start3 : start)(fmus[k], names[k]);
}

static void free_loop(Loop *loop, int fmi3) {
    Fmu *fmus[3] = {loop->reference, loop->controller, loop->plant};
    for (int k = 0; k < 3; k++) {
        if (fmi3)
            fmus[k]->free_instance3(fmus[k]->c3);
        else
            fmus[k]->free_instance(fmus[k]->c);
    }
}

/* Gauss-Seidel: each FMU is brought to t + h before its outputs feed the next. */
__attribute__((noinline)) static double gauss_seidel_loop(Loop *l) {
    double x[4], in[9], tau;
    for (int n = 0; n < STEPS; n++) {
        double t = n * H;
        Fmu *r = l->reference, *c = l->controller, *p = l->plant;
        check(r->step(r->c, t, H, fmi2True), "reference doStep");
        check(r->get(r->c, l->reference_vr, 5, in + 4), "reference get");
        check(p->get(p->c, l->state_vr, 4, x), "plant get");
        memcpy(in, x, sizeof x);
        check(c->set(c->c, l->input_vr, 9, in), "controller set");
        check(c->step(c->c, t, H, fmi2True), "controller doStep");
        check(c->get(c->c, &l->tau_vr, 1, &tau), "controller get");
        check(p->set(p->c, &l->plant_tau_vr, 1, &tau), "plant set");
        check(p->step(p->c, t, H, fmi2True), "plant doStep");
    }
    check(l->plant->get(l->plant->c, l->state_vr, 4, x), "plant get");
    return x[0];
}

/* The Gauss-Seidel loop through the fmi3 functions. */
__attribute__((noinline)) static double gauss_seidel3_loop(Loop *l) {
    double x[4], in[9], tau;
    fmi3Boolean event, terminate, early;
    fmi3Float64 last;
    for (int n = 0; n < STEPS; n++) {
        double t = n * H;
        Fmu *r = l->reference, *c = l->controller, *p = l->plant;
        check(r->step3(r->c3, t, H, fmi3True, &event, &terminate, &early, &last), "reference doStep");
        check(r->get3(r->c3, l->reference_vr, 5, in + 4, 5), "reference get");
        check(p->get3(p->c3, l->state_vr, 4, x, 4), "plant get");
        memcpy(in, x, sizeof x);
        check(c->set3(c->c3, l->input_vr, 9, in, 9), "controller set");
        check(c->step3(c->c3, t, H, fmi3True, &event, &terminate, &early, &last), "controller doStep");
        check(c->get3(c->c3, &l->tau_vr, 1, &tau, 1), "controller get");
        check(p->set3(p->c3, &l->plant_tau_vr, 1, &tau, 1), "plant set");
        check(p->step3(p->c3, t, H, fmi3True, &event, &terminate, &early, &last), "plant doStep");
    }
    check(l->plant->get3(l->plant->c3, l->state_vr, 4, x, 4), "plant get");
    return x[0];
}

/* The project's order: exchange everything at t, then step every FMU. */
__attribute__((noinline)) static double project_loop(Loop *l) {
    double x[4], in[9], tau;
    for (int n = 0; n < STEPS; n++) {
        double t = n * H;
        Fmu *r = l->reference, *c = l->controller, *p = l->plant;
        check(p->get(p->c, l->state_vr, 4, x), "plant get");
        check(r->get(r->c, l->reference_vr, 5, in + 4), "reference get");
        memcpy(in, x, sizeof x);
        check(c->set(c->c, l->input_vr, 9, in), "controller set");
        check(c->get(c->c, &l->tau_vr, 1, &tau), "controller get");
        check(p->set(p->c, &l->plant_tau_vr, 1, &tau), "plant set");
        check(r->step(r->c, t, H, fmi2True), "reference doStep");
        check(c->step(c->c, t, H, fmi2True), "controller doStep");
        check(p->step(p->c, t, H, fmi2True), "plant doStep");
    }
    check(l->plant->get(l->plant->c, l->state_vr, 4, x), "plant get");
    return x[0];
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* The 1-minute load average, from /proc/loadavg (-1 if unreadable). */
static double load_average(void) {
    double load = -1.0;
    FILE *file = fopen("/proc/loadavg", "r");
    if (file) {
        if (fscanf(file, "%lf", &load) != 1) load = -1.0;
        fclose(file);
    }
    return load;
}

static int compare(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* A variant's best and median nanoseconds per step over the rounds. */
typedef struct {
    const char *name;
    double *ns;
    double final_q1;
} Variant;

static void summary(const Variant *v, int rounds, double *best, double *median) {
    double *sorted = malloc(rounds * sizeof(double));
    memcpy(sorted, v->ns, rounds * sizeof(double));
    qsort(sorted, rounds, sizeof(double), compare);
    *best = sorted[0];
    *median = rounds % 2 ? sorted[rounds / 2] : 0.5 * (sorted[rounds / 2 - 1] + sorted[rounds / 2]);
    free(sorted);
}

/* The FMUs of one directory: the reference, the plant and both controllers. */
typedef struct {
    Fmu reference, plant, controllers[2];
} Fmus;

static const char *CONTROLLER_MODELS[2] = {"SynergeticController", "SlidingModeController"};

static void load_all(Fmus *f, const char *dir) {
    load(&f->reference, dir, "Reference");
    load(&f->plant, dir, "FlexibleJoint");
    for (int i = 0; i < 2; i++) load(&f->controllers[i], dir, CONTROLLER_MODELS[i]);
}

/* The closed loop of controller i of f, its value references looked up. */
static Loop loop_of(Fmus *f, int i) {
    Loop loop = {.reference = &f->reference, .controller = &f->controllers[i], .plant = &f->plant};
    const char *states[4] = {"q1", "dq1", "q2", "dq2"};
    const char *refs[5] = {"xd", "dxd", "d2xd", "d3xd", "d4xd"};
    for (int k = 0; k < 4; k++) loop.state_vr[k] = vr(&f->plant, states[k]);
    for (int k = 0; k < 5; k++) loop.reference_vr[k] = vr(&f->reference, refs[k]);
    for (int k = 0; k < 4; k++) loop.input_vr[k] = vr(loop.controller, states[k]);
    for (int k = 0; k < 5; k++) loop.input_vr[4 + k] = vr(loop.controller, refs[k]);
    loop.tau_vr = vr(loop.controller, "tau");
    loop.plant_tau_vr = vr(&f->plant, "tau");
    return loop;
}

/* One round of a loop through FMUs (FMI 3.0 if fmi3), fresh instances,
 * instantiation not timed. */
static double time_loop(Loop *loop, double (*run)(Loop *), int fmi3, double *final_q1) {
    instantiate_loop(loop, fmi3);
    double started = now();
    *final_q1 = run(loop);
    double ns = 1e9 * (now() - started) / STEPS;
    free_loop(loop, fmi3);
    return ns;
}

static void usage(const char *program) {
    fprintf(stderr, "usage: %s <fmu-dir> <rounds> [synergetic|sliding_mode] [--unchecked <unchecked-dir>]\n", program);
    exit(2);
}

int main(int argc, char **argv) {
    if (argc < 3) usage(argv[0]);
    const char *only = NULL, *unchecked_dir = NULL;
    for (int a = 3; a < argc; a++) {
        if (strcmp(argv[a], "--unchecked") == 0 && a + 1 < argc)
            unchecked_dir = argv[++a];
        else if (!only && argv[a][0] != '-')
            only = argv[a];
        else
            usage(argv[0]);
    }
    int rounds = atoi(argv[2]);
    if (rounds < 1) rounds = 1;
    const char *labels[2] = {"synergetic", "sliding_mode"};
    runtime_parameters = PAPER;
    static Fmus fmus, unchecked;
    load_all(&fmus, argv[1]);
    if (unchecked_dir) load_all(&unchecked, unchecked_dir);
    const Fmu *plant = &fmus.plant;

    /* One instantiation timed on its own: the first in the process. */
    double t0 = now();
    fmi2Component first = plant->instantiate("first", fmi2CoSimulation, plant->guid, "", &CALLBACKS, fmi2False, fmi2False);
    double first_instantiate_us = 1e6 * (now() - t0);
    plant->free_instance(first);
    t0 = now();
    first = plant->instantiate("second", fmi2CoSimulation, plant->guid, "", &CALLBACKS, fmi2False, fmi2False);
    double second_instantiate_us = 1e6 * (now() - t0);
    plant->free_instance(first);

    double load_start = load_average();
    printf("{\n  \"steps_per_round\": %d,\n  \"rounds\": %d,\n", STEPS, rounds);
    printf("  \"first_instantiate_us\": %.2f,\n  \"second_instantiate_us\": %.2f,\n", first_instantiate_us,
           second_instantiate_us);
    printf("  \"controllers\": {\n");
    int printed = 0;
    for (int i = 0; i < 2; i++) {
        if (only && strcmp(only, labels[i]) != 0) continue;
        Loop loop = loop_of(&fmus, i);
        Loop unchecked_loop = unchecked_dir ? loop_of(&unchecked, i) : loop;

        /* The unchecked variant last: it runs only if its directory is given. */
        enum {
            GAUSS_SEIDEL,
            PROJECT_ORDER,
            PLAIN_C,
            PLAIN_C_CONSTANTS,
            PLAIN_C_LAW_FIRST,
            GAUSS_SEIDEL_FMI3,
            UNCHECKED,
            VARIANTS
        };
        Variant variants[VARIANTS] = {
            [GAUSS_SEIDEL] = {.name = "gauss_seidel"},
            [PROJECT_ORDER] = {.name = "project_order"},
            [PLAIN_C] = {.name = "plain_c"},
            [PLAIN_C_CONSTANTS] = {.name = "plain_c_constants"},
            [PLAIN_C_LAW_FIRST] = {.name = "plain_c_law_first"},
            [GAUSS_SEIDEL_FMI3] = {.name = "gauss_seidel_fmi3"},
            [UNCHECKED] = {.name = "gauss_seidel_unchecked"},
        };
        int variant_count = unchecked_dir ? VARIANTS : UNCHECKED;
        for (int v = 0; v < variant_count; v++) variants[v].ns = calloc(rounds, sizeof(double));
        for (int round = 0; round < rounds; round++) {
            for (int v = 0; v < variant_count; v++) {
                double *ns = &variants[v].ns[round], *q1 = &variants[v].final_q1, started;
                switch (v) {
                case GAUSS_SEIDEL: *ns = time_loop(&loop, gauss_seidel_loop, 0, q1); break;
                case PROJECT_ORDER: *ns = time_loop(&loop, project_loop, 0, q1); break;
                case GAUSS_SEIDEL_FMI3: *ns = time_loop(&loop, gauss_seidel3_loop, 1, q1); break;
                case UNCHECKED: *ns = time_loop(&unchecked_loop, gauss_seidel_loop, 0, q1); break;
                default:
                    started = now();
                    *q1 = v == PLAIN_C             ? plain_loop(i)
                          : v == PLAIN_C_CONSTANTS ? plain_constants_loop(i)
                                                   : plain_law_first_loop(i);
                    *ns = 1e9 * (now() - started) / STEPS;
                }
            }
        }
        double plain_best, plain_median;
        summary(&variants[PLAIN_C], rounds, &plain_best, &plain_median);
        printf("%s    \"%s\": {\n", printed++ ? ",\n" : "", labels[i]);
        for (int v = 0; v < variant_count; v++) {
            double best, median;
            summary(&variants[v], rounds, &best, &median);
            printf("      \"%s\": {\"best_ns\": %.2f, \"median_ns\": %.2f, \"ratio_best\": %.3f, "
                   "\"ratio_median\": %.3f, \"final_q1\": %.17g}%s\n",
                   variants[v].name, best, median, best / plain_best, median / plain_median, variants[v].final_q1,
                   v < variant_count - 1 ? "," : "");
            free(variants[v].ns);
        }
        printf("    }");
    }
    printf("\n  },\n  \"loadavg_start\": %.2f,\n  \"loadavg_end\": %.2f\n}\n", load_start, load_average());
    return 0;
}
