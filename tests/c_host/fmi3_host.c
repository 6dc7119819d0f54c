/*
 * A minimal FMI 3.0 co-simulation host in C, as C-based tools load an FMU: dlopen the
 * binary, dlsym the fmi3 functions, instantiate two instances, set Float64 parameters (scalars
 * or arrays), step, read Float64 outputs (scalars or arrays), free them; the whole round
 * repeated. Built and run by tests/test_c_host.py.
 *
 *   fmi3_host LIBRARY RESOURCE_PATH TOKEN ROUNDS STEPS STEP_SIZE SETS_A SETS_B GETS
 *
 * SETS_x: "vr=value,vr=value" (Float64 parameters of instance a and b, "-" for none; an array
 * parameter is given as "vr=v1:v2:...:vn"); GETS: "vr:n,vr:n,..." (Float64 outputs with their
 * number of values, read after the last step in one fmi3GetFloat64 call). Prints one line per
 * value: "round instance vr index value" (%.17g; index counts from 1 within the variable),
 * and the status of every call that is not fmi3OK on stderr. Exit code: 0 when every call
 * returned fmi3OK, 1 otherwise, 2 on bad arguments.
 */
#include <dlfcn.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *Instance;
typedef void (*LogMessage)(void *, int, const char *, const char *);
typedef Instance (*Instantiate)(const char *, const char *, const char *, bool, bool, bool, bool,
                                const unsigned int *, size_t, void *, LogMessage, void *);
typedef void (*FreeInstance)(Instance);
typedef int (*EnterInitialization)(Instance, bool, double, double, bool, double);
typedef int (*Plain)(Instance);
typedef int (*DoStep)(Instance, double, double, bool, bool *, bool *, bool *, double *);
typedef int (*GetFloat64)(Instance, const unsigned int *, size_t, double *, size_t);
typedef int (*SetFloat64)(Instance, const unsigned int *, size_t, const double *, size_t);

#define MOST 512

static int failures = 0;

static void logger(void *environment, int status, const char *category, const char *message)
{
    if (status < 3) return; /* errors and fatal only */
    fprintf(stderr, "[%s %s %d] %s\n", environment ? (const char *)environment : "",
            category ? category : "", status, message ? message : "");
}

static void check(int status, const char *what)
{
    if (status != 0) {
        fprintf(stderr, "%s returned %d\n", what, status);
        failures++;
    }
}

static void *symbol(void *library, const char *name)
{
    void *found = dlsym(library, name);
    if (!found) {
        fprintf(stderr, "missing symbol %s: %s\n", name, dlerror());
        exit(1);
    }
    return found;
}

/* "vr=v1:v2,vr=v" -> value references (one per variable), values (all), their count */
static size_t parse_sets(const char *text, unsigned int *vrs, size_t *n_vrs, double *values)
{
    size_t n = 0;
    *n_vrs = 0;
    if (strcmp(text, "-") == 0) return 0;
    char *copy = strdup(text), *save = NULL;
    for (char *item = strtok_r(copy, ",", &save); item && *n_vrs < MOST;
         item = strtok_r(NULL, ",", &save)) {
        char *equals = strchr(item, '=');
        if (!equals) continue;
        vrs[(*n_vrs)++] = (unsigned int)strtoul(item, NULL, 10);
        char *inner = NULL;
        for (char *value = strtok_r(equals + 1, ":", &inner); value && n < MOST;
             value = strtok_r(NULL, ":", &inner))
            values[n++] = strtod(value, NULL);
    }
    free(copy);
    return n;
}

int main(int argc, char **argv)
{
    if (argc != 10) {
        fprintf(stderr, "usage: fmi3_host LIBRARY RESOURCE_PATH TOKEN ROUNDS STEPS STEP_SIZE "
                        "SETS_A SETS_B GETS\n");
        return 2;
    }
    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "dlopen failed: %s\n", dlerror());
        return 1;
    }
    Instantiate instantiate = (Instantiate)symbol(library, "fmi3InstantiateCoSimulation");
    FreeInstance free_instance = (FreeInstance)symbol(library, "fmi3FreeInstance");
    EnterInitialization enter = (EnterInitialization)symbol(library, "fmi3EnterInitializationMode");
    Plain exit_init = (Plain)symbol(library, "fmi3ExitInitializationMode");
    Plain terminate = (Plain)symbol(library, "fmi3Terminate");
    DoStep do_step = (DoStep)symbol(library, "fmi3DoStep");
    GetFloat64 get_float64 = (GetFloat64)symbol(library, "fmi3GetFloat64");
    SetFloat64 set_float64 = (SetFloat64)symbol(library, "fmi3SetFloat64");

    int rounds = atoi(argv[4]), steps = atoi(argv[5]);
    double step = atof(argv[6]);
    static unsigned int set_vrs[2][MOST], get_vrs[MOST];
    static double set_values[2][MOST], got[MOST];
    size_t n_set_vrs[2], n_set[2];
    n_set[0] = parse_sets(argv[7], set_vrs[0], &n_set_vrs[0], set_values[0]);
    n_set[1] = parse_sets(argv[8], set_vrs[1], &n_set_vrs[1], set_values[1]);
    size_t n_get = 0, n_values = 0, sizes[MOST];
    char *copy = strdup(argv[9]), *save = NULL;
    for (char *item = strtok_r(copy, ",", &save); item && n_get < MOST;
         item = strtok_r(NULL, ",", &save)) {
        char *colon = strchr(item, ':');
        get_vrs[n_get] = (unsigned int)strtoul(item, NULL, 10);
        sizes[n_get] = colon ? strtoul(colon + 1, NULL, 10) : 1;
        n_values += sizes[n_get++];
    }
    free(copy);
    if (n_values > MOST) return 2;

    char *names[2] = {"a", "b"};
    for (int round = 0; round < rounds; round++) {
        Instance instances[2];
        for (int i = 0; i < 2; i++) {
            instances[i] = instantiate(names[i], argv[3], argv[2], false, false, false, false,
                                       NULL, 0, names[i], logger, NULL);
            if (!instances[i]) {
                fprintf(stderr, "fmi3InstantiateCoSimulation failed for %s\n", names[i]);
                return 1;
            }
            check(enter(instances[i], false, 0.0, 0.0, false, 0.0), "fmi3EnterInitializationMode");
            if (n_set_vrs[i])
                check(set_float64(instances[i], set_vrs[i], n_set_vrs[i], set_values[i], n_set[i]),
                      "fmi3SetFloat64");
            check(exit_init(instances[i]), "fmi3ExitInitializationMode");
        }
        for (int k = 0; k < steps; k++)
            for (int i = 0; i < 2; i++) {
                bool event = false, stop = false, early = false;
                double last = 0.0;
                check(do_step(instances[i], k * step, step, true, &event, &stop, &early, &last),
                      "fmi3DoStep");
            }
        for (int i = 0; i < 2; i++) {
            check(get_float64(instances[i], get_vrs, n_get, got, n_values), "fmi3GetFloat64");
            size_t offset = 0;
            for (size_t j = 0; j < n_get; j++)
                for (size_t k = 0; k < sizes[j]; k++)
                    printf("%d %s %u %zu %.17g\n", round, names[i], get_vrs[j], k + 1,
                           got[offset++]);
            check(terminate(instances[i]), "fmi3Terminate");
            free_instance(instances[i]);
        }
    }
    fflush(stdout);
    return failures ? 1 : 0;
}
