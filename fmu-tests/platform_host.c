/* A minimal FMI 2.0 and FMI 3.0 co-simulation master in C, one source for
 * every platform the FMUs ship (linux64, win64 under Wine, aarch64 Linux
 * under qemu), so that each platform's binary runs through the same host
 * code, built by that platform's C compiler. fmu-tests/test_platforms.py
 * builds and runs it.
 *
 *   platform_host loop SPEC     the closed loop Reference -> controller -> plant
 *   platform_host loop3 SPEC    the same loop through the fmi3 functions
 *                               (SPEC names the FMI 3.0 FMUs' libraries and tokens)
 *   platform_host probes SPEC   misuse probes on the plant
 *   platform_host probes3 SPEC  the same probes through the fmi3 functions
 *   platform_host save SPEC     the plant's serialized FMU state after `steps` steps
 *   platform_host restore SPEC  deserializes `state` and steps on
 *
 * SPEC is a text file of whitespace-separated words (written by the test,
 * which reads every value reference from the FMU's modelDescription.xml):
 *   library ROLE PATH       ROLE: reference, controller or plant
 *   guid ROLE GUID          (FMI 3.0: the instantiation token)
 *   set ROLE real|integer|boolean VR VALUE     a parameter, before initialization
 *   initial VR VALUE        the plant's initial state (see set_initial_state)
 *   plant_outputs N VR...   reference_outputs N VR...
 *   controller_inputs N VR...   controller_outputs N VR...   plant_input VR
 *   steps N   step_size VALUE   nan_input VR   state HEX
 * Every Real VALUE is the 16 hex digits of its IEEE 754 bits, so that no
 * platform's strtod or printf is involved. Output on stdout, one record a
 * line, doubles as the hex of their bits too. */
#ifdef _WIN32
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf and scanf (%llx, %zu) from mingw, not msvcrt's */
#endif
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi3Functions.h"

#ifdef _WIN32
#include <windows.h>
static void *open_library(const char *path) { return (void *)LoadLibraryA(path); }
static void *symbol(void *library, const char *name) { return (void *)GetProcAddress((HMODULE)library, name); }
#else
#include <dlfcn.h>
static void *open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(void *library, const char *name) { return dlsym(library, name); }
#endif

#define MAX_VRS 32
#define MAX_SETTINGS 64
enum role { REFERENCE, CONTROLLER, PLANT, ROLES };
static const char *ROLE_NAMES[ROLES] = {"reference", "controller", "plant"};

typedef struct {
    int role;
    char kind; /* 'r', 'i', 'b' */
    fmi2ValueReference vr;
    uint64_t bits; /* real: IEEE bits; integer and boolean: the value */
} Setting;

typedef struct {
    size_t n;
    fmi2ValueReference vr[MAX_VRS];
} VrList;

typedef struct {
    char library[ROLES][4096];
    char guid[ROLES][256];
    Setting settings[MAX_SETTINGS];
    size_t n_settings;
    Setting initial[8];
    size_t n_initial;
    VrList plant_outputs, reference_outputs, controller_inputs, controller_outputs;
    fmi2ValueReference plant_input, nan_input;
    long steps;
    double step_size;
    unsigned char *state;
    size_t state_size;
} Spec;

/* The functions of one loaded library. */
typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2SetBooleanTYPE *set_boolean;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
} Api;

static void fail(const char *what, const char *detail) {
    fprintf(stderr, "platform_host: %s%s%s\n", what, detail ? ": " : "", detail ? detail : "");
    exit(2);
}

static double from_bits(uint64_t bits) {
    double x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

static void print_double(double x) {
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    printf(" %016llx", (unsigned long long)bits);
}

/* ---- the logger: keeps the last message, counts them ---------------------- */
static char last_message[2048];
static int messages_logged;

static void keep_message(void) {
    for (char *c = last_message; *c; c++)
        if (*c == '\n' || *c == '\r') *c = ' ';
    messages_logged++;
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String format, ...) {
    (void)env, (void)name, (void)status, (void)category;
    va_list args;
    va_start(args, format);
    vsnprintf(last_message, sizeof last_message, format, args);
    va_end(args);
    keep_message();
}

/* FMI 3.0's logger: the message comes formatted. */
static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env, (void)status, (void)category;
    snprintf(last_message, sizeof last_message, "%s", message);
    keep_message();
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

/* ---- reading the spec ----------------------------------------------------- */
static int role_of(const char *word) {
    for (int r = 0; r < ROLES; r++)
        if (strcmp(word, ROLE_NAMES[r]) == 0) return r;
    fail("unknown role", word);
    return -1;
}

static void read_word(FILE *f, char *word, size_t size) {
    char format[16];
    snprintf(format, sizeof format, "%%%zus", size - 1);
    if (fscanf(f, format, word) != 1) fail("spec ends early", NULL);
}

static uint64_t read_hex(FILE *f) {
    char word[64];
    read_word(f, word, sizeof word);
    return strtoull(word, NULL, 16);
}

static long read_long(FILE *f) {
    char word[64];
    read_word(f, word, sizeof word);
    return strtol(word, NULL, 10);
}

static void read_vrs(FILE *f, VrList *list) {
    list->n = (size_t)read_long(f);
    if (list->n > MAX_VRS) fail("too many value references", NULL);
    for (size_t i = 0; i < list->n; i++) list->vr[i] = (fmi2ValueReference)read_long(f);
}

static Spec *read_spec(const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) fail("cannot open spec", path);
    static Spec spec;
    char key[64], word[4096];
    while (fscanf(f, "%63s", key) == 1) {
        if (strcmp(key, "library") == 0) {
            int role = role_of((read_word(f, word, sizeof word), word));
            read_word(f, spec.library[role], sizeof spec.library[role]);
        } else if (strcmp(key, "guid") == 0) {
            int role = role_of((read_word(f, word, sizeof word), word));
            read_word(f, spec.guid[role], sizeof spec.guid[role]);
        } else if (strcmp(key, "set") == 0) {
            if (spec.n_settings == MAX_SETTINGS) fail("too many settings", NULL);
            Setting *s = &spec.settings[spec.n_settings++];
            s->role = role_of((read_word(f, word, sizeof word), word));
            read_word(f, word, sizeof word);
            s->kind = word[0];
            s->vr = (fmi2ValueReference)read_long(f);
            s->bits = s->kind == 'r' ? read_hex(f) : (uint64_t)read_long(f);
        } else if (strcmp(key, "initial") == 0) {
            if (spec.n_initial == 8) fail("too many initial values", NULL);
            Setting *s = &spec.initial[spec.n_initial++];
            s->role = PLANT, s->kind = 'r';
            s->vr = (fmi2ValueReference)read_long(f);
            s->bits = read_hex(f);
        } else if (strcmp(key, "plant_outputs") == 0) {
            read_vrs(f, &spec.plant_outputs);
        } else if (strcmp(key, "reference_outputs") == 0) {
            read_vrs(f, &spec.reference_outputs);
        } else if (strcmp(key, "controller_inputs") == 0) {
            read_vrs(f, &spec.controller_inputs);
        } else if (strcmp(key, "controller_outputs") == 0) {
            read_vrs(f, &spec.controller_outputs);
        } else if (strcmp(key, "plant_input") == 0) {
            spec.plant_input = (fmi2ValueReference)read_long(f);
        } else if (strcmp(key, "nan_input") == 0) {
            spec.nan_input = (fmi2ValueReference)read_long(f);
        } else if (strcmp(key, "steps") == 0) {
            spec.steps = read_long(f);
        } else if (strcmp(key, "step_size") == 0) {
            spec.step_size = from_bits(read_hex(f));
        } else if (strcmp(key, "state") == 0) {
            static char hex[1 << 16];
            read_word(f, hex, sizeof hex);
            spec.state_size = strlen(hex) / 2;
            spec.state = malloc(spec.state_size);
            for (size_t i = 0; i < spec.state_size; i++) {
                char byte[3] = {hex[2 * i], hex[2 * i + 1], 0};
                spec.state[i] = (unsigned char)strtoul(byte, NULL, 16);
            }
        } else {
            fail("unknown spec key", key);
        }
    }
    fclose(f);
    return &spec;
}

/* ---- loading a library ---------------------------------------------------- */
#define LOAD(field, name)                                              \
    do {                                                               \
        api.field = (name##TYPE *)symbol(library, #name);              \
        if (!api.field) fail("library lacks " #name, path);            \
    } while (0)

static Api load(const char *path) {
    void *library = open_library(path);
    if (!library) fail("cannot load library", path);
    Api api;
    LOAD(instantiate, fmi2Instantiate);
    LOAD(free_instance, fmi2FreeInstance);
    LOAD(setup_experiment, fmi2SetupExperiment);
    LOAD(enter_initialization, fmi2EnterInitializationMode);
    LOAD(exit_initialization, fmi2ExitInitializationMode);
    LOAD(terminate, fmi2Terminate);
    LOAD(get_real, fmi2GetReal);
    LOAD(set_real, fmi2SetReal);
    LOAD(set_integer, fmi2SetInteger);
    LOAD(set_boolean, fmi2SetBoolean);
    LOAD(do_step, fmi2DoStep);
    LOAD(get_state, fmi2GetFMUstate);
    LOAD(set_state, fmi2SetFMUstate);
    LOAD(free_state, fmi2FreeFMUstate);
    LOAD(serialized_size, fmi2SerializedFMUstateSize);
    LOAD(serialize, fmi2SerializeFMUstate);
    LOAD(deserialize, fmi2DeSerializeFMUstate);
    return api;
}

/* Any standard's status: OK is 0 in both. */
static void check(int status, const char *call) {
    if (status != fmi2OK) {
        fprintf(stderr, "platform_host: %s returned status %d; last message: %s\n", call, (int)status, last_message);
        exit(1);
    }
}

static void apply(const Api *api, fmi2Component c, const Setting *s) {
    if (s->kind == 'r') {
        double value = from_bits(s->bits);
        check(api->set_real(c, &s->vr, 1, &value), "fmi2SetReal");
    } else if (s->kind == 'i') {
        fmi2Integer value = (fmi2Integer)(int64_t)s->bits;
        check(api->set_integer(c, &s->vr, 1, &value), "fmi2SetInteger");
    } else {
        fmi2Boolean value = s->bits ? fmi2True : fmi2False;
        check(api->set_boolean(c, &s->vr, 1, &value), "fmi2SetBoolean");
    }
}

/* The plant's initial state: the one place that says how it is set (today
 * the start values of its state outputs, before initialization; start3 does
 * the same through FMI 3.0). */
static void set_initial_state(const Api *api, fmi2Component plant, const Spec *spec) {
    for (size_t i = 0; i < spec->n_initial; i++) apply(api, plant, &spec->initial[i]);
}

/* Instantiates ROLE, sets its parameters (and the plant's initial state),
 * and initializes it at t = 0. */
static fmi2Component start(const Api *api, const Spec *spec, int role) {
    fmi2Component c = api->instantiate(ROLE_NAMES[role], fmi2CoSimulation, spec->guid[role], "file:///unused",
                                       &CALLBACKS, fmi2False, fmi2False);
    if (!c) fail("fmi2Instantiate returned NULL", last_message);
    check(api->setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    for (size_t i = 0; i < spec->n_settings; i++)
        if (spec->settings[i].role == role) apply(api, c, &spec->settings[i]);
    if (role == PLANT) set_initial_state(api, c, spec);
    check(api->enter_initialization(c), "fmi2EnterInitializationMode");
    check(api->exit_initialization(c), "fmi2ExitInitializationMode");
    return c;
}

static void get(const Api *api, fmi2Component c, const VrList *vrs, double *values) {
    check(api->get_real(c, vrs->vr, vrs->n, values), "fmi2GetReal");
}

/* ---- the slaves of the loop, of either standard ------------------------------- */

/* What the closed loop asks of its three slaves, by role. */
typedef struct {
    void (*start)(const Spec *spec, int role);
    void (*get)(int role, const VrList *vrs, double *values);
    void (*set)(int role, const fmi2ValueReference *vrs, size_t n, const double *values);
    void (*step)(int role, double t, double h);
    void (*finish)(int role);
} Slaves;

static Api fmi2_api[ROLES];
static fmi2Component fmi2_instance[ROLES];

static void fmi2_start(const Spec *spec, int role) {
    fmi2_api[role] = load(spec->library[role]);
    fmi2_instance[role] = start(&fmi2_api[role], spec, role);
}
static void fmi2_get(int role, const VrList *vrs, double *values) {
    get(&fmi2_api[role], fmi2_instance[role], vrs, values);
}
static void fmi2_set(int role, const fmi2ValueReference *vrs, size_t n, const double *values) {
    check(fmi2_api[role].set_real(fmi2_instance[role], vrs, n, values), "fmi2SetReal");
}
static void fmi2_step(int role, double t, double h) {
    check(fmi2_api[role].do_step(fmi2_instance[role], t, h, fmi2True), "fmi2DoStep");
}
static void fmi2_finish(int role) {
    check(fmi2_api[role].terminate(fmi2_instance[role]), "fmi2Terminate");
    fmi2_api[role].free_instance(fmi2_instance[role]);
}
static const Slaves FMI2_SLAVES = {fmi2_start, fmi2_get, fmi2_set, fmi2_step, fmi2_finish};

/* FMI 3.0: the functions the loop and the probes call. */
typedef struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_initialization;
    fmi3ExitInitializationModeTYPE *exit_initialization;
    fmi3TerminateTYPE *terminate;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetFloat64TYPE *set_float64;
    fmi3SetInt32TYPE *set_int32;
    fmi3SetBooleanTYPE *set_boolean;
    fmi3DoStepTYPE *do_step;
} Api3;

static Api3 load3(const char *path) {
    void *library = open_library(path);
    if (!library) fail("cannot load library", path);
    Api3 api;
    LOAD(instantiate, fmi3InstantiateCoSimulation);
    LOAD(free_instance, fmi3FreeInstance);
    LOAD(enter_initialization, fmi3EnterInitializationMode);
    LOAD(exit_initialization, fmi3ExitInitializationMode);
    LOAD(terminate, fmi3Terminate);
    LOAD(get_float64, fmi3GetFloat64);
    LOAD(set_float64, fmi3SetFloat64);
    LOAD(set_int32, fmi3SetInt32);
    LOAD(set_boolean, fmi3SetBoolean);
    LOAD(do_step, fmi3DoStep);
    return api;
}

static fmi3Instance instantiate3(const Api3 *api, const char *name, const char *token,
                                 fmi3LogMessageCallback log_message) {
    return api->instantiate(name, token, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0, NULL, log_message,
                            NULL);
}

static void apply3(const Api3 *api, fmi3Instance c, const Setting *s) {
    if (s->kind == 'r') {
        double value = from_bits(s->bits);
        check(api->set_float64(c, &s->vr, 1, &value, 1), "fmi3SetFloat64");
    } else if (s->kind == 'i') {
        fmi3Int32 value = (fmi3Int32)(int64_t)s->bits;
        check(api->set_int32(c, &s->vr, 1, &value, 1), "fmi3SetInt32");
    } else {
        fmi3Boolean value = s->bits != 0;
        check(api->set_boolean(c, &s->vr, 1, &value, 1), "fmi3SetBoolean");
    }
}

/* As start, through FMI 3.0: instantiated, parameters and the plant's
 * initial state set, initialized at t = 0. */
static fmi3Instance start3(const Api3 *api, const Spec *spec, int role) {
    fmi3Instance c = instantiate3(api, ROLE_NAMES[role], spec->guid[role], logger3);
    if (!c) fail("fmi3InstantiateCoSimulation returned NULL", last_message);
    for (size_t i = 0; i < spec->n_settings; i++)
        if (spec->settings[i].role == role) apply3(api, c, &spec->settings[i]);
    if (role == PLANT)
        for (size_t i = 0; i < spec->n_initial; i++) apply3(api, c, &spec->initial[i]);
    check(api->enter_initialization(c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "fmi3EnterInitializationMode");
    check(api->exit_initialization(c), "fmi3ExitInitializationMode");
    return c;
}

static Api3 fmi3_api[ROLES];
static fmi3Instance fmi3_instance[ROLES];

static void fmi3_start(const Spec *spec, int role) {
    fmi3_api[role] = load3(spec->library[role]);
    fmi3_instance[role] = start3(&fmi3_api[role], spec, role);
}
static void fmi3_get(int role, const VrList *vrs, double *values) {
    check(fmi3_api[role].get_float64(fmi3_instance[role], vrs->vr, vrs->n, values, vrs->n), "fmi3GetFloat64");
}
static void fmi3_set(int role, const fmi2ValueReference *vrs, size_t n, const double *values) {
    check(fmi3_api[role].set_float64(fmi3_instance[role], vrs, n, values, n), "fmi3SetFloat64");
}
static void fmi3_step(int role, double t, double h) {
    fmi3Boolean event_handling_needed, terminate_simulation, early_return;
    fmi3Float64 last_successful_time;
    check(fmi3_api[role].do_step(fmi3_instance[role], t, h, fmi3True, &event_handling_needed, &terminate_simulation,
                                 &early_return, &last_successful_time),
          "fmi3DoStep");
    if (terminate_simulation || early_return) fail("fmi3DoStep asked to terminate or returned early", NULL);
}
static void fmi3_finish(int role) {
    check(fmi3_api[role].terminate(fmi3_instance[role]), "fmi3Terminate");
    fmi3_api[role].free_instance(fmi3_instance[role]);
}
static const Slaves FMI3_SLAVES = {fmi3_start, fmi3_get, fmi3_set, fmi3_step, fmi3_finish};

/* ---- the commands ---------------------------------------------------------- */

/* Reference -> controller -> plant at communication points t = n h, in this
 * order: read the plant's state and the reference, hand both to the
 * controller, read its outputs, give the torque (its first output) to the
 * plant, step all three. One line per point: t, state, reference, controller
 * outputs (as study/closed_loop.run logs them). */
static int run_loop(const Spec *spec, const Slaves *slaves) {
    for (int r = 0; r < ROLES; r++) slaves->start(spec, r);
    size_t nx = spec->plant_outputs.n, nr = spec->reference_outputs.n, nu = spec->controller_outputs.n;
    if (spec->controller_inputs.n != nx + nr) fail("controller_inputs must be plant_outputs + reference_outputs", NULL);
    double inputs[MAX_VRS], u[MAX_VRS];
    const double h = spec->step_size;
    for (long n = 0; n <= spec->steps; n++) {
        const double t = (double)n * h;
        slaves->get(PLANT, &spec->plant_outputs, inputs);
        slaves->get(REFERENCE, &spec->reference_outputs, inputs + nx);
        slaves->set(CONTROLLER, spec->controller_inputs.vr, nx + nr, inputs);
        slaves->get(CONTROLLER, &spec->controller_outputs, u);
        printf("row");
        print_double(t);
        for (size_t i = 0; i < nx + nr; i++) print_double(inputs[i]);
        for (size_t i = 0; i < nu; i++) print_double(u[i]);
        printf("\n");
        if (n == spec->steps) break;
        slaves->set(PLANT, &spec->plant_input, 1, &u[0]);
        for (int r = 0; r < ROLES; r++) slaves->step(r, t, h);
    }
    for (int r = 0; r < ROLES; r++) slaves->finish(r);
    return 0;
}

/* One line per probe: its name, what came back, and the message logged. */
static void report(const char *probe, const char *outcome) {
    printf("probe %s %s | %s\n", probe, outcome, messages_logged ? last_message : "(nothing logged)");
    messages_logged = 0;
    last_message[0] = 0;
}

static const char *instance_outcome(fmi2Component c) { return c ? "instance" : "NULL"; }

static const char *status_outcome(fmi2Status status) {
    static const char *names[] = {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"};
    return status >= 0 && status <= fmi2Pending ? names[status] : "unknown-status";
}

static int run_probes(const Spec *spec) {
    const Api api = load(spec->library[PLANT]);
    const char *guid = spec->guid[PLANT];
    fmi2Component c = api.instantiate("probe", fmi2CoSimulation, guid, "file:///unused", NULL, fmi2False, fmi2False);
    report("null-callbacks", instance_outcome(c));
    const fmi2CallbackFunctions no_logger = {NULL, calloc, free, NULL, NULL};
    c = api.instantiate("probe", fmi2CoSimulation, guid, "file:///unused", &no_logger, fmi2False, fmi2False);
    report("null-logger", instance_outcome(c));
    c = api.instantiate("probe", fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}", "file:///unused",
                        &CALLBACKS, fmi2False, fmi2False);
    report("wrong-guid", instance_outcome(c));

    c = start(&api, spec, PLANT);
    messages_logged = 0;
    double before, after, nan;
    uint64_t nan_bits = 0x7ff8000000000000ull;
    memcpy(&nan, &nan_bits, sizeof nan);
    check(api.get_real(c, &spec->nan_input, 1, &before), "fmi2GetReal");
    report("nan-input", status_outcome(api.set_real(c, &spec->nan_input, 1, &nan)));
    check(api.get_real(c, &spec->nan_input, 1, &after), "fmi2GetReal");
    report("nan-input-kept-value", memcmp(&before, &after, sizeof before) == 0 ? "unchanged" : "changed");
    report("null-value-array", status_outcome(api.get_real(c, &spec->nan_input, 1, NULL)));
    report("step-after-refusals", status_outcome(api.do_step(c, 0.0, spec->step_size, fmi2True)));
    api.free_instance(c);
    return 0;
}

static const char *status3_outcome(fmi3Status status) {
    static const char *names[] = {"fmi3OK", "fmi3Warning", "fmi3Discard", "fmi3Error", "fmi3Fatal"};
    return status >= 0 && status <= fmi3Fatal ? names[status] : "unknown-status";
}

/* The probes of run_probes that FMI 3.0 has, through its functions (its
 * instantiation takes no callback table: no NULL-callbacks probe). */
static int run_probes3(const Spec *spec) {
    const Api3 api = load3(spec->library[PLANT]);
    fmi3Instance c = instantiate3(&api, "probe", "{00000000-0000-0000-0000-000000000000}", logger3);
    report("wrong-token", c ? "instance" : "NULL");
    c = instantiate3(&api, "probe", spec->guid[PLANT], NULL);
    report("null-logger", c ? "instance" : "NULL");
    if (c) api.free_instance(c);

    c = start3(&api, spec, PLANT);
    messages_logged = 0;
    double before, after, nan;
    uint64_t nan_bits = 0x7ff8000000000000ull;
    memcpy(&nan, &nan_bits, sizeof nan);
    check(api.get_float64(c, &spec->nan_input, 1, &before, 1), "fmi3GetFloat64");
    report("nan-input", status3_outcome(api.set_float64(c, &spec->nan_input, 1, &nan, 1)));
    check(api.get_float64(c, &spec->nan_input, 1, &after, 1), "fmi3GetFloat64");
    report("nan-input-kept-value", memcmp(&before, &after, sizeof before) == 0 ? "unchanged" : "changed");
    report("null-value-array", status3_outcome(api.get_float64(c, &spec->nan_input, 1, NULL, 1)));
    fmi3Boolean event_handling_needed, terminate_simulation, early_return;
    fmi3Float64 last_successful_time;
    report("step-after-refusals",
           status3_outcome(api.do_step(c, 0.0, spec->step_size, fmi3True, &event_handling_needed, &terminate_simulation,
                                       &early_return, &last_successful_time)));
    api.free_instance(c);
    return 0;
}

static void step_plant(const Api *api, fmi2Component c, const Spec *spec, long first, long count) {
    for (long n = first; n < first + count; n++)
        check(api->do_step(c, (double)n * spec->step_size, spec->step_size, fmi2True), "fmi2DoStep");
}

static void print_plant_outputs(const Api *api, fmi2Component c, const Spec *spec) {
    double x[MAX_VRS];
    get(api, c, &spec->plant_outputs, x);
    printf("outputs");
    for (size_t i = 0; i < spec->plant_outputs.n; i++) print_double(x[i]);
    printf("\n");
}

/* `steps` steps, then the serialized state (hex), then `steps` more and the
 * outputs: what a restore elsewhere must reproduce. */
static int run_save(const Spec *spec) {
    const Api api = load(spec->library[PLANT]);
    fmi2Component c = start(&api, spec, PLANT);
    step_plant(&api, c, spec, 0, spec->steps);
    fmi2FMUstate state = NULL;
    size_t size = 0;
    check(api.get_state(c, &state), "fmi2GetFMUstate");
    check(api.serialized_size(c, state, &size), "fmi2SerializedFMUstateSize");
    fmi2Byte *bytes = malloc(size);
    check(api.serialize(c, state, bytes, size), "fmi2SerializeFMUstate");
    printf("state ");
    for (size_t i = 0; i < size; i++) printf("%02x", (unsigned char)bytes[i]);
    printf("\n");
    check(api.free_state(c, &state), "fmi2FreeFMUstate");
    step_plant(&api, c, spec, spec->steps, spec->steps);
    print_plant_outputs(&api, c, spec);
    api.free_instance(c);
    free(bytes);
    return 0;
}

/* A fresh instance takes the serialized state and continues `steps` steps. */
static int run_restore(const Spec *spec) {
    const Api api = load(spec->library[PLANT]);
    fmi2Component c = start(&api, spec, PLANT);
    fmi2FMUstate state = NULL;
    check(api.deserialize(c, (const fmi2Byte *)spec->state, spec->state_size, &state), "fmi2DeSerializeFMUstate");
    check(api.set_state(c, state), "fmi2SetFMUstate");
    check(api.free_state(c, &state), "fmi2FreeFMUstate");
    step_plant(&api, c, spec, spec->steps, spec->steps);
    print_plant_outputs(&api, c, spec);
    api.free_instance(c);
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 3) fail("usage: platform_host loop|loop3|probes|probes3|save|restore SPEC", NULL);
    const Spec *spec = read_spec(argv[2]);
    int result;
    if (strcmp(argv[1], "loop") == 0)
        result = run_loop(spec, &FMI2_SLAVES);
    else if (strcmp(argv[1], "loop3") == 0)
        result = run_loop(spec, &FMI3_SLAVES);
    else if (strcmp(argv[1], "probes") == 0)
        result = run_probes(spec);
    else if (strcmp(argv[1], "probes3") == 0)
        result = run_probes3(spec);
    else if (strcmp(argv[1], "save") == 0)
        result = run_save(spec);
    else if (strcmp(argv[1], "restore") == 0)
        result = run_restore(spec);
    else
        fail("unknown command", argv[1]);
    fflush(stdout);
    return result;
}
